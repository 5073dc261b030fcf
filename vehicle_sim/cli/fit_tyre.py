"""``vehicle-sim fit-tyre``: fit document 002's Magic Formula (D, C, E) to measured Fx/Fz data."""

from __future__ import annotations

import argparse
from pathlib import Path

from vehicle_sim.cli.checks import output_path, writable_file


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
        '--plot', type=output_path, default=None, help='write a PNG of data, fit and document fit'
    )


def main(args: argparse.Namespace) -> int:
    """Fit, print D, C, E and RMS next to the document fit's RMS; returns the exit code."""
    if args.plot is not None:  # before the fit; a folder was written as <folder>.png
        writable_file(args.plot, '--plot')
    from vehicle_sim.physics.fitting import (
        DOCUMENT_FIT,
        fit_magic_formula,
        load_measured,
        read_slip_csv,
        rms_error,
    )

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
        from vehicle_sim.analysis.fit_plot import plot_fit

        print(f'plot: {plot_fit(args.plot, data, fit)}')
    return 0
