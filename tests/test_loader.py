"""Model files → frozen Model: every bad input is a ModelError naming file and field.

Each error test writes a small TOML text that is wrong in exactly one way and
checks that loading fails with a :class:`ModelError` whose message starts
with ``"<file>: <field>:"``.  The positive tests pin the shipped models and
the conversions the loader performs (exact numbers, rpy → rotation and
quaternion, base/DH forms → local frames).
"""

from __future__ import annotations

import dataclasses

import pytest
import sympy as sp

from derive.algebra import quaternion as quat
from derive.algebra.expr import symbol
from derive.models import bounds
from derive.models import loader
from derive.models.bounds import MAX_DOF, MAX_TOML_BYTES
from derive.models.forms import home_frames
from derive.models.loader import available_models, load, load_model, load_model_text
from derive.models.model import ModelError

PATH = "models/test_arm.toml"
SHIPPED = ["puma560", "siciliano_planar2", "thesis_planar2", "thesis_puma", "walker4"]

# Two revolute joints about z, the second 1 along x of the first: the smallest
# chain that every variation below changes in one place.
J1 = 'local = { axis = [0, 0, 1], xyz = [0, 0, 0] }'
J2 = 'local = { axis = [0, 0, 1], xyz = [1, 0, 0] }'


def joint(body: str = J1, name: str = "J1", type: str = "revolute") -> str:
    return f'\n[[joints]]\nname = "{name}"\ntype = "{type}"\n{body}\n'


def doc(*bodies: str, top: str = 'id = "test_arm"', types: tuple[str, ...] = ()) -> str:
    """A model file: ``top`` lines, then one joint J1, J2, … per body."""
    types = types or ("revolute",) * len(bodies)
    return top + "\n" + "".join(joint(b, f"J{i + 1}", t) for i, (b, t) in enumerate(zip(bodies, types)))


def two(extra1: str = "", extra2: str = "", top: str = 'id = "test_arm"') -> str:
    return doc(f"{J1}\n{extra1}", f"{J2}\n{extra2}", top=top)


def error(text: str, field: str, path: str = PATH, contains: str = "") -> ModelError:
    """Load ``text``; it must fail with a ModelError for ``path`` and ``field``."""
    with pytest.raises(ModelError) as info:
        load_model_text(text, path)
    exc = info.value
    message = str(exc)
    assert exc.path == path and exc.field == field, message
    assert message.startswith(f"{path}: {field}: " if field else f"{path}: "), message
    assert contains.lower() in message.lower(), message
    return exc


def vec(*xs) -> sp.Matrix:
    return sp.Matrix([sp.sympify(x) for x in xs])


def names(symbols) -> list[str]:
    return [s.name for s in symbols]


# --------------------------------------------------------------------------
# the test document itself is valid


def test_base_document_loads():
    m = load_model_text(two(), PATH)
    assert m.id == "test_arm" and m.dof == 2 and m.path == PATH
    assert [j.name for j in m.joints] == ["J1", "J2"]


# --------------------------------------------------------------------------
# structure of the file


def test_malformed_toml():
    error('id = "test_arm"\n[[joints]\nname = "J1"\n', "", contains="malformed TOML")


def test_missing_id():
    error(two(top='title = "no id"'), "id", contains="missing")


@pytest.mark.parametrize("bad", ['"Puma-560"', '"2arm"', '""', "5"])
def test_bad_id(bad):
    error(two(top=f"id = {bad}"), "id")


def test_missing_joints():
    error('id = "test_arm"\ntitle = "no joints"\n', "joints", contains="missing")


def test_empty_joints():
    error('id = "test_arm"\njoints = []\n', "joints")


def test_unknown_top_level_field():
    error(two(top='id = "test_arm"\ncolour = "red"'), "colour", contains="unknown field")


def test_unknown_joint_field():
    exc = error(two(extra2="axsi = [0, 0, 1]"), "joints[1].axsi", contains="unknown field")
    assert "axis" not in exc.field


def test_unknown_form_field():
    text = doc(J1, 'local = { axsi = [0, 0, 1], xyz = [1, 0, 0] }')
    error(text, "joints[1] (J2).local.axsi", contains="unknown field")


