"""Derivation time against the number of joints: `make bench`.

For the random chains of the scaling study (derive/reports/scaling.py, n = 2 … 12),
times the derivation of τ, M and g (recursion, CSE, factoring) and prints it
next to the op counts.  Times are not deterministic, so they go to
build/scaling_times.csv and build/scaling_times.png, not to generated/.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from derive.catalog import functions_for  # noqa: E402
from derive.codegen.passes import lower  # noqa: E402
from derive.reports import scaling
from derive.reports.plots import _png, _pyplot  # noqa: E402


def main() -> None:
    rows = []
    print("derivation time of tau, M, g for random chains (seconds, one run each)")
    print(f"  {'n':>3} {'joints':12s} {'tau s':>7} {'M s':>7} {'g s':>7}   {'tau ops':>8} {'M ops':>8} {'g ops':>8}")
    for n in scaling.DOFS:
        model = scaling.chain(n)
        row = {"n": n, "joints": "".join("R" if j.revolute else "P" for j in model.joints)}
        for q in scaling.QUANTITIES:
            t0 = time.perf_counter()
            fn = functions_for(model, (q,))[0]
            ops = lower(fn).ops
            row[f"{q}_s"] = time.perf_counter() - t0
            row[f"{q}_ops"] = ops["mul"] + ops["add"]
        rows.append(row)
        print(f"  {n:3d} {row['joints']:12s} {row['tau_s']:7.2f} {row['M_s']:7.2f} {row['g_s']:7.2f}   "
              f"{row['tau_ops']:8d} {row['M_ops']:8d} {row['g_ops']:8d}", flush=True)
    out = ROOT / "build"
    out.mkdir(exist_ok=True)
    cols = ["n", "joints", "tau_s", "M_s", "g_s", "tau_ops", "M_ops", "g_ops"]
    lines = [",".join(cols)] + [",".join(f"{r[c]:.3f}" if c.endswith("_s") else str(r[c]) for c in cols)
                                for r in rows]
    (out / "scaling_times.csv").write_text("\n".join(lines) + "\n")
    plt = _pyplot()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    for q, style in zip(scaling.QUANTITIES, ("o-", "s-", "^-")):
        ax.plot([r["n"] for r in rows], [r[f"{q}_s"] for r in rows], style, label=q)
    ax.set_xlabel("degrees of freedom n")
    ax.set_ylabel("derivation time (s)")
    ax.set_title("Random serial chains: derivation time (this machine)")
    ax.legend()
    (out / "scaling_times.png").write_bytes(_png(fig))
    print(f"  wrote {out / 'scaling_times.csv'} and {out / 'scaling_times.png'}")


if __name__ == "__main__":
    main()
