"""Thesis checks of section 2.3: spatial operators, Newton–Euler and Lagrange.

2.3.1 (the adjoint Ad, its dual Ad*, the brackets ad and ad*, the product of
exponentials) is checked against the definitions themselves: Ad_G(h) = G h G⁻¹
on 4×4 matrices of se(3), the dual of a map with respect to the pairing
⟨(m, f), (ω, v)⟩ = m·ω + f·v (a wrench written as a 4×4 matrix is paired with
a twist by the trace), and the change of frame of a velocity field or of a
force system.  The thesis orders twists (ω, v) and wrenches (moment, force).

2.3.2 (the recursive Newton–Euler algorithm) is checked step by step on a
spatial three-joint chain (two revolute joints on crossed axes and a slider,
centres of mass off the axes): every printed step, fed with correct inputs,
against link twists and accelerations obtained by differentiating the forward
kinematics, the engine's recursion (derive.dynamics.newton_euler) and the torques of Lagrange's
equation built from the chain's energies (no recursion).  Equation (1) and the
spatial inertia (2) are checked against the classical Newton and Euler laws.

2.3.3 (Lagrange) is checked on the planar arm of the thesis (chapter 3.2):
energies from derive.dynamics.lagrange, M, C, G from the Newton–Euler recursion
(derive.dynamics), and the Christoffel symbols of the first kind obtained from
Lagrange's equation itself.

The words of the verdicts (notes, errata, remarks) are data: ``sections_23.toml``
beside this module, filled with the values these checks compute (:mod:`derive.thesis.prose`).
"""

from __future__ import annotations

import re
from pathlib import Path
from types import SimpleNamespace

import sympy as sp

from derive import kinematics
from derive.algebra import geometry as geo
from derive.algebra import spatial
from derive.algebra.expr import symbol
from derive.algebra.trig import reduce_trig
from derive.dynamics import christoffel, coriolis_matrix, gravity_vector, mass_matrix
from derive.dynamics import lagrange
from derive.dynamics.newton_euler import rnea
from derive.models import loader
from derive.thesis import prose
from derive.thesis.algebra import Comparison, NotationError, as_matrix, compare, evaluate, skew, vec
from derive.thesis.check import (Check, Verdict, claim, entry_by_id, load_entries, not_checkable, printed_value, text_error,
                    verdict_of)
from derive.thesis.shared import per_run

PROSE = prose.load(__name__)
HERE = Path(__file__).resolve().parent  # beside this module: model_*.toml, the chains these checks build

# --- shared values ---------------------------------------------------------------------


def _tidy(value):
    """The canonical trigonometric form of an engine value (smaller, faster to compare)."""
    if isinstance(value, sp.MatrixBase):
        return sp.Matrix(value).applyfunc(reduce_trig)
    return reduce_trig(sp.sympify(value))


def _compare(printed, derived) -> Comparison:
    """compare() of printed − derived in its canonical trigonometric form (a match cancels exactly)."""
    diff = _tidy(as_matrix(printed) - as_matrix(derived))
    return compare(diff, sp.zeros(*diff.shape))


def _symbols(name: str, n: int = 3) -> sp.Matrix:
    """(name1, ..., name_n), a column of real symbols."""
    return sp.Matrix([symbol(f"{name}{k}") for k in range(1, n + 1)])


@per_run
def _pose() -> SimpleNamespace:
    """A general rigid motion G = (R, b): R from three angles, b free."""
    R = geo.rot_z(symbol("phi1")) * geo.rot_y(symbol("phi2")) * geo.rot_x(symbol("phi3"))
    b = _symbols("b")
    return SimpleNamespace(R=R, b=b, G=geo.homogeneous(R, b))


def _hat(x: sp.Matrix) -> sp.Matrix:
    """The 4×4 matrix of se(3) of a twist (ω, v)."""
    return skew(sp.Matrix(x))


def _vee(X: sp.Matrix) -> sp.Matrix:
    """The twist (ω, v) of a 4×4 matrix of se(3)."""
    return sp.Matrix([X[2, 1], X[0, 2], X[1, 0], X[0, 3], X[1, 3], X[2, 3]])


def _wrench_matrix(F: sp.Matrix) -> sp.Matrix:
    """A 4×4 matrix Y of a wrench (m, f) with tr(Y x̂) = m·ω + f·v for every twist x = (ω, v)."""
    Y = sp.zeros(4)
    Y[:3, :3] = -geo.skew(F[:3, 0]) / 2
    Y[3, :3] = F[3:, 0].T
    return Y


def _wrench_of(Y: sp.Matrix) -> sp.Matrix:
    """The wrench a 4×4 matrix stands for under the trace pairing: (tr(Y ê_k))_k."""
    E = sp.eye(6)
    return sp.Matrix([(Y * _hat(E[:, k])).trace() for k in range(6)])


def _operator_matrix(op) -> sp.Matrix:
    """The 6×6 matrix of a linear map of twists given on 4×4 matrices of se(3)."""
    E = sp.eye(6)
    return sp.Matrix.hstack(*[_vee(op(_hat(E[:, k]))) for k in range(6)])


@per_run
def _Ad_from_definition() -> sp.Matrix:
    """The matrix of Ad_G from (1): h ↦ G h G⁻¹."""
    G = _pose().G
    Gi = geo.inverse_transform(G)
    return _tidy(_operator_matrix(lambda h: G * h * Gi))


def _ad_from_definition(g: sp.Matrix) -> sp.Matrix:
    """The matrix of ad_g from (5): h ↦ gh − hg."""
    gh = _hat(g)
    return _operator_matrix(lambda h: gh * h - h * gh)


def _block_matrix(entry: dict, env: dict, times: bool = True) -> sp.Matrix:
    """A printed block matrix (3×3 blocks; a scalar block s is s·1), times its printed column if any."""
    where = f"transcription {entry['id']!r}"

    def block(text):
        value = evaluate(text, env, where=where)
        return sp.Matrix(value) if isinstance(value, sp.MatrixBase) else sp.sympify(value) * sp.eye(3)

    M = sp.Matrix.vstack(*[sp.Matrix.hstack(*[block(x) for x in row]) for row in entry["rows"]])
    if times and "times" in entry:
        M = M * vec(*[evaluate(x, env, where=where) for x in entry["times"]])
    return M


