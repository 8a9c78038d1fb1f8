"""Command line: `python -m derive --help`.

Errors in user input (model files, options) print one line naming the file and
field and exit with status 2; ``--debug`` shows the traceback instead.  User
text in messages and in printed summaries (names, paths) is escaped and cut by
:mod:`derive.algebra.messages`, so that no file can write control characters to the
terminal.
"""

from __future__ import annotations

import argparse
import sys
import warnings
from pathlib import Path

import sympy as sp

from derive import catalog
from derive import kinematics as kin
from derive.algebra.expr import ExpressionError, parse_expression
from derive.algebra.messages import clipped, one_line, quoted, shown
from derive.codegen.output import OutputError, check_target, write_tree
from derive.codegen.printers.base import UnprintableError
from derive.models.bounds import ID_PATTERN, is_identifier
from derive.models.loader import available_models, load
from derive.models.model import Model, ModelError, NotSerial, coupling, numeric, tree_parents
from derive.models.model import ROOT_JOINTS
from derive.models.selection import (FRICTION_CHOICES, Selection, SelectionError, parse_frames, parse_gravity,
                                     parse_lock, parse_payload, select, split_top_level)
from derive.models.urdf import SNAP
from derive.reports.notation import matrix_entries, step_entries, thesis_text

EXIT_USAGE = 2
METHODS = ("Ke", "Kl", "Kq", "fk", "dh", "poe")
# what `derive dynamics` prints: the registry's dynamics with a closed form, the joint forces, and G (= g)
DYNAMICS = tuple(q.name for q in catalog.QUANTITIES if q.value is not None) + ("forces", "G", "nle")


class UsageError(Exception):
    """A bad command line; the message quotes user text with :func:`derive.algebra.messages.shown`."""


class _Parser(argparse.ArgumentParser):
    """argparse, but a bad command line gives the one ``error:`` line and exit status 2 of every
    other bad input (argparse would print the usage first and quote the text raw)."""

    def error(self, message: str):
        self.exit(EXIT_USAGE, f"error: {one_line(message, 300)} (see {self.prog} --help)\n")


