"""The tool trajectories of thesis 3.3-3.4 and the joint motion and torques along them.

Two paths, exactly as the thesis prints them, for 0 <= t <= 2.4 s:

* ``line``: x = 1.2 - t, y = 1.5 (3.3 a, application 1);
* ``curve``: x = t/1.2 - 1, y = -t^2/1.44 + t/0.6 (application 2).  The text calls it
  the half circle of radius 1, but the printed y is y^2 of that circle: the curve is
  the parabola y = 1 - x^2 through (-1, 0), (0, 1), (1, 0) (see generated/thesis/ERRATA.md).

The arm is the thesis's planar 2R arm with Siciliano's link lengths, 1 m each.  The
joint motion is the closed form that is also emitted as C (``thesis_planar2_ik_motion_*``):
q = IK(x), qd = J^-1 xd, qdd = J^-1 (xdd - Jdot qd).  Torques are those of
``siciliano_planar2`` (gravity 9.81 m/s^2 along -y): link-only (the thesis's tau1, tau2)
and joint-side with the motors of Siciliano 7.3.2.

The written numbers are the same on every machine: the tool motion is exact (rational
polynomials in t), the joint motion and torques are evaluated in mpmath with
WORKING_DIGITS digits (pure integer arithmetic, no libm or SIMD kernels whose last bits
vary by CPU) and rounded to the nearest double; the CSVs carry WRITTEN_DIGITS significant
digits, and a value below its column's resolution is written as 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import mpmath
import numpy as np
import sympy as sp

from derive import dynamics as dyn
from derive.algebra.expr import symbol
from derive.algebra.program import Program, lambdify
from derive.kinematics.ik import BRANCHES, planar_ik_motion
from derive.models.loader import load
from derive.models.model import numeric

T = symbol("t")
DURATION = sp.Rational(12, 5)
STEP = sp.Rational(1, 100)
WORKING_DIGITS = 40  # decimal digits of the evaluation: its error stays far below the written digits
WRITTEN_DIGITS = 12  # significant digits in the CSVs
COLUMNS = ("t", "theta1", "theta2", "omega1", "omega2", "epsilon1", "epsilon2",
           "tau1_links", "tau2_links", "tau1", "tau2")


class TrajectoryError(ValueError):
    """A point of a path that the arm cannot follow (out of reach or singular)."""


@dataclass(frozen=True)
class Path:
    name: str
    x: sp.Expr
    y: sp.Expr
    title: str
    note: str


PATHS = {
    "line": Path("line", sp.Rational(6, 5) - T, sp.Rational(3, 2),
                 "straight line x = 1.2 - t, y = 1.5 (thesis 3.3 a, application 1)",
                 "from P1 = (1.2, 1.5) to P2 = (-1.2, 1.5) at constant velocity (-1, 0) m/s"),
    "curve": Path("curve", T / sp.Rational(6, 5) - 1, -T**2 / sp.Rational(36, 25) + T / sp.Rational(3, 5),
                  "curve x = t/1.2 - 1, y = -t^2/1.44 + t/0.6 (thesis 3.4, application 2)",
                  "as printed: this is the parabola y = 1 - x^2, not the half circle of radius 1 that the "
                  "text describes (whose y is the square root of the printed y)"),
}


def times() -> list[sp.Rational]:
    """0, 0.01, ..., 2.4 s (241 samples, exact)."""
    return [k * STEP for k in range(int(DURATION / STEP) + 1)]


def arm():
    """The kinematic arm: thesis_planar2 with Siciliano's link lengths (L1 = L2 = 1 m)."""
    return load("thesis_planar2"), {"L1": 1, "L2": 1}


def path_derivatives(name: str) -> tuple[sp.Matrix, ...]:
    """Position, velocity and acceleration of the tool on path ``name``, polynomials in t."""
    path = PATHS[name]
    pos = sp.Matrix([path.x, path.y])
    return pos, pos.diff(T), pos.diff(T, 2)


def _mpf(value) -> mpmath.mpf:
    """An exact rational (or a float, at its binary value) as a number of the working precision."""
    if isinstance(value, sp.Rational):
        return mpmath.mpf(int(value.p)) / int(value.q)
    return mpmath.mpf(value)


def _floats(values) -> np.ndarray:
    return np.array([float(v) for v in values])  # mpmath rounds to the nearest double


