"""mkdocs hook: turn the Sphinx roles of the docstrings into API cross-references.

The docstrings are numpydoc and use Sphinx roles (``:func:`gamma_map```,
``:class:`~flexshape.plants.base.MoveMetrics```), which mkdocstrings leaves as
literal text.  After a page is rendered, each role becomes an optional autorefs
reference: mkdocs-autorefs then links it when the object has a page anchor and
leaves plain code otherwise.  A bare name is qualified through the package's own
objects (loaded statically with griffe) when exactly one object has that name.
"""

from __future__ import annotations

import html
import re
from collections import defaultdict
from functools import cache
from pathlib import Path
from typing import Any

_ROLE = re.compile(r":(?:py:)?(?:func|class|meth|mod|attr|data|exc|obj|const):<code>(?P<tilde>~?)(?P<target>[\w.]+?)(?P<call>\(\))?</code>")
_SRC = Path(__file__).resolve().parents[2] / "src"


@cache
def _short_names() -> dict[str, str]:
    """Last one and two components of every object's path -> the path, where unique."""
    import griffe  # mkdocstrings' own loader; only needed at docs-build time

    package = griffe.load("flexshape", search_paths=[str(_SRC)], allow_inspection=False)
    found: dict[str, set[str]] = defaultdict(set)

    def walk(obj: Any) -> None:
        for member in obj.members.values():
            if member.is_alias:
                continue
            parts = member.path.split(".")
            for k in (1, 2):
                if len(parts) > k:
                    found[".".join(parts[-k:])].add(member.path)
            walk(member)

    walk(package)
    return {name: next(iter(paths)) for name, paths in found.items() if len(paths) == 1}


def _qualify(target: str) -> str | None:
    if target == "flexshape" or target.startswith("flexshape."):
        return target
    return _short_names().get(target)


def _replace(match: re.Match[str]) -> str:
    target = match["target"]
    shown = target.rsplit(".", 1)[-1] if match["tilde"] else target
    title = f"<code>{html.escape(shown)}{match['call'] or ''}</code>"
    identifier = _qualify(target)
    if identifier is None:
        return title
    return f'<autoref identifier="{html.escape(identifier)}" optional>{title}</autoref>'


def on_page_content(html_text: str, **kwargs: Any) -> str:
    """Rewrite the roles of one rendered page (mkdocs event)."""
    return _ROLE.sub(_replace, html_text)