def test_unknown_joint_type():
    text = doc(J1, J2, types=("revolute", "spherical"))
    error(text, "joints[1] (J2).type", contains="spherical")


def test_joint_without_geometry():
    text = doc(J1, 'link = { mass = 1 }')
    error(text, "joints[1] (J2)", contains="no geometry")


# --------------------------------------------------------------------------
# joint axes


def test_zero_length_axis():
    error(doc(J1, 'local = { axis = [0, 0, 0], xyz = [1, 0, 0] }'),
          "joints[1] (J2).local.axis", contains="zero-length")


def test_symbolic_axis():
    text = doc(J1, 'local = { axis = ["a", 0, 0], xyz = [1, 0, 0] }', top='id = "test_arm"\nparameters = ["a"]')
    error(text, "joints[1] (J2).local.axis", contains="numeric")


def test_non_unit_axis_is_normalised_with_a_warning():
    text = doc(J1, 'local = { axis = [1, 1, 0], xyz = [1, 0, 0] }')
    with pytest.warns(UserWarning, match=r"joints\[1\] \(J2\)\.local\.axis.*normalised"):
        m = load_model_text(text, PATH)
    axis = m.joints[1].local.axis
    assert axis == sp.Matrix([sp.sqrt(2) / 2, sp.sqrt(2) / 2, 0])
    assert sp.expand(axis.dot(axis)) == 1  # exactly unit, not a float approximation


def test_non_unit_base_axis_is_normalised():
    text = doc('base = { axis = [0, 0, 2], point = [0, 0, 0] }', 'base = { axis = [3, 4, 0], point = [1, 0, 0] }')
    with pytest.warns(UserWarning, match="normalised"):
        m = load_model_text(text, PATH)
    assert m.joints[0].base.axis == sp.Matrix([0, 0, 1])
    assert m.joints[1].base.axis == sp.Matrix([sp.Rational(3, 5), sp.Rational(4, 5), 0])


def test_almost_unit_axis_is_still_normalised_exactly():
    text = doc(J1, 'local = { axis = [1, 1e-20, 0], xyz = [1, 0, 0] }')
    with pytest.warns(UserWarning, match="normalised"):
        m = load_model_text(text, PATH)
    axis = m.joints[1].local.axis
    assert sp.expand(axis.dot(axis)) == 1


def test_imaginary_axis_is_rejected():
    error(doc('local = { axis = ["sqrt(-2)", 0, "sqrt(3)"] }'), "joints[0] (J1).local.axis[0]", contains="real")


# --------------------------------------------------------------------------
# inertial data


@pytest.mark.parametrize("mass", ["-1", '"-pi"', "-2.5", '"1 - 2"'])
def test_mass_must_not_be_negative(mass):
    error(two(extra2=f"link = {{ mass = {mass} }}"), "joints[1] (J2).link.mass", contains="non-negative")


@pytest.mark.parametrize("mass", ["0", '"1 - 1"'])
def test_zero_mass_is_a_massless_link(mass):
    """A massless link (a flange, a frame marker) is legal."""
    model = load_model_text(two(extra2=f"link = {{ mass = {mass} }}"), PATH)
    assert model.joints[1].link.mass == 0


def test_motor_values_must_be_positive():
    error(two(extra1="motor = { gear_ratio = 0, rotor_inertia = 1 }"),
          "joints[0] (J1).motor.gear_ratio", contains="positive")


def test_inertia_not_positive_semidefinite():
    text = two(extra2="link = { mass = 1, inertia = { ixx = 1, iyy = 1, izz = 1, ixy = 2 } }")
    error(text, "joints[1] (J2).link.inertia", contains="positive semi-definite")


def test_inertia_negative_moment():
    text = two(extra2="link = { mass = 1, inertia = { ixx = -1, iyy = 1, izz = 1 } }")
    error(text, "joints[1] (J2).link.inertia", contains="positive semi-definite")


def test_inertia_violates_triangle_inequality():
    text = two(extra2="link = { mass = 1, inertia = { ixx = 1, iyy = 1, izz = 3 } }")
    error(text, "joints[1] (J2).link.inertia", contains="triangle")


