"""The module paths of the flat package still import, with a warning that names the new path."""

from __future__ import annotations

import importlib
import subprocess
import sys
import warnings

import pytest

from derive import moved

# (old path, a name it had, the module that holds that name now)
NAMES = [
    ("derive.loader", "load", "derive.models.loader"),
    ("derive.loader", "MAX_DOF", "derive.models.bounds"),
    ("derive.model", "numeric", "derive.models.model"),
    ("derive.model", "substitute", "derive.algebra.exact"),
    ("derive.rnea", "rnea", "derive.dynamics.newton_euler"),
    ("derive.rnea", "Chain", "derive.dynamics.chain"),
    ("derive.base_parameters", "markdown", "derive.reports.base_parameters"),
    ("derive.derivatives", "jacobian_dot", "derive.kinematics.derivatives"),
    ("derive.names", "internal_symbol", "derive.algebra.program"),
    ("derive.urdf", "link_poses", "derive.kinematics.forward"),
    ("derive.printers.c", "CPrinter", "derive.codegen.printers.c"),
    ("derive.trajectory", "products", "derive.reports.trajectory"),
    ("derive.opcount", "ops_md", "derive.reports.ops"),
]


@pytest.mark.parametrize("old, name, home", NAMES)
def test_an_old_path_hands_on_the_same_object(old, name, home):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)  # the warning itself: the next test
        value = getattr(importlib.import_module(old), name)
    assert value is getattr(importlib.import_module(home), name)


def test_every_old_path_warns_once_and_names_its_new_home():
    code = ("import warnings, importlib\n"
            "import derive\n"
            "from derive.moved import MOVED\n"
            "for old, homes in MOVED.items():\n"
            "    with warnings.catch_warnings(record=True) as w:\n"
            "        warnings.simplefilter('always')\n"
            "        importlib.import_module(old)\n"
            "    assert len(w) == 1 and w[0].category is DeprecationWarning and homes[0] in str(w[0].message), old\n"
            "    for home in homes:\n"
            "        importlib.import_module(home)\n"
            "print(len(MOVED))\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    assert int(done.stdout) == len(moved.MOVED) > 30


def test_the_package_itself_imports_without_a_warning():
    done = subprocess.run([sys.executable, "-W", "error::DeprecationWarning", "-c", "import derive, derive.cli"],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_a_name_that_is_nowhere_is_an_attribute_error_naming_the_new_path():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        module = importlib.import_module("derive.rnea")
    with pytest.raises(AttributeError, match="derive.dynamics.newton_euler"):
        module.no_such_name  # noqa: B018
