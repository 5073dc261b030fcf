"""Public functions with three or more parameters document them: a Google-style ``Args:``
section (ruff's D417, google convention, then checks it names every parameter).

Public: a name without a leading underscore, in a class (if any) whose name has none, not
nested in a function; ``self`` and ``cls`` do not count; ``@overload`` stubs are skipped (the
implementation carries the docstring).
"""

from __future__ import annotations

import ast
from collections.abc import Iterator
from pathlib import Path

import pytest

ROOTS = ('vehicle_sim', 'scenario_player')
MIN_PARAMETERS = 3
REPO = Path(__file__).resolve().parents[1]


def _is_overload(node: ast.FunctionDef | ast.AsyncFunctionDef) -> bool:
    return any(
        (isinstance(d, ast.Name) and d.id == 'overload')
        or (isinstance(d, ast.Attribute) and d.attr == 'overload')
        for d in node.decorator_list
    )


def parameters(node: ast.FunctionDef | ast.AsyncFunctionDef) -> list[str]:
    """Every parameter of ``node`` but ``self`` and ``cls``, ``*args`` and ``**kwargs`` too."""
    a = node.args
    names = [p.arg for p in (*a.posonlyargs, *a.args, *a.kwonlyargs)]
    names += [p.arg for p in (a.vararg, a.kwarg) if p is not None]
    return [n for n in names if n not in ('self', 'cls')]


def undocumented(tree: ast.Module, prefix: str = '') -> Iterator[str]:
    """``qualified.name`` of each public function of ``tree`` with >= 3 parameters and no
    ``Args:`` section in its docstring."""

    def visit(node: ast.AST, scope: str) -> Iterator[str]:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.ClassDef) and not child.name.startswith('_'):
                yield from visit(child, f'{scope}{child.name}.')
            elif isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                public = not child.name.startswith('_') and not _is_overload(child)
                doc = ast.get_docstring(child) or ''
                if public and len(parameters(child)) >= MIN_PARAMETERS and 'Args:' not in doc:
                    yield f'{scope}{child.name} (line {child.lineno})'

    yield from visit(tree, prefix)


def _modules() -> list[Path]:
    return sorted(p for root in ROOTS for p in (REPO / root).rglob('*.py'))


@pytest.mark.parametrize('path', _modules(), ids=lambda p: str(p.relative_to(REPO)))
def test_public_functions_with_three_parameters_have_an_args_section(path: Path) -> None:
    missing = list(undocumented(ast.parse(path.read_text(), str(path))))
    assert not missing, f'{path.relative_to(REPO)}: no Args section: {", ".join(missing)}'


@pytest.mark.parametrize(
    ('source', 'found'),
    [
        ('def f(a, b, c):\n    """Doc."""\n', ['f (line 1)']),
        ('def f(a, b, c):\n    """Doc.\n\n    Args:\n        a: A.\n    """\n', []),
        ('def f(a, b):\n    """Doc."""\n', []),
        ('def _f(a, b, c):\n    """Doc."""\n', []),
        ('class C:\n    def m(self, a, b):\n        """Doc."""\n', []),
        ('class C:\n    def m(self, a, b, *c):\n        """Doc."""\n', ['C.m (line 2)']),
        ('class _C:\n    def m(self, a, b, c):\n        """Doc."""\n', []),
        ('@overload\ndef f(a, b, c): ...\n', []),
        ('def f(*, a, b, **c):\n    """Doc."""\n', ['f (line 1)']),
        ('def f(a, b, c):\n    def g(x, y, z):\n        """Doc."""\n', ['f (line 1)']),
    ],
)
def test_the_check_finds_what_it_should(source: str, found: list[str]) -> None:
    assert list(undocumented(ast.parse(source))) == found
