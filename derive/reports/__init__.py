"""Reports: the thesis's notation, Markdown reports of each model, base-parameter reports,
operation counts, the scaling study, trajectories and their byte-stable figures."""
