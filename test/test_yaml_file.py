"""The YAML reader's bounds: aliases, nesting and size refused early, clearly, in bounded work."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from vehicle_sim.cli.main import main
from vehicle_sim.errors import ScenarioError
from vehicle_sim.yaml_file import MAX_ALIAS_NODES, MAX_YAML_BYTES, MAX_YAML_DEPTH, read_yaml


def alias_bomb(levels: int = 9) -> str:
    """The issue's file: anchors under parameters, nine aliases of nine aliases ... (9^9
    elements) as initial; 1 kB of text."""
    lines = ['a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]']
    for i in range(1, levels):
        lines.append(f'a{i}: &a{i} [{", ".join([f"*a{i - 1}"] * 9)}]')
    return '\n'.join([
        'duration: 1.0', 'parameters:', '  bomb:', *(f'    {line}' for line in lines),
        f'initial: *a{levels - 1}', '',
    ])  # fmt: skip


def read(tmp_path: Path, text: str) -> object:
    path = tmp_path / 'file.yaml'
    path.write_text(text)
    return read_yaml(path, ScenarioError, 'scenario')


def test_alias_bomb_is_refused_at_the_alias(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        read(tmp_path, alias_bomb())
    message = str(info.value)
    assert f'aliases expand to more than {MAX_ALIAS_NODES} nodes' in message
    assert 'line 8' in message  # a5: the first alias past the bound (9^5 > 10,000 nodes)


def test_aliases_within_the_bound_are_read(tmp_path: Path) -> None:
    # Four levels: a3 is 9^4 = 6561 scalars; the aliases add 90 + 819 + 7380 = 8289 nodes.
    text = alias_bomb(levels=4).split('initial:')[0]
    data = read(tmp_path, text)
    assert isinstance(data, dict)
    assert len(data['parameters']['bomb']['a3'][8][8][8]) == 9


def test_alias_bomb_through_the_cli_is_an_error_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = tmp_path / 'bomb.yaml'
    path.write_text(alias_bomb())
    assert main(['simulate', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'error: {path}: cannot read scenario: aliases expand')
    assert len(err) < 300 and 'Traceback' not in err


def test_recursive_alias_is_refused(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError, match='an alias inside its own anchor at line 1'):
        read(tmp_path, 'a: &a [1, *a]\n')


@pytest.mark.parametrize('depth', [MAX_YAML_DEPTH + 1, 600, 5000])
def test_deep_nesting_is_refused_before_recursing(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], depth: int
) -> None:
    path = tmp_path / 'deep.yaml'
    path.write_text(f'description: {"[" * depth}{"]" * depth}\n')
    assert main(['simulate', str(path)]) == 2
    err = capsys.readouterr().err
    assert f'nested deeper than {MAX_YAML_DEPTH} levels' in err
    assert err.startswith(f'error: {path}: cannot read scenario') and 'Traceback' not in err


def test_nesting_up_to_the_bound_is_read(tmp_path: Path) -> None:
    depth = MAX_YAML_DEPTH - 1  # the top mapping is a level too
    data = read(tmp_path, f'a: {"[" * depth}{"]" * depth}\n')
    assert isinstance(data, dict)


def test_aliases_cannot_nest_past_the_bound(tmp_path: Path) -> None:
    # Each level one alias deeper than the one before: shallow text, deep document.
    lines = ['l0: &l0 [1]'] + [f'l{i}: &l{i} [*l{i - 1}]' for i in range(1, MAX_YAML_DEPTH + 2)]
    with pytest.raises(ScenarioError, match=f'nested deeper than {MAX_YAML_DEPTH} levels'):
        read(tmp_path, '\n'.join(lines) + '\n')


def test_file_larger_than_the_bound_is_refused_unparsed(tmp_path: Path) -> None:
    text = 'description: ' + 'x' * MAX_YAML_BYTES + '\n'
    with pytest.raises(ScenarioError, match=f'larger than {MAX_YAML_BYTES} bytes'):
        read(tmp_path, text)


def test_integer_too_long_for_python_is_an_error_at_its_line(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as info:
        read(tmp_path, 'name: x\nduration: ' + '1' * 5000 + '\n')
    message = str(info.value)
    assert 'digits at line 2' in message and len(message) < 300


SHIPPED_YAML = sorted(
    [
        *(Path(__file__).parents[1] / 'scenario_player' / 'scenarios').glob('*.yaml'),
        *(Path(__file__).parents[1] / 'vehicle_sim' / 'presets').glob('*.yaml'),
    ]
)


@pytest.mark.parametrize('path', SHIPPED_YAML, ids=lambda p: p.name)
def test_every_shipped_file_reads_as_pyyamls_own_safe_loader_reads_it(path: Path) -> None:
    """The loader (libyaml's events under PyYAML's composer, where libyaml is built in) gives
    the documents PyYAML's pure-Python SafeLoader gives."""
    assert read_yaml(path, ScenarioError, 'file') == yaml.load(
        path.read_text(), Loader=yaml.SafeLoader
    )


def test_the_shipped_files_are_many() -> None:
    assert len(SHIPPED_YAML) > 40
