"""Generated products of the thesis diff (written by `make derive` under generated/thesis/).

* ``diff.json``: one object per transcribed entry, in transcription order;
* ``ERRATA.md``: every mismatch for a human reader, then remarks that are not errors;
* ``formulas.txt``: our Ke, KL, tau1, tau2 and joint forces in the transcription's
  own syntax (``Ke(1,1) = ...`` with C1, S12, ...), so that ``diff`` against the
  transcription is readable;
* ``formulas.tex``: the same formulas in LaTeX, for papers.

Everything is deterministic: entries keep the transcription's order, JSON keys a
fixed order, SymPy's printer its canonical term order.
"""

from __future__ import annotations

import json
from collections import Counter

import sympy as sp

from derive.algebra.trig import reduce_trig
from derive.dynamics.newton_euler import forces, tau
from derive.models.loader import load
from derive.reports.notation import grouped, trig_abbreviations
from derive.thesis import prose
from derive.thesis.algebra import Quat, trig_polynomial
from derive.thesis.check import STATUSES, Result, one_run, per_run, run

WORDS = prose.load("outputs")  # the fixed words of the products (outputs.toml)


def results() -> tuple[Result, ...]:
    """The checked transcription: every check run once."""
    return tuple(run())


# --- the thesis's notation ---------------------------------------------------------------

@per_run
def _abbreviations(section: str) -> dict:
    """3.1: C1, S1 (upper case, angles of the PUMA-like arm); 3.2-3.4: c1, s12 (planar arm)."""
    if section.startswith("3.1"):
        return trig_abbreviations(load("thesis_puma"))
    if section.startswith(("3.2", "3.3", "3.4")):
        return trig_abbreviations(load("thesis_planar2"), lower=True)
    return {}


def notation_text(value, section: str = ""):
    """A notation value as the transcription writes it: text, or lists of texts for matrices."""
    if value is None or isinstance(value, str):
        return value
    if isinstance(value, Quat):
        s, x, y, z = (notation_text(v, section) for v in value.m)
        return f"quat({s}, vec({x}, {y}, {z}))"
    if isinstance(value, (list, tuple)):
        return [notation_text(v, section) for v in value]
    if isinstance(value, sp.MatrixBase):
        if value.cols == 1:
            return [notation_text(v, section) for v in value]
        return [[notation_text(v, section) for v in value.row(i)] for i in range(value.rows)]
    expr = _readable(sp.sympify(value), section).xreplace(_abbreviations(section))
    return sp.sstr(expr)


def _readable(expr: sp.Expr, section: str) -> sp.Expr:
    """Dynamics of the planar arm grouped as the thesis prints it: one coefficient per epsilon,
    omega product and g (the same value; kept only when shorter)."""
    if not section.startswith(("3.2", "3.3", "3.4")) or sp.count_ops(expr) < 12:
        return expr
    model = load("thesis_planar2")
    rates = set(model.qd) | set(model.qdd) | {s for s in model.parameters if s.name == "g"}
    if not expr.free_symbols & rates:
        return expr
    form = grouped(reduce_trig(expr) if trig_polynomial(expr) else expr, model)
    return form if sp.count_ops(form) <= sp.count_ops(expr) else expr


def thesis_formula(entry: dict):
    """What the transcription records for an entry (its formula, claim or table row)."""
    kind = entry["kind"]
    if kind == "expression":
        return entry["text"]
    if kind == "matrix":
        return entry["rows"] if "times" not in entry else {"rows": entry["rows"], "times": entry["times"]}
    if kind == "vector":
        return entry["items"]
    if kind == "equation":
        return f"{entry['lhs']} = {entry['rhs']}"
    if kind == "statement":
        return entry["claim"]
    return entry["fields"]


def record(result: Result) -> dict:
    """The diff.json object of one result: id, section, status, thesis, derived, method and the verdict's texts."""
    entry, v = result.entry, result.verdict
    out = {"id": entry["id"], "section": entry["section"], "status": v.status,
           "thesis": thesis_formula(entry)}
    if "lhs" in entry and entry["kind"] != "equation":
        out["lhs"] = entry["lhs"]
    out["derived"] = notation_text(v.derived, entry["section"])
    out["method"] = v.method
    if v.status == "mismatch":
        out["category"] = v.category
        out["difference"] = notation_text(v.difference, entry["section"])
        if v.witness:
            out["witness"] = v.witness
        out["explanation"] = v.explanation
        out["consequence"] = v.consequence
    elif v.explanation:
        out["explanation" if v.status == "not-checkable" else "note"] = v.explanation
    return out


