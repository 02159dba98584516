"""Restoring-force identification (gearmon.core.identify) against an independent two-mass simulator.

Issue acceptance point 1. The simulator is written out here, apart from ``gearmon.core.strut`` on purpose:
``scipy.integrate.solve_ivp`` (LSODA, analytic Jacobian) on the quarter-car's equations of motion with
a linear tire on a moving ground and the power-law damper of eq. (5), sampled like an integrating
accelerometer at 200 Hz. The truth of each case (``a2/M``, ``k2/M``, the peak stroke velocity of the
continuous solution, hence eq. (8)'s ``zeta2``) comes from the simulator's parameters and states,
never from gearmon.

The design (``design()``, 76 seeded cases): the ten one-at-a-time corners of mass ratio 3-60, tire
5-30 Hz, suspension 0.8-4 Hz, zeta2 0.03-1.5 and alpha 0.5-2.5, a 2^(5-1) fractional factorial of
their ends, and 50 Latin-hypercube cases; Gaussian, half-sine and asymmetric (gamma) shocks of
0.5-3 m/s. Two physical limits move a case to the nearest strut that passes them: the strut softer
than its tire, and a stroke damping rate the 200 Hz samples resolve (``physical``).

The zeta2 = 1.5 factorial corners are where the equation-error fit alone fails (its stroke, integrated
from the noisy records, loses the spring's slow creep: zeta2 0.24 off with the noise); ``identify``
hands every linear-spring strut it reads as at least critically damped to the time-domain output-error
fit (``identify_simulated``), and ``test_heavy_damping_is_handed_to_the_simulation`` checks that those
corners took it.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp
from scipy.special import ndtr

from gearmon.core import identify
from gearmon.core.errors import ParameterError, SignalError

# -- the independent simulator ------------------------------------------------------------------------
#: The airframes' accelerometer rate. [Hz]
FS = 200.0
#: Record length. [s]
DURATION = 15.0
#: The record starts this long before the tire's contact. [s]
PRE = 0.1
#: Standard gravity: the sensors give specific force = acceleration + G (up positive). [m/s^2]
G = 9.80665
#: Sprung mass of every case (the fit gives ratios per mass; any value does). [kg]
SPRUNG_MASS = 1000.0
#: Relative tolerance of the integration (errors of 1e-6 are far below the 0.02 on zeta2). [-]
RTOL = 1e-7
#: A damper law with alpha < 1 is smoothed below this fraction of the sink rate (see damper_force). [-]
V_REG = 1e-6
#: The damper is tuned until eq. (8)'s zeta2 is within this (relative) of the case's target; the truth
#: is then computed from the whole record's own peak, so this only places the case in the range. [-]
CALIBRATION_TOL = 0.01
#: The truth's peak stroke velocity is searched on a grid this much finer than the samples. [-]
PEAK_OVERSAMPLING = 10


@dataclass(frozen=True)
class Shock:
    """Ground acceleration ``x0''(t)`` under the tire, of area ``v0`` (the sink rate).

    ``shape``: ``"gauss"`` (the paper's eq. 9, ``V0 / (sigma sqrt(2 pi)) exp(-(t - tc)^2 / (2 sigma^2))``
    with ``tc = contact + 5 sigma`` and nothing before contact: 3e-7 of the area left out),
    ``"halfsine"`` (``pi V0 / (2 w) sin(pi (t - contact) / w)`` for ``w = width``) or ``"gamma"``
    (asymmetric, fast rise and long tail: ``V0 / tau s exp(-s)``, ``s = (t - contact) / tau``,
    ``tau = width``).
    """

    shape: str
    v0: float  # [m/s]
    width: float  # sigma, duration or tau [s]

    def acceleration(self, t: np.ndarray | float) -> np.ndarray:
        """``x0''`` at ``t``. [m/s^2]"""
        t = np.asarray(t, dtype=float)
        if self.shape == "gauss":
            z = (t - PRE - 5.0 * self.width) / self.width
            return np.where(t >= PRE, self.v0 / (self.width * math.sqrt(2.0 * math.pi)) * np.exp(-0.5 * z * z), 0.0)
        if self.shape == "halfsine":
            th = math.pi * (t - PRE) / self.width
            inside = (th >= 0.0) & (th <= math.pi)
            return np.where(inside, math.pi * self.v0 / (2.0 * self.width) * np.sin(np.clip(th, 0.0, math.pi)), 0.0)
        s = np.maximum((t - PRE) / self.width, 0.0)
        return self.v0 / self.width * s * np.exp(-s)

    def velocity(self, t: np.ndarray | float) -> np.ndarray:
        """``x0'``, the integral of :meth:`acceleration` from contact (closed form). [m/s]"""
        t = np.asarray(t, dtype=float)
        if self.shape == "gauss":
            z0 = -5.0  # the pulse starts at contact, 5 sigma before its centre
            return np.where(t >= PRE, self.v0 * (ndtr((t - PRE) / self.width + z0) - ndtr(z0)), 0.0)
        if self.shape == "halfsine":
            th = np.clip(math.pi * (t - PRE) / self.width, 0.0, math.pi)
            return 0.5 * self.v0 * (1.0 - np.cos(th))
        s = np.maximum((t - PRE) / self.width, 0.0)
        return self.v0 * (1.0 - (1.0 + s) * np.exp(-s))

    @property
    def end(self) -> float:
        """Time after which ``x0''`` is negligible (< 1e-7 of its peak). [s]"""
        return PRE + {"gauss": 10.0, "halfsine": 1.0, "gamma": 25.0}[self.shape] * self.width