def _parser() -> argparse.ArgumentParser:
    p = _Parser(prog="derive", description=(
        "Symbolic kinematics and dynamics of serial robot chains and trees, emitted as checked code."))
    p.add_argument("--debug", action="store_true", help="show tracebacks on errors")
    sub = p.add_subparsers(dest="command", metavar="COMMAND", required=True, parser_class=_Parser)
    # which chain of a robot: one set of options, the same for every command that takes a robot
    selection = argparse.ArgumentParser(add_help=False)
    selection.add_argument("--base", help="URDF: base link of the chain (default: the root link)")
    selection.add_argument("--tip", help="URDF: tip link of the chain (default: the leaf that fixed joints lead to "
                           "from the last moving link)")
    selection.add_argument("--lock", default="", metavar="NAME=VALUE,...",
                           help="hold joints rigid at a value (rad or m, e.g. elbow=pi/4); URDF joints off the chain "
                           "are locked at 0 (or the limit closest to 0) unless given here")
    selection.add_argument("--gravity", metavar="GX,GY,GZ|symbolic",
                           help="gravity in the base frame, m/s^2 (default: the model's, 0,0,-9.81 for a URDF); "
                           "symbolic: an argument g0 = (gx, gy, gz)")
    selection.add_argument("--friction", choices=tuple(FRICTION_CHOICES),
                           help="joint friction in tau and qdd: viscous Fv*qd, coulomb Fc*sign(qd), full (both and "
                           "the offset); default: what the model file declares, none for a URDF")
    selection.add_argument("--payload", metavar="symbolic|m=M,c=X,Y,Z,I=...",
                           help="a payload fixed to the tool frame: its ten inertial parameters as an argument, or "
                           "numbers (I about the centre of mass: ixx,ixy,ixz,iyy,iyz,izz)")
    selection.add_argument("--base-joint", choices=ROOT_JOINTS, default="fixed",
                           help="how the root link moves: fixed (default), free (a free flyer, Pinocchio's layout: "
                           "q = (x, y, z, qx, qy, qz, qw, joints), v = (v, w in the root frame, joint rates)) or planar; "
                           "free and planar take the whole tree")
    selection.add_argument("--frames", metavar="LINK,...",
                           help="a tree's frames: the links whose pose and Jacobian fk and jacobian give (default: "
                           "every leaf link); takes the whole tree")
    sub.add_parser("models", help="list the shipped models")
    sub.add_parser("quantities", help="list the quantities derive can emit: arguments, outputs and their shapes")
    show = sub.add_parser("show", parents=[selection],
                          help="summarise a model (shipped id, path to a .toml file, or a .urdf file)")
    show.add_argument("model")
    fk = sub.add_parser("fk", parents=[selection],
                        help="print forward kinematics: Ke, Kl, Kq (thesis 3.1), fk, DH, POE")
    fk.add_argument("model")
    fk.add_argument("--method", choices=METHODS + ("all",), default="all")
    fk.add_argument("--at", default="", metavar="NAME=EXPR,...",
                    help="substitute joint variables or parameters, e.g. theta1=pi/2,theta3=0")
    fk.add_argument("--point", default="x,y,z", metavar="X,Y,Z", help="tool point in the last frame for Kq")
    fk.add_argument("--notation", choices=("thesis", "sympy"), default="thesis",
                    help="thesis: C1 = cos(theta1), S1 = sin(theta1) (default)")
    dy = sub.add_parser("dynamics", parents=[selection], help="print τ, M, C, g (or G), ∂τ/∂q, ∂τ/∂q̇ or joint forces by Newton–Euler "
                        "(thesis 2.3.2)")
    dy.add_argument("model")
    dy.add_argument("--quantity", choices=DYNAMICS, default="tau")
    dy.add_argument("--no-motors", action="store_true", help="links only, even if the model has motors")
    dy.add_argument("--numeric", action="store_true", help="substitute the model's named values first")
    td = sub.add_parser("thesis-diff", help="check every transcribed thesis formula; print the summary")
    td.add_argument("--list", choices=("mismatch", "not-checkable", "match", "all"), default=None,
                    help="also list the entries with this status, one line each")
    em = sub.add_parser("emit", parents=[selection], help="derive and emit C, Octave and CasADi for a robot (URDF or model file)")
    em.add_argument("robot", help="a .urdf file, a model .toml file, or a shipped model id")
    em.add_argument("--out", type=Path, required=True, help="output folder: new, empty, or one derive wrote before (then replaced as a whole)")
    em.add_argument("--id", dest="model_id", help="name prefix of the functions (default: the robot's name)")
    em.add_argument("--quantities", metavar="Q,...",
                    help=f"what to emit, from {','.join(catalog.OFFERED)} (default: {','.join(catalog.DEFAULT)} for a "
                    f"chain, {','.join(catalog.TREE_DEFAULT)} for a tree)")
    bp = sub.add_parser("base-parameters", parents=[selection], help="print the base parameters of a robot: the identifiable "
                        "combinations of its inertial parameters, as formulas, and their values")
    bp.add_argument("robot", help="a .urdf file, a model .toml file, or a shipped model id")
    gen = sub.add_parser("generate", help="regenerate generated/ from the shipped models (make derive)")
    gen.add_argument("--out", type=Path, default=Path("generated"))
    return p


def _substitutions(model: Model, text: str) -> dict[sp.Symbol, sp.Expr]:
    known = {s.name: s for s in model.parameters + model.q + model.qd + model.qdd}
    known.update({s.name: s for s, _ in model.values})
    out = {}
    for item in filter(None, (t.strip() for t in split_top_level(text))):
        name, sep, value = item.partition("=")
        if not sep or name.strip() not in known:
            raise UsageError(f"--at: {quoted(item)}: expected NAME=EXPR with NAME one of {', '.join(known)}")
        try:
            out[known[name.strip()]] = parse_expression(value.strip(), where=f"--at {name.strip()}")
        except ExpressionError as exc:
            raise UsageError(str(exc)) from None
    return out


def _print_matrix(name: str, M, model: Model, notation: str, subs, steps=()) -> None:
    """``steps``: named intermediate values (a large chain's recorded products), printed first."""
    M = sp.Matrix(M).subs(subs)
    steps = [(s, e.subs(subs)) for s, e in steps]
    if subs:
        M = M.applyfunc(sp.simplify)
    print(f"{name}:")
    for label, text in (step_entries(steps, model) + matrix_entries(name, M, model) if notation == "thesis"
                        else [(s.name, sp.sstr(e)) for s, e in steps]
                        + [(f"{name}({i + 1},{j + 1})", sp.sstr(M[i, j]))
                           for i in range(M.rows) for j in range(M.cols)]):
        print(f"  {label} = {text}")


