"""URDF trees written as text, and a numeric reference of their motion read from that text alone.

- :func:`urdf_text`: the URDF of links (mass, centre of mass, inertia with products, inertial rpy)
  and joints (revolute, continuous, prismatic, fixed); :func:`humanoid_text`: a torso with two arms,
  two legs and a head of seeded random geometry and inertias (the trees of ``bench/trees.py``).
- :class:`UrdfBodies`: the float data of every link and joint, parsed with ``xml.etree`` (not
  derive's reader), and :meth:`UrdfBodies.poses`: the world pose of every link for a root pose and
  joint values by name (URDF: child frame = origin · motion about or along the axis in the child
  frame; rpy as Rz(yaw) Ry(pitch) Rx(roll)).
- The root's configuration space in Pinocchio's layout (:func:`root_pose`, :func:`integrate`):
  free flyer q = (x, y, z, qx, qy, qz, qw), v = (v, ω) in the root frame, integrated to first
  order as position += R v dt, quaternion ← quaternion ⊗ exp(ω dt / 2); planar q = (x, y, cos θ,
  sin θ), v = (vx, vy, ωz) in the root frame.
- :func:`body_rates`: each link's angular velocity and the velocity of its centre of mass (world
  axes) by central differences of its world pose along q ⊕ v t; from them
  :func:`kinetic_energy` (Σ ½ m |v_c|² + ½ ωᵀ I_c ω), :func:`centre_of_mass` and
  :func:`centroidal_momentum` (linear, then angular about the centre of mass).

Lengths in m, masses in kg, inertias in kg m², angles in rad.
"""

from __future__ import annotations

import math
import random
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import numpy as np

# --- text ---------------------------------------------------------------------------------------


def _numbers(xs) -> str:
    return " ".join(x if isinstance(x, str) else repr(float(x)) for x in xs)


def link_xml(name: str, mass=None, com=(0, 0, 0), inertia=(0, 0, 0, 0, 0, 0), rpy=(0, 0, 0)) -> str:
    """A link; ``inertia`` is (ixx, ixy, ixz, iyy, iyz, izz) about the centre of mass in the axes of
    the inertial frame at ``com`` turned by ``rpy``; no inertial element when ``mass`` is None."""
    if mass is None:
        return f'<link name="{name}"/>'
    ixx, ixy, ixz, iyy, iyz, izz = (_numbers([x]) for x in inertia)
    return (f'<link name="{name}"><inertial><origin xyz="{_numbers(com)}" rpy="{_numbers(rpy)}"/>'
            f'<mass value="{_numbers([mass])}"/><inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" '
            f'iyz="{iyz}" izz="{izz}"/></inertial></link>')


def joint_xml(name: str, kind: str, parent: str, child: str, xyz=(0, 0, 0), rpy=(0, 0, 0), axis=(0, 0, 1)) -> str:
    """A joint of ``kind`` (revolute, continuous, prismatic, fixed): the child frame at ``xyz``, ``rpy``
    in the parent link's frame, ``axis`` in the child frame."""
    limit = '<limit lower="-3" upper="3" effort="10" velocity="10"/>' if kind in ("revolute", "prismatic") else ""
    moving = f'<axis xyz="{_numbers(axis)}"/>' if kind != "fixed" else ""
    return (f'<joint name="{name}" type="{kind}"><parent link="{parent}"/><child link="{child}"/>'
            f'<origin xyz="{_numbers(xyz)}" rpy="{_numbers(rpy)}"/>{moving}{limit}</joint>')


def urdf_text(name: str, links: list[str], joints: list[str]) -> str:
    return f'<?xml version="1.0"?>\n<robot name="{name}">\n' + "\n".join(links + joints) + "\n</robot>\n"


def random_inertia(rng: random.Random, mass: float) -> tuple:
    """Principal moments of a box of ``mass`` (so the triangle inequality holds), about its centre."""
    a, b, c = (rng.uniform(0.05, 0.3) for _ in range(3))
    return (mass * (b * b + c * c) / 12, 0, 0, mass * (a * a + c * c) / 12, 0, mass * (a * a + b * b) / 12)