@dataclass(frozen=True)
class Case:
    """One strut and landing of the design: ratios, damper law and shock."""

    mu: float  # mass ratio M/m [-]
    f1: float  # tire frequency sqrt(k1/m) / 2 pi [Hz]
    f2: float  # suspension frequency sqrt(k2/M) / 2 pi [Hz]
    zeta1: float  # tire damping ratio [-]
    zeta2: float  # target of eq. (8)'s equivalent damping ratio at the landing's peak stroke velocity [-]
    alpha: float  # damper exponent [-]
    shock: Shock


@dataclass(frozen=True)
class Landing:
    """A simulated landing: the two sensors' specific forces and the truth from the simulator."""

    case: Case
    gear: np.ndarray  # x1'' + G [m/s^2]
    fuselage: np.ndarray  # x2'' + G [m/s^2]
    damping_per_mass: float  # a2 / M [(m/s^2) (s/m)^alpha]
    omega2_squared: float  # k2 / M [1/s^2]
    peak_stroke_velocity: float  # max |y'| of the continuous solution [m/s]

    @property
    def zeta2(self) -> float:
        """Eq. (8) and (15): ``2 a2 vmax^(alpha-1) / (alpha+1) / (2 sqrt(k2 M))``. [-]"""
        a = self.case.alpha
        c2e = 2.0 * self.damping_per_mass * self.peak_stroke_velocity ** (a - 1.0) / (a + 1.0)
        return c2e / (2.0 * math.sqrt(self.omega2_squared))

    @property
    def frequency(self) -> float:
        """``sqrt(k2/M) / 2 pi``. [Hz]"""
        return math.sqrt(self.omega2_squared) / (2.0 * math.pi)


def damper_force(a2: float, alpha: float, v: np.ndarray | float, v_reg: float) -> np.ndarray:
    """Eq. (5): ``a2 |v|^alpha sgn v``; for ``alpha < 1`` smoothed as ``a2 v (v^2 + v_reg^2)^((alpha-1)/2)``. [N]

    A power law below 1 has an infinite slope at ``v = 0`` that no implicit integrator steps through
    cheaply; with ``v_reg = V_REG * V0`` the force differs from the law by less than ``a2 v_reg^alpha``
    (1e-3 of ``a2`` at ``V0 = 1 m/s``, alpha = 0.5), and only while ``|v|`` is within a few ``v_reg``.
    """
    v = np.asarray(v, dtype=float)
    if alpha < 1.0:
        return np.asarray(a2 * v * (v * v + v_reg * v_reg) ** (0.5 * (alpha - 1.0)))
    return np.asarray(a2 * np.sign(v) * np.abs(v) ** alpha)


