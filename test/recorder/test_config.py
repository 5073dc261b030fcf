"""Recorder parameters: defaults, validation errors naming field and value."""

from __future__ import annotations

import math

import pytest

from vehicle_sim.bag.output import MIN_SPLIT_BYTES
from vehicle_sim.errors import ParameterError
from vehicle_sim.graph import fields, topics
from vehicle_sim.recorder.config import parse_config


def test_config_defaults_take_every_graph_topic() -> None:
    config = parse_config({'output': 'x'})
    assert [t.name for t in config.topics] == [t.name for t in fields.graph_topics()]
    assert config.compression == 'zstd' and not config.overwrite


@pytest.mark.parametrize(
    ('values', 'match'),
    [
        ({}, 'output: required'),
        ({'output': 'a\nb'}, r"output = 'a\\nb': control character '\\n' at position 1"),
        ({'output': 'x', 'compression': 'gzip'}, 'compression'),
        ({'output': 'x', 'topics': ['/nope']}, 'unknown topic'),
        (
            {'output': 'x', 'topic_regex': '('},
            r"topic_regex: '\(': not a valid regular expression",
        ),
        ({'output': 'x', 'exclude_regex': '.'}, 'select no topic'),
        ({'output': 'x', 'max_bag_size': -1}, 'max_bag_size'),
        (
            {'output': 'x', 'max_bag_size': 1},
            r'max_bag_size: 1, must be 0 \(no split\) or .* >= 1048576',
        ),
        ({'output': 'x', 'max_bag_size': 1048575}, 'max_bag_size: 1048575'),
        ({'output': 'x', 'max_bag_duration': -1.0}, 'max_bag_duration'),
        ({'output': 'x', 'max_bag_duration': math.nan}, 'max_bag_duration: nan, must be a finite'),
        ({'output': 'x', 'max_bag_duration': math.inf}, 'max_bag_duration: inf, must be a finite'),
        ({'output': 'x', 'scenario': 'nope'}, "scenario='nope', .*scenario 'nope' not found"),
        ({'output': 'x', 'vehicle': 'nope'}, "vehicle='nope': vehicle preset 'nope' not found"),
    ],
)
def test_config_errors(values: dict, match: str) -> None:
    with pytest.raises(ParameterError, match=match):
        parse_config(values)


def test_config_takes_the_smallest_split_and_an_integer_duration() -> None:
    config = parse_config({'output': 'x', 'max_bag_size': MIN_SPLIT_BYTES, 'max_bag_duration': 5})
    assert config.max_bag_size == MIN_SPLIT_BYTES
    assert config.max_bag_duration_s == 5.0


def test_config_regex_filters() -> None:
    config = parse_config({'output': 'x', 'topic_regex': r'_tyre/', 'exclude_regex': 'slip'})
    assert {t.name for t in config.topics} == {topics.tyre_force(w) for w in topics.WHEELS}
