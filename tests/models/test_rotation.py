"""Tests of the rotation laws (insdesign.models.rotation): kinematics, periodicity, steady
states against independent ODE integrations, the compiled kernels against closed forms
and independent evaluations, rejection of bad parameters, and the law registry."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from insdesign.api import load_design
from insdesign.core.errors import DesignError
from insdesign.core.frames import rot, skew
from insdesign.design.law_keys import AXIS, PERIOD
from insdesign.design.schema import POSITIVE, quantity
from insdesign.models.rotation import (
    SCHEMES,
    C_bs_from_angles,
    Continuous,
    Indexing,
    LaggedReversing,
    NoRotation,
    Reversing,
    RotationLaw,
    Sinusoidal,
    Tabulated,
    TrapezoidalReversing,
    law_from_design,
    register_law,
    scheme_positions,
)

D = math.pi / 180.0


def _tab():
    t = np.linspace(0.0, 90.0, 19)
    return Tabulated(t, 2.0 * np.sin(2 * np.pi * t / 90.0) + 0.3 * np.cos(4 * np.pi * t / 90.0))


def _tab2():
    t = np.linspace(0.0, 60.0, 25)
    y = np.stack([np.sin(2 * np.pi * t / 60), 0.5 * np.sin(4 * np.pi * t / 60)], axis=1)
    return Tabulated(t, y, axes=("z", "x"))


LAWS = {
    "none": lambda: NoRotation(),
    "continuous": lambda: Continuous(6 * D),
    "continuous-x": lambda: Continuous(-4 * D, axis="x"),
    "reversing": lambda: Reversing(6 * D, 360 * D),
    "lagged-angle": lambda: LaggedReversing(6 * D, 360 * D, 10.0),
    "lagged-timer": lambda: LaggedReversing(6 * D, 360 * D, 10.0, "timer", 60.0),
    "trapezoidal": lambda: TrapezoidalReversing(6 * D, 360 * D, 1.0 * D),
    "trapezoidal-triangular": lambda: TrapezoidalReversing(20 * D, 30 * D, 2.0 * D),
    "sinusoidal": lambda: Sinusoidal(137.79 * D, 120.0),
    **{f"indexing-{s}": (lambda s=s: Indexing(scheme_positions(s, 20.0, 4.0), s))
       for s in SCHEMES},
    "tabulated": _tab,
    "tabulated-2axis": _tab2,
}


@pytest.fixture(params=list(LAWS), ids=list(LAWS))
def law(request):
    return LAWS[request.param]()


def _step(law, frac=1e-4):
    """A finite-difference step: a small fraction of the shortest smooth piece."""
    if not math.isfinite(law.period):
        return frac * 100.0
    gaps = np.diff(np.unique(law.breakpoints()))
    return frac * float(gaps[gaps > 0].min())


def _away_from_breakpoints(law, t, margin):
    if not math.isfinite(law.period):
        return np.ones(t.shape, bool)
    tau = np.mod(t, law.period)
    bp = np.asarray(law.breakpoints())
    d = np.min(np.abs(tau[:, None] - bp[None, :]), axis=1)
    return d > margin


def test_shapes_and_vectorisation(law):
    t = np.linspace(0.0, 500.0, 12).reshape(3, 4)
    a, r, c = law.evaluate(t)
    n = len(law.axes)
    assert a.shape == r.shape == c.shape == (n, 3, 4)
    # element-wise evaluation gives the same numbers
    for i, ti in enumerate(t.ravel()):
        ai = law.angles(ti)
        assert ai.shape == (n,)
        np.testing.assert_allclose(ai, a.reshape(n, -1)[:, i], rtol=0, atol=1e-12)
    assert law.C_bs(t).shape == (3, 4, 3, 3)
    assert law.omega_bs_s(t).shape == (3, 4, 3)
    assert isinstance(law.describe(), str) and law.describe()


def test_finite_differences(law):
    """rate = d angle / dt and acceleration = d rate / dt, away from the breakpoints."""
    P = law.period if math.isfinite(law.period) else 100.0
    t = np.linspace(0.013 * P, 2.3 * P, 4001)
    h = _step(law)
    ok = _away_from_breakpoints(law, t, 3 * h)
    t = t[ok]
    a_p, r_p, _ = law.evaluate(t + h)
    a_m, r_m, _ = law.evaluate(t - h)
    _, r, c = law.evaluate(t)
    scale_r = max(np.abs(r).max(), 1e-3)
    scale_c = max(np.abs(c).max(), 1e-5)
    np.testing.assert_allclose((a_p - a_m) / (2 * h), r, rtol=0, atol=1e-6 * scale_r + 1e-12)
    np.testing.assert_allclose((r_p - r_m) / (2 * h), c, rtol=0, atol=1e-5 * scale_c + 1e-12)


def test_periodic(law):
    if math.isfinite(law.period):
        t = np.linspace(0.0, law.period, 333)
        np.testing.assert_allclose(law.C_bs(t + 3 * law.period), law.C_bs(t), atol=1e-9)
        np.testing.assert_allclose(law.rates(t + law.period), law.rates(t), atol=1e-9)
    else:                                              # 'none': the block never moves
        a, r, c = law.evaluate(np.linspace(-1e4, 1e4, 333))
        assert not (a.any() or r.any() or c.any())
        np.testing.assert_array_equal(law.C_bs(np.array([-7.0, 3.0])), [np.eye(3)] * 2)


def test_swing_bounds_the_angle(law):
    sw = law.swing()
    assert sw.shape == (len(law.axes), 2)
    P = law.period if math.isfinite(law.period) else 1.0
    a = law.angles(np.linspace(0.0, P, 50001))
    if np.all(np.isfinite(sw)):
        assert np.all(a.min(axis=1) >= sw[:, 0] - 1e-9)
        assert np.all(a.max(axis=1) <= sw[:, 1] + 1e-9)
        # and the bounds are reached (to the grid's resolution)
        span = np.maximum(sw[:, 1] - sw[:, 0], 1e-9)
        assert np.all(a.min(axis=1) - sw[:, 0] < 1e-4 * span + 1e-12)
        assert np.all(sw[:, 1] - a.max(axis=1) < 1e-4 * span + 1e-12)


def test_C_bs_equals_the_frames_product(law):
    """The written-out C_bs equals R_x(outer) @ R_z(inner) from insdesign.core.frames."""
    P = law.period if math.isfinite(law.period) else 10.0
    t = np.linspace(-P, 2 * P, 301).reshape(7, 43)
    inner, outer = law.inner_outer(t)
    ref = rot("z", inner) if outer is None else rot("x", outer) @ rot("z", inner)
    np.testing.assert_allclose(law.C_bs(t), ref, rtol=0, atol=1e-15)


def test_omega_bs_s_matches_dcm_derivative(law):
    """C_bs^T dC_bs/dt = [omega_bs_s x], an independent path through the DCMs."""
    P = law.period if math.isfinite(law.period) else 10.0
    t = np.linspace(0.01 * P, 0.99 * P, 997)
    h = _step(law, 1e-5)
    t = t[_away_from_breakpoints(law, t, 3 * h)]
    dC = (law.C_bs(t + h) - law.C_bs(t - h)) / (2 * h)
    W = np.swapaxes(law.C_bs(t), -1, -2) @ dC
    scale = max(np.abs(W).max(), 1e-6)
    np.testing.assert_allclose(W, skew(law.omega_bs_s(t)), atol=1e-6 * scale)


# ------------------------------------------------------------------ closed forms per law

def test_reversing_is_a_triangle():
    law = Reversing(6 * D, 360 * D)
    assert law.period == pytest.approx(120.0)
    np.testing.assert_allclose(law.angles([0, 30, 60, 90, 120])[0] / D,
                               [0, 180, 360, 180, 0], atol=1e-9)
    np.testing.assert_allclose(law.rates([10, 70])[0] / D, [6, -6])
    assert law.impulsive


def test_lagged_steady_state_against_ode_with_angle_trigger():
    """Integrate phi'' = (c - phi') / tau from rest, reversing c at the angle limits;
    after a few cycles the reversal interval and the rate at reversal match the law."""
    w, tau, S = 6 * D, 10.0, 360 * D
    law = LaggedReversing(w, S, tau)
    y, c, t0, times, rates = np.array([0.0, 0.0]), 1.0, 0.0, [], []
    for _ in range(12):
        lim = S if c > 0 else 0.0
        ev = lambda t, y, lim=lim: y[0] - lim
        ev.terminal, ev.direction = True, (1 if c > 0 else -1)
        sol = solve_ivp(lambda t, y, c=c: [y[1], (c * w - y[1]) / tau], (t0, t0 + 1e4), y,
                        events=ev, rtol=1e-11, atol=1e-13)
        t0, y = sol.t_events[0][0], sol.y_events[0][0]
        times.append(t0)
        rates.append(y[1])
        c = -c
    assert np.diff(times)[-1] == pytest.approx(law.half, rel=1e-8)
    assert abs(rates[-1]) == pytest.approx(law.rho, rel=1e-8)
    assert law.rho == pytest.approx(w * math.tanh(law.half / (2 * tau)), rel=1e-14)
    # the law's own reversals are at 0 and sweep
    np.testing.assert_allclose(law.angles([0.0, law.half, 2 * law.half])[0], [0, S, 0],
                               atol=1e-9)
    # overshoot: the block runs past the limits while the rate decays through zero
    sw = law.swing()[0]
    assert sw[0] < 0 and sw[1] > S
    assert "angle limits" in law.describe()


def test_lagged_timer_steady_state_from_rest():
    """A timer reversal from rest at 0 settles to reversals at rho*tau and rho*tau+Delta."""
    w, tau, T = 6 * D, 10.0, 60.0
    law = LaggedReversing(w, 360 * D, tau, "timer", T)
    y, c = np.array([0.0, 0.0]), 1.0
    for n in range(40):
        sol = solve_ivp(lambda t, y, c=c: [y[1], (c * w - y[1]) / tau], (0, T), y,
                        rtol=1e-12, atol=1e-14)
        y = sol.y[:, -1]
        c = -c
    # 40 half-cycles: back at a lower reversal
    assert y[0] == pytest.approx(law.low, abs=1e-7)
    assert law.low == pytest.approx(law.rho * tau)
    assert y[1] == pytest.approx(-law.rho, rel=1e-8)
    a = law.angles([0.0, T])[0]
    np.testing.assert_allclose(a, [law.low, law.low + law.delta], atol=1e-12)
    assert "timer" in law.describe()


def test_lagged_tends_to_ideal_as_tau_vanishes():
    fast = LaggedReversing(6 * D, 360 * D, 1e-3)
    ideal = Reversing(6 * D, 360 * D)
    assert fast.period == pytest.approx(ideal.period, rel=1e-4)
    t = np.linspace(1, 119, 50)
    # each reversal costs 2 tau of time (2 rate tau of angle); 4 rate tau after one
    np.testing.assert_allclose(fast.angles(t), ideal.angles(t), atol=5 * 6 * D * 1e-3)


def test_trapezoidal_profile():
    law = TrapezoidalReversing(6 * D, 360 * D, 1.0 * D)
    _, r, c = law.evaluate(np.linspace(0, law.period, 10001))
    assert np.abs(r).max() == pytest.approx(6 * D)
    assert np.abs(c).max() == pytest.approx(1.0 * D)
    assert law.period == pytest.approx(2 * (360 / 6 + 6 / 1.0))
    tri = TrapezoidalReversing(20 * D, 30 * D, 2 * D)     # never reaches the cruise rate
    assert tri.peak == pytest.approx(math.sqrt(2 * D * 30 * D))
    assert tri.half == pytest.approx(2 * math.sqrt(30 / 2.0))


def test_indexing_positions_and_smooth_turns():
    law = Indexing(scheme_positions("4-position", 50.0, 5.0), "4-position")
    assert law.period == pytest.approx(220.0)
    dwell_mid = np.array([30.0, 85.0, 140.0, 195.0])
    np.testing.assert_allclose(law.angles(dwell_mid)[0] / D, [180, 270, 90, 0], atol=1e-9)
    np.testing.assert_allclose(law.rates(dwell_mid)[0], 0.0, atol=0)
    # the cycloidal profile: peak rate 2 angle / T_r, peak acceleration 2 pi angle / T_r^2
    _, r, c = law.evaluate(np.linspace(0, 5.0, 20001))
    assert np.abs(r).max() == pytest.approx(2 * math.pi / 5.0, rel=1e-6)
    assert np.abs(c).max() == pytest.approx(2 * math.pi * math.pi / 25.0, rel=1e-6)
    # rate and acceleration are zero at the start and end of each turn
    _, r0, c0 = law.evaluate(np.array([0.0, 5.0, 55.0]))
    np.testing.assert_allclose(np.r_[r0[0], c0[0]], 0.0, atol=1e-12)


def test_sixteen_position_visits_both_axes():
    law = Indexing(scheme_positions("16-position", 10.0, 2.0), "16-position")
    assert law.axes == ("z", "x") and len(law.positions) == 16
    np.testing.assert_allclose(law.net, 0.0, atol=1e-12)
    # block z points down (outer 180 deg) for half the dwell time
    t_dwell = np.arange(16) * 12.0 + 11.0
    C = law.C_bs(t_dwell)
    assert np.sum(C[:, 2, 2] < -0.99) == 8


def test_indexing_that_keeps_turning_is_periodic_in_attitude():
    law = Indexing([dict(axis="z", angle=90 * D, rotate_time=2.0, dwell=3.0)] * 4)
    assert law.net[0] == pytest.approx(2 * math.pi)
    assert np.all(np.isinf(law.swing()))


def test_tabulated_interpolates_and_is_smooth():
    t = np.linspace(0.0, 120.0, 49)
    phi = 137.79 * D * np.sin(2 * np.pi * t / 120.0)
    law = Tabulated(t, phi)
    np.testing.assert_allclose(law.angles(t)[0], phi, atol=1e-12)
    exact = Sinusoidal(137.79 * D, 120.0)
    tt = np.linspace(0, 240, 3001)
    # periodic cubic spline: O(h^4) in angle
    np.testing.assert_allclose(law.angles(tt), exact.angles(tt), atol=2e-5)
    np.testing.assert_allclose(law.rates(tt), exact.rates(tt), atol=2e-5)
    # without the closing sample, with a period: the same law
    law2 = Tabulated(t[:-1], phi[:-1], period=120.0)
    np.testing.assert_allclose(law2.angles(tt), law.angles(tt), atol=1e-12)


# ------------------------------------------------------------------ bad parameters

@pytest.mark.parametrize("make, key", [
    (lambda: Sinusoidal(1.0, 0.0), "rotation.period"),
    (lambda: Sinusoidal(1.0, -5.0), "rotation.period"),
    (lambda: Sinusoidal(float("nan"), 10.0), "rotation.amplitude"),
    (lambda: Sinusoidal(1.0, float("nan")), "rotation.period"),
    (lambda: Sinusoidal(-1.0, 10.0), "rotation.amplitude"),
    (lambda: Sinusoidal(1.0, 10.0, axis="y"), "rotation.axis"),
    (lambda: Continuous(0.0), "rotation.rate"),
    (lambda: Continuous(float("inf")), "rotation.rate"),
    (lambda: Reversing(-1.0), "rotation.rate"),
    (lambda: Reversing(0.1, 0.0), "rotation.sweep"),
    (lambda: LaggedReversing(0.1, 1.0, 0.0), "rotation.tau"),
    (lambda: LaggedReversing(0.1, 1.0, 10.0, "clock"), "rotation.reversal"),
    (lambda: LaggedReversing(0.1, 1.0, 10.0, "timer", -3.0), "rotation.reversal_interval"),
    (lambda: TrapezoidalReversing(0.1, 1.0, float("nan")), "rotation.acceleration"),
    (lambda: Indexing([]), "rotation.positions"),
    (lambda: Indexing([dict(axis="z", angle=1.0, rotate_time=1.0, dwell=1.0)]),
     "rotation.positions"),
    (lambda: Indexing([dict(axis="z", angle=math.pi, rotate_time=0.0, dwell=1.0),
                       dict(axis="z", angle=-math.pi, rotate_time=1.0, dwell=1.0)]),
     "rotation.positions[0].rotate_time"),
    (lambda: scheme_positions("5-position"), "rotation.scheme"),
    (lambda: Tabulated([0, 1, 1, 2], [0, 1, 2, 0]), "rotation.sample_times"),
    (lambda: Tabulated([0, 1, 2, 3], [0, 1, 2, 3]), "rotation.sample_angles"),
    (lambda: Tabulated([0, 1, 2], [0, np.nan, 0]), "rotation.sample_angles"),
    (lambda: Tabulated([0, 1], [0, 0]), "rotation.sample_times"),
    (lambda: Tabulated([0, 1, 5], [0, 1, 0], period=2.0), "rotation.sample_times"),
], ids=lambda x: x if isinstance(x, str) else "")
def test_bad_parameters_name_the_key(make, key):
    with pytest.raises(DesignError) as exc:
        make()
    assert exc.value.key == key
    assert key in str(exc.value)


# ------------------------------------------------------------------ from a design

UNLIMITED = "turntable.angle_range=unlimited"


@pytest.mark.parametrize("overrides, cls", [
    ([], Sinusoidal),
    (["rotation.law=none"], NoRotation),
    (["rotation.law=continuous", "rotation.rate=6 deg/s", UNLIMITED], Continuous),
    (["rotation.law=reversing", "rotation.rate=6 deg/s", UNLIMITED], Reversing),
    (["rotation.law=reversing", "rotation.rate=6 deg/s", "rotation.sweep=270 deg"],
     Reversing),
    (["rotation.law=lagged-reversing", "rotation.rate=6 deg/s", UNLIMITED], LaggedReversing),
    (["rotation.law=lagged-reversing", "rotation.rate=6 deg/s", "rotation.reversal=timer",
      "rotation.reversal_interval=40 s"], LaggedReversing),
    (["rotation.law=trapezoidal-reversing", "rotation.rate=6 deg/s",
      "rotation.acceleration=2 deg/s^2", "rotation.sweep=180 deg"], TrapezoidalReversing),
    (["rotation.law=indexing"], Indexing),
    (["rotation.law=indexing", "rotation.scheme=16-position", UNLIMITED], Indexing),
    (["rotation.law=indexing",
      'rotation.positions=[{axis="z", angle="180 deg", rotate_time="4 s", dwell="30 s"},'
      ' {axis="z", angle="-180 deg"}]'], Indexing),
    (["rotation.law=tabulated", 'rotation.sample_times=["0 s", "30 s", "60 s", "90 s"]',
      'rotation.sample_angles=["0 deg", "120 deg", "-120 deg", "0 deg"]'], Tabulated),
], ids=lambda x: x.__name__ if isinstance(x, type) else "")
def test_law_from_design(overrides, cls):
    law = law_from_design(load_design(None, overrides))
    assert type(law) is cls


def test_design_parameters_are_forwarded():
    d = load_design(None, ["rotation.law=lagged-reversing", "rotation.rate=5 deg/s",
                           "rotation.tau=4 s", "rotation.sweep=200 deg"])
    law = law_from_design(d)
    assert (law.rate, law.tau, law.sweep) == pytest.approx((5 * D, 4.0, 200 * D))
    d = load_design(None, ["rotation.law=indexing", "rotation.dwell=20 s",
                           "rotation.rotate_time=4 s", "rotation.scheme=8-position",
                           UNLIMITED])
    assert law_from_design(d).period == pytest.approx(8 * 24.0)


@pytest.mark.parametrize("overrides, key, words", [
    (["rotation.law=reversing", "rotation.rate=6 deg/s"], "rotation.sweep",
     ["360 deg", "300 deg", "slip rings"]),
    (["rotation.law=continuous", "rotation.rate=6 deg/s"], "rotation.law",
     ["without end", "unlimited"]),
    (["rotation.amplitude=160 deg"], "rotation.amplitude", ["320 deg", "300 deg"]),
    (["rotation.law=lagged-reversing", "rotation.rate=6 deg/s", "rotation.sweep=290 deg"],
     "rotation.sweep", ["300 deg"]),
    (["rotation.law=indexing", "rotation.scheme=16-position"], "rotation.scheme",
     ["360 deg"]),
    (["rotation.law=tabulated", 'rotation.sample_times=["0 s", "30 s", "60 s"]',
      'rotation.sample_angles=["0 deg", "250 deg", "-100 deg"]', "rotation.period=90 s"],
     "rotation.sample_angles", ["300 deg"]),
    (["rotation.law=indexing",
      'rotation.positions=[{axis="z", angle="90 deg"}]', UNLIMITED], "rotation.positions",
     ["360 deg"]),
])
def test_design_rejections_name_the_key(overrides, key, words):
    with pytest.raises(DesignError) as exc:
        load_design(None, overrides)
    assert exc.value.key == key, str(exc.value)
    for w in words:
        assert w in str(exc.value), str(exc.value)


@pytest.mark.parametrize("override, key", [
    ("rotation.period=0 s", "rotation.period"),
    ("rotation.period=-3 s", "rotation.period"),
    ("rotation.period=nan s", "rotation.period"),
    ("rotation.amplitude=nan deg", "rotation.amplitude"),
])
def test_design_rejects_bad_numbers(override, key):
    with pytest.raises(DesignError) as exc:
        load_design(None, [override])
    assert exc.value.key == key, str(exc.value)


# ------------------------------------------------------------------ property tests

@settings(max_examples=40, deadline=None)
@given(rate=st.floats(0.1, 50.0), sweep=st.floats(5.0, 720.0), tau=st.floats(0.01, 50.0))
def test_lagged_reversal_solves_its_equation(rate, sweep, tau):
    law = LaggedReversing(rate * D, sweep * D, tau)
    # reversals at 0 and sweep, rate continuous through them
    a, r, _ = law.evaluate(np.array([0.0, law.half, law.period]))
    np.testing.assert_allclose(a[0], [0.0, sweep * D, 0.0], atol=1e-9 * max(1, sweep))
    eps = 1e-9 * law.period
    rl = law.rates(np.array([law.half - eps, law.half + eps]))[0]
    assert abs(rl[0] - rl[1]) < 4 * eps * 2 * rate * D / tau + 1e-12
    # between reversals, phi'' = (c - phi') / tau
    t = np.linspace(0.01, 0.99, 37) * law.half
    _, r, c = law.evaluate(t)
    np.testing.assert_allclose(c[0], (rate * D - r[0]) / tau, rtol=1e-9,
                               atol=1e-12 * rate / tau)


@settings(max_examples=40, deadline=None)
@given(amp=st.floats(0.0, 360.0), period=st.floats(1.0, 1e4), t=st.floats(-1e5, 1e5))
def test_sinusoidal_identities(amp, period, t):
    law = Sinusoidal(amp * D, period)
    a, r, c = law.evaluate(np.array([t]))
    w = 2 * math.pi / period
    assert abs(a[0, 0]) <= amp * D + 1e-12
    assert c[0, 0] == pytest.approx(-w * w * a[0, 0], abs=1e-12)
    assert (r[0, 0] / w) ** 2 + a[0, 0] ** 2 == pytest.approx((amp * D) ** 2, abs=1e-9)


def test_C_ns_composes_body_and_table():
    law = Indexing(scheme_positions("16-position", 10.0, 2.0), "16-position")
    t = np.linspace(0, law.period, 41)
    C_nb = C_bs_from_angles(0.3, 0.2) @ C_bs_from_angles(-0.1)
    inner, outer = law.inner_outer(t)
    np.testing.assert_allclose(law.C_ns(t, C_nb), C_nb @ C_bs_from_angles(inner, outer),
                               atol=1e-14)


def test_bad_times_and_attitudes_are_argument_errors():
    from insdesign.core.errors import ArgumentError
    law = Sinusoidal(1.0, 60.0)
    for call in (law.evaluate, law.angles, law.C_bs, law.omega_bs_s, law.inner_outer):
        with pytest.raises(ArgumentError, match=r"^t must be times in s \(numbers or an "
                                                r"array of numbers\), got str 'noon'$"):
            call("noon")
    with pytest.raises(ArgumentError, match=r"^C_nb must have shape \(3, 3\) or \(5, 3, 3\) "
                                            r"\(t\.shape \+ \(3, 3\)\), got \(2, 3, 3\)$"):
        law.C_ns(np.arange(5.0), np.stack([np.eye(3)] * 2))


def test_C_bs_dual_axis_order():
    C = C_bs_from_angles(np.pi / 2, np.pi / 2)
    # inner turn carries block x to body y; the outer turn about body x carries y to z
    np.testing.assert_allclose(C @ [1, 0, 0], [0, 0, 1], atol=1e-15)


# ------------------------------------------------------------------ the compiled kernels
# The lagged, trapezoidal, indexing and tabulated laws have one implementation each, a
# compiled kernel. Each is checked here against an independent path over many periods,
# negative times included (and by the finite-difference and swing tests above).

T_MANY = np.linspace(-3.7, 5.3, 2001)          # in periods


def test_lagged_kernel_against_an_ode_over_several_periods():
    """From the law's own state at t0, integrate phi'' = (c - phi') / tau, with c
    switching at the reversal instants n*half; it stays on the law for three periods."""
    for law in (LaggedReversing(6 * D, 360 * D, 10.0),
                LaggedReversing(4 * D, 200 * D, 3.0, "timer", 45.0)):
        h, w, tau = law.half, law.rate, law.tau
        t0 = -2 * law.period
        a0, r0, _ = law.evaluate(np.array([t0]))
        y, out_t, out_y = np.array([a0[0, 0], r0[0, 0]]), [], []
        for n in range(6):
            c = w if n % 2 == 0 else -w              # up in even half-cycles
            ts = t0 + n * h + np.linspace(0.0, h, 41)
            sol = solve_ivp(lambda t, y, c=c: [y[1], (c - y[1]) / tau], (ts[0], ts[-1]),
                            y, t_eval=ts, rtol=1e-12, atol=1e-14)
            y = sol.y[:, -1]
            out_t.append(sol.t[1:])
            out_y.append(sol.y[:, 1:])
        t, ref = np.concatenate(out_t), np.concatenate(out_y, axis=1)
        ang, rate, acc = law.evaluate(t)
        np.testing.assert_allclose(ang[0], ref[0], atol=1e-8)
        np.testing.assert_allclose(rate[0], ref[1], atol=1e-9)
        up = np.floor(t / h) % 2 == 0
        np.testing.assert_allclose(acc[0], (np.where(up, w, -w) - rate[0]) / tau,
                                   atol=1e-12)


@pytest.mark.parametrize("rate, sweep, acc", [(6, 360, 1.0), (20, 30, 2.0)],
                         ids=["trapezoid", "triangle"])
def test_trapezoid_kernel_closed_form(rate, sweep, acc):
    """Piecewise closed form written from the profile: accelerate, cruise, decelerate."""
    law = TrapezoidalReversing(rate * D, sweep * D, acc * D)
    a, S = acc * D, sweep * D
    v = min(rate * D, math.sqrt(a * S))
    ta, h = v / a, S / v + v / a
    assert law.half == pytest.approx(h, rel=1e-14)
    t = T_MANY * law.period
    k = np.floor(t / h)
    s = t - k * h
    up = k % 2 == 0
    p = np.piecewise(s, [s < ta, s > h - ta],
                     [lambda s: 0.5 * a * s ** 2, lambda s: S - 0.5 * a * (h - s) ** 2,
                      lambda s: 0.5 * a * ta ** 2 + v * (s - ta)])
    q = np.piecewise(s, [s < ta, s > h - ta], [lambda s: a * s, lambda s: a * (h - s), v])
    c = np.piecewise(s, [s < ta, s > h - ta], [a, -a, 0.0])
    ang, r, acc_ = law.evaluate(t)
    np.testing.assert_allclose(ang[0], np.where(up, p, S - p), atol=1e-12)
    np.testing.assert_allclose(r[0], np.where(up, q, -q), atol=1e-14)
    np.testing.assert_allclose(acc_[0], np.where(up, c, -c), atol=0)


def test_indexing_kernel_closed_form_of_each_turn():
    """The cycloidal turn: half the angle at mid-turn with the peak rate 2 angle / T_r and
    no acceleration; at a quarter the peak acceleration 2 pi angle / T_r^2; over a whole
    number of cycles (negative ones too) the block is back at its start."""
    rows = scheme_positions("16-position", 7.0, 3.0)
    law = Indexing(rows, "16-position")
    t0 = np.cumsum([0.0] + [r["rotate_time"] + r["dwell"] for r in rows[:-1]])
    start = np.zeros(2)
    for cyc in (-3, 0, 2):
        pos = start.copy()
        for r, t in zip(rows, t0 + cyc * law.period):
            i = law.axes.index(r["axis"])
            tr, turn = r["rotate_time"], r["angle"]
            a, v, c = law.evaluate(t + np.array([0.0, 0.25, 0.5, 1.0, 1.5]) * tr)
            np.testing.assert_allclose(a[i], pos[i] + turn * np.array(
                [0.0, 0.25 - 1 / (2 * math.pi), 0.5, 1.0, 1.0]), atol=1e-12)
            np.testing.assert_allclose(v[i], turn / tr * np.array([0, 1, 2, 0, 0]),
                                       atol=1e-12)
            np.testing.assert_allclose(c[i], 2 * math.pi * turn / tr ** 2 * np.array(
                [0, 1, 0, 0, 0]), atol=1e-12)
            other = 1 - i
            np.testing.assert_allclose(a[other], pos[other], atol=1e-12)
            np.testing.assert_allclose(np.r_[v[other], c[other]], 0.0, atol=0)
            pos[i] += turn


def test_indexing_kernel_that_keeps_turning_counts_the_cycles():
    law = Indexing([dict(axis="z", angle=90 * D, rotate_time=2.0, dwell=3.0)] * 4)
    t = np.array([-41.0, -1.0, 4.0, 19.0, 104.0])        # all in dwells
    np.testing.assert_allclose(law.angles(t)[0], np.floor(t / 5.0 + 1) * 90 * D,
                               atol=1e-12)


@pytest.mark.parametrize("uniform", [True, False], ids=["uniform-knots", "uneven-knots"])
def test_tabulated_kernel_against_scipy_spline_evaluation(uniform):
    """The kernel's piece search and Horner rule against CubicSpline's own evaluation."""
    from scipy.interpolate import CubicSpline
    P, n = 90.0, 19
    x = np.linspace(0.0, 1.0, n) if uniform else np.sort(np.r_[0.0, 1.0, np.random.default_rng(
        3).uniform(0.02, 0.98, n - 2)])
    t_k = 10.0 + P * x                                     # knots from t = 10 s
    y = np.stack([2.0 * np.sin(2 * np.pi * x) + 0.3 * np.cos(4 * np.pi * x),
                  0.5 * np.sin(6 * np.pi * x)], axis=1)
    y[-1] = y[0]
    law = Tabulated(t_k, y, axes=("z", "x"))
    assert (law._step > 0) == uniform                      # both kernel branches run
    ref = CubicSpline(t_k, y, bc_type="periodic", axis=0)
    t = T_MANY * P
    tau = 10.0 + np.mod(t - 10.0, P)
    for nu, got in enumerate(law.evaluate(t)):
        np.testing.assert_allclose(got, ref(tau, nu).T, rtol=0, atol=1e-11)
    np.testing.assert_allclose(law.angles(t_k)[:, :-1], y[:-1].T, atol=1e-13)


def test_kernels_take_scalars_and_empty_arrays(law):
    a, r, c = law.evaluate(np.array([]))
    assert a.shape == r.shape == c.shape == (len(law.axes), 0)
    assert law.angles(12.5).shape == (len(law.axes),)


# ------------------------------------------------------------------ the registry

def test_registry_holds_every_law_and_the_schema_derives_from_it():
    import insdesign.optimization as optimize
    from insdesign.design import LAW_KEYS, SCHEMA
    from insdesign.models.rotation import LAWS, design_fields, optimizable_laws
    assert list(LAWS) == ["none", "continuous", "reversing", "lagged-reversing",
                          "trapezoidal-reversing", "sinusoidal", "indexing", "tabulated"]
    assert SCHEMA["rotation.law"].choices == tuple(LAWS)
    rot = [k for k in SCHEMA if k.startswith("rotation.")]
    assert rot == list(design_fields())
    assert set(rot) == {"rotation.law", "rotation.heading_isolation"} | {
        f"rotation.{k}" for c in LAWS.values() for k in c.fields}
    for name, cls in LAWS.items():
        assert LAW_KEYS[name].required == cls.required
        assert LAW_KEYS[name].variants == cls.variants
        for k, f in cls.fields.items():
            assert SCHEMA[f"rotation.{k}"] is f            # one Field per key
    assert optimizable_laws() == ("sinusoidal", "continuous", "trapezoidal-reversing",
                                  "indexing")
    assert optimize.FAMILIES == ("sinusoidal", "sinusoidal-dual", "continuous",
                                 "trapezoidal-reversing", "indexing", "indexing-dual")


def test_the_optimisers_families_are_the_laws_variants():
    """A law declares the variants the optimiser tunes (the design keys each frees, its
    axes) and which one a design's law is; a law with none says why."""
    from insdesign.models.rotation import LAWS, Variant
    assert LAWS["sinusoidal"].variants == (
        Variant("sinusoidal", ("amplitude", "period")),
        Variant("sinusoidal-dual", ("amplitude", "period", "outer_amplitude",
                                    "outer_period"), ("z", "x")))
    d = load_design()
    assert LAWS["sinusoidal"].variant(d) == ("sinusoidal", None)
    dual = load_design(None, ["rotation.outer_amplitude=30 deg", "rotation.outer_period=300 s"])
    assert LAWS["sinusoidal"].variant(dual) == ("sinusoidal-dual", None)
    four = load_design(None, ["rotation.law=indexing", "rotation.scheme=4-position"],
                       law_swing=False)
    assert LAWS["indexing"].variant(four) == ("indexing", "4-position")
    sixteen = load_design(None, ["rotation.law=indexing", "rotation.scheme=16-position"],
                          law_swing=False)
    assert LAWS["indexing"].variant(sixteen) == ("indexing-dual", "16-position")
    rows = load_design(None, ["rotation.law=indexing", "rotation.positions=[{axis='z', "
                              "angle='90 deg'}, {axis='z', angle='-90 deg'}]"])
    assert LAWS["indexing"].variant(rows) is None and "row by row" in LAWS["indexing"].untuned
    assert LAWS["continuous"].variant(d) == ("continuous", None)
    assert LAWS["none"].variants == () and LAWS["none"].variant(d) is None
    assert LAWS["none"].untuned == "the design does not rotate"


