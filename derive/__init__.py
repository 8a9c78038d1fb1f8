"""derive: symbolic kinematics and dynamics of serial robot chains, emitted as checked code."""
