"""Identifiers of emitted code: one allocation per function, the same in C, Octave and CasADi.

Every name that appears in an emitted function comes from :func:`allocate`:
the function name, its array arguments and outputs (the calling convention,
fixed), one local per input symbol the code reads (``theta1 = q[0]``), and the
temporaries.  It knows every name of the function and a reserved set: the
keywords of C99, C++ (the header is included from C++), Octave/MATLAB and
Python; the functions, macros and types of ``math.h``; the builtins and
constants of Octave that a local would shadow (``i``, ``e``, ``pi``, ``eps``);
and every name the printers and templates emit (``casadi``, ``float``,
``zeros``, the header guard).

A user symbol keeps its name when that is a portable identifier not taken by
anything above.  Otherwise it is renamed deterministically: characters that
no target accepts become ``_``, leading underscores go (MATLAB names start
with a letter; C reserves ``_X``), runs of ``_`` shrink to one (C++ reserves
``__``), the length is capped, and a suffix ``_``, ``_2``, ``_3``, ... is added
until the name is free.  Temporaries are ``t0, t1, ...``, or ``t_0, ...``
(then ``tt0``, ``tt_0``, ...) when a user symbol looks like one of them:
whatever the user chose, no temporary can equal a user name.
"""

from __future__ import annotations

import itertools
import re
from dataclasses import dataclass


from derive.algebra.messages import ascii_letters

# A name every target accepts: ASCII, starting with a letter, at most 48
# characters (MATLAB's limit is 63; the rest is room for a suffix).
IDENTIFIER = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,47}\Z")
# Function names carry the model prefix (an id: [A-Za-z_][A-Za-z0-9_]{0,47}) and a quantity
# suffix; 63 is MATLAB's namelengthmax, past which a function name is truncated.  A leading
# underscore is kept as the user chose it: C, C++, Octave and Python all accept it.
FUNCTION_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_]{0,62}\Z")
STEM_LENGTH = 40

_C99 = """auto break case char const continue default do double else enum extern float for goto if inline int
long register restrict return short signed sizeof static struct switch typedef union unsigned void volatile while
_Bool _Complex _Imaginary bool complex imaginary"""
_CXX = """alignas alignof and and_eq asm bitand bitor catch char8_t char16_t char32_t class compl concept const_cast
consteval constexpr constinit co_await co_return co_yield decltype delete dynamic_cast explicit export false
final friend mutable namespace new noexcept not not_eq nullptr operator or or_eq override private protected
public reinterpret_cast requires static_assert static_cast template this thread_local throw true try typeid
typename using virtual wchar_t xor xor_eq std main NULL"""
_OCTAVE = """break case catch classdef continue do else elseif end end_try_catch end_unwind_protect endclassdef
endenumeration endevents endfor endfunction endif endmethods endparfor endproperties endspmd endswitch endwhile
enumeration events for function global if methods otherwise parfor persistent properties return spmd switch
try until unwind_protect unwind_protect_cleanup while __FILE__ __LINE__
true false ans nargin nargout varargin varargout zeros ones error abs sign power mpower rows columns numel size
disp printf fprintf"""
# Octave's constants: emitted code never refers to them (numbers print as literals), so an argument of
# the calling convention may be one (the Jacobian J); a local is still kept off them, for the reader.
_OCTAVE_CONSTANTS = "i j I J e pi Inf inf NaN nan NA eps realmax realmin intmax intmin flintmax"
_PYTHON = """False None True and as assert async await break class continue def del elif else except finally for
from global if import in is lambda nonlocal not or pass raise return try while with yield match case type
float int abs min max pow round sum len range print object bool complex divmod"""
_MATH_H = """acos asin atan atan2 cos sin tan acosh asinh atanh cosh sinh tanh exp exp2 expm1 frexp ilogb ldexp
log log10 log1p log2 logb modf scalbn scalbln cbrt fabs hypot pow sqrt erf erfc lgamma tgamma ceil floor
nearbyint rint lrint llrint round lround llround trunc fmod remainder remquo copysign nan nextafter nexttoward
fdim fmax fmin fma j0 j1 jn y0 y1 yn gamma drem finite significand exp10 pow10 sincos scalb isinff isnanf
float_t double_t fpclassify isfinite isinf isnan isnormal signbit isgreater isgreaterequal isless
islessequal islessgreater isunordered issignaling iscanonical issubnormal iszero HUGE_VAL HUGE_VALF HUGE_VALL
INFINITY NAN FP_INFINITE FP_NAN FP_NORMAL FP_SUBNORMAL FP_ZERO FP_FAST_FMA FP_FAST_FMAF FP_FAST_FMAL
FP_ILOGB0 FP_ILOGBNAN FP_INT_UPWARD FP_INT_DOWNWARD FP_INT_TOWARDZERO FP_INT_TONEARESTFROMZERO
FP_INT_TONEAREST MATH_ERRNO MATH_ERREXCEPT math_errhandling MAXFLOAT HUGE DOMAIN SING OVERFLOW UNDERFLOW
TLOSS PLOSS X_TLOSS M_E M_LOG2E M_LOG10E M_LN2 M_LN10 M_PI M_PI_2 M_PI_4 M_1_PI M_2_PI M_2_SQRTPI M_SQRT2
M_SQRT1_2 M_El M_LOG2El M_LOG10El M_LN2l M_LN10l M_PIl M_PI_2l M_PI_4l M_1_PIl M_2_PIl M_2_SQRTPIl M_SQRT2l
M_SQRT1_2l errno"""
# The float/long double variants (sinf, sinl, ...) of every function above.
_MATH_FUNCTIONS = """acos asin atan atan2 cos sin tan acosh asinh atanh cosh sinh tanh exp exp2 expm1 frexp ilogb
ldexp log log10 log1p log2 logb modf scalbn scalbln cbrt fabs hypot pow sqrt erf erfc lgamma tgamma ceil floor
nearbyint rint lrint llrint round lround llround trunc fmod remainder remquo copysign nan nextafter nexttoward
fdim fmax fmin fma gamma drem significand exp10 pow10 sincos scalb j0 j1 jn y0 y1 yn"""
# What the templates and printers write besides the names allocated here.
_EMITTED = "casadi SX sym densify if_else Function external _build DERIVE"