def _side(entry: dict, side: str, env: dict, functions=None):
    """One side (``lhs`` or ``rhs``) of an equation entry, evaluated in ``env``."""
    return evaluate(entry[side], env, functions, where=f"transcription {entry['id']!r}")


# --- cross-references -------------------------------------------------------------------

_NUMBERED = re.compile(r"^(2\.2\.1|2\.3|2\.3\.1|2\.3\.2) \((\d+)\)$")
_RUN = ("2.2.1", "2.3", "2.3.1", "2.3.2")  # 2.2.2 has no numbered equation


@per_run
def _continuous_numbering() -> dict[int, str]:
    """Equation number -> transcription id, were 2.2.1 to 2.3.2 numbered in one run.

    2.2.1 prints (1)–(2) and 2.3 prints (3), continuing them; 2.3.1 and 2.3.2
    restart at (1).  Read from the ids of the transcription's numbered entries.
    """
    local: dict[str, list[int]] = {}
    for e in load_entries():
        if m := _NUMBERED.match(e["id"]):
            local.setdefault(m.group(1), []).append(int(m.group(2)))
    out: dict[int, str] = {}
    for section in _RUN:
        numbers = sorted(local[section])
        if numbers != list(range(numbers[0], numbers[0] + len(numbers))):
            raise AssertionError(f"{section}: the numbered equations {numbers} are not consecutive")
        start = len(out) + 1
        if numbers[0] not in (1, start):
            raise AssertionError(f"{section} starts at ({numbers[0]}): neither a restart nor a continuation")
        out.update({start + k: f"{section} ({n})" for k, n in enumerate(numbers)})
    return out


def _reference_error(number: int, meant: str) -> Check:
    """A cross-reference "(number)" that, in the continuous numbering, is the equation ``meant``.

    The entry's texts say what is meant (``derived``) and why; the difference is computed.
    """
    def check(entry: dict) -> Verdict:
        if f"({number})" not in entry["printed"]:
            raise NotationError(f"{entry['id']!r}: the printed text does not refer to ({number})")
        run = _continuous_numbering()
        if run.get(number) != meant:
            raise AssertionError(f"({number}) of the continuous numbering is {run.get(number)}, not {meant}")
        difference = PROSE.text("cross-reference", "difference", number=number, meant=meant)
        return Verdict("mismatch", difference=difference, method="claim", category="text")
    return check


# --- the chains --------------------------------------------------------------------

@per_run
def _chain():
    """The spatial 3-joint chain of model_spatial3.toml (two crossed revolute axes and a slider)."""
    return loader.load_model(HERE / "model_spatial3.toml")


@per_run
def _planar():
    """The planar 2R arm of thesis 3.2 (model thesis_planar2)."""
    return loader.load("thesis_planar2")


def _ddt(value, model):
    """Total time derivative of a function of (q, q̇) along the motion (q̈ the accelerations)."""
    value = sp.Matrix(value)
    out = sp.zeros(*value.shape)
    for q, qd, qdd in zip(model.q, model.qd, model.qdd):
        out += value.diff(q) * qd + value.diff(qd) * qdd
    return out


@per_run
def _chain_kinematics() -> SimpleNamespace:
    """Per link of the spatial chain, from the forward kinematics only (no recursion).

    V: body twist (T_0i⁻¹ Ṫ_0i)^∨; Vdot: its time derivative; omega, omegadot:
    body angular velocity and its derivative from R_0i; a_origin: acceleration of
    the frame origin, a_com: of the centre of mass, both in frame i.
    """
    model = _chain()
    T0 = [_tidy(T) for T in kinematics.frames(model)]
    V, Vdot, omega, omegadot, a_origin, a_com = [], [], [], [], [], []
    for T, joint in zip(T0, model.joints):
        R, p = T[:3, :3], T[:3, 3]
        w = _vee(geo.homogeneous(R.T * _ddt(R, model)))[:3, 0]
        Vi = _tidy(sp.Matrix.vstack(w, R.T * _ddt(p, model)))
        V.append(Vi)
        Vdot.append(_tidy(_ddt(Vi, model)))
        omega.append(_tidy(w))
        omegadot.append(_tidy(_ddt(w, model)))
        a_origin.append(_tidy(R.T * _ddt(_ddt(p, model), model)))
        c = R * sp.Matrix(joint.link.com) + p
        a_com.append(_tidy(R.T * _ddt(_ddt(c, model), model)))
    A = [_tidy(A) for A in kinematics.local_transforms(model)]
    return SimpleNamespace(T0=T0, A=A, V=V, Vdot=Vdot, omega=omega, omegadot=omegadot,
                           a_origin=a_origin, a_com=a_com, S=[spatial.screw(j.local.axis, j.revolute)
                                                              for j in model.joints])


@per_run
def _chain_recursion() -> SimpleNamespace:
    """The engine's Newton–Euler recursion on the spatial chain, with gravity."""
    model = _chain()
    ne = rnea(model, motors=False)
    return SimpleNamespace(V=[_tidy(x) for x in ne.V], a=[_tidy(x) for x in ne.a],
                           Vdot=[_tidy(x) for x in ne.Vdot], F=[_tidy(x) for x in ne.F], tau=_tidy(ne.tau),
                           J=[spatial.link_inertia(j.link) for j in model.joints])


def _lagrange_torques(model, T, U) -> sp.Matrix:
    """d/dt(∂L/∂q̇_k) − ∂L/∂q_k for L = T − U."""
    L = T - U
    return _tidy(sp.Matrix([_ddt(sp.Matrix([sp.diff(L, qd)]), model)[0] - sp.diff(L, q)
                            for q, qd in zip(model.q, model.qd)]))


