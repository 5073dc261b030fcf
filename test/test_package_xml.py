"""package.xml declares what the code imports, and nothing else.

The top-level imports (AST; the standard library and the project's own modules left out) of the
package, the launch file and the tests are mapped to package.xml keys by one table,
:data:`IMPORTS`: a rosdep key (``python3-numpy``), a ROS package (``rclpy``), or ``pip NAME``
for a Python package without a rosdep key, which package.xml names in a comment
``<!-- no rosdep key: exec_depend pip NAME -->``. What the package and the launch file import
is an ``exec_depend`` (or ``depend``); what only the tests import is a ``test_depend``.
"""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest

from vehicle_sim.graph import fields

# Top-level import name: its package.xml key.
IMPORTS = {
    'ament_index_python': 'ament_index_python',
    'builtin_interfaces': 'builtin_interfaces',
    'dask': 'pip dask[distributed]',
    'distributed': 'pip dask[distributed]',
    'foxglove': 'pip foxglove-sdk',
    'geometry_msgs': 'geometry_msgs',
    'hypothesis': 'python3-hypothesis',
    'launch': 'launch',
    'launch_ros': 'launch_ros',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'pip mcap',
    'nav_msgs': 'nav_msgs',
    'numba': 'python3-numba',
    'numpy': 'python3-numpy',
    'playwright': 'pip playwright',
    'pyarrow': 'pip pyarrow',
    'pytest': 'python3-pytest',
    'rcl_interfaces': 'rcl_interfaces',
    'rclpy': 'rclpy',
    'rosbags': 'python3-rosbags-pip',
    'rosgraph_msgs': 'rosgraph_msgs',
    'scipy': 'python3-scipy',
    'sensor_msgs': 'sensor_msgs',
    'std_msgs': 'std_msgs',
    'textual': 'pip textual',
    'threadpoolctl': 'pip threadpoolctl',
    'websockets': 'python3-websockets',
    'visualization_msgs': 'visualization_msgs',
    'yaml': 'python3-yaml',
}
# A depend that no file imports: its key and why it is one (a pytest plugin, a tool run as a
# command); it may be an exec_depend or a test_depend.
UNIMPORTED = {
    'python3-pytest-timeout': 'a pytest plugin (pytest.ini: timeout)',
    'python3-pytest-xdist': 'a pytest plugin (vsim test --fast, .ci/run: -n auto)',
}
OWN = frozenset({'vehicle_sim', 'scenario_player'})
PIP_COMMENT = re.compile(r'\s*no rosdep key: (\w+) pip (\S+)\s*')
EXEC_TAGS = ('exec_depend', 'depend')
TEST_TAGS = ('test_depend',)


