"""Thesis 3.2.1 and 3.2.2: the dynamics of the 2-DOF planar arm (figure 3.3).

3.2.1 works the Newton–Euler recursion of 2.3.2 in its Lie-group form (Ad, ad,
Ad*, ad*) by hand: the exponential of a joint screw, T_{0,1} and T_{1,2}, the
outward twists V_i, accelerations a_i and V̇_i, the spatial inertias J_i, the
inward wrenches F_i and the joint torques τ_i.  Every printed step is compared
with ``derive.dynamics.newton_euler`` on the model ``thesis_planar2`` (frames: x along the
link, z out of the plane, gravity g along −y; twists ordered (ω, v), wrenches
(moment, force), F_i the wrench of link i − 1 on link i in frame i).  The
general formulas (e^{Sq}, Rodrigues, b, Ad_g, ad_h, J) are checked from the
definitions: an exponential as the solution of dE/dq = E X, E(0) = I; Ad and
ad by conjugation and commutator in se(3); J as the Hessian of the kinetic
energy.

3.2.2 derives the same torques by Lagrange's equations.  The energies are
checked against velocities obtained by differentiating the link positions, and
the torques against ``derive.dynamics.lagrange`` (energies only, no recursion), which
agrees exactly with ``derive.dynamics.newton_euler``.  Lagrange's equation is read as printed, with
L = T − U of ``derive.dynamics.lagrange`` and a ``diff`` for which diff(f, t) is the total
time derivative along the motion (θ_k → ω_k → ε_k) and diff(f, qdot_k),
diff(f, q_k) are partials; it must give the torques of ``derive.dynamics.newton_euler``.

The transcription's θ̇_k, θ̈_k (theta1dot, theta1ddot) are the model's ω_k, ε_k,
as the thesis itself writes (θ̇ = ω, θ̈ = ε); c1, s12, ... are cos θ1,
sin(θ1 + θ2), ...

The words of the verdicts (notes, errata, remarks) are data: ``sections_32.toml``
beside this module, filled with the values these checks compute (:mod:`derive.thesis.prose`).
"""

from __future__ import annotations


import sympy as sp

from derive import kinematics
from derive.algebra import geometry as geo
from derive.algebra import spatial
from derive.algebra.expr import symbol
from derive.algebra.trig import reduce_trig, trig_equal
from derive.dynamics import lagrange as lag
from derive.dynamics.chain import Chain
from derive.dynamics.newton_euler import rnea
from derive.models import loader
from derive.thesis.algebra import FUNCTIONS, NotationError, compare, evaluate, skew
from derive.thesis.check import Verdict, claim, entry_by_id, expect, printed_value, verdict_of
from derive.thesis.shared import per_run


# --- the arm and its Newton–Euler recursion ------------------------------------------

@per_run
def _model():
    """The planar 2R arm of figure 3.3 (model thesis_planar2)."""
    return loader.load("thesis_planar2")


@per_run
def _ne():
    """The engine's Newton-Euler recursion (derive.dynamics.newton_euler.rnea) on the arm."""
    return rnea(_model())


@per_run
def _lagrangian():
    """The engine's Lagrange derivation on the arm (energies T, U in J, torques in N m)."""
    return lag.lagrange(_model())


def _J(i: int) -> sp.Matrix:
    """Spatial inertia of link i (1-based) in its joint frame, from the model's link data."""
    return spatial.link_inertia(_model().joints[i - 1].link)


def _V0dot() -> sp.Matrix:
    """The recursion's base acceleration: −gravity, i.e. the base accelerated upwards by g."""
    return spatial.twist((0, 0, 0), -sp.Matrix(_model().gravity))


@per_run
def _env() -> dict:
    """The thesis's names for this arm: c1, s12, θ̇ = ω, θ̈ = ε, and the recursion's values."""
    m, ne = _model(), _ne()
    (th1, th2), (w1, w2), (e1, e2) = m.q, m.qd, m.qdd
    return {
        "c1": sp.cos(th1), "s1": sp.sin(th1), "c2": sp.cos(th2), "s2": sp.sin(th2),
        "c12": sp.cos(th1 + th2), "s12": sp.sin(th1 + th2),
        "theta1dot": w1, "theta2dot": w2, "theta1ddot": e1, "theta2ddot": e2,
        "M1": sp.Matrix(m.joints[0].local.home), "M2": sp.Matrix(m.joints[1].local.home),
        "S1": ne.S[0], "S2": ne.S[1], "T_01": ne.T[0], "T_12": ne.T[1],
        "T_23": sp.Matrix(m.tool),  # frame 3 = the tool; it only multiplies F3 = 0
        "V0": sp.zeros(6, 1), "V1": ne.V[0], "V2": ne.V[1], "a_1": ne.a[0], "a_2": ne.a[1],
        "V0dot": _V0dot(), "V1dot": ne.Vdot[0], "V2dot": ne.Vdot[1],
        "J1": _J(1), "J2": _J(2), "F2": ne.F[1], "F3": sp.zeros(6, 1),
    }