@per_run
def _chain_lagrange_tau() -> sp.Matrix:
    """Lagrange's torques of the spatial chain, from its energies (kinematics only, no recursion)."""
    model, kin = _chain(), _chain_kinematics()
    g = sp.Matrix(model.gravity)
    T = sum(((V.T * spatial.link_inertia(j.link) * V)[0] for V, j in zip(kin.V, model.joints)), sp.Integer(0)) / 2
    U = -sum((j.link.mass * g.dot(T0[:3, :3] * sp.Matrix(j.link.com) + T0[:3, 3])
              for T0, j in zip(kin.T0, model.joints)), sp.Integer(0))
    return _lagrange_torques(model, _tidy(T), _tidy(U))


@per_run
def _planar_dynamics() -> SimpleNamespace:
    """The planar arm of 3.2: energies (Lagrange) and M, C, G, τ (Newton–Euler)."""
    model = _planar()
    lag = lagrange.lagrange(model, motors=False)
    return SimpleNamespace(model=model, T_kin=_tidy(lag.T), U=_tidy(lag.U),
                           M=_tidy(mass_matrix(model, motors=False)),
                           C=_tidy(coriolis_matrix(model, motors=False)),
                           G=_tidy(gravity_vector(model, motors=False)),
                           tau=_tidy(rnea(model, motors=False).tau), lagrange_tau=_tidy(lag.tau))


@per_run
def _euler_lagrange() -> sp.Matrix:
    """Lagrange's equation for L = T − U of the planar arm (energies from derive.dynamics.lagrange)."""
    d = _planar_dynamics()
    return _lagrange_torques(d.model, d.T_kin, d.U)


@per_run
def _lagrange_christoffel():
    """Γ_ijk = ½ ∂²h_k/∂q̇_i∂q̇_j, h the velocity terms of Lagrange's equation (at q̈ = 0, U = 0)."""
    d = _planar_dynamics()
    model = d.model
    T = d.T_kin
    at_rest = {a: 0 for a in model.qdd}
    h = [(_ddt(sp.Matrix([sp.diff(T, qd)]), model)[0] - sp.diff(T, q)).xreplace(at_rest)
         for q, qd in zip(model.q, model.qd)]
    n = model.dof
    return [[[_tidy(sp.diff(h[k], model.qd[i], model.qd[j]) / 2) for k in range(n)] for j in range(n)]
            for i in range(n)]


# --- indices and sums of 2.3.3 ---------------------------------------------------------

_INDEXED = re.compile(r"^([A-Za-z]+)_([ijk1-9]+)$")


def _bind(expr, letter: str, value: int, table: dict):
    """Give the index ``letter`` the value ``value`` in every indexed name (M_ij -> M_1j).

    A name left with digits only is replaced by its value in ``table`` (M_12 ->
    the engine's M[0, 1]); names still carrying an index stay symbols.
    """
    mapping = {}
    for s in sp.sympify(expr).free_symbols:
        m = _INDEXED.match(s.name)
        if m and letter in m.group(2):
            name = f"{m.group(1)}_{m.group(2).replace(letter, str(value))}"
            mapping[s] = table.get(name, symbol(name))
    return sp.sympify(expr).xreplace(mapping)


def _index_table(d: SimpleNamespace, gamma) -> dict:
    """Fully indexed names of 2.3.3 -> values for the planar arm."""
    model, n = d.model, d.model.dof
    table = {}
    for a in range(n):
        table[f"q_{a + 1}"] = model.q[a]
        table[f"qdot_{a + 1}"] = model.qd[a]
        table[f"qddot_{a + 1}"] = model.qdd[a]
        table[f"G_{a + 1}"] = d.G[a]
        table[f"tau_{a + 1}"] = d.tau[a]
        for b in range(n):
            table[f"M_{a + 1}{b + 1}"] = d.M[a, b]
            for c in range(n):
                table[f"Gamma_{a + 1}{b + 1}{c + 1}"] = gamma[a][b][c]
    return table


def _sum_function(n: int, table: dict):
    """Sum(expr, i): the sum over i = 1..n, read literally (a summand without i counts n times)."""
    def Sum(expr, index):
        if not isinstance(index, sp.Symbol):
            raise ValueError("Sum(expr, i) needs an index name")
        return sp.Add(*[_bind(expr, index.name, v, table) for v in range(1, n + 1)])
    return {"Sum": (Sum, 2)}


# --- 2.3 ------------------------------------------------------------------------------

_ARGUMENTS = {"q": "q", r"\dot{q}": "q̇", r"\ddot{q}": "q̈", "f_e": "f_e"}  # printed argument -> quantity


@claim
def _inverse_dynamic_model(entry: dict) -> Verdict:
    """2.3 (3): the printed arguments of the inverse dynamic model against those the torques depend on."""
    found = re.search(r"=\s*f\(([^()]*)\)", entry["printed"])
    if not found:
        raise NotationError(f"{entry['id']!r}: no argument list f(...) in the printed text")
    listed = [a.strip() for a in found.group(1).split(",")]
    unknown = [a for a in listed if a not in _ARGUMENTS]
    if unknown:
        raise NotationError(f"{entry['id']!r}: unknown arguments {unknown}")
    printed = [_ARGUMENTS[a] for a in listed]
    model = _planar()
    fe = _symbols("fe", 6)
    tau = rnea(model, motors=False, f_ext=fe).tau
    groups = {"q": set(model.q), "q̇": set(model.qd), "q̈": set(model.qdd), "f_e": set(fe)}
    free = tau.free_symbols
    if not free <= set().union(*groups.values()) | set(model.parameters):
        raise AssertionError("the engine's inverse dynamics depends on other quantities than q, q̇, q̈, f_e")
    needed = [name for name, group in groups.items() if free & group]
    derived = f"Γ = f({', '.join(needed)})"
    values = {"needed": ", ".join(needed), "printed": ", ".join(printed)}
    if sorted(printed) == sorted(needed):
        return Verdict("match", derived, method="claim", values=values)
    return Verdict("mismatch", derived, f"printed f({', '.join(printed)})", method="claim", values=values)


