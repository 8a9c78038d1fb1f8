"""Jinja2 environment for the templates/ folder (layout only, no math).

The layouts are the top-level ``templates/`` of the source tree; an installed wheel carries
them as ``derive/templates/`` (pyproject.toml maps the one onto the other).
"""

from __future__ import annotations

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


class Layouts:
    """The Jinja layouts of templates/, strict (an undefined name is an error).

    Loading parses each layout once per object: emission makes one and renders every file
    with it; a one-off :func:`render` makes its own.  Nothing is kept between objects.
    """

    def __init__(self, folder: Path | None = None):
        self.environment = jinja2.Environment(loader=jinja2.FileSystemLoader(folder or template_folder()),
                                              undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                                              trim_blocks=False, autoescape=False)

    def render(self, name: str, **context) -> str:
        """The layout ``name`` (a path under templates/) filled with ``context``."""
        return self.environment.get_template(name).render(**context)


def render(name: str, **context) -> str:
    """The layout ``name`` filled with ``context``, by a :class:`Layouts` of its own."""
    return Layouts().render(name, **context)
