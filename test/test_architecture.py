"""Facts of the architecture a reader can check (docs/architecture.md): sizes, cycles, repetition.

Bounds, in lines as ``wc -l`` counts them:
- a file at most 400 (the standard's "about 400"; a checkable bound cannot be "about", so 400
  it is: the largest file written to the standard, ``analysis/metrics.py``, has 388);
- a function (``def`` line to its last line, docstring included, decorators not) at most 60;
- a folder of ``vehicle_sim`` (its own ``.py`` files, not its subfolders) at most 16 % of the
  package: "well under a fifth" taken as four fifths of a fifth (an even share of its eight
  folders would be 12.5 %);
- no block of six or more identical lines (whitespace stripped; blank, comment-only and import
  lines and docstrings' Args/Returns/Raises sections skipped) in two places of ``vehicle_sim``
  and ``scenario_player``.
Imports are read from the source (AST, every import statement wherever it stands, relative ones
resolved) and must form no cycle between files nor between packages (the subpackages of
``vehicle_sim`` among themselves; ``vehicle_sim`` and ``scenario_player``);
``scenario_player`` may import ``vehicle_sim``, never the reverse; each module imports only from
its own layer or lower ones (``LAYERS``, the layers of docs/architecture.md), and
``physics/`` reaches no ROS module through any chain of imports.
Every check also runs on a small broken tree in ``tmp_path``, so the checks are tested too.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from tree_facts import (
    MAX_FILE_LINES,
    MAX_FOLDER_SHARE,
    PACKAGE,
    cycle,
    folder_shares,
    import_graph,
    imports,
    layer_of,
    line_count,
    long_functions,
    modules,
    package_graph,
    repeated_blocks,
    ros_chain,
    subpackage,
    top_package,
    upward_imports,
)

REPO = Path(__file__).resolve().parents[1]
KNOWN = modules(REPO)
FILES = sorted(KNOWN.values())
IDS = [str(path.relative_to(REPO)) for path in FILES]
# The physics layer's modules (physics/batch, the batch engine's entry, is in the runs layer).
PHYSICS = sorted(name for name in KNOWN if layer_of(name) == layer_of(f'{PACKAGE}.physics'))


@pytest.fixture(scope='module')
def repetition() -> dict[Path, list[str]]:
    return repeated_blocks(FILES)


@pytest.mark.parametrize('path', FILES, ids=IDS)
def test_file_has_at_most_400_lines(path: Path) -> None:
    lines = line_count(path)
    assert lines <= MAX_FILE_LINES, f'{path.relative_to(REPO)}: {lines} lines'


@pytest.mark.parametrize('path', FILES, ids=IDS)
def test_no_function_over_60_lines(path: Path) -> None:
    found = long_functions(path)
    assert found == [], f'{path.relative_to(REPO)}: ' + '; '.join(found)


@pytest.mark.parametrize('folder', sorted(folder_shares(REPO)))
def test_folder_holds_at_most_16_percent_of_the_package(folder: str) -> None:
    share = folder_shares(REPO)[folder]
    assert share <= MAX_FOLDER_SHARE, f'{folder}/ holds {share:.1%} of {PACKAGE}/'


def test_no_import_cycle_between_files() -> None:
    assert cycle(import_graph(KNOWN)) is None


def test_no_import_cycle_between_subpackages() -> None:
    assert cycle(package_graph(import_graph(KNOWN), lambda m: subpackage(m, KNOWN))) is None


def test_no_import_cycle_between_vehicle_sim_and_scenario_player() -> None:
    assert cycle(package_graph(import_graph(KNOWN), top_package)) is None


@pytest.mark.parametrize('name', sorted(n for n in KNOWN if n.startswith(PACKAGE)))
def test_vehicle_sim_never_imports_scenario_player(name: str) -> None:
    assert not any(t.startswith('scenario_player') for t in imports(name, KNOWN)[0])


@pytest.mark.parametrize('name', sorted(KNOWN))
def test_module_imports_only_from_its_layer_or_lower_ones(name: str) -> None:
    assert upward_imports(name, KNOWN) == []


@pytest.mark.parametrize('name', PHYSICS)
def test_physics_reaches_no_ros_module(name: str) -> None:
    assert ros_chain(name, KNOWN) is None


@pytest.mark.parametrize('path', FILES, ids=IDS)
def test_no_block_of_six_lines_repeated(path: Path, repetition: dict[Path, list[str]]) -> None:
    found = [place.replace(f'{REPO}/', '') for place in repetition.get(path, [])]
    assert found == [], f'{path.relative_to(REPO)}: ' + '; '.join(found)


# The checks themselves, on broken trees.


def write(root: Path, files: dict[str, str]) -> Path:
    """The files (path -> text) below root, with an empty ``__init__.py`` in every new folder."""
    for name, text in files.items():
        for folder in reversed((root / name).relative_to(root).parents[:-1]):
            (root / folder).mkdir(exist_ok=True)
            (root / folder / '__init__.py').touch()
        (root / name).write_text(text)
    return root


def test_a_file_level_cycle_through_relative_imports_is_found(tmp_path: Path) -> None:
    write(tmp_path, {
        'vehicle_sim/a.py': 'from .sub import b\n',
        'vehicle_sim/sub/b.py': 'from ..a import thing\n',
    })  # fmt: skip
    found = cycle(import_graph(modules(tmp_path)))
    assert found is not None and set(found) == {'vehicle_sim.a', 'vehicle_sim.sub.b'}


PACKAGE_CYCLES = {
    'between subpackages, no file cycle': ('sub', {'vehicle_sim.x', 'vehicle_sim.y'}, {
        'vehicle_sim/x/one.py': 'import vehicle_sim.y.two\n',
        'vehicle_sim/x/three.py': '',
        'vehicle_sim/y/two.py': '',
        'vehicle_sim/y/four.py': 'def f():\n    from vehicle_sim.x import three\n',
        'scenario_player/__init__.py': 'from vehicle_sim.x import one\n',
    }),
    'vehicle_sim importing scenario_player': ('top', {'vehicle_sim', 'scenario_player'}, {
        'vehicle_sim/runner.py': 'from scenario_player import player_node\n',
        'scenario_player/player_node.py': 'from vehicle_sim import params\n',
        'vehicle_sim/params.py': '',
    }),
}  # fmt: skip


@pytest.mark.parametrize('case', sorted(PACKAGE_CYCLES))
def test_a_package_level_cycle_is_found(tmp_path: Path, case: str) -> None:
    level, packages, files = PACKAGE_CYCLES[case]
    known = modules(write(tmp_path, files))
    graph = import_graph(known)
    assert cycle(graph) is None
    group = top_package if level == 'top' else lambda m: subpackage(m, known)
    found = cycle(package_graph(graph, group))
    assert found is not None and set(found) == packages


def test_an_upward_import_and_an_unplaced_module_are_found(tmp_path: Path) -> None:
    known = modules(write(tmp_path, {
        'vehicle_sim/bag/reader.py': 'from vehicle_sim.nodes.tyre import TyreNode\n',
        'vehicle_sim/nodes/tyre.py': 'from vehicle_sim.bag import reader\n',
        'vehicle_sim/elsewhere.py': '',
    }))  # fmt: skip
    assert upward_imports('vehicle_sim.nodes.tyre', known) == []
    assert upward_imports('vehicle_sim.bag.reader', known) == ['vehicle_sim.nodes.tyre']
    with pytest.raises(AssertionError, match='vehicle_sim.elsewhere: in no layer'):
        upward_imports('vehicle_sim.elsewhere', known)


def test_physics_reaching_rclpy_through_another_module_is_found(tmp_path: Path) -> None:
    known = modules(write(tmp_path, {
        'vehicle_sim/physics/tyre.py': 'from ..graph import topics\n',
        'vehicle_sim/graph/topics.py': 'from std_msgs.msg import Float64\n',
    }))  # fmt: skip
    chain = ros_chain('vehicle_sim.physics.tyre', known)
    assert chain == ['vehicle_sim.physics.tyre', 'vehicle_sim.graph.topics', 'std_msgs']


def test_a_long_function_and_a_large_folder_are_found(tmp_path: Path) -> None:
    body = ''.join(f'        x = {i}\n' for i in range(60))
    write(tmp_path, {
        'vehicle_sim/big/__init__.py': f'class C:\n    def run(self):\n{body}',
    })  # fmt: skip
    assert long_functions(tmp_path / 'vehicle_sim/big/__init__.py') == ['C.run (line 2): 61 lines']
    assert folder_shares(tmp_path) == {'.': 0.0, 'big': 1.0}


def test_a_repeated_block_is_found_and_imports_comments_blanks_do_not_count(
    tmp_path: Path,
) -> None:
    block = ''.join(f'    y{i} = f({i})\n' for i in range(5))
    first = f'import os\n\n\ndef f(x):\n{block}    return x\n'
    commented = block.replace('    y2', '    # why\n    y2')
    second = f'from os import (\n    path,\n)\n\n# note\ndef f(x):\n\n{commented}    return x\n'
    paths = [write(tmp_path, {'a.py': first, 'b.py': second}) / name for name in ('a.py', 'b.py')]
    assert repeated_blocks(paths) == {
        paths[0]: [f'4-10 ~ {paths[1]}:6'],
        paths[1]: [f'6-14 ~ {paths[0]}:4'],
    }
    assert repeated_blocks(paths, size=8) == {}
    imports = ''.join(f'from m{i} import (\n    f{i},\n)\n' for i in range(6))
    same = [write(tmp_path, {f'{n}.py': imports}) / f'{n}.py' for n in ('d', 'e')]
    assert repeated_blocks(same) == {}
    twice = write(tmp_path, {'c.py': first + second}) / 'c.py'
    assert repeated_blocks([twice]) == {twice: [f'4-10 ~ {twice}:16', f'16-24 ~ {twice}:4']}
    doc = '    """Doc.\n\n    Args:\n' + ''.join(f'        a{i}: A{i}.\n' for i in range(6))
    documented = [
        write(tmp_path, {f'{n}.py': f'def {n}(a0, a1, a2, a3, a4, a5):\n{doc}    """\n'})
        / f'{n}.py'
        for n in ('g', 'h')
    ]
    assert repeated_blocks(documented) == {}
