"""``vehicle-sim fit-tyre``: fit document 002's Magic Formula (D, C, E) to measured Fx/Fz data."""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from vehicle_sim.errors import ParameterError
from vehicle_sim.physics.fitting import (
    DOCUMENT_FIT,
    FitResult,
    SlipData,
    fit_magic_formula,
    load_measured,
    read_slip_csv,
    rms_error,
)
from vehicle_sim.physics.magic_formula import normalised_fx


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the fit-tyre options to ``parser``."""
    parser.add_argument(
        '--csv',
        type=Path,
        default=None,
        help='CSV with header "slip,fx_fz" (slip as a fraction); default: the shipped '
        'measured table of document 002',
    )
    parser.add_argument(
        '--plot', type=Path, default=None, help='write a PNG of data, fit and document fit'
    )


def _plot(path: Path, data: SlipData, fit: FitResult) -> None:
    import matplotlib

    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    s = np.linspace(0.0, max(1.0, float(np.max(data.slip))), 400)
    fig, ax = plt.subplots(figsize=(7, 4.5))
    try:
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
        ax.grid(True)
        ax.legend()
        fig.tight_layout()
        fig.savefig(path, dpi=120)
    except OSError as err:
        raise ParameterError(f'{path}: cannot write plot ({err})') from err
    finally:
        plt.close(fig)


def main(args: argparse.Namespace) -> int:
    """Fit, print D, C, E and RMS next to the document fit's RMS; returns the exit code."""
    data = load_measured() if args.csv is None else read_slip_csv(args.csv)
    source = 'document 002 measured table' if args.csv is None else str(args.csv)
    fit = fit_magic_formula(data.slip, data.fx_fz)
    doc_rms = rms_error(DOCUMENT_FIT, data.slip, data.fx_fz)
    print(f'data: {source} ({data.slip.size} points)')
    print(
        f'fitted:   D={fit.d:.4f} C={fit.c:.4f} E={fit.e:.4f} (B={fit.b:.4f})  RMS={fit.rms:.5f}'
    )
    print(
        f'document: D={DOCUMENT_FIT.d:.4f} C={DOCUMENT_FIT.c:.4f} E={DOCUMENT_FIT.e:.4f}'
        f'            RMS={doc_rms:.5f}'
    )
    if not fit.success:
        print(f'warning: least_squares did not converge: {fit.message}')
    if args.plot is not None:
        _plot(args.plot, data, fit)
        print(f'plot: {args.plot}')
    return 0


if __name__ == '__main__':
    _parser = argparse.ArgumentParser(prog='vehicle-sim fit-tyre', description=__doc__)
    add_arguments(_parser)
    raise SystemExit(main(_parser.parse_args()))
