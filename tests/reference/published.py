"""Published robots (example-robot-data) through ``derive emit`` against Pinocchio's reduced model.

A :class:`Case` names a chain of a published URDF (base, tip, joints locked by hand) and what
acts on it (friction, a numeric tool payload, gravity).  :func:`build` runs the command line
(``python -m derive emit``: the whole product), compiles the C it writes into one shared
library, and builds the reference from the URDF alone:

* ``pin.buildModelFromUrdf`` (fixed base) on the URDF with the numbers derive snapped to
  multiples of pi written as those exact values (:func:`as_read`), the payload added to the
  inertia of the tip frame's joint, then ``pin.buildReducedModel`` with every joint off the
  chain locked at the value derive says it locked, which is checked against the rule read
  independently (0, or the limit closest to 0, or ``multiplier * leader + offset`` for a
  ``<mimic>`` follower);
* Pinocchio's gravity is ``R_world_base @ g_base``, so both sides describe the same world.

:func:`measure` draws the states and returns the worst relative error per quantity, where
relative is ``max|a - b| / max(1, max|b|)``; the ``test_*`` functions at the end are the tests
every file of the matrix runs on its own ``built`` fixture.
"""

from __future__ import annotations

import ctypes
import json
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from importlib import metadata
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
STATES = 100
TOLERANCE = 1e-12

pin = pytest.importorskip("pinocchio")


def published(relative: str) -> Path:
    """A URDF of the example-robot-data package (a test dependency)."""
    for f in metadata.files("example-robot-data") or []:
        if str(f).endswith(relative):
            return Path(f.locate())
    pytest.skip(f"example-robot-data has no {relative}")


@dataclass(frozen=True)
class Case:
    """One chain of a published URDF, and what acts on it in the "loaded" emit.

    ``payload``: (mass kg, centre of mass in the tool frame m, inertia about it in tool axes
    as ixx, ixy, ixz, iyy, iyz, izz); ``gravity``: base-frame m/s² for the loaded emit (the
    plain emit keeps the default 0, 0, -9.81); ``friction``: the URDF has ``<dynamics>``.
    """

    name: str
    urdf: str
    base: str | None = None
    tip: str | None = None
    lock: tuple[tuple[str, float], ...] = ()
    friction: bool = False
    payload: tuple | None = None
    gravity: tuple[float, float, float] | None = None
    chain: tuple[str, ...] = ()  # the joints expected on the chain, in order
    expect_tip: str | None = None  # the default tip derive should choose (when ``tip`` is None)
    known_locks: tuple[tuple[str, float], ...] = ()  # lock values read off the URDF by hand


@dataclass
class Emitted:
    """One run of ``derive emit``: its stderr, the compiled functions by quantity."""

    stderr: str
    dll: ctypes.CDLL
    entries: dict

    def __call__(self, quantity: str, **inputs) -> np.ndarray:
        """The output of the generated C function of ``quantity``; inputs by manifest name."""
        entry = self.entries[quantity]
        fn = getattr(self.dll, entry["c"]["symbol"])
        fn.restype = ctypes.c_int
        ins = [np.ascontiguousarray(inputs[i["name"]], dtype=np.float64) for i in entry["inputs"]]
        for i, a in zip(entry["inputs"], ins):
            assert a.size == len(i["symbols"]), (quantity, i["name"])
        (shape,) = [o["shape"] for o in entry["outputs"]]
        out = np.full(shape[0] * shape[1], np.nan)
        assert fn(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in ins + [out]]) == 0
        return out.reshape(shape)


