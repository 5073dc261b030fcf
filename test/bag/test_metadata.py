"""metadata.yaml and the texts it carries are read within the YAML bounds of every file."""

from __future__ import annotations

from pathlib import Path

import pytest

from vehicle_sim.bag import metadata
from vehicle_sim.errors import BagError
from vehicle_sim.yaml_file import MAX_ALIAS_NODES, MAX_YAML_DEPTH

DEEP = 'x: ' + '[' * 600 + ']' * 600 + '\n'  # 1.2 kB: RecursionError in PyYAML unbounded
BOMB = 'a: &a [1,1,1,1,1,1,1,1,1]\n' + ''.join(
    f'{c}: &{c} [{",".join(["*" + p] * 9)}]\n' for p, c in zip('abcdefgh', 'bcdefghi', strict=True)
)  # 9^9 elements in 1 kB


@pytest.mark.parametrize(
    ('text', 'why'),
    [
        (DEEP, f'nested deeper than {MAX_YAML_DEPTH} levels'),
        (BOMB, f'aliases expand to more than {MAX_ALIAS_NODES} nodes'),
        ('a: 1\na: 2\n', "duplicate key 'a'"),
    ],
)
def test_a_hostile_metadata_file_is_a_bag_error(tmp_path: Path, text: str, why: str) -> None:
    (tmp_path / metadata.METADATA_FILE).write_text(text)
    with pytest.raises(BagError) as info:
        metadata.read(tmp_path)
    assert str(info.value).startswith(f'{tmp_path / metadata.METADATA_FILE}: cannot read')
    assert why in str(info.value)


@pytest.mark.parametrize('text', [DEEP, BOMB])
def test_hostile_texts_inside_metadata_are_bag_errors(text: str) -> None:
    with pytest.raises(BagError, match='malformed'):
        metadata.parse_lost(text)
    with pytest.raises(BagError, match='not YAML'):
        metadata.parse_qos_yaml(text)


def _sample(message_count: int) -> metadata.BagInfo:
    topic = metadata.TopicRecord('/a', 'std_msgs/msg/Float64', [], 'RIHS01_x', message_count)
    return metadata.BagInfo(topics=[topic], files=[metadata.FileRecord('b_0.mcap')])


def test_the_same_text_is_parsed_once_and_each_read_gets_its_own_copy(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    monkeypatch.setattr(metadata, '_LAST', {})  # no text read by an earlier test
    parsed: list[str] = []
    parse = metadata.parse_yaml
    monkeypatch.setattr(metadata, 'parse_yaml', lambda *a: parsed.append(a[0]) or parse(*a))
    metadata.write(tmp_path, _sample(3))
    first = metadata.read(tmp_path)
    first.topics[0].message_count = 99  # a caller's change reaches no later read
    first.files.clear()
    again = metadata.read(tmp_path)
    assert len(parsed) == 1
    assert again == _sample(3)
    metadata.write(tmp_path, _sample(4))  # a new text is parsed anew
    assert metadata.read(tmp_path) == _sample(4)
    assert len(parsed) == 2
