"""Trees: the cost of emitting τ and M against the number of joints: `make bench`.

Humanoid-like trees on a free-flyer root (:func:`reference.urdf_trees.humanoid_text`: a torso with two
arms and two legs of k revolute joints each, k = 2 … 7, so 8 … 28 joints, and a 30-joint case with
a 2-joint head; seeded random axes, origins, rpy and inertias with products): for each, the CPU
time (user + system of the child process) of `python -m derive emit --base-joint free
--quantities tau`, and of `--quantities M`, each in a fresh process, and the op counts (mul + add)
of the manifest's "ops"; beside them, the CPU time of reading the URDF as a tree in this process
(``load_urdf_tree``, the first thing each emit does).  Then least-squares fits of op count against joints: the slope of
ops ≈ a + b n, and the exponent k of log ops ≈ log c + k log n (the same for the times).  The
recursions visit each joint a bounded number of times, so τ's op count must grow linearly: the
script exits with status 1 if its linear fit leaves more than 5 % of an op count unexplained or its
exponent is above 1.15.  Last, TALOS (example-robot-data's talos_reduced.urdf, 32 joints) τ on a
free flyer, if it emits within a minute.  Times are not deterministic and go nowhere but stdout.
"""

from __future__ import annotations

import json
import math
import os
import resource
import subprocess
import sys
import tempfile
import time
from importlib import metadata
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]

from derive.models.tree import load_urdf_tree  # noqa: E402
from reference.urdf_trees import humanoid_text  # noqa: E402

CASES = [(k, 0) for k in range(2, 8)] + [(7, 2)]  # (joints per limb, head joints): 8 … 28 joints, and 30
QUANTITIES = ("tau", "M")
TALOS = "talos_data/robots/talos_reduced.urdf"
TALOS_TIMEOUT = 60.0


def emit(urdf: Path, quantity: str, out: Path, timeout: float | None = None) -> tuple[float, dict]:
    """(CPU seconds of the child, its manifest entry) of one `derive emit` of ``quantity``."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), os.environ.get("PYTHONPATH", "")])}
    subprocess.run([sys.executable, "-m", "derive", "emit", str(urdf), "--base-joint", "free", "--quantities",
                    quantity, "--out", str(out)], check=True, timeout=timeout, stdout=subprocess.DEVNULL,
                   stderr=subprocess.PIPE, env=env)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    (entry,) = json.loads((out / "manifest.json").read_text())["functions"]
    return cpu, entry


def ops(entry: dict) -> int:
    return entry["ops"]["mul"] + entry["ops"]["add"]


def linear_fit(xs, ys) -> tuple[float, float]:
    """(intercept a, slope b) of the least-squares line y ≈ a + b x."""
    mx, my = sum(xs) / len(xs), sum(ys) / len(ys)
    b = sum((x - mx) * (y - my) for x, y in zip(xs, ys)) / sum((x - mx) ** 2 for x in xs)
    return my - b * mx, b


def exponent(xs, ys) -> float:
    """k of the least-squares fit log y = log c + k log x."""
    return linear_fit([math.log(x) for x in xs], [math.log(y) for y in ys])[1]


def talos() -> Path | None:
    for f in metadata.files("example-robot-data") or []:
        if str(f).endswith(TALOS):
            return Path(f.locate())
    return None


def main() -> int:
    print("trees: derive emit --base-joint free on humanoid-like trees (CPU s of the child process, one run each; "
          "ops = mul + add)")
    print(f"  {'joints':>6} {'nv':>4} {'tau s':>7} {'M s':>7} {'load s':>7} {'tau ops':>8} {'M ops':>8} "
          f"{'tau ops/joint':>14}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for k, head in CASES:
            urdf = Path(tmp) / f"humanoid_{k}_{head}.urdf"
            urdf.write_text(humanoid_text(k, head))
            t0 = time.process_time()
            load_urdf_tree(urdf, root_joint="free")
            row = {"load_s": time.process_time() - t0}
            for q in QUANTITIES:
                row[f"{q}_s"], entry = emit(urdf, q, Path(tmp) / f"out_{k}_{head}_{q}")
                row[f"{q}_ops"] = ops(entry)
                row["n"], row["nv"] = len(entry["joints"]), entry["nv"]
            rows.append(row)
            print(f"  {row['n']:6d} {row['nv']:4d} {row['tau_s']:7.2f} {row['M_s']:7.2f} {row['load_s']:7.2f} "
                  f"{row['tau_ops']:8d} {row['M_ops']:8d} {row['tau_ops'] / row['n']:14.1f}", flush=True)
        n = [r["n"] for r in rows]
        verdict_ok = True
        print("  fits against the number of joints n:")
        for q in QUANTITIES:
            y = [r[f"{q}_ops"] for r in rows]
            a, b = linear_fit(n, y)
            worst = max(abs(yi - (a + b * ni)) / yi for ni, yi in zip(n, y))
            k_ops, k_time = exponent(n, y), exponent(n, [r[f"{q}_s"] for r in rows])
            print(f"    {q:4s} ops ~ {a:8.1f} + {b:7.1f} n (worst residual {100 * worst:4.1f} %), "
                  f"ops ~ n^{k_ops:.2f}, time ~ n^{k_time:.2f}")
            if q == "tau":
                verdict_ok = worst <= 0.05 and k_ops <= 1.15
        print(f"  tau op count linear in n: {'yes' if verdict_ok else 'NO'}")
        path = talos()
        if path is None:
            print("  TALOS: example-robot-data has no talos_reduced.urdf; skipped")
        else:
            try:
                cpu, entry = emit(path, "tau", Path(tmp) / "talos", timeout=TALOS_TIMEOUT)
                print(f"  TALOS reduced ({len(entry['joints'])} joints, nv {entry['nv']}): tau {cpu:.2f} s, "
                      f"{ops(entry)} ops")
            except subprocess.TimeoutExpired:
                print(f"  TALOS reduced: tau over {TALOS_TIMEOUT:.0f} s; skipped")
    return 0 if verdict_ok else 1


if __name__ == "__main__":
    sys.exit(main())