# --- exponentials, hats and block matrices -------------------------------------------

def _axis_angle(w: sp.Matrix, known=()):
    """Split the angular part of S q into (unit axis, signed angle).

    ``known`` lists (unit axis u, angle t) pairs recognised when w = u t exactly;
    otherwise the axis must be a constant direction (w = c u with u numeric).
    """
    for u, t in known:
        if (w - u * t).expand() == sp.zeros(3, 1):
            return u, t
    c = next(x for x in w if x != 0)
    u = w / c
    if not all(x.is_number for x in u):
        raise NotationError(f"exp: {list(w)} is not a constant axis times an angle")
    n = sp.sqrt(sum(x**2 for x in u))
    return u / n, c * n


def _exp(M, known=()):
    """exp of S q (6-vector), [S] q (4x4) or [w] q (3x3), by the engine's closed forms.

    Unlike ``algebra.matrix_exp`` it keeps the sign of a real angle (no |q|),
    so exact comparisons stay exact.
    """
    if not isinstance(M, sp.MatrixBase):
        return sp.exp(M)
    M = sp.Matrix(M)
    if M.shape == (6, 1):
        w, v = M[:3, 0], M[3:, 0]
    elif M.shape == (4, 4):
        w, v = _vee3(M[:3, :3]), M[:3, 3]
    elif M.shape == (3, 3):
        w, v = _vee3(M), None
    else:
        raise NotationError("exp of a matrix that is neither a twist nor in se(3) or so(3)")
    if all(x == 0 for x in w):
        return sp.eye(3) if v is None else geo.translation(v)
    axis, angle = _axis_angle(w, known)
    if v is None:
        return geo.exp_rotation(axis, angle)
    return geo.exp_twist(axis, (v / angle).applyfunc(sp.cancel), angle)


def _functions(known=()) -> dict:
    """The notation call exp for this section: e^{S q} and exp([w] q) by the engine's closed forms."""
    return {"exp": (lambda M: _exp(M, known), 1)}


def _vee3(W: sp.Matrix) -> sp.Matrix:
    """The 3-vector w of a 3x3 antisymmetric matrix [w]."""
    return sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])


def _hat(S: sp.Matrix) -> sp.Matrix:
    """[S] = [[ [w], v ], [0, 0]] in se(3) for a twist S = (w, v)."""
    return skew(sp.Matrix(S))


def _vee(X: sp.Matrix) -> sp.Matrix:
    """The twist (w, v) of a 4x4 matrix of se(3)."""
    return sp.Matrix([*_vee3(X[:3, :3]), *X[:3, 3]])


def _operator_matrix(op) -> sp.Matrix:
    """The 6x6 matrix of a linear map of twists given on se(3): column k is op([e_k])^∨."""
    return sp.Matrix.hstack(*(_vee(op(_hat(sp.eye(6)[:, k]))) for k in range(6)))


def _is_exponential(E: sp.Matrix, X: sp.Matrix, q) -> bool:
    """E(q) = exp(X q): E solves dE/dq = E X with E(0) = I (the linear ODE has one solution)."""
    return (compare(E.diff(q), E * X).equal
            and compare(E.xreplace({q: 0}), sp.eye(E.rows)).equal)


# --- a general joint screw: S = (w, v), w a unit axis -----------------------------------

@per_run
def _screw():
    """A general unit axis w (spherical angles), a general v and the joint variable q."""
    al, be = symbol("alpha_S"), symbol("beta_S")
    w = sp.Matrix([sp.sin(al) * sp.cos(be), sp.sin(al) * sp.sin(be), sp.cos(al)])
    v = sp.Matrix([symbol("v_Sx"), symbol("v_Sy"), symbol("v_Sz")])
    return w, v, symbol("q")


def _screw_env() -> dict:
    """Names of the general screw: omega_S (unit axis), v_S, the joint variable q, I (3x3)."""
    w, v, q = _screw()
    return {"omega_S": w, "v_S": v, "q": q, "I": sp.eye(3)}