def emit(path: Path, out: Path, case: Case, quantities: str, extra: list[str]) -> Emitted:
    """``python -m derive emit`` for the case's chain, its C compiled into one library."""
    args = [sys.executable, "-m", "derive", "emit", str(path), "--out", str(out), "--quantities", quantities,
            "--id", case.name]
    if case.base:
        args += ["--base", case.base]
    if case.tip:
        args += ["--tip", case.tip]
    if case.lock:
        args += ["--lock=" + ",".join(f"{n}={v!r}" for n, v in case.lock)]
    run = subprocess.run(args + extra, cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    sources = [str(out / e["c"]["source"]) for e in manifest["functions"]]
    lib = out / "librobot.so"
    subprocess.run(["gcc", "-std=c99", "-O1", "-Wall", "-Wextra", "-Werror", "-fPIC", "-shared", *sources,
                    "-o", str(lib), "-lm"], check=True, capture_output=True)
    return Emitted(run.stderr, ctypes.CDLL(str(lib)), {e["quantity"]: e for e in manifest["functions"]})


# --- the URDF read independently of derive -----------------------------------------------------


def mimics(path: Path) -> dict[str, tuple[str, float, float]]:
    """follower -> (leader, multiplier, offset) of every ``<mimic>`` on a moving joint."""
    out = {}
    for joint in ET.parse(path).getroot().findall("joint"):
        m = joint.find("mimic")
        if m is not None and joint.get("type") != "fixed":
            out[joint.get("name")] = (m.get("joint"), float(m.get("multiplier", 1)), float(m.get("offset", 0)))
    return out


def expected_lock(full, path: Path, chain: set[str], given: dict[str, float]) -> dict[str, float]:
    """The value every joint off the chain should be locked at: given by hand, else 0 when
    Pinocchio's limits hold 0 (a continuous joint always), else the limit closest to 0; a
    mimic follower ``multiplier * leader + offset``."""
    followers = mimics(path)
    values = {}
    for jid in range(1, full.njoints):
        name = full.names[jid]
        if name in chain:
            continue
        j = full.joints[jid]
        lo, hi = full.lowerPositionLimit[j.idx_q], full.upperPositionLimit[j.idx_q]
        values[name] = given.get(name, 0.0 if j.nq == 2 or lo <= 0 <= hi else min((lo, hi), key=abs))
    for name, (leader, k, offset) in followers.items():
        if name not in chain and name not in given:
            values[name] = k * values[leader] + offset
    return values


SNAPPED = re.compile(r"(link|joint) '([^']+)'\.([\w.]+)\.(\w+)\[(\d)\]")


def snapped_field(where: str) -> tuple[str, str, str, int]:
    """derive's name of a snapped number, ``link 'x'.inertial.origin.rpy[1]``, as (an ElementTree
    path of the element, e.g. ``link[@name='x']/inertial/origin``, attribute, index)."""
    m = SNAPPED.fullmatch(where)
    assert m, where
    kind, name, element, attribute, index = m.groups()
    return f"{kind}[@name='{name}']/{element.replace('.', '/')}", attribute, int(index), name


def as_read(path: Path, snapped, folder: Path) -> Path:
    """A copy of the URDF with each number derive snapped (``(where, text, exact value)``) written
    as the double nearest its exact value: Pinocchio then models the numbers derive models.
    (Snapping 3.14159265359 to pi moves an angle by 2e-13; a few of them move Kinova's tau by
    1.3e-12, more than the tolerance.  How far snapping may move a number is tested on `show`.)"""
    if not snapped:
        return path
    tree = ET.parse(path)
    for where, text, value in snapped:
        element_path, attribute, index, _ = snapped_field(where)
        element = tree.getroot().find(element_path)
        numbers = element.get(attribute).split()
        assert numbers[index] == text, (where, numbers, text)
        numbers[index] = repr(float(value))
        element.set(attribute, " ".join(numbers))
    folder.mkdir(parents=True, exist_ok=True)
    out = folder / path.name
    tree.write(out)
    return out


def configuration(model, names, values) -> np.ndarray:
    """Pinocchio's configuration with joints ``names`` at ``values`` (cos, sin for continuous)."""
    q = pin.neutral(model)
    for name, value in zip(names, values):
        j = model.joints[model.getJointId(name)]
        q[j.idx_q:j.idx_q + j.nq] = [np.cos(value), np.sin(value)] if j.nq == 2 else [value]
    return q


@dataclass
class Reference:
    """Pinocchio's reduced model of the chain, with the frames and the joint order to read it by."""

    model: object
    data: object
    names: list[str]
    base: int
    tip: int
    R_world_base: np.ndarray
    damping: np.ndarray  # Pinocchio's reading of <dynamics damping>, chain order
    friction: np.ndarray  # of <dynamics friction>

    def q(self, values) -> np.ndarray:
        return configuration(self.model, self.names, values)

    def v(self, values) -> np.ndarray:
        out = np.zeros(self.model.nv)
        out[self.order] = values
        return out

    @property
    def order(self) -> list[int]:
        return [self.model.joints[self.model.getJointId(n)].idx_v for n in self.names]

    def limits(self) -> tuple[np.ndarray, np.ndarray]:
        """Per chain joint the range to draw q from: the limits where finite, else [-pi, pi]."""
        lo, hi = [], []
        for n in self.names:
            j = self.model.joints[self.model.getJointId(n)]
            a, b = self.model.lowerPositionLimit[j.idx_q], self.model.upperPositionLimit[j.idx_q]
            finite = j.nq == 1 and np.isfinite(a) and np.isfinite(b) and b - a < 1e6
            lo.append(a if finite else -np.pi)
            hi.append(b if finite else np.pi)
        return np.array(lo), np.array(hi)


def body(payload) -> "pin.Inertia":
    """The payload (m, c, ixx..izz about c) as Pinocchio's inertia, in the tool frame."""
    m, c, (ixx, ixy, ixz, iyy, iyz, izz) = payload
    return pin.Inertia(m, np.array(c, float), np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]]))


