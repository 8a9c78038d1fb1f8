"""Inverse dynamics, mass matrix and gravity torques checked against references.

Our symbolic τ (derive.dynamics / derive.dynamics.newton_euler), M and G are lambdified and
compared at random states with

1. an independent plain-numpy implementation written here from the textbook
   (Luh–Walker–Paul vector recursive Newton–Euler in body frames, Featherstone's
   composite-rigid-body algorithm for M, and G as the gradient of the potential
   energy through the geometric Jacobian), fed only with the float numbers of
   the model description (home poses, axes, joint types, link data, tool,
   gravity);
2. Pinocchio, with a ``pinocchio.Model`` built from the same model description
   (joint placements, joint axes, link inertias and gravity of our Model).

Models: the PUMA 560 (standard DH, link data in DH frames), the Siciliano
two-link arm without motors, and seeded random 6- and 7-DOF chains (mixed
revolute/prismatic, exact unit axes, rational offsets, rpy home rotations,
physical box inertias in rotated axes, random centres of mass, tool frames),
written as TOML text and loaded with ``load_model_text``.

Finally the 60-parameter symbolic PUMA: τ is linear in the ten inertial
parameters of every link and reproduces the numeric τ with the values put back.
"""

from __future__ import annotations

import math
import zlib
from dataclasses import dataclass, field
from fractions import Fraction

import numpy as np
import pytest
import sympy as sp

from derive import dynamics
from derive import kinematics
from derive.models.loader import load, load_model_text
from derive.models.model import Model, inertial_symbols, numeric, symbolic_inertia
from derive.algebra.program import Program, as_identifiers
from sympy.printing.numpy import NumPyPrinter
from derive.dynamics.newton_euler import rnea

try:
    import pinocchio as pin
except ImportError:  # pragma: no cover - pinocchio is an optional reference
    pin = None

needs_pinocchio = pytest.mark.skipif(pin is None, reason="pinocchio is not installed")

TOL = 1e-9
STATES = 100
RESULTS: dict[tuple[str, str, str], float] = {}  # (model, quantity, reference) -> max relative error