# --- 2.3.1 ----------------------------------------------------------------------------

def _twist_env() -> dict:
    """Names of 2.3.1: a general rigid motion G = T_12 = (R, b) and general twists g, h and wrench h*."""
    P = _pose()
    return {"G": P.G, "T_12": P.G, "R": P.R, "b": P.b,
            "omega_h": _symbols("wh"), "v_h": _symbols("vh"),
            "omega_g": _symbols("wg"), "v_g": _symbols("vg"),
            "omega_hstar": _symbols("mh"), "v_hstar": _symbols("fh")}


def _twist(name: str) -> sp.Matrix:
    """The general twist (omega_name, v_name) of 2.3.1, a 6-vector."""
    env = _twist_env()
    return sp.Matrix.vstack(env[f"omega_{name}"], env[f"v_{name}"])


@claim
def _adjoint_definition(entry: dict) -> Verdict:
    """2.3.1 (1): G h G^-1, h a 4x4 matrix of se(3), against the engine's Ad(G) h."""
    h = _twist("h")
    env = {**_twist_env(), "h": _hat(h)}
    printed = _side(entry, "rhs", env)
    derived = _hat(spatial.Ad(_pose().G) * h)
    return verdict_of(_compare(printed, derived), derived)


@claim
def _velocity_change_of_frame(entry: dict) -> Verdict:
    """2.3.1, example: V_1 = Ad_{T_12} V_2 against the change of frame of a velocity field."""
    P = _pose()
    w2, v2 = _symbols("w2"), _symbols("v2")
    V2 = sp.Matrix.vstack(w2, v2)
    printed = _side(entry, "rhs", {**_twist_env(), "V2": V2})
    # The velocity field of the twist, written in M_2, seen in M_1: the angular velocity turns
    # with R; v_1 is the velocity of the material point at the origin of M_1 (at -Rᵀb in M_2).
    origin_of_1_in_2 = -P.R.T * P.b
    derived = _tidy(sp.Matrix.vstack(P.R * w2, P.R * (v2 + w2.cross(origin_of_1_in_2))))
    return verdict_of(_compare(printed, derived), derived)


@claim
def _adjoint_matrix_check(entry: dict) -> Verdict:
    """2.3.1 (2): the printed 6x6 Ad_G times h against the matrix of h -> G h G^-1 (twists (w, v))."""
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_Ad_from_definition() * _twist("h"))
    engine = spatial.Ad(_pose().G) * _twist("h")
    if not _compare(derived, engine).equal:
        raise AssertionError("derive.algebra.spatial.Ad disagrees with the definition G h G^-1")
    return verdict_of(_compare(printed, derived), derived)


@claim
def _dual_adjoint_conjugation(entry: dict) -> Verdict:
    """2.3.1 (3): G^-1 h* G, h* a wrench as a 4x4 matrix under the trace pairing, against Ad_G^T h*."""
    F = _twist("hstar")
    printed = _wrench_of(_side(entry, "rhs", {**_twist_env(), "hstar": _wrench_matrix(F)}))
    derived = _tidy(_Ad_from_definition().T * F)
    return verdict_of(_compare(printed, derived), derived)


@claim
def _dual_adjoint_matrix(entry: dict) -> Verdict:
    """2.3.1 (4): the printed 6x6 Ad*_G times h* against Ad_G^T h* (wrenches (moment, force))."""
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_Ad_from_definition().T * _twist("hstar"))
    return verdict_of(_compare(printed, derived), derived)


@claim
def _dual_is_transpose(entry: dict) -> Verdict:
    """2.3.1: the printed matrix of (4) is the transpose of the printed matrix of (2)."""
    env = _twist_env()
    printed_Ad = _block_matrix(entry_by_id("2.3.1 (2)"), env, times=False)
    printed_dual = _block_matrix(entry_by_id("2.3.1 (4)"), env, times=False)
    return verdict_of(_compare(printed_dual, printed_Ad.T), printed_Ad.T)


@claim
def _force_change_of_frame(entry: dict) -> Verdict:
    """2.3.1, example: F_1 = Ad*_{T_12}(F_2) against the change of frame of a force system."""
    P = _pose()
    m2, f2 = _symbols("mo2"), _symbols("fo2")
    printed = _side(entry, "rhs", {**_twist_env(), "F2": sp.Matrix.vstack(m2, f2)})
    # A force system written in M_2 (moment m_2 about the origin of M_2, resultant f_2), seen in M_1:
    # the resultant turns with R, the moment about the origin of M_1 gains b × f_1.
    f1 = P.R * f2
    derived = _tidy(sp.Matrix.vstack(P.R * m2 + P.b.cross(f1), f1))
    return verdict_of(
        _compare(printed, derived), derived)


@claim
def _bracket_definition(entry: dict) -> Verdict:
    """2.3.1 (5): gh - hg of 4x4 matrices of se(3) against the engine's ad(g) h."""
    g, h = _twist("g"), _twist("h")
    printed = _side(entry, "rhs", {"g": _hat(g), "h": _hat(h)})
    derived = _hat(spatial.ad(g) * h)
    return verdict_of(_compare(printed, derived), derived)


@claim
def _bracket_matrix(entry: dict) -> Verdict:
    """2.3.1 (6): the printed 6x6 ad_g times h against the matrix of h -> gh - hg."""
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_ad_from_definition(_twist("g")) * _twist("h"))
    return verdict_of(_compare(printed, derived), derived)


@claim
def _dual_bracket(entry: dict) -> Verdict:
    """2.3.1 (7): the printed ad*_g(h*) = gh* - h*g against the dual of ad_g, ad_g^T h*."""
    g, F = _twist("g"), _twist("hstar")
    printed = _wrench_of(_side(entry, "rhs", {"g": _hat(g), "hstar": _wrench_matrix(F)}))
    derived = _ad_from_definition(g).T * F
    return verdict_of(
        _compare(printed, derived), derived)