def integrate(case: Case, a2: float, t_end: float, rtol: float = RTOL) -> Callable[[np.ndarray], np.ndarray]:
    """Integrate the landing with damper coefficient ``a2`` up to ``t_end``: the dense solution of the
    state ``(q, q', y, y')`` at any times in ``[0, t_end]``. [m], [m/s], [m], [m/s]

    Equations of motion (absolute coordinates from static equilibrium, up positive, ``x0`` the ground):

        m x1'' = -k1 q - c1 q' + F,     M x2'' = -F,     F = a2 |y'|^alpha sgn y' + k2 y

    with ``q = x1 - x0`` the tire's deflection and ``y = x2 - x1`` the stroke, so that
    ``q'' = x1'' - x0''`` and ``y'' = x2'' - x1''``. LSODA (it switches to BDF where a light gear on a
    stiff damper makes the system stiff) with the analytic Jacobian.
    """
    M = SPRUNG_MASS
    m = M / case.mu
    w1, w2 = 2.0 * math.pi * case.f1, 2.0 * math.pi * case.f2
    k1, c1, k2 = m * w1 * w1, 2.0 * case.zeta1 * m * w1, M * w2 * w2
    alpha, shock = case.alpha, case.shock
    v_reg = V_REG * shock.v0
    half = 0.5 * (alpha - 1.0)

    def rhs(t: float, z: np.ndarray) -> list[float]:
        q, qd, y, yd = z
        if alpha < 1.0:
            damper = a2 * yd * (yd * yd + v_reg * v_reg) ** half
        else:
            damper = a2 * math.copysign(abs(yd) ** alpha, yd)
        force = damper + k2 * y
        x1dd = (-k1 * q - c1 * qd + force) / m
        x2dd = -force / M
        return [qd, x1dd - float(shock.acceleration(t)), yd, x2dd - x1dd]

    def jac(t: float, z: np.ndarray) -> list[list[float]]:
        yd = z[3]
        if alpha < 1.0:
            s = yd * yd + v_reg * v_reg
            dfdv = a2 * s**half * (1.0 + 2.0 * half * yd * yd / s)
        else:
            dfdv = a2 * alpha * abs(yd) ** (alpha - 1.0)
        return [
            [0.0, 1.0, 0.0, 0.0],
            [-k1 / m, -c1 / m, k2 / m, dfdv / m],
            [0.0, 0.0, 0.0, 1.0],
            [k1 / m, c1 / m, -k2 / M - k2 / m, -dfdv / M - dfdv / m],
        ]

    scale = shock.v0
    atol = rtol * np.array([scale / w1, scale, scale / w2, scale])
    # at rest until contact (no input before it: the state is exactly zero), then two pieces: the shock
    # (steps at most a tenth of its width) and the free response
    edges = [PRE, min(shock.end, t_end), t_end]
    pieces: list[tuple[float, Callable[[np.ndarray], np.ndarray]]] = [(PRE, lambda tt: np.zeros((4, np.size(tt))))]
    z0 = np.zeros(4)
    for lo, hi in itertools.pairwise(edges):
        if hi <= lo:
            continue
        max_step = shock.width / 10.0 if lo == PRE else math.inf
        sol = solve_ivp(rhs, (lo, hi), z0, method="LSODA", jac=jac, rtol=rtol, atol=atol, max_step=max_step, dense_output=True)
        if not sol.success:
            raise RuntimeError(f"the reference simulator failed on {case}: {sol.message}")
        pieces.append((hi, sol.sol))
        z0 = sol.y[:, -1]

    def states(t: np.ndarray) -> np.ndarray:
        t = np.asarray(t, dtype=float)
        if t.size and not (t.min() >= 0.0 and t.max() <= t_end):
            raise ValueError(f"states asked outside [0, {t_end}] s")
        out = np.zeros((4, t.size))
        lo = -math.inf
        for hi, sol in pieces:
            sel = (t > lo) & (t <= hi)
            if sel.any():
                out[:, sel] = sol(t[sel])
            lo = hi
        return out

    return states


def peak_stroke_velocity(states: Callable[[np.ndarray], np.ndarray], t_end: float) -> float:
    """Largest ``|y'|`` of the continuous solution up to ``t_end``: the maximum on a grid of
    ``1 / (PEAK_OVERSAMPLING FS)``, refined on a 100x finer grid around it. [m/s]"""
    t = np.linspace(0.0, t_end, math.floor(t_end * FS * PEAK_OVERSAMPLING) + 1)
    yd = np.abs(states(t)[3])
    i = int(np.argmax(yd))
    fine = np.linspace(t[max(i - 1, 0)], t[min(i + 1, t.size - 1)], 201)
    return float(max(yd[i], np.max(np.abs(states(fine)[3]))))


def simulate_landing(case: Case) -> Landing:
    """Simulate ``case`` with the damper coefficient that gives eq. (8)'s ``zeta2 = case.zeta2`` at the
    landing's own peak stroke velocity (a secant search on short records, the peak being early), then the
    whole record and its sensors' samples."""
    M = SPRUNG_MASS
    w2 = 2.0 * math.pi * case.f2
    a = case.alpha

    def a2_for(vmax: float) -> float:
        return case.zeta2 * 2.0 * M * w2 * (a + 1.0) / (2.0 * vmax ** (a - 1.0))

    # d ln zeta2 / d ln a2 = 1 + (alpha - 1) d ln vmax / d ln a2 lies between 1 (light damping, vmax
    # fixed) and 1/alpha (heavy damping, a2 vmax^alpha fixed): secant steps with the slope kept there
    slopes = sorted((1.0, 1.0 / a))
    t_short = case.shock.end + 0.3 + 1.0 / case.f2
    log_a2 = math.log(a2_for(case.shock.v0))
    previous: tuple[float, float] | None = None
    for _ in range(10):
        vmax = peak_stroke_velocity(integrate(case, math.exp(log_a2), t_short), t_short)
        miss = log_a2 - math.log(a2_for(vmax))  # ln(zeta2 reached / target)
        if abs(miss) < CALIBRATION_TOL:
            break
        slope = 1.0
        if previous is not None and log_a2 != previous[0]:
            slope = (miss - previous[1]) / (log_a2 - previous[0])
        previous = (log_a2, miss)
        log_a2 -= miss / min(max(slope, slopes[0]), slopes[1])
    a2 = math.exp(log_a2)
    n = round(DURATION * FS)
    states = integrate(case, a2, DURATION)
    gear, fuselage = sensor_samples(case, states, n)
    return Landing(case, gear + G, fuselage + G, a2 / M, w2 * w2, peak_stroke_velocity(states, DURATION))


