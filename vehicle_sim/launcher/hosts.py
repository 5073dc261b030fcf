"""The graph split over hosts (``run --nodes`` and ``live --nodes``): which of the graph's nodes
run on this side, and the run description both sides must agree on.

Both sides build the whole graph from the same command (scenario, vehicle, options) and start
only their own nodes. The chassis' side announces the description of its run (run id,
scenario, vehicle, the graph's node names) on ``/vehicle_sim/run`` (:mod:`.run_topic`); the
side without the chassis fetches it before it starts anything and refuses a difference,
naming it (:func:`refuse_mismatch`). Both need one ``ROS_DOMAIN_ID``, given: a free domain
picked on one host means nothing to the other (:func:`require_domain`).
"""

from __future__ import annotations

import contextlib
import hashlib
import json
import os
import shutil
import socket
import subprocess
import sys
import time
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml

from ..errors import LaunchError, ParameterError, ScenarioError
from ..graph.domain import DOMAIN_ENV, domain_id
from ..params import VehicleParams, param_specs
from ..scenario import Scenario
from .nodes import NodeSpec

FETCH_WAIT_S = 60.0  # how long the side without the chassis waits for it (its startup_timeout)
ANNOUNCER_EXECUTABLE = 'run_topic'  # NODE_MODULES key of the announcing process
# The live graph's extras (NODE_MODULES keys): they run on the chassis' side, unnamed.
WITH_CHASSIS = ('cmd_vel', 'foxglove_bridge')


@dataclass(frozen=True)
class Split:
    """This side's nodes of a split graph (names of :func:`graph_names`) and the run's id."""

    here: tuple[str, ...]
    run_id: str

    @property
    def chassis(self) -> bool:
        """Whether the chassis runs on this side."""
        return 'chassis' in self.here

    @property
    def recorder(self) -> bool:
        """Whether the recorder (and so the bag) is on this side."""
        return 'recorder' in self.here

    @property
    def chassis_recorder(self) -> bool:
        """Whether the chassis and the recorder are on this side (it may host the recorder)."""
        return self.chassis and self.recorder


def new_run_id() -> str:
    """A fresh run id, ``<host>-<pid>-<unix time>`` (letters, digits, ``-``: what run ids
    allow; the host's name cut to 24 characters)."""
    host = ''.join(c if c.isalnum() else '-' for c in socket.gethostname())[:24] or 'host'
    return f'{host}-{os.getpid()}-{int(time.time())}'


def check_run_id(run_id: str) -> str:
    """``run_id`` if the nodes take it (ParameterError naming the rule otherwise)."""
    from ..graph.messages import run_id_problem

    problem = run_id_problem(run_id) if run_id else 'a non-empty string'
    if problem:
        raise ParameterError(f'--run-id {run_id!r}: must be {problem}')
    return run_id


def require_domain(env: Mapping[str, str] | None = None) -> int:
    """The ``ROS_DOMAIN_ID`` both sides share (ParameterError when it is unset: a domain one
    side picked would not be the other's)."""
    domain = domain_id(os.environ if env is None else env)
    if domain is None:
        raise ParameterError(
            f'--nodes: {DOMAIN_ENV} is not set; a graph split over hosts needs one domain on '
            f'both sides: set {DOMAIN_ENV}=N (the same N on every side) for both commands'
        )
    return domain


def graph_names(nodes: Sequence[NodeSpec], *, recorded: bool) -> list[str]:
    """The names ``--nodes`` may take for the graph ``nodes``: each node's, and ``recorder``
    when the run records (a hosted recorder has no process of its own)."""
    names = [n.name for n in nodes if n.executable not in (ANNOUNCER_EXECUTABLE, *WITH_CHASSIS)]
    if recorded and 'recorder' not in names:
        names.append('recorder')
    return names