@claim
def _dual_bracket_matrix(entry: dict) -> Verdict:
    """2.3.1 (8): the printed 6x6 ad*_g times h* against ad_g^T h*."""
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_ad_from_definition(_twist("g")).T * _twist("hstar"))
    return verdict_of(_compare(printed, derived), derived)


def _joint_exp(x):
    """e^{S q} of a joint twist x = S q (a 6-vector): rotation by q about a unit axis, or a slide.

    The angle is read off x = q (u, v) with u a numeric unit axis, so that a
    symbolic q gives cos q and sin q rather than functions of |q|.
    """
    x = sp.Matrix(x)
    w, v = x[:3, 0], x[3:, 0]
    if all(c == 0 for c in w):
        return geo.translation(list(v))
    lead = next(c for c in w if c != 0)
    direction = w / lead
    if not all(c.is_number for c in direction):
        raise ValueError("e^{S q}: the axis of the twist is not a numeric direction")
    size = sp.sqrt(sum(c**2 for c in direction))
    q = lead * size
    return geo.exp_twist(direction / size, v / q, q)


_EXP = {"exp": (_joint_exp, 1)}


def _exp_env(model, i: int) -> dict:
    """M_i, S_i, q_i of joint i (1-based) of a model."""
    j = model.joints[i - 1]
    return {"M_i": sp.Matrix(j.local.home), "S_i": spatial.screw(j.local.axis, j.revolute), "q_i": j.q}


@claim
def _exponential_index(entry: dict) -> Verdict:
    """2.3.1 (9): M_i e^{S_i q_i}, printed T_{i,i+1}, against the DH transforms of the arm of 3.2."""
    model = _planar()
    dh = kinematics.dh_transforms(model)
    printed = _side(entry, "rhs", _exp_env(model, 1), _EXP)  # M_1 e^{S_1 q_1}, printed as T_{1,2}
    derived = dh[1]  # T_{1,2}, from the DH table of the arm
    cmp = _compare(printed, derived)
    if not _compare(printed, dh[0]).equal:
        raise AssertionError("M_1 e^{S_1 q_1} should be T_{0,1} of the DH table")
    return verdict_of(
        cmp, derived)


@claim
def _product_of_transforms(entry: dict) -> Verdict:
    """2.3.1 (10): the printed composition of T_{i,j} against the pose T_{0,3} of the spatial chain."""
    A = _chain_kinematics().A
    T03 = _chain_kinematics().T0[2]
    env = {"T_i_j": T03, "T_i_ip1": A[0], "T_i_ip2": A[0] * A[1], "dots": sp.eye(4), "T_jm1_j": A[2]}
    printed = _side(entry, "rhs", env)
    derived = T03
    if not _compare(A[0] * A[1] * A[2], derived).equal:
        raise AssertionError("T_{0,3} should be T_{0,1} T_{1,2} T_{2,3}")
    return verdict_of(
        _compare(printed, derived), derived)


# --- 2.3.2 ----------------------------------------------------------------------------

def _body_env() -> dict:
    """A rigid body: mass m, inertia I about its centre of mass, r the centre of mass in the body frame."""
    I = sp.Matrix(3, 3, lambda a, b: symbol(f"I{min(a, b) + 1}{max(a, b) + 1}"))
    return {"m": symbol("m"), "I": I, "r": _symbols("r"), "omega": _symbols("w"), "v": _symbols("v"),
            "omegadot": _symbols("wd"), "vdot": _symbols("vd")}


@claim
def _spatial_inertia(entry: dict) -> Verdict:
    """2.3.2 (2): the printed J (6x6) against the Hessian of the kinetic energy of a body in (w, v)."""
    e = _body_env()
    printed = _block_matrix(entry, e)
    V = sp.Matrix.vstack(e["omega"], e["v"])
    v_com = e["v"] + e["omega"].cross(e["r"])
    energy = (e["m"] * v_com.dot(v_com) + (e["omega"].T * e["I"] * e["omega"])[0]) / 2
    derived = sp.hessian(energy, list(V))  # the kinetic energy is ½ Vᵀ J V
    if not _compare(derived, spatial.spatial_inertia(e["m"], e["r"], e["I"])).equal:
        raise AssertionError("derive.algebra.spatial.spatial_inertia disagrees with the kinetic energy")
    return verdict_of(_compare(printed, derived), derived)


@claim
def _newton_euler_equation(entry: dict) -> Verdict:
    """2.3.2 (1): F = J Vdot - ad*_V(J V) against Newton's and Euler's laws in the body frame."""
    e = _body_env()
    w, v, wd, vd, r, m, I = (e[k] for k in ("omega", "v", "omegadot", "vdot", "r", "m", "I"))
    env = {"J": spatial.spatial_inertia(m, r, I), "V": sp.Matrix.vstack(w, v), "Vdot": sp.Matrix.vstack(wd, vd)}
    printed = _side(entry, "rhs", env)
    # Newton and Euler in the body frame: the centre of mass accelerates by a_c, the moment about
    # the centre of mass is I ω̇ + ω × I ω, moved to the origin of the frame by r × f.
    a_c = vd + w.cross(v) + wd.cross(r) + w.cross(w.cross(r))
    f = m * a_c
    derived = sp.Matrix.vstack(I * wd + w.cross(I * w) + r.cross(f), f)
    return verdict_of(_compare(printed, derived), derived)


@claim
def _twist_ordering(entry: dict) -> Verdict:
    """2.3.2: the printed order (w, v) of a twist, through the kinetic energy V^T J V / 2."""
    e = _body_env()
    w, v, r, m, I = (e[k] for k in ("omega", "v", "r", "m", "I"))
    V = printed_value(entry, {"omega": w, "v": v})  # the printed vector, in its printed order
    J = spatial.spatial_inertia(m, r, I)  # = J of (2) (see that check), rows and columns ordered (ω, v)
    v_com = v + w.cross(r)
    derived = (m * v_com.dot(v_com) + (w.T * I * w)[0]) / 2  # kinetic energy, centre of mass at r
    return verdict_of(_compare((V.T * J * V)[0] / 2, derived), derived)