def sensor_samples(case: Case, states: Callable[[np.ndarray], np.ndarray], n: int) -> tuple[np.ndarray, np.ndarray]:
    """The gear and fuselage accelerometers' ``n`` samples at ``FS``: ``x1''`` and ``x2''``. [m/s^2]

    An integrating sampler (an IMU's delta-velocity output): each sample is the mean acceleration over
    the interval of ``1 / FS`` centred on its time, exactly, from the solution's velocities. Its boxcar
    is the anti-aliasing filter: no transient faster than the grid (a light gear on a stiff damper) is
    lost from the integrals, and nothing reaches the samples before contact (a zero-phase FIR rings
    ahead of the impact into the rest samples that give the sensors' offset).
    """
    edges = (np.arange(n + 1) - 0.5) / FS
    _, qd, _, yd = states(np.maximum(edges, 0.0))  # at rest before the record
    x1d = qd + case.shock.velocity(edges)  # absolute velocities: x1' = q' + x0', x2' = y' + x1'
    x2d = yd + x1d
    return np.diff(x1d) * FS, np.diff(x2d) * FS


# -- the design ---------------------------------------------------------------------------------------
#: The ranges of issue acceptance point 1 (the ends are the corners). [-], [Hz], [Hz], [-], [-]
RANGES = {"mu": (3.0, 60.0), "f1": (5.0, 30.0), "f2": (0.8, 4.0), "zeta2": (0.03, 1.5), "alpha": (0.5, 2.5)}
#: Sink rate (a soft to a limit landing: the airframes' limits are 2-3 m/s) and shock widths drawn for
#: each case. [m/s], [s]
V0_RANGE = (0.5, 3.0)
WIDTHS = {"gauss": (0.01, 0.03), "halfsine": (0.04, 0.12), "gamma": (0.005, 0.02)}
SHAPES = ("gauss", "halfsine", "gamma")
#: Tire damping ratio range. [-]
ZETA1_RANGE = (0.02, 0.15)
#: The mid case the one-at-a-time corners start from.
CENTRE = {"mu": 10.0, "f1": 12.0, "f2": 1.5, "zeta2": 0.3, "alpha": 1.0}
#: Interior cases (Latin hypercube, log-uniform in mu, f1, f2 and zeta2, uniform in alpha). [-]
N_INTERIOR = 50
DESIGN_SEED = 20240611
#: Index range of the factorial corners with zeta2 at 1.5 in ``design()`` (its last eight). [-]
HEAVY_CORNERS = range(18, 26)


def strut_softer_than_tire(p: dict[str, float]) -> bool:
    """``k2 <= k1``, i.e. ``mu (f2 / f1)^2 <= 1``: a strut stiffer than its tire barely strokes (the tire
    takes the landing), so there is no damper to identify (a real gear's tire is the stiffer)."""
    return p["mu"] * (p["f2"] / p["f1"]) ** 2 <= 1.0 + 1e-12  # (rounding on the boundary)


def stroke_resolved(p: dict[str, float]) -> bool:
    """The stroke's damping rate ``2 zeta2 omega2 (1 + mu)`` (the equivalent damper on the two masses'
    reduced mass) is at most ``pi FS / 2`` (314 1/s at 200 Hz): a faster stroke transient, and its peak
    velocity, lie between two samples (a light gear locked to the fuselage by a heavy damper)."""
    return 2.0 * p["zeta2"] * 2.0 * math.pi * p["f2"] * (1.0 + p["mu"]) <= math.pi * FS / 2.0 * (1.0 + 1e-12)


def physical(p: dict[str, float]) -> dict[str, float]:
    """The nearest strut to ``p`` that passes both: the tire frequency raised (at its 30 Hz end, the
    mass ratio lowered) until the strut is softer than the tire, then the mass ratio lowered until the
    stroke is resolved."""
    q = dict(p)
    if not strut_softer_than_tire(q):
        q["f1"] = min(RANGES["f1"][1], q["f2"] * math.sqrt(q["mu"]))
        q["mu"] = min(q["mu"], (q["f1"] / q["f2"]) ** 2)
    if not stroke_resolved(q):
        q["mu"] = math.pi * FS / 2.0 / (2.0 * q["zeta2"] * 2.0 * math.pi * q["f2"]) - 1.0
    return q


