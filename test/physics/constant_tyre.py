"""A tiny tyre model that a test registers: what a newcomer writes, one class and one line."""

from __future__ import annotations

import math
from collections.abc import Iterator
from dataclasses import dataclass

import pytest

from vehicle_sim.physics.tyre_models import TYRE_MODELS, TyreModelSpec, register
from vehicle_sim.physics.tyre_types import TyreForces

NAME = 'constant'


@dataclass(frozen=True)
class ConstantParams:
    """stiffness [N per unit slip, N/rad]: one constant slope for both slips; radius [m]."""

    stiffness: float = 50000.0
    radius: float = 0.3


class ConstantTyre:
    """fx = stiffness * kappa, fy = stiffness * alpha, unsaturated; no force off the ground."""

    def __init__(self, params: ConstantParams) -> None:
        self.params = params
        self.radius = params.radius

    def evaluate(self, vx: float, vsy: float, fz: float, omega: float) -> TyreForces:
        den = max(abs(vx), 0.1)
        kappa = (omega * self.radius - vx) / den
        alpha = math.atan2(-vsy, abs(vx))
        if not fz > 0.0:
            return TyreForces(0.0, 0.0, 0.0, kappa, alpha, 0.0)
        c = self.params.stiffness
        return TyreForces(c * kappa, c * alpha, 0.0, kappa, alpha, c * self.radius / den)


@pytest.fixture
def constant_model() -> Iterator[TyreModelSpec[ConstantParams]]:
    """The constant model registered for one test (and removed after it)."""
    spec = register(NAME, ConstantParams, ConstantTyre)  # the newcomer's one registration line
    try:
        yield spec
    finally:
        del TYRE_MODELS[NAME]
