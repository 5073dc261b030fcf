"""How ``test_architecture`` reads the tree: modules and their imports (AST), import graphs and
their cycles, layers, function lengths, folder shares and repeated blocks of lines.

Every function takes the tree (a repository root or its modules) as an argument, so the tests
run it on the repository and on small broken trees alike. Bounds: ``test_architecture``.
"""

from __future__ import annotations

import ast
import graphlib
import re
from collections import defaultdict
from collections.abc import Callable
from pathlib import Path

ROOTS = ('vehicle_sim', 'scenario_player')
PACKAGE = 'vehicle_sim'
MAX_FILE_LINES = 400
MAX_FUNCTION_LINES = 60
MAX_FOLDER_SHARE = 0.16
MIN_BLOCK_LINES = 6
SECTIONS = ('Args:', 'Returns:', 'Raises:', 'Yields:')  # Google docstring sections
# The layers of docs/architecture.md, lowest first: a module imports only from its own layer or
# lower ones (a name stands for the module and everything below it).
LAYERS = (
    (
        'vehicle_sim',
        'vehicle_sim.errors',
        'vehicle_sim.input_files',
        'vehicle_sim.ros_names',
        'scenario_player',
    ),
    ('vehicle_sim.physics',),
    ('vehicle_sim.tracks',),
    (
        'vehicle_sim.yaml_file',
        'vehicle_sim.catalogue',
        'vehicle_sim.params',
        'vehicle_sim.command_limits',
        'vehicle_sim.events',
        'vehicle_sim.scenario',
        'vehicle_sim.vehicle',
        'vehicle_sim.scene',
        'vehicle_sim.control',
    ),
    ('vehicle_sim.graph',),
    ('vehicle_sim.bag', 'vehicle_sim.run_info'),
    (
        'vehicle_sim.nodes',
        'vehicle_sim.recorder',
        'vehicle_sim.teleop',
        'vehicle_sim.foxglove_bridge',
    ),
    ('vehicle_sim.analysis',),
    ('vehicle_sim.manoeuvres',),
    (
        'vehicle_sim.runner',
        'vehicle_sim.physics.batch',  # the batch engine's entry: falls back to the runner
        'vehicle_sim.inprocess',
        'vehicle_sim.studies',
        'vehicle_sim.launcher',
        'vehicle_sim.replay',
    ),
    ('vehicle_sim.report', 'vehicle_sim.sweep'),
    ('vehicle_sim.cli',),
    ('scenario_player.player_node',),
)
# Top-level names of ROS 2 Python packages (client library, message and index packages).
ROS_MODULE = re.compile(
    r'^(rclpy|rcl_.*|rosidl_.*|rosbag2_.*|ament_.*|launch|launch_ros|.*_msgs|.*_interfaces)$'
)


def modules(repo: Path, roots: tuple[str, ...] = ROOTS) -> dict[str, Path]:
    """Dotted module name -> file of every ``.py`` below the roots (a package: its __init__)."""
    found: dict[str, Path] = {}
    for root in roots:
        for path in sorted((repo / root).rglob('*.py')):
            parts = path.relative_to(repo).with_suffix('').parts
            found['.'.join(parts[:-1] if parts[-1] == '__init__' else parts)] = path
    return found


def line_count(path: Path) -> int:
    return len(path.read_text().splitlines())


def _known_prefix(name: str, known: dict[str, Path]) -> str | None:
    """The longest prefix of dotted ``name`` that is a module of the tree."""
    parts = name.split('.')
    for end in range(len(parts), 0, -1):
        if '.'.join(parts[:end]) in known:
            return '.'.join(parts[:end])
    return None