def top_imports(path: Path) -> set[str]:
    """Top-level names ``path`` imports, absolute imports only, without the standard library."""
    names: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            names.update(alias.name.partition('.')[0] for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            names.add(node.module.partition('.')[0])
    return names - set(sys.stdlib_module_names)


def imported_by(repo: Path, files: Iterable[Path], own: Iterable[str]) -> dict[str, set[str]]:
    """Import name: the files (relative to ``repo``) importing it, the ``own`` modules left out."""
    found: dict[str, set[str]] = {}
    for path in files:
        for name in top_imports(path) - set(own):
            found.setdefault(name, set()).add(str(path.relative_to(repo)))
    return found


def helper_modules(repo: Path) -> set[str]:
    """Modules the tests import from test/ itself (pytest puts the test folders on sys.path)."""
    return {p.stem for p in (repo / 'test').rglob('*.py')} | {
        p.name for p in (repo / 'test').rglob('*') if p.is_dir()
    }


def depends(package_xml: str) -> dict[str, set[str]]:
    """Depend tag (``exec_depend``, ``test_depend``...): its keys, ``pip NAME`` comments too."""
    parser = ET.XMLParser(target=ET.TreeBuilder(insert_comments=True))
    root = ET.fromstring(package_xml, parser)
    found: dict[str, set[str]] = {}
    for element in root:
        if element.tag is ET.Comment:
            match = PIP_COMMENT.fullmatch(element.text or '')
            if match:
                found.setdefault(match[1], set()).add(f'pip {match[2]}')
        elif isinstance(element.tag, str) and element.tag.endswith('depend'):
            found.setdefault(element.tag, set()).add((element.text or '').strip())
    return found


def _declared(declared: Mapping[str, set[str]], tags: Iterable[str]) -> set[str]:
    return set().union(*(declared.get(tag, set()) for tag in tags))


def problems(
    package_xml: str, runtime: Mapping[str, set[str]], tests: Mapping[str, set[str]]
) -> list[str]:
    """What package.xml misses or has in excess, given the imports of the package and launch
    file (``runtime``) and of the tests (name: importing files); empty when they agree."""
    declared = depends(package_xml)
    exec_keys, test_keys = _declared(declared, EXEC_TAGS), _declared(declared, TEST_TAGS)
    found = []
    for name, files in sorted({**tests, **runtime}.items()):
        where = ', '.join(sorted(files))
        key = IMPORTS.get(name)
        if key is None:
            found.append(f'{name} (imported by {where}) has no row in IMPORTS')
            continue
        tags = EXEC_TAGS if name in runtime else EXEC_TAGS + TEST_TAGS
        if key not in _declared(declared, tags):
            tag = 'exec_depend' if name in runtime else 'test_depend'
            found.append(f'{name} (imported by {where}) is not declared: {tag} {key}')
    keys = {IMPORTS.get(name) for name in runtime} | set(UNIMPORTED)
    found += [f'exec_depend {k} is imported by no module' for k in sorted(exec_keys - keys)]
    test_only = ({IMPORTS.get(name) for name in tests} - keys) | set(UNIMPORTED)
    found += [
        f'test_depend {k} is imported by no test only' for k in sorted(test_keys - test_only)
    ]
    stale = sorted(set(IMPORTS) - {*runtime, *tests})
    found += [
        f'UNIMPORTED row {k} is declared nowhere'
        for k in sorted(set(UNIMPORTED) - exec_keys - test_keys)
    ]
    found += [f'IMPORTS row {name} is imported nowhere' for name in stale]
    return found


@pytest.fixture(scope='module')
def runtime(repo_root: Path) -> dict[str, set[str]]:
    """What the package, the scenario player and the launch file import."""
    files = [
        *(repo_root / 'vehicle_sim').rglob('*.py'),
        *(repo_root / 'scenario_player').rglob('*.py'),
        *(repo_root / 'launch').glob('*.launch.py'),
    ]
    return imported_by(repo_root, files, OWN)


@pytest.fixture(scope='module')
def tests(repo_root: Path) -> dict[str, set[str]]:
    """What the tests import."""
    own = OWN | helper_modules(repo_root)
    return imported_by(repo_root, (repo_root / 'test').rglob('*.py'), own)


@pytest.fixture(scope='module')
def package_xml(repo_root: Path) -> str:
    return (repo_root / 'package.xml').read_text()


def test_package_xml_declares_every_import_and_no_other(
    package_xml: str, runtime: dict[str, set[str]], tests: dict[str, set[str]]
) -> None:
    assert problems(package_xml, runtime, tests) == []


def test_the_imports_seen_include_the_launch_file_and_the_tests(
    runtime: dict[str, set[str]], tests: dict[str, set[str]]
) -> None:
    assert runtime['launch_ros'] == {'launch/vehicle_sim.launch.py'}
    assert 'rosbags' in tests and 'rosbags' not in runtime
    assert 'nodes' not in tests and 'tree_facts' not in tests  # test helpers are the project's


def test_recorded_message_packages_are_declared(package_xml: str) -> None:
    """The recorder imports its topics' message modules by name (recorder/channel.py)."""
    packages = {spec.type_name.partition('/')[0] for spec in fields.graph_topics()}
    assert packages <= _declared(depends(package_xml), EXEC_TAGS)


def _edited(package_xml: str, old: str, new: str) -> str:
    assert old in package_xml
    return package_xml.replace(old, new)


@pytest.mark.parametrize(
    ('old', 'new', 'expected'),
    [
        (
            '<exec_depend>launch_ros</exec_depend>',
            '',
            [
                'launch_ros (imported by launch/vehicle_sim.launch.py) is not declared: '
                'exec_depend launch_ros'
            ],
        ),
        (
            '<test_depend>python3-hypothesis</test_depend>',
            '',
            ['is not declared: test_depend python3-hypothesis'],
        ),
        (
            '<exec_depend>python3-numpy</exec_depend>',
            '<test_depend>python3-numpy</test_depend>',
            [
                'is not declared: exec_depend python3-numpy',
                'test_depend python3-numpy is imported by no test only',
            ],
        ),
        (
            '<exec_depend>rclpy</exec_depend>',
            '<exec_depend>rclpy</exec_depend><exec_depend>tf2_ros</exec_depend>',
            ['exec_depend tf2_ros is imported by no module'],
        ),
        (
            '<test_depend>python3-pytest</test_depend>',
            '<test_depend>python3-pytest</test_depend><test_depend>python3-numpy</test_depend>',
            ['test_depend python3-numpy is imported by no test only'],
        ),
        (
            'no rosdep key: exec_depend pip mcap',
            'no rosdep key',
            ['is not declared: exec_depend pip mcap'],
        ),
    ],
)
def test_a_missing_or_unused_depend_is_found(
    package_xml: str,
    runtime: dict[str, set[str]],
    tests: dict[str, set[str]],
    old: str,
    new: str,
    expected: list[str],
) -> None:
    """Each edit of package.xml gives one finding per ``expected`` part, each holding it."""
    found = problems(_edited(package_xml, old, new), runtime, tests)
    assert len(found) == len(expected), found
    assert all(part in line for part, line in zip(expected, found, strict=True)), found


def test_an_import_without_a_row_is_found(
    package_xml: str, runtime: dict[str, set[str]], tests: dict[str, set[str]]
) -> None:
    found = problems(package_xml, {**runtime, 'tf2_ros': {'vehicle_sim/x.py'}}, tests)
    assert found == ['tf2_ros (imported by vehicle_sim/x.py) has no row in IMPORTS']


def test_a_depend_without_an_import_needs_its_row(
    package_xml: str,
    runtime: dict[str, set[str]],
    tests: dict[str, set[str]],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    """A pytest plugin is declared, never imported: UNIMPORTED names it and says why."""
    plugin = '<test_depend>python3-pytest-cov</test_depend>'
    pytest_line = '<test_depend>python3-pytest</test_depend>'
    with_plugin = _edited(package_xml, pytest_line, pytest_line + plugin)
    assert problems(with_plugin, runtime, tests) == [
        'test_depend python3-pytest-cov is imported by no test only'
    ]
    monkeypatch.setitem(UNIMPORTED, 'python3-pytest-cov', 'a pytest plugin')
    assert problems(with_plugin, runtime, tests) == []
    assert problems(package_xml, runtime, tests) == [
        'UNIMPORTED row python3-pytest-cov is declared nowhere'
    ]
