"""Recursive Newton–Euler: one recursion, in two arrangements of its motion quantities.

The recursion (thesis algorithm 2.3.2; Featherstone's RNEA) runs on a prepared
:class:`~derive.dynamics.chain.Chain`.  Frames are the joint frames; twists and
wrenches are 6×1, angular part first (V = (ω, v), F = (moment n, force f)).

Outward, i = 1 … n: the motion of link i − 1 is carried into the home frame of
joint i (where the rotor of joint i sits, spinning at k_r q̇_i), then across
the joint's own motion, and joint i's rate and acceleration are added.
Body wrench: what link i needs to move so, from its spatial inertia J_i.
Inward, i = n … 1::

    F_i = (body wrench of link i) + the wrench of link i + 1 and of the rotor of joint i + 1,
          carried into frame i;   F_{n+1} = the wrench the end effector exerts on its environment
    τ_i = S_iᵀ F_i + k_r S_rᵀ F_rotor,i

Gravity enters as the acceleration −g of the base (V̇_0 = (0, −g)).  The
arrangements are the same physics, frames and results (proved equal in the tests):

- :data:`LIE_GROUP`, the thesis's Ad/ad/ad* form (algorithm 2.3.2)::

      V_i  = Ad(T_{i−1,i}⁻¹) V_{i−1} + S_i q̇_i,    a_i = −ad(S_i q̇_i) V_i
      V̇_i = Ad(T_{i−1,i}⁻¹) V̇_{i−1} + S_i q̈_i + a_i
      body wrench J_i V̇_i − ad*(V_i)(J_i V_i)

  It also has the bilinear form B(q̇, q̇_r) of the velocity terms (``qd_right``), whose
  polarisation gives the Christoffel Coriolis matrix; C and the joint forces are emitted by it.
- :data:`CLASSICAL`, Luh–Walker–Paul in the "customised" form of Khalil–Kleinfinger:
  ω, ω̇ and the classical acceleration of each frame origin, so the linear velocity is
  never formed; with U = [ω̇] + [ω]²::

      a_i = Rᵀ (a_{i−1} + U_{i−1} t_i),   ω_i = Rᵀ ω_{i−1} + z q̇_i,
      ω̇_i = Rᵀ ω̇_{i−1} + z q̈_i + (Rᵀ ω_{i−1}) × z q̇_i
      (a prismatic joint adds U z q + 2 ω × z q̇ + z q̈ to a instead)
      body wrench f = m a + U h,  n = I_o ω̇ + ω × (I_o ω) + h × a   (h = m c, I_o about the origin)

  This is what the code generator emits for τ, M, g, q̈, the regressor and ∂τ.

With a :class:`~derive.algebra.program.Program`, the recursion records its intermediate
values as named assignments (``program.let``), in a fixed order per arrangement: those
names are the variables of the emitted code.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import NamedTuple

import sympy as sp

from derive.algebra.geometry import skew
from derive.algebra.program import Program
from derive.algebra.spatial import ad, ad_star, twist, twist_to_child, wrench_to_parent
from derive.dynamics.chain import Chain, JointSteps, Rotor, Step, prepared
from derive.dynamics.friction import joint_friction
from derive.models.model import Joint, Model


class LinkTwists(NamedTuple):
    """Motion of one body in the Lie-group arrangement, in its own frame (rad/s, m/s, and their rates)."""

    V: sp.Matrix  # twist (ω, v)
    W: sp.Matrix  # the twist of the right factor q̇_r of the bilinear form; V itself otherwise
    Vdot: sp.Matrix  # V̇, gravity included (the base accelerates at −g)
    a: sp.Matrix | None = None  # −ad(S_i q̇_i) W_i, the velocity term of V̇_i; None where no joint moves


class JointRates(NamedTuple):
    """q̇_i, q̈_i of one joint, and q̇_r,i of the right factor of the bilinear form (None: quadratic form)."""

    qd: sp.Expr
    qd_right: sp.Expr | None
    qdd: sp.Expr


class LinkVectors(NamedTuple):
    """Motion of one body in the classical arrangement, in its own frame."""

    w: sp.Matrix  # angular velocity ω, rad/s
    wd: sp.Matrix  # angular acceleration ω̇, rad/s²
    acc: sp.Matrix  # classical acceleration of the frame origin, m/s², gravity included


@dataclass(frozen=True)
class NewtonEuler:
    """What one recursion computes; per-link tuples are in joint order, each in its link's frame."""

    T: tuple[sp.Matrix, ...]  # T_{i−1,i}, the chain's
    S: tuple[sp.Matrix, ...]  # joint screws in their own frames
    motion: tuple[LinkTwists | LinkVectors, ...]  # per link, in the arrangement's quantities
    F: tuple[sp.Matrix, ...]  # wrench (moment, force) of link i−1 on link i, in frame i (N·m, N)
    rotor_F: tuple[sp.Matrix | None, ...]  # wrench on each rotor, in its frame (None: no motor)
    tau: sp.Matrix  # n×1 joint-side torques / forces (N·m or N)

    @property
    def V(self) -> tuple[sp.Matrix, ...]:
        """Twists V_i (Lie-group arrangement)."""
        return tuple(m.V for m in self.motion)

    @property
    def a(self) -> tuple[sp.Matrix, ...]:
        """Velocity terms a_i = −ad(S_i q̇_i) V_i of V̇_i (Lie-group arrangement)."""
        return tuple(m.a for m in self.motion)

    @property
    def Vdot(self) -> tuple[sp.Matrix, ...]:
        """Twist derivatives V̇_i (Lie-group arrangement)."""
        return tuple(m.Vdot for m in self.motion)


