"""Whole published trees (example-robot-data) through ``derive emit`` against Pinocchio.

A :class:`TreeCase` names a URDF, the root joint (``--base-joint fixed|free|planar``), optionally
the frames, the gravity and the quantities.  :func:`build` runs the command line (``python -m
derive emit`` in a subprocess: the whole product) into a temporary folder, compiles all of its C
into one shared library, and builds the reference from the URDF alone:

* ``pin.buildModelFromUrdf`` with ``JointModelFreeFlyer`` / ``JointModelPlanar`` / no root joint,
  on the URDF with the numbers derive snapped to multiples of pi written as those exact values
  (:func:`reference.published.as_read`), gravity set where the case sets it;
* ``<mimic>`` followers (read from the file) stay joints of that model; the inputs are the other
  joints, and every quantity is projected by hand: ``q_full = G q + offset``, ``v_full = G v``,
  ``tau = Gᵀ tau_full``, ``M = Gᵀ M_full G``, ``J = J_full G``;
* the layout the manifest promises is Pinocchio's model read with ``mimic=True`` (its joints with
  coordinates, in q order; its nq, nv), checked by the tests, not assumed: the reference maps
  our joints to Pinocchio's by name.

:func:`measure` draws :data:`STATES` random states (Pinocchio's ``randomConfiguration``, so unit
quaternions, joints within their limits or [-pi, pi]; v, a, tau standard normal, seeded) and
returns the worst relative error ``max|a - b| / max(1, max|b|)`` per quantity, per frame for fk
and jacobian (key ``"fk FL_FOOT"``).  :func:`measure_octave` and :func:`measure_casadi` do the
same for the .m files (all functions at a few states in one Octave run) and the CasADi modules.
"""

from __future__ import annotations

import ctypes
import json
import resource
import subprocess
import sys
import time
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from reference.emitted import c_library, call_c, casadi_function, octave_script, relative, run_octave
from reference.published import ROOT, as_read, mimics, published

pin = pytest.importorskip("pinocchio")

STATES = 100
TOLERANCE = 1e-11
QUANTITIES = ("fk", "jacobian", "tau", "M", "nle", "g", "qdd", "com", "jacobian_com", "centroidal")
PER_FRAME = ("fk", "jacobian")
ROOT_JOINTS = {"fixed": None, "free": "JointModelFreeFlyer", "planar": "JointModelPlanar"}
ROOT_NQ = {"fixed": 0, "free": 7, "planar": 4}
ROOT_NV = {"fixed": 0, "free": 6, "planar": 3}
# the inputs of each quantity, by the names a free or planar root gives them (a fixed root: q, qd, qdd)
INPUTS = {"fk": ("q",), "jacobian": ("q",), "tau": ("q", "v", "a"), "M": ("q",), "nle": ("q", "v"), "g": ("q",),
          "qdd": ("q", "v", "tau"), "com": ("q",), "jacobian_com": ("q",), "centroidal": ("q",)}
FIXED_NAMES = {"v": "qd", "a": "qdd"}
OUTPUTS = {"tau": "tau", "M": "M", "nle": "nle", "g": "g", "qdd": "qdd", "com": "com", "jacobian_com": "Jcom",
           "centroidal": "Ag"}


@dataclass(frozen=True)
class TreeCase:
    """One published URDF (or a file by its absolute path) as a whole tree: ``root`` the
    --base-joint, ``frames`` the --frames (empty: the default, every leaf link), ``gravity`` the
    --gravity (None: the default)."""

    name: str
    urdf: str
    root: str = "free"
    frames: tuple[str, ...] = ()
    gravity: tuple[float, float, float] | None = None
    quantities: tuple[str, ...] = QUANTITIES


@dataclass
class Emitted:
    """One run of ``derive emit``: its folder, manifest entries by quantity, the compiled C."""

    folder: Path
    entries: dict
    lib: ctypes.CDLL
    seconds: float  # wall time of the emit (the subprocess), compiling excluded
    cpu_seconds: float  # its user + system time (the wall time grows on a busy machine)
    compile_seconds: float
    stderr: str


