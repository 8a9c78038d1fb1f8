"""The module paths of the flat package before the layers, for one deprecation period.

``import derive.loader`` (and ``from derive.rnea import rnea``, ...) still work: each old path
is a module that hands on the names of the modules that hold them now, with a
DeprecationWarning that names the new path.  New code imports the public API
(``import derive``; docs/api.md) or the new module paths.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.util
import sys
import types
import warnings

# old path → the modules that hold its names now, searched in order
MOVED: dict[str, tuple[str, ...]] = {
    "derive.expr": ("derive.algebra.expr",),
    "derive.trig": ("derive.algebra.trig",),
    "derive.quaternion": ("derive.algebra.quaternion",),
    "derive.spatial": ("derive.algebra.spatial",),
    "derive.geometry": ("derive.algebra.geometry",),
    "derive.messages": ("derive.algebra.messages",),
    "derive.program": ("derive.algebra.program", "derive.algebra.differentiation"),
    "derive.model": ("derive.models.model", "derive.algebra.exact", "derive.models.forms"),
    "derive.loader": ("derive.models.loader", "derive.models.bounds"),
    "derive.urdf": ("derive.models.urdf", "derive.kinematics.forward"),
    "derive.ik": ("derive.kinematics.ik",),
    "derive.rnea": ("derive.dynamics.newton_euler", "derive.dynamics.chain"),
    "derive.lagrange": ("derive.dynamics.lagrange",),
    "derive.regressor": ("derive.dynamics.regressor",),
    "derive.base_parameters": ("derive.dynamics.base_parameters", "derive.reports.base_parameters"),
    "derive.derivatives": ("derive.dynamics.derivatives", "derive.kinematics.derivatives",
                           "derive.algebra.differentiation"),
    "derive.ir": ("derive.codegen.ir",),
    "derive.passes": ("derive.codegen.passes",),
    "derive.names": ("derive.codegen.names", "derive.algebra.program"),
    "derive.emit": ("derive.codegen.emit",),
    "derive.output": ("derive.codegen.output",),
    "derive.printers": ("derive.codegen.printers",),
    "derive.printers.base": ("derive.codegen.printers.base",),
    "derive.printers.c": ("derive.codegen.printers.c",),
    "derive.printers.casadi": ("derive.codegen.printers.casadi",),
    "derive.printers.octave": ("derive.codegen.printers.octave",),
    "derive.opcount": ("derive.reports.ops",),
    "derive.notation": ("derive.reports.notation",),
    "derive.report": ("derive.reports.markdown",),
    "derive.plots": ("derive.reports.plots", "derive.reports.rendering"),
    "derive.png": ("derive.reports.png",),
    "derive.trajectory": ("derive.reports.trajectory",),
    "derive.scaling": ("derive.reports.scaling",),
}


class OldPath(types.ModuleType):
    """An old module path: every name is looked up in the modules that hold it now."""

    def __init__(self, name: str, homes: tuple[str, ...]):
        super().__init__(name, f"Moved: use {homes[0]} (or the public API in derive).")
        self.__homes = homes
        self.__path__ = []  # a package as far as the import system cares: old submodules resolve here too

    def __getattr__(self, attribute: str):
        if attribute.startswith("__"):
            raise AttributeError(attribute)
        for home in self.__homes:
            module = importlib.import_module(home)
            if hasattr(module, attribute):
                return getattr(module, attribute)
        raise AttributeError(f"module {self.__name__!r} (moved to {self.__homes[0]}) has no attribute {attribute!r}")

    def __dir__(self):
        return sorted({n for home in self.__homes for n in dir(importlib.import_module(home))})


class OldPathFinder(importlib.abc.MetaPathFinder, importlib.abc.Loader):
    """Finds the old paths of ``MOVED`` (first on ``sys.meta_path``, so no module is loaded twice)."""

    def find_spec(self, fullname, path=None, target=None):
        return importlib.util.spec_from_loader(fullname, self) if fullname in MOVED else None

    def create_module(self, spec):
        homes = MOVED[spec.name]
        warnings.warn(f"{spec.name} is now {homes[0]}: import it from there, or use the public API "
                      "(import derive; docs/api.md)", DeprecationWarning, stacklevel=3)
        return OldPath(spec.name, homes)

    def exec_module(self, module):
        pass


def install() -> None:
    """Put the finder of the old paths on ``sys.meta_path`` (once)."""
    if not any(isinstance(f, OldPathFinder) for f in sys.meta_path):
        sys.meta_path.insert(0, OldPathFinder())
