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
"""

from __future__ import annotations

import re
from types import SimpleNamespace

import sympy as sp

from derive.algebra import geometry as geo
from derive import kinematics
from derive.dynamics import lagrange
from derive.models import loader
from derive.algebra import spatial
from derive.dynamics import christoffel, coriolis_matrix, gravity_vector, mass_matrix
from derive.algebra.expr import symbol
from derive.dynamics.newton_euler import rnea
from derive.algebra.trig import reduce_trig
from derive.thesis.algebra import Comparison, NotationError, as_matrix, compare, evaluate, skew, vec
from derive.thesis.check import (Check, claim, entry_by_id, load_entries, not_checkable, per_run, printed_value,
                                 text_error, Verdict, verdict_of)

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


_RUN_NOTE = (
    "The three references of 2.3.1–2.3.2 that do not fit, \"(4)\" for 2.3.1 (1), \"(10)\" for 2.3.1 (7) "
    "and \"(14)\" for 2.3.2 (1), are all explained by one continuous numbering: 2.2.1 prints (1)–(2), "
    "2.2.2 none and 2.3 prints (3), continuing them; numbered on from there, 2.3.1 (1)–(10) would be "
    "(4)–(13) and 2.3.2 (1) would be (14). The references seem to keep the numbers of such a version of the "
    "text, while the equations of 2.3.1 and 2.3.2 were renumbered from (1).")


def _reference_error(number: int, meant: str, derived: str, explanation: str, consequence: str) -> Check:
    """A cross-reference "(number)" that, in the continuous numbering, is the equation ``meant``."""
    def check(entry: dict) -> Verdict:
        if f"({number})" not in entry["printed"]:
            raise NotationError(f"{entry['id']!r}: the printed text does not refer to ({number})")
        run = _continuous_numbering()
        if run.get(number) != meant:
            raise AssertionError(f"({number}) of the continuous numbering is {run.get(number)}, not {meant}")
        difference = f"refers to ({number}) for {meant} (its number {number} in a continuous numbering)"
        return Verdict("mismatch", derived, difference, f"{explanation} {_RUN_NOTE}", consequence, "claim",
                       category="text")
    return check


# --- the chains --------------------------------------------------------------------

_SPATIAL_CHAIN = """
id = "spatial3"
title = "Spatial 3-joint chain (two crossed revolute axes and a slider)"
parameters = ["l1", "l2", "m1", "m2", "m3", "c1", "c2", "c3", "Ia", "Ib", "Ic", "g"]
gravity = [0, 0, "-g"]

[[joints]]
name = "J1"
type = "revolute"
local = { axis = [0, 0, 1], xyz = [0, 0, 0] }
link = { mass = "m1", com = [0, "c1", 0], inertia = { ixx = "Ib", izz = "Ia" } }

[[joints]]
name = "J2"
type = "revolute"
local = { axis = [1, 0, 0], xyz = [0, "l1", 0] }
link = { mass = "m2", com = [0, "c2", "c3"], inertia = { ixx = "Ib", iyy = "Ic", izz = "Ia" } }