def reference(path: Path, case: Case, chain: list[str], locked: dict[str, float], tip: str,
              payload=None, gravity=(0.0, 0.0, -9.81)) -> Reference:
    """Pinocchio's model of ``path`` with every joint but ``chain`` locked at ``locked``,
    a payload (m, c, I6) on the tip frame, gravity given in the base frame."""
    full = pin.buildModelFromUrdf(str(path))
    base = case.base or root_link(path)
    if payload is not None:
        frame = full.frames[full.getFrameId(tip, pin.BODY)]
        full.inertias[frame.parentJoint] = full.inertias[frame.parentJoint] + frame.placement.act(body(payload))
    # buildReducedModel looks frames up by joint name alone, which fails where a link is named as a
    # joint (ANYmal's LF_HAA ...): such BODY frames get a suffix, and are looked up by it
    renamed = {}
    for i, frame in enumerate(full.frames):
        if frame.type == pin.BODY and frame.name in full.names:
            renamed[frame.name] = full.frames[i].name = frame.name + "__link"
    off = [n for n in full.names[1:] if n not in chain]
    assert set(locked) == set(off), "a lock value for every joint off the chain"
    qref = configuration(full, off, [locked[n] for n in off])
    model = pin.buildReducedModel(full, [full.getJointId(n) for n in off], qref)
    assert list(model.names[1:]) == list(chain), "the reduced model's joints are not the chain, in order"
    data = model.createData()
    fb, ft = (model.getFrameId(renamed.get(n, n), pin.BODY) for n in (base, tip))
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    R = data.oMf[fb].rotation.copy()
    model.gravity = pin.Motion(R @ np.array(gravity, float), np.zeros(3))
    idx = [full.joints[full.getJointId(n)].idx_v for n in chain]
    return Reference(model, model.createData(), list(chain), fb, ft, R, np.array(full.damping)[idx],
                     np.array(full.friction)[idx])


# --- the comparison ----------------------------------------------------------------------------


def relative(a, b) -> float:
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


# Pinocchio's [m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] indexed into our XX, XY, XZ, YY, YZ, ZZ, MX, MY, MZ, M
PIN_TO_OURS = [4, 5, 7, 6, 8, 9, 1, 2, 3, 0]


