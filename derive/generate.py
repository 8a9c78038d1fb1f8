"""`make derive`: regenerate everything under generated/ from the shipped models.

All products are computed in memory first, then written by
:func:`derive.codegen.output.write_tree`: into a sibling folder, swapped in atomically
only when every one of them succeeded, so an error, Ctrl-C or a kill leaves
the previous generated/ as it was.  Output is deterministic:
models in sorted order, no timestamps, no tool versions.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

from derive.catalog import functions, functions_for, shipped_workspaces
from derive.codegen.emit import emit_all
from derive.codegen.output import check_target, write_tree
from derive.models.loader import available_models, load_model
from derive.reports.base_parameters import markdown as base_parameters_md
from derive.reports.markdown import dynamics_report, kinematics_report
from derive.reports.ops import ops_md
from derive.reports.plots import figures
from derive.reports.scaling import products as scaling_products
from derive.reports.trajectory import Trajectories, products as trajectory_products
from derive.thesis.outputs import products as thesis_products

REPO_ROOT = Path(__file__).resolve().parent.parent
CLOSED_FORM_DOF = 2  # arms small enough for a readable printed τ


def products(progress: Callable[[str], None] = lambda _: None) -> dict[str, str | bytes]:
    """Relative path → file text (bytes for images), for every generated file."""
    out: dict[str, str | bytes] = {}
    for model_id, path in available_models().items():
        model = load_model(path)
        if model.is_tree:  # the reports compare the forms of one chain; a tree's functions are emitted below
            continue
        progress(f"{model_id}: kinematics")
        out[f"{model_id}/kinematics.md"] = kinematics_report(model, REPO_ROOT)
        if model.dof <= CLOSED_FORM_DOF and any(j.link.mass != 0 for j in model.joints):
            progress(f"{model_id}: dynamics in closed form")
            out[f"{model_id}/dynamics.md"] = dynamics_report(model, REPO_ROOT)
    workspaces = shipped_workspaces()
    for shipped, ws in workspaces:
        if shipped.base_parameters_report:  # found once: the base regressor of the same workspace reuses them
            progress(f"{shipped.model_id}: base parameters")
            out[f"{shipped.model_id}/base_parameters.md"] = base_parameters_md(ws.model, ws.base_parameters)
    progress("deriving the emitted functions")
    out.update(emit_all(functions(workspaces), progress))
    progress("operation counts")
    out["ops.md"] = ops_md(out["manifest.json"])
    progress("scaling study: random chains of 2 to 12 joints")
    out.update(scaling_products(functions_for))
    progress("thesis diff: checking every transcribed formula")
    out.update(thesis_products())
    progress("trajectories of thesis 3.3-3.4: joint motion, torques, figures")
    trajectories = Trajectories()  # sampled once: the CSVs and the figures drawn from them
    out.update(trajectory_products(trajectories))
    out.update(figures(trajectories))
    return dict(sorted(out.items()))


def generate(out: Path, progress: Callable[[str], None] = lambda _: None) -> dict[str, str | bytes]:
    """Derive every product and write them to ``out`` atomically (see :func:`derive.codegen.output.write_tree`);
    returns the files written (relative path → text or bytes)."""
    check_target(out)  # refuse a folder we may not replace before the long derivation, not after
    files = products(progress)
    write_tree(files, out)
    return files