def imports(name: str, known: dict[str, Path]) -> tuple[set[str], set[str]]:
    """(modules of the tree, top-level external names) that module ``name`` imports."""
    path = known[name]
    package = name if path.name == '__init__.py' else name.rpartition('.')[0]
    inner: set[str] = set()
    outer: set[str] = set()
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if isinstance(node, ast.Import):
            targets = [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ''
            if node.level:
                anchor = package.split('.')[: len(package.split('.')) - node.level + 1]
                base = '.'.join([*anchor, *([base] if base else [])])
            targets = [
                f'{base}.{alias.name}' if f'{base}.{alias.name}' in known else base
                for alias in node.names
            ]
        else:
            continue
        for target in targets:
            resolved = _known_prefix(target, known)
            if resolved is not None:
                inner.add(resolved)
            elif target.split('.')[0] not in ROOTS:
                outer.add(target.split('.')[0])
    inner.discard(name)
    return inner, outer


def import_graph(known: dict[str, Path]) -> dict[str, set[str]]:
    """Module -> the modules of the tree it imports."""
    return {name: imports(name, known)[0] for name in known}


def subpackage(module: str, known: dict[str, Path]) -> str | None:
    """The subpackage of a root that holds the module; None for a root's own modules."""
    root, _, rest = module.partition('.')
    sub = f'{root}.{rest.split(".")[0]}'
    return sub if rest and known.get(sub, Path()).name == '__init__.py' else None


def top_package(module: str) -> str:
    return module.split('.')[0]


def package_graph(
    graph: dict[str, set[str]], group: Callable[[str], str | None]
) -> dict[str, set[str]]:
    """Package -> the other packages its modules import (modules in no group left out)."""
    edges: dict[str, set[str]] = defaultdict(set)
    for module, targets in graph.items():
        source = group(module)
        if source is not None:
            edges[source].update(g for g in map(group, targets) if g not in (None, source))
    return dict(edges)


def cycle(graph: dict[str, set[str]]) -> list[str] | None:
    """One cycle of the graph (its nodes, the first repeated at the end), or None."""
    try:
        graphlib.TopologicalSorter(graph).prepare()
    except graphlib.CycleError as err:
        return list(err.args[1])
    return None


def reachable(start: str, graph: dict[str, set[str]]) -> dict[str, list[str]]:
    """Every module reachable from ``start`` -> the import chain that reaches it."""
    chains = {start: [start]}
    todo = [start]
    while todo:
        module = todo.pop()
        for target in sorted(graph[module]):
            if target not in chains:
                chains[target] = [*chains[module], target]
                todo.append(target)
    return chains


def ros_chain(module: str, known: dict[str, Path]) -> list[str] | None:
    """An import chain from ``module`` to a ROS package, or None."""
    for reached, chain in reachable(module, import_graph(known)).items():
        ros = sorted(name for name in imports(reached, known)[1] if ROS_MODULE.match(name))
        if ros:
            return [*chain, ros[0]]
    return None


def layer_of(module: str) -> int | None:
    """Index in LAYERS of the most specific name that holds the module."""
    holders = [
        (len(name), index)
        for index, names in enumerate(LAYERS)
        for name in names
        if module == name or (module.startswith(f'{name}.') and name not in ROOTS)
    ]
    return max(holders)[1] if holders else None


def upward_imports(name: str, known: dict[str, Path]) -> list[str]:
    """The modules ``name`` imports from a higher layer (or from no layer)."""
    own = layer_of(name)
    assert own is not None, (
        f'{name}: in no layer of LAYERS (place it there and in docs/architecture.md)'
    )
    layers = {target: layer_of(target) for target in imports(name, known)[0]}
    return sorted(t for t, layer in layers.items() if layer is None or layer > own)


def long_functions(path: Path, limit: int = MAX_FUNCTION_LINES) -> list[str]:
    """``qualified.name: N lines`` of every function in the file longer than ``limit`` lines."""
    found: list[str] = []

    def visit(node: ast.AST, prefix: str) -> None:
        for child in ast.iter_child_nodes(node):
            name = prefix + str(getattr(child, 'name', None) or '')
            if isinstance(child, ast.FunctionDef | ast.AsyncFunctionDef):
                lines = (child.end_lineno or child.lineno) - child.lineno + 1
                if lines > limit:
                    found.append(f'{name} (line {child.lineno}): {lines} lines')
            visit(
                child, f'{name}.' if isinstance(child, ast.ClassDef | ast.FunctionDef) else prefix
            )

    visit(ast.parse(path.read_text(), str(path)), '')
    return found


def folder_shares(repo: Path, package: str = PACKAGE) -> dict[str, float]:
    """Folder of the package (relative, ``.`` for its top) -> its own .py lines / the package's."""
    lines: dict[str, int] = defaultdict(int)
    for path in (repo / package).rglob('*.py'):
        lines[str(path.parent.relative_to(repo / package))] += line_count(path)
    total = sum(lines.values())
    return {folder: count / total for folder, count in sorted(lines.items())}


def code_lines(path: Path) -> list[tuple[int, str]]:
    """(line number, stripped text) of the lines that count for repetition: not imports, and
    not a docstring's sections (``Args:`` on: those of one signature, e.g. a protocol's method
    and its implementations, repeat by design)."""
    text = path.read_text()
    lines = text.splitlines()
    skipped: set[int] = set()
    for node in ast.walk(ast.parse(text, str(path))):
        if isinstance(node, ast.Import | ast.ImportFrom):
            skipped.update(range(node.lineno, (node.end_lineno or node.lineno) + 1))
        has_body = ast.ClassDef | ast.FunctionDef | ast.AsyncFunctionDef
        if isinstance(node, has_body) and ast.get_docstring(node, clean=False) is not None:
            doc = node.body[0]
            end = doc.end_lineno or doc.lineno
            starts = [n for n in range(doc.lineno, end + 1) if lines[n - 1].strip() in SECTIONS]
            if starts:
                skipped.update(range(starts[0], end + 1))
    return [
        (number, line.strip())
        for number, line in enumerate(text.splitlines(), 1)
        if line.strip() and not line.strip().startswith('#') and number not in skipped
    ]


def repeated_blocks(paths: list[Path], size: int = MIN_BLOCK_LINES) -> dict[Path, list[str]]:
    """File -> ``first-last ~ other:first`` for each run of counted lines found elsewhere too."""
    counted = {path: code_lines(path) for path in paths}
    places: dict[tuple[str, ...], list[tuple[Path, int]]] = defaultdict(list)
    for path, lines in counted.items():
        for i in range(len(lines) - size + 1):
            places[tuple(text for _, text in lines[i : i + size])].append((path, i))
    partner: dict[Path, dict[int, tuple[Path, int]]] = defaultdict(dict)
    for occurrences in places.values():
        for path, i in occurrences:
            others = [(p, j) for p, j in occurrences if p != path or abs(i - j) >= size]
            if others:
                partner[path][i] = others[0]
    found: dict[Path, list[str]] = {}
    for path, windows in partner.items():
        runs: list[list[int]] = []
        for i in sorted(windows):
            if runs and i == runs[-1][-1] + 1:
                runs[-1].append(i)
            else:
                runs.append([i])
        found[path] = []
        for run in runs:
            other, j = windows[run[0]]
            first, last = counted[path][run[0]][0], counted[path][run[-1] + size - 1][0]
            found[path].append(f'{first}-{last} ~ {other}:{counted[other][j][0]}')
    return found