def parameter_map(R: np.ndarray, p: np.ndarray) -> np.ndarray:
    """10 x 10: our parameters of a body in frame O (XX..ZZ about O, MX..MZ, M) to Pinocchio's
    ([m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] about P) in frame P, x_P = R x_O + p.

    Moved: h_P = R h + m p, J_P = R J_O Rᵀ + (2 h_P·p - m p·p) 1 - (h_P pᵀ + p h_Pᵀ - m p pᵀ)
    (the parallel-axis theorem applied twice, through the centre of mass), linear in (J, h, m).
    """
    A = np.zeros((10, 10))
    for k in range(10):
        e = np.eye(10)[k]
        xx, xy, xz, yy, yz, zz, mx, my, mz, m = e
        J = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
        h = R @ np.array([mx, my, mz]) + m * p
        J = R @ J @ R.T + (2 * h @ p - m * p @ p) * np.eye(3) - (np.outer(h, p) + np.outer(p, h) - m * np.outer(p, p))
        A[:, k] = [m, *h, J[0, 0], J[0, 1], J[1, 1], J[0, 2], J[1, 2], J[2, 2]]
    return A


def states(ref: Reference, seed: int):
    """STATES random (q, qd, qdd): q uniform within the limits (or [-pi, pi]), qd, qdd normal;
    every tenth state has some qd exactly 0 (where sign(0) = 0 matters)."""
    rng = np.random.default_rng(seed)
    lo, hi = ref.limits()
    n = len(lo)
    for k in range(STATES):
        qd = rng.normal(size=n)
        if k % 10 == 0:
            qd[rng.random(n) < 0.5] = 0.0
        yield rng.uniform(lo, hi), qd, rng.normal(size=n)


def mass_matrix(ref: Reference, cq) -> np.ndarray:
    M = np.array(pin.crba(ref.model, ref.data, cq))
    M = np.triu(M) + np.triu(M, 1).T  # some versions fill only the upper triangle
    return M[np.ix_(ref.order, ref.order)]


# --- one robot: derive it, build the reference, measure ---------------------------------------


def root_link(path: Path) -> str:
    """The URDF's root link (no joint's child), read from the file."""
    tree = ET.parse(path).getroot()
    children = {j.find("child").get("link") for j in tree.findall("joint")}  # not <transmission><joint>
    (root,) = [link.get("name") for link in tree.iter("link") if link.get("name") not in children]
    return root


def below_base(path: Path, base: str) -> set[str]:
    """The moving joints whose parent link is the base or below it (read from the file)."""
    joints = ET.parse(path).getroot().findall("joint")
    links, grew = {base}, True
    while grew:
        grew = False
        for j in joints:
            if j.find("parent").get("link") in links and j.find("child").get("link") not in links:
                links.add(j.find("child").get("link"))
                grew = True
    return {j.get("name") for j in joints if j.get("type") != "fixed" and j.find("parent").get("link") in links}


@dataclass
class Built:
    """A case derived through the command line (``plain``: defaults; ``loaded``: friction,
    payload and gravity of the case) and its Pinocchio references."""

    case: Case
    path: Path
    tip: str
    chain: list[str]
    locked: dict[str, float]  # derive's lock values, as select() reports them
    expected_locks: dict[str, float]  # the rule, from the URDF read by Pinocchio and ElementTree
    below: set[str]  # the moving joints below the base, read from the URDF
    pi: np.ndarray  # derive's standard parameters of the chain (regressor column order)
    plain: Emitted
    ref: Reference
    loaded: Emitted | None = None
    ref_loaded: Reference | None = None
    worst: dict = field(default_factory=dict)


def payload_option(payload) -> str:
    m, c, inertia = payload
    return f"m={m!r},c={','.join(map(repr, c))},I={','.join(map(repr, inertia))}"