@claim
def _wrench_ordering(entry: dict) -> Verdict:
    """2.3.2: the printed order (moment, force) of a wrench, through the power F^T V of point forces."""
    e = _body_env()
    w, v = e["omega"], e["v"]
    # Two point forces f_a at the points p_a of the body: resultant f, moment m about the origin of V.
    forces = [_symbols("fa"), _symbols("fb")]
    points = [_symbols("pa"), _symbols("pb")]
    f = forces[0] + forces[1]
    moment = points[0].cross(forces[0]) + points[1].cross(forces[1])
    F = printed_value(entry, {"M": moment, "F": f})  # the printed vector (moment, force)
    V = sp.Matrix.vstack(w, v)  # the twist (ω, v) of "2.3.2 V"
    derived = sum((fa.dot(v + w.cross(pa)) for fa, pa in zip(forces, points)), sp.Integer(0))
    return verdict_of(_compare((F.T * V)[0], derived), derived)


@claim
def _base_at_rest(entry: dict) -> Verdict:
    """2.3.2: V_0 = 0, the twist of the fixed base frame."""
    derived = _vee(sp.zeros(4))  # the base pose T_00 = 1 is constant: (T_00⁻¹ Ṫ_00)^∨ = 0
    printed = _side(entry, "rhs", {}) * sp.ones(6, 1)  # the printed 0, as a twist
    return verdict_of(_compare(printed, derived), derived)


@claim
def _base_acceleration(entry: dict) -> Verdict:
    """2.3.2: Vdot_0 = (0, -gravity), the base accelerated against gravity (m/s^2)."""
    model = _planar()
    g = symbol("g")
    printed = _side(entry, "rhs", {"g": sp.Matrix([0, 0, 0, 0, g, 0])})
    derived = spatial.twist((0, 0, 0), -sp.Matrix(model.gravity))
    if not _compare(_euler_lagrange(), _planar_dynamics().tau).equal:
        raise AssertionError("the engine's torques with gravity disagree with Lagrange's equation")
    return verdict_of(_compare(printed, derived), derived)


@claim
def _exponential_step(entry: dict) -> Verdict:
    """2.3.2: T_{i-1,i} = M_i e^{S_i q_i} on the arm of 3.2 (DH table) and on the PUMA of 3.1 (table 3.1)."""
    printed, derived = [], []
    planar = _planar()
    for i, T in enumerate(kinematics.dh_transforms(planar), start=1):
        printed.append(_side(entry, "rhs", _exp_env(planar, i), _EXP))
        derived.append(T)
    puma = loader.load("thesis_puma")
    previous = sp.eye(4)
    for i, (H, A) in enumerate(zip(_home_frames(puma), _base_products(puma)), start=1):
        current = A * H  # pose of frame i from the base-frame table (thesis 3.1.2)
        printed.append(_side(entry, "rhs", _exp_env(puma, i), _EXP))
        derived.append(geo.inverse_transform(previous) * current)
        previous = current
    derived = _tidy(sp.Matrix.vstack(*derived))
    return verdict_of(_compare(sp.Matrix.vstack(*printed), derived), derived)


def _home_frames(model):
    """The home poses of the joint frames in the base frame: products of the local home transforms."""
    out, H = [], sp.eye(4)
    for j in model.joints:
        H = H * sp.Matrix(j.local.home)
        out.append(H)
    return out


def _base_products(model):
    """The products A1, A1 A2, ... of the base-frame joint transforms (thesis 3.1.2)."""
    out, K = [], sp.eye(4)
    for A in kinematics.base_transforms(model):
        K = K * A
        out.append(K)
    return out


def _step_env(i: int) -> dict:
    """Step i (1-based) of the forward recursion on the spatial chain, with correct inputs from the kinematics."""
    kin, model = _chain_kinematics(), _chain()
    prev_V = kin.V[i - 2] if i > 1 else sp.zeros(6, 1)
    prev_Vdot = kin.Vdot[i - 2] if i > 1 else sp.zeros(6, 1)
    return {"T_im1_i": kin.A[i - 1], "V_im1": prev_V, "Vdot_im1": prev_Vdot, "S_i": kin.S[i - 1],
            "qdot_i": model.qd[i - 1], "qddot_i": model.qdd[i - 1], "V_i": kin.V[i - 1]}


def _velocity_product(i: int) -> sp.Matrix:
    """a_i = V̇_i − Ad(T_{i−1,i}⁻¹) V̇_{i−1} − S_i q̈_i, all from the kinematics (no gravity)."""
    e = _step_env(i)
    kin = _chain_kinematics()
    carried = spatial.Ad(geo.inverse_transform(e["T_im1_i"])) * e["Vdot_im1"]
    return kin.Vdot[i - 1] - carried - e["S_i"] * e["qddot_i"]


def _forward_step(derived_of, env_extra=lambda i: {}) -> Check:
    """A step of the forward recursion, printed vs derived, stacked over the links of the spatial chain."""
    def check(entry: dict) -> Verdict:
        n = _chain().dof
        links = range(1, n + 1)
        printed = sp.Matrix.vstack(*[_side(entry, "rhs", {**_step_env(i), **env_extra(i)}) for i in links])
        derived = _tidy(sp.Matrix.vstack(*[derived_of(i) for i in links]))
        return verdict_of(_compare(printed, derived), derived)
    return check


