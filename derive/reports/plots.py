"""The figures of thesis 3.3-3.4, redrawn from our trajectories (PNG, generated/trajectories/).

Each figure shows both IK branches (elbow_down solid, elbow_up dashed).  Output is
byte-reproducible on every machine: the figures are drawn from the numbers as written to
the CSVs (not from the full-precision samples), the arm's joint positions are computed
from them in mpmath and rounded, and rendering uses the Agg backend with matplotlib's own
default style (no matplotlibrc of the user or of the current folder), its bundled DejaVu
Sans only, fixed size and resolution; derive.reports.png encodes the pixels.  matplotlib's version is pinned in
pyproject.toml because its rasteriser decides the bytes.
"""

from __future__ import annotations

import mpmath
import numpy as np

from derive.kinematics.ik import BRANCHES
from derive.reports.rendering import figure_png, pinned_pyplot
from derive.reports.trajectory import COLUMNS, WORKING_DIGITS, Trajectories

STYLE = {"elbow_down": "-", "elbow_up": "--"}
SIZE = (7.0, 4.2)


def _columns(rows: np.ndarray, *names: str) -> list[np.ndarray]:
    return [rows[:, COLUMNS.index(n)] for n in names]


def _time_figure(plt, samples, path: str, title: str, pairs, panels: int = 1):
    """One panel per pair list entry: (column, label) curves of both branches against t."""
    fig, axes = plt.subplots(panels, 1, figsize=(SIZE[0], SIZE[1] * (1 if panels == 1 else 0.75 * panels)),
                             squeeze=False, sharex=True)
    for ax, (group, ylabel) in zip(axes[:, 0], pairs):
        for branch in BRANCHES:
            rows = samples[(path, branch)]
            t = rows[:, 0]
            for column, label in group:
                ax.plot(t, rows[:, COLUMNS.index(column)], STYLE[branch], label=f"{label} ({branch})")
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7, ncol=2)
    axes[-1, 0].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    return figure_png(fig)


def arm_points(theta1: float, theta2: float) -> tuple[tuple[float, float], tuple[float, float]]:
    """Elbow and tool point (m) of the 2R arm with 1 m links at joint angles (rad).

    Evaluated in mpmath and rounded to the nearest double: the same on every machine
    (NumPy's vectorised cos and sin differ in the last bits from one CPU to another).
    """
    with mpmath.workdps(WORKING_DIGITS):
        a, b = mpmath.mpf(theta1), mpmath.mpf(theta1) + mpmath.mpf(theta2)
        elbow = (mpmath.cos(a), mpmath.sin(a))
        tip = (elbow[0] + mpmath.cos(b), elbow[1] + mpmath.sin(b))
        return (float(elbow[0]), float(elbow[1])), (float(tip[0]), float(tip[1]))


def _configurations(plt, samples, path: str, title: str) -> bytes:
    """The arm drawn every 0.3 s along the path (links 1 m each), one panel per branch."""
    fig, axes = plt.subplots(1, 2, figsize=SIZE, sharey=True)
    for ax, branch in zip(axes, BRANCHES):
        rows = samples[(path, branch)]
        points = [arm_points(a, b) for a, b in zip(*_columns(rows, "theta1", "theta2"))]
        for elbow, tip in points[::30]:
            ax.plot([0, elbow[0], tip[0]], [0, elbow[1], tip[1]], "-o", color="0.45", markersize=3, linewidth=1)
        ax.plot([tip[0] for _, tip in points], [tip[1] for _, tip in points], "r-", linewidth=1.5,
                label="tool path")
        ax.set_title(branch)
        ax.set_xlabel("x [m]")
        ax.set_aspect("equal")
        ax.legend(fontsize=7)
    axes[0].set_ylabel("y [m]")
    fig.suptitle(title)
    fig.tight_layout()
    return figure_png(fig)


ANGLES = ([("theta1", "θ1"), ("theta2", "θ2")], "joint angle [rad]")
RATES = ([("omega1", "θ̇1"), ("omega2", "θ̇2")], "joint velocity [rad/s]")
ACCELERATIONS = ([("epsilon1", "θ̈1"), ("epsilon2", "θ̈2")], "joint acceleration [rad/s²]")
LINKS = ([("tau1_links", "τ1"), ("tau2_links", "τ2")], "torque, links only [N·m]")
MOTORS = ([("tau1", "τ1"), ("tau2", "τ2")], "joint-side torque with motors [N·m]")


def figures(run: Trajectories | None = None) -> dict[str, bytes]:
    """generated/trajectories/<file>.png for the thesis's figures 3.4-3.8 and 3.10-3.17.

    Drawn from the numbers as the CSVs write them, of ``run`` (or of a run of its own).
    """
    samples = (Trajectories() if run is None else run).written_samples
    plt = pinned_pyplot()

    def timed(path, title, pairs, panels=1):
        return _time_figure(plt, samples, path, title, pairs, panels)

    def arms(path, title):
        return _configurations(plt, samples, path, title)

    line, curve = "line x = 1.2 - t, y = 1.5", "curve x = t/1.2 - 1, y = -t²/1.44 + t/0.6"
    out = {
        "fig3_04_line_configurations": arms("line", f"Fig. 3.4: arm configurations, {line}"),
        "fig3_05_06_line_angles": timed("line", "Figs. 3.5, 3.6: joint angles, " + line, [ANGLES]),
        "fig3_07_line_velocities": timed("line", "Fig. 3.7: joint velocities, " + line, [RATES]),
        "fig3_08_line_accelerations": timed("line", "Fig. 3.8: joint accelerations, " + line, [ACCELERATIONS]),
        "fig3_10_line_joint_variables": timed(
            "line", "Fig. 3.10: joint variables, Siciliano's arm on the line", [ANGLES, RATES, ACCELERATIONS],
            panels=3),
        "fig3_11_line_torques_links": timed("line", "Fig. 3.11: torques (links only), " + line, [LINKS]),
        "fig3_12_line_torques_motors": timed("line", "Fig. 3.12: torques with the motors, " + line, [MOTORS]),
        "fig3_13_curve_configurations": arms(
            "curve", "Fig. 3.13: configurations along the printed curve (the parabola y = 1 - x²)"),
        "fig3_14_curve_angles": timed("curve", "Fig. 3.14: joint angles, " + curve, [ANGLES]),
        "fig3_15_curve_velocities": timed("curve", "Fig. 3.15: joint velocities, " + curve, [RATES]),
        "fig3_16_curve_accelerations": timed("curve", "Fig. 3.16: joint accelerations, " + curve, [ACCELERATIONS]),
        "fig3_17_curve_torques": timed("curve", "Fig. 3.17: torques, " + curve, [LINKS, MOTORS], panels=2),
    }
    plt.close("all")
    return {f"trajectories/{name}.png": png for name, png in out.items()}