class Arrangement(ABC):
    """The motion quantities one recursion carries, and how each step acts on them.

    ``keep`` is the recorder of named values (the identity without a program); ``bilinear``
    is True when the recursion evaluates the bilinear form B(q̇, q̇_r).
    """

    name: str
    has_bilinear_form: bool
    # Whether a joint's rotor is recorded before its link: this order fixes the names of the
    # emitted values, so each arrangement keeps its own.
    rotor_first: bool

    @abstractmethod
    def base(self, gravity: sp.Matrix):
        """Motion of the base (frame 0): at rest, accelerating at −g (m/s²) to stand for gravity."""

    @abstractmethod
    def at_home(self, parent, home: Step, bilinear: bool, keep):
        """The motion of link i − 1 in the home frame of joint i (the rotor's frame)."""

    @abstractmethod
    def across_joint(self, at_home, motion: Step, joint: Joint, S: sp.Matrix, rates: JointRates, keep):
        """Link i's motion: carried across the joint's motion, plus the joint's rate q̇_i and q̈_i."""

    @abstractmethod
    def spin(self, at_home, rotor: Rotor, rates: JointRates):
        """The rotor's motion: the home-frame motion plus the spin k_r q̇_i about its axis."""

    @abstractmethod
    def body_wrench(self, J: sp.Matrix, motion, keep) -> sp.Matrix:
        """The wrench (n, f) a body of spatial inertia J needs for ``motion``, in its frame."""

    @abstractmethod
    def to_parent(self, steps: JointSteps, F: sp.Matrix, keep) -> sp.Matrix:
        """Ad*(T_{i,i+1}⁻¹) F: the wrench of link i + 1, from frame i + 1 into frame i."""

    def rotor_wrench(self, at_home, rotor: Rotor, rates: JointRates, keep) -> sp.Matrix:
        """The wrench on the rotor of joint i, in its frame (recorded)."""
        return keep(self.body_wrench(rotor.inertia, self.spin(at_home, rotor, rates), keep))