def test_a_variant_tunes_keys_of_its_own_law():
    from insdesign.core.errors import ArgumentError
    from insdesign.design import LAW_KEYS
    from insdesign.models.rotation import LAWS, Variant

    class Bad(_Wobble):
        name = "bad-wobble"
        variants = (Variant("bad-wobble", ("amplitude",)),)

    with pytest.raises(ArgumentError, match="variant"):
        register_law(Bad)
    assert "bad-wobble" not in LAWS and "bad-wobble" not in LAW_KEYS


class _Wobble(RotationLaw):
    """A toy law: phi = A (1 - cos(2 pi t / T)) / 2, so mean cos(phi) = cos(A/2) J0(A/2)."""

    name = "wobble"
    fields = {"axis": AXIS, "wobble_angle": quantity("deg", **POSITIVE, hi=math.pi,
                                                       doc="peak angle of the wobble"),
              "period": PERIOD}
    required = ("wobble_angle",)
    key = "rotation.wobble_angle"

    def __init__(self, angle, period, axis="z"):
        self.A, self.period, self.axes = angle, period, (axis,)

    @classmethod
    def from_design(cls, design):
        r = design.rotation
        return cls(r.wobble_angle, r.period, r.axis)

    def _evaluate(self, t):
        w = 2 * math.pi / self.period
        return (0.5 * self.A * (1 - np.cos(w * t)))[None], \
            (0.5 * self.A * w * np.sin(w * t))[None], \
            (0.5 * self.A * w * w * np.cos(w * t))[None]