KEYWORDS: frozenset[str] = frozenset(
    " ".join((_C99, _CXX, _OCTAVE, _PYTHON, _MATH_H, _EMITTED)).split()
    + [f + suffix for f in _MATH_FUNCTIONS.split() for suffix in ("f", "l")])
RESERVED: frozenset[str] = KEYWORDS | frozenset(_OCTAVE_CONSTANTS.split())


def casadi_name(function_name: str) -> str:
    """The display name of the casadi.Function: CasADi wants a letter first and no ``__``
    (its generated C is named after it); the module attribute keeps the function's own name."""
    if re.fullmatch(r"[A-Za-z][A-Za-z0-9]*(?:_[A-Za-z0-9]+)*_?", function_name):
        return function_name
    return sanitise(function_name)


def header_guard(function_name: str) -> str:
    """The include guard of a function's C header (a macro: no local may be named like it)."""
    return f"DERIVE_{function_name.upper()}_H"


def portable(name: str, reserved: frozenset[str] = RESERVED) -> bool:
    """True if ``name`` is an identifier that every target accepts and that is not in ``reserved``."""
    return bool(IDENTIFIER.match(name)) and "__" not in name and name not in reserved


def sanitise(name: str) -> str:
    """A deterministic identifier stem for any text: ASCII letters, digits and ``_``, starting with a letter.

    Accents are dropped (``é`` → ``e``), other characters become ``_``; the
    result is at most :data:`STEM_LENGTH` long, so that suffixes still fit.
    """
    ascii_text = ascii_letters(str(name)).encode("ascii", "ignore").decode("ascii")
    stem = re.sub(r"_+", "_", re.sub(r"[^A-Za-z0-9_]", "_", ascii_text)).strip("_")
    if not stem or not stem[0].isalpha():
        stem = "v" + ("_" + stem if stem else "")
    return stem[:STEM_LENGTH].rstrip("_")


