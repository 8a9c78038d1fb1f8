"""The thesis layer: the transcription of chapters 2 and 3, its diff against the engine, the errata.

* ``transcription.toml``: every formula as printed (data), read by :mod:`.check`;
* :mod:`.algebra`: the notation the transcription is written in (safe parser, quaternions,
  comparison by exact proof, then random points);
* :mod:`.check`: one check per transcribed entry, run in transcription order;
* the section modules, one per part of the thesis, each with its words as data beside it
  (``sections_X.toml``, :mod:`.prose`): :mod:`.sections_2` (2.1.1-2.1.4, 2.2.1: rotations,
  Euler angles, DH, groups, quaternions, the direct geometric model), :mod:`.sections_23`
  (2.3: spatial operators, Newton-Euler, Lagrange), :mod:`.sections_31` (3.1.1-3.1.3, 3.1.5:
  the PUMA-like arm, Ke and KL), :mod:`.sections_314` (3.1.4: the quaternion method),
  :mod:`.sections_32` (3.2: the dynamics of the planar arm), :mod:`.sections_33` (3.3, 3.4:
  the validation and the trajectories);
* ``model_*.toml``: the chains that the checks build beyond the shipped models;
* :mod:`.outputs`: generated/thesis/ (diff.json, ERRATA.md, formulas.txt, formulas.tex).

Built on the layers below it (algebra, models, kinematics, dynamics, reports); only the app
layer (catalog, generate, cli) imports it.
"""
