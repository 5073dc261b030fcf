"""The figure of ``vehicle-sim fit-tyre``: measured Fx/Fz, the fitted and the document's Magic
Formula curve over longitudinal slip."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from vehicle_sim.analysis import render
from vehicle_sim.analysis.plots import save
from vehicle_sim.physics.fitting import DOCUMENT_FIT, FitResult, SlipData
from vehicle_sim.physics.magic_formula import normalised_fx


def fit_figure(data: SlipData, fit: FitResult) -> Figure:
    """Data (dots), ``fit`` and the document fit (dashed) over slip 0 .. max(1, data) [-]."""
    s = np.linspace(0.0, max(1.0, float(np.max(data.slip))), 400)
    fig = render.new_figure(7.0, 4.5, 120)  # laid out by render.arrange when saved
    ax = fig.add_subplot()
    ax.plot(data.slip, data.fx_fz, 'ko', label='measured')
    ax.plot(
        s,
        normalised_fx(s, fit.d, fit.c, fit.e),
        label=f'fit D={fit.d:.3f} C={fit.c:.3f} E={fit.e:.3f} (RMS {fit.rms:.4f})',
    )
    ax.plot(
        s,
        normalised_fx(s, DOCUMENT_FIT.d, DOCUMENT_FIT.c, DOCUMENT_FIT.e),
        '--',
        label='document fit D=0.95 C=1.5 E=-4.0',
    )
    ax.set_xlabel('longitudinal slip s [-]')
    ax.set_ylabel('Fx/Fz [-]')
    ax.grid(visible=True)
    ax.legend()
    return fig


def plot_fit(path: Path, data: SlipData, fit: FitResult) -> Path:
    """Write :func:`fit_figure` as PNG to ``path``; OutputError if it cannot.

    Args:
        path: PNG file to write.
        data: The measured slip points (slip [-], Fx/Fz [-]).
        fit: The fitted Magic Formula coefficients.

    Returns:
        ``path``.

    Raises:
        OutputError: The figure cannot be written."""
    return save(fit_figure(data, fit), path)