@per_run
def _screw_exponentials() -> tuple[sp.Matrix, sp.Matrix]:
    """The engine's e^{Sq} and exp([w]q) for the general screw, proved to be the exponentials."""
    w, v, q = _screw()
    E, R = geo.exp_twist(w, v, q), geo.exp_rotation(w, q)
    if not (_is_exponential(E, _hat(spatial.twist(w, v)), q) and _is_exponential(R, geo.skew(w), q)):
        raise AssertionError("the engine's closed-form exponential does not solve dE/dq = E X")
    return E, R


def _twist_order(entry):
    """S = (w_S, v_S): a twist ordered (angular, linear) as in derive.algebra.spatial."""
    w, v, _ = _screw()
    ours = spatial.twist(w, v)
    return verdict_of(compare(printed_value(entry, _screw_env()), ours), ours)


def _screw_matrix(entry):
    """The printed exponent [S] in se(3) of the general screw S = (w_S, v_S), joint variable q."""
    w, v, _ = _screw()
    X = printed_value(entry, _screw_env())
    ours = _hat(spatial.twist(w, v))
    _screw_exponentials()  # proves that exp_twist is exp([S] q)
    return verdict_of(compare(X, ours), ours)


def _exponential_blocks(entry):
    """e^{S q} = [[exp([w_S] q), b], [0, 1]] against the engine's exp_twist (4x4, frame of the joint)."""
    w, _, q = _screw()
    E, _ = _screw_exponentials()
    env = {**_screw_env(), "b": E[:3, 3]}  # b: the translation, printed in the next formula
    printed = printed_value(entry, env, _functions(known=((w, q),)))
    return verdict_of(compare(printed, E), E)


def _rodrigues_formula(entry):
    """exp([w_S] q) by Rodrigues' formula (3x3), w_S a general unit axis, q in rad."""
    w, _, q = _screw()
    _, R = _screw_exponentials()
    _, rhs = printed_value(entry, _screw_env(), _functions(known=((w, q),)))
    if not _is_exponential(rhs, geo.skew(w), q):
        raise AssertionError("Rodrigues' formula failed the exponential test")
    return verdict_of(compare(rhs, R), R)


def _exponential_translation(entry):
    """b, the translation of e^{S q} (3-vector), printed without its parentheses."""
    E, _ = _screw_exponentials()
    rhs, tail = entry["rhs"], "*v_S"
    try:
        evaluate(rhs, _screw_env())
    except NotationError:
        pass
    else:
        raise AssertionError("the printed b was expected not to be well-formed")
    assert rhs.endswith(tail)
    grouped = evaluate(f"({rhs[:-len(tail)]}){tail}", _screw_env())
    if not compare(grouped, E[:3, 3]).equal:
        raise AssertionError("b with the parentheses restored disagrees with exp_twist")
    return Verdict("mismatch", E[:3, 3], method="claim")


# --- Ad, ad and the spatial inertia from their definitions -------------------------------

def _adjoint_matrix(entry):
    """Ad_g (6x6, twists (w, v)) for g = (R, b), against the conjugation g [V] g^-1 in se(3)."""
    R = geo.rpy_matrix(symbol("roll"), symbol("pitch"), symbol("yaw"))
    b = sp.Matrix([symbol("bx"), symbol("by"), symbol("bz")])
    G = geo.homogeneous(R, b)
    ours = _operator_matrix(lambda h: G * h * geo.inverse_transform(G))
    printed = printed_value(entry, {"R": R, "b": b})
    return verdict_of(compare(printed, ours), ours)


def _twist_h() -> tuple[sp.Matrix, sp.Matrix]:
    """A general twist h = (omega_h, v_h), as its two 3-vectors."""
    w = sp.Matrix([symbol(f"omega_h{c}") for c in "xyz"])
    v = sp.Matrix([symbol(f"v_h{c}") for c in "xyz"])
    return w, v


def _ad_by_commutator() -> sp.Matrix:
    """The 6x6 matrix of x -> [h][x] - [x][h] for the general twist h (twists (w, v))."""
    w, v = _twist_h()
    H = _hat(spatial.twist(w, v))
    return _operator_matrix(lambda X: H * X - X * H)


def _bracket_matrix(entry):
    """ad_h (6x6) for h = (w_h, v_h), against the commutator [h][x] - [x][h] in se(3)."""
    w, v = _twist_h()
    ours = _ad_by_commutator()
    printed = printed_value(entry, {"omega_h": w, "v_h": v})
    return verdict_of(compare(printed, ours), ours)


def _dual_bracket_matrix(entry):
    """ad*_h (6x6, wrenches (moment, force)), against the transpose of the commutator's matrix."""
    w, v = _twist_h()
    ours = _ad_by_commutator().T
    printed = printed_value(entry, {"omega_h": w, "v_h": v})
    return verdict_of(compare(printed, ours), ours)