class LieGroupArrangement(Arrangement):
    """Thesis algorithm 2.3.2: twists V, V̇ and the Ad/ad/ad* maps (see the module docstring)."""

    name = "lie_group"
    has_bilinear_form = True
    rotor_first = False

    def base(self, gravity):
        V0 = sp.zeros(6, 1)
        return LinkTwists(V0, V0, twist((0, 0, 0), -gravity))

    def at_home(self, parent, home, bilinear, keep):
        V = twist_to_child((home,), parent.V)
        W = twist_to_child((home,), parent.W) if bilinear else V
        return LinkTwists(V, W, twist_to_child((home,), parent.Vdot))

    def across_joint(self, at_home, motion, joint, S, rates, keep):
        qd, qd_right, qdd = rates
        V = keep(twist_to_child((motion,), at_home.V) + S * qd)
        W = V if qd_right is None else keep(twist_to_child((motion,), at_home.W) + S * qd_right)
        a = -ad(S * qd) * W
        Vdot = keep(twist_to_child((motion,), at_home.Vdot) + S * qdd + a)
        return LinkTwists(V, W, Vdot, a)

    def spin(self, at_home, rotor, rates):
        (qd, qd_right, qdd), k, S = rates, rotor.gear_ratio, rotor.screw
        V = at_home.V + S * k * qd
        W = V if qd_right is None else at_home.W + S * k * qd_right
        Vdot = at_home.Vdot + S * k * qdd - ad(S * k * qd) * W
        return LinkTwists(V, W, Vdot)

    def body_wrench(self, J, motion, keep):
        return J * motion.Vdot - ad_star(motion.V) * (J * motion.W)

    def to_parent(self, steps, F, keep):
        return wrench_to_parent(steps, F)


class ClassicalArrangement(Arrangement):
    """Luh–Walker–Paul in Khalil–Kleinfinger's customised form: ω, ω̇, a (see the module docstring)."""

    name = "classical"
    has_bilinear_form = False
    rotor_first = True

    def base(self, gravity):
        return LinkVectors(sp.zeros(3, 1), sp.zeros(3, 1), -gravity)

    def at_home(self, parent, home, bilinear, keep):
        R, t = home
        U = keep(velocity_matrix(parent.w, parent.wd))
        # the origin of the home frame is at t on link i − 1: a + U t is its acceleration
        acc = parent.acc + U * t if any(x != 0 for x in t) else parent.acc
        return LinkVectors(R.T * parent.w, R.T * parent.wd, R.T * acc)

    def across_joint(self, at_home, motion, joint, S, rates, keep):
        (R, t), (qd, _, qdd) = motion, rates
        z = sp.Matrix(joint.local.axis)
        if joint.revolute:
            w0 = R.T * at_home.w
            w = keep(w0 + z * qd)
            wd = keep(R.T * at_home.wd + z * qdd + w0.cross(z * qd))
            return LinkVectors(w, wd, keep(R.T * at_home.acc))
        # a slider does not turn the frame; its origin moves by t = z q along the axis
        U = velocity_matrix(at_home.w, at_home.wd)
        acc = keep(at_home.acc + U * t + 2 * at_home.w.cross(z * qd) + z * qdd)
        return LinkVectors(at_home.w, at_home.wd, acc)

    def spin(self, at_home, rotor, rates):
        (qd, _, qdd), k, z = rates, rotor.gear_ratio, rotor.screw[:3, :]
        w = at_home.w + z * k * qd
        wd = at_home.wd + z * k * qdd + at_home.w.cross(z * k * qd)
        return LinkVectors(w, wd, at_home.acc)  # the rotor's origin is the home frame's

    def body_wrench(self, J, motion, keep):
        return body_wrench(J, motion.w, motion.wd, motion.acc, keep)

    def to_parent(self, steps, F, keep):
        moved = wrench_to_parent(steps, F)
        # the carried force is named on its own, so link i's force is the sum of two named terms
        return sp.Matrix.vstack(moved[:3, :], keep(moved[3:, :]))


LIE_GROUP = LieGroupArrangement()
CLASSICAL = ClassicalArrangement()