def emit(path: Path, case: TreeCase, out: Path, build: Path) -> Emitted:
    """``python -m derive emit`` of the case into ``out``; all its C compiled into one library."""
    args = [sys.executable, "-m", "derive", "emit", str(path), "--out", str(out), "--id", case.name,
            "--base-joint", case.root, "--quantities", ",".join(case.quantities)]
    if case.frames:
        args += ["--frames", ",".join(case.frames)]
    if case.gravity:
        args += ["--gravity=" + ",".join(map(repr, case.gravity))]
    start, before = time.perf_counter(), resource.getrusage(resource.RUSAGE_CHILDREN)
    run = subprocess.run(args, cwd=ROOT, capture_output=True, text=True)
    seconds, after = time.perf_counter() - start, resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = after.ru_utime + after.ru_stime - before.ru_utime - before.ru_stime
    assert run.returncode == 0, run.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    entries = {e["quantity"]: e for e in manifest["functions"]}
    build.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    lib = c_library(out, entries, ["gcc", "-std=c99", "-Wall", "-Wextra", "-Werror"], build)
    return Emitted(out, entries, lib, seconds, cpu, time.perf_counter() - start, run.stderr)


# --- the URDF read independently of derive -----------------------------------------------------


def leaf_links(path: Path) -> set[str]:
    """The links that are no joint's parent (read from the file)."""
    root = ET.parse(path).getroot()
    parents = {j.find("parent").get("link") for j in root.findall("joint")}  # not <transmission><joint>
    return {link.get("name") for link in root.findall("link")} - parents


def frame_id(model, link: str) -> int:
    """The frame of a link: its BODY frame (ANYmal names links as joints), else any of that name."""
    return model.getFrameId(link, pin.BODY) if model.existFrame(link, pin.BODY) else model.getFrameId(link)


def root_model(path: Path, root: str, mimic: bool = False):
    joint = ROOT_JOINTS[root]
    if joint is None:
        return pin.buildModelFromUrdf(str(path), mimic=mimic)
    return pin.buildModelFromUrdf(str(path), getattr(pin, joint)(), mimic=mimic)


def coordinate_joints(model, root: str) -> list[str]:
    """The joints of a Pinocchio model that have coordinates, but the root joint, in q order."""
    first = 1 if root == "fixed" else 2
    ids = [i for i in range(first, model.njoints) if model.joints[i].nq > 0]
    return [model.names[i] for i in sorted(ids, key=lambda i: model.joints[i].idx_q)]


@dataclass
class Reference:
    """Pinocchio's model of the whole URDF (mimic followers as joints of their own), with the map
    from our coordinates to its coordinates."""

    root: str
    model: object
    data: object
    layout: object  # the model read with mimic=True: the layout the manifest promises
    joints: list[str]  # our joints, q order (``layout``'s, matched by name in the tests)
    coupling: dict[str, tuple[str, float, float]]  # follower -> (free leader, multiplier, offset)
    G: np.ndarray = field(init=False)  # Pinocchio's v = G (our v)

    def __post_init__(self):
        nr = ROOT_NV[self.root]
        self.G = np.zeros((self.model.nv, nr + len(self.joints)))
        self.G[:nr, :nr] = np.eye(nr)
        column = {n: nr + k for k, n in enumerate(self.joints)}
        for i in range(1 if self.root == "fixed" else 2, self.model.njoints):
            name, j = self.model.names[i], self.model.joints[i]
            leader, k, _ = self.coupling.get(name, (name, 1.0, 0.0))
            self.G[j.idx_v, column[leader]] = k

    def configuration(self, q) -> np.ndarray:
        """Pinocchio's q of our q (root coordinates as they are; a continuous joint as cos, sin)."""
        nr = ROOT_NQ[self.root]
        value = dict(zip(self.joints, q[nr:]))
        out = pin.neutral(self.model)
        out[:nr] = q[:nr]
        for i in range(1 if self.root == "fixed" else 2, self.model.njoints):
            name, j = self.model.names[i], self.model.joints[i]
            leader, k, offset = self.coupling.get(name, (name, 1.0, 0.0))
            angle = k * value[leader] + offset
            out[j.idx_q:j.idx_q + j.nq] = [np.cos(angle), np.sin(angle)] if j.nq == 2 else [angle]
        return out

    def ours(self, cq) -> np.ndarray:
        """Our q of a Pinocchio q (the inverse of :meth:`configuration` on the free joints)."""
        nr = ROOT_NQ[self.root]
        values = []
        for name in self.joints:
            j = self.model.joints[self.model.getJointId(name)]
            c = cq[j.idx_q:j.idx_q + j.nq]
            values.append(np.arctan2(c[1], c[0]) if j.nq == 2 else c[0])
        return np.concatenate([cq[:nr], values])

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """randomConfiguration's bounds: root position within [-1, 1] m, joints within their
        limits where finite, else [-pi, pi] (Pinocchio ignores them for quaternions, cos/sin)."""
        lo, hi = np.array(self.model.lowerPositionLimit), np.array(self.model.upperPositionLimit)
        wild = ~((np.abs(lo) < 1e6) & (np.abs(hi) < 1e6))
        lo[wild], hi[wild] = -np.pi, np.pi
        nr = ROOT_NQ[self.root]
        lo[:nr], hi[:nr] = -1.0, 1.0
        return lo, hi