def test_thin_rod_inertia_is_accepted():
    # Ixx = 0, Iyy = Izz: the boundary of the triangle inequality
    m = load_model_text(two(extra2="link = { mass = 1, inertia = { iyy = 2, izz = 2 } }"), PATH)
    assert m.joints[1].link.inertia == sp.diag(0, 2, 2)


@pytest.mark.parametrize("inertia", ['ixx = 1, iyy = 1, izz = 1, ixy = "sqrt(-1)"',
                                     'ixx = "exp(800)", iyy = "exp(800)", izz = "exp(800)"'])
def test_inertia_beyond_floats_never_escapes_as_another_exception(inertia):
    text = two(extra2=f"link = {{ mass = 1, inertia = {{ {inertia} }} }}")
    try:
        load_model_text(text, PATH)
    except ModelError as exc:
        assert exc.field.startswith("joints[1] (J2).link.inertia"), str(exc)


# --------------------------------------------------------------------------
# expressions


def test_unknown_symbol():
    exc = error(two(extra2='link = { mass = "m9" }', top='id = "test_arm"\nparameters = ["m2"]'),
                "joints[1] (J2).link.mass", contains="unknown symbol 'm9'")
    assert "m2" in str(exc)  # lists what is known


def test_hostile_expression_is_not_executed(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    path = tmp_path / "evil.toml"
    path.write_text(doc('local = { axis = [0, 0, 1], xyz = ["__import__(\'os\').system(\'touch X\')", 0, 0] }'),
                    encoding="utf-8")
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert str(info.value).startswith(f"{path}: joints[0] (J1).local.xyz[0]: ")
    assert not (tmp_path / "X").exists()
    assert list(tmp_path.iterdir()) == [path]


@pytest.mark.parametrize("text, construct", [
    ("(lambda: 1)()", "lambda"),
    ("pi.evalf()", "attribute"),
    ("().__class__", "attribute"),
    ("open('x')", "not allowed"),
    ("[1][0]", "not allowed"),
])
def test_code_constructs_are_rejected(text, construct):
    error(two(extra2=f'link = {{ mass = "{text}" }}'), "joints[1] (J2).link.mass", contains=construct)


def test_division_by_zero_in_a_constant():
    error(two(extra2='link = { mass = "1/0" }'), "joints[1] (J2).link.mass", contains="division by zero")


def test_division_by_zero_in_a_value():
    error(two(top='id = "test_arm"\n[values]\nk = "1/0"\n'), "values.k", contains="division by zero")


def test_non_finite_number():
    error(doc('local = { axis = [0, 0, 1], xyz = [nan, 0, 0] }'), "joints[0] (J1).local.xyz[0]",
          contains="not finite")


def test_vector_of_wrong_length():
    error(doc('local = { axis = [0, 0, 1], xyz = [1, 0] }'), "joints[0] (J1).local.xyz")


# --------------------------------------------------------------------------
# names


def test_duplicate_joint_names():
    text = doc(J1, J2).replace('name = "J2"', 'name = "J1"')
    error(text, "joints[1].name", contains="duplicate joint name 'J1'")


def test_duplicate_link_names():
    text = two(extra1='link = { name = "arm", mass = 1 }', extra2='link = { name = "arm", mass = 2 }')
    error(text, "joints[1].link.name", contains="duplicate link name 'arm'")


def test_duplicate_joint_variables():
    error(two(extra1='q = "theta"', extra2='q = "theta"'), "joints[1] (J2).q", contains="already defined")


def test_parameter_equal_to_a_joint_variable():
    text = two(extra1='q = "L"', top='id = "test_arm"\nparameters = ["L"]')
    error(text, "joints[0] (J1).q", contains="already defined")


def test_value_equal_to_a_parameter():
    text = two(top='id = "test_arm"\nparameters = ["L"]\n[values]\nL = 1\n')
    error(text, "values.L", contains="already defined")


def test_velocity_equal_to_another_joints_variable():
    error(two(extra2='qd = "q1"'), "joints[1] (J2).qd", contains="already defined")


@pytest.mark.parametrize("name", ["pi", "sin", "lambda", "__x", "a b"])
def test_reserved_or_invalid_symbol_names(name):
    error(two(top=f'id = "test_arm"\nparameters = ["{name}"]'), "parameters[0]")


# --------------------------------------------------------------------------
# the forms of a joint must be complete and agree


def test_form_given_on_some_joints_only():
    text = two(extra1='base = { axis = [0, 0, 1], point = [0, 0, 0] }')
    error(text, "joints[1] (J2)", contains="form 'base'")


def test_base_form_agreeing_with_local_form_loads():
    # the point may be anywhere on the axis line
    text = two(extra1='base = { axis = [0, 0, 1], point = [0, 0, 0] }',
               extra2='base = { axis = [0, 0, 1], point = [1, 0, 7] }')
    m = load_model_text(text, PATH)
    assert m.joints[1].given == ("local", "base")
    assert m.joints[1].base.point == sp.Matrix([1, 0, 7])


def test_base_form_through_a_different_line():
    text = two(extra1='base = { axis = [0, 0, 1], point = [0, 0, 0] }',
               extra2='base = { axis = [0, 0, 1], point = [2, 0, 0] }')
    error(text, "joints[1] (J2).base", contains="disagrees")


def test_base_form_with_a_different_direction():
    text = two(extra1='base = { axis = [0, 0, 1], point = [0, 0, 0] }',
               extra2='base = { axis = [0, 0, -1], point = [1, 0, 0] }')
    error(text, "joints[1] (J2).base", contains="disagrees")


def test_dh_table_agreeing_with_local_form_loads():
    for text in (two('dh = { convention = "modified" }', 'dh = { convention = "modified", a = 1 }'),
                 two('dh = { convention = "standard", a = 1 }', 'dh = { convention = "standard" }')):
        m = load_model_text(text, PATH)
        assert m.joints[1].dh is not None


def test_dh_table_disagreeing_with_local_form():
    text = two('dh = { convention = "modified" }', 'dh = { convention = "modified", a = 2 }')
    error(text, "joints[1] (J2).dh", contains="disagrees")


def test_unknown_dh_convention():
    error(doc('dh = { convention = "craig" }'), "joints[0] (J1).dh.convention")


def test_mixed_dh_conventions():
    text = doc('dh = { convention = "modified" }', 'dh = { convention = "standard", a = 1 }')
    error(text, "joints[1] (J2).dh.convention", contains="same DH convention")


def test_mixed_dh_conventions_next_to_a_local_form():
    # both tables are all zeros, so each joint's axis line happens to agree
    text = doc('local = { axis = [0, 0, 1] }\ndh = { convention = "modified" }',
               'local = { axis = [0, 0, 1] }\ndh = { convention = "standard" }')
    with pytest.raises(ModelError, match="convention"):
        load_model_text(text, PATH)


# --------------------------------------------------------------------------
# limits and files


def test_file_larger_than_the_limit(tmp_path):
    path = tmp_path / "big.toml"
    text = two()
    path.write_text(text + "#" * (MAX_TOML_BYTES - len(text) + 1), encoding="utf-8")
    assert path.stat().st_size == MAX_TOML_BYTES + 1
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert str(info.value).startswith(f"{path}: ") and "limit" in str(info.value)


def test_text_larger_than_the_limit():
    text = two() + "#" * MAX_TOML_BYTES
    error(text, "", contains="limit")


def test_file_at_the_limit_loads(tmp_path):
    path = tmp_path / "full.toml"
    text = two()
    path.write_text(text + "#" * (MAX_TOML_BYTES - len(text)), encoding="utf-8")
    assert load_model(path).dof == 2


def test_more_joints_than_max_dof():
    text = doc(*[J1] * (MAX_DOF + 1))
    exc = error(text, "joints", contains=str(MAX_DOF))
    assert str(MAX_DOF + 1) in str(exc)


def test_non_utf8_file(tmp_path):
    path = tmp_path / "latin1.toml"
    path.write_bytes(two(top='id = "test_arm"\ntitle = "Bras articul\xe9"').encode("latin-1"))
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert str(info.value) == f"{path}: file is not UTF-8 text"


def test_missing_file(tmp_path):
    path = tmp_path / "absent.toml"
    with pytest.raises(ModelError) as info:
        load_model(path)
    assert str(info.value).startswith(f"{path}: cannot read file")


def test_unknown_model_id_lists_the_shipped_models():
    with pytest.raises(ModelError) as info:
        load("no_such_model")
    message = str(info.value)
    assert message.startswith("no_such_model: ")
    assert all(model_id in message for model_id in SHIPPED)


def test_load_accepts_a_path(tmp_path):
    path = tmp_path / "arm.toml"
    path.write_text(two(), encoding="utf-8")
    assert load(path).path == str(path)
    assert load(str(path)).id == "test_arm"


# --------------------------------------------------------------------------
# the shipped models


def test_available_models():
    models = available_models()
    assert list(models) == SHIPPED
    assert all(p.is_file() and p.stem == k for k, p in models.items())


@pytest.mark.parametrize("model_id", SHIPPED)
def test_shipped_models_load(model_id):
    m = load(model_id)
    assert m.id == model_id and m.dof >= 2
    assert m.path == str(available_models()[model_id])


def test_thesis_puma():
    m = load("thesis_puma")
    assert names(m.parameters) == ["D3", "d3", "L2", "D4"]
    assert names(m.q) == [f"theta{i}" for i in range(1, 7)]
    assert names(m.qd) == [f"omega{i}" for i in range(1, 7)]
    assert all(j.given == ("base", "local") and j.revolute for j in m.joints)
    assert m.gravity == sp.Matrix(loader.DEFAULT_GRAVITY)


def test_thesis_planar2():
    m = load("thesis_planar2")
    assert names(m.parameters)[:8] == ["m1", "m2", "a1", "a2", "L1", "Izz1", "Izz2", "g"]
    assert names(m.q) == ["theta1", "theta2"]
    assert names(m.qd) == ["omega1", "omega2"]
    assert names(m.qdd) == ["epsilon1", "epsilon2"]
    g = symbol("g")
    assert m.gravity == sp.Matrix([0, -g, 0])
    L2 = symbol("L2")
    assert m.tool == sp.Matrix([[1, 0, 0, L2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])


def test_siciliano_planar2_values_are_exact():
    m = load("siciliano_planar2")
    values = {s.name: v for s, v in m.values}
    expected = dict(m1=50, a1=sp.Rational(1, 2), L1=1, Izz1=10, kr1=100, Im1=sp.Rational(1, 100),
                    mm1=5, g=sp.Rational(981, 100))
    for name, value in expected.items():
        assert values[name] == value and isinstance(values[name], sp.Rational), name
    assert values["a1"] == sp.Rational(1, 2) and not isinstance(values["a1"], sp.Float)
    assert m.parameters == ()
    assert m.gravity == sp.Matrix([0, -symbol("g"), 0])
    assert m.value_map()[symbol("g")] == sp.Rational(981, 100)
    motor = m.joints[0].motor
    assert (motor.gear_ratio, motor.rotor_inertia, motor.mass) == (symbol("kr1"), symbol("Im1"), symbol("mm1"))


def test_decimal_numbers_are_exact():
    text = two(extra2='link = { mass = 0.5, com = [0.1, "0.2 + 0.1", 1e-3] }')
    link = load_model_text(text, PATH).joints[1].link
    assert link.mass == sp.Rational(1, 2) and isinstance(link.mass, sp.Rational)
    assert link.com == sp.Matrix([sp.Rational(1, 10), sp.Rational(3, 10), sp.Rational(1, 1000)])


def _rx(a):
    return sp.Matrix([[1, 0, 0], [0, sp.cos(a), -sp.sin(a)], [0, sp.sin(a), sp.cos(a)]])


def _ry(a):
    return sp.Matrix([[sp.cos(a), 0, sp.sin(a)], [0, 1, 0], [-sp.sin(a), 0, sp.cos(a)]])


def _rz(a):
    return sp.Matrix([[sp.cos(a), -sp.sin(a), 0], [sp.sin(a), sp.cos(a), 0], [0, 0, 1]])


def test_rpy_home_rotation_and_quaternion():
    text = doc('local = { axis = [0, 0, 1], xyz = [1, 2, 3], rpy = ["pi/2", 0, "pi/2"] }')
    lf = load_model_text(text, PATH).joints[0].local
    assert lf.rotation == sp.Matrix([[0, 0, 1], [1, 0, 0], [0, 1, 0]])
    assert lf.quaternion == sp.Matrix([sp.Rational(1, 2)] * 4)
    assert sp.expand(quat.to_matrix(lf.quaternion)) == lf.rotation
    assert lf.home == sp.Matrix([[0, 0, 1, 1], [1, 0, 0, 2], [0, 1, 0, 3], [0, 0, 0, 1]])


def test_rpy_general_angles():
    # half angles pi/4, pi/6, pi/3 keep the quaternion in plain square roots
    roll, pitch, yaw = sp.pi / 2, sp.pi / 3, 2 * sp.pi / 3
    text = doc('local = { axis = [0, 0, 1], rpy = ["pi/2", "pi/3", "2*pi/3"] }')
    lf = load_model_text(text, PATH).joints[0].local
    assert sp.expand(lf.rotation - _rz(yaw) * _ry(pitch) * _rx(roll)) == sp.zeros(3)  # fixed axes
    assert lf.quaternion == sp.Matrix([sp.sqrt(6) / 4, 0, sp.sqrt(2) / 2, sp.sqrt(2) / 4])
    assert sp.expand(lf.quaternion.dot(lf.quaternion)) == 1
    assert sp.expand(quat.to_matrix(lf.quaternion) - lf.rotation) == sp.zeros(3)


def test_base_form_only_gives_identity_local_frames():
    text = doc('base = { axis = [0, 0, 1], point = [1, 0, 0] }',
               'base = { axis = [1, 0, 0], point = [1, 2, 0] }',
               'base = { axis = [0, 1, 0], point = ["L", 2, 5] }',
               top='id = "test_arm"\nparameters = ["L"]', types=("revolute", "prismatic", "revolute"))
    m = load_model_text(text, PATH)
    L = symbol("L")
    assert [j.local.xyz for j in m.joints] == [vec(1, 0, 0), vec(0, 2, 0), sp.Matrix([L - 1, 0, 5])]
    assert all(j.local.rotation == sp.eye(3) and j.local.quaternion == vec(1, 0, 0, 0) for j in m.joints)
    assert [j.local.axis for j in m.joints] == [vec(0, 0, 1), vec(1, 0, 0), vec(0, 1, 0)]
    frames = home_frames(tuple(j.local for j in m.joints))
    assert [H[:3, 3] for H in frames] == [vec(1, 0, 0), vec(1, 2, 0), sp.Matrix([L, 2, 5])]
    assert all(j.given == ("base",) for j in m.joints)


def test_standard_dh_link_data_stay_in_the_dh_frame():
    # DH frame 1 = Tx(1) Rx(pi/2) in joint frame 1: y -> z, z -> -y
    text = doc('dh = { convention = "standard", a = 1, alpha = "pi/2" }\n'
               'link = { mass = 1, com = [0, 0, 1], inertia = { ixx = 1, iyy = 2, izz = 3 } }')
    link = load_model_text(text, PATH).joints[0].link
    assert link.com == vec(0, 0, 1) and link.inertia == sp.diag(1, 2, 3)
    F = link.frame
    assert (F * sp.Matrix([0, 0, 1, 1]))[:3, 0] == vec(1, -1, 0)
    assert F[:3, :3] * link.inertia * F[:3, :3].T == sp.diag(1, 3, 2)


def test_standard_dh_siciliano_centre_of_mass():
    m = load("siciliano_planar2")
    a1, a2 = symbol("a1"), symbol("a2")
    # written as (a1 - L1, 0, 0) in DH frame 1, which sits L1 along x of joint frame 1
    L1, L2 = symbol("L1"), symbol("L2")
    for link, a, L in ((m.joints[0].link, a1, L1), (m.joints[1].link, a2, L2)):
        assert link.com == sp.Matrix([a - L, 0, 0])
        assert sp.expand((link.frame * sp.Matrix([a - L, 0, 0, 1]))[:3, 0]) == sp.Matrix([a, 0, 0])
    assert m.joints[0].link.inertia == sp.diag(0, symbol("Izz1"), symbol("Izz1"))
    assert m.joints[0].local.xyz == vec(0, 0, 0)
    assert m.joints[1].local.xyz == sp.Matrix([symbol("L1"), 0, 0])


def test_modified_dh_keeps_link_data():
    text = doc('dh = { convention = "modified", a = 1, alpha = "pi/2" }\n'
               'link = { mass = 1, com = [0, 0, 1], inertia = { ixx = 1, iyy = 2, izz = 3 } }')
    j = load_model_text(text, PATH).joints[0]
    assert j.link.com == vec(0, 0, 1) and j.link.inertia == sp.diag(1, 2, 3)
    assert j.local.xyz == vec(1, 0, 0) and j.local.rotation == _rx(sp.pi / 2)


def test_default_names():
    m = load_model_text(two(), PATH)
    assert names(m.q) == ["q1", "q2"]
    assert names(m.qd) == ["qd1", "qd2"]
    assert names(m.qdd) == ["qdd1", "qdd2"]
    assert [j.link.name for j in m.joints] == ["J1_link", "J2_link"]
    assert m.title == "test_arm" and m.source == ""
    assert m.gravity == sp.Matrix([0, 0, sp.Rational(-981, 100)])
    assert m.tool == sp.eye(4)
    assert all(j.link.mass == 0 and j.motor is None for j in m.joints)
    assert all(s.is_real for s in m.q + m.qd + m.qdd)


def test_model_is_frozen():
    m = load("thesis_planar2")
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.id = "other"
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.joints[0].name = "other"
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.joints[0].link.mass = 1
    with pytest.raises(TypeError):
        m.joints[0].local.axis[0] = 5  # immutable matrices all the way down


def test_slightly_negative_moment_is_rejected_exactly():
    error(two(extra2="link = { mass = 1, inertia = { ixx = 1, iyy = -1e-90, izz = 1 } }"),
          "joints[1] (J2).link.inertia", contains="semi-definite")


def test_lumped_link_allows_zero_mass_and_axis_only_inertia():
    """Published lumped data (e.g. Corke's PUMA 560 link 1: m = 0, I = diag(0, 0.35, 0))."""
    text = two(extra2="link = { mass = 0, lumped = true, inertia = { iyy = 0.35 } }")
    m = load_model_text(text, PATH)
    assert m.joints[1].link.mass == 0
    assert m.joints[1].link.inertia == sp.diag(0, sp.Rational(35, 100), 0)
    # Without the flag the same data are rejected, and a lumped inertia must still be PSD.
    error(two(extra2="link = { mass = 1, inertia = { iyy = 0.35 } }"), "joints[1] (J2).link.inertia",
          contains="triangle")
    error(two(extra2="link = { mass = 1, lumped = true, inertia = { iyy = -0.35 } }"),
          "joints[1] (J2).link.inertia", contains="semi-definite")
    error(two(extra2='link = { mass = 1, lumped = "yes" }'), "joints[1] (J2).link.lumped")


# --- the compact DH table ------------------------------------------------------------

DH_JOINTS = """
id = "arm"
parameters = ["L1"]
[[joints]]
name = "J1"
type = "revolute"
dh = { convention = "standard", alpha = "pi/2", a = 0, d = 0.3, theta = 0 }
link = { mass = 2, com = [0, 0.1, 0], inertia = { ixx = 0.1, iyy = 0.1, izz = 0.1 } }
[[joints]]
name = "J2"
type = "prismatic"
dh = { convention = "standard", alpha = 0, a = "L1", d = 0, theta = "pi/2" }
"""

DH_TABLE = """
id = "arm"
parameters = ["L1"]
[dh_table]
convention = "standard"
columns = ["a", "alpha", "d", "theta"]
rows = [
  [0, "pi/2", 0.3, 0],
  ["L1", 0, 0, "pi/2"],
]
types = ["revolute", "prismatic"]
links = [{ mass = 2, com = [0, 0.1, 0], inertia = { ixx = 0.1, iyy = 0.1, izz = 0.1 } }, {}]
"""


def test_dh_table_is_the_same_model_as_joint_tables():
    from derive import dynamics as dyn
    from derive import kinematics as kin
    a, b = load_model_text(DH_JOINTS), load_model_text(DH_TABLE)
    assert [j.type for j in b.joints] == ["revolute", "prismatic"]
    assert sp.simplify(kin.fk(a) - kin.fk(b)) == sp.zeros(4, 4)
    assert sp.simplify(dyn.tau(a) - dyn.tau(b)) == sp.zeros(2, 1)


@pytest.mark.parametrize("edit, field", [
    (lambda t: t.replace('["L1", 0, 0, "pi/2"]', '["L1", 0, "oops(", "pi/2"]'), "dh_table.rows[1][2] (d)"),
    (lambda t: t.replace('["L1", 0, 0, "pi/2"]', '["L1", 0, 0]'), "dh_table.rows[1]"),
    (lambda t: t.replace('types = ["revolute", "prismatic"]', 'types = ["revolute"]'), "dh_table.types"),
    (lambda t: t.replace('columns = ["a", "alpha", "d", "theta"]', 'columns = ["a", "b", "d", "theta"]'),
     "dh_table.columns"),
    (lambda t: t.replace('convention = "standard"', 'convention = "denavit"'), "joints[0] (J1).dh.convention"),
    (lambda t: t + DH_JOINTS.split('parameters = ["L1"]')[1], "joints"),
])
def test_dh_table_errors_name_the_field(edit, field):
    with pytest.raises(ModelError) as info:
        load_model_text(edit(DH_TABLE), "arm.toml")
    assert f"arm.toml: {field}:" in str(info.value)


# --------------------------------------------------------------------------
# ids, bounded reading, messages


@pytest.mark.parametrize("text, ok", [
    ("a", True), ("_", True), ("UR5e", True), ("x" * 48, True), ("arm_2", True),
    ("x" * 49, False), ("2arm", False), ("my-arm", False), ("", False), ("arm\n", False), ("ärm", False),
])
def test_ids_are_exactly_the_identifier_pattern(text, ok):
    assert bounds.is_identifier(text) is ok
    if not ok and text:
        error(two(top=f'id = "{text}"'.replace("\n", "\\n")), "id", contains="is not an identifier")


@pytest.mark.parametrize("name, expected", [
    ("ur5", "ur5"),  # an identifier is kept, case included
    ("Roböter Ärm", "Roboter_Arm"),
    ("Straße-7", "Strasse_7"),
    ("7 dof", "robot_7_dof"),
    ("机器人", "robot"),
    ("--", "robot"),
    ("a" + "b" * 100, "a" + "b" * 47),
    ("Arm " * 75, "Arm_" * 11 + "Arm"),
    ("x\n\x1b[2Jy", "x_2Jy"),
])
def test_robot_names_become_ids_deterministically(name, expected):
    made = bounds.identifier_from(name)
    assert made == expected and bounds.is_identifier(made)
    assert bounds.identifier_from(name) == made


def test_only_regular_files_of_bounded_size_are_read(tmp_path):
    import os

    small = tmp_path / "m.toml"
    small.write_bytes(b"x" * 10)
    assert bounds.read_model_file(small, 10) == b"x" * 10
    with pytest.raises(ModelError, match="over the 9-byte limit"):
        bounds.read_model_file(small, 9)
    fifo = tmp_path / "f.toml"
    os.mkfifo(fifo)
    with pytest.raises(ModelError, match=r"not a regular file \(a FIFO\)"):
        load(str(fifo))  # an existing path that is no file is not "no such model"
    with pytest.raises(ModelError, match=r"not a regular file \(a folder\)"):
        load(str(tmp_path))
    with pytest.raises(ModelError, match="cannot read file"):
        bounds.read_model_file("bad\0path")


def test_messages_escape_and_cut_user_text():
    from derive.algebra.messages import clipped, one_line, quoted

    assert quoted("a\x1b[2J\nb") == "'a\\x1b[2J\\nb'"
    assert quoted("it's") == '"it\'s"'
    long = quoted("x" * 1000)
    assert len(long) == 82 and long.endswith("...'")
    assert clipped("\u202e\udcff") == "\\u202e\\udcff"  # a bidi override and a lone surrogate
    assert one_line("a\\n\nb" + "c" * 2000).startswith("a\\n\\nbc") and len(one_line("c" * 2000)) == 1000
    e = ModelError("dir/\x1bm.toml", "joints[0] (x).mass", "bad\nvalue")
    assert str(e) == "dir/\\x1bm.toml: joints[0] (x).mass: bad\\nvalue"
