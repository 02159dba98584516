"""Band-pass filters and the damping efficiency index (eq. 16)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.testing import assert_allclose

from gearmon.core import dsp
from gearmon.core.errors import ParameterError, SamplingError, SignalError

FS = 100.0
FC = 1.0
N = 1500  # 15 s at 100 Hz: bins every 1/15 Hz


def tone(f, phase=0.0, n=N, fs=FS):
    t = np.arange(n) / fs
    return np.cos(2 * math.pi * f * t + phase)


def test_band_edges_and_bins():
    """Band [0.65, 1.35] f_c; for 15 s records the bins k/15 Hz with k = 10..20 (Table 1's band)."""
    assert dsp.band_edges(1.0) == (0.65, 1.35)
    mask = dsp.band_mask(15_000, 1000.0, 6.28 / (2 * math.pi))
    assert_allclose(np.flatnonzero(mask), np.arange(10, 21))


def test_brickwall_keeps_only_the_band():
    """Bin-centred tones inside the band pass unchanged, those outside vanish (exactly, up to rounding)."""
    inside = tone(12 / 15) + 0.5 * tone(18 / 15, 0.3)
    outside = tone(5 / 15) + tone(30 / 15, 1.0) + 3.0
    out = dsp.bandpass(inside + outside, FS, FC)
    assert_allclose(out, inside, atol=1e-12)


def test_butterworth_gain_at_centre_and_edges():
    """A 2nd-order Butterworth octave band-pass run forward and backward: gain 1 at the centre,
    1/2 (= (1/sqrt 2)^2) at the octave edges f_c / sqrt 2 and f_c sqrt 2."""
    n = 20_000
    for f, gain in ((FC, 1.0), (FC / math.sqrt(2), 0.5), (FC * math.sqrt(2), 0.5)):
        x = tone(f, n=n)
        y = dsp.bandpass(x, FS, FC, filter="butterworth")
        mid = slice(n // 4, 3 * n // 4)  # away from the edge transients
        assert_allclose(np.abs(y[mid]).max(), gain, rtol=2e-2)  # the tone is not bin-centred: 2 % ripple


def test_index_of_known_pairs():
    x = tone(1.0) + 0.2 * tone(0.8, 1.0)
    assert_allclose(dsp.damping_index(x, x, FS, FC), 1.0, atol=1e-12)
    assert_allclose(dsp.damping_index(x, -2 * x, FS, FC), 1.0, atol=1e-12)
    # cos and sin over a whole number of periods are uncorrelated
    assert_allclose(dsp.damping_index(tone(1.0), tone(1.0, math.pi / 2), FS, FC), 0.0, atol=1e-12)
    # phase shift phi between equal-amplitude tones: |cos phi|
    assert_allclose(dsp.damping_index(tone(1.0), tone(1.0, 1.0), FS, FC), abs(math.cos(1.0)), atol=1e-12)


def test_spectral_index_equals_time_domain_index():
    """Parseval: the brick-wall index from the in-band spectra equals the correlation of the
    band-passed records (eq. 16 computed literally, in the time domain)."""
    rng = np.random.default_rng(3)
    a, b = rng.normal(size=(2, 8, N))
    b = b + 0.7 * a
    fa, fb = dsp.bandpass(a, FS, FC), dsp.bandpass(b, FS, FC)
    literal = np.abs(np.corrcoef(fa[3], fb[3])[0, 1])
    assert_allclose(dsp.damping_index(a, b, FS, FC)[3], literal, rtol=1e-10)
    assert_allclose(dsp.damping_index(a, b, FS, FC), dsp.correlation(fa, fb), rtol=1e-10)


signals = st.integers(min_value=0, max_value=2**32 - 1)
scales = st.floats(min_value=1e-3, max_value=1e3) | st.floats(min_value=-1e3, max_value=-1e-3)
offsets = st.floats(min_value=-1e3, max_value=1e3)


@settings(max_examples=60, deadline=None)
@given(seed=signals, s1=scales, s2=scales, o1=offsets, o2=offsets, filt=st.sampled_from(sorted(dsp.FILTERS)))
def test_index_in_unit_interval_and_invariant_to_scale_and_offset(seed, s1, s2, o1, o2, filt):
    """Property: 0 <= Id <= 1, and Id(a x1 + b, c x2 + d) = Id(x1, x2) for a, c != 0."""
    rng = np.random.default_rng(seed)
    x1 = rng.normal(size=600)
    x2 = 0.5 * x1 + rng.normal(size=600)
    base = float(dsp.damping_index(x1, x2, 50.0, FC, filter=filt))
    assert 0.0 <= base <= 1.0
    moved = float(dsp.damping_index(s1 * x1 + o1, s2 * x2 + o2, 50.0, FC, filter=filt))
    # the offset is removed exactly by the band-pass (no DC); scaling changes only rounding
    assert_allclose(moved, base, atol=1e-9)


def test_sampling_rate_too_low():
    """The band top is 1.35 f_c; gearmon needs 4 x that: 5.4 Hz for f_c = 1 Hz."""
    x = tone(1.0, n=60, fs=5.0)
    with pytest.raises(SamplingError, match=r"not assessable at 5 Hz, needs 5\.4 Hz"):
        dsp.damping_index(x, x, 5.0, FC)
    assert dsp.required_sampling_rate(1.0) == pytest.approx(5.4)


def test_record_too_short():
    x = tone(1.0, n=400)  # 4 s < 5 periods
    with pytest.raises(SignalError, match="shorter than 5 periods"):
        dsp.damping_index(x, x, FS, FC)


def test_nan_and_mismatch_and_unknown_filter():
    x = tone(1.0)
    y = x.copy()
    y[10] = np.nan
    with pytest.raises(SignalError, match="1 sample"):
        dsp.damping_index(x, y, FS, FC)
    with pytest.raises(SignalError, match="differ in length"):
        dsp.damping_index(x, x[:-1], FS, FC)
    with pytest.raises(ParameterError, match="unknown band-pass filter"):
        dsp.damping_index(x, x, FS, FC, filter="chebyshev")
    with pytest.raises(SignalError, match="no energy"):
        dsp.damping_index(tone(3.0), tone(1.0), FS, FC)
    with pytest.raises(ParameterError):
        dsp.band_edges(1.0, half_width=1.5)


# -- the filters without scipy.signal (dsp.butter_sos, dsp.sosfilt, dsp.sosfiltfilt) ------------------
# The reference is scipy.signal itself (imported here only): the design's frequency response, and
# each filter's output on a random walk (the identification's integrated records wander like one).
FILTER_CASES = [
    (2, 0.15, "highpass", 200.0),  # the stroke's high-pass, 0.1 f_c at 200 Hz
    (2, (0.3, 3.0), "bandpass", 200.0),  # the identification band
    (4, 6.0, "lowpass", 200.0),  # the CG-only fit's low-pass
    (3, 10.0, "lowpass", 100.0),  # an odd order: one first-order section
    (2, (1 / 2**0.5, 2**0.5), "bandpass", 1000.0),  # the paper's octave band at 1 kHz
]


@pytest.mark.parametrize(("order", "edges", "btype", "fs"), FILTER_CASES)
def test_filters_match_scipy_signal(order, edges, btype, fs):
    """Within 1e-10 of the peak (rounding, grown by poles 0.5 % from the unit circle for the
    high-pass); the response within 1e-11 on 400 frequencies."""
    from scipy import signal

    ref = signal.butter(order, edges, btype, fs=fs, output="sos")
    ours = dsp.butter_sos(order, edges, btype, fs)
    f = np.linspace(0.0, fs / 2, 400)
    assert np.max(np.abs(signal.sosfreqz(ours, f, fs=fs)[1] - signal.sosfreqz(ref, f, fs=fs)[1])) < 1e-11
    x = np.random.default_rng(3).normal(size=(3, 2000)).cumsum(axis=1)
    for got, want in (
        (dsp.sosfilt(ours, x), signal.sosfilt(ref, x, axis=-1)),
        (dsp.sosfiltfilt(ours, x), signal.sosfiltfilt(ref, x, axis=-1)),
        (dsp.sosfiltfilt(ours, x.T, axis=0), signal.sosfiltfilt(ref, x.T, axis=0)),
    ):
        assert got.shape == want.shape
        assert np.max(np.abs(got - want)) < 1e-10 * np.max(np.abs(want))


def test_filter_errors():
    with pytest.raises(ParameterError, match="fs / 2"):
        dsp.butter_sos(2, 150.0, "lowpass", 200.0)
    with pytest.raises(ParameterError, match="type"):
        dsp.butter_sos(2, 10.0, "notch", 200.0)
    with pytest.raises(SignalError, match="longer than"):
        # one section: 9 samples of padding at each end
        dsp.sosfiltfilt(dsp.butter_sos(2, 10.0, "lowpass", 200.0), np.ones(9))


# -- dsp.resample_poly: scipy.signal.resample_poly(..., padtype="line") without scipy.signal -------
RESAMPLE_CASES = [
    (1, 5, 15001),  # 1 kHz simulation to a 200 Hz sensor (the direct-convolution path)
    (1, 20, 3000),  # to 50 Hz
    (2, 125, 15001),  # to 16 Hz, a flight recorder's (the gathered polyphase path)
    (2, 5, 4001),  # to 400 Hz
    (3, 2, 101),  # up-sampling
    (1, 5, 7),  # shorter than the filter: the line extension on both sides of every output
]


@pytest.mark.parametrize(("up", "down", "n"), RESAMPLE_CASES)
def test_resample_poly_matches_scipy_signal(up, down, n):
    """Same length as scipy's and within 1e-13 of its peak (rounding of a 101-2501-tap sum in
    another order) on random walks of three rows, whose ends the line extension must follow."""
    from scipy import signal

    x = np.random.default_rng(7).normal(size=(3, n)).cumsum(axis=1)
    want = signal.resample_poly(x, up, down, axis=-1, padtype="line")
    got = dsp.resample_poly(x, up, down)
    assert got.shape == want.shape
    assert np.max(np.abs(got - want)) < 1e-13 * np.max(np.abs(want))
    assert_allclose(dsp.resample_poly(x[0], up, down), want[0], rtol=0, atol=1e-13 * np.max(np.abs(want)))


def test_resample_poly_errors_and_identity():
    with pytest.raises(ParameterError, match="integers >= 1"):
        dsp.resample_poly(np.ones(10), 0, 5)
    with pytest.raises(SignalError, match="at least 2 samples"):
        dsp.resample_poly(np.ones(1), 1, 5)
    x = np.arange(5.0)
    assert np.array_equal(dsp.resample_poly(x, 3, 3), x)  # 3 / 3 reduces to 1 / 1: a copy


def test_rfft_at_equals_the_whole_transform():
    """dsp.rfft_at at chosen bins equals np.fft.rfft there within 1e-12 of the spectrum's peak: a short
    pulse in a long record (zeros around it), rows with different supports, and a dense record."""
    rng = np.random.default_rng(11)
    x = np.zeros((2, 15000))
    x[0, 20:460] = rng.normal(size=440)
    x[1, 900:1700] = rng.normal(size=800)
    bins = np.array([0, 1, 7, 60, 133, 7499, 7500])
    dense = rng.normal(size=999)
    for arr, k in ((x, bins), (dense, np.arange(500))):
        want = np.fft.rfft(arr, axis=-1)[..., k]
        assert np.max(np.abs(dsp.rfft_at(arr, k) - want)) < 1e-12 * np.max(np.abs(want))