@pytest.fixture
def wobble():
    from insdesign.design import LAW_KEYS
    from insdesign.models.rotation import LAWS
    register_law(_Wobble)
    yield _Wobble
    del LAWS["wobble"], LAW_KEYS["wobble"]


def test_a_new_law_is_one_registered_class(wobble, tmp_path):
    """Registering one class makes the law loadable: its keys are in the schema (with
    their unit, bounds and typo hints), it is a rotation.law choice, and it is built."""
    from scipy.special import j0

    from insdesign.analyses.modulation import analyze
    from insdesign.design import LAW_KEYS, SCHEMA
    assert "wobble" in SCHEMA["rotation.law"].choices and LAW_KEYS["wobble"].required == (
        "wobble_angle",)
    d = load_design(None, ["rotation.law=wobble", "rotation.wobble_angle=100 deg",
                           "rotation.period=30 s"])
    law = law_from_design(d)
    assert type(law) is wobble and law.A == pytest.approx(100 * D) and law.period == 30.0
    assert 'wobble_angle = "100 deg"' in d.to_toml().splitlines()
    A = 100 * D
    assert analyze(law).mean_C_ns[0, 0] == pytest.approx(math.cos(A / 2) * j0(A / 2),
                                                         abs=1e-13)
    typo = tmp_path / "typo.toml"
    typo.write_text('[rotation]\nlaw = "wobble"\nwobble_angel = "100 deg"\n')
    with pytest.raises(DesignError, match=r"^rotation\.wobble_angel: unknown key\. "
                                          r"Did you mean 'rotation\.wobble_angle'\?$"):
        load_design(typo)
    with pytest.raises(DesignError, match=r"^rotation\.wobble_angel: unknown key in --set "
                                          r"'rotation\.wobble_angel=1 deg'\. Did you mean "
                                          r"'rotation\.wobble_angle'\?$"):
        load_design(None, ["rotation.law=wobble", "rotation.wobble_angel=1 deg"])
    with pytest.raises(DesignError, match=r"^rotation\.wobble_angle: rotation law 'wobble' "
                                          r"needs rotation\.wobble_angle \(in 'deg'\)$"):
        load_design(None, ["rotation.law=wobble"])
    with pytest.raises(DesignError, match=r"^rotation\.wobble_angle: '200 deg' is out of "
                                          r"range: it must be at most 180 deg$"):
        load_design(None, ["rotation.law=wobble", "rotation.wobble_angle=200 deg"])
    with pytest.raises(DesignError, match=r"rotation\.wobble_angle: the wobble law swings "
                                          r"0\.\.170 deg"):
        load_design(None, ["rotation.law=wobble", "rotation.wobble_angle=170 deg",
                           "turntable.angle_range=150 deg"])


