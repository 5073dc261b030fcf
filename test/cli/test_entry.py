"""The console script's guard (``vehicle_sim/cli/entry.py``): Ctrl-C while Python still imports
the CLI ends ``vehicle-sim`` with exit code 130 and one line, never a traceback. The installed
script itself runs, and a real SIGINT comes once the child says it is inside the import (where
it then waits for the signal: no sleep on either side)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest

# Runs the console script (argv[1]) with an import hook that, on the first import of
# $VSIM_TEST_BLOCK, says so on stdout and waits for a signal inside that import.
BLOCKED_IN_AN_IMPORT = """
import os, signal, sys
from importlib.abc import MetaPathFinder


class Block(MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == os.environ['VSIM_TEST_BLOCK']:
            sys.meta_path.remove(self)
            print('importing', name, flush=True)
            signal.pause()
        return None


sys.meta_path.insert(0, Block())
script = sys.argv[1]
sys.argv = [script]
exec(compile(open(script).read(), script, 'exec'))
"""


@pytest.mark.parametrize(
    'module',
    [
        'vehicle_sim.cli.main',  # the script's own import of the CLI
        'vehicle_sim.launcher.signals',  # one of cli/main.py's imports
        'vehicle_sim.cli.sweep',  # a command's module, imported as the parser is built
    ],
)
def test_ctrl_c_in_an_import_exits_130_without_a_traceback(module: str) -> None:
    script = Path(sysconfig.get_path('scripts')) / 'vehicle-sim'
    assert 'vehicle_sim.cli.entry' in script.read_text()  # what setup.py installs
    proc = subprocess.Popen(
        [sys.executable, '-c', BLOCKED_IN_AN_IMPORT, str(script)],
        env={**os.environ, 'VSIM_TEST_BLOCK': module},
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip
    try:
        assert proc.stdout is not None
        assert proc.stdout.readline() == f'importing {module}\n'
        proc.send_signal(signal.SIGINT)
        _, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert (proc.returncode, err) == (128 + signal.SIGINT, 'interrupted\n')
