"""Base parameters: the identifiable combinations of the standard parameters π.

Some columns of the regressor Y are zero (a parameter that never acts on τ)
and some are linear combinations of others, with coefficients that depend on
the geometry only: Y_d = Σ_b c_bd Y_b.  Then τ = Y π = Σ_b Y_b β_b with the
base parameters β_b = π_b + Σ_d c_bd π_d, and Y_b (the retained columns) is the
base regressor.  Their number is the rank of Y over all states.

The columns are found by exact elimination, not by a rounded numeric rank:
Y is evaluated at random *rational* states (sin and cos from a rational
tangent of the half angle, t → (2t, 1 − t²)/(1 + t²), so every value stays
rational), the stacked matrix is row reduced over ℚ — or over the rational
functions of the geometric parameters when the model keeps them as symbols
(L1, g, …) — and its reduced form gives the retained columns (the pivots, in
the order of π: link 1 first, XX before YY, …, which is the choice of
Gautier and Khalil's regrouping rules) and the exact coefficients c_bd.
A second, independent set of random states then checks every dependency
exactly; the tests prove Y_b β = τ symbolically for the planar arms.

Names follow Khalil: a retained parameter that absorbs others gets an R
(``ZZ1`` → ``ZZR1``), one that absorbs none keeps its name.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass

import mpmath
import sympy as sp
from sympy.polys.domains import QQ
from sympy.polys.matrices import DomainMatrix

from derive.algebra.program import Program, lambdify
from derive.dynamics.regressor import regressor
from derive.models.model import Model


@dataclass(frozen=True)
class BaseParameters:
    """The identifiable combinations β of a model's standard parameters π: τ = Y π = Y_b β.

    Y_b is the columns ``columns`` of the regressor Y; β_k = π_{b_k} + Σ c π_d over ``terms[k]``.
    """

    pi: tuple[sp.Symbol, ...]        # the standard parameters, Y's columns
    columns: tuple[int, ...]         # indices into pi of the base regressor's columns
    base: tuple[sp.Symbol, ...]      # β, one per retained column
    terms: tuple[tuple[tuple[sp.Symbol, sp.Expr], ...], ...]  # β_k = Σ c π over its (π, c), in π's order
    unidentifiable: tuple[sp.Symbol, ...]  # parameters with no effect on τ at all
    exact: bool = True               # False: found in floating point (constants not rational)

    @property
    def formulas(self) -> tuple[sp.Expr, ...]:
        """β_k as a linear combination of π."""
        return tuple(sp.Add(*(c * p for p, c in t)) for t in self.terms)

    @property
    def count(self) -> int:
        """The number of base parameters: the rank of Y over all states."""
        return len(self.columns)

    def values(self, pi_values: dict) -> dict[sp.Symbol, sp.Expr]:
        """β for given values of π (e.g. a model's own data, or symbols of another notation)."""
        return {b: sp.expand(f.xreplace(pi_values)) for b, f in zip(self.base, self.formulas)}


def base_name(symbol: sp.Symbol) -> sp.Symbol:
    """Khalil's name of a regrouped parameter: ``ZZ1`` → ``ZZR1``, ``IA2`` → ``IAR2``."""
    name = symbol.name
    stem = name.rstrip("0123456789")
    return sp.Symbol(f"{stem}R{name[len(stem):]}", real=True)


def base_parameters(model: Model, seed: int = 0, derived=None, method: str = "auto") -> BaseParameters:
    """The base parameters of ``model`` (see the module docstring).

    ``derived``: (Y, π, program) of :func:`derive.dynamics.regressor.regressor`, if already at hand.
    ``method``: "exact", "numeric", or "auto" (exact where every constant is rational).
    """
    if derived is None:
        program = Program()
        Y, pi = regressor(model, program)
    else:
        Y, pi, program = derived
    exact = method != "numeric"
    if exact:
        try:
            columns, coeff, zero = _exact(model, program, Y, pi, seed)
        except Inexact:
            if method == "exact":
                raise
            exact = False
    if not exact:
        columns, coeff, zero = _numeric(model, program, Y, pi, seed)
    terms, base = [], []
    for row, b in enumerate(columns):
        t = tuple((pi[d], sp.factor(coeff[row, d])) for d in range(len(pi)) if coeff[row, d] != 0)
        terms.append(t)
        base.append(pi[b] if len(t) == 1 else base_name(pi[b]))
    zero = tuple(pi[d] for d in zero)
    return BaseParameters(tuple(pi), columns, tuple(base), tuple(terms), zero, exact)


class Inexact(ValueError):
    """Y has a constant that is not rational (cos 0.3 of a URDF rpy): the numeric route is taken."""


def _inputs(model: Model) -> list[sp.Symbol]:
    """The arguments besides q, q̇, q̈ that Y may depend on (g0 of --gravity symbolic): sampled as the state is."""
    return [s for _, symbols in model.inputs for s in symbols]


def _state(model: Model) -> list[sp.Symbol]:
    """What the states give values to: a moving root's q, the joints' q, then v (q̇) and a (q̈) alike,
    then :func:`_inputs`."""
    r = model.root
    return (list(r.q) + list(model.q) + list(r.v) + list(model.qd) + list(r.a) + list(model.qdd)
            + _inputs(model))


def _constants(program: Program, Y: sp.Matrix, model: Model) -> list[sp.Symbol]:
    """The symbols Y depends on besides the state and the program's names (L1, g of the thesis arm)."""
    assignments = program.needed(list(Y))
    free = set().union(*(e.free_symbols for _, e in assignments), *(e.free_symbols for e in Y))
    return sorted(free - {s for s, _ in assignments} - set(_state(model)), key=lambda s: s.name)


def _exact(model, program, Y, pi, seed):
    """Retained columns, coefficient matrix (rows: retained columns) and zero columns, exactly."""
    evaluate = _Evaluator(program, Y, model)
    rng = random.Random(seed)
    points = -(-len(pi) // model.dof) + 4  # a few more rows than columns
    for _ in range(4):
        W = evaluate.stacked(rng, points)
        reduced, pivots = W.rref()
        columns = tuple(pivots)
        # coefficient of π_d in β_b is the reduced matrix's entry (row of b, column d)
        C = reduced.extract(list(range(len(columns))), list(range(len(pi))))
        check = evaluate.stacked(rng, points)
        if check.extract(list(range(check.shape[0])), list(columns)) * C == check:
            break
        points *= 2  # a dependency seen at these states only: more states
    else:  # pragma: no cover - four independent draws all degenerate
        raise RuntimeError(f"{model.id}: base parameters did not settle")
    K = W.domain
    zero = tuple(d for d in range(len(pi)) if all(W[i, d].element == K.zero for i in range(W.shape[0])))
    return columns, C.to_Matrix(), zero


NUMERIC_DIGITS = 12  # significant digits of the coefficients found numerically
NUMERIC_TOLERANCE = 1e-9  # a column is dependent when its residual is below this, relative to its norm
WORKING_DIGITS = 40  # decimal digits of the numeric route's arithmetic


def _numeric(model, program, Y, pi, seed):
    """The same choice by floating point: Gram–Schmidt in π's order with a relative tolerance.

    For models whose constants are not rational (rotations by 0.3 rad); the
    coefficients are least-squares solutions rounded to NUMERIC_DIGITS digits.  The
    arithmetic is mpmath's with WORKING_DIGITS digits at states drawn by Python's own
    generator, so the rounded coefficients (and the code emitted with them) are the same
    on every machine: no BLAS kernel or libm whose last bits vary by CPU takes part, and
    the residuals of dependent columns (about 1e-38) are far from the tolerance.
    """
    state = _state(model)
    other = _constants(program, Y, model)
    if other:
        raise ValueError(f"{model.id}: base parameters need exact constants or numeric values for "
                         f"{', '.join(map(str, other))}")
    f = lambdify(program, state, list(Y), modules="mpmath")
    rng = random.Random(seed)
    n = len(pi)
    with mpmath.workdps(WORKING_DIGITS):
        W = []  # stacked rows of Y at the random states
        for _ in range(3 * (-(-n // (model.root.nv + model.dof))) + 10):
            values = f(*_drawn(model, rng, len(state)))
            W += [values[i * n:(i + 1) * n] for i in range(Y.rows)]
        cols = [[row[d] for row in W] for d in range(n)]
        norms = [mpmath.sqrt(mpmath.fdot(c, c)) for c in cols]
        scale = max(max(norms), 1)
        zero = tuple(d for d in range(n) if norms[d] <= NUMERIC_TOLERANCE * scale)
        columns, Q = [], []
        for d in range(n):
            if d in zero:
                continue
            r = cols[d]
            for _ in range(2):  # twice is enough
                for q in Q:
                    k = mpmath.fdot(q, r)
                    r = [a - k * b for a, b in zip(r, q)]
            size = mpmath.sqrt(mpmath.fdot(r, r))
            if size > NUMERIC_TOLERANCE * norms[d]:
                columns.append(d)
                Q.append([a / size for a in r])
        # least squares W_b C = W through the normal equations (40 digits cover their conditioning)
        base = [cols[b] for b in columns]
        normal = mpmath.matrix([[mpmath.fdot(u, v) for v in base] for u in base])
        rhs = mpmath.matrix([[mpmath.fdot(u, c) for c in cols] for u in base])
        C = mpmath.inverse(normal) * rhs if columns else None
        coeff = sp.zeros(len(columns), n)
        for i in range(len(columns)):
            for d in (d for d in range(n) if d not in zero):
                c = C[i, d]
                if abs(c) * norms[columns[i]] > NUMERIC_TOLERANCE * norms[d]:  # above the rounding of column d
                    # the rounded decimal, printed as such
                    coeff[i, d] = sp.Rational(mpmath.nstr(c, NUMERIC_DIGITS, min_fixed=-mpmath.inf,
                                                          max_fixed=mpmath.inf))
    for i, b in enumerate(columns):
        coeff[i, b] = sp.Integer(1)
    return tuple(columns), coeff, zero


def _drawn(model: Model, rng: random.Random, count: int) -> list:
    """Values of the :func:`_state` at one random state: each uniform in [−π, π] (chains: as they always
    were drawn), except a moving root's orientation, which must be one (the regressor assumes it; rows
    at other values are those of no state): the quaternion of a free root a unit one, from a normal
    4-vector; (cos θ, sin θ) of a planar root, θ uniform.  In the working precision of the caller."""
    values = [mpmath.mpf(rng.uniform(-math.pi, math.pi)) for _ in range(count)]
    kind = model.root.kind
    if kind == "free":
        quaternion = [mpmath.mpf(rng.gauss(0, 1)) for _ in range(4)]
        norm = mpmath.sqrt(mpmath.fdot(quaternion, quaternion))
        values[3:7] = [x / norm for x in quaternion]
    elif kind == "planar":
        theta = values[2]
        values[2:4] = [mpmath.cos(theta), mpmath.sin(theta)]
    return values


def base_regressor(model: Model, program: Program | None = None,
                   bp: BaseParameters | None = None) -> tuple[sp.Matrix, BaseParameters]:
    """(Y_b, base parameters): τ = Y_b β, Y_b the columns of Y that β retains.

    ``bp`` is the model's :func:`base_parameters` when the caller has found them
    already (they cost a few seconds on a 6-joint arm); else they are found here, from
    the same derivation of Y.  With a ``program``, Y_b refers to its named values;
    without, Y_b is in closed form.
    """
    work = Program() if program is None else program
    Y, pi = regressor(model, work)
    bp = base_parameters(model, derived=(Y, pi, work)) if bp is None else bp
    Yb = Y.extract(list(range(Y.rows)), list(bp.columns))
    return (Yb if program is not None else work.inline(Yb)), bp


class _Evaluator:
    """Y at exact rational states, in ℚ or in the field of the remaining parameters."""

    def __init__(self, program: Program, Y: sp.Matrix, model: Model):
        self.model = model
        self.Y = list(Y)
        self.shape = Y.shape
        self.assignments = program.needed(self.Y)
        gens = _constants(program, Y, model)
        self.domain = QQ.frac_field(*gens) if gens else QQ

    def stacked(self, rng: random.Random, points: int) -> DomainMatrix:
        rows = []
        for _ in range(points):
            Yv = self.at(self._state(rng))
            rows += [Yv[i * self.shape[1]:(i + 1) * self.shape[1]] for i in range(self.shape[0])]
        return DomainMatrix(rows, (len(rows), self.shape[1]), self.domain)

    def _state(self, rng: random.Random):
        if self.model.root.nv:  # no rational draw of its orientation here: the numeric route is taken
            raise Inexact(f"{self.model.id}: a {self.model.root.kind} root is sampled numerically")
        K, env, trig = self.domain, {}, {}
        for joint in self.model.joints:
            if joint.type == "revolute":
                t = QQ(rng.randint(-9, 9), rng.randint(1, 9))
                trig[joint.q] = (K.convert(2 * t / (1 + t * t)), K.convert((1 - t * t) / (1 + t * t)))
            else:
                env[joint.q] = K.convert(QQ(rng.randint(-9, 9), rng.randint(1, 9)))
            env[joint.qd] = K.convert(QQ(rng.randint(-9, 9), rng.randint(1, 9)))
            env[joint.qdd] = K.convert(QQ(rng.randint(-9, 9), rng.randint(1, 9)))
        for s in _inputs(self.model):
            env[s] = K.convert(QQ(rng.randint(-9, 9), rng.randint(1, 9)))
        return env, trig

    def at(self, state) -> list:
        env, trig = state
        env = dict(env)
        for s, e in self.assignments:
            env[s] = self._value(e, env, trig)
        return [self._value(e, env, trig) for e in self.Y]

    def _value(self, e, env, trig):
        K = self.domain
        if e in env:
            return env[e]
        if e.is_Symbol or e.is_Rational:
            return K.from_sympy(e)
        if e.is_Add:
            out = K.zero
            for a in e.args:
                out = out + self._value(a, env, trig)
            return out
        if e.is_Mul:
            out = K.one
            for a in e.args:
                out = out * self._value(a, env, trig)
            return out
        if e.is_Pow and e.exp.is_Integer:
            return self._value(e.base, env, trig) ** int(e.exp)
        if isinstance(e, (sp.sin, sp.cos)):
            s, c = self._angle(e.args[0], env, trig)
            return s if isinstance(e, sp.sin) else c
        raise Inexact(f"{self.model.id}: cannot evaluate {e} exactly")

    def _angle(self, a, env, trig):
        """(sin a, cos a) for a sum of integer multiples of revolute coordinates and exact angles."""
        K = self.domain
        if a in trig:
            return trig[a]
        if a.is_Add:
            s, c = K.zero, K.one
            for term in a.args:
                ts, tc = self._angle(term, env, trig)
                s, c = s * tc + c * ts, c * tc - s * ts
            return s, c
        k, rest = a.as_coeff_Mul()
        if k.is_Integer and rest in trig:
            s, c = K.zero, K.one
            ts, tc = trig[rest]
            ts = -ts if k < 0 else ts
            for _ in range(abs(int(k))):
                s, c = s * tc + c * ts, c * tc - s * ts
            return s, c
        s, c = sp.sin(a), sp.cos(a)
        if s.is_Rational and c.is_Rational:
            return K.from_sympy(s), K.from_sympy(c)
        raise Inexact(f"{self.model.id}: cannot evaluate the angle {a} exactly")
