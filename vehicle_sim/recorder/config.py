"""The recorder's parameters: defaults, descriptions and validation (no ROS)."""

from __future__ import annotations

import re
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

from vehicle_sim import run_info
from vehicle_sim.bag.mcap_writer import COMPRESSIONS
from vehicle_sim.bag.output import MIN_SPLIT_BYTES, output_path_problem
from vehicle_sim.bag.writer import BagWriter
from vehicle_sim.errors import ParameterError, VehicleSimError
from vehicle_sim.graph import fields, limits, messages
from vehicle_sim.graph import topics as graph
from vehicle_sim.run_info import RunInfo


@dataclass(frozen=True)
class RecorderConfig:
    """Validated recorder parameters; sizes in bytes, durations in seconds of sim time."""

    output: str
    topics: tuple[graph.TopicSpec, ...]
    compression: str = 'zstd'
    max_bag_size: int = 0
    max_bag_duration_s: float = 0.0
    overwrite: bool = False
    expect_per_step_topics: bool = False
    commands_from_chassis: bool = False
    run_id: str = ''
    run: RunInfo | None = None  # scenario and vehicle, stored in the bag


def _defaults() -> dict[str, Any]:
    return {
        'output': '',
        'topics': [t.name for t in fields.graph_topics()],
        'topic_regex': '',
        'exclude_regex': '',
        'compression': 'zstd',
        'max_bag_size': 0,
        'max_bag_duration': 0.0,
        'overwrite': False,
        'expect_per_step_topics': False,
        'commands_from_chassis': False,
        'run_id': '',
        'scenario': '',
        'vehicle': '',
    }


_DESCRIPTIONS = {
    'output': 'bag directory to create (required)',
    'topics': 'topic names to record (default: every graph topic)',
    'topic_regex': 'keep only topics matching this regex (re.search); empty: keep all',
    'exclude_regex': 'drop topics matching this regex (re.search); empty: drop none',
    'compression': 'MCAP chunk compression: zstd | lz4 | none',
    'max_bag_size': f'split to a new .mcap file at this size [bytes], >= {MIN_SPLIT_BYTES}; '
    '0: never',
    'max_bag_duration': 'split to a new .mcap file after this much sim time [s]; 0: never',
    'overwrite': 'replace an existing bag directory instead of refusing',
    'expect_per_step_topics': 'report no progress before every recorded per-step topic of the '
    'graph (topics.PER_STEP_TOPICS) delivered its first message (set by the launcher)',
    'commands_from_chassis': "record the command topics from the chassis' echo of what it "
    'received (topics.received_command), not from readers of its own (set by the launcher)',
    'run_id': messages.RUN_ID_PARAM[1],
    'scenario': 'scenario (name or file) of the run, stored in the bag; empty: none',
    'vehicle': 'vehicle preset or params file the nodes loaded, stored in the bag; empty: none',
}


def _regex(name: str, pattern: str) -> re.Pattern[str] | None:
    try:
        return limits.topic_filter(pattern)
    except ValueError as err:
        raise ParameterError(f'parameter {name}: {err}') from err


def declarations() -> dict[str, tuple[Any, str]]:
    """The recorder's node parameters: name -> (default, description)."""
    return {name: (default, _DESCRIPTIONS[name]) for name, default in _defaults().items()}


def parse_config(values: Mapping[str, Any]) -> RecorderConfig:
    """Validate raw parameter values (all in one place); raises ParameterError."""
    merged = {**_defaults(), **values}
    output = merged['output']
    if not isinstance(output, str) or not output:
        raise ParameterError('parameter output: required (the bag directory to create)')
    problem = output_path_problem(output)
    if problem:
        raise ParameterError(f'parameter output = {output!r}: {problem}')
    selected = _selected_topics(merged)
    compression = merged['compression']
    if compression not in COMPRESSIONS:
        raise ParameterError(
            f'parameter compression: {compression!r} not allowed; use one of '
            f'{", ".join(COMPRESSIONS)}'
        )
    size, duration = _split_limits(merged)
    overwrite = _flag(merged, 'overwrite')
    expect = _flag(merged, 'expect_per_step_topics')
    via_chassis = _flag(merged, 'commands_from_chassis')
    run = _run(merged)
    return RecorderConfig(
        run=run,
        run_id=merged['run_id'],
        output=output,
        topics=selected,
        compression=compression,
        max_bag_size=size,
        max_bag_duration_s=float(duration),
        overwrite=overwrite,
        expect_per_step_topics=expect,
        commands_from_chassis=via_chassis,
    )