def _spatial_inertia(entry):
    """J (6x6) of a body of mass m, centroidal inertia I, centre of mass at r, from its kinetic energy."""
    m = symbol("m")
    r = sp.Matrix([symbol(f"r{c}") for c in "xyz"])
    names = ("I_xx", "I_xy", "I_xz", "I_yy", "I_yz", "I_zz")
    Ixx, Ixy, Ixz, Iyy, Iyz, Izz = (symbol(n) for n in names)
    Ic = sp.Matrix([[Ixx, Ixy, Ixz], [Ixy, Iyy, Iyz], [Ixz, Iyz, Izz]])
    V = sp.Matrix([symbol(f"V{k}") for k in range(6)])
    w, v = V[:3, 0], V[3:, 0]
    vc = v + w.cross(r)  # velocity of the centre of mass
    energy = m * vc.dot(vc) / 2 + (w.T * Ic * w)[0] / 2
    ours = sp.hessian(energy, list(V))
    printed = printed_value(entry, {"I": Ic, "m": m, "r": r})
    return verdict_of(compare(printed, ours), ours)


def _dual_operators(entry):
    """Ad*, ad* as the duals of Ad, ad under the pairing F^T V: their matrices are the transposes."""
    R = geo.rpy_matrix(symbol("roll"), symbol("pitch"), symbol("yaw"))
    G_inv = geo.inverse_transform(geo.homogeneous(R, [symbol("bx"), symbol("by"), symbol("bz")]))
    V = sp.Matrix([symbol(f"V{k}") for k in range(6)])
    F = sp.Matrix([symbol(f"F{k}") for k in range(6)])
    x = sp.Matrix([symbol(f"x{k}") for k in range(6)])
    # the dual is defined by <op* F, x> = <F, op x>; the engine's Ad_star, ad_star must satisfy it
    pairing = sp.Matrix([(spatial.Ad_star(G_inv) * F).dot(x) - F.dot(spatial.Ad(G_inv) * x),
                         (spatial.ad_star(V) * F).dot(x) - F.dot(spatial.ad(V) * x)])
    if not compare(pairing, sp.zeros(2, 1)).equal:
        raise AssertionError("derive.algebra.spatial's dual operators are not the duals")
    ours = sp.Matrix.vstack(spatial.Ad(G_inv).T, spatial.ad(V).T)
    mine = sp.Matrix.vstack(spatial.Ad_star(G_inv), spatial.ad_star(V))
    return verdict_of(compare(mine, ours), ours)


# --- 3.2.1 on the arm -----------------------------------------------------------------

def _ne_expect(derived, env=None):
    """Check: the printed value, read with the recursion's names (``_env``), equals ``derived()``."""
    return expect(derived, env or _env, _functions())


def _S(i: int) -> sp.Matrix:
    """The joint screw S_i (6-vector, frame i) of joint i, 1-based, as the recursion uses it."""
    return _ne().S[i - 1]


def _pose_of_frame_2(entry):
    """T_{0,2} = T_{0,1} T_{1,2}, and where the end effector is (the text calls T_{0,2} its position)."""
    m = _model()
    frame2, tool = kinematics.frames(m)[1], sp.Matrix(m.tool)
    L2 = symbol("L2")
    if tool != geo.translation([L2, 0, 0]):
        raise AssertionError("the tool of thesis_planar2 was expected to be L2 along x2")
    effector = kinematics.fk(m)
    if not compare(effector, frame2 * tool).equal:
        raise AssertionError("derive.kinematics.fk was expected to be frames()[1] * tool")
    if not compare(effector[:, 3], frame2 * sp.Matrix([L2, 0, 0, 1])).equal:
        raise AssertionError("the end effector was expected at T_{0,2} (L2, 0, 0, 1)^T")
    (th1, th2), L1 = m.q, symbol("L1")
    tip = sp.Matrix([L1 * sp.cos(th1) + L2 * sp.cos(th1 + th2), L1 * sp.sin(th1) + L2 * sp.sin(th1 + th2), 0])
    if not compare(effector[:3, 3], tip).equal or compare(effector[:3, 3], frame2[:3, 3]).equal:
        raise AssertionError("the end effector was expected at (L1 c1 + L2 c12, L1 s1 + L2 s12, 0), "
                             "away from the origin of frame 2")
    return _ne_expect(lambda: kinematics.dh_fk(m))(entry)


