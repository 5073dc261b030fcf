"""The README's `ros2 run` recipe, run as written in a colcon workspace, in several start orders.

`ros2` itself is not installable here: each ``ros2 run vehicle_sim X ARGS`` line becomes the
installed entry point ``install/vehicle_sim/lib/vehicle_sim/X ARGS`` (what ``ros2 run``
executes), started in the workspace root. The next line is started once the node of the line
before appeared in the ROS graph, and nobody stops the nodes: they must end by themselves.
"""

from __future__ import annotations

import re
import shlex
import shutil
import subprocess
from collections.abc import Iterator
from pathlib import Path

import pytest
from nodes.graph_helpers import DEADLINE_S, Probe, fresh_domain_id, reap
from test_colcon import PACKAGE, _site_packages, _venv_env, workspace  # noqa: F401

from vehicle_sim import run_info
from vehicle_sim.bag import metadata
from vehicle_sim.bag.reader import BagReader
from vehicle_sim.graph import topics
from vehicle_sim.params import load_vehicle
from vehicle_sim.scenario import load_scenario

RECIPE_SECTION = '### ros2 run'
STEPS = 10_000  # duration 10.0 s at dt 1 ms in the recipe


def recipe(readme: Path) -> list[list[str]]:
    """argv lists (after ``ros2 run vehicle_sim``) of the README's ros2 run block."""
    text = readme.read_text()
    section = text[text.index(RECIPE_SECTION) :]
    block = re.search(r'```bash\n(.*?)```', section, re.S)
    assert block, 'no bash block in the ros2 run section'
    lines = [shlex.split(line) for line in block.group(1).splitlines() if line.strip()]
    assert all(line[:3] == ['ros2', 'run', PACKAGE] for line in lines), lines
    return [line[3:] for line in lines]


def node_name(argv: list[str]) -> str:
    for i, arg in enumerate(argv):
        if arg == '-r' and argv[i + 1].startswith('__node:='):
            return argv[i + 1].partition(':=')[2]
    return argv[0]


def output_of(argv: list[str]) -> str:
    (value,) = [a.partition(':=')[2] for a in argv if a.startswith('output:=')]
    return value


ORDERS = {
    'as-written': lambda lines: lines,
    'reversed': lambda lines: lines[::-1],
}


@pytest.fixture(params=sorted(ORDERS))
def started(
    request: pytest.FixtureRequest,
    repo_root: Path,
    workspace: Path,  # noqa: F811
) -> Iterator[tuple[dict[str, subprocess.Popen[bytes]], Path, Path]]:
    """The recipe's nodes started in one order; (processes by node name, bag, log dir)."""
    lines = ORDERS[request.param](recipe(repo_root / 'README.md'))
    domain = fresh_domain_id()
    env = _venv_env(workspace)
    env['PYTHONPATH'] = str(_site_packages(workspace))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env['ROS_DOMAIN_ID'] = str(domain)
    bag = workspace / output_of(next(line for line in lines if line[0] == 'recorder'))
    shutil.rmtree(bag, ignore_errors=True)  # the bag of the order before
    logs = workspace / f'logs-{request.param}'
    logs.mkdir()
    probe = Probe('readme_probe', domain)
    procs: dict[str, subprocess.Popen[bytes]] = {}
    try:
        for argv in lines:
            name = node_name(argv)
            exe = workspace / 'install' / PACKAGE / 'lib' / PACKAGE / argv[0]
            with (logs / f'{name}.log').open('wb') as log:
                procs[name] = subprocess.Popen(
                    [str(exe), *argv[1:]], cwd=workspace, env=env, stdout=log,
                    stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                )  # fmt: skip
            probe.spin_until(
                lambda name=name: name in probe.node.get_node_names(),
                f'node {name} in the graph',
                alive=procs,
            )
        yield procs, bag, logs
    finally:
        probe.close()
        for proc in procs.values():
            reap(proc)


@pytest.mark.slow
@pytest.mark.graph
def test_recipe_runs_to_the_end_by_itself_and_records_every_step(
    started: tuple[dict[str, subprocess.Popen[bytes]], Path, Path],
) -> None:
    procs, bag, logs = started
    limit = STEPS / 1000 + 3 * DEADLINE_S  # real time (the recipe's rate), then generous
    procs['chassis'].wait(timeout=limit)
    # The recorder finalized the bag before the chassis exited (a launch stops on that exit).
    reader = BagReader(bag)
    summary = reader.scan()
    assert reader.truncated == [] and all(scan.finalized for scan in reader.scans)
    codes = {name: proc.wait(timeout=DEADLINE_S) for name, proc in procs.items()}
    output = {name: (logs / f'{name}.log').read_text(errors='replace') for name in procs}
    assert codes == dict.fromkeys(procs, 0), output
    counts = {name: summary[name].message_count for name in topics.PER_STEP_TOPICS}
    assert counts == dict.fromkeys(topics.PER_STEP_TOPICS, STEPS + 1)
    assert reader.metadata is not None and metadata.gaps_of(reader.metadata) == {}
    assert reader.metadata.message_count == sum(t.message_count for t in summary.values())
    assert 'INCOMPLETE' not in output['recorder']
    run = run_info.of_bag(bag)
    assert run is not None and run.scenario == 'ex4_braking'
    assert run.params() == load_vehicle('ex4_car')


def test_the_docs_include_the_readmes_recipe() -> None:
    """The ROS 2 page shows the recipe by including the README's lines, not a copy of them."""
    page = (Path(__file__).resolve().parents[1] / 'docs' / 'guide' / 'ros2.md').read_text()
    assert '```{include} ../../README.md\n:start-after: <!-- ros2-run-recipe -->\n' in page
    readme = (Path(__file__).resolve().parents[1] / 'README.md').read_text()
    included = readme.split('<!-- ros2-run-recipe -->', 1)[1].split('<!-- /ros2-run-recipe -->')[0]
    assert re.search(r'```bash\n(.*?)```', included, re.S), 'no bash block between the markers'
    assert included.strip().startswith('```bash') and included.strip().endswith('```')


def test_the_closed_loop_recipe_gives_the_chassis_the_scenarios_values() -> None:
    """The duration and entry speed docs/guide/ros2.md tells the lane change's chassis to take."""
    page = Path(__file__).resolve().parents[1] / 'docs' / 'guide' / 'ros2.md'
    found = re.search(r'`duration:=([\d.]+) -p initial_u:=([\d.]+)', page.read_text())
    assert found, 'no chassis duration and initial_u for the lane change in docs/guide/ros2.md'
    scenario = load_scenario('iso3888_double_lane_change')
    assert (float(found[1]), float(found[2])) == (scenario.duration, scenario.initial_u)
