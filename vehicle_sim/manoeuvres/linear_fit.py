"""The least-squares line ISO 4138 and the sine with dwell fit over a lateral-acceleration range,
and the standards' g those ranges are stated in (SI units, numpy arrays).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from vehicle_sim.errors import AnalysisError

FloatArray = NDArray[np.float64]
G = 9.81  # [m/s^2] the standards' g


@dataclass(frozen=True)
class LinearFit:
    """y = intercept + slope x fitted by least squares over ``n`` samples."""

    slope: float
    intercept: float
    n: int


def fit_line(x: FloatArray, y: FloatArray, keep: NDArray[np.bool_], what: str) -> LinearFit:
    """The least-squares line y = intercept + slope x through the samples ``keep`` selects.

    Args:
        x: Abscissa samples, e.g. |ay| [m/s^2].
        y: Ordinate samples, e.g. the steer [rad].
        keep: Which samples the fit takes.
        what: The caller, named in the error.

    Returns:
        The slope, intercept and number of samples fitted.

    Raises:
        AnalysisError: Fewer than two distinct ``x`` among the kept samples.
    """
    if np.count_nonzero(keep) < 2 or np.ptp(x[keep]) <= 0.0:
        raise AnalysisError(f'{what}: fewer than two distinct samples in the fit range')
    slope, intercept = np.polyfit(x[keep], y[keep], 1)
    return LinearFit(float(slope), float(intercept), int(np.count_nonzero(keep)))
