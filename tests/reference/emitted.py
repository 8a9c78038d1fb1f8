"""Running what `derive emit` wrote: the C through ctypes, the .m files in GNU Octave, the CasADi
modules imported; each called with one list of input arrays per point, in manifest order."""

from __future__ import annotations

import ctypes
import importlib.util
import subprocess
from pathlib import Path

import numpy as np


def relative(a, b) -> float:
    """max |a − b| / max(1, max |b|)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    return float(np.max(np.abs(a - b)) / max(1.0, float(np.max(np.abs(b)))))


def c_library(folder: Path, entries, compiler: list[str], build: Path) -> ctypes.CDLL:
    """The C of ``entries`` (manifest entries, by any key) compiled with ``compiler`` into one library."""
    objects = []
    for e in entries.values():
        obj = build / (Path(e["c"]["source"]).stem + ".o")
        run = subprocess.run([*compiler, "-O1", "-fPIC", "-c", str(folder / e["c"]["source"]), "-o", str(obj)],
                             capture_output=True, text=True)
        assert run.returncode == 0, run.stderr
        objects.append(str(obj))
    lib = build / "lib.so"
    subprocess.run(["gcc", "-shared", "-o", str(lib), *objects, "-lm"], check=True, capture_output=True)
    return ctypes.CDLL(str(lib))


def call_c(lib, entry, point):
    """(return code, output arrays as the C writes them: row by row)."""
    f = getattr(lib, entry["c"]["symbol"])
    f.restype = ctypes.c_int
    ins = [np.ascontiguousarray(x, dtype=np.float64) for x in point]
    outs = [np.zeros(o["shape"][0] * o["shape"][1]) for o in entry["outputs"]]
    code = f(*[a.ctypes.data_as(ctypes.POINTER(ctypes.c_double)) for a in ins + outs])
    return code, outs


def casadi_function(folder: Path, entry):
    """The casadi.Function of a manifest entry, from its emitted module."""
    path = folder / entry["casadi"]["module"]
    spec = importlib.util.spec_from_file_location(f"{path.parent.parent.name}_{path.stem}", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return getattr(module, entry["casadi"]["attribute"])


def octave_script(folder: Path, entry, points, inputs: Path, output: Path) -> list[str]:
    """Octave lines that call the entry's .m function at every point and write its outputs
    (each flattened row by row, one line per point) to ``output``."""
    np.savetxt(inputs, np.array([np.concatenate(p) for p in points]), fmt="%.17g")
    sizes = np.cumsum([0] + [len(i["symbols"]) for i in entry["inputs"]])
    args = ", ".join(f"X(k, {sizes[j] + 1}:{sizes[j + 1]})'" for j in range(len(entry["inputs"])))
    outs = [o["name"] for o in entry["outputs"]]
    return [f"addpath('{(folder / entry['matlab']['file']).parent}');", f"X = load('{inputs}');",
            f"fid = fopen('{output}', 'w');", "for k = 1:rows(X)",
            f"  [{', '.join(outs)}] = {entry['matlab']['function']}({args});",
            *[f"  fprintf(fid, '%.17g ', {o}');" for o in outs], "  fprintf(fid, '\\n');", "end", "fclose(fid);"]


def run_octave(script: list[str], driver: Path) -> None:
    driver.write_text("\n".join(["format long;", *script]) + "\n")
    run = subprocess.run(["octave-cli", "--no-gui", "--quiet", str(driver)], capture_output=True, text=True,
                         timeout=600)
    assert run.returncode == 0, run.stdout + run.stderr