def build(case: Case, tmp: Path) -> Built:
    """Emit the case (twice when it has loads), compile, build the references, measure."""
    from derive.dynamics.regressor import parametrised
    from derive.models.selection import Selection, select
    from derive.models.urdf import load_urdf

    path = published(case.urdf)
    lock = tuple((n, v) for n, v in case.lock)
    chain = load_urdf(path, base=case.base, tip=case.tip, lock=dict(lock))
    chosen = select(path, Selection(base=case.base, tip=case.tip, lock=lock), model_id=case.name)
    names = [j.name for j in chosen.model.joints]
    assert names == [j.name for j in chain.model.joints]
    if case.chain:
        assert names == list(case.chain), names
    if case.expect_tip:
        assert chain.tip == case.expect_tip, chain.tip
    locked = {n: float(v) for n, v in chosen.locked}
    full = pin.buildModelFromUrdf(str(path))
    expected = expected_lock(full, path, set(names), dict(case.lock))
    _, pi, values = parametrised(chosen.model)
    pi = np.array([float(values[s]) for s in pi])
    plain = emit(path, tmp / "plain", case, "fk,jacobian,frames,tau,M,g,regressor", [])
    read = as_read(path, chosen.snapped, tmp / "as-read")
    # joints above the base (or beside it) cannot move the chain: Pinocchio holds them by the rule too
    values = {**expected, **locked}
    built = Built(case, path, chain.tip, names, locked, expected, below_base(path, case.base or root_link(path)),
                  pi, plain, reference(read, case, names, values, chain.tip))
    extra = []
    if case.friction:
        extra += ["--friction", "full"]
    if case.payload:
        extra += ["--payload=" + payload_option(case.payload)]  # "=": the text may start with "-"
    if case.gravity:
        extra += ["--gravity=" + ",".join(map(repr, case.gravity))]
    if extra:
        built.loaded = emit(path, tmp / "loaded", case, "tau,M,g,regressor", extra)
        built.ref_loaded = reference(read, case, names, values, chain.tip, case.payload,
                                     case.gravity or (0.0, 0.0, -9.81))
    built.worst = measure(built)
    print(f"\n  {case.name:<14} {len(names)} joints vs pinocchio (worst relative error): "
          + ", ".join(f"{k} {v:.1e}" for k, v in built.worst.items() if isinstance(v, float)))
    return built


def _regressor_map(ref: Reference, frames: np.ndarray) -> np.ndarray:
    """Block-diagonal map of our parameters (joint frames of derive) to Pinocchio's (its joint
    frames), from the pose of each of our joint frames in Pinocchio's joint frame."""
    n = len(ref.names)
    A = np.zeros((10 * n, 10 * n))
    for k, name in enumerate(ref.names):
        oMi = ref.data.oMi[ref.model.getJointId(name)].homogeneous
        S = np.linalg.inv(oMi) @ ref.data.oMf[ref.base].homogeneous @ frames[4 * k:4 * k + 4]
        A[10 * k:10 * k + 10, 10 * k:10 * k + 10] = parameter_map(S[:3, :3], S[:3, 3])
    return A