def free_leaders(path: Path) -> dict[str, tuple[str, float, float]]:
    """follower -> (its free leader, multiplier, offset), a chain of mimics composed."""
    direct = mimics(path)
    out = {}
    for name in direct:
        leader, k, offset = name, 1.0, 0.0
        while leader in direct:
            up, k2, o2 = direct[leader]
            leader, k, offset = up, k * k2, k * o2 + offset
        out[name] = (leader, k, offset)
    return out


def reference(path: Path, case: TreeCase) -> Reference:
    model = root_model(path, case.root)
    layout = root_model(path, case.root, mimic=True)
    if case.gravity is not None:
        model.gravity = pin.Motion(np.array(case.gravity, float), np.zeros(3))
    return Reference(case.root, model, model.createData(), layout, coordinate_joints(layout, case.root),
                     free_leaders(path))


# --- states and the values Pinocchio gives at them ---------------------------------------------


@dataclass(frozen=True)
class State:
    q: np.ndarray
    v: np.ndarray
    a: np.ndarray
    tau: np.ndarray

    def inputs(self, entry) -> list[np.ndarray]:
        """The entry's inputs in manifest order, by name (q, v | qd, a | qdd, tau)."""
        given = {"q": self.q, "v": self.v, "qd": self.v, "a": self.a, "qdd": self.a, "tau": self.tau}
        out = [given[i["name"]] for i in entry["inputs"]]
        for i, x in zip(entry["inputs"], out):
            assert len(i["symbols"]) == x.size, (entry["name"], i["name"], len(i["symbols"]), x.size)
        return out


def states(ref: Reference, seed: int, count: int = STATES) -> list[State]:
    """``count`` random states; Pinocchio's randomConfiguration is seeded through ``pin.seed``."""
    rng = np.random.default_rng(seed)
    pin.seed(seed)
    lo, hi = ref.bounds()
    nv = ref.G.shape[1]
    return [State(ref.ours(pin.randomConfiguration(ref.model, lo, hi)), rng.standard_normal(nv),
                  rng.standard_normal(nv), rng.standard_normal(nv)) for _ in range(count)]


def symmetric(M) -> np.ndarray:
    M = np.array(M)
    return np.triu(M) + np.triu(M, 1).T  # crba fills the upper triangle


def pinocchio_values(ref: Reference, frames: list[str], s: State) -> dict[str, list[np.ndarray]]:
    """Per quantity the list of its outputs (fk and jacobian: one per frame, in ``frames`` order)."""
    model, data, G = ref.model, ref.data, ref.G
    cq, cv, ca = ref.configuration(s.q), G @ s.v, G @ s.a
    pin.computeJointJacobians(model, data, cq)
    pin.updateFramePlacements(model, data)
    out: dict[str, list[np.ndarray]] = {"fk": [], "jacobian": []}
    for link in frames:
        fid = frame_id(model, link)
        out["fk"].append(data.oMf[fid].homogeneous.copy())
        J = pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED) @ G
        out["jacobian"].append(np.vstack([J[3:], J[:3]]))  # Pinocchio's rows (v, w), ours (w, v)
    M = G.T @ symmetric(pin.crba(model, data, cq)) @ G
    nle = G.T @ pin.nonLinearEffects(model, data, cq, cv)
    if np.array_equal(G, np.eye(len(G))):
        qdd = np.array(pin.aba(model, data, cq, cv, s.tau))
    else:
        qdd = np.linalg.solve(M, s.tau - nle)
    out.update(tau=[G.T @ pin.rnea(model, data, cq, cv, ca)], M=[M], nle=[nle],
               g=[G.T @ pin.computeGeneralizedGravity(model, data, cq)], qdd=[qdd],
               com=[np.array(pin.centerOfMass(model, data, cq)).reshape(3, 1)],
               jacobian_com=[pin.jacobianCenterOfMass(model, data, cq) @ G],
               centroidal=[pin.computeCentroidalMap(model, data, cq) @ G])
    return out