def _joint_screw_part(part: slice):
    """A part of the joint screw (w_S, v_S or all of S): the same for both joints of the model."""
    def check(entry):
        value = printed_value(entry, _env())
        both = sp.Matrix.vstack(_S(1)[part, 0], _S(2)[part, 0])
        return verdict_of(compare(sp.Matrix.vstack(value, value), both), _S(1)[part, 0])
    return check


def _screw_rotation_block(i: int):
    """[w_S i] (3x3), the rotation block of the se(3) matrix [S_i] of joint i (v_S = 0)."""
    def check(entry):
        ours = geo.skew(_S(i)[:3, 0])
        # the 4x4 [S_i] is [[ours, 0], [0, 0]] since v_S = 0
        assert _hat(_S(i))[:3, 3] == sp.zeros(3, 1) and _hat(_S(i))[:3, :3] == ours
        return verdict_of(compare(printed_value(entry, _env()), ours), ours)
    return check


def _base_at_rest(entry):
    """V_0 = 0 (6-vector): the twist of the fixed base frame."""
    # the base frame is fixed: T_00 = I, so its twist (T^-1 dT/dt)^v vanishes
    T00 = sp.eye(4)
    ours = _vee(geo.inverse_transform(T00) * T00.diff(symbol("t")))
    _, rhs = printed_value(entry, _env())
    return verdict_of(compare(rhs * sp.ones(6, 1), ours), ours)


def _no_end_effector_wrench(entry):
    """F_3 = 0 (6-vector): no wrench on the end effector, the recursion's default."""
    ours = sp.zeros(6, 1)
    _, rhs = printed_value(entry, _env())
    with_load = rnea(_model(), f_ext=ours).tau
    if not compare(with_load, _ne().tau).equal:
        raise AssertionError("a zero end-effector wrench changed the torques")
    return verdict_of(compare(rhs * sp.ones(6, 1), ours), ours)


def _base_wrench_components(entry):
    """F_1 (frame 1) as (0, 0, tau1, f1x, f1y, 0): the wrench of the base on link 1."""
    ne = _ne()
    env = {**_env(), "tau1": ne.tau[0], "f1x": ne.F[0][3], "f1y": ne.F[0][4]}
    return verdict_of(compare(printed_value(entry, env), ne.F[0]), ne.F[0])



def _wrench_carried_to_frame_1(entry):
    """The printed step for a general wrench F2 of link 2 (the error is in the operator on F2)."""
    ne, X_star = _ne(), Chain.of(_model()).X_star[1]  # Ad*_{T_{1,2}^-1}: frame 2 wrenches into frame 1
    F2 = sp.Matrix([symbol(f"F2_{k}") for k in range(6)])
    _, rhs = printed_value(entry, {**_env(), "F2": F2}, _functions())
    ours = ne.F[0] + X_star * (F2 - ne.F[1])  # derive.dynamics.newton_euler's F1 if link 2 exerted the wrench F2
    difference = (rhs - ours).applyfunc(reduce_trig)
    return verdict_of(compare(difference, sp.zeros(6, 1)), ours)


# --- 3.2.2: energies and Lagrange's equations ------------------------------------------

class _Covector:
    """T(v) of a column vector v in a scalar formula: T(v) * u is the number v . u."""

    _op_priority = 30.0  # above SymPy objects, so that scalar * T(v) comes here

    def __init__(self, v: sp.Matrix):
        self.v = sp.Matrix(v)

    def __mul__(self, other):
        if isinstance(other, sp.MatrixBase) and other.shape == self.v.shape:
            return self.v.dot(other)
        if isinstance(other, sp.MatrixBase):
            raise NotationError("T(v) times a matrix of another shape")
        return _Covector(self.v * sp.sympify(other))

    def __rmul__(self, other):
        if isinstance(other, sp.MatrixBase):
            raise NotationError("a matrix times T(v)")
        return _Covector(self.v * sp.sympify(other))


def _scalar_transpose(M):
    """T(M) of 3.2.2: a covector for a column (so that T(v) u is the number v . u), else the transpose."""
    if isinstance(M, sp.MatrixBase) and M.shape[1] == 1:
        return _Covector(M)
    return FUNCTIONS["T"][0](M)


def _rates(expr, n_deriv: int = 1):
    """Time derivative of a function of q along the motion (q̇ = ω, q̈ = ε)."""
    m = _model()
    out = expr
    for _ in range(n_deriv):
        out = sum((out.diff(x) * xd for x, xd in zip((*m.q, *m.qd), (*m.qd, *m.qdd))),
                  sp.zeros(*out.shape) if isinstance(out, sp.MatrixBase) else sp.Integer(0))
    return out


