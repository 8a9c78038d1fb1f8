"""Robot models: the frozen Model, the TOML loader (local, DH and base-frame forms), the URDF reader,
the bounds every input is held to, and the shipped model files (*.toml, data)."""