# --- one tree: emit it, build the reference, measure -------------------------------------------


@dataclass
class Built:
    case: TreeCase
    path: Path  # the published URDF
    emitted: Emitted
    ref: Reference
    frames: list[str]  # the frames the manifest reports (fk's, else jacobian's)
    states: list[State]
    worst: dict = field(default_factory=dict)
    seconds: float = 0.0  # measuring


def build(case: TreeCase, tmp: Path) -> Built:
    from derive.models.tree import load_urdf_tree

    path = Path(case.urdf) if Path(case.urdf).is_absolute() else published(case.urdf)
    emitted = emit(path, case, tmp / "out", tmp / "build")
    read = as_read(path, load_urdf_tree(path).snapped, tmp / "as-read")
    ref = reference(read, case)
    frames = next((e["frames"] for q, e in emitted.entries.items() if q in PER_FRAME), [])
    built = Built(case, path, emitted, ref, list(frames), states(ref, seed=sum(map(ord, case.name))))
    start = time.perf_counter()
    built.worst = measure(built)
    built.seconds = time.perf_counter() - start
    print(f"\n  {case.name:<16} {len(ref.joints)} joints, emit {emitted.seconds:.1f} s (cpu "
          f"{emitted.cpu_seconds:.1f} s), compile "
          f"{emitted.compile_seconds:.1f} s, {STATES} states {built.seconds:.1f} s; worst relative error: "
          + ", ".join(f"{k} {v:.1e}" for k, v in summary(built.worst).items()))
    return built


def key(quantity: str, k: int, frames: list[str]) -> str:
    return f"{quantity} {frames[k]}" if quantity in PER_FRAME else quantity


def summary(worst: dict) -> dict:
    """The worst error per quantity, over its frames (against the C apart)."""
    out: dict[str, float] = {}
    for k, v in worst.items():
        q = k.split(" ")[0] + (" vs C" if k.endswith(" vs C") else "")
        out[q] = max(out.get(q, 0.0), v)
    return out


def c_values(b: Built, entry, s: State) -> list[np.ndarray]:
    code, outs = call_c(b.emitted.lib, entry, s.inputs(entry))
    assert code == 0, (entry["name"], code)
    return [x.reshape(o["shape"]) for x, o in zip(outs, entry["outputs"])]


def measure(b: Built) -> dict:
    """Worst relative error of the C against Pinocchio over the states, per quantity and frame."""
    worst: dict[str, float] = {}
    for s in b.states:
        want = pinocchio_values(b.ref, b.frames, s)
        for quantity, entry in b.emitted.entries.items():
            for k, (got, ref) in enumerate(zip(c_values(b, entry, s), want[quantity], strict=True)):
                name = key(quantity, k, b.frames)
                worst[name] = max(worst.get(name, 0.0), relative(got, ref.reshape(got.shape)))
    return worst


def measure_casadi(b: Built, count: int) -> dict:
    """Worst relative error of the CasADi functions at the first ``count`` states: against
    Pinocchio (keys as :func:`measure`) and against the C (keys ending in ' vs C')."""
    worst: dict[str, float] = {}
    for quantity, entry in b.emitted.entries.items():
        f = casadi_function(b.emitted.folder, entry)
        assert f.n_out() == len(entry["outputs"]), entry["name"]
        for s in b.states[:count]:
            got = f(*s.inputs(entry))
            got = [got] if f.n_out() == 1 else list(got)
            _note(worst, quantity, b, [np.array(x, float) for x in got], s)
    return worst


