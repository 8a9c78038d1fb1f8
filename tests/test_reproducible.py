"""Every number-bearing file of generated/ is the same on another CPU.

NumPy picks vectorised kernels per CPU at run time (and glibc's libm picks FMA variants),
so numbers computed through them can differ in the last bits from one machine to
another; written at full precision, or rounded right at a digit boundary, they change
the committed bytes.  Here the numeric products are regenerated in a child process with
every SIMD level above NumPy's baseline that this CPU has switched off
(NPY_DISABLE_CPU_FEATURES, read from NumPy at run time; on x86-64 also glibc's AVX2/FMA
variants through GLIBC_TUNABLES) and, standing for the kernels this CPU does not have,
NumPy's and libm's sin, cos, atan2, exp one ulp off; the bytes are compared with the
committed files.  The child reports NumPy's enabled features, so the test knows the
switch took effect.

The products are those whose numbers come from floating-point evaluation: the
trajectories (CSVs, README, figures), the scaling figure (drawn from the committed
scaling.csv, whose integer counts the staleness test covers), and the thesis diff
(witness points, values in the explanations).  Operation counts, base parameters and the
emitted code are exact symbolic results and need no floating-point evaluation.
"""

from __future__ import annotations

import io
import json
import os
import platform
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
GENERATED = ROOT / "generated"

CHILD = r"""
import json, sys
from pathlib import Path

try:
    from numpy._core._multiarray_umath import __cpu_features__
except ImportError:  # NumPy 1.x
    from numpy.core._multiarray_umath import __cpu_features__

out, committed, what = Path(sys.argv[1]), Path(sys.argv[2]), sys.argv[3]
# Another CPU's kernels or another libm: every inexact result of the transcendental
# functions one unit in the last place higher (exact results such as sin 0 stay).
import math
import numpy

def nudged_numpy(f):
    def g(*args, **kwargs):
        y = f(*args, **kwargs)
        return numpy.where((y == 0) | (numpy.abs(y) == 1), y, numpy.nextafter(y, numpy.inf))
    return g

def nudged_math(f):
    def g(*args):
        y = f(*args)
        return y if y in (0.0, 1.0, -1.0) else math.nextafter(y, math.inf)
    return g

for name in ("sin", "cos", "tan", "arcsin", "arccos", "arctan", "arctan2", "exp", "tanh"):
    setattr(numpy, name, nudged_numpy(getattr(numpy, name)))
for name in ("sin", "cos", "tan", "asin", "acos", "atan", "atan2", "exp", "tanh"):
    setattr(math, name, nudged_math(getattr(math, name)))
files = {}
if what == "trajectories":
    from derive.reports.plots import figures
    from derive.reports.scaling import plot_png
    from derive.reports.trajectory import Trajectories, products

    run = Trajectories()
    files.update(products(run))
    files.update(figures(run))
    files["scaling.png"] = plot_png((committed / "scaling.csv").read_text(encoding="utf-8"))
else:
    from derive.thesis.outputs import products

    files.update(products())
for rel, data in files.items():
    path = out / rel
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(data if isinstance(data, bytes) else data.encode("utf-8"))
print(json.dumps({"enabled": sorted(k for k, v in __cpu_features__.items() if v), "files": sorted(files)}))
"""


def _numpy_cpu():
    try:
        from numpy._core import _multiarray_umath as umath
    except ImportError:  # NumPy 1.x
        from numpy.core import _multiarray_umath as umath
    return umath.__cpu_baseline__, umath.__cpu_dispatch__, umath.__cpu_features__


def above_baseline() -> list[str]:
    """NumPy's dispatch targets that this CPU has (the levels beyond the compiled baseline)."""
    baseline, dispatch, features = _numpy_cpu()
    return [f for f in dispatch if features.get(f) and f not in baseline]


GLIBC_OFF = "glibc.cpu.hwcaps=-AVX2,-FMA,-FMA4,-AVX2_Usable,-FMA_Usable,-FMA4_Usable"  # both spellings


def _child_env(features: list[str]) -> dict[str, str]:
    env = dict(os.environ, PYTHONHASHSEED="0")
    if features:
        env["NPY_DISABLE_CPU_FEATURES"] = " ".join(features)
    if platform.machine() in ("x86_64", "AMD64"):
        env["GLIBC_TUNABLES"] = GLIBC_OFF  # libm's sin, cos, exp, ... then take their non-FMA paths
    env.pop("MPLBACKEND", None)
    return env


def _conditions(features: list[str]) -> str:
    simd = f"{' '.join(features)} off" if features else "no SIMD level above NumPy's baseline on this CPU"
    return f"{simd}, and sin, cos, atan2, exp one ulp off in NumPy and libm"