def _selected_topics(merged: Mapping[str, Any]) -> tuple[graph.TopicSpec, ...]:
    """The graph topics ``topics`` names that pass ``topic_regex`` and ``exclude_regex``."""
    known = {t.name: t for t in fields.graph_topics()}
    names = list(merged['topics'])
    unknown = [n for n in names if n not in known]
    if unknown:
        raise ParameterError(
            f'parameter topics: unknown topic(s) {unknown}; allowed: {sorted(known)}'
        )
    selected = select_topics(names, merged['topic_regex'], merged['exclude_regex'])
    if not selected:
        raise ParameterError(
            f'parameters topics={names}, topic_regex={merged["topic_regex"]!r}, '
            f'exclude_regex={merged["exclude_regex"]!r} select no topic'
        )
    return tuple(known[n] for n in selected)


def select_topics(names: list[str], topic_regex: str, exclude_regex: str) -> list[str]:
    """The topics of ``names`` (in order, once each) that match ``topic_regex`` (re.search;
    empty: all) and not ``exclude_regex`` (empty: none); ParameterError for a bad pattern.

    Args:
        names: Topic names.
        topic_regex: Keep the names it finds.
        exclude_regex: Drop the names it finds.

    Returns:
        The names selected."""
    include = _regex('topic_regex', topic_regex)
    exclude = _regex('exclude_regex', exclude_regex)
    return [
        n
        for n in dict.fromkeys(names)
        if (include is None or include.search(n)) and (exclude is None or not exclude.search(n))
    ]


def _split_limits(merged: Mapping[str, Any]) -> tuple[int, float]:
    """``max_bag_size`` [bytes] and ``max_bag_duration`` [s of sim time], checked."""
    size = merged['max_bag_size']
    ok = isinstance(size, int) and not isinstance(size, bool)
    if not ok or not (size == 0 or size >= MIN_SPLIT_BYTES):
        raise ParameterError(
            f'parameter max_bag_size: {size!r}, must be 0 (no split) or an integer >= '
            f'{MIN_SPLIT_BYTES} [bytes]'
        )
    duration = merged['max_bag_duration']
    if not limits.MAX_BAG_DURATION.allows(duration):
        raise ParameterError(
            f'parameter max_bag_duration: {duration!r}, must be {limits.MAX_BAG_DURATION.allowed}'
        )
    return size, duration


def _flag(merged: Mapping[str, Any], name: str) -> bool:
    value = merged[name]
    if not isinstance(value, bool):
        raise ParameterError(f'parameter {name}: {value!r}, must be true or false')
    return value


def _run(merged: Mapping[str, Any]) -> RunInfo | None:
    """The run's scenario and vehicle (None: neither given); checks ``run_id`` too."""
    run_id = merged['run_id']
    problem = messages.run_id_problem(run_id)
    if problem:
        raise ParameterError(f'parameter run_id: {run_id!r}, must be {problem}')
    for name in ('scenario', 'vehicle'):
        if not isinstance(merged[name], str):
            raise ParameterError(f'parameter {name}: {merged[name]!r}, must be a string')
    try:
        return RunInfo.load(merged['scenario'], merged['vehicle'])
    except VehicleSimError as err:
        raise ParameterError(
            f'parameters scenario={merged["scenario"]!r}, vehicle={merged["vehicle"]!r}: {err}'
        ) from err


def log_start(logger: Any, config: RecorderConfig, what: str) -> None:
    """Log what the recorder records and what its bag lacks.

    Args:
        logger: The recorder's logger.
        config: Its configuration.
        what: What it records (its topics and bag), in words."""
    run = config.run
    logger.info(f'recording {what} ({config.compression})')
    if run is None or not run.vehicle:
        logger.warning(
            'no vehicle parameter: the bag records no vehicle (analyse and compare then '
            'take it from --wheelbase and --mu)'
        )
    if run is None or not run.scenario:
        logger.info('no scenario parameter: the bag records no scenario')


def open_bag(config: RecorderConfig) -> BagWriter:
    """The bag of ``config``, holding its run (scenario and vehicle) if given."""
    run = config.run
    return BagWriter(
        config.output,
        compression=config.compression,
        max_bag_size=config.max_bag_size,
        max_bag_duration_ns=int(config.max_bag_duration_s * 1e9),
        overwrite=config.overwrite,
        custom_data=run.strings() if run else None,
        records={run_info.RECORD: run.strings()} if run else None,
    )
