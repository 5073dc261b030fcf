"""Parameter range checks shared by the physics modules (tyre models, the linear bicycle)."""

from __future__ import annotations

import math
import numbers

from ..errors import ParameterError


def check_range(
    owner: str, name: str, value: float, low: float, high: float, *, low_open: bool = False
) -> None:
    """Raise ParameterError naming ``owner.name``, its value and the allowed range.

    Args:
        owner: The parameter block, named in the message.
        name: The field.
        value: Its value.
        low: Lowest value allowed.
        high: Highest value allowed.
        low_open: Whether ``low`` itself is excluded.

    Raises:
        ParameterError: ``value`` is not a finite number in range."""
    bracket = '(' if low_open else '['
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        raise ParameterError(
            f'{owner}.{name} = {value!r} is not a number; allowed {bracket}{low}, {high}]'
        )
    ok = math.isfinite(value) and (value > low if low_open else value >= low) and value <= high
    if not ok:
        raise ParameterError(
            f'{owner}.{name} = {value!r} is out of range; allowed {bracket}{low}, {high}]'
        )