def test_an_unregistered_law_is_not_a_choice():
    with pytest.raises(DesignError, match=r"rotation\.law: 'wobble' is not one of 'none', "):
        load_design(None, ["rotation.law=wobble"])
    with pytest.raises(DesignError, match=r"^rotation\.wobble_angle: unknown key in --set "
                                          r"'rotation\.wobble_angle=1 deg'\."):
        load_design(None, ["rotation.wobble_angle=1 deg"])


def test_register_law_refuses_bad_classes(wobble):
    from insdesign.core.errors import ArgumentError
    from insdesign.models.rotation import LAWS

    def law(name="toy", fields=None, required=(), from_design=True, base=RotationLaw):
        ns = {"name": name, "fields": fields or {}, "required": required}
        if from_design:
            ns["from_design"] = classmethod(lambda cls, d: cls())
        return type("Toy", (base,), ns)

    cases = [
        (int, "RotationLaw subclass"),
        (law(name="base"), "design name"),
        (law(name="sinusoidal"), "taken by Sinusoidal"),
        (law(from_design=False), "implement the classmethod from_design"),
        (law(fields={"rate": "1 deg/s"}), r"fields\['rate'\] must be an insdesign"),
        (law(fields={"law": AXIS}), "'law' is reserved"),
        (law(fields={"period": quantity("s", "60 s")}), "declares rotation.period unlike"),
        (law(required=("spin",)), "required names keys without a field: spin"),
    ]
    for cls, match in cases:
        with pytest.raises(ArgumentError, match=match):
            register_law(cls)
    assert "toy" not in LAWS
    assert register_law(wobble) is wobble                  # registering twice is harmless
