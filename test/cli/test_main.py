"""The CLI's one error boundary (``vehicle_sim/cli/main.py``): every subcommand's failure is
exactly one ``error:`` line on stderr, no traceback, and the exit code of the documented table
(docs/interfaces.md)."""

from __future__ import annotations

import signal
import sys
from pathlib import Path

import docs_site
import pytest
from diverging import write_diverging

from vehicle_sim import errors
from vehicle_sim.analysis import bag_io
from vehicle_sim.analysis.timeseries import synthetic
from vehicle_sim.cli import main as cli_main
from vehicle_sim.cli.checks import UsageError
from vehicle_sim.cli.main import main
from vehicle_sim.launcher import LaunchError, sessions
from vehicle_sim.launcher.sessions import RunInterrupted

CLI_DIR = Path(cli_main.__file__).parent


@pytest.fixture(scope='module')
def inputs(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """A good bag, a scenario whose physics diverge, a malformed fit CSV, an existing folder."""
    root = tmp_path_factory.mktemp('inputs')
    bag_io.write_bag(synthetic(duration=1.0), root / 'bag')
    (root / 'bad_fit.csv').write_text('slip;fx_fz\n0;0\n')
    (root / 'folder').mkdir()
    return {
        'bag': root / 'bag',
        'diverging': write_diverging(root),
        'bad_fit': root / 'bad_fit.csv',
        'folder': root / 'folder',
        'missing': root / 'missing',
    }


# argv (with {name} for a path of ``inputs``), exit code, a word the error line holds
FAILURES = {
    'simulate: unknown scenario': (['simulate', 'no_such_scenario'], 2, 'no_such_scenario'),
    'simulate: unknown vehicle': (
        ['simulate', 'ex4_braking', '--vehicle', 'no_such_car'], 2, 'no_such_car',
    ),
    'simulate: --csv is a folder': (
        ['simulate', 'ex4_braking', '--csv', '{folder}'], 2, 'is a directory',
    ),
    'simulate: physics diverge': (['simulate', '{diverging}'], 1, 'diverged at step'),
    'run: unknown scenario': (['run', 'no_such_scenario'], 2, 'no_such_scenario'),
    'live: unknown vehicle': (['live', '--vehicle', 'no_such_car'], 2, 'no_such_car'),
    'live: existing bag': (['live', '--bag', '{bag}'], 2, 'bag directory exists'),
    'analyse: missing bag': (['analyse', '{missing}'], 2, 'missing'),
    'analyse: bad --mu': (['analyse', '{bag}', '--mu', '0'], 2, '--mu'),
    'analyse: --out is a file': (
        ['analyse', '{bag}', '--out', '{bad_fit}'], 1, 'cannot create output directory',
    ),
    'compare: missing bag': (['compare', '{bag}', '{missing}'], 2, 'missing'),
    'report: unknown group': (['report', '--only', 'nope'], 2, "--only 'nope'"),
    'bag info: missing bag': (['bag', 'info', '{missing}'], 2, 'missing'),
    'bag recover: missing bag': (['bag', 'recover', '{missing}'], 2, 'missing'),
    'fit-tyre: malformed CSV': (['fit-tyre', '--csv', '{bad_fit}'], 2, 'bad_fit.csv'),
    # checked before the fit, as every option naming a file to write (was 1, after the fit)
    'fit-tyre: --plot under a file': (
        ['fit-tyre', '--plot', '{bad_fit}/fit.png'], 2, 'a file is in the way',
    ),
}  # fmt: skip


@pytest.mark.parametrize('case', FAILURES)
def test_a_failure_is_one_error_line_and_the_documented_code(
    inputs: dict[str, Path], capsys: pytest.CaptureFixture[str], case: str
) -> None:
    template, code, word = FAILURES[case]
    argv = [arg.format(**inputs) for arg in template]
    assert main(argv) == code
    err = capsys.readouterr().err
    lines = [line for line in err.splitlines() if line.startswith('error:')]
    assert len(lines) == 1, err
    assert err.startswith('error: ') and 'Traceback' not in err, err
    assert word in lines[0]


def test_a_usage_error_exits_2_with_one_error_line(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit) as stop:
        main(['simulate'])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert [line for line in err.splitlines() if 'error:' in line] == [
        'vehicle-sim simulate: error: the following arguments are required: scenario'
    ]


@pytest.mark.parametrize(
    ('error', 'code'),
    [
        (UsageError('x'), 2),
        (errors.ParameterError('x'), 2),
        (errors.ScenarioError('x'), 2),
        (errors.BagError('x'), 2),
        (errors.AnalysisError('x'), 2),
        (errors.SimulationError('x'), 1),
        (errors.OutputError('x'), 1),
        (LaunchError('x'), 1),
        (errors.VehicleSimError('x'), 1),
    ],
)
def test_exit_code_table(error: errors.VehicleSimError, code: int) -> None:
    assert cli_main.exit_code(error) == code


def test_the_documented_exit_codes_are_the_codes_the_errors_give() -> None:
    """The interface reference's table (rendered from EXIT_CODES): each error type it lists
    under a code exits with that code, and every type of the table is listed once."""
    assert 'exit-codes' in docs_site.tables_on()
    kinds = {kind.__name__: kind for kind, _ in cli_main.EXIT_CODES}
    rows = docs_site.rendered('exit-codes')
    listed: list[str] = []
    for code, _, raised in rows[:-1]:
        for name in filter(None, raised.split(', ')):
            assert cli_main.exit_code(kinds[name]('x')) == int(code), name
            listed.append(name)
    assert sorted(listed) == sorted(kinds)
    assert rows[-1][0] == f'{128} + N' and cli_main.INTERRUPTED == 128


@pytest.mark.parametrize('sig', [signal.SIGINT, signal.SIGTERM, signal.SIGHUP])
def test_an_interrupted_run_prints_what_was_kept_and_exits_128_plus_the_signal(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], sig: signal.Signals
) -> None:
    message = f'ex4_braking: interrupted by {sig.name}; bag b kept'

    def interrupted(*args: object, **kwargs: object) -> None:
        raise RunInterrupted(sig, None, message)

    monkeypatch.setattr(sessions, 'run_scenario', interrupted)  # `run` imports it when it runs
    assert main(['run', 'ex4_braking', '--bag', 'b']) == 128 + sig
    assert capsys.readouterr().err == message + '\n'


