"""Algebra that knows nothing of robots: expressions read from text without eval, trigonometric
reduction, quaternions, rigid-body geometry, spatial algebra (Ad, ad, ad*), straight-line programs
and their derivatives, and how user text is quoted in messages."""