def _com(i: int) -> sp.Matrix:
    """Position of the centre of mass of link i in the base frame."""
    link = _model().joints[i - 1].link
    return (kinematics.frames(_model())[i - 1] * sp.Matrix([*link.com, 1]))[:3, 0]


def _spin(i: int) -> sp.Expr:
    """Angular velocity of link i about z, from its rotation: (Rdot R^T)_{21}."""
    R = kinematics.frames(_model())[i - 1][:3, :3]
    return sp.expand((_rates(R) * R.T)[1, 0])


@per_run
def _kinetic(i: int) -> sp.Expr:
    """Kinetic energy of link i, V_i^T J_i V_i / 2 with the twist of derive.dynamics.newton_euler."""
    V = _ne().V[i - 1]
    return sp.expand((V.T * _J(i) * V)[0] / 2)


def _potential(i: int) -> sp.Expr:
    """Potential energy of link i, -m_i g^T p_Gi."""
    m = _model()
    return -m.joints[i - 1].link.mass * sp.Matrix(m.gravity).dot(_com(i))


def _koenig_kinetic_energy(entry):
    """T_i = m_i |v_Gi|^2 / 2 + Izz_i w_i^2 / 2 (Koenig, planar link) against V_i^T J_i V_i / 2, i = 1, 2 (J)."""
    ours, printed = [], []
    for i in (1, 2):
        link = _model().joints[i - 1].link
        env = {"m_i": link.mass, "v_Gi": _rates(_com(i)), "w_i_Gi": _spin(i), "w_i": _spin(i),
               "Izz_i": sp.Matrix(link.inertia)[2, 2]}
        _, rhs = printed_value(entry, env, {"T": (_scalar_transpose, 1)})
        printed.append(rhs)
        ours.append(_kinetic(i))
    ours = sp.Matrix(ours)
    return verdict_of(compare(sp.Matrix(printed), ours), ours)


def _velocity_of_G2_wording(entry):
    """A text error: the printed v_G2^T v_G2 is the squared norm of the first derivative."""
    m = _model()
    p = _com(2)[:2, 0]
    velocity, acceleration = _rates(p), _rates(p, 2)
    following = entry_by_id("3.2.2 v_G2^T v_G2")
    _, printed = printed_value(following, _env())
    if not trig_equal(printed, velocity.dot(velocity)):
        raise AssertionError("the printed v_G2^T v_G2 (next entry) was expected to be the squared speed")
    # at rest with eps1 = 1 the printed expression vanishes, the squared acceleration does not
    point = {s: 1 for s in m.parameters} | {s: 0 for s in (*m.q, *m.qd)} | {m.qdd[0]: 1, m.qdd[1]: 0}
    excess = sp.expand(acceleration.dot(acceleration) - printed)
    at_point = excess.xreplace(point)
    if at_point == 0:
        raise AssertionError("the squared acceleration of G2 was expected to differ from the printed expression")
    shown = ", ".join(f"{s} = {v}" for s, v in point.items())
    return Verdict("mismatch", method="claim", category="text", values={"excess": at_point, "point": shown})


def _energy_env() -> dict:
    """The recursion's names with the per-link energies T1, T2, U1, U2 (J) and v_G2 (m/s)."""
    return {**_env(), "T1": _kinetic(1), "T2": _kinetic(2), "U1": _potential(1), "U2": _potential(2),
            "v_G2": _rates(_com(2))}


_TIME = symbol("t")


def _lagrange_diff(f, x):
    """The notation's diff in Lagrange's equation: d/dt along the motion, or a partial derivative.

    diff(f, t) is the total time derivative of a function of (theta_k, omega_k) by the chain
    rule theta_k -> omega_k -> epsilon_k; diff(f, qdot_k), diff(f, q_k) are the partials,
    with q_k and qdot_k independent variables.
    """
    if isinstance(f, sp.MatrixBase):
        raise NotationError("diff of a matrix in Lagrange's equation")
    if x == _TIME:
        if f.has(*_model().qdd):
            raise NotationError("d/dt of a function of the accelerations")
        return _rates(f)
    if not isinstance(x, sp.Symbol):
        raise NotationError(f"diff with respect to {x}, not a variable")
    return sp.diff(f, x)


def _lagrange_env(k: int) -> dict:
    """Link k of 3.2.2: q_k = theta_k, qdot_k = omega_k, L = T - U of derive.dynamics.lagrange, t the time."""
    m, lagr = _model(), _lagrangian()
    return {"L": lagr.T - lagr.U, "q_k": m.q[k - 1], "qdot_k": m.qd[k - 1], "t": _TIME}


