"""The registry of quantities (derive.catalog) says what is emitted, and the emitted code agrees.

Read against generated/manifest.json (which the staleness test holds to `make derive`): every
shipped function's arguments and output shapes are the ones its registry entry declares, and the
command line offers what the registry offers.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

from derive import catalog
from derive.cli import DYNAMICS, main
from derive.models.loader import load

ROOT = Path(__file__).resolve().parent.parent
MANIFEST = json.loads((ROOT / "generated" / "manifest.json").read_text(encoding="utf-8"))["functions"]


def size(text: str, n: int, m: int, b: int | None, f: int = 0) -> int | None:
    """A declared dimension ('4n', '10n+2m+f', 'b', '6') at n joints, m motors, b base parameters,
    f friction parameters."""
    total = 0
    for coefficient, letter in re.findall(r"(\d*)([nmbf]?)(?:\+|$)", text.replace(" ", ""))[:-1]:
        k = int(coefficient or 1)
        value = {"n": n, "m": m, "b": b, "f": f, "": 1}[letter]
        if value is None:
            return None
        total += k * value
    return total


def test_the_size_reader():
    assert size("10n+2m", 6, 2, None) == 64 and size("4n", 3, 0, None) == 12 and size("4", 3, 0, None) == 4
    assert size("b", 6, 0, None) is None and size("b", 6, 0, 36) == 36


def shipped_model(entry):
    shipped = next(s for s in catalog.SHIPPED if entry["name"].startswith(s.prefix + "_")
                   and any(entry["name"].startswith(f"{s.prefix}_{q.lower()}") for q in s.quantities))
    return shipped, load(shipped.model_id)


@pytest.mark.parametrize("entry", MANIFEST, ids=[e["name"] for e in MANIFEST])
def test_every_shipped_function_has_the_arguments_and_shapes_its_registry_entry_declares(entry):
    shipped, model = shipped_model(entry)
    model = shipped.model(model)
    if model.is_tree:
        return _tree_entry(entry, model)
    quantity = next(q for q in catalog.QUANTITIES if q.reported == entry["quantity"]
                    and [o["name"] for o in entry["outputs"]] == [name for name, _ in q.outputs])
    names = [i["name"] for i in entry["inputs"]]
    # p where the model has parameters; g0 and payload only with --gravity / --payload symbolic
    assert names == [a for a in quantity.arguments if a not in catalog.OPTIONAL and (a != "p" or "p" in names)], \
        (names, quantity.arguments)
    n, m = model.dof, sum(j.motor is not None for j in model.joints)
    for output, (_, shape) in zip(entry["outputs"], quantity.outputs):
        rows, cols = shape.split(" x ")
        b = output["shape"][1] if quantity.name == "base_regressor" else None
        assert output["shape"] == [size(rows, n, m, b), size(cols, n, m, b)], (output, shape)


def _tree_entry(entry, model):
    """A tree function: the chain's arguments with Pinocchio's names on a moving root (qd, qdd -> v, a), no
    payload; the shapes of ``tree_outputs`` in nv and the frames (one output per frame)."""
    quantity = catalog.REGISTRY[entry["quantity"]]
    moving = model.root.kind != "fixed"
    rename = {"qd": "v", "qdd": "a"} if moving else {"v": "qd", "a": "qdd"}
    names = [i["name"] for i in entry["inputs"]]
    expected = [rename.get(a, a) for a in quantity.arguments if a not in catalog.OPTIONAL]
    assert names == [a for a in expected if a != "p" or "p" in names], (names, quantity.arguments)
    nv = model.root.nv + model.dof
    assert (entry["nq"], entry["nv"]) == (model.root.nq + model.dof, nv)
    per_frame = [shape for _, shape in quantity.tree_outputs if shape.endswith(" per frame")]
    outputs = [o["shape"] for o in entry["outputs"]]
    if per_frame:
        assert len(outputs) == len(model.frames) == len(entry["frames"])
        declared = [per_frame[0].removesuffix(" per frame")] * len(outputs)
    else:
        declared = [shape for _, shape in quantity.tree_outputs]
    for shape, text in zip(outputs, declared):
        assert shape == [nv if d == "nv" else int(d) for d in text.split(" x ")], (shape, text)


def test_every_shipped_quantity_is_in_the_registry_and_emitted():
    emitted = {(e["name"]) for e in MANIFEST}
    for shipped in catalog.SHIPPED:
        for name in shipped.quantities:
            assert name in catalog.REGISTRY
            assert any(e.startswith(f"{shipped.prefix}_{name.lower()}") for e in emitted), (shipped.prefix, name)


def test_the_command_line_offers_what_the_registry_offers(capsys):
    with pytest.raises(SystemExit):
        main(["emit", "--help"])
    help_text = "".join(capsys.readouterr().out.split())  # argparse wraps the lists anywhere
    assert f"(default:{','.join(catalog.DEFAULT)}forachain,{','.join(catalog.TREE_DEFAULT)}foratree)" in help_text
    assert ",".join(catalog.OFFERED) in help_text
    assert set(catalog.DEFAULT) <= set(catalog.OFFERED)
    assert {q.name for q in catalog.QUANTITIES if q.value is not None} <= set(DYNAMICS)
    done = subprocess.run([sys.executable, "-m", "derive", "emit", "thesis_planar2", "--out", "unused",
                           "--quantities", "Ke"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 2 and "unknown" in done.stderr and ", ".join(catalog.OFFERED) in done.stderr
    assert not (ROOT / "unused").exists()


def test_derive_dynamics_prints_each_registered_closed_form():
    for name in ("tau", "g", "dtau_dq"):
        done = subprocess.run([sys.executable, "-m", "derive", "dynamics", "thesis_planar2", "--quantity", name],
                              cwd=ROOT, capture_output=True, text=True, timeout=300)
        assert done.returncode == 0, done.stderr
        assert done.stdout.startswith(f"{name}:") and f"{name}1" in done.stdout.replace("(1,1)", "1")


def test_the_docs_table_of_quantities_is_the_registry():
    page = (ROOT / "docs" / "generated-code.md").read_text(encoding="utf-8")
    begin, end = "<!-- quantities:begin -->\n", "<!-- quantities:end -->"
    assert begin in page and end in page
    assert page.split(begin, 1)[1].split(end, 1)[0] == catalog.markdown_table()


def test_a_workspace_finds_the_base_parameters_once():
    ws = catalog.Workspace(load("thesis_planar2"), "arm")
    first = ws.base_parameters
    fns = catalog.functions_of(ws, ("base_regressor",))
    assert ws.base_parameters is first and fns[0].outputs[0].shape == (2, first.count)


def test_derive_quantities_prints_the_registry():
    done = subprocess.run([sys.executable, "-m", "derive", "quantities"], cwd=ROOT, capture_output=True, text=True)
    assert done.returncode == 0 and done.stdout == catalog.markdown_table()
    assert all(f"| `{q.name}` |" in done.stdout for q in catalog.QUANTITIES)


def test_every_quantity_says_how_a_chain_with_mimic_joints_maps_it():
    rules = {q.name: q.coupling for q in catalog.QUANTITIES}
    assert set(rules.values()) <= {"same", "columns", "rows", "both", "built", "none"}
    # torques map back by G^T, velocities forward by G: what each output is decides its rule
    assert rules["tau"] == rules["g"] == rules["regressor"] == "rows"
    assert rules["M"] == rules["C"] == rules["dtau_dq"] == rules["dtau_dqd"] == "both"
    assert rules["jacobian"] == rules["jacobian_dot"] == "columns" and rules["fk"] == rules["frames"] == "same"
