"""Scenario loading's bounds and costs: events, memory, huge numbers, nested parameters, exact
command sums, and messages that show a value's start, never a structure whole."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
import yaml

from vehicle_sim.cli.main import main
from vehicle_sim.errors import ScenarioError
from vehicle_sim.events import Event
from vehicle_sim.physics.step import BYTES_PER_STEP, COLUMNS
from vehicle_sim.scenario import MAX_EVENTS, MAX_RUN_BYTES, load_scenario, parse_scenario

HUGE = 10**400  # a 401-digit integer: YAML reads it, float() overflows


def base(**fields: Any) -> dict[str, Any]:
    return {'name': 'bounds', 'duration': 2.0, 'dt': 1e-3, 'initial': {'u': 20.0}, **fields}


def step(channel: str, time: float, value: float) -> dict[str, Any]:
    return {'channel': channel, 'type': 'step', 'time': time, 'value': value}


def simulate(tmp_path: Path, capsys: pytest.CaptureFixture[str], data: Any) -> str:
    """The error line of ``simulate`` of ``data`` as a scenario file (exit 2, no traceback)."""
    path = tmp_path / 'bounds.yaml'
    path.write_text(yaml.safe_dump(data))
    assert main(['simulate', str(path)]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f'error: {path}') and 'Traceback' not in err
    return err


# -- linear loading: each event evaluated over its own changing steps, not steps x events ----


def test_load_work_is_linear_in_the_events(monkeypatch: pytest.MonkeyPatch) -> None:
    events = 2000
    raw = [{'channel': 'steering_angle', 'type': 'sine', 'start': 0.0, 'end': 3.0,
            'amplitude': 0.01, 'frequency': 0.5}]  # fmt: skip
    raw += [step('drive_torque', 2.0 * i / events, (-1.0) ** i) for i in range(events)]
    s = parse_scenario(base(events=raw, duration=3.0), 'bounds.yaml')
    calls = 0
    at = Event.at

    def counted(self: Event, k: int, dt: float) -> float:
        nonlocal calls
        calls += 1
        return at(self, k, dt)

    monkeypatch.setattr(Event, 'at', counted)
    commands = s.command_list()
    # The sine on each of its 3001 steps, each step event once: today's sum would evaluate
    # every started event at every changing step (about 3001 x 2000 / 2).
    assert calls <= (s.steps + 1) + 2 * events
    monkeypatch.setattr(Event, 'at', at)
    assert commands == [s.commands(k) for k in range(s.steps + 1)]


def test_command_sums_are_exact_whatever_the_events_order() -> None:
    terms = [0.5, 1e-17, -0.5]  # in float arithmetic (0.5 + 1e-17) - 0.5 is 0, 1e-17 exact
    for order in ([0, 1, 2], [0, 2, 1], [1, 2, 0]):
        raw = [step('steering_angle', 1.0, terms[i]) for i in order]
        s = parse_scenario(base(events=raw), 'bounds.yaml')
        assert s.command_list()[-1].steering_angle == 1e-17
        assert s.commands(s.steps).steering_angle == 1e-17


def test_more_events_than_the_bound_are_refused() -> None:
    raw = [step('drive_torque', 1.0, 1.0)] * (MAX_EVENTS + 1)
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base(events=raw), 'bounds.yaml')
    assert str(info.value) == (
        f'bounds.yaml.events: {MAX_EVENTS + 1} events; at most {MAX_EVENTS} are allowed'
    )


# -- memory: the rows a run needs are checked before it starts -------------------------------


def test_a_run_needing_80_gb_is_refused_with_the_number(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    err = simulate(tmp_path, capsys, base(duration=3600.0, dt=1e-5))
    assert BYTES_PER_STEP == 8 * len(COLUMNS)
    rows = 360_000_001
    assert f'is {rows} steps, which need {rows * BYTES_PER_STEP / 1e9:.1f} GB' in err
    assert f'({BYTES_PER_STEP} bytes per step)' in err
    assert f'at most {MAX_RUN_BYTES / 1e9:.1f} GB' in err


def test_the_longest_run_at_the_default_step_fits() -> None:
    parse_scenario(base(duration=3600.0), 'bounds.yaml')  # 0.81 GB


# -- numbers too large for a float ------------------------------------------------------------

POLYLINE = {'type': 'path_follower', 'path': {'type': 'polyline', 'points': [[0, 0], [HUGE, 0]]}}
HUGE_FIELDS = {
    'duration': (base(duration=HUGE), ['.duration = 10000000', '...', '(0.0, 3600.0]']),
    'event value': (
        base(events=[step('drive_torque', 1.0, HUGE)]),
        ['.events[0].value = 10000000', '...', 'must be a number in [-inf, inf]'],
    ),
    'initial speed': (base(initial={'u': -HUGE}), ['.initial.u = -10000000', '150.0]']),
    'control period': (base(control_period=HUGE), ['.control_period = 10000000', '[1, 1000]']),
    'polyline point': (
        base(controllers=[POLYLINE]),
        ['.controllers[0].path.points = [[0, 0], [10000000', 'finite numbers'],
    ),
    'vehicle parameter': (
        base(parameters={'chassis.mass': HUGE}),
        ['chassis.mass = 10000000', '...', 'finite number, within +-1.79769e+308'],
    ),
}


@pytest.mark.parametrize('case', HUGE_FIELDS)
def test_a_400_digit_number_names_the_field_and_range(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    data, words = HUGE_FIELDS[case]
    err = simulate(tmp_path, capsys, data)
    assert len(err) < 400, err
    for word in words:
        assert word in err, f'{word!r} missing from {err!r}'


def test_a_structure_is_never_shown_whole() -> None:
    shared: Any = [1] * 9
    for _ in range(5):
        shared = [shared] * 9  # 9^6 = 531441 elements, as YAML aliases make them
    with pytest.raises(ScenarioError) as info:
        parse_scenario(base(initial=shared), 'bounds.yaml')
    message = str(info.value)
    assert message.startswith('bounds.yaml.initial = [[[[') and len(message) < 200


# -- nested parameters: accepted as the presets write them ----------------------------------


def test_nested_parameters_are_the_dotted_ones(tmp_path: Path) -> None:
    path = tmp_path / 'nested.yaml'
    nested = {'chassis': {'mass': 1500.0}, 'rear_tyre': {'brush': {'mu': 0.9}}}
    path.write_text(yaml.safe_dump(base(parameters=nested)))
    s = load_scenario(path)
    assert s.parameters == {'chassis.mass': 1500.0, 'rear_tyre.brush.mu': 0.9}
    vehicle = s.load_vehicle()
    assert (vehicle.chassis.mass, vehicle.rear_tyre.brush.mu) == (1500.0, 0.9)


NESTED_ERRORS = {
    'unknown nested key': (
        {'chassis': {'weight': 1500.0}},
        ".parameters: unknown vehicle parameter 'chassis.weight'; allowed: ",
    ),
    'nested and dotted': (
        {'chassis': {'mass': 1500.0}, 'chassis.mass': 1600.0},
        '.parameters: parameter chassis.mass given twice (1500.0 and 1600.0)',
    ),
}


@pytest.mark.parametrize('case', NESTED_ERRORS)
def test_nested_parameter_errors_name_the_scenario_file(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], case: str
) -> None:
    parameters, words = NESTED_ERRORS[case]
    err = simulate(tmp_path, capsys, base(parameters=parameters))
    assert err.startswith(f'error: {tmp_path / "bounds.yaml"}{words}'), err
    assert 'presets' not in err


def test_the_running_guide_states_the_bounds() -> None:
    from vehicle_sim.yaml_file import MAX_ALIAS_NODES, MAX_YAML_BYTES, MAX_YAML_DEPTH

    page = (Path(__file__).parents[1] / 'docs' / 'guide' / 'running.md').read_text()
    rows = {
        'MAX_YAML_BYTES': f'{MAX_YAML_BYTES // 1024**2} MiB',
        'MAX_YAML_DEPTH': f'{MAX_YAML_DEPTH} levels',
        'MAX_ALIAS_NODES': f'{MAX_ALIAS_NODES:,} nodes',
        'MAX_EVENTS': f'{MAX_EVENTS:,}',
        'MAX_RUN_BYTES': f'{MAX_RUN_BYTES // 1024**3} GiB',
    }
    for name, value in rows.items():
        row = next(line for line in page.splitlines() if f'(`{name}`)' in line)
        assert f'| {value}' in row, row
    assert f'{BYTES_PER_STEP} bytes per step' in page
