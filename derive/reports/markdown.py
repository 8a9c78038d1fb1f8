"""Human-readable kinematics reports: every K matrix entry in the thesis's notation."""

from __future__ import annotations

from pathlib import Path

import sympy as sp

from derive import kinematics as kin
from derive.codegen.render import render
from derive.dynamics.newton_euler import forces, tau
from derive.models.model import Model
from derive.reports.notation import grouped, matrix_entries, thesis_dynamics_text, thesis_text


def _vector_text(v) -> str:
    return "(" + ", ".join(sp.sstr(x) for x in v) + ")"


def kinematics_report(model: Model, repo_root: Path) -> str:
    """generated/<model>/kinematics.md: the model's joints, home pose and fk in the thesis's notation."""
    joints = [dict(index=n, name=j.name, type=j.type, q=j.q.name, given=", ".join(j.given),
                   local_axis=_vector_text(j.local.axis), local_xyz=_vector_text(j.local.xyz),
                   base_axis=_vector_text(j.base.axis), base_point=_vector_text(j.base.point))
              for n, j in enumerate(model.joints, start=1)]
    sections = [
        dict(title="Ke: conjugation in the base frame (thesis 3.1.2)",
             text="Product A1···An of [R(θ, v), (I − R)t; 0 1]: the displacement of the home pose.",
             entries=matrix_entries("Ke", kin.Ke(model), model)),
        dict(title="Kl: local frames (thesis 3.1.3)",
             text="Product A1···An of [R_home R(θ, v), t; 0 1]: pose of the last joint frame.",
             entries=matrix_entries("KL", kin.Kl(model), model)),
    ]
    if all(j.revolute for j in model.joints):
        _, total = kin.Kq(model, (0, 0, 0))
        sections.append(dict(
            title="Kq: quaternion chain (thesis 3.1.4)",
            text="Total rotation quaternion q1 * ··· * qn = [q0, (qx, qy, qz)]; a tool point V in the "
                 "last frame maps to q_j * V * q_j⁻¹ + t_j, joint by joint, last joint first.",
            entries=[(name, thesis_text(v, model)) for name, v in zip(("q0", "qx", "qy", "qz"), total)]))
    if any(j.dh is not None for j in model.joints):
        sections.append(dict(title=f"DH ({model.joints[0].dh.convention})",
                             text="Product of the Denavit–Hartenberg matrices.",
                             entries=matrix_entries("T", kin.dh_fk(model), model)))
    model_file = Path(model.path).resolve().relative_to(repo_root.resolve()).as_posix()
    notation = ("Ci = cos(θi), Si = sin(θi), C12 = cos(θ1 + θ2), …; joint variables " +
                ", ".join(q.name for q in model.q) + ".")
    return render("kinematics.md.j2", model=model, model_file=model_file, joints=joints,
                  sections=sections, notation=notation)


def dynamics_report(model: Model, repo_root: Path) -> str:
    """τ_i and the joint forces of a small arm, grouped and in the thesis's notation."""
    def entries(prefix: str, motors: bool):
        return [(f"{prefix}{i + 1}", thesis_dynamics_text(grouped(t, model), model))
                for i, t in enumerate(tau(model, motors=motors))]

    sections = [dict(title="Joint torques τ (links only)", text="τ_i = S_iᵀ F_i.", entries=entries("τ", False))]
    if any(j.motor is not None for j in model.joints):
        sections.append(dict(title="Joint-side torques with motors (Siciliano 7.3.2)",
                             text="Rotor j on link j − 1 at joint j, gear ratio kr_j, rotor inertia Im_j, "
                                  "motor mass mm_j.", entries=entries("τ", True)))
    rows = []
    for i, F in enumerate(forces(model, motors=False), start=1):
        for axis, k in (("x", 3), ("y", 4), ("z", 5)):
            if F[k] != 0:
                rows.append((f"f{i}{axis}", thesis_dynamics_text(grouped(F[k], model), model)))
    sections.append(dict(title="Joint forces (links only)", text="Force parts of F_i in frame i.", entries=rows))
    model_file = Path(model.path).resolve().relative_to(repo_root.resolve()).as_posix()
    names = ", ".join(f"{q.name}, {qd.name}, {qdd.name}" for q, qd, qdd in zip(model.q, model.qd, model.qdd))
    notation = (f"ci = cos θi, s12 = sin(θ1 + θ2), …; joint variables, velocities, accelerations: {names} "
                "(printed θ, ω, ε).")
    if model.values:
        notation += " Values: " + ", ".join(f"{s.name} = {v}" for s, v in model.values) + "."
    return render("dynamics.md.j2", model=model, model_file=model_file, sections=sections, notation=notation)
