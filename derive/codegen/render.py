"""Jinja2 environment for the templates/ folder (layout only, no math).

The layouts are the top-level ``templates/`` of the source tree; an installed wheel carries
them as ``derive/templates/`` (pyproject.toml maps the one onto the other).
"""

from __future__ import annotations

from functools import cache
from pathlib import Path

import jinja2

_HERE = Path(__file__).resolve().parent.parent  # the derive package


def template_folder() -> Path:
    """The installed layouts, else those of the checkout this package runs from."""
    for folder in (_HERE / "templates", _HERE.parent / "templates"):
        if (folder / "c" / "function.c.j2").is_file():
            return folder
    raise FileNotFoundError(f"the code templates are missing: neither {_HERE / 'templates'} nor "
                            f"{_HERE.parent / 'templates'} holds c/function.c.j2; reinstall derive")


@cache
def environment() -> jinja2.Environment:
    """The Jinja environment of the layouts (strict: an undefined name is an error); made once, it holds no result."""
    return jinja2.Environment(loader=jinja2.FileSystemLoader(template_folder()), undefined=jinja2.StrictUndefined,
                              keep_trailing_newline=True, trim_blocks=False, autoescape=False)


def render(name: str, **context) -> str:
    """The layout ``name`` (a path under templates/) filled with ``context``."""
    return environment().get_template(name).render(**context)
