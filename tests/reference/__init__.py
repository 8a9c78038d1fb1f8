"""Independent numeric references the tests check derive against.

Nothing here imports derive's derivations (kinematics, dynamics, codegen): every reference is
written again from a textbook, in plain numpy, and reads only the float numbers of a model
(:mod:`reference.serial_chain`), or the raw text of a model table.  A test that finds derive and
a reference in agreement has two implementations behind it, not one.

Modules, one concept each:

- :mod:`reference.serial_chain`: the float data of a serial chain (home poses, axes, joint
  types, the ten inertial parameters in the joint frames, tool, gravity), read from a
  :class:`derive.models.model.Model`; joint transforms; small rotation helpers.
- :mod:`reference.fk`: forward kinematics, from that data and from raw local or DH tables.
- :mod:`reference.rnea`: recursive Newton–Euler inverse dynamics τ(q, q̇, q̈).
- :mod:`reference.crba`: the joint-space mass matrix M(q) by the composite-rigid-body algorithm.
- :mod:`reference.gravity`: gravity torques G(q) = ∂U/∂q through the geometric Jacobian.
- :mod:`reference.lagrange`: τ from the Euler–Lagrange equations (finite differences in numpy,
  or CasADi's automatic differentiation).
- :mod:`reference.finite_differences`: central differences of any function (∂τ/∂q, J̇, Ṁ, …).
- :mod:`reference.pinocchio`: a Pinocchio model built from ours (a second, external reference).
- :mod:`reference.chains`: model texts: the R-P-R chain with motors, seeded random chains, the
  generic n-joint chain of the cost guard.
- :mod:`reference.strategies`: hypothesis strategies of random chains, and their TOML text.
- :mod:`reference.urdf_trees`: URDF trees as text (the branchy tree of the tree tests, the humanoids of
  ``bench/trees.py``) and their motion from that text alone: link poses, rates by central differences
  along q ⊕ v t (free-flyer and planar roots), kinetic energy, centre of mass, centroidal momentum.
- :mod:`reference.trees`: published trees (example-robot-data) through ``derive emit``, measured against
  Pinocchio on a free-flyer, planar or fixed root.
- :mod:`reference.compare`: the relative error every comparison reports.
"""