def rel_err(a, b) -> float:
    """max|a − b| / max(1, max|b|)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def _record(model: str, quantity: str, reference: str, errors: list[float]) -> float:
    worst = max(errors)
    key = (model, quantity, reference)
    RESULTS[key] = max(worst, RESULTS.get(key, 0.0))
    return worst


# =============================================================================
# Independent numpy implementation (nothing from derive.rnea/spatial/dynamics)
# =============================================================================

def _f(x) -> np.ndarray:
    """A SymPy matrix (or expression) as floats."""
    return np.array(sp.Matrix(x).evalf(), dtype=float) if isinstance(x, sp.MatrixBase) else float(sp.N(x))


def _skew(w) -> np.ndarray:
    return np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])


def _rodrigues(axis, angle) -> np.ndarray:
    K = _skew(axis)
    return np.eye(3) + math.sin(angle) * K + (1.0 - math.cos(angle)) * (K @ K)


def _hom(R, p) -> np.ndarray:
    T = np.eye(4)
    T[:3, :3], T[:3, 3] = R, p
    return T


@dataclass
class NumChain:
    """Float data of a serial chain; link data already in the joint frames."""

    revolute: list[bool] = field(default_factory=list)
    R_home: list[np.ndarray] = field(default_factory=list)
    p_home: list[np.ndarray] = field(default_factory=list)
    axis: list[np.ndarray] = field(default_factory=list)
    mass: list[float] = field(default_factory=list)
    h: list[np.ndarray] = field(default_factory=list)  # first moment m c about the joint origin
    I_o: list[np.ndarray] = field(default_factory=list)  # inertia about the joint origin
    tool: np.ndarray = field(default_factory=lambda: np.eye(4))
    gravity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    @property
    def n(self) -> int:
        return len(self.revolute)


def num_chain(model: Model) -> NumChain:
    """Floats from the model description: home pose, axis, type, ten link parameters, frame."""
    model = numeric(model)
    ch = NumChain(tool=_f(model.tool), gravity=_f(model.gravity).ravel())
    for j in model.joints:
        ch.revolute.append(j.type == "revolute")
        ch.R_home.append(_f(j.local.rotation))
        ch.p_home.append(_f(j.local.xyz).ravel())
        ch.axis.append(_f(j.local.axis).ravel())
        link = j.link
        m = _f(link.mass)
        h_p, I_p, F = _f(link.first_moment).ravel(), _f(link.inertia_origin), _f(link.frame)
        Rf, pf = F[:3, :3], F[:3, 3]
        # Parameter frame P (origin pf, axes Rf) -> joint frame O:
        # h_O = Rf h_P + m pf;  I_O = Rf I_P Rfᵀ − m[pf]² − [pf][Rf h_P] − [Rf h_P][pf]
        hr = Rf @ h_p
        P, H = _skew(pf), _skew(hr)
        ch.mass.append(m)
        ch.h.append(hr + m * pf)
        ch.I_o.append(Rf @ I_p @ Rf.T - m * P @ P - P @ H - H @ P)
    return ch


def joint_transform(ch: NumChain, i: int, qi: float) -> tuple[np.ndarray, np.ndarray]:
    """Rotation and origin of frame i in frame i−1 at joint value qi."""
    if ch.revolute[i]:
        return ch.R_home[i] @ _rodrigues(ch.axis[i], qi), ch.p_home[i]
    return ch.R_home[i], ch.p_home[i] + ch.R_home[i] @ (ch.axis[i] * qi)


def fk_np(ch: NumChain, q) -> tuple[list[np.ndarray], np.ndarray]:
    out, T = [], np.eye(4)
    for i in range(ch.n):
        T = T @ _hom(*joint_transform(ch, i, q[i]))
        out.append(T)
    return out, T @ ch.tool


def rnea_np(ch: NumChain, q, qd, qdd, gravity=None, wrench_tool=None) -> np.ndarray:
    """Luh–Walker–Paul recursive Newton–Euler, every quantity in the body frames.

    ω_i, ω̇_i, and the linear acceleration of the frame origin v̇_i; gravity by
    a fictitious base acceleration −g.  Link forces about the frame origin with
    the first moment h = m c:  f = m v̇ + ω̇×h + ω×(ω×h),
    n = I_o ω̇ + ω×(I_o ω) + h×v̇.  ``wrench_tool`` = (moment, force) the end
    effector exerts on its environment, in the tool frame.
    """
    g = ch.gravity if gravity is None else np.asarray(gravity, float)
    n = ch.n
    w, wd, vd = np.zeros(3), np.zeros(3), -g
    Rs, ps, f_link, n_link = [], [], [], []
    for i in range(n):
        R, p = joint_transform(ch, i, q[i])
        E = R.T
        vd = E @ (vd + np.cross(wd, p) + np.cross(w, np.cross(w, p)))
        w_in, wd_in = E @ w, E @ wd
        a = ch.axis[i]
        if ch.revolute[i]:
            w = w_in + a * qd[i]
            wd = wd_in + a * qdd[i] + np.cross(w_in, a * qd[i])
        else:
            w, wd = w_in, wd_in
            vd = vd + a * qdd[i] + 2.0 * np.cross(w, a * qd[i])
        m, h, I = ch.mass[i], ch.h[i], ch.I_o[i]
        f_link.append(m * vd + np.cross(wd, h) + np.cross(w, np.cross(w, h)))
        n_link.append(I @ wd + np.cross(w, I @ w) + np.cross(h, vd))
        Rs.append(R), ps.append(p)
    if wrench_tool is None:
        f_next, n_next = np.zeros(3), np.zeros(3)
    else:
        Rt, pt = ch.tool[:3, :3], ch.tool[:3, 3]
        f_next = Rt @ np.asarray(wrench_tool[3:], float)
        n_next = Rt @ np.asarray(wrench_tool[:3], float) + np.cross(pt, f_next)
    R_next, p_next = np.eye(3), np.zeros(3)
    tau = np.zeros(n)
    for i in reversed(range(n)):
        fc = R_next @ f_next
        f_i = f_link[i] + fc
        n_i = n_link[i] + R_next @ n_next + np.cross(p_next, fc)
        tau[i] = ch.axis[i] @ (n_i if ch.revolute[i] else f_i)
        f_next, n_next, R_next, p_next = f_i, n_i, Rs[i], ps[i]
    return tau


def crba_np(ch: NumChain, q) -> np.ndarray:
    """Featherstone's composite-rigid-body algorithm, 6D vectors ordered (ω, v).

    ⁱX_{i−1} = [[E, 0], [−E[p], E]] with E = Rᵀ, spatial inertia about the frame
    origin [[I_o, [h]], [−[h], m 1]], motion subspace (a, 0) or (0, a).
    """
    n = ch.n
    X, S, Ic = [], [], []
    for i in range(n):
        R, p = joint_transform(ch, i, q[i])
        E = R.T
        Xi = np.zeros((6, 6))
        Xi[:3, :3], Xi[3:, 3:], Xi[3:, :3] = E, E, -E @ _skew(p)
        X.append(Xi)
        a = ch.axis[i]
        S.append(np.concatenate([a, np.zeros(3)]) if ch.revolute[i] else np.concatenate([np.zeros(3), a]))
        H = _skew(ch.h[i])
        I6 = np.zeros((6, 6))
        I6[:3, :3], I6[:3, 3:], I6[3:, :3], I6[3:, 3:] = ch.I_o[i], H, -H, ch.mass[i] * np.eye(3)
        Ic.append(I6)
    for i in reversed(range(1, n)):
        Ic[i - 1] = Ic[i - 1] + X[i].T @ Ic[i] @ X[i]
    M = np.zeros((n, n))
    for i in range(n):
        F = Ic[i] @ S[i]
        M[i, i] = S[i] @ F
        j = i
        while j > 0:
            F = X[j].T @ F
            j -= 1
            M[i, j] = M[j, i] = S[j] @ F
    return M


def gravity_np(ch: NumChain, q) -> np.ndarray:
    """G = ∂U/∂q with U = −Σ_k gᵀ (m_k c_k), by the geometric Jacobian in the base frame."""
    T, _ = fk_np(ch, q)
    g = ch.gravity
    mc = [T[k][:3, :3] @ ch.h[k] + ch.mass[k] * T[k][:3, 3] for k in range(ch.n)]  # m_k c_k in base
    G = np.zeros(ch.n)
    for i in range(ch.n):
        z, o = T[i][:3, :3] @ ch.axis[i], T[i][:3, 3]
        for k in range(i, ch.n):
            d = np.cross(z, mc[k] - ch.mass[k] * o) if ch.revolute[i] else ch.mass[k] * z
            G[i] -= g @ d
    return G


# =============================================================================
# Pinocchio model built from our model description
# =============================================================================

_UNIT = {(1.0, 0.0, 0.0): "X", (0.0, 1.0, 0.0): "Y", (0.0, 0.0, 1.0): "Z"}


def _pin_joint(revolute: bool, axis: np.ndarray):
    letter = _UNIT.get(tuple(float(x) for x in axis))
    if letter is not None:
        return getattr(pin, f"JointModel{'R' if revolute else 'P'}{letter}")()
    return pin.JointModelRevoluteUnaligned(axis) if revolute else pin.JointModelPrismaticUnaligned(axis)


def _pin_inertia(link) -> "pin.Inertia":
    """Mass, centre of mass and inertia about it, moved from the link's parameter frame
    into the joint frame (from the com/inertia as written, not the ten parameters)."""
    F = _f(link.frame)
    Rf, pf = F[:3, :3], F[:3, 3]
    c = Rf @ _f(link.com).ravel() + pf
    Ic = Rf @ _f(link.inertia) @ Rf.T
    return pin.Inertia(_f(link.mass), c, Ic)


def pinocchio_model(model: Model):
    model = numeric(model)
    pm = pin.Model()
    pm.name = model.id
    pm.gravity = pin.Motion(_f(model.gravity).ravel(), np.zeros(3))  # (linear, angular): acceleration
    parent = 0
    for j in model.joints:
        placement = pin.SE3(_f(j.local.rotation), _f(j.local.xyz).ravel())
        jid = pm.addJoint(parent, _pin_joint(j.type == "revolute", _f(j.local.axis).ravel()), placement, j.name)
        pm.appendBodyToJoint(jid, _pin_inertia(j.link), pin.SE3.Identity())
        parent = jid
    tool = _f(model.tool)
    pm.addFrame(pin.Frame("tool", parent, pin.SE3(tool[:3, :3], tool[:3, 3]), pin.FrameType.OP_FRAME))
    return pm


def pin_mass_matrix(pm, data, q) -> np.ndarray:
    M = np.array(pin.crba(pm, data, q))
    return np.triu(M) + np.triu(M, 1).T  # some versions fill only the upper triangle


def pin_tau_wrench(pm, data, q, wrench_frame_n) -> np.ndarray:
    """τ at rest from a wrench (moment, force) the end effector exerts on the environment,
    given in joint frame n: Pinocchio takes the force applied *to* the body."""
    fext = [pin.Force.Zero() for _ in range(pm.njoints)]
    fext[-1] = pin.Force(-wrench_frame_n[3:], -wrench_frame_n[:3])
    zero = np.zeros(pm.nv)
    return np.array(pin.rnea(pm, data, q, zero, zero, fext)) - np.array(pin.computeGeneralizedGravity(pm, data, q))


# =============================================================================
# Models
# =============================================================================

AXES = [(1, 0, 0), (0, 1, 0), (0, 0, 1), (-1, 0, 0), (0, 0, -1), ("3/5", "4/5", 0), (0, "-3/5", "4/5"),
        ("2/3", "1/3", "-2/3"), ("2/7", "-3/7", "6/7"), ("1/9", "4/9", "8/9")]
ANGLES = ["0", "pi/2", "-pi/2", "pi", "pi/3", "-pi/6", "pi/4", "2*pi/3"]


def _fr(x: Fraction) -> str:
    return f'"{x.numerator}/{x.denominator}"'


def _vec(xs) -> str:
    return "[" + ", ".join(x if isinstance(x, str) and x.startswith('"') else f'"{x}"' for x in xs) + "]"


def _rational_rotation(rng) -> np.ndarray:
    """An exact rotation from an integer quaternion (entries are Fractions)."""
    while True:
        w, x, y, z = (int(v) for v in rng.integers(-3, 4, 4))
        n2 = w * w + x * x + y * y + z * z
        if n2:
            break
    R = [[w*w + x*x - y*y - z*z, 2*(x*y - w*z), 2*(x*z + w*y)],
         [2*(x*y + w*z), w*w - x*x + y*y - z*z, 2*(y*z - w*x)],
         [2*(x*z - w*y), 2*(y*z + w*x), w*w - x*x - y*y + z*z]]
    return np.array([[Fraction(v, n2) for v in row] for row in R], dtype=object)


def _random_link(rng, name: str) -> str:
    """Link with mass 0.5–5, random com and the inertia of a box in random (exact) axes."""
    m = Fraction(int(rng.integers(50, 501)), 100)
    a, b, c = (Fraction(int(s), 100) for s in rng.integers(5, 61, 3))
    D = np.diag([m * (b*b + c*c) / 12, m * (a*a + c*c) / 12, m * (a*a + b*b) / 12]).astype(object)
    R = _rational_rotation(rng)
    I = R.dot(D).dot(R.T)
    com = [Fraction(int(k), 20) for k in rng.integers(-6, 7, 3)]
    inertia = ", ".join(f"{key} = {_fr(I[r, s])}" for key, (r, s) in
                        (("ixx", (0, 0)), ("iyy", (1, 1)), ("izz", (2, 2)),
                         ("ixy", (0, 1)), ("ixz", (0, 2)), ("iyz", (1, 2))))
    return (f'link = {{ name = "{name}", mass = {_fr(m)}, com = {_vec(_fr(x) for x in com)}, '
            f'inertia = {{ {inertia} }} }}')


def random_local_chain(seed: int, dof: int) -> str:
    rng = np.random.default_rng(seed)
    gravity = [Fraction(int(k), 4) for k in rng.integers(-40, 41, 3)]
    lines = [f'id = "random_local_{seed}"', f"gravity = {_vec(_fr(x) for x in gravity)}"]
    tool_xyz = [Fraction(int(k), 20) for k in rng.integers(-6, 7, 3)]
    lines.append(f"tool = {{ xyz = {_vec(_fr(x) for x in tool_xyz)}, "
                 f"rpy = {_vec(ANGLES[k] for k in rng.integers(0, len(ANGLES), 3))} }}")
    types = ["revolute"] * dof
    for k in rng.choice(dof, size=2, replace=False):  # at least two sliders in every chain
        types[k] = "prismatic"
    for i in range(dof):
        axis = AXES[int(rng.integers(len(AXES)))]
        xyz = [Fraction(int(k), 20) for k in rng.integers(-10, 11, 3)]
        rpy = [ANGLES[k] for k in rng.integers(0, len(ANGLES), 3)]
        lines += ["[[joints]]", f'name = "j{i + 1}"', f'type = "{types[i]}"',
                  f"local = {{ axis = {_vec(axis)}, xyz = {_vec(_fr(x) for x in xyz)}, rpy = {_vec(rpy)} }}",
                  _random_link(rng, f"l{i + 1}")]
    return "\n".join(lines) + "\n"


def random_dh_chain(seed: int, dof: int) -> str:
    """Standard DH: link data in DH frame j (exercises Link.frame with random α)."""
    rng = np.random.default_rng(seed)
    lines = [f'id = "random_dh_{seed}"']
    for i in range(dof):
        jtype = "prismatic" if i in (1, 4) else "revolute"
        a, d = (_fr(Fraction(int(k), 20)) for k in rng.integers(-10, 11, 2))
        alpha, theta = (ANGLES[k] for k in rng.integers(0, len(ANGLES), 2))
        lines += ["[[joints]]", f'name = "j{i + 1}"', f'type = "{jtype}"',
                  f'dh = {{ convention = "standard", a = {a}, alpha = "{alpha}", d = {d}, theta = "{theta}" }}',
                  _random_link(rng, f"l{i + 1}")]
    return "\n".join(lines) + "\n"


RANDOM = {"random6a": (random_local_chain, 11, 6), "random7a": (random_local_chain, 13, 7),
          "random7b": (random_local_chain, 14, 7), "random_dh6": (random_dh_chain, 15, 6)}
MODELS = ["puma560", "siciliano_planar2", *RANDOM]


def model_by_name(name: str) -> Model:
    if name in RANDOM:
        make, seed, dof = RANDOM[name]
        return load_model_text(make(seed, dof), f"<{name}>")
    return numeric(load(name))


def fast_lambdify(args, expr, program: Program | None = None):
    """``sp.lambdify(args, expr, cse=True)``, printed without sorting the terms of every sum
    (``order="none"``: about three times faster to print, same numbers).  With a
    ``program``, its assignments serve as the common subexpressions."""
    printer = NumPyPrinter({"fully_qualified_modules": False, "inline": True, "allow_unknown_functions": True,
                            "user_functions": {}, "order": "none"})
    cse = True if program is None else (lambda exprs: as_identifiers(program, exprs, needed_only=False))
    return sp.lambdify(args, expr, "numpy", printer=printer, cse=cse)


@dataclass
class Case:
    """One model with its derived, lambdified symbolic dynamics and its references."""

    name: str
    model: Model
    ch: NumChain
    tau_f: object  # τ(q, q̇, q̈)
    M_f: object  # M(q)
    G_f: object  # G(q)
    tau_wrench_f: object  # τ(q, 0, 0) from an end-effector wrench, no gravity
    frames_f: object  # [T_01, …, T_0n, T_0,tool](q)
    states: list[tuple[np.ndarray, np.ndarray, np.ndarray]]
    wrenches: list[np.ndarray]
    _pin: object = None
    _cache: dict = field(default_factory=dict)

    def _memo(self, key, compute):
        if key not in self._cache:
            self._cache[key] = compute()
        return self._cache[key]

    # our values at the states, computed once and shared by the numpy and Pinocchio tests
    def tau(self):
        return self._memo("tau", lambda: [np.asarray(self.tau_f(*s), float).ravel() for s in self.states])

    def M(self):
        return self._memo("M", lambda: [np.asarray(self.M_f(s[0]), float) for s in self.states])

    def G(self):
        return self._memo("G", lambda: [np.asarray(self.G_f(s[0]), float).ravel() for s in self.states])

    def tau_wrench(self):
        return self._memo("tw", lambda: [np.asarray(self.tau_wrench_f(s[0], w), float).ravel()
                                         for s, w in zip(self.states, self.wrenches)])

    def frames(self):
        return self._memo("frames", lambda: [[np.asarray(T, float) for T in self.frames_f(s[0])]
                                             for s in self.states])

    def pin(self):
        if self._pin is None:
            self._pin = pinocchio_model(self.model)
        return self._pin


def derive_case(name: str) -> Case:
    """Derive τ, M, G, the wrench torques and the frames of one model and lambdify them.

    PUMA and Siciliano: closed-form expressions, ``sp.lambdify(..., cse=True)``.
    Random chains: their generic geometry (axes such as (3/5, 4/5, 0), rotated
    home frames) makes the closed forms grow exponentially with the number of
    links (SymPy distributes every rational coefficient over the sums: about
    4·10⁵ operations at 4 DOF), so the recursion is recorded as a straight-line
    :class:`~derive.algebra.program.Program` whose assignments are the lambdified
    code's common subexpressions, as :func:`derive.algebra.program.lambdify` does (the
    same recursion, with named intermediates).
    """
    model = model_by_name(name)
    assert not any(e.free_symbols - set(model.q) for j in model.joints for e in
                   (*j.local.home, *j.link.inertia_origin, *j.link.first_moment, j.link.mass)), "not numeric"
    n, q, qd, qdd = model.dof, list(model.q), list(model.qd), list(model.qdd)
    zero = [0] * n
    w = sp.symbols("w_ext0:6", real=True)
    closed = name not in RANDOM

    def derived(make, args):
        if closed:
            return fast_lambdify(args, make(None))
        prog = Program()
        return fast_lambdify(args, make(prog), prog)

    tau = derived(lambda p: dynamics.tau(model, motors=False, program=p), [q, qd, qdd])
    M = derived(lambda p: dynamics.mass_matrix(model, motors=False, program=p), [q])
    G = derived(lambda p: dynamics.gravity_vector(model, motors=False, program=p), [q])
    tw = derived(lambda p: rnea(model, qd=zero, qdd=zero, gravity=(0, 0, 0), f_ext=w, motors=False,
                                program=p).tau, [q, list(w)])
    frames = fast_lambdify([q], [*kinematics.frames(model), kinematics.fk(model)])  # joint frames, tool
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    states = [(rng.uniform(-math.pi, math.pi, n), rng.uniform(-2, 2, n), rng.uniform(-3, 3, n))
              for _ in range(STATES)]
    return Case(name, model, num_chain(model), tau, M, G, tw, frames,
                states, [rng.uniform(-5, 5, 6) for _ in range(STATES)])


@pytest.fixture(scope="module")
def cases():
    cache: dict[str, Case] = {}

    def get(name: str) -> Case:
        if name not in cache:
            cache[name] = derive_case(name)
        return cache[name]

    return get


def _vec_of(x) -> np.ndarray:
    return np.asarray(x, float).ravel()


# =============================================================================
# The reference implementations agree with each other
# =============================================================================

@pytest.mark.parametrize("name", MODELS)
def test_numpy_ten_parameters_match_com_and_inertia(cases, name):
    """The ten parameters moved into the joint frame agree with the com/inertia as written."""
    c = cases(name)
    for i, j in enumerate(c.model.joints):
        F = _f(j.link.frame)
        Rf, pf = F[:3, :3], F[:3, 3]
        m = _f(j.link.mass)
        com = Rf @ _f(j.link.com).ravel() + pf
        K = _skew(com)
        I_o = Rf @ _f(j.link.inertia) @ Rf.T - m * K @ K
        assert rel_err(c.ch.h[i], m * com) <= 1e-12
        assert rel_err(c.ch.I_o[i], I_o) <= 1e-12


@pytest.mark.parametrize("name", MODELS)
def test_numpy_rnea_crba_and_potential_gradient_agree(cases, name):
    """τ(q, q̇, q̈) − τ(q, q̇, 0) = M_crba q̈ and τ(q, 0, 0) = ∂U/∂q, all in numpy."""
    c = cases(name)
    z = np.zeros(c.model.dof)
    for q, qd, qdd in c.states[:30]:
        lhs = rnea_np(c.ch, q, qd, qdd) - rnea_np(c.ch, q, qd, z)
        assert rel_err(lhs, crba_np(c.ch, q) @ qdd) <= 1e-11
        assert rel_err(rnea_np(c.ch, q, z, z), gravity_np(c.ch, q)) <= 1e-11


# =============================================================================
# Our symbolic dynamics against the numpy reference
# =============================================================================

@pytest.mark.parametrize("name", MODELS)
def test_tau_matches_numpy(cases, name):
    c = cases(name)
    errs = [rel_err(t, rnea_np(c.ch, *s)) for t, s in zip(c.tau(), c.states)]
    worst = _record(name, "tau", "numpy", errs)
    assert worst <= TOL, f"{name}: τ differs from numpy RNEA by {worst:.3e}"


@pytest.mark.parametrize("name", MODELS)
def test_mass_matrix_matches_numpy_crba(cases, name):
    c = cases(name)
    errs = [rel_err(M, crba_np(c.ch, s[0])) for M, s in zip(c.M(), c.states)]
    worst = _record(name, "M", "numpy", errs)
    assert worst <= TOL, f"{name}: M differs from numpy CRBA by {worst:.3e}"


@pytest.mark.parametrize("name", MODELS)
def test_gravity_matches_numpy_potential_gradient(cases, name):
    c = cases(name)
    errs = [rel_err(G, gravity_np(c.ch, s[0])) for G, s in zip(c.G(), c.states)]
    worst = _record(name, "G", "numpy", errs)
    assert worst <= TOL, f"{name}: G differs from numpy ∂U/∂q by {worst:.3e}"


@pytest.mark.parametrize("name", MODELS)
def test_end_effector_wrench_matches_numpy(cases, name):
    c = cases(name)
    z = np.zeros(c.model.dof)
    errs = [rel_err(t, rnea_np(c.ch, s[0], z, z, gravity=np.zeros(3), wrench_tool=w))
            for t, s, w in zip(c.tau_wrench(), c.states, c.wrenches)]
    worst = _record(name, "tau(f_ext)", "numpy", errs)
    assert worst <= TOL, f"{name}: end-effector wrench torques differ from numpy by {worst:.3e}"


# =============================================================================
# Our symbolic dynamics against Pinocchio
# =============================================================================

@needs_pinocchio
@pytest.mark.parametrize("name", MODELS)
def test_frames_match_pinocchio_forward_kinematics(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    tool_id = pm.getFrameId("tool")
    errs = []
    for ours, (q, _, _) in zip(c.frames(), c.states):
        pin.forwardKinematics(pm, data, q)
        pin.updateFramePlacements(pm, data)
        for k in range(c.model.dof):
            errs.append(rel_err(ours[k], data.oMi[k + 1].homogeneous))
        errs.append(rel_err(ours[-1], data.oMf[tool_id].homogeneous))
    worst = _record(name, "frames", "pinocchio", errs)
    assert worst <= TOL, f"{name}: joint/tool frames differ from Pinocchio by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", MODELS)
def test_tau_matches_pinocchio_rnea(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    errs = [rel_err(t, pin.rnea(pm, data, *s)) for t, s in zip(c.tau(), c.states)]
    worst = _record(name, "tau", "pinocchio", errs)
    assert worst <= TOL, f"{name}: τ differs from pinocchio.rnea by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", MODELS)
def test_mass_matrix_matches_pinocchio_crba(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    errs = [rel_err(M, pin_mass_matrix(pm, data, s[0])) for M, s in zip(c.M(), c.states)]
    worst = _record(name, "M", "pinocchio", errs)
    assert worst <= TOL, f"{name}: M differs from pinocchio.crba by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", MODELS)
def test_gravity_matches_pinocchio(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    errs = [rel_err(G, pin.computeGeneralizedGravity(pm, data, s[0])) for G, s in zip(c.G(), c.states)]
    worst = _record(name, "G", "pinocchio", errs)
    assert worst <= TOL, f"{name}: G differs from pinocchio.computeGeneralizedGravity by {worst:.3e}"


@needs_pinocchio
@pytest.mark.parametrize("name", MODELS)
def test_end_effector_wrench_matches_pinocchio(cases, name):
    c = cases(name)
    pm = c.pin()
    data = pm.createData()
    Rt, pt = c.ch.tool[:3, :3], c.ch.tool[:3, 3]
    errs = []
    for t, (q, _, _), w in zip(c.tau_wrench(), c.states, c.wrenches):
        force = Rt @ w[3:]
        w_n = np.concatenate([Rt @ w[:3] + np.cross(pt, force), force])  # tool frame -> frame n
        errs.append(rel_err(t, pin_tau_wrench(pm, data, q, w_n)))
    worst = _record(name, "tau(f_ext)", "pinocchio", errs)
    assert worst <= TOL, f"{name}: end-effector wrench torques differ from Pinocchio by {worst:.3e}"


# =============================================================================
# The 60-parameter symbolic PUMA
# =============================================================================

def param_degree(expr: sp.Expr, params: frozenset) -> float:
    """Upper bound of the polynomial degree of ``expr`` in ``params`` read off the
    expression DAG (memoised, so shared subexpressions are visited once); ``inf``
    when a parameter sits inside a function, a denominator or a symbolic power."""
    memo: dict[sp.Basic, float] = {}

    def deg(e) -> float:
        hit = memo.get(e)
        if hit is not None:
            return hit
        if e.is_Symbol:
            d = 1.0 if e in params else 0.0
        elif e.is_Atom:
            d = 0.0
        elif e.is_Add:
            d = max(deg(a) for a in e.args)
        elif e.is_Mul:
            d = sum(deg(a) for a in e.args)
        elif e.is_Pow:
            b, x = deg(e.base), deg(e.exp)
            if x > 0:
                d = math.inf
            elif b == 0:
                d = 0.0
            elif e.exp.is_Integer and e.exp > 0:
                d = b * int(e.exp)
            else:
                d = math.inf
        else:  # sin, cos, …: parameter-free arguments only
            d = 0.0 if all(deg(a) == 0 for a in e.args) else math.inf
        memo[e] = d
        return d

    return deg(expr)


def test_param_degree_detects_nonlinearity():
    a, b, x = sp.symbols("a b x", real=True)
    P = frozenset({a, b})
    assert param_degree(3 * a * sp.sin(x) + b * x**2 - sp.cos(x), P) == 1
    assert param_degree(a * b, P) == 2
    assert param_degree(a**2 + b, P) == 2
    assert param_degree(x / a, P) == math.inf
    assert param_degree(sp.sin(a) * x, P) == math.inf
    assert param_degree(x**a, P) == math.inf


@pytest.fixture(scope="module")
def puma_symbolic():
    m = load("puma560")
    syms = inertial_symbols(m)
    s = numeric(symbolic_inertia(m), keep=syms)
    return m, s, syms, dynamics.tau(s)


def test_symbolic_puma_tau_is_linear_in_the_60_parameters(puma_symbolic):
    m, s, syms, tau = puma_symbolic
    assert len(syms) == 60 and set(syms) <= set(s.parameters)
    params = frozenset(syms)
    degrees = [param_degree(e, params) for e in tau]
    assert all(d <= 1 for d in degrees), f"τ is not linear in the inertial parameters: degrees {degrees}"
    # homogeneous: no parameter-free term (gravity too is carried by m and m c)
    at_zero = tau.xreplace({p: 0 for p in syms})
    assert all(sp.expand(e) == 0 for e in at_zero)
    # the free symbols are joint variables and inertial parameters only
    assert set().union(*(e.free_symbols for e in tau)) <= params | set(m.q) | set(m.qd) | set(m.qdd)


def test_symbolic_puma_with_values_is_the_numeric_puma(puma_symbolic, cases):
    m, s, syms, tau = puma_symbolic
    values = dict(s.values)
    assert set(values) == set(syms)
    f = fast_lambdify([list(m.q), list(m.qd), list(m.qdd)], tau.xreplace(values))
    c = cases("puma560")
    errs, errs_np = [], []
    for ours, (q, qd, qdd) in zip(c.tau(), c.states):
        got = _vec_of(f(q, qd, qdd))
        errs.append(rel_err(got, ours))
        errs_np.append(rel_err(got, rnea_np(c.ch, q, qd, qdd)))
    worst = _record("puma560 (60 symbols)", "tau", "numeric τ", errs)
    worst_np = _record("puma560 (60 symbols)", "tau", "numpy", errs_np)
    assert worst <= TOL and worst_np <= TOL, (worst, worst_np)


# =============================================================================
# Summary
# =============================================================================

@needs_pinocchio
def test_report_largest_discrepancies(cases, capsys):
    """Prints the largest relative discrepancies (vs Pinocchio for the PUMA 560 and
    every recorded comparison); the PUMA/Pinocchio numbers are computed here."""
    c = cases("puma560")
    pm = c.pin()
    data = pm.createData()
    worst = {
        "tau": max(rel_err(t, pin.rnea(pm, data, *s)) for t, s in zip(c.tau(), c.states)),
        "M": max(rel_err(M, pin_mass_matrix(pm, data, s[0])) for M, s in zip(c.M(), c.states)),
        "G": max(rel_err(G, pin.computeGeneralizedGravity(pm, data, s[0])) for G, s in zip(c.G(), c.states)),
    }
    lines = ["", "largest relative discrepancy, puma560 vs Pinocchio "
             f"({STATES} states): " + ", ".join(f"{k} {v:.2e}" for k, v in worst.items())]
    for (model, quantity, ref), err in sorted(RESULTS.items()):
        lines.append(f"  {model:22s} {quantity:11s} vs {ref:10s} {err:.2e}")
    with capsys.disabled():
        print("\n".join(lines))
    assert max(worst.values()) <= TOL, worst