def _print_steps(steps, model: Model, notation: str, subs) -> None:
    """The named intermediate values several printed matrices share, once."""
    if steps:
        print("intermediate values:")
    for label, text in (step_entries([(s, e.subs(subs)) for s, e in steps], model) if notation == "thesis"
                        else [(s.name, sp.sstr(e.subs(subs))) for s, e in steps]):
        print(f"  {label} = {text}")


def _print_structured(name: str, build, model: Model, notation: str, subs) -> None:
    """A chain's matrix in closed form, or as its recorded steps when the closed form is large."""
    M, steps = kin.structured(build, model)
    _print_matrix(name, M, model, notation, subs, steps)


def cmd_models() -> int:
    """derive models: the shipped models, one line each."""
    for model_id, path in available_models().items():
        m = load(path)
        print(f"{model_id:20s} {m.dof} DOF  {m.title}")
    return 0


def cmd_show(args) -> int:
    """derive show MODEL: joints, forms, links and motors of a chain; a tree drawn joint by joint."""
    chosen = selected(args.model, args)
    m = chosen.model
    # names, title and paths are the file's text: escaped (a URDF name may hold a newline or ESC)
    print(f"{m.id}: {one_line(m.title)}\n  source: {one_line(m.source)}\n  file: {clipped(m.path, 300)}")
    print(f"  parameters: {', '.join(s.name for s in m.parameters) or '(none)'}")
    if m.values:
        print("  values: " + ", ".join(f"{s.name}={v}" for s, v in m.values))
    print(f"  gravity: [{', '.join(e.name if isinstance(e, sp.Symbol) else str(e) for e in m.gravity)}]")
    for name, symbols in m.inputs:
        print(f"  argument {name}: {', '.join(s.name for s in symbols)}")
    print(f"  friction: {', '.join(m.friction) or 'none'}")
    if m.is_tree:
        _show_tree(m)
        _show_locked_and_snapped(chosen)
        return 0
    for n, j in enumerate(m.joints, start=1):
        friction = "".join(f", {t} {getattr(j.friction, t)}" for t in m.friction)
        print(f"  {n}. {clipped(j.name)} ({j.type}, q={j.q}, forms: {', '.join(j.given)}) "
              f"local axis {list(j.local.axis)} xyz {list(j.local.xyz)}; "
              f"base axis {list(j.base.axis)} point {list(j.base.point)}; link {clipped(j.link.name)} m={j.link.mass}"
              f"{friction}")
    print(f"  tool: {sp.Matrix(m.tool).tolist()}")
    for mimic in m.mimic:
        follower, leader = m.joints[mimic.follower], m.joints[mimic.leader]
        print(f"  mimic: {clipped(follower.name)} follows {clipped(leader.name)}: "
              f"{follower.q} = {sp.sstr(mimic.multiplier * leader.q + mimic.offset)} (no input)")
    _show_locked_and_snapped(chosen)
    return 0


def _show_locked_and_snapped(chosen) -> None:
    """The joints a selection held rigid and the numbers it snapped, as ``derive show`` ends."""
    if chosen.locked:
        print("  locked: " + ", ".join(f"{clipped(name, 60)} = {value}" for name, value in chosen.locked))
    if chosen.snapped:
        print(f"  snapped: {len(chosen.snapped)} numbers within {SNAP:g} (relative) of an exact value, taken as it:")
        for where, text, value in chosen.snapped:
            print(f"    {where}: {text} -> {value}")


ROOT_KINDS = {"fixed": "fixed (the root link is the world frame)",
              "free": "free flyer (Pinocchio's JointModelFreeFlyer)",
              "planar": "planar (Pinocchio's JointModelPlanar, c = cos theta, s = sin theta)"}


def _root_names(symbols) -> str:
    """The root's coordinates as ``derive show`` names them: ``x``, ``qw``, ``wz`` (``base_x`` … in code)."""
    return ", ".join(s.name.removeprefix("base_") for s in symbols)