LIMBS = ("l_arm", "r_arm", "l_leg", "r_leg")
HUMANOID_SEED = 2718


def humanoid_text(limb_joints: int, head_joints: int = 0, seed: int = HUMANOID_SEED, limbs=LIMBS) -> str:
    """A torso (the root link) with four limbs (``limbs``) of ``limb_joints`` revolute joints each and a
    head of ``head_joints`` (one limb and no head: a serial chain).  Every joint's axis is a random
    direction (three decimals, normalised on load), its origin random in ±0.3 m and its rpy random in
    ±3.1 rad (three decimals: transcendental cos and sin); every link a random box of 0.3 to 5 kg, its
    inertial frame turned by a random rpy (products of inertia) and offset by up to 0.1 m; a fixed
    hand or foot at each limb's end.  Same arguments, same text."""
    rng = random.Random(seed)

    def r3(lo, hi):
        return [round(rng.uniform(lo, hi), 3) for _ in range(3)]

    def body(name):
        mass = round(rng.uniform(0.3, 5.0), 3)
        return link_xml(name, mass, r3(-0.1, 0.1), random_inertia(rng, mass), r3(-3.1, 3.1))

    links, joints = [body("torso")], []
    for limb, n in [(limb, limb_joints) for limb in limbs] + [("head", head_joints)]:
        parent = "torso"
        for k in range(1, n + 1):
            child = f"{limb}_{k}"
            axis = r3(-1, 1)
            if max(abs(a) for a in axis) < 0.1:
                axis[0] = 1.0
            links.append(body(child))
            joints.append(joint_xml(f"{limb}_j{k}", "revolute", parent, child, r3(-0.3, 0.3), r3(-3.1, 3.1), axis))
            parent = child
        if n and limb != "head":
            end = f"{limb}_end"
            links.append(body(end))
            joints.append(joint_xml(f"{limb}_fixed", "fixed", parent, end, r3(-0.1, 0.1), r3(-3.1, 3.1)))
    return urdf_text(f"humanoid_{limb_joints}x{len(limbs)}_{head_joints}", links, joints)


# --- numbers ------------------------------------------------------------------------------------


