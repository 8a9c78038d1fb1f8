"""Dynamics of a serial chain: Newton–Euler (thesis 2.3.2), Lagrange (2.3.3), M, C, g, forward
dynamics, the regressor and base parameters, and the derivatives of τ.

Every function is a pure function of a frozen :class:`~derive.models.model.Model`.  The modules
``lagrange``, ``regressor``, ``base_parameters`` and ``derivatives`` are imported by name.
"""

from derive.dynamics.newton_euler import Chain, rnea
from derive.dynamics.terms import (SINGULAR_PIVOT, christoffel, christoffel_coriolis, coriolis_matrix, forces,
                                   forward_dynamics, gravity_vector, mass_matrix, tau)

__all__ = ["Chain", "rnea", "SINGULAR_PIVOT", "christoffel", "christoffel_coriolis", "coriolis_matrix", "forces",
           "forward_dynamics", "gravity_vector", "mass_matrix", "tau"]