@pytest.mark.parametrize(
    'module', sorted(p.name for p in CLI_DIR.glob('*.py') if p.name != 'main.py')
)
def test_no_subcommand_prints_its_own_error_line(module: str) -> None:
    """The boundary is main.py alone: no other CLI module writes ``error:`` or catches the
    package's errors."""
    source = (CLI_DIR / module).read_text()
    assert 'error:' not in source
    assert 'except VehicleSimError' not in source


class _Interrupting:
    """An import hook: Ctrl-C (KeyboardInterrupt) inside the import of ``name``."""

    def __init__(self, name: str) -> None:
        self.name = name

    def find_spec(self, name: str, *args: object) -> None:
        if name == self.name:
            raise KeyboardInterrupt


def test_ctrl_c_while_the_parser_imports_the_commands_exits_130(
    capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
) -> None:
    stuck = 'vehicle_sim_test_stuck_command'
    monkeypatch.setitem(cli_main.SUBCOMMANDS, 'stuck', (stuck, 'imports forever'))
    monkeypatch.setattr(sys, 'meta_path', [_Interrupting(stuck), *sys.meta_path])
    try:
        code = main(['scenarios'])
    except KeyboardInterrupt:  # not raised through pytest, which would stop the session
        pytest.fail('Ctrl-C escaped main(): the user gets a traceback')
    assert code == 128 + signal.SIGINT
    assert capsys.readouterr().err == 'interrupted\n'