def rpy_matrix(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp_, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp_], [0, 1, 0], [-sp_, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def axis_angle(axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues: the rotation by ``angle`` about the unit ``axis``."""
    K = skew(axis)
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def skew(w) -> np.ndarray:
    return np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]], float)


def vee(W: np.ndarray) -> np.ndarray:
    """ω of a skew matrix (its antisymmetric part, so a numeric Ṙ Rᵀ reads right)."""
    A = (W - W.T) / 2
    return np.array([A[2, 1], A[0, 2], A[1, 0]])


def quaternion_matrix(x, y, z, w) -> np.ndarray:
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


def quaternion_product(a, b) -> np.ndarray:
    """a ⊗ b of quaternions (x, y, z, w)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return np.array([aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
                     aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz])


def root_pose(kind: str, q_root) -> tuple[np.ndarray, np.ndarray]:
    """(R, p) of the root frame in the world from the root's coordinates."""
    if kind == "fixed":
        return np.eye(3), np.zeros(3)
    if kind == "free":
        return quaternion_matrix(*q_root[3:7]), np.array(q_root[:3], float)
    x, y, c, s = q_root
    t = math.atan2(s, c)
    return np.array([[math.cos(t), -math.sin(t), 0], [math.sin(t), math.cos(t), 0], [0, 0, 1]]), np.array([x, y, 0.0])


def integrate(kind: str, q_root, v_root, dt: float) -> np.ndarray:
    """q_root ⊕ v_root dt, to first order in dt (see the module docstring)."""
    q_root, v_root = np.asarray(q_root, float), np.asarray(v_root, float)
    if kind == "fixed":
        return q_root
    R, p = root_pose(kind, q_root)
    if kind == "free":
        w = v_root[3:] * dt / 2
        angle = np.linalg.norm(w)
        turn = np.append(np.sin(angle) / angle * w if angle else w, math.cos(angle))
        return np.concatenate([p + R @ v_root[:3] * dt, quaternion_product(q_root[3:], turn)])
    t = math.atan2(q_root[3], q_root[2]) + v_root[2] * dt
    xy = p[:2] + R[:2, :2] @ v_root[:2] * dt
    return np.array([xy[0], xy[1], math.cos(t), math.sin(t)])


ROOT_SIZES = {"fixed": (0, 0), "free": (7, 6), "planar": (4, 3)}  # (nq, nv) of the root


def random_root(kind: str, rng: np.random.Generator) -> np.ndarray:
    if kind == "free":
        quat = rng.normal(size=4)
        return np.concatenate([rng.uniform(-1, 1, 3), quat / np.linalg.norm(quat)])
    if kind == "planar":
        t = rng.uniform(-math.pi, math.pi)
        return np.array([*rng.uniform(-1, 1, 2), math.cos(t), math.sin(t)])
    return np.zeros(0)


@dataclass(frozen=True)
class Body:
    mass: float
    com: np.ndarray  # in the link frame
    inertia: np.ndarray  # about the centre of mass, link axes


@dataclass(frozen=True)
class JointData:
    name: str
    kind: str
    parent: str
    child: str
    R: np.ndarray  # origin rotation
    t: np.ndarray  # origin translation
    axis: np.ndarray  # unit, child frame


class UrdfBodies:
    """The links and joints of a URDF file as floats (see the module docstring)."""

    def __init__(self, text: str):
        robot = ET.fromstring(text)
        self.bodies: dict[str, Body] = {}
        self.links: list[str] = []
        for link in robot.findall("link"):
            name = link.get("name")
            self.links.append(name)
            inertial = link.find("inertial")
            if inertial is None:
                continue
            origin = inertial.find("origin")
            xyz = _vector(origin, "xyz") if origin is not None else np.zeros(3)
            rpy = _vector(origin, "rpy") if origin is not None else np.zeros(3)
            i = inertial.find("inertia")
            ixx, ixy, ixz, iyy, iyz, izz = (float(i.get(k, 0)) for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz"))
            I = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            R = rpy_matrix(*rpy)
            self.bodies[name] = Body(float(inertial.find("mass").get("value")), xyz, R @ I @ R.T)
        self.joints: dict[str, JointData] = {}
        for j in robot.findall("joint"):
            origin = j.find("origin")
            axis = j.find("axis")
            a = _vector(axis, "xyz") if axis is not None else np.array([1.0, 0, 0])
            self.joints[j.get("name")] = JointData(
                j.get("name"), j.get("type"), j.find("parent").get("link"), j.find("child").get("link"),
                rpy_matrix(*_vector(origin, "rpy")), _vector(origin, "xyz"), a / np.linalg.norm(a))
        children = {j.child for j in self.joints.values()}
        self.root = next(name for name in self.links if name not in children)

    def poses(self, R0: np.ndarray, p0: np.ndarray, q: dict[str, float]) -> dict[str, tuple[np.ndarray, np.ndarray]]:
        """World (R, p) of every link, the root link at (R0, p0); ``q``: moving joint name -> value."""
        out = {self.root: (R0, p0)}
        pending = list(self.joints.values())
        while pending:
            rest = []
            for j in pending:
                if j.parent not in out:
                    rest.append(j)
                    continue
                R, p = out[j.parent]
                Rj, tj = R @ j.R, p + R @ j.t
                if j.kind in ("revolute", "continuous"):
                    Rj = Rj @ axis_angle(j.axis, q[j.name])
                elif j.kind == "prismatic":
                    tj = tj + Rj @ j.axis * q[j.name]
                out[j.child] = (Rj, tj)
            if len(rest) == len(pending):
                raise ValueError("links unreachable from the root")
            pending = rest
        return out


def _vector(element, key: str) -> np.ndarray:
    return np.array([float(x) for x in element.get(key, "0 0 0").split()])


class State:
    """A configuration (root coordinates, joint values by name) and a velocity, along which the
    links move as q ⊕ v t."""

    def __init__(self, kind: str, names: list[str], q_root, q_joints, v_root, v_joints):
        self.kind, self.names = kind, list(names)
        self.q_root, self.q = np.asarray(q_root, float), np.asarray(q_joints, float)
        self.v_root, self.v = np.asarray(v_root, float), np.asarray(v_joints, float)

    def at(self, t: float) -> tuple[np.ndarray, dict[str, float]]:
        """(root coordinates, joint values by name) at q ⊕ v t."""
        return integrate(self.kind, self.q_root, self.v_root, t), dict(zip(self.names, self.q + self.v * t))

    def shifted(self, t: float) -> "State":
        """The state at q ⊕ v t, with the same velocity."""
        q_root, q = self.at(t)
        return State(self.kind, self.names, q_root, [q[n] for n in self.names], self.v_root, self.v)

    @property
    def velocity(self) -> np.ndarray:
        """v: the root's, then the joints'."""
        return np.concatenate([self.v_root, self.v])

    def poses(self, urdf: UrdfBodies, t: float = 0.0):
        q_root, q = self.at(t)
        return urdf.poses(*root_pose(self.kind, q_root), q)


def body_rates(urdf: UrdfBodies, state: State, h: float = 1e-6) -> dict[str, tuple]:
    """Per link: (R, p, ω, velocity of the link origin, centre of mass, its velocity), world axes, by
    central differences of the world poses at q ⊕ ±v h."""
    now, ahead, behind = state.poses(urdf), state.poses(urdf, h), state.poses(urdf, -h)
    out = {}
    for name, (R, p) in now.items():
        (Ra, pa), (Rb, pb) = ahead[name], behind[name]
        w = vee((Ra - Rb) / (2 * h) @ R.T)
        c = urdf.bodies[name].com if name in urdf.bodies else np.zeros(3)
        vc = ((pa + Ra @ c) - (pb + Rb @ c)) / (2 * h)
        out[name] = (R, p, w, (pa - pb) / (2 * h), p + R @ c, vc)
    return out


def kinetic_energy(urdf: UrdfBodies, state: State) -> float:
    """Σ over the links of ½ m |v_c|² + ½ ωᵀ I_c ω (I_c in world axes)."""
    total = 0.0
    for name, (R, _, w, _, _, vc) in body_rates(urdf, state).items():
        if name in urdf.bodies:
            b = urdf.bodies[name]
            total += 0.5 * b.mass * vc @ vc + 0.5 * w @ (R @ b.inertia @ R.T) @ w
    return total


def moving_bodies(urdf: UrdfBodies, kind: str) -> list[str]:
    """The links that count in the centre of mass: all of them, but on a fixed root only those below
    a moving joint (the root link and what is fixed to it are the world's, as in Pinocchio)."""
    if kind != "fixed":
        return list(urdf.bodies)
    world, changed = {urdf.root}, True
    while changed:
        changed = False
        for j in urdf.joints.values():
            if j.kind == "fixed" and j.parent in world and j.child not in world:
                world.add(j.child)
                changed = True
    return [name for name in urdf.bodies if name not in world]


def centre_of_mass(urdf: UrdfBodies, state: State) -> np.ndarray:
    poses = state.poses(urdf)
    names = moving_bodies(urdf, state.kind)
    mass = sum(urdf.bodies[n].mass for n in names)
    return sum(urdf.bodies[n].mass * (poses[n][1] + poses[n][0] @ urdf.bodies[n].com) for n in names) / mass


def centroidal_momentum(urdf: UrdfBodies, state: State) -> np.ndarray:
    """(linear momentum, angular momentum about the centre of mass), world axes."""
    rates = body_rates(urdf, state)
    c = centre_of_mass(urdf, state)
    linear, angular = np.zeros(3), np.zeros(3)
    for name in moving_bodies(urdf, state.kind):
        b = urdf.bodies[name]
        R, _, w, _, pc, vc = rates[name]
        linear += b.mass * vc
        angular += b.mass * np.cross(pc - c, vc) + R @ b.inertia @ R.T @ w
    return np.concatenate([linear, angular])