def _show_tree(m: Model) -> None:
    """``derive show`` of a tree: the root with its coordinates, nq and nv, then one line per joint
    in q order, each indented under its parent, then the frames and the joint that carries each."""
    r, followers = m.root, {mimic.follower: mimic for mimic in m.mimic}
    n = m.dof - len(followers)
    body = f", body {clipped(r.link.name)} m={r.link.mass}" if r.link is not None else ""
    coordinates = f"; q ({_root_names(r.q)}), v ({_root_names(r.v)})" if r.nq else ""
    mimics = f", {len(followers)} mimic joints with none" if followers else ""
    print(f"  root: {ROOT_KINDS[r.kind]}{body}{coordinates}; nq {r.nq + n}, nv {r.nv + n} "
          f"({n} joint coordinates{mimics})")
    depth: list[int] = []
    for k, (j, parent) in enumerate(zip(m.joints, tree_parents(m))):
        depth.append(0 if parent < 0 else depth[parent] + 1)
        marker = ""
        if k in followers:
            mimic = followers[k]
            offset = sp.sympify(mimic.offset)
            shift = "" if offset == 0 else f" {'-' if offset.is_negative else '+'}{sp.sstr(abs(offset))}"
            marker = f" [mimic of {clipped(m.joints[mimic.leader].name)} ×{sp.sstr(mimic.multiplier)}{shift}]"
        friction = "".join(f", {t} {getattr(j.friction, t)}" for t in m.friction)
        print(f"    {'  ' * depth[k]}{k + 1}. {clipped(j.name)} ({j.type}, axis {list(j.local.axis)}, "
              f"q={clipped(j.q)}) body {clipped(j.link.name)} m={j.link.mass}{friction}{marker}")
    ws = catalog.Workspace(m, m.id)
    print(f"  frames: {len(m.frames)} (outputs of fk and jacobian)")
    for f, T, J in zip(m.frames, catalog.frame_output_names(ws, "T_"), catalog.frame_output_names(ws, "J_")):
        on = "the root" if f.joint < 0 else f"{f.joint + 1}. {clipped(m.joints[f.joint].name)}"
        print(f"    {clipped(f.name)} on {on}: {T}, {J}")


def cmd_fk(args) -> int:
    """derive fk MODEL: the pose by Ke, Kl, Kq, fk, DH or POE, optionally at given values."""
    m = selected(args.model, args).model
    subs = {**coupling(m)[1], **_substitutions(m, args.at)}  # mimic joints follow their leaders
    if m.is_tree:  # a tree: the world pose of each of its frames
        if args.method not in ("all", "fk"):
            raise UsageError(f"--method {args.method}: a tree has fk only (the pose of each frame); "
                             "Ke, Kl, Kq, DH and POE are products along one chain")
        from derive.kinematics import tree as tk

        value, steps = kin.structured(lambda model, program=None: tuple(tk.frame_transforms(model, program)), m)
        _print_steps(steps, m, args.notation, subs)
        for frame, T in zip(m.frames, value):
            _print_matrix(f"T_{clipped(frame.name, 60)}", T, m, args.notation, subs)
        return 0
    methods = METHODS if args.method == "all" else (args.method,)
    for method in methods:
        if method == "Ke":
            _print_structured("Ke", kin.Ke, m, args.notation, subs)
        elif method == "Kl":
            _print_structured("KL", kin.Kl, m, args.notation, subs)
        elif method == "fk":
            _print_structured("T", kin.fk, m, args.notation, subs)
        elif method == "poe":
            _print_structured("POE", kin.poe_space, m, args.notation, subs)
        elif method == "dh":
            if all(j.dh is not None for j in m.joints):
                _print_structured("DH", kin.dh_fk, m, args.notation, subs)
            elif args.method == "dh":
                raise UsageError(f"{clipped(m.path, 200)}: model {m.id} has no DH table")
        elif method == "Kq":
            names = [t.strip() for t in split_top_level(args.point)]
            if len(names) != 3:
                raise UsageError("--point: expected three comma-separated expressions")
            try:
                point = [parse_expression(t, allow_unknown=True, where="--point") for t in names]
            except ExpressionError as exc:
                raise UsageError(str(exc)) from None
            (p, total), steps = kin.structured(kin.Kq, m, point)
            show = (lambda e: thesis_text(e, m)) if args.notation == "thesis" else sp.sstr
            if steps:
                print("Kq: intermediate values:")
            for s, e in steps:
                print(f"  {s} = {show(e.subs(subs)) if subs else show(e)}")
            print(f"Kq: point ({', '.join(map(str, point))}) of the last frame, in the base frame:")
            for axis, e in zip("xyz", p):
                e = sp.simplify(e.subs(subs)) if subs else e
                print(f"  {axis}' = {show(e)}")
            print("Kq: total rotation quaternion [q0, (qx, qy, qz)]:")
            for name, e in zip(("q0", "qx", "qy", "qz"), total):
                e = sp.simplify(e.subs(subs)) if subs else e
                print(f"  {name} = {show(e)}")
    return 0


