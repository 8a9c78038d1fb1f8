"""Dynamics of a serial chain: Newton–Euler (thesis 2.3.2), Lagrange (2.3.3), M, C, g, forward
dynamics, the regressor and base parameters, and the derivatives of τ.

Modules, by algorithm: ``chain`` (the prepared chain, rotors, home·motion steps), ``newton_euler``
(the one recursion, its two arrangements, τ, g and the joint wrenches), ``mass_matrix``,
``coriolis`` (C by polarisation, Christoffel symbols), ``forward_dynamics`` (L D Lᵀ),
``lagrange`` (the independent energy route), ``regressor``, ``base_parameters``, ``derivatives``.

Every function is a pure function of a frozen :class:`~derive.models.model.Model`; where several
derivations share one model at one q, a :class:`Chain` prepared once may be passed as ``chain=``.
The modules ``lagrange``, ``regressor``, ``base_parameters`` and ``derivatives`` are imported by name.
"""

from derive.dynamics.chain import Chain, Rotor
from derive.dynamics.coriolis import christoffel, christoffel_coriolis, coriolis_matrix
from derive.dynamics.forward_dynamics import SINGULAR_PIVOT, forward_dynamics
from derive.dynamics.mass_matrix import mass_matrix
from derive.dynamics.newton_euler import CLASSICAL, LIE_GROUP, forces, gravity_vector, newton_euler, rnea, tau

__all__ = ["Chain", "Rotor", "rnea", "newton_euler", "LIE_GROUP", "CLASSICAL", "SINGULAR_PIVOT", "christoffel",
           "christoffel_coriolis", "coriolis_matrix", "forces", "forward_dynamics", "gravity_vector", "mass_matrix",
           "tau"]