@claim
def _backward_force(entry: dict) -> Verdict:
    """2.3.2: the printed backward step F_i on the spatial chain against the engine's recursion."""
    model, kin, ne = _chain(), _chain_kinematics(), _chain_recursion()
    n = model.dof
    if not _compare(ne.tau, _chain_lagrange_tau()).equal:
        raise AssertionError("the engine's torques disagree with Lagrange's")
    printed, derived = [], []
    for i in range(1, n + 1):
        last = i == n  # F_{n+1} = 0 (no load), T_{n,n+1} the tool frame
        env = {"T_i_ip1": sp.Matrix(model.tool) if last else kin.A[i],
               "F_ip1": sp.zeros(6, 1) if last else ne.F[i], "J_i": ne.J[i - 1], "Vdot_i": ne.Vdot[i - 1], "V_i": ne.V[i - 1]}
        printed.append(_side(entry, "rhs", env))
        derived.append(ne.F[i - 1])
    return verdict_of(
        _compare(sp.Matrix.vstack(*printed), sp.Matrix.vstack(*derived)), sp.Matrix.vstack(*derived))


@claim
def _joint_torque(entry: dict) -> Verdict:
    """2.3.2: tau_i = S_i^T F_i against the torques (N m) or forces (N) of Lagrange's equation."""
    model, ne = _chain(), _chain_recursion()
    kin = _chain_kinematics()
    printed = sp.Matrix([as_matrix(_side(entry, "rhs", {"S_i": kin.S[i], "F_i": ne.F[i]}))[0]
                         for i in range(model.dof)])
    derived = _chain_lagrange_tau()
    return verdict_of(_compare(printed, derived), derived)


# --- 2.3.3 ----------------------------------------------------------------------------

@claim
def _lagrange_equation(entry: dict) -> Verdict:
    """2.3.3 (1): d/dt(dL/dqdot_k) - dL/dq_k on the arm of 3.2 against the Newton-Euler torques (N m)."""
    d = _planar_dynamics()
    model, t = d.model, symbol("t")

    def diff(f, x):  # d/dt: the total time derivative along the motion; otherwise a partial derivative
        if x == t:
            return _ddt(sp.Matrix([f]), model)[0]
        return sp.diff(f, x)

    functions = {"diff": (diff, 2)}
    printed, derived = [], []
    for k in range(model.dof):
        env = {"L": d.T_kin - d.U, "q_k": model.q[k], "qdot_k": model.qd[k], "t": t, "Q_k": d.tau[k]}
        printed.append(_side(entry, "lhs", env, functions))
        derived.append(_side(entry, "rhs", env))
    derived = sp.Matrix(derived)
    return verdict_of(_compare(sp.Matrix(printed), derived), derived)


@claim
def _lagrangian(entry: dict) -> Verdict:
    """2.3.3: L = T - U against the engine's energies (J); with it (1) gives the Newton-Euler torques."""
    d = _planar_dynamics()
    derived = d.T_kin - d.U
    printed = _side(entry, "rhs", {"T_kin": d.T_kin, "U": d.U})
    if not _compare(_euler_lagrange(), d.tau).equal:
        raise AssertionError("Lagrange's equation with L = T - U should give the Newton-Euler torques")
    return verdict_of(_compare(printed, derived), derived)


def _planar_sums(gamma=None):
    """The arm of 3.2, the table of its indexed names (M_ij, Gamma_ijk, ...) and the Sum of 2.3.3."""
    d = _planar_dynamics()
    gamma = _lagrange_christoffel() if gamma is None else gamma
    table = _index_table(d, gamma)
    return d, table, _sum_function(d.model.dof, table)


@claim
def _kinetic_energy(entry: dict) -> Verdict:
    """2.3.3 (2): (1/2) sum M_ij qdot_i qdot_j against the kinetic energy from the link twists (J)."""
    d, table, functions = _planar_sums()
    printed = _side(entry, "rhs", {}, functions)
    derived = d.T_kin
    return verdict_of(_compare(printed, derived), derived)


@claim
def _lagrangian_sum(entry: dict) -> Verdict:
    """2.3.3 (3): the printed sum minus U against T - U (J)."""
    d, table, functions = _planar_sums()
    printed = _side(entry, "rhs", {"U": d.U}, functions)
    derived = d.T_kin - d.U
    return verdict_of(_compare(printed, derived), derived)


@claim
def _equation_of_motion(entry: dict) -> Verdict:
    """2.3.3 (4): the printed sums against the Newton-Euler torques tau_k of the arm of 3.2 (N m)."""
    d, table, functions = _planar_sums()
    n = d.model.dof
    printed, corrected = [], []
    for k in range(1, n + 1):
        lhs = _bind(_side(entry, "lhs", {}, functions), "k", k, table)
        printed.append(lhs)
        fixed = sum((table[f"M_{k}{j}"] * table[f"qddot_{j}"] for j in range(1, n + 1)), sp.Integer(0))
        fixed += sum((table[f"Gamma_{i}{j}{k}"] * table[f"qdot_{i}"] * table[f"qdot_{j}"]
                      for i in range(1, n + 1) for j in range(1, n + 1)), sp.Integer(0)) + table[f"G_{k}"]
        corrected.append(fixed)
    derived = d.tau
    if not _compare(sp.Matrix(corrected), derived).equal:
        raise AssertionError("the corrected (4) should give the Newton-Euler torques")
    return verdict_of(
        _compare(sp.Matrix(printed), derived), derived)


@claim
def _christoffel_symbol(entry: dict) -> Verdict:
    """2.3.3 (5): the printed Gamma_ijk against the symbols obtained from Lagrange's equation."""
    d = _planar_dynamics()
    model, n = d.model, d.model.dof
    ours = _lagrange_christoffel()
    engine = christoffel(d.M, model.q)
    printed, derived = [], []
    for i in range(n):
        for j in range(n):
            for k in range(n):
                idx = {"i": i, "j": j, "k": k}
                env = {f"M_{a}{b}": d.M[idx[a], idx[b]] for a in "ijk" for b in "ijk"}
                env.update({f"q_{a}": model.q[idx[a]] for a in "ijk"})
                printed.append(_side(entry, "rhs", env))
                derived.append(ours[i][j][k])
                if not _compare(engine[i][j][k], ours[i][j][k]).equal:
                    raise AssertionError("derive.dynamics.christoffel disagrees with Lagrange's equation")
    derived = sp.Matrix(derived)
    return verdict_of(
        _compare(sp.Matrix(printed), derived), derived)