def cmd_dynamics(args) -> int:
    """derive dynamics MODEL: a dynamics quantity of the registry, printed in closed form."""
    from derive import dynamics as dyn
    from derive.reports.notation import grouped, thesis_dynamics_text

    m = selected(args.model, args).model
    if args.numeric:
        m = numeric(m)
    motors = not args.no_motors
    small = m.dof <= 3

    def show(label, e):
        text = thesis_dynamics_text(grouped(e, m), m) if small else sp.sstr(e)
        print(f"  {label} = {text}")

    if args.quantity == "forces":
        for i, F in enumerate(dyn.forces(m, motors=motors), start=1):
            F = F.xreplace(coupling(m)[1])
            for name, k in zip(("nx", "ny", "nz", "fx", "fy", "fz"), range(6)):
                show(f"{name[0]}{i}{name[1]}", F[k])
        return 0
    if m.is_tree:
        return _tree_dynamics(args, m, show)
    if args.quantity == "nle":
        raise UsageError("--quantity nle: for trees (a URDF tree, --base-joint free or planar, or --frames)")
    quantity = catalog.REGISTRY["g" if args.quantity == "G" else args.quantity]
    # a long chain's closed forms are out of reach: its recursion's recorded steps come first
    value, steps = kin.structured(lambda model, program=None: quantity.value(model, motors=motors, program=program), m)
    if m.mimic:  # in the independent coordinates, the followers' values put in
        _, follow = coupling(m)
        value = catalog.coupled_matrix(quantity.coupling, m, value)
        steps = [(s, e.xreplace(follow)) for s, e in steps]
    return _print_dynamics(args.quantity, value, steps, show)


def _print_dynamics(name: str, value, steps, show) -> int:
    """A dynamics quantity as its recorded steps, then its entries (``name1`` or ``name(i,j)``)."""
    print(f"{name}:")
    for s, e in steps:
        show(s.name, e)
    for i in range(value.rows):
        for j in range(value.cols):
            show(f"{name}{i + 1}" if value.cols == 1 else f"{name}({i + 1},{j + 1})", value[i, j])
    return 0


def _tree_dynamics(args, m: Model, show) -> int:
    """derive dynamics of a tree: tau, M, nle or g, as the recursion's recorded steps and the entries."""
    from derive.dynamics import tree as dt

    values = {"tau": dt.inverse_dynamics, "M": dt.mass_matrix, "nle": dt.nonlinear_effects,
              "g": dt.generalized_gravity, "G": dt.generalized_gravity}
    if args.quantity not in values:
        raise UsageError(f"--quantity {args.quantity}: a tree has {', '.join(values)} here "
                         "(derive emit offers the others)")
    if m.mimic:
        raise UsageError("a tree with mimic joints: use derive emit, which maps the followers onto their leaders")
    value, steps = kin.structured(lambda model, program=None: values[args.quantity](dt.Tree.of(model),
                                                                                    program=program), m)
    return _print_dynamics(args.quantity, value, steps, show)


def cmd_generate(out: Path) -> int:
    """derive generate: every generated file, written atomically (make derive)."""
    from derive.generate import generate

    files = generate(out, progress=lambda msg: print(f"derive: {msg}", file=sys.stderr))
    print(f"derive: wrote {len(files)} files to {clipped(out, 200)}", file=sys.stderr)
    return 0


EXIT_CHECKER = 1


def selection(args) -> Selection:
    """The chain options of a command line (every command that takes a robot has them)."""
    return Selection(base=args.base, tip=args.tip, lock=parse_lock(args.lock),
                     gravity=None if args.gravity is None else parse_gravity(args.gravity),
                     friction=args.friction,
                     payload=None if args.payload is None else parse_payload(args.payload),
                     base_joint=args.base_joint, frames=None if args.frames is None else parse_frames(args.frames))


def selected(ref: str, args, model_id: str | None = None):
    """The model of ``ref`` under the command line's selection; its notes (the joints locked, an id
    made from a robot name) go to stderr, one line each."""
    chosen = select(ref, selection(args), model_id)
    for note in chosen.notes:
        print(f"derive: {note}", file=sys.stderr)
    return chosen