def velocity_matrix(w, wd) -> sp.Matrix:
    """U = [ω̇] + [ω]²: U r is the acceleration of a point at r relative to a moving origin."""
    W = skew(list(w))
    return skew(list(wd)) + W * W


def body_wrench(J: sp.Matrix, w, wd, a, keep=lambda M: M) -> sp.Matrix:
    """(n, f) = (I_o ω̇ + ω × (I_o ω) + h × a, m a + U h) from J = [[I_o, [h]], [−[h], m 1]].

    Inputs in the body's frame: ω (rad/s), ω̇ (rad/s²), a the classical acceleration of its
    origin (m/s²); J about that origin.  Output 6×1 (N·m, N).  ``keep`` names U.

    I_o ω̇ + ω × (I_o ω) is linear in the six inertia entries, with coefficients
    that are entries of U = [ω̇] + [ω]² (Khalil–Kleinfinger): for x,
    XX ω̇x − XY U₃₁ + XZ U₂₁ + YZ (U₂₂ − U₃₃) + (ZZ − YY) ωy ωz, and cyclically —
    U is formed for the force anyway, so I_o ω never is.
    """
    I, m = J[:3, :3], J[3, 3]
    h = sp.Matrix([J[2, 4], J[0, 5], J[1, 3]])
    U = keep(velocity_matrix(w, wd))
    f = m * a + U * h
    gyro = []
    for x, y, z in ((0, 1, 2), (1, 2, 0), (2, 0, 1)):
        gyro.append(I[x, x] * wd[x] - I[x, y] * U[z, x] + I[x, z] * U[y, x] + I[y, z] * (U[y, y] - U[z, z])
                    + (I[z, z] - I[y, y]) * w[y] * w[z])
    moment = sp.Matrix(gyro) + h.cross(a)
    return sp.Matrix.vstack(moment, f)


def newton_euler(chain: Chain, qd=None, qdd=None, gravity=None, f_ext=None, qd_right=None,
                 program: Program | None = None, *, arrangement: Arrangement = LIE_GROUP) -> NewtonEuler:
    """The recursion on a prepared chain: joint torques τ and everything on the way.

    ``qd``, ``qdd`` (rad/s, rad/s², or m/s, m/s² for sliders) default to the model's symbols,
    ``gravity`` (3×1, m/s², base frame) to the model's; ``f_ext`` is the 6×1 wrench (moment,
    force) the end effector exerts on its environment, in the tool frame (default none).

    The velocity terms are a quadratic form in q̇.  ``qd_right`` makes them the
    bilinear form B(qd, qd_right) (Lie-group arrangement only): the right factor of every
    velocity product (``a_i = −ad(S_i q̇_i) V_i`` and ``ad*(V_i)(J_i V_i)``) then uses the
    twists of ``qd_right``.  Symmetrised, B gives the Christoffel Coriolis matrix.

    With a ``program``, the motion, wrenches and rotor wrenches are recorded as named
    values and the results refer to those names (``program.inline`` expands).
    """
    model, S = chain.model, chain.S
    n = model.dof
    qd = list(model.qd if qd is None else qd)
    qdd = list(model.qdd if qdd is None else qdd)
    bilinear = qd_right is not None
    if bilinear and not arrangement.has_bilinear_form:
        raise ValueError(f"the {arrangement.name} arrangement has no bilinear form (qd_right)")
    qd_r = list(qd_right) if bilinear else [None] * n
    g = sp.Matrix(model.gravity if gravity is None else gravity)
    keep = program.let_matrix if program is not None else (lambda M: M)

    parent = arrangement.base(g)
    motion, rotor_F = [], []
    for i, joint in enumerate(model.joints):
        steps, rotor, rates = chain.steps[i], chain.rotor[i], JointRates(qd[i], qd_r[i], qdd[i])
        at_home = arrangement.at_home(parent, steps.home, bilinear, keep)
        F_rotor = None
        if rotor is not None and arrangement.rotor_first:
            F_rotor = arrangement.rotor_wrench(at_home, rotor, rates, keep)
        parent = arrangement.across_joint(at_home, steps.motion, joint, S[i], rates, keep)
        if rotor is not None and not arrangement.rotor_first:
            F_rotor = arrangement.rotor_wrench(at_home, rotor, rates, keep)
        motion.append(parent)
        rotor_F.append(F_rotor)

    F = [None] * n
    tau = sp.zeros(n, 1)
    F_next = None if f_ext is None else tool_wrench(model, f_ext)
    for i in reversed(range(n)):
        Fi = arrangement.body_wrench(chain.J[i], motion[i], keep)
        if i + 1 < n:
            Fi += arrangement.to_parent(chain.steps[i + 1], F_next, keep)
            if rotor_F[i + 1] is not None:
                Fi += wrench_to_parent((chain.rotor[i + 1].home,), rotor_F[i + 1])
        elif F_next is not None:
            Fi += F_next
        F[i] = Fi = keep(Fi)
        tau[i] = (S[i].T * Fi)[0]
        if rotor_F[i] is not None:
            # the rotor's axial moment, through the gear, is torque on the joint side
            rotor = chain.rotor[i]
            tau[i] += rotor.gear_ratio * (rotor.screw.T * rotor_F[i])[0]
        F_next = Fi
    return NewtonEuler(chain.T, S, tuple(motion), tuple(F), tuple(rotor_F), tau)


