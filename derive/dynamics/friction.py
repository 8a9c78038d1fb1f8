"""Joint friction: τ_f = Fv·q̇ + Fc·sign(q̇) + τ_off per joint, for the terms the model says act.

sign(0) = 0 (SymPy's ``sign``; the C, Octave and CasADi printers emit the same), so a joint at
rest carries no Coulomb torque.  Friction is part of τ and of q̈ = M⁻¹(τ − C q̇ − g − τ_f), not of
M, C or g; ∂τ_f/∂q̇ = Fv (the Coulomb term is flat away from 0, where it jumps).  In the regressor,
the columns of Khalil's FVj, FCj and OFFj follow the inertial and motor columns.
"""

from __future__ import annotations

import sympy as sp

from derive.models.model import Model

TERMS = {"viscous": "FV", "coulomb": "FC", "offset": "OFF"}  # term of Friction -> Khalil's name


def law(term: str, qd) -> sp.Expr:
    """What multiplies a term's coefficient: q̇, sign(q̇) or 1."""
    return {"viscous": qd, "coulomb": sp.sign(qd), "offset": sp.Integer(1)}[term]


def joint_friction(model: Model, qd=None) -> sp.Matrix:
    """τ_f (n×1) at ``qd`` (default: the model's q̇ symbols); zeros when no term acts."""
    qd = list(model.qd if qd is None else qd)
    return sp.Matrix([sum((getattr(j.friction, t) * law(t, v) for t in model.friction), sp.Integer(0))
                      for j, v in zip(model.joints, qd)])


def friction_qd_derivative(model: Model) -> sp.Matrix:
    """∂τ_f/∂q̇: diagonal, Fv where viscous friction acts."""
    return sp.diag(*[j.friction.viscous if "viscous" in model.friction else 0 for j in model.joints])


def columns(model: Model) -> list[tuple[str, int, str, sp.Matrix]]:
    """The regressor columns of friction, joint by joint: (Khalil's stem, joint number, term, n×1 column)."""
    out = []
    for k, j in enumerate(model.joints):
        for term in (t for t in TERMS if t in model.friction):
            column = sp.zeros(model.dof, 1)
            column[k] = law(term, j.qd)
            out.append((TERMS[term], k + 1, term, column))
    return out
