"""Emission: lowered Functions → C, Octave and CasADi files, and the manifest.

Printing happens here, through the printers; the templates only lay out the
already-printed lines.  Every identifier comes from one allocation per
function (:func:`derive.codegen.names.allocate`), the same in all three targets: the
code reads each input symbol into a local of the user's name (``const double
theta1 = q[0];``), renamed only where that name is not portable or is taken,
and the manifest records the map per input (``code_names``).  Paths in the
manifest are relative to the repository.
"""

from __future__ import annotations

import json

from derive.codegen.ir import Function
from derive.codegen.names import CodeNames, allocate, casadi_name, header_guard, comment_text
from derive.codegen.passes import Lowered, lower
from derive.codegen.printers.base import UnprintableError
from derive.codegen.printers.c import CPrinter
from derive.codegen.printers.casadi import CasadiPrinter
from derive.codegen.printers.octave import OctavePrinter
from derive.codegen.render import Layouts


def code_names(low: Lowered) -> CodeNames:
    """Every identifier of ``low``'s function (see :mod:`derive.codegen.names`)."""
    fn = low.function
    return allocate(fn.name, [(i.name, i.symbols) for i in fn.inputs], [o.name for o in fn.outputs],
                    [t for t, _ in low.temporaries])


def _io_doc(fn: Function, names: CodeNames) -> list[str]:
    def symbol(s):
        local = names.locals[s]
        return comment_text(s.name) if local == s.name else f"{comment_text(s.name)} (in code: {local})"

    lines = [f"input {i.name}[{len(i.symbols)}]: {', '.join(symbol(s) for s in i.symbols)}" for i in fn.inputs]
    lines += [f"output {o.name}[{o.shape[0]}x{o.shape[1]}]" for o in fn.outputs]
    return lines


class _Printing:
    """One target's printer for one function; failures name the function and the output entry.

    ``element(array, k)`` is the target's k-th (0-based) element of an array,
    ``define(name, text)`` its definition of a local.
    """

    def __init__(self, printer, low: Lowered, names: CodeNames, element, define):
        self.printer = printer({**names.locals, **names.temporaries})
        self.low, self.names, self.element, self.define = low, names, element, define

    def __call__(self, expr, where) -> str:
        """``expr`` printed; ``where`` (text, or a function giving it: found only on failure) names it."""
        try:
            return self.printer.doprint(expr)
        except UnprintableError as exc:
            place = where() if callable(where) else where
            raise UnprintableError(f"{self.low.function.name}: {place}: {exc}") from None

    def definitions(self) -> tuple[list[str], list[str]]:
        """(the locals read from the inputs, then the temporaries; the input arrays never read).

        Only symbols the code uses are read: an unused local would not compile with -Werror."""
        used = _used(self.low)
        lines = [self.define(self.names.locals[s], self.element(i.name, k)) for i in self.low.function.inputs
                 for k, s in enumerate(i.symbols) if s in used]
        for t, e in self.low.temporaries:
            name = self.names.temporaries[t]
            lines.append(self.define(name, self(e, lambda: f"temporary {name} (for {self._first_use(t)})")))
        unused = [i.name for i in self.low.function.inputs if not set(i.symbols) & used]
        return lines, unused

    def checks(self) -> list[tuple[int, str, str]]:
        """(number from 1, printed expression that must be >= 0, message) of each existence condition."""
        return [(k + 1, self(c, f"check {k + 1}"), msg)
                for k, (c, (_, msg)) in enumerate(zip(self.low.checks, self.low.function.checks))]

    def entries(self, o, M, line, skip_zeros: bool) -> list[str]:
        """``line(i, j, text)`` for every entry of output ``o`` (value ``M``), row by row."""
        r, c = o.shape
        return [line(i, j, self(M[i, j], f"output {o.name}[{i}, {j}]")) for i in range(r) for j in range(c)
                if not (skip_zeros and M[i, j] == 0)]

    def _first_use(self, t) -> str:
        """The first output entry that needs temporary ``t`` (for the message only)."""
        defs = dict(self.low.temporaries)
        for o, M in zip(self.low.function.outputs, self.low.outputs):
            for k, e in enumerate(M):
                seen, todo = set(), set(e.free_symbols)
                while todo:
                    s = todo.pop()
                    if s == t:
                        return f"output {o.name}[{k // o.shape[1]}, {k % o.shape[1]}]"
                    if s in defs and s not in seen:
                        seen.add(s)
                        todo |= defs[s].free_symbols
        return "a check"


def _used(low: Lowered) -> set:
    used = set().union(*(e.free_symbols for _, e in low.temporaries)) if low.temporaries else set()
    used |= set().union(*(c.free_symbols for c in low.checks)) if low.checks else set()
    for M in low.outputs:
        used |= M.free_symbols
    return used


def emit_c(low: Lowered, header_name: str, names: CodeNames | None = None,
           layouts: Layouts | None = None) -> tuple[str, str]:
    """The C99 header and source of one lowered function (see docs/generated-code.md)."""
    fn = low.function
    names = names or code_names(low)
    show = _Printing(CPrinter, low, names, lambda a, k: f"{a}[{k}]", lambda n, text: f"const double {n} = {text};")
    lines, unused = show.definitions()
    # !(c >= 0) also refuses NaN.
    lines += [f"if (!({c} >= 0.0)) return {k}; /* {msg} */" for k, c, msg in show.checks()]
    for o, M in zip(fn.outputs, low.outputs):
        cols = o.shape[1]
        lines += show.entries(o, M, lambda i, j, text: f"{o.name}[{i * cols + j}] = {text};", skip_zeros=False)
    signature = ", ".join([f"const double *{i.name}" for i in fn.inputs] + [f"double *{o.name}" for o in fn.outputs])
    common = dict(fn=fn, signature=signature, io_doc=_io_doc(fn, names), header=header_name)
    layouts = layouts or Layouts()
    return (layouts.render("c/function.h.j2", guard=header_guard(fn.name), **common),
            layouts.render("c/function.c.j2", lines=lines, unused=unused, **common))