def _lagrange_equation(entry):
    """Lagrange's equation for k = 1, 2 (L = T - U, d/dt along the motion) against tau_k (N m)."""
    lhs, rhs = [], []
    for k in (1, 2):
        env = {**_lagrange_env(k), "Q_k": _ne().tau[k - 1]}  # Q_k = tau_k, entry '3.2.2 Q_k'
        left, right = printed_value(entry, env, {"diff": (_lagrange_diff, 2)})
        lhs.append(left)
        rhs.append(right)
    lhs, rhs = sp.Matrix(lhs), sp.Matrix(rhs)
    return verdict_of(compare(lhs, rhs), _ne().tau)


def _generalised_force(entry):
    """Q_k = tau_k for k = 1, 2: the generalised force of a joint angle is the joint torque (N m)."""
    lhs, rhs = [], []
    for k in (1, 2):
        # Q_k: the generalised force of Lagrange's equations (derive.dynamics.lagrange, M q'' + C q' + G
        # from the energies); tau_k: the joint torque S_k^T F_k of the recursion (derive.dynamics.newton_euler)
        env = {"Q_k": _lagrangian().tau[k - 1], "tau_k": _ne().tau[k - 1]}
        left, right = printed_value(entry, env)
        lhs.append(left)
        rhs.append(right)
    lhs, rhs = sp.Matrix(lhs), sp.Matrix(rhs)
    return verdict_of(compare(lhs, rhs), _ne().tau)


def _lagrange_tau(i: int):
    """tau_i of derive.dynamics.lagrange, as a thunk for expect (N m)."""
    return lambda: _lagrangian().tau[i - 1]


def _naming_env() -> dict:
    """The names of the rates in 3.2.2, from the model: q_k = theta_k and both dots are its rate."""
    env = {}
    for k, (q, qd) in enumerate(zip(_model().q, _model().qd), start=1):
        env |= {f"q{k}": q, f"q{k}dot": qd, f"{q.name}dot": qd}
    return env


def _rate_names(entry):
    """q_kdot = theta_kdot = omega_k: the names of the rate of joint k agree with the model's.

    The dotted names are bound to the model's rate of the joint variable (q_k = theta_k); a
    bare name such as omega1 is read as itself, so it must be the model's name for that rate.
    """
    m = _model()
    lhs, rhs = printed_value(entry, _naming_env())
    if lhs not in m.qd:
        raise NotationError(f"{entry['lhs']!r} is not the rate of a joint of the model")
    k = m.qd.index(lhs) + 1
    cmp = compare(rhs, lhs)
    values = {"k": k, "angle": m.q[k - 1], "rate": m.qd[k - 1], "angles": ", ".join(map(str, m.q)),
              "rates": ", ".join(map(str, m.qd))}
    if cmp.equal:
        return Verdict("match", lhs, method="model", values=values)
    return verdict_of(cmp, lhs, values)


# --- the checks ------------------------------------------------------------------------


