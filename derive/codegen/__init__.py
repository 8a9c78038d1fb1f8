"""Code generation that knows nothing of robots: the target-agnostic IR (Function), the passes
(CSE, factoring, operation counts), the printers of C, Octave and CasADi, the rendering of the
templates, the identifiers of emitted code, and the safe atomic writer of output trees."""
