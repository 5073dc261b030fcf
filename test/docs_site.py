"""The documentation site as the tests see it: its pages and the tables its extension renders.

``docs/_ext/vsim_docs.py`` renders the interface reference's tables from the code's own tables;
these helpers give the tests the rendered cells (as the built page shows them) and the table
names each page's directives render, without building the site.
"""

from __future__ import annotations

import importlib
import sys
from pathlib import Path
from types import ModuleType

REPO = Path(__file__).resolve().parents[1]
DOCS = REPO / 'docs'
INTERFACES = DOCS / 'interfaces.md'


def extension() -> ModuleType:
    """The site's Sphinx extension module (``docs/_ext/vsim_docs.py``)."""
    ext_dir = str(DOCS / '_ext')
    if ext_dir not in sys.path:
        sys.path.insert(0, ext_dir)
    return importlib.import_module('vsim_docs')


def rendered(name: str) -> list[tuple[str, ...]]:
    """The body rows of table ``name`` as the page shows them: each cell's text."""
    ext = extension()
    header, rows = ext.TABLES[name]()
    table = ext.table_node(header, rows)
    body = table.children[0].children[-1]  # tgroup: colspecs, thead, tbody
    return [tuple(entry.astext() for entry in row.children) for row in body.children]


def shown(rows: list[tuple[str, ...]]) -> list[tuple[str, ...]]:
    """Markdown cells as the page shows them: the backticks of code spans dropped."""
    return [tuple(cell.replace('`', '') for cell in row) for row in rows]


def tables_on(page: Path = INTERFACES) -> list[str]:
    """The table names the ``{vsim-table}`` directives of ``page`` render, in order."""
    names: list[str] = extension().tables_in(page)
    return names