CHECKS = {
    # e^{Sq} and the general formulas
    "3.2.1 S": claim(_twist_order),
    "3.2.1 e^{Sq} exponent": claim(_screw_matrix),
    "3.2.1 e^{Sq}": claim(_exponential_blocks),
    "3.2.1 exp([omega]q)": claim(_rodrigues_formula),
    "3.2.1 b": claim(_exponential_translation),
    "3.2.1 v_S": claim(_joint_screw_part(slice(3, 6))),
    "3.2.1 omega_S": claim(_joint_screw_part(slice(0, 3))),
    "3.2.1 S_i": claim(_joint_screw_part(slice(0, 6))),
    "3.2.1 S1": _ne_expect(lambda: _S(1)),
    "3.2.1 [S1]": claim(_screw_rotation_block(1)),
    "3.2.1 S2": _ne_expect(lambda: _S(2)),
    "3.2.1 [S2]": claim(_screw_rotation_block(2)),
    # transforms
    "3.2.1 T_{0,1} def": _ne_expect(lambda: _ne().T[0]),
    "3.2.1 M1": _ne_expect(lambda: sp.Matrix(_model().joints[0].local.home)),
    "3.2.1 T_{0,1}": _ne_expect(lambda: _ne().T[0]),
    "3.2.1 T_{1,2} def": _ne_expect(lambda: _ne().T[1]),
    "3.2.1 M2": _ne_expect(lambda: sp.Matrix(_model().joints[1].local.home)),
    "3.2.1 T_{1,2}": _ne_expect(lambda: _ne().T[1]),
    "3.2.1 T_{0,2}": claim(_pose_of_frame_2),
    # outward recursion
    "3.2.1 Ad_g": claim(_adjoint_matrix),
    "3.2.1 V1 def": _ne_expect(lambda: _ne().V[0]),
    "3.2.1 V1": _ne_expect(lambda: _ne().V[0]),
    "3.2.1 V2 def": _ne_expect(lambda: _ne().V[1]),
    "3.2.1 V2": _ne_expect(lambda: _ne().V[1]),
    "3.2.1 ad_h": claim(_bracket_matrix),
    "3.2.1 a1 def": _ne_expect(lambda: _ne().a[0]),
    "3.2.1 V0": claim(_base_at_rest),
    "3.2.1 a1": _ne_expect(lambda: _ne().a[0]),
    "3.2.1 V1dot def": _ne_expect(lambda: _ne().Vdot[0]),
    "3.2.1 V0dot": _ne_expect(_V0dot),
    "3.2.1 V1dot": _ne_expect(lambda: _ne().Vdot[0]),
    "3.2.1 ad_{S2 theta2dot}": _ne_expect(lambda: spatial.ad(_S(2) * _model().qd[1])),
    "3.2.1 a2 def": _ne_expect(lambda: _ne().a[1]),
    "3.2.1 a2": _ne_expect(lambda: _ne().a[1]),
    "3.2.1 V2dot def": _ne_expect(lambda: _ne().Vdot[1]),
    "3.2.1 V2dot": _ne_expect(lambda: _ne().Vdot[1]),
    # inward recursion
    "3.2.1 J": claim(_spatial_inertia),
    "3.2.1 dual operators": claim(_dual_operators),
    "3.2.1 J1": _ne_expect(lambda: _J(1)),
    "3.2.1 J2": _ne_expect(lambda: _J(2)),
    "3.2.1 F2 def": _ne_expect(lambda: _ne().F[1]),
    "3.2.1 F3": claim(_no_end_effector_wrench),
    "3.2.1 ad*_h": claim(_dual_bracket_matrix),
    "3.2.1 ad*_{V2}": _ne_expect(lambda: spatial.ad_star(_ne().V[1])),
    "3.2.1 F2": _ne_expect(lambda: _ne().F[1]),
    "3.2.1 tau2 def": _ne_expect(lambda: _ne().tau[1]),
    "3.2.1 tau2 after F2": _ne_expect(lambda: _ne().tau[1]),
    "3.2.1 F1 def": claim(_wrench_carried_to_frame_1),
    "3.2.1 Ad*_{T1,2}": _ne_expect(lambda: spatial.Ad_star(geo.inverse_transform(_ne().T[1]))),
    "3.2.1 ad*_{V1}": _ne_expect(lambda: spatial.ad_star(_ne().V[0])),
    "3.2.1 F1": claim(_base_wrench_components),
    "tau1": _ne_expect(lambda: _ne().tau[0]),
    "f1x": _ne_expect(lambda: _ne().F[0][3]),
    "f1y": _ne_expect(lambda: _ne().F[0][4]),
    "tau2": _ne_expect(lambda: _ne().tau[1]),
    "f2x": _ne_expect(lambda: _ne().F[1][3]),
    "f2y": _ne_expect(lambda: _ne().F[1][4]),
    # 3.2.2
    "3.2.2 q1": _ne_expect(lambda: _model().q[0]),
    "3.2.2 q1dot": claim(_rate_names),
    "3.2.2 theta1dot": claim(_rate_names),
    "3.2.2 q2": _ne_expect(lambda: _model().q[1]),
    "3.2.2 q2dot": claim(_rate_names),
    "3.2.2 theta2dot": claim(_rate_names),
    "3.2.2 Q_k": claim(_generalised_force),
    "3.2.2 Lagrange equation": claim(_lagrange_equation),
    "3.2.2 T_i": claim(_koenig_kinetic_energy),
    "3.2.2 T1": _ne_expect(lambda: _kinetic(1)),
    "3.2.2 OG2": _ne_expect(lambda: _com(2)[:2, 0]),
    "3.2.2 vG2 derivative": claim(_velocity_of_G2_wording),
    "3.2.2 v_G2^T v_G2": _ne_expect(lambda: _rates(_com(2)).dot(_rates(_com(2))), env=_energy_env),
    "3.2.2 T2": _ne_expect(lambda: _kinetic(2)),
    "3.2.2 U1": _ne_expect(lambda: _potential(1)),
    "3.2.2 U2": _ne_expect(lambda: _potential(2)),
    "3.2.2 L": _ne_expect(lambda: _lagrangian().T - _lagrangian().U, env=_energy_env),
    "3.2.2 tau1": _ne_expect(_lagrange_tau(1)),
    "3.2.2 tau2": _ne_expect(_lagrange_tau(2)),
}