def select_nodes(
    nodes: Sequence[NodeSpec],
    split: Split,
    *,
    recorded: bool,
    hosted_controllers: Sequence[str] = (),
) -> list[NodeSpec]:
    """The nodes of ``nodes`` this side runs (a hosted recorder, the live graph's cmd_vel node
    and Foxglove bridge come with the chassis).

    Args:
        nodes: The whole graph.
        split: This side's node names.
        recorded: The run records a bag (a recorder in the graph).
        hosted_controllers: The scenario's controllers hosted in the chassis.

    Returns:
        This side's nodes, in the graph's order.

    Raises:
        ScenarioError: A name is no node of this graph (naming the allowed ones)."""
    allowed = graph_names(nodes, recorded=recorded)
    for name in split.here:
        if name in hosted_controllers:
            raise ScenarioError(
                f'--nodes: controller {name!r} is hosted in the chassis; add '
                '--controller-processes (on every side) to run it as a process of its own'
            )
        if name not in allowed:
            why = ' (--no-bag: no recorder)' if name == 'recorder' else ''
            raise ScenarioError(
                f"--nodes: {name!r} is not a node of this run's graph{why}; its nodes: "
                f'{", ".join(allowed)}'
            )
    extras = WITH_CHASSIS if split.chassis else ()
    return [n for n in nodes if n.name in split.here or n.executable in extras]


def _digest(value: Any) -> str:
    """sha256 of ``value`` as canonical JSON, 16 hex digits."""
    text = json.dumps(value, sort_keys=True, default=str)
    return hashlib.sha256(text.encode()).hexdigest()[:16]


def describe(
    run_id: str, scenario: Scenario | None, vehicle: VehicleParams, graph: Sequence[str]
) -> dict[str, Any]:
    """What both sides must agree on: the run id, the scenario (its name and a digest of each
    top-level key of its file, None for the live graph), the vehicle's parameters and the
    graph's node names.

    Args:
        run_id: The run's id.
        scenario: The scenario (None: the live graph).
        vehicle: The resolved vehicle.
        graph: The graph's node names (:func:`graph_names`).

    Returns:
        The description, plain YAML data."""
    described: dict[str, Any] = {'run_id': run_id, 'scenario': None, 'scenario_keys': {}}
    if scenario is not None:
        data = yaml.safe_load(Path(scenario.source).read_text()) or {}
        described['scenario'] = scenario.name
        described['scenario_keys'] = {str(k): _digest(v) for k, v in data.items()}
    described['vehicle'] = {spec.name: spec.default for spec in param_specs(vehicle)}
    described['graph'] = sorted(graph)
    return yaml.safe_load(yaml.safe_dump(described))  # as the other side reads it


def _first_difference(
    ours: Mapping[str, Any], theirs: Mapping[str, Any] | None
) -> tuple[str, Any, Any] | None:
    """The first key (sorted) whose value differs between the two sides' mappings (a key one
    side lacks has the value None there), with both values; None when they agree."""
    theirs = theirs or {}
    for key in sorted(set(ours) | set(theirs)):
        if ours.get(key) != theirs.get(key):
            return key, ours.get(key), theirs.get(key)
    return None


def refuse_mismatch(here: Mapping[str, Any], chassis: Mapping[str, Any]) -> None:
    """Raise naming the first difference of this side's description from the chassis'.

    Raises:
        ScenarioError: The scenarios or the graphs differ.
        ParameterError: The vehicles differ (naming the parameter and both values)."""
    run = f'(run {chassis.get("run_id")!r}; give both sides the same command but --nodes)'
    if here['scenario'] != chassis.get('scenario'):
        raise ScenarioError(
            f"--nodes: this side runs scenario {here['scenario']!r}, the chassis' side "
            f'{chassis.get("scenario")!r} {run}'
        )
    differs = _first_difference(here['scenario_keys'], chassis.get('scenario_keys'))
    if differs is not None:
        raise ScenarioError(
            f'--nodes: scenario {here["scenario"]!r}: its {differs[0]!r} differs between this '
            f"side's file and the chassis' side's {run}"
        )
    differs = _first_difference(here['vehicle'], chassis.get('vehicle'))
    if differs is not None:
        key, ours, theirs = differs
        raise ParameterError(
            f"--nodes: vehicle {key} = {ours!r} on this side, {theirs!r} on the chassis' side "
            f'{run}'
        )
    if sorted(here['graph']) != sorted(chassis.get('graph') or []):
        only_here = sorted(set(here['graph']) - set(chassis.get('graph') or []))
        only_there = sorted(set(chassis.get('graph') or []) - set(here['graph']))
        raise ScenarioError(
            f"--nodes: the graphs differ: only this side's has {only_here or 'nothing more'}, "
            f"only the chassis' side's {only_there or 'nothing more'} (--no-bag, "
            f'--controller-processes) {run}'
        )