[[joints]]
name = "J3"
type = "prismatic"
local = { axis = [0, 1, 0], xyz = [0, "l2", 0] }
link = { mass = "m3", com = ["c1", 0, 0], inertia = { izz = "Ic" } }
"""


@per_run
def _chain():
    return loader.load_model_text(_SPATIAL_CHAIN, "sections_23:spatial3")


@per_run
def _planar():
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
    if sorted(printed) == sorted(needed):
        return Verdict("match", derived, method="claim", explanation=(
            "The printed arguments q, q̇, q̈, f_e are those the inverse dynamics depends on: the engine's "
            "recursion for the planar arm of 3.2 with a symbolic end-effector wrench f_e returns torques that "
            "depend on them (and on the arm's constant parameters) only, and on each of them."))
    return Verdict("mismatch", derived, f"printed f({', '.join(printed)})", explanation=(
        f"The torques of the inverse dynamics (the engine's recursion for the arm of 3.2 with an end-effector "
        f"wrench f_e) depend on {', '.join(needed)}; the printed model lists {', '.join(printed)}."),
        consequence="The argument list of the inverse dynamic model is incomplete or too long.", method="claim")


# --- 2.3.1 ----------------------------------------------------------------------------

def _twist_env() -> dict:
    P = _pose()
    return {"G": P.G, "T_12": P.G, "R": P.R, "b": P.b,
            "omega_h": _symbols("wh"), "v_h": _symbols("vh"),
            "omega_g": _symbols("wg"), "v_g": _symbols("vg"),
            "omega_hstar": _symbols("mh"), "v_hstar": _symbols("fh")}


def _twist(name: str) -> sp.Matrix:
    env = _twist_env()
    return sp.Matrix.vstack(env[f"omega_{name}"], env[f"v_{name}"])


@claim
def _adjoint_definition(entry: dict) -> Verdict:
    h = _twist("h")
    env = {**_twist_env(), "h": _hat(h)}
    printed = _side(entry, "rhs", env)
    derived = _hat(spatial.Ad(_pose().G) * h)
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The definition, with h a 4×4 matrix of se(3): G h G⁻¹ is again in se(3) and is the matrix of the "
        "twist Ad(G) h of the engine (derive.algebra.spatial.Ad), so (1) and the 6×6 form (2) agree."))


@claim
def _velocity_change_of_frame(entry: dict) -> Verdict:
    P = _pose()
    w2, v2 = _symbols("w2"), _symbols("v2")
    V2 = sp.Matrix.vstack(w2, v2)
    printed = _side(entry, "rhs", {**_twist_env(), "V2": V2})
    # The velocity field of the twist, written in M_2, seen in M_1: the angular velocity turns
    # with R; v_1 is the velocity of the material point at the origin of M_1 (at -Rᵀb in M_2).
    origin_of_1_in_2 = -P.R.T * P.b
    derived = _tidy(sp.Matrix.vstack(P.R * w2, P.R * (v2 + w2.cross(origin_of_1_in_2))))
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "Checked against the change of frame of a velocity field: ω_1 = R ω_2 and v_1, the velocity of the "
        "point at the origin of M_1, is R (v_2 + ω_2 × (−Rᵀ b)) = R v_2 + [b] R ω_2; this is Ad_{T_12} V_2 "
        "with the matrix (2)."))


@claim
def _adjoint_matrix_check(entry: dict) -> Verdict:
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_Ad_from_definition() * _twist("h"))
    engine = spatial.Ad(_pose().G) * _twist("h")
    if not _compare(derived, engine).equal:
        raise AssertionError("derive.algebra.spatial.Ad disagrees with the definition G h G^-1")
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The 6×6 matrix of h ↦ G h G⁻¹ on twists ordered (ω, v), computed from the definition (1); the "
        "engine's derive.algebra.spatial.Ad is the same matrix."))


@claim
def _dual_adjoint_conjugation(entry: dict) -> Verdict:
    F = _twist("hstar")
    printed = _wrench_of(_side(entry, "rhs", {**_twist_env(), "hstar": _wrench_matrix(F)}))
    derived = _tidy(_Ad_from_definition().T * F)
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The thesis does not say how a wrench h* = (m, f) is written as a 4×4 matrix. Written as a matrix "
        "paired with the twists by the trace, ⟨h*, x⟩ = tr(h* x̂) = m·ω + f·v, the conjugation G⁻¹ h* G is "
        "exactly the dual of (1): tr(h* G x̂ G⁻¹) = tr(G⁻¹ h* G x̂), and its wrench is Ad_Gᵀ h*, the form "
        "(4). (Identifying (m, f) with the matrix [[f], m; 0 0] of se(3), through the Klein form, gives the "
        "same map.)"))


@claim
def _dual_adjoint_matrix(entry: dict) -> Verdict:
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_Ad_from_definition().T * _twist("hstar"))
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The dual of Ad_G for the pairing m·ω + f·v, ⟨Ad*_G h*, x⟩ = ⟨h*, Ad_G x⟩, has the matrix Ad_Gᵀ "
        "(computed here from the definition (1)); it equals derive.algebra.spatial.Ad_star. Ad*_G carries wrenches "
        "the opposite way to Ad_G: from the frame G maps into, to the frame G maps from."))


@claim
def _dual_is_transpose(entry: dict) -> Verdict:
    env = _twist_env()
    printed_Ad = _block_matrix(entry_by_id("2.3.1 (2)"), env, times=False)
    printed_dual = _block_matrix(entry_by_id("2.3.1 (4)"), env, times=False)
    return verdict_of(_compare(printed_dual, printed_Ad.T), printed_Ad.T, match_note=(
        "The matrix of (4) is the transpose of that of (2), for the same G; and both are right (see (2) and "
        "(4)): with twists ordered (ω, v), wrenches (moment, force) and the pairing m·ω + f·v, the dual of "
        "Ad_G has the matrix Ad_Gᵀ. It follows that Ad*_G carries wrenches in the opposite direction to "
        "Ad_G: the wrench analogue of V_1 = Ad_{T_12}(V_2) is F_1 = Ad*_{T_12⁻¹}(F_2) (see the example that "
        "follows)."))


@claim
def _force_change_of_frame(entry: dict) -> Verdict:
    P = _pose()
    m2, f2 = _symbols("mo2"), _symbols("fo2")
    printed = _side(entry, "rhs", {**_twist_env(), "F2": sp.Matrix.vstack(m2, f2)})
    # A force system written in M_2 (moment m_2 about the origin of M_2, resultant f_2), seen in M_1:
    # the resultant turns with R, the moment about the origin of M_1 gains b × f_1.
    f1 = P.R * f2
    derived = _tidy(sp.Matrix.vstack(P.R * m2 + P.b.cross(f1), f1))
    return verdict_of(
        _compare(printed, derived), derived,
        explanation=(
            "The example prints F_1 = Ad*_{T_12}(F_2). With T_12 = (R, b) mapping M_2 to M_1 (the example of "
            "V_1 just before) and Ad*_G the transpose of Ad_G as (4) defines it, Ad*_{T_12} gives (Rᵀ m_2 − "
            "Rᵀ[b] f_2, Rᵀ f_2): that maps wrenches written in M_1 into M_2. The change of frame of a force "
            "system (resultant R f_2, moment about the origin of M_1 equal to R m_2 + b × R f_2) is "
            "F_1 = Ad*_{T_12⁻¹}(F_2) = (Ad_{T_12⁻¹})ᵀ F_2; the same follows from the invariance of power, "
            "F_1ᵀ V_1 = F_2ᵀ V_2 with V_1 = Ad_{T_12} V_2."),
        consequence=(
            "The same missing inverse recurs in the backward recursion of 2.3.2. The worked example of 3.2.1 "
            "states Ad*_{T_{i,i+1}⁻¹} = (Ad_{T_{i,i+1}⁻¹})ᵀ, and the matrix it prints under the label "
            "Ad*_{T_12} is (Ad_{T_12⁻¹})ᵀ, so its torques are not affected."))


@claim
def _bracket_definition(entry: dict) -> Verdict:
    g, h = _twist("g"), _twist("h")
    printed = _side(entry, "rhs", {"g": _hat(g), "h": _hat(h)})
    derived = _hat(spatial.ad(g) * h)
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "gh − hg of the 4×4 matrices of se(3) is the matrix of the twist ad(g) h of the engine "
        "(derive.algebra.spatial.ad). Remark: the left-hand side is printed ad_g without its argument (ad_g(h) = "
        "[g, h] is meant, as (6) writes it). (The sentence after (5), g, h ∈ se(3)*, is its own entry.)"))


@claim
def _bracket_matrix(entry: dict) -> Verdict:
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_ad_from_definition(_twist("g")) * _twist("h"))
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The 6×6 matrix of h ↦ gh − hg on twists (ω, v), computed from the definition (5); the engine's "
        "derive.algebra.spatial.ad is the same matrix."))


@claim
def _dual_bracket(entry: dict) -> Verdict:
    g, F = _twist("g"), _twist("hstar")
    printed = _wrench_of(_side(entry, "rhs", {"g": _hat(g), "hstar": _wrench_matrix(F)}))
    derived = _ad_from_definition(g).T * F
    return verdict_of(
        _compare(printed, derived), derived,
        explanation=(
            "Equation (7) prints ad*_g(h*) = gh* − h*g. The dual of ad_g, defined like Ad* by "
            "⟨ad*_g h*, x⟩ = ⟨h*, ad_g x⟩, is h* ↦ h*g − gh* = −[g, h*] when a wrench is a 4×4 matrix paired "
            "with twists by the trace (the reading under which (3) is the dual of (1)): tr(h* (gx − xg)) = "
            "tr((h*g − gh*) x). It is also the derivative of (3), d/dt (e^{−tg} h* e^{tg}) at t = 0. Its "
            "matrix is ad_gᵀ, which is (8); the printed (7) is the negative of (8). (The Klein-form reading "
            "of a wrench as [[f], m; 0 0] gives the same sign.)"),
        consequence=(
            "Only this formula is affected: the matrix form (8), the Newton–Euler equation (1) of 2.3.2 and "
            "the worked example of 3.2.1 all use ad*_g = ad_gᵀ."))


@claim
def _dual_bracket_matrix(entry: dict) -> Verdict:
    printed = _block_matrix(entry, _twist_env())
    derived = _tidy(_ad_from_definition(_twist("g")).T * _twist("hstar"))
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The dual of ad_g for the pairing m·ω + f·v has the matrix ad_gᵀ (from the definition (5)); it "
        "equals derive.algebra.spatial.ad_star, the form the recursion of 2.3.2 needs (see 2.3.2 (1))."))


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
    model = _planar()
    dh = kinematics.dh_transforms(model)
    printed = _side(entry, "rhs", _exp_env(model, 1), _EXP)  # M_1 e^{S_1 q_1}, printed as T_{1,2}
    derived = dh[1]  # T_{1,2}, from the DH table of the arm
    cmp = _compare(printed, derived)
    if not _compare(printed, dh[0]).equal:
        raise AssertionError("M_1 e^{S_1 q_1} should be T_{0,1} of the DH table")
    return verdict_of(
        cmp, derived,
        explanation=(
            "Equation (9) prints T_{i,i+1} = M_i e^{S_i q_i}, while the sentence before it introduces T_{i−1,i} "
            "and M_i is the transformation between links i − 1 and i. M_i e^{S_i q_i} is T_{i−1,i}: for the "
            "arm of 3.2 (M_1 = I, M_2 = Tx(L1), S = (0, 0, 1, 0, 0, 0)), M_1 e^{S_1 θ1} equals T_{0,1} of its "
            "Denavit–Hartenberg table, not T_{1,2}. The formula should read T_{i−1,i} = M_i e^{S_i q_i}."),
        consequence=(
            "An index typo: the algorithm of 2.3.2 and the example of 3.2.1 use T_{i−1,i} = M_i e^{S_i q_i}."))


@claim
def _product_of_transforms(entry: dict) -> Verdict:
    A = _chain_kinematics().A
    T03 = _chain_kinematics().T0[2]
    env = {"T_i_j": T03, "T_i_ip1": A[0], "T_i_ip2": A[0] * A[1], "dots": sp.eye(4), "T_jm1_j": A[2]}
    printed = _side(entry, "rhs", env)
    derived = T03
    if not _compare(A[0] * A[1] * A[2], derived).equal:
        raise AssertionError("T_{0,3} should be T_{0,1} T_{1,2} T_{2,3}")
    return verdict_of(
        _compare(printed, derived), derived,
        explanation=(
            "Equation (10) prints the second factor as T_{i,i+2}. The composition of successive transforms "
            "is T_{i,j} = T_{i,i+1} T_{i+1,i+2} … T_{j−1,j}; read as printed, for i = 0 and j = 3 (the "
            "ellipsis empty) it gives T_{0,1} T_{0,2} T_{2,3} = T_{0,1} T_{0,1} T_{1,2} T_{2,3}, which is not "
            "the pose T_{0,3} of the forward kinematics of a three-joint chain."),
        consequence="An index typo: the example of 3.2.1 composes T_{0,2} = T_{0,1} T_{1,2} correctly.")


# --- 2.3.2 ----------------------------------------------------------------------------

def _body_env() -> dict:
    """A rigid body: mass m, inertia I about its centre of mass, r the centre of mass in the body frame."""
    I = sp.Matrix(3, 3, lambda a, b: symbol(f"I{min(a, b) + 1}{max(a, b) + 1}"))
    return {"m": symbol("m"), "I": I, "r": _symbols("r"), "omega": _symbols("w"), "v": _symbols("v"),
            "omegadot": _symbols("wd"), "vdot": _symbols("vd")}


@claim
def _spatial_inertia(entry: dict) -> Verdict:
    e = _body_env()
    printed = _block_matrix(entry, e)
    V = sp.Matrix.vstack(e["omega"], e["v"])
    v_com = e["v"] + e["omega"].cross(e["r"])
    energy = (e["m"] * v_com.dot(v_com) + (e["omega"].T * e["I"] * e["omega"])[0]) / 2
    derived = sp.hessian(energy, list(V))  # the kinetic energy is ½ Vᵀ J V
    if not _compare(derived, spatial.spatial_inertia(e["m"], e["r"], e["I"])).equal:
        raise AssertionError("derive.algebra.spatial.spatial_inertia disagrees with the kinetic energy")
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "J is the matrix of the kinetic energy ½ Vᵀ J V = ½ m |v + ω × r|² + ½ ωᵀ I ω of a body whose centre "
        "of mass is at r from the origin of V (the point where the load is applied) and whose inertia about "
        "the centre of mass is I; the block m stands for m·1. derive.algebra.spatial.spatial_inertia is the same."))


@claim
def _newton_euler_equation(entry: dict) -> Verdict:
    e = _body_env()
    w, v, wd, vd, r, m, I = (e[k] for k in ("omega", "v", "omegadot", "vdot", "r", "m", "I"))
    env = {"J": spatial.spatial_inertia(m, r, I), "V": sp.Matrix.vstack(w, v), "Vdot": sp.Matrix.vstack(wd, vd)}
    printed = _side(entry, "rhs", env)
    # Newton and Euler in the body frame: the centre of mass accelerates by a_c, the moment about
    # the centre of mass is I ω̇ + ω × I ω, moved to the origin of the frame by r × f.
    a_c = vd + w.cross(v) + wd.cross(r) + w.cross(w.cross(r))
    f = m * a_c
    derived = sp.Matrix.vstack(I * wd + w.cross(I * w) + r.cross(f), f)
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "Checked against Newton's and Euler's laws for a body with V = (ω, v) in a body frame whose origin "
        "is the load point and V̇ the derivative of its components: f = m a_c with a_c = v̇ + ω × v + ω̇ × r "
        "+ ω × (ω × r), moment about the origin I ω̇ + ω × I ω + r × f. It holds with ad*_V = ad_Vᵀ, the form "
        "(8) (not the printed (7))."))


@claim
def _twist_ordering(entry: dict) -> Verdict:
    e = _body_env()
    w, v, r, m, I = (e[k] for k in ("omega", "v", "r", "m", "I"))
    V = printed_value(entry, {"omega": w, "v": v})  # the printed vector, in its printed order
    J = spatial.spatial_inertia(m, r, I)  # = J of (2) (see that check), rows and columns ordered (ω, v)
    v_com = v + w.cross(r)
    derived = (m * v_com.dot(v_com) + (w.T * I * w)[0]) / 2  # kinetic energy, centre of mass at r
    return verdict_of(_compare((V.T * J * V)[0] / 2, derived), derived, match_note=(
        "With V as printed, (ω, v): ω the angular velocity and v the velocity of the origin of V, ½ Vᵀ J V "
        "with J of (2) is the kinetic energy ½ m |v + ω × r|² + ½ ωᵀ I ω of the body (centre of mass at r "
        "from the origin); with the order (v, ω) it is not. (6) and the Ad of 2.3.1 use the same order."))


@claim
def _wrench_ordering(entry: dict) -> Verdict:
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
    return verdict_of(_compare((F.T * V)[0], derived), derived, match_note=(
        "With F as printed, (M, F): the moment M about the origin of V and the resultant F, Fᵀ V = M·ω + F·v "
        "is the power Σ f_a · (v + ω × p_a) of the forces f_a applied at the points p_a of a body moving with "
        "the twist V = (ω, v); with the order (F, M) it is not. This is the pairing that makes Ad* the "
        "transpose of Ad in 2.3.1 ((4), (8) use the same order). The printed F for both the wrench and its "
        "force is only a clash of letters."))


@claim
def _base_at_rest(entry: dict) -> Verdict:
    derived = _vee(sp.zeros(4))  # the base pose T_00 = 1 is constant: (T_00⁻¹ Ṫ_00)^∨ = 0
    printed = _side(entry, "rhs", {}) * sp.ones(6, 1)  # the printed 0, as a twist
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The base frame is fixed, so its twist is zero; the engine starts its recursion from V_0 = 0."))


@claim
def _base_acceleration(entry: dict) -> Verdict:
    model = _planar()
    g = symbol("g")
    printed = _side(entry, "rhs", {"g": sp.Matrix([0, 0, 0, 0, g, 0])})
    derived = spatial.twist((0, 0, 0), -sp.Matrix(model.gravity))
    if not _compare(_euler_lagrange(), _planar_dynamics().tau).equal:
        raise AssertionError("the engine's torques with gravity disagree with Lagrange's equation")
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "Here g is the 6-vector the example of 3.2.1 uses, (0, 0, 0, 0, g, 0) for gravity g along −y: the base "
        "is given the acceleration opposite to gravity, so that every link feels its weight. That is the "
        "engine's V̇_0 = (0, −g⃗), and its torques, gravity included, equal those of Lagrange's equation."))


@claim
def _exponential_step(entry: dict) -> Verdict:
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
    return verdict_of(_compare(sp.Matrix.vstack(*printed), derived), derived, match_note=(
        "Checked on the arm of 3.2 against its Denavit–Hartenberg table, and on the PUMA of 3.1 against its "
        "base-frame table (T_{i−1,i} = T_{0,i−1}⁻¹ T_{0,i} with T_{0,i} = K_i H_i, the displacement of 3.1.2 "
        "applied to the home pose)."))


def _home_frames(model):
    out, H = [], sp.eye(4)
    for j in model.joints:
        H = H * sp.Matrix(j.local.home)
        out.append(H)
    return out


def _base_products(model):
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


def _forward_step(derived_of, note: str, env_extra=lambda i: {}) -> Check:
    """A step of the forward recursion, printed vs derived, stacked over the links of the spatial chain."""
    def check(entry: dict) -> Verdict:
        n = _chain().dof
        links = range(1, n + 1)
        printed = sp.Matrix.vstack(*[_side(entry, "rhs", {**_step_env(i), **env_extra(i)}) for i in links])
        derived = _tidy(sp.Matrix.vstack(*[derived_of(i) for i in links]))
        return verdict_of(_compare(printed, derived), derived, match_note=note)
    return check


@claim
def _backward_force(entry: dict) -> Verdict:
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
        _compare(sp.Matrix.vstack(*printed), sp.Matrix.vstack(*derived)), sp.Matrix.vstack(*derived),
        explanation=(
            "The backward step prints F_i = Ad*_{T_{i,i+1}}(F_{i+1}) + … . F_{i+1}, the wrench on link i + 1, "
            "is written in frame i + 1 and must be carried into frame i, which is Ad*_{T_{i,i+1}⁻¹} = "
            "(Ad_{T_{i,i+1}⁻¹})ᵀ, as in the recursion of [11] (after Park, Bobrow and Ploen) that the thesis "
            "cites for its algorithm, and as the thesis itself writes in 3.2.1, Ad*_{T_{i,i+1}⁻¹} = "
            "(Ad_{T_{i,i+1}⁻¹})ᵀ; "
            "Ad*_{T_{i,i+1}} = (Ad_{T_{i,i+1}})ᵀ carries wrenches the other way (see the example F_1 of 2.3.1). "
            "On a spatial three-joint chain, with every other input correct, the printed step gives wrenches "
            "F_1, F_2 different from those of the recursion whose torques τ_i = S_iᵀ F_i equal the torques of "
            "Lagrange's equation. On the arm of 3.2 it would give the moment of the force f_2 of F_2 about "
            "joint 1 as −L1 f_2y instead of L1 (s2 f_2x + c2 f_2y), and so a wrong τ_1."),
        consequence=(
            "The worked example of 3.2.1 writes Ad*_{T_{i,i+1}⁻¹} = (Ad_{T_{i,i+1}⁻¹})ᵀ and multiplies F_2 by "
            "the matrix (Ad_{T_12⁻¹})ᵀ (under the label Ad*_{T_12}), so its F_1, τ_1 and τ_2 are not affected."))


@claim
def _joint_torque(entry: dict) -> Verdict:
    model, ne = _chain(), _chain_recursion()
    kin = _chain_kinematics()
    printed = sp.Matrix([as_matrix(_side(entry, "rhs", {"S_i": kin.S[i], "F_i": ne.F[i]}))[0]
                         for i in range(model.dof)])
    derived = _chain_lagrange_tau()
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "With the wrenches of the (corrected) backward recursion, S_iᵀ F_i equals the torque or force of "
        "Lagrange's equation for every joint of the spatial chain, the slider included (S = (0, a) picks the "
        "force along its axis)."))


# --- 2.3.3 ----------------------------------------------------------------------------

@claim
def _lagrange_equation(entry: dict) -> Verdict:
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
    return verdict_of(_compare(sp.Matrix(printed), derived), derived, match_note=(
        "For the arm of 3.2, the printed left-hand side d/dt(∂L/∂q̇_k) − ∂L/∂q_k, with L = T − U (the energies "
        "of derive.dynamics.lagrange, from the link twists and the heights of the centres of mass) and d/dt the total "
        "time derivative along the motion, equals the Newton–Euler torques Q_k = τ_k, k = 1, 2."))


@claim
def _lagrangian(entry: dict) -> Verdict:
    d = _planar_dynamics()
    derived = d.T_kin - d.U
    printed = _side(entry, "rhs", {"T_kin": d.T_kin, "U": d.U})
    if not _compare(_euler_lagrange(), d.tau).equal:
        raise AssertionError("Lagrange's equation with L = T - U should give the Newton-Euler torques")
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "The definition L = T − U; with it, Lagrange's equation (1) gives the Newton–Euler torques of the "
        "arm of 3.2, gravity terms included (with T + U their sign would flip)."))


def _planar_sums(gamma=None):
    d = _planar_dynamics()
    gamma = _lagrange_christoffel() if gamma is None else gamma
    table = _index_table(d, gamma)
    return d, table, _sum_function(d.model.dof, table)


@claim
def _kinetic_energy(entry: dict) -> Verdict:
    d, table, functions = _planar_sums()
    printed = _side(entry, "rhs", {}, functions)
    derived = d.T_kin
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "For the arm of 3.2: ½ Σ_i Σ_j M_ij q̇_i q̇_j with M from the Newton–Euler recursion equals the kinetic "
        "energy ½ Σ V_iᵀ J_i V_i of the links computed from their twists. Remark: the sentence after (2) "
        "writes M_ij ∈ R^{n×n} for the mass matrix; M = (M_ij) ∈ R^{n×n} is meant, its entries M_ij being "
        "scalars."))


@claim
def _lagrangian_sum(entry: dict) -> Verdict:
    d, table, functions = _planar_sums()
    printed = _side(entry, "rhs", {"U": d.U}, functions)
    derived = d.T_kin - d.U
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "For the arm of 3.2: the printed sum, with M from the Newton–Euler recursion, minus U, is T − U with "
        "T from the link twists."))


@claim
def _equation_of_motion(entry: dict) -> Verdict:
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
        _compare(sp.Matrix(printed), derived), derived,
        explanation=(
            "The first sum of (4) is printed Σ_{i=1}^n M_kj(q) q̈_j: its index is i while its summand depends "
            "on j, so read literally it is n M_kj q̈_j with j unbound. It must be Σ_{j=1}^n M_kj q̈_j (row k of "
            "M q̈, as (6) writes it). With that sum, the Christoffel symbols obtained from Lagrange's equation "
            "and G_k = ∂U/∂q_k, (4) gives the Newton–Euler torques of the arm of 3.2 exactly."),
        consequence=(
            "A typo in the summation index; the matrix form (6) and the torques of 3.2.2 are unaffected."))


@claim
def _christoffel_symbol(entry: dict) -> Verdict:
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
        _compare(sp.Matrix(printed), derived), derived,
        explanation=(
            "Equation (5) prints the last term as +∂M_ij/∂q_k. Substituting T = ½ q̇ᵀ M q̇ into Lagrange's "
            "equation gives the velocity terms Σ_i Σ_j (∂M_kj/∂q_i − ½ ∂M_ij/∂q_k) q̇_i q̇_j, whose symmetric "
            "coefficients are Γ_ijk = ½ (∂M_kj/∂q_i + ∂M_ki/∂q_j − ∂M_ij/∂q_k): the last term has a minus sign. "
            "The printed Γ_ijk exceeds the true one by ∂M_ij/∂q_k. For the arm of 3.2 (M depends on θ2 only) "
            "this changes the symbols with k = 2: the printed Γ_112 is −m2 a2 L1 sin θ2 instead of "
            "+m2 a2 L1 sin θ2, which reverses the centrifugal torque m2 a2 L1 s2 ω1² of τ2, and the printed "
            "Γ_122 = Γ_212 are −m2 a2 L1 sin θ2 where the true value is 0, which adds a spurious "
            "−2 m2 a2 L1 s2 ω1 ω2 to τ2 (τ1, with k = 1, is unaffected)."),
        consequence=(
            "The torques of 3.2.2 are obtained by differentiating the Lagrangian directly, not through (5), so "
            "they are not affected (τ2 carries + m2 a2 L1 s2 ω1² and no ω1 ω2 term)."))


@claim
def _gravity_term(entry: dict) -> Verdict:
    d = _planar_dynamics()
    model = d.model
    printed = sp.Matrix([_side(entry, "rhs", {"U": d.U, "q_k": q}) for q in model.q])
    derived = d.G
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "For the arm of 3.2, ∂U/∂q_k of the potential energy of derive.dynamics.lagrange equals the gravity torques "
        "G(q) = τ(q, 0, 0) of the Newton–Euler recursion."))


@claim
def _matrix_form(entry: dict) -> Verdict:
    d = _planar_dynamics()
    model = d.model
    env = {"M": d.M, "C": d.C, "G": d.G, "qddot": sp.Matrix(model.qdd), "qdot": sp.Matrix(model.qd),
           "tau": d.lagrange_tau}
    printed = _side(entry, "lhs", env)
    derived = as_matrix(_side(entry, "rhs", env))
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "For the arm of 3.2: M, C (of the Christoffel symbols, C_kj = Σ_i Γ_ijk q̇_i) and G from the "
        "Newton–Euler recursion give M q̈ + C q̇ + G equal to the torques of Lagrange's equation."))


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
    b = _last_link()
    printed = _side(entry, "rhs", {"m": b.m, "a_c": b.a_c})
    derived = b.force
    return verdict_of(_compare(printed, derived), derived, match_note=(
        "For the last link of the spatial chain: the joint force of the Newton–Euler recursion plus the weight "
        "equals m a_c, with a_c the second derivative of the position of the centre of mass from the forward "
        "kinematics (all in the link frame)."))


@claim
def _euler_law(entry: dict) -> Verdict:
    b = _last_link()
    env = {"I_p": b.I_p, "omega": b.omega, "omegadot": b.omegadot, "m": b.m, "a_p": b.a_p}
    printed = _side(entry, "rhs", {**env, "r": -b.c})  # r: p relative to the centre of mass, as the text says
    derived = b.moment
    if not _compare(_side(entry, "rhs", {**env, "r": b.c}), derived).equal:
        raise AssertionError("(8) should hold with r the centre of mass relative to p")
    return verdict_of(
        _compare(printed, derived), derived,
        explanation=(
            "The text defines r as the position vector of the point p relative to the centre of mass. For a "
            "point p of the link, ΣM_p = I_p ω̇ + ω × I_p ω + ρ × m a_p holds with ρ the position of the centre "
            "of mass relative to p, the opposite vector; with r as defined, the last term must be −r × m a_p. "
            "Checked on the last link of a spatial chain, p the origin of its frame: the moment about p of the "
            "joint wrench and of the weight equals (8) with ρ, and differs from it with r = p − c."),
        consequence=(
            "Either the definition of r or the sign of its term is reversed; (8) is not used in the "
            "applications of chapter 3, which use the Lie-group recursion and Lagrange's equations."))


# --- the checks ------------------------------------------------------------------------

CHECKS: dict[str, Check] = {
    "2.3 (3)": _inverse_dynamic_model,
    "2.3.1 (1)": _adjoint_definition,
    "2.3.1 example V1": _velocity_change_of_frame,
    "2.3.1 (4) reference": _reference_error(
        4, "2.3.1 (1)", "equation (1) of 2.3.1",
        explanation=(
            "The sentence says that h is written as a 4×4 matrix in equation (4). It is in equation (1), "
            "Ad_G(h) = G h G⁻¹, that h is a 4×4 matrix of se(3); equation (4) of 2.3.1 is the 6-vector form of "
            "Ad*, and it comes after the sentence."),
        consequence="A wrong cross-reference; the formulas (1) and (2) it links are both right."),
    "2.3.1 (2)": _adjoint_matrix_check,
    "2.3.1 (3)": _dual_adjoint_conjugation,
    "2.3.1 (4)": _dual_adjoint_matrix,
    "2.3.1 Ad* transpose": _dual_is_transpose,
    "2.3.1 example F1": _force_change_of_frame,
    "2.3.1 (5)": _bracket_definition,
    "2.3.1 g, h in se(3)*": text_error(
        "g, h ∈ se(3) (twists)", "g, h ∈ se(3)* printed for g, h ∈ se(3)",
        explanation=(
            "The sentence after (5) says g, h ∈ se(3)*. The bracket ad_g(h) = [g, h] = gh − hg acts on se(3), "
            "the twists (ω, v) written as 4×4 matrices [[ω], v; 0 0]: its 6-vector form (6) is written with "
            "ω_g, v_g, ω_h, v_h, and gh − hg of two such matrices is the matrix of ad_g h of (6) (checked with "
            "(5) and (6)). se(3)* is the space of the wrenches (moment, force), on which ad*_g acts, as (7) and "
            "(8) write with h*; the text itself places velocities in se(3) and forces in se(3)* at the start "
            "of 2.3.1."),
        consequence="A slip of wording; (5) and (6) are right for g, h ∈ se(3), and (7)–(8) for h* ∈ se(3)*."),
    "2.3.1 (6)": _bracket_matrix,
    "2.3.1 (7)": _dual_bracket,
    "2.3.1 (8)": _dual_bracket_matrix,
    "2.3.1 (9)": _exponential_index,
    "2.3.1 (10)": _product_of_transforms,
    "2.3.1 q_i in se(3)": text_error(
        "q_i ∈ ℝ (a joint angle or a joint displacement)", "q_i ∈ se(3) printed for q_i ∈ ℝ (S_i ∈ se(3))",
        explanation=(
            "The text says q_i ∈ se(3). The joint coordinate q_i is a real number, the angle of a revolute "
            "joint or the displacement of a prismatic one, measured from the zero position; the joint screw "
            "S_i is the element of se(3), and the product S_i q_i ∈ se(3) is what (9) exponentiates. In 3.2.1 "
            "q_i = θ_i, and S_i q̇_i and τ_i = S_iᵀ F_i in 2.3.2 treat q_i as a scalar."),
        consequence="A slip of wording (repeated in the next paragraph); no formula treats q_i otherwise."),
    "2.3.2 (1)": _newton_euler_equation,
    "2.3.2 ad* reference": _reference_error(
        10, "2.3.1 (7)", "equation (7) of 2.3.1 (with its matrix form (8))",
        explanation=(
            "The text says ad* is defined in (10). In 2.3.1, ad* is defined by (7) and its matrix form (8); "
            "equation (10) of 2.3.1 is the product of transformations T_{i,j}."),
        consequence="A wrong cross-reference; the operator meant, ad_Vᵀ of (8), is the right one for (1)."),
    "2.3.2 V": _twist_ordering,
    "2.3.2 F": _wrench_ordering,
    "2.3.2 (2)": _spatial_inertia,
    "2.3.2 (14) reference": _reference_error(
        14, "2.3.2 (1)", "equation (1) of 2.3.2",
        explanation=(
            "The sentence after (2) begins \"Dans (14)\", but 2.3.2 has only the equations (1) and (2). It "
            "describes the Newton–Euler equation (1), F = J V̇ − ad*_V(J V), with J of (2): the load may be "
            "applied at any point of the body, at r from its centre of mass (the load point is "
            "the origin of V)."),
        consequence="A wrong cross-reference; (1) and (2) are right."),
    "2.3.2 init V0": _base_at_rest,
    "2.3.2 init V0dot": _base_acceleration,
    "2.3.2 init F": not_checkable(
        "An input of the algorithm (the wrench at the end effector, zero when no load acts), not a relation "
        "to check."),
    "2.3.2 step T": _exponential_step,
    "2.3.2 step V": claim(_forward_step(
        lambda i: _chain_kinematics().V[i - 1],
        "On the spatial chain, fed with the correct V_{i−1}, the step gives the body twist V_i obtained by "
        "differentiating the forward kinematics, for every link.")),
    "2.3.2 step a": claim(_forward_step(
        _velocity_product,
        "On the spatial chain: −ad_{S_i q̇_i}(Ad_{T_{i−1,i}⁻¹} V_{i−1}) is the velocity-product term "
        "V̇_i − Ad_{T_{i−1,i}⁻¹} V̇_{i−1} − S_i q̈_i of the time derivatives of the link twists from the "
        "forward kinematics.")),
    "2.3.2 step a alt": claim(_forward_step(
        _velocity_product,
        "The same term written with V_i: equal, since ad_{S_i q̇_i}(S_i q̇_i) = 0; checked on the spatial "
        "chain as the first form.")),
    "2.3.2 step Vdot": claim(_forward_step(
        lambda i: _chain_kinematics().Vdot[i - 1],
        "On the spatial chain without gravity (V̇_0 = 0), fed with the correct V̇_{i−1} and the engine's a_i, "
        "the step gives the time derivative of the body twist V_i from the forward kinematics.",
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