@claim
def _gravity_term(entry: dict) -> Verdict:
    """2.3.3: G_k = dU/dq_k against the gravity torques tau(q, 0, 0) of the recursion (N m)."""
    d = _planar_dynamics()
    model = d.model
    printed = sp.Matrix([_side(entry, "rhs", {"U": d.U, "q_k": q}) for q in model.q])
    derived = d.G
    return verdict_of(_compare(printed, derived), derived)


@claim
def _matrix_form(entry: dict) -> Verdict:
    """2.3.3 (6): M qddot + C qdot + G against the torques of Lagrange's equation (N m)."""
    d = _planar_dynamics()
    model = d.model
    env = {"M": d.M, "C": d.C, "G": d.G, "qddot": sp.Matrix(model.qdd), "qdot": sp.Matrix(model.qd),
           "tau": d.lagrange_tau}
    printed = _side(entry, "lhs", env)
    derived = as_matrix(_side(entry, "rhs", env))
    return verdict_of(_compare(printed, derived), derived)


def _last_link() -> SimpleNamespace:
    """The last link of the spatial chain: the external forces on it and its motion, in its own frame."""
    model, kin, ne = _chain(), _chain_kinematics(), _chain_recursion()
    link = model.joints[-1].link
    R = kin.T0[-1][:3, :3]
    weight = link.mass * R.T * sp.Matrix(model.gravity)
    F = ne.F[-1]  # the wrench of the previous link, about the frame origin p
    c = sp.Matrix(link.com)  # centre of mass relative to p
    return SimpleNamespace(
        m=link.mass, c=c, force=_tidy(F[3:, 0] + weight), moment=_tidy(F[:3, 0] + c.cross(weight)),
        I_p=sp.Matrix(link.inertia) - link.mass * geo.skew(c) ** 2, omega=kin.omega[-1],
        omegadot=kin.omegadot[-1], a_p=kin.a_origin[-1], a_c=kin.a_com[-1])


@claim
def _newton_law(entry: dict) -> Verdict:
    """2.3.3 (7): the printed m a_c against the joint force plus the weight on the last link (N, link frame)."""
    b = _last_link()
    printed = _side(entry, "rhs", {"m": b.m, "a_c": b.a_c})
    derived = b.force
    return verdict_of(_compare(printed, derived), derived)


@claim
def _euler_law(entry: dict) -> Verdict:
    """2.3.3 (8): the printed moment about p against the joint wrench and weight on the last link (N m)."""
    b = _last_link()
    env = {"I_p": b.I_p, "omega": b.omega, "omegadot": b.omegadot, "m": b.m, "a_p": b.a_p}
    printed = _side(entry, "rhs", {**env, "r": -b.c})  # r: p relative to the centre of mass, as the text says
    derived = b.moment
    if not _compare(_side(entry, "rhs", {**env, "r": b.c}), derived).equal:
        raise AssertionError("(8) should hold with r the centre of mass relative to p")
    return verdict_of(
        _compare(printed, derived), derived)


# --- the checks ------------------------------------------------------------------------

CHECKS: dict[str, Check] = {
    "2.3 (3)": _inverse_dynamic_model,
    "2.3.1 (1)": _adjoint_definition,
    "2.3.1 example V1": _velocity_change_of_frame,
    "2.3.1 (4) reference": _reference_error(4, "2.3.1 (1)"),
    "2.3.1 (2)": _adjoint_matrix_check,
    "2.3.1 (3)": _dual_adjoint_conjugation,
    "2.3.1 (4)": _dual_adjoint_matrix,
    "2.3.1 Ad* transpose": _dual_is_transpose,
    "2.3.1 example F1": _force_change_of_frame,
    "2.3.1 (5)": _bracket_definition,
    "2.3.1 g, h in se(3)*": text_error(),
    "2.3.1 (6)": _bracket_matrix,
    "2.3.1 (7)": _dual_bracket,
    "2.3.1 (8)": _dual_bracket_matrix,
    "2.3.1 (9)": _exponential_index,
    "2.3.1 (10)": _product_of_transforms,
    "2.3.1 q_i in se(3)": text_error(),
    "2.3.2 (1)": _newton_euler_equation,
    "2.3.2 ad* reference": _reference_error(10, "2.3.1 (7)"),
    "2.3.2 V": _twist_ordering,
    "2.3.2 F": _wrench_ordering,
    "2.3.2 (2)": _spatial_inertia,
    "2.3.2 (14) reference": _reference_error(14, "2.3.2 (1)"),
    "2.3.2 init V0": _base_at_rest,
    "2.3.2 init V0dot": _base_acceleration,
    "2.3.2 init F": not_checkable(),
    "2.3.2 step T": _exponential_step,
    "2.3.2 step V": claim(_forward_step(lambda i: _chain_kinematics().V[i - 1])),
    "2.3.2 step a": claim(_forward_step(_velocity_product)),
    "2.3.2 step a alt": claim(_forward_step(_velocity_product)),
    "2.3.2 step Vdot": claim(_forward_step(lambda i: _chain_kinematics().Vdot[i - 1],
                                           env_extra=lambda i: {"a_i": _chain_recursion().a[i - 1]})),
    "2.3.2 step F": _backward_force,
    "2.3.2 step tau": _joint_torque,
    "2.3.3 (1)": _lagrange_equation,
    "2.3.3 L": _lagrangian,
    "2.3.3 (2)": _kinetic_energy,
    "2.3.3 (3)": _lagrangian_sum,
    "2.3.3 (4)": _equation_of_motion,
    "2.3.3 (5)": _christoffel_symbol,
    "2.3.3 G_k": _gravity_term,
    "2.3.3 (6)": _matrix_form,
    "2.3.3 (7)": _newton_law,
    "2.3.3 (8)": _euler_law,
}