@dataclass(frozen=True)
class CodeNames:
    """Every identifier of one emitted function.

    ``locals`` maps each input symbol to the name of the local that holds it,
    ``temporaries`` each temporary of the lowered code to its name.
    """

    function: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    locals: dict
    temporaries: dict
    valid: str  # the CasADi factor that turns outputs into NaN where the result does not exist

    def code_names(self, symbols) -> dict[str, str]:
        """user symbol name → name in code, for one input's symbols in order (the manifest's map)."""
        return {s.name: self.locals[s] for s in symbols}


def allocate(function_name: str, inputs, outputs, temporaries=()) -> CodeNames:
    """The names of one function.

    ``inputs``: (array name, symbols) pairs in argument order; ``outputs``:
    output array names; ``temporaries``: the temporaries' symbols in order.
    The function, array and output names are the calling convention and are
    kept (they must be portable, no keyword, and distinct); everything else is
    chosen around them.  Raises ValueError if the convention itself is not portable.
    """
    fixed = [function_name] + [name for name, _ in inputs] + list(outputs)
    if not FUNCTION_NAME.match(function_name) or function_name in KEYWORDS:
        raise ValueError(f"function name {function_name!r} is not a portable identifier "
                         f"(expected {FUNCTION_NAME.pattern[:-2]}, not a reserved word)")
    for name in fixed[1:]:
        if not portable(name, KEYWORDS):
            raise ValueError(f"{function_name}: argument name {name!r} is not a portable identifier")
    if len(set(fixed)) != len(fixed):
        raise ValueError(f"{function_name}: argument names {fixed} are not distinct")
    taken = set(RESERVED) | set(fixed) | {header_guard(function_name)}
    symbols = [s for _, group in inputs for s in group]
    local: dict = {}
    # First every user name that can stay as it is, so that a renamed symbol never takes a name a later one had.
    for s in symbols:
        if s not in local and portable(s.name) and s.name not in taken:
            local[s] = s.name
            taken.add(s.name)
    for s in symbols:
        if s not in local:
            local[s] = _fresh(sanitise(s.name), taken)
            taken.add(local[s])
    valid = _fresh("valid", taken)
    taken.add(valid)
    prefixes = (stem + tail for k in itertools.count(1) for stem in ["t" * k] for tail in ("", "_"))
    prefix = next(p for p in prefixes if not any(re.fullmatch(p + r"[0-9]+", n) for n in taken))
    names = {t: f"{prefix}{k}" for k, t in enumerate(temporaries)}
    return CodeNames(function_name, tuple(n for n, _ in inputs), tuple(outputs), local, names, valid)


def _fresh(stem: str, taken: set) -> str:
    """``stem``, else ``stem_``, ``stem_2``, ``stem_3``, ...: the first that is free."""
    for candidate in (stem, stem + "_"):
        if candidate not in taken and portable(candidate):
            return candidate
    k = 2
    while f"{stem}_{k}" in taken or not portable(f"{stem}_{k}"):
        k += 1
    return f"{stem}_{k}"


def comment_text(name: str, limit: int = 60) -> str:
    """A user name as it may appear in a comment or docstring: identifiers as they are,
    anything else quoted with its non-identifier characters escaped (no ``*/``, newline or quote survives)."""
    if re.fullmatch(r"[A-Za-z_][A-Za-z0-9_]*", name) and len(name) <= limit:
        return name
    escaped = "".join(c if c.isascii() and (c.isalnum() or c == "_") else f"\\u{ord(c):04x}" for c in name)
    return "'" + (escaped if len(escaped) <= limit else escaped[:limit] + "...") + "'"


__all__ = ["IDENTIFIER", "KEYWORDS", "RESERVED", "CodeNames", "allocate", "header_guard", "portable", "sanitise",
           "comment_text", "labelled"]


def labelled(prefix: str, labels, taken=()) -> tuple[str, ...]:
    """Portable, distinct array names ``<prefix><label>`` for user labels (frame names: ``T_`` and
    ``FL_foot`` give ``T_FL_foot``), :func:`sanitise`-d and suffixed where two would be equal or one is
    in ``taken``; deterministic, so the same labels always give the same names."""
    used = set(taken) | set(KEYWORDS)
    out = []
    for label in labels:
        name = _fresh(sanitise(prefix + str(label)), used)
        used.add(name)
        out.append(name)
    return tuple(out)
