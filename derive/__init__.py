"""derive: symbolic kinematics and dynamics of serial robot chains, emitted as checked code.

The public API, layer by layer (each a pure function of a frozen :class:`Model`)::

    model = derive.load("puma560")            # a shipped id, a *.toml model file; load_urdf for URDF
    T = derive.fk(model)                      # 4 x 4 pose of the tool frame in the base frame
    tau = derive.tau(derive.numeric(model))   # n x 1 joint torques, recursive Newton–Euler
    bp = derive.base_parameters(derive.numeric(model))

Everything else (the catalog of emitted functions, the code generator, the reports and the
thesis diff) is reached through the command line: ``derive --help``.
"""

from derive import moved
from derive.algebra.program import Program
from derive.dynamics.base_parameters import BaseParameters, base_parameters, base_regressor
from derive.dynamics.coriolis import coriolis_matrix
from derive.dynamics.derivatives import dtau_dq, dtau_dqd, tau_derivatives
from derive.dynamics.forward_dynamics import forward_dynamics
from derive.dynamics.lagrange import Lagrangian, lagrange
from derive.dynamics.mass_matrix import mass_matrix
from derive.dynamics.newton_euler import forces, gravity_vector, rnea, tau
from derive.dynamics.regressor import regressor
from derive.kinematics.derivatives import jacobian_dot
from derive.kinematics.forward import Ke, Kl, Kq, dh_fk, fk, frames, jacobian, poe_space
from derive.kinematics.ik import planar_ik, planar_ik_motion
from derive.models.loader import available_models, load, load_model, load_model_text
from derive.models.model import Friction, Joint, Link, Model, ModelError, Motor, numeric
from derive.models.selection import Payload, Selected, Selection, SelectionError, select
from derive.models.urdf import load_urdf

__all__ = [
    # models
    "Model", "Joint", "Link", "Motor", "ModelError", "load", "load_model", "load_model_text", "load_urdf",
    "available_models", "numeric", "Friction", "Selection", "Selected", "SelectionError", "Payload", "select",
    # kinematics
    "Ke", "Kl", "Kq", "fk", "frames", "dh_fk", "poe_space", "jacobian", "jacobian_dot", "planar_ik",
    "planar_ik_motion",
    # dynamics
    "rnea", "tau", "forces", "mass_matrix", "coriolis_matrix", "gravity_vector", "forward_dynamics",
    "Lagrangian", "lagrange", "regressor", "BaseParameters", "base_parameters", "base_regressor",
    "dtau_dq", "dtau_dqd", "tau_derivatives",
    # recorded derivations
    "Program",
]

moved.install()  # the module paths before the layers (derive.loader, derive.rnea, ...) still import, with a warning