def announcer(description: Mapping[str, Any], log_dir: Path) -> NodeSpec:
    """The process that announces ``description`` (written to ``log_dir/run.yaml``)."""
    path = log_dir / 'run.yaml'
    path.write_text(yaml.safe_dump(dict(description), sort_keys=False))
    return NodeSpec('run_description', ANNOUNCER_EXECUTABLE, {'description': str(path)})


def fetch_description(
    env: Mapping[str, str], run_id: str, wait_s: float = FETCH_WAIT_S
) -> dict[str, Any]:
    """The description the chassis of run ``run_id`` announces.

    Args:
        env: The environment of the fetching process (the graph's: domain, discovery).
        run_id: The run.
        wait_s: How long to wait for it [s].

    Returns:
        The description (:func:`describe`'s data).

    Raises:
        LaunchError: None came in ``wait_s`` seconds (naming the runs seen)."""
    argv = [sys.executable, '-m', 'vehicle_sim.launcher.run_topic', '--fetch', run_id]
    done = subprocess.run(
        [*argv, '--wait', repr(wait_s)], env=dict(env), capture_output=True, text=True,
        timeout=wait_s + 60.0, check=False,
    )  # fmt: skip
    if done.returncode != 0:
        lines = [line for line in done.stderr.splitlines() if line.strip()]
        told = lines[-1].removeprefix('error: ') if lines else f'exit {done.returncode}'
        raise LaunchError(f'--nodes: {told}')
    described = yaml.safe_load(done.stdout)
    if not isinstance(described, dict):
        raise LaunchError(f'--nodes: the run description of {run_id!r} is no mapping')
    return described


def check_against_chassis(env: Mapping[str, str], here: Mapping[str, Any]) -> None:
    """Fetch the chassis' description of this run and refuse any difference from ``here``."""
    print(
        f'--nodes: waiting for the chassis of run {here["run_id"]!r} in '
        f'{DOMAIN_ENV}={env[DOMAIN_ENV]} (at most {FETCH_WAIT_S:g} s)',
        file=sys.stderr,
        flush=True,
    )
    refuse_mismatch(here, fetch_description(env, str(here['run_id'])))


def split_graph(
    nodes: Sequence[NodeSpec],
    split: Split,
    *,
    scenario: Scenario | None,
    vehicle: VehicleParams,
    env: Mapping[str, str],
    log_dir: Path,
    recorded: bool,
    new_bag: Path | None = None,
    controller_processes: bool = False,
) -> list[NodeSpec]:
    """This side's nodes of the graph ``nodes``: with the chassis, and the process announcing
    the run's description; without it, once the chassis' description matched this side's. A
    refusal leaves no bag directory this run made (``new_bag``).

    Args:
        nodes: The whole graph.
        split: This side's node names and the run id.
        scenario: The scenario (None: the live graph).
        vehicle: The resolved vehicle.
        env: The nodes' environment (the description is fetched with it).
        log_dir: Where the description file goes.
        recorded: The run records a bag.
        new_bag: The bag directory this run made (None: none).
        controller_processes: The scenario's controllers run as processes (else hosted).

    Returns:
        The nodes to start here.

    Raises:
        ScenarioError: A name of ``split`` is no node of the graph, or the scenario or the
            graph differs from the chassis' side.
        ParameterError: The vehicle differs from the chassis' side.
        LaunchError: No chassis of the run announced itself in time."""
    inside = [] if controller_processes or scenario is None else scenario.controllers
    with removed_on_refusal(new_bag):
        here = select_nodes(nodes, split, recorded=recorded,
                            hosted_controllers=[c.name for c in inside])  # fmt: skip
        described = describe(
            split.run_id, scenario, vehicle, graph_names(nodes, recorded=recorded)
        )
        if split.chassis:
            return [*here, announcer(described, log_dir)]
        check_against_chassis(env, described)
    return here


@contextlib.contextmanager
def removed_on_refusal(new_bag: Path | None) -> Iterator[None]:
    """Around :func:`split_graph`: a refused split (a bad ``--nodes`` name, a run that differs
    from the chassis' side, no chassis) leaves no bag directory this run made (``new_bag``)."""
    try:
        yield
    except Exception:
        if new_bag is not None:
            shutil.rmtree(new_bag, ignore_errors=True)
        raise