def tool_wrench(model: Model, f_ext) -> sp.Matrix:
    """The end-effector wrench ``f_ext`` (6×1, given in the tool frame) on the last link, in frame n."""
    tool = sp.Matrix(model.tool)
    return wrench_to_parent((Step(tool[:3, :3], tool[:3, 3]),), sp.Matrix(f_ext))


def rnea(model: Model, q=None, qd=None, qdd=None, gravity=None, f_ext=None,
         motors: bool = True, qd_right=None, program: Program | None = None, *,
         chain: Chain | None = None) -> NewtonEuler:
    """Inverse dynamics of thesis 2.3.2 (Lie-group arrangement) for any chain of revolute and prismatic joints.

    ``q, qd, qdd`` default to the model's symbols; ``gravity`` to the model's;
    ``f_ext`` is the 6×1 wrench (moment, force) the end effector exerts on its
    environment, in the tool frame.  ``motors=False`` ignores the motors; ``chain``
    is a :class:`Chain` of ``model`` prepared already (it carries q and the motors).
    See :func:`newton_euler` for ``qd_right`` and ``program``.
    """
    return newton_euler(prepared(model, chain, q, motors), qd, qdd, gravity, f_ext, qd_right, program)


def tau(model: Model, motors: bool = True, program: Program | None = None, *,
        chain: Chain | None = None, friction: bool = True) -> sp.Matrix:
    """Joint-side torques/forces τ(q, q̇, q̈), n×1, for the model's symbols, gravity, motors and the
    joint friction the model has (``friction=False``: the rigid bodies alone).

    By the classical arrangement (what is emitted; equal to the thesis's form of :func:`rnea`,
    which the tests prove).  ``chain``: a prepared :class:`Chain` of ``model``.
    """
    torques = newton_euler(prepared(model, chain, motors=motors), program=program, arrangement=CLASSICAL).tau
    return torques + joint_friction(model) if friction and model.friction else torques


def forces(model: Model, motors: bool = True, *, chain: Chain | None = None) -> tuple[sp.Matrix, ...]:
    """Joint wrenches F_i (moment, force) of link i − 1 on link i, in frame i (thesis form)."""
    return rnea(model, motors=motors, chain=chain).F


def gravity_vector(model: Model, motors: bool = True, program: Program | None = None, *,
                   chain: Chain | None = None) -> sp.Matrix:
    """G(q) = τ(q, 0, 0), n×1: the torques that hold the chain still against gravity."""
    zero = [0] * model.dof
    return newton_euler(prepared(model, chain, motors=motors), qd=zero, qdd=zero, program=program,
                        arrangement=CLASSICAL).tau