def _regenerate(what: str, tmp_path: Path) -> dict[str, bytes]:
    """The products ``what`` from a child without this CPU's SIMD levels and with nudged last bits.

    NumPy 2.4 has AVX-512 kernels for float64 sin and cos and none for AVX2, so on an AVX2
    machine switching SIMD off alone leaves them as they are; the ulp nudges stand for the
    kernels and libm of other machines.
    """
    features = above_baseline()
    out = tmp_path / what
    run = subprocess.run([sys.executable, "-c", CHILD, str(out), str(GENERATED), what],
                         cwd=tmp_path, env=_child_env(features), capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    report = json.loads(run.stdout.strip().splitlines()[-1])
    assert all(_numpy_cpu()[2][f] for f in features)  # on here, so the child has something to lose
    still_on = sorted(set(features) & set(report["enabled"]))
    assert not still_on, f"NPY_DISABLE_CPU_FEATURES did not take effect in the child: {still_on} still enabled"
    return {rel: (out / rel).read_bytes() for rel in report["files"]}


def _first_difference(rel: str, new: bytes, old: bytes) -> str:
    if rel.endswith(".png"):
        return f"{rel}: {len(new)} bytes, committed {len(old)}"
    for k, (a, b) in enumerate(zip(new.decode().splitlines(), old.decode().splitlines()), start=1):
        if a != b:
            return f"{rel} line {k}:\n  regenerated: {a[:200]}\n  committed:   {b[:200]}"
    return f"{rel}: {len(new)} bytes, committed {len(old)}"


def _compare(files: dict[str, bytes]) -> None:
    assert files
    differ = [_first_difference(rel, data, (GENERATED / rel).read_bytes()) for rel, data in files.items()
              if not (GENERATED / rel).is_file() or (GENERATED / rel).read_bytes() != data]
    assert not differ, f"written differently with {_conditions(above_baseline())}:\n" + "\n".join(differ)


@pytest.mark.slow
def test_trajectories_figures_and_scaling_plot_on_another_cpu(tmp_path):
    files = _regenerate("trajectories", tmp_path)
    assert {"trajectories/line_elbow_up.csv", "trajectories/fig3_07_line_velocities.png",
            "trajectories/README.md", "scaling.png"} <= set(files)
    _compare(files)


@pytest.mark.slow
def test_thesis_diff_on_another_cpu(tmp_path):
    """The witness points are chosen by double-precision magnitudes at random points: the choice
    must not hang on the last bits."""
    files = _regenerate("thesis", tmp_path)
    assert {"thesis/diff.json", "thesis/ERRATA.md"} <= set(files)
    _compare(files)


def test_glibc_tunable_switches_the_fma_paths_off():
    """On x86-64 with AVX2 and FMA, the loader reports fewer active features under GLIBC_TUNABLES."""
    loader = shutil.which("ld.so") or "/lib64/ld-linux-x86-64.so.2"
    if platform.machine() != "x86_64" or not Path(loader).exists():
        pytest.skip("not an x86-64 glibc system")
    _, _, features = _numpy_cpu()
    if not (features.get("AVX2") and features.get("FMA3")):
        pytest.skip("this CPU has no AVX2/FMA: libm has no other path to take")

    def active(env):
        run = subprocess.run([loader, "--list-diagnostics"], env=env, capture_output=True, text=True)
        return run.returncode, sorted(line for line in run.stdout.splitlines() if ".active[" in line)

    code, plain = active(dict(os.environ))
    if code != 0 or not plain:
        pytest.skip("this glibc's loader has no --list-diagnostics (glibc < 2.33)")
    assert active(_child_env(above_baseline()))[1] != plain



# --- the PNG encoder: bytes that depend only on the pixels -------------------------------

def _decode(png: bytes) -> np.ndarray:
    from PIL import Image  # an independent decoder (matplotlib's dependency)

    with Image.open(io.BytesIO(png)) as image:
        return np.asarray(image.convert("RGBA"))


@pytest.mark.parametrize("kind", ["palette", "truecolour", "transparent"])
def test_png_encoder_round_trips_through_an_independent_decoder(kind):
    from derive.reports.png import encode

    rng = np.random.default_rng(3)
    h, w = 37, 53
    image = np.full((h, w, 4), 255, dtype=np.uint8)
    image[5:30, 7:9, :3] = (200, 10, 10)  # a vertical line: runs of the row above
    image[12, :, :3] = 90  # a horizontal line: runs of the pixel to the left
    if kind == "palette":
        image[20:25, 20:45, :3] = rng.integers(0, 4, (5, 25, 1), dtype=np.uint8) * 60
    else:  # more than 256 colours
        image[14:34, 10:50, :3] = rng.integers(0, 256, (20, 40, 3), dtype=np.uint8)
    if kind == "transparent":
        image[0:3, :, 3] = 0
    png = encode(image)
    assert png.startswith(b"\x89PNG\r\n\x1a\n")
    colour_type = png[25]
    assert colour_type == {"palette": 3, "truecolour": 2, "transparent": 6}[kind]
    assert np.array_equal(_decode(png), image)
    assert encode(image.copy()) == png


def test_png_of_a_figure_is_smaller_than_stored_and_decodes_to_the_canvas():
    from derive.reports.rendering import figure_png, pinned_pyplot

    plt = pinned_pyplot()
    fig, ax = plt.subplots(figsize=(4, 3))
    ax.plot([0, 1, 2, 3], [0, 1, 0.5, 2], "o-", label="θ̇1")
    ax.legend()
    fig.canvas.draw()
    pixels = np.asarray(fig.canvas.buffer_rgba()).copy()
    png = figure_png(fig)
    plt.close(fig)
    assert np.array_equal(_decode(png), pixels)
    assert len(png) < pixels[:, :, :3].size / 8  # runs compress: far below the raw scanlines