def measure(b: Built) -> dict:
    """Worst relative errors over STATES random states, per quantity (keys ending in '+' are the
    loaded emit); ``rank`` holds (rank of our stacked regressor, of Pinocchio's)."""
    worst: dict = {}

    def note(key, ours, want):
        worst[key] = max(worst.get(key, 0.0), relative(ours, want))

    ref, n = b.ref, len(b.chain)
    order = ref.order
    Ys, Yp = [], []
    A0 = None
    for q, qd, qdd in states(ref, seed=sum(map(ord, b.case.name))):
        cq, cv, ca = ref.q(q), ref.v(qd), ref.v(qdd)
        pin.framesForwardKinematics(ref.model, ref.data, cq)
        Tb = ref.data.oMf[ref.base]
        note("fk", b.plain("fk", q=q), (Tb.inverse() * ref.data.oMf[ref.tip]).homogeneous)
        pin.computeJointJacobians(ref.model, ref.data, cq)
        J = pin.getFrameJacobian(ref.model, ref.data, ref.tip, pin.LOCAL_WORLD_ALIGNED)[:, order]
        Rt = Tb.rotation.T  # world axes -> base axes; Pinocchio's rows (v, w), ours (w, v)
        note("J", b.plain("jacobian", q=q), np.vstack([Rt @ J[3:], Rt @ J[:3]]))
        tau = np.array(pin.rnea(ref.model, ref.data, cq, cv, ca))[order]
        note("tau", b.plain("tau", q=q, qd=qd, qdd=qdd).ravel(), tau)
        note("M", b.plain("M", q=q), mass_matrix(ref, cq))
        note("g", b.plain("g", q=q).ravel(), np.array(pin.computeGeneralizedGravity(ref.model, ref.data, cq))[order])
        frames = b.plain("frames", q=q)
        if b.loaded is not None:
            _measure_loaded(b, note, q, qd, qdd, frames)
        pin.framesForwardKinematics(ref.model, ref.data, cq)
        A = _regressor_map(ref, frames)
        A0 = A if A0 is None else A0
        note("A const", A, A0)  # the frames of the two models differ by constant poses only
        Y = b.plain("regressor", q=q, qd=qd, qdd=qdd)
        assert Y.shape == (n, 10 * n)
        Y_pin = np.array(pin.computeJointTorqueRegressor(ref.model, ref.data, cq, cv, ca))[order][:, _columns(ref)]
        note("Y", Y, Y_pin @ A)
        note("Y pi", Y @ b.pi, tau)
        Ys.append(Y)
        Yp.append(Y_pin)
    worst["rank"] = tuple(_rank(np.vstack(Y)) for Y in (Ys, Yp))
    return worst


def _rank(Y: np.ndarray) -> int:
    """Numerical rank, singular values above 1e-9 of the largest (numpy's default, ~1e-13 here,
    splits the singular values of unidentifiable combinations that are zero but for rounding)."""
    s = np.linalg.svd(Y, compute_uv=False)
    return int(np.sum(s > 1e-9 * s[0]))


def _columns(ref: Reference) -> list[int]:
    """Pinocchio's regressor columns in chain order (10 per joint, by joint index)."""
    ids = [ref.model.getJointId(n) for n in ref.names]
    return [10 * (i - 1) + k for i in ids for k in range(10)]


def _measure_loaded(b: Built, note, q, qd, qdd, frames) -> None:
    """The loaded emit: τ = rnea (payload, gravity) + damping q̇ + friction sign(q̇), M, g,
    and the regressor: Pinocchio's columns, then per joint (q̇_j, sign(q̇_j), 1)."""
    ref, n = b.ref_loaded, len(b.chain)
    order = ref.order
    cq, cv, ca = ref.q(q), ref.v(qd), ref.v(qdd)
    fv = ref.damping if b.case.friction else np.zeros(n)
    fc = ref.friction if b.case.friction else np.zeros(n)
    friction = fv * qd + fc * np.sign(qd)
    tau = np.array(pin.rnea(ref.model, ref.data, cq, cv, ca))[order] + friction
    note("tau+", b.loaded("tau", q=q, qd=qd, qdd=qdd).ravel(), tau)
    note("M+", b.loaded("M", q=q), mass_matrix(ref, cq))
    note("g+", b.loaded("g", q=q).ravel(), np.array(pin.computeGeneralizedGravity(ref.model, ref.data, cq))[order])
    pin.framesForwardKinematics(ref.model, ref.data, cq)
    A = _regressor_map(ref, frames)
    Y = b.loaded("regressor", q=q, qd=qd, qdd=qdd)
    Y_pin = np.array(pin.computeJointTorqueRegressor(ref.model, ref.data, cq, cv, ca))[order][:, _columns(ref)]
    columns = Y_pin @ A
    if b.case.friction:  # Khalil's friction columns FVj, FCj, OFFj after the inertial ones
        F = np.zeros((n, 3 * n))
        for j in range(n):
            F[j, 3 * j:3 * j + 3] = qd[j], np.sign(qd[j]), 1.0
        columns = np.hstack([columns, F])
    assert Y.shape == columns.shape, (Y.shape, columns.shape)
    note("Y+", Y, columns)
    # τ = Y π with π: ours, the payload moved into the last joint frame, the friction Pinocchio read
    pi = b.pi.copy()
    if b.case.payload:
        P = np.linalg.inv(frames[-4:]) @ b.plain("fk", q=q)  # the tool frame in our last joint frame
        pi[-10:] += pin.SE3(P[:3, :3], P[:3, 3]).act(body(b.case.payload)).toDynamicParameters()[PIN_TO_OURS]
    if b.case.friction:
        pi = np.concatenate([pi, np.ravel([[v, c, 0.0] for v, c in zip(fv, fc)])])
    note("Y+ pi", Y @ pi, tau)