def interior_point(x: dict[str, float]) -> dict[str, float]:
    """A physical strut from unit coordinates ``x``: mu and f2 log-uniform over their ranges (mu capped
    where even a 30 Hz tire would be softer than the strut), f1 log-uniform over the tires stiffer than
    the strut, zeta2 log-uniform up to the resolved damping rate, alpha uniform."""

    def log_between(lo: float, hi: float, t: float) -> float:
        return lo * (hi / lo) ** t

    p = {"f2": log_between(*RANGES["f2"], x["f2"]), "alpha": RANGES["alpha"][0] + x["alpha"] * np.ptp(RANGES["alpha"])}
    p["mu"] = min(log_between(*RANGES["mu"], x["mu"]), (RANGES["f1"][1] / p["f2"]) ** 2)
    p["f1"] = log_between(max(RANGES["f1"][0], p["f2"] * math.sqrt(p["mu"])), RANGES["f1"][1], x["f1"])
    zeta_cap = math.pi * FS / 2.0 / (2.0 * 2.0 * math.pi * p["f2"] * (1.0 + p["mu"]))
    p["zeta2"] = log_between(RANGES["zeta2"][0], min(RANGES["zeta2"][1], zeta_cap), x["zeta2"])
    return p


def design() -> list[Case]:
    """Seeded cases: the ten one-at-a-time corners (each range's two ends, the rest at ``CENTRE``), the
    16 cases of a 2^(5-1) fractional factorial on the five ranges' ends (all ends combined, resolution V:
    ``alpha``'s end is the product of the other four signs), each moved to the nearest physical strut
    (:func:`physical`: 1 of the 10 and 8 of the 16 move), and ``N_INTERIOR`` Latin-hypercube cases mapped onto physical struts
    (:func:`interior_point`). Shocks cycle
    through the three shapes with a sink rate and width drawn from ``V0_RANGE`` and ``WIDTHS``."""
    rng = np.random.default_rng(DESIGN_SEED)
    names = list(RANGES)
    points: list[dict[str, float]] = []
    for name in names:
        for end in RANGES[name]:
            points.append(physical({**CENTRE, name: end}))
    for k in range(16):
        signs = [1 if (k >> j) & 1 else -1 for j in range(4)]
        signs.append(int(np.prod(signs)))
        points.append(physical({n: RANGES[n][(s + 1) // 2] for n, s in zip(names, signs)}))
    strata = np.array([rng.permutation(N_INTERIOR) for _ in names]).T  # (case, parameter)
    u = (strata + rng.uniform(size=strata.shape)) / N_INTERIOR
    for x in u:
        points.append(interior_point(dict(zip(names, x))))
    cases = []
    for i, p in enumerate(points):
        shape = SHAPES[i % len(SHAPES)]
        w_lo, w_hi = WIDTHS[shape]
        shock = Shock(shape, float(rng.uniform(*V0_RANGE)), float(rng.uniform(w_lo, w_hi)))
        cases.append(Case(p["mu"], p["f1"], p["f2"], float(rng.uniform(*ZETA1_RANGE)), p["zeta2"], p["alpha"], shock))
    return cases


# -- the fits -----------------------------------------------------------------------------------------
#: The issue's sensor noise: white Gaussian on both records. [m/s^2]
NOISE = 0.05
NOISE_SEED = 7
#: The nominal suspension frequency given to the fit (the band's centre) is the truth times a seeded
#: factor log-uniform in [0.8, 1.25]: a strut's own frequency is what is being measured. [-]
NOMINAL_SPREAD = 1.25
#: Rest samples before contact given to the fit (the record starts PRE before contact). [-]
REST = round(PRE * FS)
#: Issue acceptance point 1. [-], [-], [-]
ZETA_TOL = {False: 0.02, True: 0.04}
FREQUENCY_TOL = 0.02
#: A two-sided normal interval holding 90 % is +-1.645 sigma: "the reported standard error covers the
#: true error in 90 % of the noisy cases" is |error| <= 1.645 sigma in 90 % of them (a 1-sigma
#: interval covers only 68 % of normal errors). [-]
Z90 = 1.645
#: Issue 27, acceptance 3: that coverage bounded on both sides, below 85 % too narrow, above 97 % too
#: wide (1.4 times the right width covers 98 %). [-]
COVERAGE_BOUNDS = (0.85, 0.97)
#: Noise seeds of the coverage test, held out: the noise propagation and its level
#: (``identify_restoring._noise_covariance``, ``identify_covariance.low_frequency_variance``) were
#: checked on NOISE_SEED's draws. Pooled, 2 x 76 noisy cases: the binomial spread of a true 90 % is
#: 2.4 %, so a right sigma passes with 2 and 3 spreads to spare. [-]
COVERAGE_SEEDS = (101, 202)


@dataclass(frozen=True)
class Fit:
    """One landing's identification against its truth."""

    index: int
    noisy: bool
    alpha_given: bool
    landing: Landing
    result: identify.Identification

    @property
    def zeta_error(self) -> float:
        return self.result.zeta2 - self.landing.zeta2

    @property
    def frequency_error(self) -> float:
        """Relative. [-]"""
        return self.result.frequency / self.landing.frequency - 1.0

    def label(self) -> str:
        c = self.landing.case
        return (
            f"#{self.index} mu {c.mu:.1f} f1 {c.f1:.1f} f2 {c.f2:.2f} zeta2 {self.landing.zeta2:.3f} alpha {c.alpha:.2f} "
            f"{c.shock.shape} V0 {c.shock.v0:.2f}: zeta2 {self.result.zeta2:.4f} +- {self.result.zeta2_sigma:.4f}, "
            f"f {self.result.frequency:.4f} +- {self.result.frequency_sigma:.4f} Hz ({self.landing.frequency:.4f})"
        )


@pytest.fixture(scope="module")
def landings() -> list[Landing]:
    """Every case of ``design()`` simulated once (about 20 s), shared by the noise-free and noisy fits."""
    return [simulate_landing(c) for c in design()]


@pytest.fixture(scope="module")
def fits(landings: list[Landing]) -> list[Fit]:
    """Each landing identified noise-free and with ``NOISE`` (seeded per case), alpha given and searched."""
    rng = np.random.default_rng(NOISE_SEED)
    out = []
    for i, landing in enumerate(landings):
        fc = landing.frequency * NOMINAL_SPREAD ** rng.uniform(-1.0, 1.0)
        noise = rng.normal(0.0, NOISE, (2, landing.gear.size))
        for noisy in (False, True):
            gear = landing.gear + noise[0] * noisy
            fuselage = landing.fuselage + noise[1] * noisy
            for alpha in (landing.case.alpha, None):
                result = identify.identify(gear, fuselage, FS, fc, alpha=alpha, rest_samples=REST)
                assert result.identified, (i, noisy, alpha, result.reason)
                out.append(Fit(i, noisy, alpha is not None, landing, result))
    return out


def pick(fits: list[Fit], *, noisy: bool, alpha_given: bool = True) -> list[Fit]:
    """The fits of one kind."""
    return [f for f in fits if f.noisy == noisy and f.alpha_given == alpha_given]


# -- the simulator and the design ---------------------------------------------------------------------
def test_design_reaches_every_corner(landings: list[Landing]) -> None:
    cases = [x.case for x in landings]
    assert len(cases) == 10 + 16 + N_INTERIOR
    for name, (lo, hi) in RANGES.items():
        values = [getattr(c, name) for c in cases]
        # every range's two ends are cases (the one-at-a-time corners), nothing outside
        assert min(values) == pytest.approx(lo, rel=1e-12) and max(values) == pytest.approx(hi, rel=1e-12), name
    # the true zeta2 (eq. 8 at the simulated peak) reaches both ends within the damper tuning's 1 %
    true = [x.zeta2 for x in landings]
    assert min(true) == pytest.approx(RANGES["zeta2"][0], rel=CALIBRATION_TOL)
    assert max(true) == pytest.approx(RANGES["zeta2"][1], rel=CALIBRATION_TOL)
    assert {c.shock.shape for c in cases} == set(SHAPES)
    for c in cases:
        p = {"mu": c.mu, "f1": c.f1, "f2": c.f2, "zeta2": c.zeta2}
        assert strut_softer_than_tire(p) and stroke_resolved(p), c


def test_simulator_converged_and_agrees_with_a_linear_solution(landings: list[Landing]) -> None:
    """Two stiff power-law cases (alpha = 0.5) integrated 100 times tighter give the same records, and a
    linear strut's records match scipy.signal.lsim of the same equations (a second integrator)."""
    from scipy import signal

    for i in (8, 12):
        x = landings[i]
        assert x.case.alpha == 0.5
        tight = integrate(x.case, x.damping_per_mass * SPRUNG_MASS, DURATION, rtol=RTOL / 100.0)
        gear, fuselage = sensor_samples(x.case, tight, x.gear.size)
        # RTOL's error on the records, measured 1e-5 of their peak; 1e-4 leaves room
        assert np.max(np.abs(gear + G - x.gear)) <= 1e-4 * np.max(np.abs(gear)), i
        assert np.max(np.abs(fuselage + G - x.fuselage)) <= 1e-4 * np.max(np.abs(fuselage)), i
    x = next(x for x in landings if x.case.alpha == 1.0)
    c, M = x.case, SPRUNG_MASS
    m = M / c.mu
    w1 = 2 * math.pi * c.f1
    k1, c1, c2, k2 = m * w1**2, 2 * c.zeta1 * m * w1, x.damping_per_mass * M, x.omega2_squared * M
    # state (q, q', y, y'), input x0''; outputs x1'' and x2''
    A = np.array(
        [[0, 1, 0, 0], [-k1 / m, -c1 / m, k2 / m, c2 / m], [0, 0, 0, 1], [k1 / m, c1 / m, -k2 / M - k2 / m, -c2 / M - c2 / m]]
    )
    B = np.array([[0.0], [-1.0], [0.0], [0.0]])
    C = np.array([[-k1 / m, -c1 / m, k2 / m, c2 / m], [0, 0, -k2 / M, -c2 / M]])
    k = 20  # fine steps per sample interval
    fine = (np.arange(x.gear.size * k + 1) - k // 2) / (FS * k)  # the intervals' edges and inner points
    _, y, _ = signal.lsim((A, B, C, np.zeros((2, 1))), c.shock.acceleration(fine), fine - fine[0])
    # the records are interval means: the trapezoid mean of the fine solution over each interval
    area = np.concatenate([np.zeros((1, 2)), np.cumsum(0.5 * (y[1:] + y[:-1]), axis=0)])
    means = (area[k::k] - area[:-k:k]).T / k
    scale = np.max(np.abs(means), axis=1)
    # lsim's linear interpolation of the input at 4 kHz and the window edges: 1 % of the peak
    assert np.max(np.abs(means[0] - (x.gear - G))) <= 0.01 * scale[0]
    assert np.max(np.abs(means[1] - (x.fuselage - G))) <= 0.01 * scale[1]


# -- issue acceptance point 1 -------------------------------------------------------------------------
@pytest.mark.parametrize("noisy", [False, True], ids=["noise-free", "noisy"])
def test_zeta2_and_frequency_within_the_issue_limits(fits: list[Fit], noisy: bool) -> None:
    """Every case of the design, the zeta2 = 1.5 corners included."""
    chosen = pick(fits, noisy=noisy)
    assert len(chosen) == len(design())
    bad = [f.label() for f in chosen if not abs(f.zeta_error) <= ZETA_TOL[noisy]]
    assert not bad, f"zeta2 beyond {ZETA_TOL[noisy]} in {len(bad)} of {len(chosen)}: {bad[:6]}"
    bad = [f.label() for f in chosen if not abs(f.frequency_error) <= FREQUENCY_TOL]
    assert not bad, f"frequency beyond {FREQUENCY_TOL:.0%} in {len(bad)} of {len(chosen)}: {bad[:6]}"


def test_heavy_damping_is_handed_to_the_simulation(fits: list[Fit]) -> None:
    """The zeta2 = 1.5 corners are fitted by the simulation, with the noise and without; a strut the
    equation-error fit reads below critical damping never is (the handover's rule, ``HEAVY_DAMPING``)."""
    for f in fits:
        if f.index in HEAVY_CORNERS:
            assert f.result.method == "simulation", f.label()
        if f.landing.zeta2 < 0.5 * identify.HEAVY_DAMPING:
            assert f.result.method == "equation error", f.label()


@pytest.fixture(scope="module")
def held_out(landings: list[Landing]) -> list[Fit]:
    """Every landing with ``NOISE`` drawn from each of ``COVERAGE_SEEDS`` (nominal frequency spread as in
    :func:`fits`), the airframe's exponent given."""
    out = []
    for seed in COVERAGE_SEEDS:
        rng = np.random.default_rng(seed)
        for i, landing in enumerate(landings):
            fc = landing.frequency * NOMINAL_SPREAD ** rng.uniform(-1.0, 1.0)
            noise = rng.normal(0.0, NOISE, (2, landing.gear.size))
            gear, fuselage = landing.gear + noise[0], landing.fuselage + noise[1]
            result = identify.identify(gear, fuselage, FS, fc, alpha=landing.case.alpha, rest_samples=REST)
            assert result.identified, (seed, i, result.reason)
            out.append(Fit(i, True, True, landing, result))
    return out


def test_standard_errors_cover_the_true_errors(held_out: list[Fit]) -> None:
    """Over every noisy case of the held-out seeds: inside 85-97 % (COVERAGE_BOUNDS)."""
    assert len(held_out) == len(COVERAGE_SEEDS) * len(design())
    low, high = COVERAGE_BOUNDS
    for name, error, sigma in [
        ("zeta2", lambda f: f.zeta_error, lambda f: f.result.zeta2_sigma),
        ("frequency", lambda f: f.result.frequency - f.landing.frequency, lambda f: f.result.frequency_sigma),
    ]:
        covered = [abs(error(f)) <= Z90 * sigma(f) for f in held_out]
        misses = [f.label() for f, ok in zip(held_out, covered) if not ok]
        share = float(np.mean(covered))
        print(f"{name} coverage {share:.3f} of {len(held_out)} noisy cases (seeds {COVERAGE_SEEDS})")
        assert low <= share <= high, f"{name}: {share:.3f} within 1.645 sigma; misses {misses[:6]}"


def test_free_search_recovers_alpha(fits: list[Fit]) -> None:
    """The exponent searched (``alpha=None``) over every case of the design.

    Tolerances from the measured errors: noise-free the worst is 0.009, so 0.02; with the noise, 90 %
    of the cases are within 0.033 and the worst is 0.23, on lightly damped (zeta2 0.03) factorial
    corners, whose records hold little of the damper's law, so 0.05 for 90 % and 0.3 for all.
    """
    quiet = pick(fits, noisy=False, alpha_given=False)
    bad = [(f.label(), round(f.result.alpha, 4)) for f in quiet if abs(f.result.alpha - f.landing.case.alpha) > 0.02]
    assert not bad, bad
    noisy = pick(fits, noisy=True, alpha_given=False)
    errors = np.array([abs(f.result.alpha - f.landing.case.alpha) for f in noisy])
    assert np.percentile(errors, 90) <= 0.05 and errors.max() <= 0.3, np.sort(errors)[-8:]


# -- invariants and bad input -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def one(landings: list[Landing]) -> tuple[Landing, np.ndarray, np.ndarray]:
    """A nonlinear landing (alpha = 2.5, the one-at-a-time corner) with the issue's noise."""
    x = landings[9]
    assert x.case.alpha == 2.5
    rng = np.random.default_rng(NOISE_SEED)
    return x, x.gear + rng.normal(0.0, NOISE, x.gear.size), x.fuselage + rng.normal(0.0, NOISE, x.gear.size)


@settings(max_examples=12)
@given(scale=st.floats(0.01, 100.0))
def test_scaling_both_records_changes_nothing(one: tuple[Landing, np.ndarray, np.ndarray], scale: float) -> None:
    x, gear, fuselage = one
    ref = identify.identify(gear, fuselage, FS, x.frequency, alpha=x.case.alpha, rest_samples=REST)
    got = identify.identify(scale * gear, scale * fuselage, FS, x.frequency, alpha=x.case.alpha, rest_samples=REST)
    # zeta2 and the frequency are ratios of the records: a scale cancels to rounding (measured 1e-13)
    for name in ("zeta2", "frequency", "zeta2_sigma", "frequency_sigma"):
        assert getattr(got, name) == pytest.approx(getattr(ref, name), rel=1e-9), name


@pytest.mark.parametrize("rest", [REST, 0], ids=["rest samples", "no rest samples"])
def test_constant_offsets_change_nothing(one: tuple[Landing, np.ndarray, np.ndarray], rest: int) -> None:
    """Different biases on the two sensors: their difference is read off the rest samples (or, with
    none, off the record's end, where the strut is still) and the fuselage's falls out of the band."""
    x, gear, fuselage = one
    ref = identify.identify(gear, fuselage, FS, x.frequency, alpha=x.case.alpha, rest_samples=rest)
    got = identify.identify(gear + 0.3, fuselage - 0.2, FS, x.frequency, alpha=x.case.alpha, rest_samples=rest)
    # both offset estimates are linear in the records, so a constant cancels to rounding (measured
    # 1e-14); 1e-9 of zeta2 leaves room for the platform's arithmetic
    assert abs(got.zeta2 - ref.zeta2) <= 1e-9 * ref.zeta2
    assert got.frequency == pytest.approx(ref.frequency, rel=1e-9)


def test_bad_input_is_refused(one: tuple[Landing, np.ndarray, np.ndarray]) -> None:
    x, gear, fuselage = one
    holed = gear.copy()
    holed[100] = math.nan
    with pytest.raises(SignalError):
        identify.identify(holed, fuselage, FS, x.frequency)
    with pytest.raises(SignalError):
        identify.identify(gear[:-1], fuselage, FS, x.frequency)
    for fs in (0.0, -200.0, math.nan):
        with pytest.raises(ParameterError):
            identify.identify(gear, fuselage, fs, x.frequency)
    with pytest.raises(ParameterError):
        identify.identify(gear, fuselage, FS, 0.0)
    with pytest.raises(ParameterError):
        identify.identify(gear, fuselage, FS, x.frequency, alpha=0.0)


def test_a_record_without_motion_is_not_identified() -> None:
    still = np.full(round(DURATION * FS), G)
    got = identify.identify(still, still.copy(), FS, 1.5, rest_samples=REST)
    assert not got.identified and "did not move" in (got.reason or "")
    short = identify.identify(still[:10], still[:10], FS, 1.5)
    assert not short.identified and "too short" in (short.reason or "")