def emit_octave(low: Lowered, names: CodeNames | None = None, layouts: Layouts | None = None) -> str:
    """The Octave/MATLAB function file of one lowered function."""
    fn = low.function
    names = names or code_names(low)
    show = _Printing(OctavePrinter, low, names, lambda a, k: f"{a}({k + 1})", lambda n, text: f"{n} = {text};")
    lines, unused = show.definitions()
    lines += [f"if ~({c} >= 0), error('derive:{fn.quantity}', '{fn.name}: {msg}'); end" for _, c, msg in show.checks()]
    for o, M in zip(fn.outputs, low.outputs):
        lines.append(f"{o.name} = zeros({o.shape[0]}, {o.shape[1]});")
        lines += show.entries(o, M, lambda i, j, text: f"{o.name}({i + 1}, {j + 1}) = {text};", skip_zeros=True)
    return (layouts or Layouts()).render("matlab/function.m.j2", fn=fn, io_doc=_io_doc(fn, names), lines=lines,
                                         unused=unused, inputs=", ".join(i.name for i in fn.inputs), outputs=", ".join(o.name for o in fn.outputs))


def emit_casadi(low: Lowered, names: CodeNames | None = None, layouts: Layouts | None = None) -> str:
    """The Python module that builds one lowered function as a casadi.Function."""
    fn = low.function
    names = names or code_names(low)
    show = _Printing(CasadiPrinter, low, names, lambda a, k: f"{a}[{k}]", lambda n, text: f"{n} = {text}")
    declarations = [f'{i.name} = casadi.SX.sym("{i.name}", {len(i.symbols)})' for i in fn.inputs]
    lines, _ = show.definitions()
    for o, M in zip(fn.outputs, low.outputs):
        lines.append(f"{o.name} = casadi.SX.zeros({o.shape[0]}, {o.shape[1]})")
        lines += show.entries(o, M, lambda i, j, text: f"{o.name}[{i}, {j}] = {text}", skip_zeros=True)
    checks = show.checks()
    if checks:
        # A casadi.Function cannot return an error code: outputs are NaN where the result does not exist.
        ok = " * ".join(f"casadi.if_else({c} >= 0, 1, float(\"nan\"))" for _, c, _ in checks)
        lines.append(f"{names.valid} = {ok}")
        lines += [f"{o.name} = {o.name} * {names.valid}" for o in fn.outputs]
    outputs = [o.name for o in fn.outputs]
    return (layouts or Layouts()).render(
        "casadi/function.py.j2", fn=fn, io_doc=_io_doc(fn, names), declarations=declarations,
                  lines=lines, inputs=", ".join(i.name for i in fn.inputs), outputs=", ".join(outputs),
                  dense_outputs=", ".join(f"casadi.densify({n})" for n in outputs),
                  input_names=", ".join(f'"{i.name}"' for i in fn.inputs),
                  output_names=", ".join(f'"{n}"' for n in outputs), casadi_name=casadi_name(fn.name))


def emit_all(functions: list[Function], progress=lambda _: None, prefix: str = "generated/") -> dict[str, str]:
    """Relative path under the output folder → text, for every function, plus manifest.json.

    Paths in the manifest are ``prefix`` + the relative path: repository-relative for
    generated/, folder-relative (``prefix=""``) for `derive emit --out`.
    Raises UnprintableError (naming the function and the output entry) for an
    expression a target cannot compute, before anything is returned.
    """
    files: dict[str, str] = {}
    manifest = []
    layouts = Layouts()
    for fn in functions:
        progress(f"{fn.name}: emit")
        low = lower(fn)
        names = code_names(low)
        base = f"{fn.model}"
        h, c = f"{base}/c/{fn.name}.h", f"{base}/c/{fn.name}.c"
        m, py = f"{base}/matlab/{fn.name}.m", f"{base}/casadi/{fn.name}.py"
        files[h], files[c] = emit_c(low, f"{fn.name}.h", names, layouts)
        files[m] = emit_octave(low, names, layouts)
        files[py] = emit_casadi(low, names, layouts)
        manifest.append({
            "name": fn.name, "model": fn.model, "quantity": fn.quantity, "branch": fn.branch, "doc": fn.doc,
            "joints": list(fn.joints), "nq": fn.nq, "nv": fn.nv, **({"frames": list(fn.frames)} if fn.frames else {}),
            "inputs": [{"name": i.name, "symbols": [s.name for s in i.symbols],
                        "code_names": names.code_names(i.symbols)} for i in fn.inputs],
            "outputs": [{"name": o.name, "shape": list(o.shape)} for o in fn.outputs],
            "ops": low.ops,
            "c": {"header": f"{prefix}{h}", "source": f"{prefix}{c}", "symbol": fn.name},
            "matlab": {"file": f"{prefix}{m}", "function": fn.name},
            "casadi": {"module": f"{prefix}{py}", "attribute": fn.name, "function": casadi_name(fn.name)},
        })
    files["manifest.json"] = json.dumps({"version": 1, "functions": manifest}, indent=2) + "\n"
    return files


__all__ = ["emit_all", "emit_c", "emit_octave", "emit_casadi", "code_names"]
