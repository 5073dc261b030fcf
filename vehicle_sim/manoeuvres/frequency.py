"""Frequency response of a steer sweep: H1 estimate from cross and auto spectra, the linear 2-DOF
bicycle's analytic transfer functions, and the yaw-rate gain peak and phase lags as metrics.

Estimator (chosen for a sweep run from rest, as the handling study's chirp cases are): the whole
record is one segment with a rectangular window, zero-padded ``PAD`` times. The steer starts
and ends at zero and the car starts at rest, so the record is a complete transient: its DFT
obeys Y = H X up to the response left at the end, and no taper is needed. A taper (Hann) would
weight the input and the later (delayed) output at each frequency unequally; shorter segments
cut the response off from its input (Welch with 4-8 s Hann segments gave 8-20 % gain errors on
the linear model, the single rectangular record 0.6-1.5 %). The spectra are then averaged over
``BAND_HZ`` of neighbouring frequencies (band averaging, the frequency-domain counterpart of
segment averaging: about 3 independent bins of a 22 s record), which gives a coherence that
means something: 1 for a noise-free linear response, lower where the tyres saturate or where
the input has no power. Phase in degrees; a lag is a negative phase.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vehicle_sim.analysis.timeseries import TimeSeries
from vehicle_sim.errors import AnalysisError
from vehicle_sim.physics.linear_bicycle import HandlingVehicle, state_space
from vehicle_sim.scenario import Scenario

FloatArray = NDArray[np.float64]
ComplexArray = NDArray[np.complex128]

# Zero padding of the single segment: a 4x finer frequency grid (an exact interpolation of the
# record's spectrum, no new information) so the gain peak is located to ~0.01 Hz.
PAD = 4
# Width of the band average [Hz]: 3 bins of a 22 s record. Wider smooths the gain peak (the
# linear model's error grows from 1 % to 2.5 % at 5 bins), narrower makes coherence trivially 1.
BAND_HZ = 0.14
# Coherence at or above which an estimate counts (the linear model's chirps stay above 0.95).
COHERENCE_MIN = 0.95
# The metrics' phase frequency [Hz] (document 001's 1 Hz steer frequency).
PHASE_FREQUENCY_HZ = 1.0
OUTPUTS = ('r', 'ay')


@dataclass(frozen=True)
class FrequencyResponse:
    """H(f) from input to output at frequencies f [Hz], with the coherence [-] of the estimate."""

    f: FloatArray
    h: ComplexArray
    coherence: FloatArray

    @property
    def gain(self) -> FloatArray:
        """|H| in output units per input unit."""
        return np.abs(self.h)

    def band(self, f_lo: float, f_hi: float) -> FrequencyResponse:
        """The response restricted to f_lo <= f <= f_hi [Hz]."""
        keep = (self.f >= f_lo) & (self.f <= f_hi)
        return FrequencyResponse(self.f[keep], self.h[keep], self.coherence[keep])

    def phase_deg(self) -> FloatArray:
        """Phase [deg], unwrapped from the lowest frequency (whose value lies in (-180, 180])."""
        return np.degrees(np.unwrap(np.angle(self.h)))


def h1_estimate(
    x: FloatArray, y: FloatArray, fs: float, bandwidth: float = BAND_HZ, pad: int = PAD
) -> FrequencyResponse:
    """H1 = Gxy / Gxx of ``y`` against ``x`` sampled at ``fs`` [Hz]: one rectangular segment of
    the whole record (zero-padded ``pad`` times), spectra band-averaged over ``bandwidth`` [Hz].

    Coherence |Gxy|^2 / (Gxx Gyy) of the band-averaged spectra. Frequencies where the input has
    no power give NaN.

    Args:
        x: Input samples (steer [rad]).
        y: Output samples.
        fs: Sample rate [Hz].
        bandwidth: Band of the averaging [Hz].
        pad: Zero-padding factor.

    Returns:
        Frequency [Hz], H1, coherence.

    Raises:
        AnalysisError: x and y are not 1-D of one length >= 2."""
    x, y = np.asarray(x, np.float64), np.asarray(y, np.float64)
    if x.shape != y.shape or x.ndim != 1 or x.size < 2:
        raise AnalysisError(
            f'h1_estimate: x and y must be 1-D of one length >= 2, got {x.shape}, {y.shape}'
        )
    from scipy import signal  # here, not above: analysing a run of no sweep needs no scipy
    from scipy.ndimage import uniform_filter1d

    n = x.size
    options: dict[str, Any] = dict(
        fs=fs, window='boxcar', nperseg=n, noverlap=0, detrend=False, nfft=pad * n
    )
    f, gxy = signal.csd(x, y, **options)
    _, gxx = signal.welch(x, **options)
    _, gyy = signal.welch(y, **options)
    bins = max(1, int(round(bandwidth * pad * n / fs))) | 1  # odd: centred on each frequency

    def smooth(values: FloatArray) -> FloatArray:
        return uniform_filter1d(values, bins, mode='nearest')

    sxx, syy = smooth(gxx), smooth(gyy)
    sxy = smooth(gxy.real) + 1j * smooth(gxy.imag)
    with np.errstate(divide='ignore', invalid='ignore'):
        h = np.where(sxx > 0.0, sxy / sxx, np.nan)
        coherence = np.where(sxx * syy > 0.0, np.abs(sxy) ** 2 / (sxx * syy), np.nan)
    return FrequencyResponse(f, h.astype(np.complex128), coherence)


def linear_transfer_functions(
    vehicle: HandlingVehicle, u: float
) -> dict[str, tuple[FloatArray, FloatArray]]:
    """(numerator, denominator) in s of r/delta [1/s] and ay/delta [m/s^2/rad] of the linear
    bicycle at speed u [m/s], from its state space (ay = v' + u r = A[0] x + B[0] delta + u r)."""
    from scipy import signal  # as in h1_estimate

    mat_a, vec_b = state_space(vehicle, u)
    mat_c = np.array([[0.0, 1.0], mat_a[0] + np.array([0.0, u])])
    mat_d = np.array([[0.0], [vec_b[0]]])
    num, den = signal.ss2tf(mat_a, vec_b[:, None], mat_c, mat_d)
    return {name: (num[i], den) for i, name in enumerate(OUTPUTS)}


def analytic_response(
    vehicle: HandlingVehicle, u: float, f: FloatArray
) -> dict[str, ComplexArray]:
    """H(j 2 pi f) of r/delta and ay/delta of the linear bicycle at speed u [m/s], f [Hz].

    Args:
        vehicle: The linear bicycle.
        u: Forward speed [m/s].
        f: Frequencies [Hz].

    Returns:
        r/delta [1/s] and ay/delta [m/s^2/rad] by name."""
    from scipy import signal  # as in h1_estimate

    out = {}
    for name, (num, den) in linear_transfer_functions(vehicle, u).items():
        _, h = signal.freqs(num, den, worN=2.0 * np.pi * np.asarray(f, np.float64))
        out[name] = h
    return out


@dataclass(frozen=True)
class ChirpMetrics:
    """Yaw-rate gain peak [Hz, 1/s] and phase lags at 1 Hz [deg] (None where the estimate is
    not valid: outside the swept band or coherence below :data:`COHERENCE_MIN`)."""

    yaw_gain_peak_frequency: float | None
    yaw_gain_peak: float | None
    yaw_phase_lag_1hz: float | None
    ay_phase_lag_1hz: float | None

    def table(self) -> list[tuple[str, float | None, str]]:
        """(name, value, unit) rows as :meth:`metrics.Metrics.table`."""
        units = {'yaw_gain_peak_frequency': 'Hz', 'yaw_gain_peak': '1/s'}
        return [(f.name, getattr(self, f.name), units.get(f.name, 'deg')) for f in fields(self)]


def sweep_responses(
    ts: TimeSeries, t_start: float, f_lo: float, f_hi: float
) -> dict[str, FrequencyResponse]:
    """r/delta and ay/delta of a steer sweep starting at ``t_start`` [s] over f_lo..f_hi [Hz].

    The record is taken from ``t_start`` to the end of the run (the decay after the sweep is
    part of the response), as deviations from the values at ``t_start``; the run must have a
    uniform time base (``TimeSeries.resample``).

    Args:
        ts: The run, uniformly sampled.
        t_start: Start of the sweep [s].
        f_lo: Lowest frequency of the sweep [Hz].
        f_hi: Highest frequency of the sweep [Hz].

    Returns:
        The responses by name ('r', 'ay').

    Raises:
        AnalysisError: The band is not 0 < f_lo < f_hi, or no samples follow ``t_start``."""
    ts.require(('steering_angle', *OUTPUTS))
    t = ts.t
    if not 0.0 < f_lo < f_hi:
        raise AnalysisError(f'{ts.source}: sweep band {f_lo}..{f_hi} Hz: need 0 < f_lo < f_hi')
    keep = t >= t_start
    if np.count_nonzero(keep) < 2 or ts.dt <= 0.0:
        raise AnalysisError(f'{ts.source}: no samples after the sweep start t = {t_start} s')
    fs = 1.0 / ts.dt
    x = ts['steering_angle'][keep]
    out = {}
    for name in OUTPUTS:
        y = ts[name][keep]
        out[name] = h1_estimate(x - x[0], y - y[0], fs).band(f_lo, f_hi)
    return out


def valid(response: FrequencyResponse, coherence_min: float = COHERENCE_MIN) -> NDArray[np.bool_]:
    """Boolean mask of the frequencies whose coherence reaches ``coherence_min``."""
    return np.nan_to_num(response.coherence, nan=0.0) >= coherence_min


def phase_lag_at(
    response: FrequencyResponse, frequency: float = PHASE_FREQUENCY_HZ
) -> float | None:
    """-phase [deg] at ``frequency`` [Hz], interpolated; None outside the grid or where the
    coherence at the two neighbouring frequencies is below :data:`COHERENCE_MIN`."""
    f = response.f
    if f.size < 2 or not f[0] <= frequency <= f[-1]:
        return None
    i = int(np.clip(np.searchsorted(f, frequency), 1, f.size - 1))
    if not np.all(valid(response)[i - 1 : i + 1]):
        return None
    return float(-np.interp(frequency, f, response.phase_deg()))


def chirp_metrics(responses: Mapping[str, FrequencyResponse]) -> ChirpMetrics:
    """Gain peak of r/delta over its valid frequencies and both phase lags at 1 Hz."""
    yaw = responses['r']
    ok = valid(yaw)
    peak_f = peak = None
    if np.any(ok):
        i = int(np.flatnonzero(ok)[np.argmax(yaw.gain[ok])])
        peak_f, peak = float(yaw.f[i]), float(yaw.gain[i])
    return ChirpMetrics(peak_f, peak, phase_lag_at(yaw), phase_lag_at(responses['ay']))


def analytic_metrics(vehicle: HandlingVehicle, u: float, f_lo: float, f_hi: float) -> ChirpMetrics:
    """The same metrics of the linear bicycle's transfer functions over f_lo..f_hi [Hz].

    Args:
        vehicle: The linear bicycle.
        u: Forward speed [m/s].
        f_lo: Lowest frequency [Hz].
        f_hi: Highest frequency [Hz].

    Returns:
        Peak gain, its frequency and the phase lags at 1 Hz."""
    f = np.linspace(f_lo, f_hi, 2001)
    h = analytic_response(vehicle, u, f)
    ones = np.ones_like(f)
    return chirp_metrics({k: FrequencyResponse(f, v, ones) for k, v in h.items()})


@dataclass(frozen=True)
class Sweep:
    """A chirp steer event: start [s] and band f0..f1 [Hz] (f_lo <= f_hi, either direction)."""

    t_start: float
    f_lo: float
    f_hi: float


def steer_sweep(scenario: Scenario) -> Sweep | None:
    """The first chirp event on the steering channel of ``scenario``; None if it has none."""
    for ev in scenario.events:
        if ev.channel == 'steering_angle' and ev.type == 'chirp' and min(ev.f0, ev.f1) > 0.0:
            return Sweep(ev.start_step * scenario.dt, min(ev.f0, ev.f1), max(ev.f0, ev.f1))
    return None