class Trajectories:
    """The trajectories of one run: what they need is derived once per object, each path sampled once.

    The arm's joint motion per IK branch (the emitted closed form, evaluated in mpmath), the torque
    functions of Siciliano's arm (links only, and with its motors), the tool motion of each path,
    and the samples.  ``make derive`` makes one and hands it to the CSVs and to the figures; it
    holds nothing beyond its own lifetime.
    """

    def __init__(self):
        self._ik: dict[str, tuple] = {}
        self._torques: dict[bool, object] = {}
        self._paths: dict[str, tuple[sp.Matrix, ...]] = {}

    def ik_motion(self, branch: str):
        """(f, exists, p, messages): the joint motion of ``branch`` and its checks, as mpmath functions."""
        if branch not in self._ik:
            model, lengths = arm()
            symbols, assignments, q, qd, qdd, checks = planar_ik_motion(model, branch)
            program = Program()
            program.assignments.extend(assignments)
            args = [list(symbols["x"]), list(symbols["xd"]), list(symbols["xdd"]), list(model.parameters)]
            f = lambdify(program, args, [list(q), list(qd), list(qdd)], modules="mpmath")
            exists = lambdify(program, args, [c for c, _ in checks], modules="mpmath")
            p = [lengths.get(s.name, 0) for s in model.parameters]  # only L1, L2 enter the kinematics
            self._ik[branch] = (f, exists, p, [m for _, m in checks])
        return self._ik[branch]

    def torque_function(self, motors: bool):
        """τ(q, qd, qdd) of Siciliano's arm as an mpmath function: link-only, or joint-side with motors."""
        if motors not in self._torques:
            model = numeric(load("siciliano_planar2"))
            tau = dyn.tau(model, motors=motors)
            self._torques[motors] = sp.lambdify([list(model.q), list(model.qd), list(model.qdd)], list(tau),
                                                "mpmath")
        return self._torques[motors]

    def exact_tool_motion(self, name: str, t) -> tuple[list[sp.Rational], ...]:
        """Position, velocity, acceleration of the tool at time t, exactly (the paths are polynomials in t)."""
        if name not in self._paths:
            self._paths[name] = path_derivatives(name)
        t = sp.Rational(t)  # a float t is taken at its exact binary value
        return tuple([sp.Rational(v.xreplace({T: t})) for v in part] for part in self._paths[name])

    def exact_joint_motion(self, name: str, branch: str, t) -> tuple[list, list, list]:
        """(q, qd, qdd) as mpmath numbers; call under ``mpmath.workdps(WORKING_DIGITS)``."""
        if branch not in BRANCHES:
            raise ValueError(f"unknown branch {branch!r}; expected one of {BRANCHES}")
        f, exists, p, messages = self.ik_motion(branch)
        x, xd, xdd = ([_mpf(v) for v in part] for part in self.exact_tool_motion(name, t))
        p = [_mpf(sp.Rational(v)) for v in p]
        for value, message in zip(exists(x, xd, xdd, p), messages):
            if not value >= 0:
                raise TrajectoryError(f"path {name!r}, branch {branch}: {message} at t = {float(t):g} s, "
                                      f"tool point (x, y) = ({float(x[0]):.6g}, {float(x[1]):.6g}) m")
        return tuple(f(x, xd, xdd, p))

    def joint_motion(self, name: str, branch: str, t: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(q, qd, qdd) in rad, rad/s, rad/s^2 of the arm following a path at time t (s).

        Evaluated with WORKING_DIGITS decimal digits and rounded to the nearest double, so the
        values are the same on every machine.  TrajectoryError out of reach or at a singularity.
        """
        with mpmath.workdps(WORKING_DIGITS):
            return tuple(_floats(v) for v in self.exact_joint_motion(name, branch, t))

    def torques(self, q, qd, qdd, motors: bool) -> np.ndarray:
        """Joint torques of Siciliano's arm (N m): link-only or joint-side with motors.

        q, qd, qdd in rad, rad/s, rad/s^2 (floats at their binary value, or mpmath numbers).
        """
        with mpmath.workdps(WORKING_DIGITS):
            return _floats(self.torque_function(motors)(*([mpmath.mpf(v) for v in x] for x in (q, qd, qdd))))

    def exact_sample(self, name: str, branch: str) -> list[list[mpmath.mpf]]:
        """Rows of COLUMNS every 0.01 s from 0 to 2.4 s inclusive, with WORKING_DIGITS digits."""
        rows = []
        with mpmath.workdps(WORKING_DIGITS):
            for t in times():
                q, qd, qdd = self.exact_joint_motion(name, branch, t)
                taus = [self.torque_function(motors)(q, qd, qdd) for motors in (False, True)]
                rows.append([_mpf(t), *q, *qd, *qdd, *taus[0], *taus[1]])
        return rows

    @cached_property
    def exact_samples(self) -> dict[tuple[str, str], list[list[mpmath.mpf]]]:
        """exact_sample of every path and branch, keyed by (path, branch)."""
        return {(name, branch): self.exact_sample(name, branch) for name in PATHS for branch in BRANCHES}

    @cached_property
    def all_samples(self) -> dict[tuple[str, str], np.ndarray]:
        """The samples as nearest doubles, keyed by (path, branch)."""
        return {key: np.array([_floats(row) for row in rows]) for key, rows in self.exact_samples.items()}

    @cached_property
    def written_samples(self) -> dict[tuple[str, str], np.ndarray]:
        """The samples as written to the CSVs (rounded): what the figures and the README show."""
        return {key: read_csv(csv_text(rows)) for key, rows in self.exact_samples.items()}


def tool_motion(name: str, t: float) -> tuple[list[float], list[float], list[float]]:
    """Position (m), velocity (m/s), acceleration (m/s^2) of the tool on a path at time t (s)."""
    return tuple([float(v) for v in part] for part in Trajectories().exact_tool_motion(name, t))


def column_floors(rows) -> np.ndarray:
    """Per column, the magnitude at or below which a value is written as 0.

    The last written digit of the column's largest value: a smaller value is below the
    resolution of the column (and would otherwise show only rounding noise, e.g. 1e-16 for
    a rate that is exactly 0).
    """
    largest = np.max(np.abs(np.array([[float(v) for v in row] for row in rows])), axis=0)
    return largest * float(f"1e-{WRITTEN_DIGITS}")  # a literal, not pow()


def number_text(value, floor: float = 0.0) -> str:
    """``value`` (an mpmath number or a float) with WRITTEN_DIGITS significant digits, or "0" at or
    below ``floor``.

    Rounded from ``value`` itself, not from its nearest double: a value just past a rounding
    boundary (-94.962721147750011) keeps its correct last digit (-94.9627211478).  The
    decimal has fewer than 15 digits, so its nearest double prints back as the same digits.
    """
    if abs(value) <= floor:
        return "0"
    with mpmath.workdps(WORKING_DIGITS):
        decimal = mpmath.nstr(mpmath.mpf(value), WRITTEN_DIGITS, min_fixed=-mpmath.inf, max_fixed=mpmath.inf)
    return f"{float(decimal):.{WRITTEN_DIGITS}g}"


def csv_text(rows) -> str:
    """CSV with the COLUMNS header; WRITTEN_DIGITS significant digits, values below a column's
    resolution as 0 (see column_floors).  ``rows``: mpmath numbers (exact_sample) or floats."""
    floors = column_floors(rows)
    lines = [",".join(COLUMNS)]
    lines += [",".join(number_text(v, f) for v, f in zip(row, floors)) for row in rows]
    return "\n".join(lines) + "\n"


def read_csv(text: str) -> np.ndarray:
    """The rows of a CSV written by csv_text (the header checked)."""
    header, *lines = text.splitlines()
    if header.split(",") != list(COLUMNS):
        raise ValueError(f"unexpected trajectory CSV header {header!r}")
    return np.array([[float(v) for v in line.split(",")] for line in lines])


def summary_md(run: Trajectories) -> str:
    """generated/trajectories/README.md: what the files are, the paths, and the peak torques."""
    out = ["# Trajectories of thesis 3.3-3.4", "",
           "Generated by `make derive` (`derive/reports/trajectory.py`, `derive/reports/plots.py`); do not edit.", "",
           "Siciliano's two-link arm (`derive/models/siciliano_planar2.toml`: links 1 m, centres of mass 0.5 m, "
           "50 kg, 10 kg m^2; motors: gear ratio 100, 5 kg, rotor inertia 0.01 kg m^2), gravity 9.81 m/s^2 "
           "along -y.  `<path>_<branch>.csv` is sampled every 0.01 s from 0 to 2.4 s: angles in rad, "
           "velocities in rad/s, accelerations in rad/s^2, torques in N m (`tau1_links`, `tau2_links`: links "
           "only, the thesis's tau1, tau2; `tau1`, `tau2`: joint-side torques with the motors, Siciliano 7.3.2).  "
           "Branches: `elbow_down` has theta2 > 0, `elbow_up` theta2 < 0.", "", "Paths, as printed:", ""]
    out += [f"- `{p.name}`: {p.title}; {p.note}." for p in PATHS.values()]
    out += ["", "| path | branch | max abs tau1 links | max abs tau2 links | max abs tau1 | max abs tau2 |",
            "|---|---|---:|---:|---:|---:|"]
    for (name, branch), rows in run.written_samples.items():
        peaks = np.max(np.abs(rows[:, 7:11]), axis=0)
        out.append(f"| {name} | {branch} | " + " | ".join(f"{v:.1f}" for v in peaks) + " |")
    out += ["", "Figures `fig3_*.png` redraw the thesis's figures 3.4-3.8 and 3.10-3.17 from these data, both "
            "branches in each.  In the thesis, figures 3.5 and 3.10 reproduce results of its references [23] "
            "and [20]; here they are drawn from our own data for the line."]
    return "\n".join(out) + "\n"


def products(run: Trajectories | None = None) -> dict[str, str]:
    """generated/trajectories/<path>_<branch>.csv and README.md (from ``run``, or a run of its own)."""
    run = Trajectories() if run is None else run
    out = {f"trajectories/{name}_{branch}.csv": csv_text(rows) for (name, branch), rows in run.exact_samples.items()}
    out["trajectories/README.md"] = summary_md(run)
    return out


__all__ = ["PATHS", "COLUMNS", "TrajectoryError", "Trajectories", "times", "tool_motion", "path_derivatives",
           "csv_text", "read_csv", "products"]