def measure_octave(b: Built, count: int, tmp: Path) -> dict:
    """As :func:`measure_casadi`, for the .m files: every function at the first ``count`` states,
    in one run of Octave."""
    points = b.states[:count]
    script, files = [], {}
    for quantity, entry in b.emitted.entries.items():
        files[quantity] = tmp / f"{quantity}.out"
        script += octave_script(b.emitted.folder, entry, [s.inputs(entry) for s in points],
                                tmp / f"{quantity}.in", files[quantity])
    run_octave(script, tmp / "driver.m")
    worst: dict[str, float] = {}
    for quantity, entry in b.emitted.entries.items():
        rows = np.loadtxt(files[quantity], ndmin=2)
        assert rows.shape[0] == len(points), quantity
        sizes = np.cumsum([0] + [o["shape"][0] * o["shape"][1] for o in entry["outputs"]])
        assert rows.shape[1] == sizes[-1], quantity
        for row, s in zip(rows, points):
            got = [row[sizes[k]:sizes[k + 1]].reshape(o["shape"]) for k, o in enumerate(entry["outputs"])]
            _note(worst, quantity, b, got, s)
    return worst


def _note(worst: dict, quantity: str, b: Built, got: list[np.ndarray], s: State) -> None:
    entry = b.emitted.entries[quantity]
    want = pinocchio_values(b.ref, b.frames, s)[quantity]
    for k, (x, ref, c) in enumerate(zip(got, want, c_values(b, entry, s), strict=True)):
        assert x.shape == c.shape, (entry["name"], x.shape, c.shape)
        name = key(quantity, k, b.frames)
        worst[name] = max(worst.get(name, 0.0), relative(x, ref.reshape(c.shape)))
        worst[name + " vs C"] = max(worst.get(name + " vs C", 0.0), relative(x, c))


# --- the tests every tree case runs (imported by the test module, on its ``built`` fixture) ------


def check_every_quantity(b: Built) -> None:
    """Every quantity asked for was emitted and measured, every frame of fk and jacobian."""
    assert set(b.emitted.entries) == set(b.case.quantities), set(b.emitted.entries) ^ set(b.case.quantities)
    expected = {q for q in b.case.quantities if q not in PER_FRAME}
    expected |= {f"{q} {f}" for q in b.case.quantities if q in PER_FRAME for f in b.frames}
    assert set(b.worst) == expected, set(b.worst) ^ expected
    bad = {k: v for k, v in b.worst.items() if not v <= TOLERANCE}
    assert not bad, bad


def check_manifest(b: Built) -> None:
    """The layout the manifest gives is Pinocchio's: joints (mimic followers left out), nq, nv, the
    frames (default: the leaf links, in Pinocchio's frame order), input and output names, shapes."""
    layout, root = b.ref.layout, b.case.root
    joints = coordinate_joints(layout, root)
    followers = set(mimics(b.path))
    if not followers:
        assert joints == list(layout.names[1 if root == "fixed" else 2:])
    assert not followers & set(joints)
    leaves = leaf_links(b.path)
    default = sorted(leaves, key=lambda link: frame_id(layout, link))
    frames = list(b.case.frames) or default
    assert len(set(map(frame_id, [layout] * len(frames), frames))) == len(frames)
    nv = layout.nv
    shapes = {"tau": [nv, 1], "M": [nv, nv], "nle": [nv, 1], "g": [nv, 1], "qdd": [nv, 1], "com": [3, 1],
              "jacobian_com": [3, nv], "centroidal": [6, nv]}
    for quantity, e in b.emitted.entries.items():
        assert e["joints"] == joints, (quantity, e["joints"], joints)
        assert (e["nq"], e["nv"]) == (layout.nq, layout.nv), (quantity, e["nq"], e["nv"], layout.nq, layout.nv)
        names = [FIXED_NAMES.get(n, n) if root == "fixed" else n for n in INPUTS[quantity]]
        assert [i["name"] for i in e["inputs"]] == names, (quantity, e["inputs"])
        sizes = {"q": layout.nq, "tau": nv}
        assert [len(i["symbols"]) for i in e["inputs"]] == [sizes.get(n, nv) for n in names], quantity
        outputs = [(o["name"], o["shape"]) for o in e["outputs"]]
        if quantity in PER_FRAME:
            assert e["frames"] == frames, (quantity, e["frames"], frames)
            want = [(f"T_{f}", [4, 4]) if quantity == "fk" else (f"J_{f}", [6, nv]) for f in frames]
        else:
            assert "frames" not in e, quantity
            want = [(OUTPUTS[quantity], shapes[quantity])]
        assert outputs == want, (quantity, outputs, want)