def diff_json(rs=None) -> str:
    """generated/thesis/diff.json: one record per transcribed entry, in transcription order."""
    rs = results() if rs is None else rs
    return json.dumps([record(r) for r in rs], indent=1, ensure_ascii=False) + "\n"


def summary(rs=None) -> list[tuple[str, int, int, int, int]]:
    """(section, entries, matches, mismatches, not checkable) per section, then the total."""
    rs = results() if rs is None else rs
    sections = list(dict.fromkeys(r.entry["section"] for r in rs))
    rows = []
    for section in sections + ["all"]:
        chosen = [r for r in rs if section in ("all", r.entry["section"])]
        count = Counter(r.verdict.status for r in chosen)
        rows.append((section, len(chosen), *(count[s] for s in STATUSES)))
    return rows


def summary_table(rs=None) -> str:
    """The per-section counts as a fixed-width text table (the command's summary)."""
    head = f"{'section':<8} {'entries':>7} {'match':>6} {'mismatch':>8} {'not-checkable':>13}"
    lines = [head, "-" * len(head)]
    for section, n, a, b, c in summary(rs):
        lines.append(f"{section:<8} {n:>7} {a:>6} {b:>8} {c:>13}")
    return "\n".join(lines)


# --- ERRATA.md -------------------------------------------------------------------------

def _block(value) -> str:
    """A notation value (text, vector, matrix, table row) as the lines of a code block."""
    if isinstance(value, list):
        if value and isinstance(value[0], list):
            return "\n".join("[" + ", ".join(row) + "]" for row in value)
        return "(" + ", ".join(value) + ")"
    if isinstance(value, dict):
        return "\n".join(f"{k} = {_block(v)}" for k, v in value.items())
    return str(value)


def _point(witness: dict) -> str:
    """A witness point as 'name = value, ...'."""
    return ", ".join(f"{k} = {x}" for k, x in witness.items())


def _words(key: str, **values) -> str:
    """A fixed piece of ERRATA.md from outputs.toml, filled with ``values``."""
    return WORDS.text("ERRATA.md", key, **values)


def _erratum(r: Result) -> list[str]:
    """The section of one mismatch in ERRATA.md: printed, transcribed, correct, difference, why, what follows."""
    e, v = r.entry, r.verdict
    rec = record(r)
    return [f"### {e['id']} (section {e['section']})", "",
            _words("printed"), "", "```latex", e["printed"].strip(), "```", "",
            _words("transcribed"), "", "```", _block(rec["thesis"]), "```", "",
            _words("derived"), "", "```", _block(rec["derived"]), "```", "",
            _words(f"{v.category}_difference"), "",
            "```", _block(rec["difference"]), "```", "",
            *([_words("witness", point=_point(v.witness)), ""] if v.witness else []),
            _words("explanation", explanation=v.explanation), "",
            _words("consequence", consequence=v.consequence), ""]


def errata_md(rs=None) -> str:
    """generated/thesis/ERRATA.md: the counts, every mismatch (formulas, then text), remarks, the unchecked."""
    rs = results() if rs is None else rs
    wrong = [r for r in rs if r.verdict.status == "mismatch"]
    out = [_words("title"), "", _words("intro"), "",
           "| section | entries | match | mismatch | not checkable |", "|---|---:|---:|---:|---:|"]
    out += [f"| {s} | {n} | {a} | {b} | {c} |" for s, n, a, b, c in summary(rs)]
    for category in ("formula", "text"):
        chosen = [r for r in wrong if r.verdict.category == category]
        out += ["", f"## {_words(category)} ({len(chosen)})", ""]
        for r in chosen:
            out += _erratum(r)
    remarks = [r for r in rs if r.verdict.status == "match" and _is_remark(r.verdict.explanation)]
    if remarks:
        out += [f"## {_words('remarks')}", ""]
        out += [f"- **{r.entry['id']}**: {r.verdict.explanation}" for r in remarks]
        out.append("")
    unchecked = [r for r in rs if r.verdict.status == "not-checkable"]
    out += [f"## {_words('not_checkable')} ({len(unchecked)})", ""]
    out += [f"- **{r.entry['id']}**: {r.verdict.explanation}" for r in unchecked]
    return "\n".join(out).rstrip() + "\n"


