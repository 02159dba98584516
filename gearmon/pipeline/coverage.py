"""Which IMU stream a strut's CG-only record comes from, and an honest word on what covered the touchdown.

A strut identified from the CG IMU alone needs, around the touchdown ``td`` [s], the samples from
``LEAD`` before it (the onset's noise reference and the search window before the touchdown) to
``periods / fc`` after it (:func:`window`). :func:`choose_imu` takes the first high-rate stream of
the segment (:attr:`CgImu.fast`: batch sampler, raw IMU, PX4 FIFO; unfiltered and fastest first)
with one gap-free span holding that window, and cuts the record to the span; else it says for each
high-rate stream why it does not cover the touchdown ("the batch sampler was flushing from t1 to
t2: this touchdown was not captured; the next capture began at t3") and falls back to the loop-rate
IMU. A stream that went through a low-pass filter by the log's parameters (``INS_ACCEL_FILTER``,
``IMU_ACCEL_CUTOFF``) has the filter undone over the fit's band (:func:`unfilter`), or, without
that model, is refused (:func:`filter_refusal` says by how much the filter shifts the phase).
:func:`rate_advice` names the autopilot settings that log the IMU fast enough (``docs/readers.md``).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from gearmon.core import cg_only
from gearmon.core.arrays import FloatArray
from gearmon.pipeline.streams import CgImu
from gearmon.telemetry.highrate import KIND_BATCH

#: The window starts this long before the touchdown: the onset search's lead (1 s, ``CONTACT_BEFORE``)
#: plus its noise reference (``cg_only.ONSET_BASELINE[0]``). [s]
LEAD = 1.0 + cg_only.ONSET_BASELINE[0]
#: ... and ends this many of the strut's periods after it (the fit's span, ``cg_only.FIT_PERIODS``). [-]
PERIODS = cg_only.FIT_PERIODS


def window(td: float, fc: float) -> tuple[float, float]:
    """The span a CG-only record of a strut of nominal frequency ``fc`` [Hz] needs around the touchdown ``td``. [s]"""
    return td - LEAD, td + PERIODS / fc


def _covering(imu: CgImu, t0: float, t1: float) -> tuple[float, float] | None:
    return next(((a, b) for a, b in imu.spans if a <= t0 and b >= t1), None)


def _why_not(imu: CgImu, td: float, t0: float, t1: float) -> str:
    """Why the high-rate stream ``imu`` does not cover the window ``t0``..``t1`` around the touchdown ``td``. [s]"""
    name = f"{imu.name} ({imu.kind}, {imu.rate:.0f} Hz)"
    if imu.filter:
        return f"{name} went through {imu.filter}: not used"
    holding = next(((a, b) for a, b in imu.spans if a <= td <= b), None)
    if holding is not None:
        a, b = holding
        return (
            f"the {name} capture from {a:.2f} s to {b:.2f} s holds this touchdown at {td:.2f} s but not the window "
            f"the strut needs, {t0:.2f} s to {t1:.2f} s"
        )
    before = [b for b in imu.batches if b[1] < td]
    after = [b for b in imu.batches if b[0] > td]
    nxt = f"the next capture began at {after[0][0]:.2f} s" if after else "no capture followed"
    if imu.kind == KIND_BATCH and before:
        _, last, flushed = before[-1]
        if td <= flushed:
            return (
                f"the batch sampler was flushing from {last:.2f} s to {flushed:.2f} s: this touchdown at {td:.2f} s "
                f"was not captured; {nxt}"
            )
        return (
            f"the batch sampler's {imu.name} capture ended at {last:.2f} s (flushed by {flushed:.2f} s; then another "
            f"sensor's): this touchdown at {td:.2f} s was not captured; {nxt}"
        )
    gap_from = max((b for _, b in imu.spans if b < td), default=math.nan)
    gap_to = min((a for a, _ in imu.spans if a > td), default=math.nan)
    return f"{name} has no samples from {gap_from:.2f} s to {gap_to:.2f} s: this touchdown at {td:.2f} s was not captured"


def choose_imu(imu: CgImu, td: float, fc: float) -> tuple[CgImu, str]:
    """The stream to identify a strut from, and the coverage statement: which stream covered the
    window and when, or why none did."""
    t0, t1 = window(td, fc)
    reasons = []
    for fast in imu.fast:
        span = _covering(fast, t0, t1) if not fast.filter else None
        if span is not None:
            return fast.within(*span), f"{fast.source} covered this touchdown from {span[0]:.2f} s to {span[1]:.2f} s"
        reasons.append(_why_not(fast, td, t0, t1))
    fallback = f"; falling back to {imu.name}" if reasons else ""
    return imu, "; ".join(reasons) + fallback


def filter_refusal(imu: CgImu, fc: float) -> str | None:
    """Why a strut is not identified from a stream that went through a low-pass filter, None if it did not (or it is unknown).

    The parameter gives the cut-off ``f_f`` [Hz] of ArduPilot's and PX4's second-order Butterworth
    low-pass; its phase at the strut's ``fc`` is ``-atan2(sqrt(2) r, 1 - r^2)`` with ``r = fc / f_f``.
    """
    if imu.filter in ("", "unknown") or not imu.filter.endswith(" Hz"):
        return None  # none, unknown, or modelled (:func:`unfilter`)
    try:
        cutoff = float(imu.filter.split()[-2])
    except (IndexError, ValueError):
        cutoff = math.nan
    r = fc / cutoff if cutoff > 0 else math.nan
    lag = math.degrees(math.atan2(math.sqrt(2.0) * r, 1.0 - r * r)) if math.isfinite(r) else math.nan
    return (
        f"{imu.name} went through {imu.filter} low-pass (a {lag:.0f} deg phase lag at the strut's {fc:.1f} Hz), which the "
        "CG-only identification does not model: log the IMU unfiltered (docs/readers.md: the batch sampler, raw IMU or "
        "PX4's FIFO topics)"
    )


#: The filter's inverse is applied up to this multiple of the CG-only fit's low-pass (``cg_only.LOWPASS``
#: times f_c) and held above it: the fit sees nothing beyond, and the inverse grows as f^2. [-]
UNFILTER_SPAN = 2.0


def _cutoff(text: str) -> float:
    """The cut-off of ``"NAME f Hz"`` [Hz], NaN if none."""
    try:
        return float(text.split()[-2])
    except (IndexError, ValueError):
        return math.nan


def _inverse(x: FloatArray, rate: float, cutoff: float, f_hold: float) -> FloatArray:
    """``x`` with a second-order Butterworth low-pass of ``cutoff`` [Hz] undone: its spectrum divided
    by ``H(f) = 1 / (1 + j sqrt2 f/f_c - (f/f_c)^2)`` up to ``f_hold`` [Hz], by ``H(f_hold)`` above; the
    record's linear trend removed first and restored (no step at the FFT's wrap), mirrored to twice its length."""
    n = x.size
    k = np.arange(n)
    slope = (x[-1] - x[0]) / max(n - 1, 1)
    trend = x[0] + slope * k
    y = np.concatenate([x - trend, (x - trend)[::-1]])
    f = np.minimum(np.fft.rfftfreq(y.size, 1.0 / rate), f_hold)
    r = f / cutoff
    inverse = 1.0 - r * r + 1j * math.sqrt(2.0) * r
    return np.asarray(np.fft.irfft(np.fft.rfft(y) * inverse, y.size)[:n] + trend)


def unfilter(imu: CgImu, fc: float) -> CgImu | None:
    """The IMU with the low-pass filters its parameters name undone (:func:`_inverse`) over the band the
    CG-only fit uses for a strut of ``fc`` [Hz]; None if a filter's cut-off is unknown or the band
    reaches past the stream's Nyquist frequency. The analog prototype stands for ArduPilot's and PX4's
    biquads (bilinear, pre-warped at the cut-off): at 1 kHz their responses differ by 0.1 % at 20 Hz."""
    acc_cut, gyro_cut = _cutoff(imu.filter), _cutoff(imu.gyro_filter) if imu.gyro_filter else math.inf
    rate = imu.rate
    f_hold = UNFILTER_SPAN * cg_only.LOWPASS * fc
    if not (acc_cut > 0 and (gyro_cut > 0 or imu.gyro_filter == "")) or f_hold >= 0.5 * rate:
        return None
    f_up = _inverse(imu.f_up, rate, acc_cut, f_hold)
    p, q = imu.p, imu.q
    if math.isfinite(gyro_cut) and p is not None and q is not None:
        p, q = _inverse(p, rate, gyro_cut, f_hold), _inverse(q, rate, gyro_cut, f_hold)
    gyro = f" and {imu.gyro_filter}" if math.isfinite(gyro_cut) else ""
    return dataclasses.replace(imu, f_up=f_up, p=p, q=q, filter=f"{imu.filter}{gyro} modelled, inverted up to {f_hold:.0f} Hz")


def rate_advice(log_format: str) -> str:
    """The autopilot settings that log the IMU fast enough, by log format (``docs/readers.md``)."""
    if log_format == "ulog":
        return "PX4: SDLOG_PROFILE with the raw FIFO high-rate IMU options (sensor_accel_fifo, sensor_gyro_fifo)"
    if log_format == "dataflash":
        return (
            "ArduPilot: raw IMU logging (LOG_BITMASK bit 19 IMU_RAW, INS_RAW_LOG_OPT from 4.1), the loop-rate IMU "
            "(LOG_BITMASK bit 18 IMU_FAST) or the batch sampler (INS_LOG_BAT_MASK=1, INS_LOG_BAT_CNT long enough "
            "to hold the landing)"
        )
    return (
        "ArduPilot: the batch sampler (INS_LOG_BAT_MASK) or raw IMU logging (LOG_BITMASK IMU_RAW) in the DataFlash log; "
        "PX4: SDLOG_PROFILE with the raw FIFO high-rate IMU options"
    )


__all__ = ["LEAD", "PERIODS", "UNFILTER_SPAN", "choose_imu", "filter_refusal", "rate_advice", "unfilter", "window"]
