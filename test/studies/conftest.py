"""The studies' tests share each scenario's run."""

from __future__ import annotations

import functools

import pytest

from vehicle_sim.runner import simulate
from vehicle_sim.studies import results


@pytest.fixture(scope='module')
def run() -> results.Simulate:
    """``simulate`` with each scenario run once per module."""
    return functools.cache(simulate)