REMARK = "Remark: "


def _is_remark(note: str) -> bool:
    """True when a match's note carries a remark (the formula is right, the text imprecise)."""
    return REMARK.strip() in note


# --- formulas.txt / formulas.tex --------------------------------------------------------

def _kinematics():
    """(section, name, matrix) of Ke (3.1.2) and KL (3.1.3) of the PUMA-like arm."""
    from derive.thesis.sections_31 import Ke, Kl
    return [("3.1.2", "Ke", Ke()), ("3.1.3", "KL", Kl())]


def _dynamics():
    """The planar arm and (name, expression) of tau1, tau2 (N m) and the joint forces f_ix, f_iy (N, frame i)."""
    model = load("thesis_planar2")
    rows = [(f"tau{i + 1}", grouped(t, model)) for i, t in enumerate(tau(model, motors=False))]
    for i, F in enumerate(forces(model, motors=False), start=1):
        rows += [(f"f{i}{axis}", grouped(F[k], model)) for axis, k in (("x", 3), ("y", 4))]
    return model, rows


def formulas_txt() -> str:
    """generated/thesis/formulas.txt: our Ke, KL, tau and joint forces in the transcription's syntax."""
    out = [*WORDS.text("formulas.txt", "header").split("\n"), ""]
    for section, name, M in _kinematics():
        out.append(f"## {section}")
        out += [f"{name}({i + 1},{j + 1}) = {notation_text(M[i, j], section)}"
                for i in range(4) for j in range(4)]
        out.append("")
    _, rows = _dynamics()
    out.append(WORDS.text("formulas.txt", "forces"))
    out += [f"{name} = {notation_text(e, '3.2.1')}" for name, e in rows]
    return "\n".join(out) + "\n"


def _latex_names(section: str) -> dict:
    """LaTeX names C_{1}, s_{12}, ... for the trigonometric abbreviations of a section."""
    names = {}
    for abbreviation in _abbreviations(section).values():
        letter, index = abbreviation.name[0], abbreviation.name[1:]
        names[abbreviation] = sp.Symbol(f"{letter}_{{{index}}}")
    return names


def formulas_tex() -> str:
    """generated/thesis/formulas.tex: the same formulas as formulas.txt, in LaTeX (amsmath)."""
    out = [*WORDS.text("formulas.tex", "header").split("\n"), ""]
    for section, name, M in _kinematics():
        names = _latex_names(section)
        out.append(f"% {section}")
        out.append(r"\begin{align*}")
        lines = []
        for i in range(4):
            for j in range(4):
                e = sp.sympify(M[i, j]).xreplace(_abbreviations(section)).xreplace(names)
                lines.append(f"{name}({i + 1},{j + 1}) &= {sp.latex(e)}")
        out.append(" \\\\\n".join(lines))
        out += [r"\end{align*}", ""]
    model, rows = _dynamics()
    names = _latex_names("3.2.1")
    out += ["% 3.2.1", r"\begin{align*}"]
    lines = []
    for label, e in rows:
        e = sp.sympify(e).xreplace(_abbreviations("3.2.1")).xreplace(names)
        head = r"\tau_{%s}" % label[3:] if label.startswith("tau") else "f_{%s}" % label[1:]
        lines.append(f"{head} &= {sp.latex(e)}")
    out.append(" \\\\\n".join(lines))
    out += [r"\end{align*}", ""]
    return "\n".join(out)


def products() -> dict[str, str]:
    """Every generated file of the thesis diff: path under generated/ -> text, from one run of the checks."""
    with one_run():
        rs = results()
        return {"thesis/diff.json": diff_json(rs), "thesis/ERRATA.md": errata_md(rs),
                "thesis/formulas.txt": formulas_txt(), "thesis/formulas.tex": formulas_tex()}