# --- the tests every file of the matrix runs (imported there, on its own ``built`` fixture) ----


def _lock_line(stderr: str) -> tuple[int, list[tuple[str, float]], int]:
    """``derive: locked N joints: a=0, b=-0.888, ... (k more)``: N, the pairs shown, k (no line: 0)."""
    lines = [x for x in stderr.splitlines() if x.startswith("derive: locked ")]
    if not lines:
        return 0, [], 0
    (line,) = lines
    head, _, rest = line.partition(": ")[2].partition(": ")
    count = int(head.split()[1])
    more = 0
    if rest.endswith(" more)"):
        rest, _, tail = rest.rpartition(", ... (")
        more = int(tail.split()[0])
    pairs = [item.split("=") for item in rest.split(", ")]
    return count, [(n, float(sp_value(v))) for n, v in pairs], more


def sp_value(text: str) -> float:
    import sympy as sp

    return float(sp.sympify(text))  # test-side text of our own CLI, not a model file


def test_joints_off_the_chain_are_locked_by_the_rule(built):
    """Every moving joint below the base and off the chain is locked at the rule's value, read
    from the URDF independently (0, the limit closest to 0, or multiplier * leader + offset of a
    <mimic>), as is any other joint derive reports; the line the CLI prints says the same."""
    assert built.below - set(built.chain) <= set(built.locked)
    for name, value in built.locked.items():
        want = built.expected_locks[name]
        assert abs(value - want) <= 1e-15 * max(1.0, abs(want)), (name, value, want)
    for name, value in built.case.known_locks:
        assert built.locked[name] == pytest.approx(value, abs=1e-15), name
    count, shown, more = _lock_line(built.plain.stderr)
    assert count == len(built.locked) == len(shown) + more
    assert all(abs(built.locked[n] - v) <= 1e-15 for n, v in shown), shown


def test_only_joints_below_the_base_are_reported_locked(built):
    """Joints above the base (TALOS's torso, TIAGo's lift) do not move the chain: not "locked"."""
    assert set(built.locked) == built.below - set(built.chain), set(built.locked) ^ (built.below - set(built.chain))


def test_fk_and_jacobian_match_pinocchio(built):
    assert max(built.worst["fk"], built.worst["J"]) <= TOLERANCE, built.worst


def test_tau_M_g_match_pinocchio(built):
    assert max(built.worst[k] for k in ("tau", "M", "g")) <= TOLERANCE, built.worst


def test_regressor_matches_pinocchio_column_by_column(built):
    """Y = Y_pin A, A the constant map between the two models' joint frames (checked constant);
    Y π_ours = rnea; the stacked regressors have the same rank."""
    w = built.worst
    assert max(w["A const"], w["Y"], w["Y pi"]) <= TOLERANCE, w
    assert w["rank"][0] == w["rank"][1], w["rank"]


def test_friction_payload_and_gravity_match_pinocchio(built):
    """The loaded emit (--friction full, --payload, --gravity of the case): τ - rnea = damping q̇
    + friction sign(q̇) with Pinocchio's reading of <dynamics>, M, g, and the regressor."""
    if built.loaded is None:
        pytest.skip(f"{built.case.name}: the case sets no friction, payload or gravity")
    w = built.worst
    assert max(w[k] for k in ("tau+", "M+", "g+", "Y+", "Y+ pi")) <= TOLERANCE, w