def cmd_emit(args) -> int:
    """derive emit ROBOT: the registry's quantities as C, Octave and CasADi, with the manifest."""
    from derive.codegen.emit import emit_all

    wanted = None if args.quantities is None else [q.strip() for q in args.quantities.split(",") if q.strip()]
    unknown = [q for q in wanted or () if q not in catalog.OFFERED]
    if unknown or wanted == []:
        raise UsageError(f"--quantities: unknown {shown(unknown)}; expected some of {', '.join(catalog.OFFERED)}")
    if args.model_id is not None and not is_identifier(args.model_id):
        raise UsageError(f"--id {quoted(args.model_id)}: expected an identifier matching {ID_PATTERN.pattern} "
                         "(letters, digits and _, not starting with a digit, at most 48 characters)")
    say = lambda msg: print(f"derive: {msg}", file=sys.stderr)  # noqa: E731
    model = numeric(selected(args.robot, args, args.model_id).model)
    if wanted is None:
        wanted = list(catalog.TREE_DEFAULT if model.is_tree else catalog.DEFAULT)
    offered = catalog.TREE_OFFERED if model.is_tree else tuple(q.name for q in catalog.QUANTITIES
                                                                   if q.offered and q.chains)
    refused = [q for q in wanted if q not in offered]
    if refused:
        kind = "a tree" if model.is_tree else "a serial chain"
        raise UsageError(f"--quantities: {', '.join(refused)} not offered for {kind}; expected some of "
                         f"{', '.join(offered)}")
    protected = (Path(args.robot),) if Path(args.robot).exists() else ()
    check_target(args.out, protected)  # before the derivation: a refused folder costs nothing
    root = f", {model.root.kind} root" if model.is_tree else ""
    say(f"{model.id}: {model.dof} joints{root} ({', '.join(clipped(j.name, 40) for j in model.joints)})")
    workspace = catalog.Workspace(model, model.id)
    fns = []
    # kinematics first, then dynamics, each in the order asked
    for quantity in sorted(dict.fromkeys(wanted), key=lambda q: catalog.REGISTRY[q].kind != "kinematics"):
        say(f"{model.id}: deriving {quantity}")
        fns += catalog.functions_of(workspace, (quantity,))
    files = emit_all(fns, say, prefix="")
    if "base_regressor" in wanted:  # the β that multiply Y_b: their formulas in π, and values for this robot
        from derive.reports.base_parameters import markdown
        files["base_parameters.md"] = markdown(model, workspace.base_parameters)
    write_tree(files, args.out, protected)
    say(f"wrote {len(files)} files to {clipped(args.out, 200)}")
    return 0


def cmd_base_parameters(args) -> int:
    """derive base-parameters ROBOT: the base parameters report."""
    from derive.reports.base_parameters import markdown

    model = numeric(selected(args.robot, args).model)
    print(markdown(model, catalog.Workspace(model, model.id).base_parameters), end="")
    return 0


def cmd_thesis_diff(args) -> int:
    """Summary of the thesis diff.  Thesis errors are findings (exit 0); a failing check exits 1."""
    from derive.thesis.outputs import results, summary_table

    try:
        rs = results()
    except Exception as exc:  # a check that raises is a bug of the checker, not of the thesis
        if args.debug:
            raise
        print(f"error: thesis checker failed: {exc}", file=sys.stderr)
        return EXIT_CHECKER
    print(summary_table(rs))
    if args.list:
        print()
        for r in rs:
            if args.list in ("all", r.verdict.status):
                first = r.verdict.explanation.split(". ")[0]
                print(f"{r.verdict.status:<13} {r.entry['id']}: {first}")
    return 0


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (0, 1 for a failing thesis check, 2 for bad input)."""
    args = _parser().parse_args(argv)
    warnings.simplefilter("default")
    warnings.formatwarning = lambda msg, *a, **k: f"warning: {one_line(str(msg))}\n"
    try:
        if args.command == "models":
            return cmd_models()
        if args.command == "quantities":
            print(catalog.markdown_table(), end="")
            return 0
        if args.command == "show":
            return cmd_show(args)
        if args.command == "fk":
            return cmd_fk(args)
        if args.command == "dynamics":
            return cmd_dynamics(args)
        if args.command == "thesis-diff":
            return cmd_thesis_diff(args)
        if args.command == "emit":
            return cmd_emit(args)
        if args.command == "base-parameters":
            return cmd_base_parameters(args)
        return cmd_generate(args.out)
    except (ModelError, UsageError, SelectionError, OutputError, UnprintableError, NotSerial) as exc:
        if args.debug:
            raise
        print(f"error: {one_line(str(exc))}", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print("interrupted; nothing was changed", file=sys.stderr)
        return 130
    except BrokenPipeError:  # e.g. `derive fk thesis_puma | head`
        sys.stderr.close()
        return 0
