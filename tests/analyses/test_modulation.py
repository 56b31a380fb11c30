"""Tests of the modulation analysis (insdesign.analyses.modulation) against closed forms and
independent computations (scipy quadrature, ODE integration)."""

from __future__ import annotations

import io
import json
import math
from contextlib import redirect_stderr, redirect_stdout

import numpy as np
import pytest
from scipy.integrate import quad, solve_ivp
from scipy.special import j0

from insdesign.analyses.modulation import (
    J0_ZERO,
    ModulationResult,
    analyze,
    compensating_amplitudes,
    mean_rate_ratio,
)
from insdesign.cli import main
from insdesign.core.errors import ArgumentError
from insdesign.core.files import dumps
from insdesign.core.frames import dcm_from_euler, rot
from insdesign.models.rotation import (
    SCHEMES,
    Continuous,
    Indexing,
    LaggedReversing,
    NoRotation,
    Reversing,
    Sinusoidal,
    Tabulated,
    TrapezoidalReversing,
    scheme_positions,
)
from insdesign.presentation.modulation import modulation_table

D = math.pi / 180.0
#: The founding paper's residual of the lagged uniform law (6 deg/s, tau 10 s, reversal
#: at 0/360 deg): "22 %", two digits, so held to +-0.005 (the discussion of eq. (12)).
PAPER_LAGGED_RESIDUAL = 0.22


# ------------------------------------------------------------------ the sinusoidal law

def test_sinusoidal_residual_is_J0_by_numeric_averaging():
    """mean cos(phi) over the period, computed by the analysis, equals J0 over 0-360 deg."""
    amps = np.linspace(0.0, 360.0, 241) * D
    num = np.array([analyze(Sinusoidal(a, 120.0)).mean_C_ns[0, 0] for a in amps])
    np.testing.assert_allclose(num, j0(amps), rtol=0, atol=1e-6)
    assert np.max(np.abs(num - j0(amps))) < 1e-13        # in fact exact to rounding
    fr = np.array([analyze(Sinusoidal(a, 77.0)).horizontal_residual_fraction
                   for a in amps[::10]])
    np.testing.assert_allclose(fr, np.abs(j0(amps[::10])), atol=1e-12)
    # and against an adaptive quadrature of the same integral,
    # (1/2pi) int_0^2pi cos(A sin th) = (2/pi) int_0^pi/2 cos(A sin th)
    for a in (0.7, 2.0, 4.5):
        ref = quad(lambda th: math.cos(a * math.sin(th)), 0, math.pi / 2, epsabs=0,
                   epsrel=1e-13)[0] * 2 / math.pi
        assert analyze(Sinusoidal(a, 50.0)).mean_C_ns[0, 0] == pytest.approx(ref, abs=1e-14)


def test_sinusoid_mean_sin_vanishes_and_series_of_eq13():
    """The analysis' numeric mean against the paper's corrected series (13)."""
    r = analyze(Sinusoidal(1.3, 50.0))
    assert abs(r.mean_C_ns[1, 0]) < 1e-15                   # mean sin(phi_m sin theta) = 0
    for m in (0.1, 0.4, 0.8):
        series = 1 - m**2 / 4 + m**4 / 64 - m**6 / 2304 + m**8 / 147456 - m**10 / 14745600
        assert analyze(Sinusoidal(m, 50.0)).mean_C_ns[0, 0] == pytest.approx(
            series, abs=1.2 * (m / 2) ** 12 / 518400 + 1e-15)   # the next term bounds it


def _j0_exact(x):
    """J0(x) by its power series in exact rational arithmetic (an independent path)."""
    from fractions import Fraction
    q, term, total, k = Fraction(x) ** 2 / 4, Fraction(1), Fraction(1), 0
    while k <= q or abs(term) > Fraction(1, 10 ** 30):
        k += 1
        term *= -q / (k * k)
        total += term
    return total


def test_the_one_J0_zero():
    """J0_ZERO is the paper's 137.79 deg, the double nearest the zero (exact series), the
    amplitude at which the analysis leaves no horizontal residual, and the number the
    optimiser uses."""
    import insdesign.optimization as optimize
    assert J0_ZERO == compensating_amplitudes(1)[0] and optimize.J0_ZERO is J0_ZERO
    assert round(J0_ZERO / D, 2) == 137.79
    lo, hi = np.nextafter(J0_ZERO, 0.0), np.nextafter(J0_ZERO, 4.0)
    vals = [_j0_exact(float(x)) for x in (lo, J0_ZERO, hi)]
    assert vals[0] > 0 > vals[2]                              # the sign change is here
    assert abs(vals[1]) < min(abs(vals[0]), abs(vals[2]))    # and this double is nearest
    r = analyze(Sinusoidal(J0_ZERO, 120.0))
    assert r.horizontal_residual_fraction < 2e-16             # zero to rounding
    assert analyze(Sinusoidal(J0_ZERO * (1 + 1e-6), 120.0)).horizontal_residual_fraction \
        > 1e-6                                                # and not zero beside it


def test_compensating_amplitudes_cancel_the_bias():
    a = compensating_amplitudes(4)
    assert np.all(np.diff(a) > 2.9) and a[0] == J0_ZERO
    for x in a:
        assert analyze(Sinusoidal(x, 120.0)).horizontal_residual_fraction < 1e-15
        s = [_j0_exact(float(y)) for y in (np.nextafter(x, 0.0), np.nextafter(x, 99.0))]
        assert s[0] * s[1] < 0
    for bad in (0, -1, 1.5, "2", None):
        with pytest.raises(ArgumentError, match=r"^k must be a positive whole number of "
                                                r"zeros, got "):
            compensating_amplitudes(bad)


def test_mean_rate_ratio_against_the_analysis():
    """4 phi_m / 720 deg equals the ratio of mean |rate| of the two laws at one period."""
    a = compensating_amplitudes(1)[0]
    assert float(mean_rate_ratio(a)) == pytest.approx(0.7655, abs=5e-5)
    sin = analyze(Sinusoidal(a, 120.0)).mean_rate[0]
    uni = analyze(Reversing(6 * D, 360 * D)).mean_rate[0]        # period 120 s too
    assert sin / uni == pytest.approx(float(mean_rate_ratio(a)), rel=1e-12)


def test_the_readme_paper_figures_are_the_products():
    """The README's figures of the founding paper's case, each the product's own number
    (not typed twice) to the digits printed: the J0 zero 137.79 deg (the introduction, the
    studies table and the paper section), its 276-deg swing, the lagged law's 22 %, the
    sinusoid's 23 % lower mean rate and its ratio 0.765."""
    from _readme import assert_readme_says, readme_text
    text = readme_text()
    zero = math.degrees(J0_ZERO)
    assert_readme_says(r"`J0\(phi_m\)`, zero at ([\d.]+) deg\)", zero, text)
    assert_readme_says(r"\| the paper's numbers: ([\d.]+) deg", zero, text)
    assert_readme_says(r"zero at phi_m = ([\d.]+) deg", zero, text)
    lo, hi = analyze(Sinusoidal(J0_ZERO, 120.0)).swing[0]
    swing = math.degrees(hi - lo)
    assert swing == pytest.approx(2 * zero, rel=1e-12)
    assert_readme_says(r"\(a swing of ([\d.]+) deg\)", swing, text)
    lagged = analyze(LaggedReversing(6 * D, 360 * D, 10.0, reversal="angle"))
    assert_readme_says(r"which leaves ([\d.]+) % with a rate lag",
                       100 * lagged.horizontal_residual_fraction, text)
    assert_readme_says(r"the ([\d.]+) % residual of the lagged uniform law",
                       100 * lagged.horizontal_residual_fraction, text)
    ratio = float(mean_rate_ratio(J0_ZERO))
    assert_readme_says(r"the sinusoid's mean rate is ([\d.]+) % lower", 100 * (1 - ratio), text)
    assert_readme_says(r"the lagged uniform law, ([\d.]+) \|", ratio, text)


# ------------------------------------------------------------------ the lagged uniform law

def _ode_mean_cos(w, tau, sweep, reversal, interval=None, cycles=12):
    """Mean cos(phi) over the last period of the lagged law, by ODE integration from rest."""
    y, c, t0 = np.array([0.0, 0.0, 0.0]), 1.0, 0.0
    marks = []
    for _ in range(2 * cycles):
        f = lambda t, y, c=c: [y[1], (c * w - y[1]) / tau, math.cos(y[0])]
        if reversal == "angle":
            lim = sweep if c > 0 else 0.0
            ev = lambda t, y, lim=lim: y[0] - lim
            ev.terminal, ev.direction = True, (1 if c > 0 else -1)
            sol = solve_ivp(f, (t0, t0 + 1e5), y, events=ev, rtol=1e-12, atol=1e-13)
            t0, y = sol.t_events[0][0], sol.y_events[0][0]
        else:
            sol = solve_ivp(f, (t0, t0 + interval), y, rtol=1e-12, atol=1e-13)
            t0, y = sol.t[-1], sol.y[:, -1]
        marks.append((t0, y[2]))
        c = -c
    (ta, Ia), (tb, Ib) = marks[-3], marks[-1]
    return (Ib - Ia) / (tb - ta)


def test_lagged_reversing_paper_case_is_22_percent():
    law = LaggedReversing(6 * D, 360 * D, 10.0, reversal="angle")
    r = analyze(law)
    ref = _ode_mean_cos(6 * D, 10.0, 360 * D, "angle")
    # the product's figure (0.224269) is the mean cos of the lag's ODE (measured 7.2e-12)
    assert r.mean_C_ns[0, 0] == pytest.approx(ref, abs=4e-11)
    assert r.horizontal_residual_fraction == pytest.approx(abs(ref), abs=4e-11)
    # the paper's figure is "22 %", stated to two digits: held to that precision
    assert r.horizontal_residual_fraction == pytest.approx(PAPER_LAGGED_RESIDUAL, abs=0.005)
    assert r.vertical_residual_fraction == pytest.approx(1.0, abs=1e-14)


def test_lagged_reversing_timer_rule():
    law = LaggedReversing(6 * D, 360 * D, 10.0, reversal="timer", reversal_interval=60.0)
    r = analyze(law)
    ref = _ode_mean_cos(6 * D, 10.0, None, "timer", 60.0)
    assert r.mean_C_ns[0, 0] == pytest.approx(ref, abs=5e-13)             # measured 8.1e-14
    assert r.horizontal_residual_fraction == pytest.approx(abs(ref), abs=5e-13)
    assert 0.05 < r.horizontal_residual_fraction < 0.15         # another number than 0.22


def test_lag_residual_vanishes_with_tau():
    small = analyze(LaggedReversing(6 * D, 360 * D, 0.01)).horizontal_residual_fraction
    big = analyze(LaggedReversing(6 * D, 360 * D, 10.0)).horizontal_residual_fraction
    assert small < 1e-3 < big


# ------------------------------------------------------------------ vertical single axis

IDEAL = {
    "continuous": lambda: Continuous(6 * D),
    "reversing": lambda: Reversing(6 * D, 360 * D),
    "reversing-720": lambda: Reversing(10 * D, 720 * D),
    "sinusoidal-J0-zero": lambda: Sinusoidal(compensating_amplitudes(1)[0], 120.0),
    "sinusoidal-2nd-zero": lambda: Sinusoidal(compensating_amplitudes(2)[0], 300.0),
}


@pytest.mark.parametrize("name", list(IDEAL))
def test_vertical_axis_rotation_keeps_vertical_and_cancels_horizontal(name):
    r = analyze(IDEAL[name]())
    np.testing.assert_allclose(r.mean_C_ns[:, 2], [0, 0, 1], atol=1e-13)
    np.testing.assert_allclose(r.mean_C_ns[2, :], [0, 0, 1], atol=1e-13)
    assert r.vertical_residual_fraction == pytest.approx(1.0, abs=1e-13)
    assert r.horizontal_residual_fraction < 1e-12
    np.testing.assert_allclose(r.residual_by_sensor_axis, 0.0, atol=1e-12)


def test_no_rotation_keeps_everything():
    r = analyze(NoRotation())
    np.testing.assert_allclose(r.mean_C_ns, np.eye(3), atol=0)
    assert r.horizontal_residual_fraction == pytest.approx(1.0, abs=1e-14)
    assert r.vertical_residual_fraction == pytest.approx(1.0, abs=1e-14)
    assert r.mean_rate[0] == 0 and not r.needs_slip_rings


def test_rotation_about_a_horizontal_axis_keeps_that_axis():
    r = analyze(Continuous(6 * D, axis="x"))          # level, heading north: x = East
    np.testing.assert_allclose(r.mean_C_ns, np.diag([1.0, 0, 0]), atol=1e-13)
    assert r.horizontal_residual_fraction == pytest.approx(1.0)
    assert r.vertical_residual_fraction < 1e-13
    assert r.scale_factor_horizontal == pytest.approx(6 * D)


def test_body_attitude_enters():
    law = Reversing(6 * D, 360 * D)
    pitch = 30 * D
    r = analyze(law, C_nb=dcm_from_euler(0.0, pitch, 0.0))
    # the block z bias tilts with the body: sin(pitch) horizontal, cos(pitch) vertical
    assert r.horizontal_residual_fraction == pytest.approx(math.sin(pitch), rel=1e-12)
    assert r.vertical_residual_fraction == pytest.approx(math.cos(pitch), rel=1e-12)
    # heading does not change any fraction
    base = analyze(LaggedReversing(6 * D))
    turned = analyze(LaggedReversing(6 * D), C_nb=dcm_from_euler(1.234, 0.0, 0.0))
    assert turned.horizontal_residual_fraction == pytest.approx(
        base.horizontal_residual_fraction, rel=1e-12)


def test_turning_aircraft_can_undo_the_rotation():
    """An aircraft yawing at the table's rate, the other way, leaves the block fixed in n."""
    W = 6 * D
    law = Continuous(W)
    C_nb = lambda t: rot("z", -W * np.asarray(t))
    r = analyze(law, C_nb=C_nb)
    assert r.horizontal_residual_fraction == pytest.approx(1.0, abs=1e-9)
    # a constant callable is the same as the constant matrix
    C = dcm_from_euler(0.3, 0.1, -0.2)
    a = analyze(law, C_nb=C)
    b = analyze(law, C_nb=lambda t: np.broadcast_to(C, np.shape(t) + (3, 3)))
    np.testing.assert_allclose(a.mean_C_ns, b.mean_C_ns, atol=1e-14)


# ------------------------------------------------------------------ rectified terms

def test_rectification_closed_forms():
    W = 6 * D
    c = analyze(Continuous(W))
    assert c.scale_factor_rectification[2, 2] == pytest.approx(W, rel=1e-12)
    assert c.asymmetry_rectification[2, 2] == pytest.approx(W, rel=1e-12)
    assert c.scale_factor_horizontal < 1e-15 and c.misalignment_horizontal < 1e-15
    rv = analyze(Reversing(W, 360 * D))
    assert abs(rv.scale_factor_rectification[2, 2]) < 1e-15       # reversal cancels SF
    assert rv.asymmetry_rectification[2, 2] == pytest.approx(W, rel=1e-12)   # not |rate|
    a, T = 2.0, 80.0
    s = analyze(Sinusoidal(a, T))
    assert s.asymmetry_vertical == pytest.approx(4 * a / T, rel=1e-10)
    assert s.mean_rate[0] == pytest.approx(4 * a / T, rel=1e-10)
    assert s.peak_rate[0] == pytest.approx(2 * math.pi * a / T, rel=1e-6)
    assert s.peak_acceleration[0] == pytest.approx(a * (2 * math.pi / T) ** 2, rel=1e-6)


# ------------------------------------------------------------------ indexing schemes

def _cycloid_turn(a0, delta, Tr):
    """Integral of exp(i phi) over one cycloidal turn, by scipy quad (independent path)."""
    f = lambda u: a0 + delta * (u - math.sin(2 * math.pi * u) / (2 * math.pi))
    re = quad(lambda u: math.cos(f(u)), 0, 1, epsabs=1e-14, epsrel=1e-14)[0]
    im = quad(lambda u: math.sin(f(u)), 0, 1, epsabs=1e-14, epsrel=1e-14)[0]
    return Tr * (re + 1j * im)


def _independent_mean(turns_deg, Tr, dwell):
    z, a, P = 0j, 0.0, 0.0
    for d in turns_deg:
        z += _cycloid_turn(a, d * D, Tr)
        a += d * D
        z += dwell * np.exp(1j * a)
        P += Tr + dwell
    return z / P


@pytest.mark.parametrize("scheme", ["2-position", "4-position", "8-position"])
def test_single_axis_indexing_against_quadrature(scheme):
    Tr, dw = 5.0, 60.0
    law = Indexing(scheme_positions(scheme, dw, Tr), scheme)
    r = analyze(law)
    from insdesign.models.rotation import SCHEMES
    z = _independent_mean([d for _, d in SCHEMES[scheme]], Tr, dw)
    np.testing.assert_allclose(r.mean_C_ns[:2, :2], [[z.real, -z.imag], [z.imag, z.real]],
                               atol=1e-12)
    assert r.vertical_residual_fraction == pytest.approx(1.0, abs=1e-13)


def test_four_position_cancels_horizontal_biases_in_its_dwells():
    """The dwells (0, 180, 270, 90 deg) cancel exactly; what is left comes from the turns
    only, so residual * period does not depend on the dwell, and vanishes as
    dwell / rotate_time grows."""
    res = {}
    for dw in (30.0, 60.0, 600.0, 6000.0):
        law = Indexing(scheme_positions("4-position", dw, 5.0))
        res[dw] = (analyze(law).horizontal_residual_fraction, law.period)
    prods = [f * P for f, P in res.values()]
    np.testing.assert_allclose(prods, prods[0], rtol=1e-10)
    assert res[6000.0][0] < 1e-3 < res[30.0][0]
    # the vertical bias and the asymmetry term survive; the scale factor does not
    r = analyze(Indexing(scheme_positions("4-position", 60.0, 5.0)))
    assert r.vertical_residual_fraction == pytest.approx(1.0)
    assert r.scale_factor_vertical < 1e-15 and r.asymmetry_vertical > 1e-3


def test_eight_position_cancels_the_turn_residual():
    r = analyze(Indexing(scheme_positions("8-position", 60.0, 5.0)))
    assert r.horizontal_residual_fraction < 1e-13
    assert r.vertical_residual_fraction == pytest.approx(1.0)


def test_sixteen_position_cancels_biases_and_rectified_terms():
    """Dual-axis 16-position: constant biases on all three axes and the mean drift of the
    scale-factor, asymmetry and misalignment rectification cancel; its first 4 or 8 turns
    alone do not (so the check can fail). What the turn steps leave through the dwells
    does not cancel: a z-gyro scale factor k leaves a persistent heading error of 2 pi k
    (the staircase of +-pi k steps, by hand), held against the covariance in
    test_modulation_claims_hold_against_the_covariance."""
    rows = scheme_positions("16-position", 10.0, 2.0)
    full = analyze(Indexing(rows))
    rate_scale = full.peak_rate.max()
    assert full.horizontal_residual_fraction < 1e-13
    assert full.vertical_residual_fraction < 1e-13
    np.testing.assert_allclose(full.mean_C_ns, 0.0, atol=1e-13)
    np.testing.assert_allclose(full.rate_rectification, 0.0, atol=1e-13 * rate_scale)
    np.testing.assert_allclose(full.asymmetry_rectification, 0.0, atol=1e-13 * rate_scale)
    four = analyze(Indexing(rows[:4]))
    eight = analyze(Indexing(rows[:8]))
    assert four.horizontal_residual_fraction > 1e-2          # turns leave a bias residual
    assert four.misalignment_horizontal > 1e-2 * rate_scale
    assert eight.horizontal_residual_fraction < 1e-13        # 8 cancel the biases ...
    assert eight.misalignment_horizontal < 1e-13
    assert eight.scale_factor_vertical > 1e-2 * rate_scale   # ... but not the scale factor
    assert full.scale_factor_offset[2, 2] == pytest.approx(2 * math.pi, rel=1e-3)
    np.testing.assert_allclose(full.scale_factor_offset[:, :2], 0.0, atol=1e-12)


# ------------------------------------------------------------------ other laws

def test_tabulated_law_reproduces_J0():
    a, T = compensating_amplitudes(1)[0] * 0.8, 100.0
    t = np.linspace(0, T, 81)
    law = Tabulated(t, a * np.sin(2 * np.pi * t / T))
    r = analyze(law)
    assert r.mean_C_ns[0, 0] == pytest.approx(float(j0(a)), abs=1e-5)
    assert "Gauss-Legendre" in r.quadrature


def test_trapezoidal_tends_to_ideal_reversing():
    ideal = analyze(Reversing(6 * D, 360 * D)).horizontal_residual_fraction
    stiff = analyze(TrapezoidalReversing(6 * D, 360 * D, 1e4 * D))
    soft = analyze(TrapezoidalReversing(6 * D, 360 * D, 0.5 * D))
    assert ideal < 1e-13 and stiff.horizontal_residual_fraction < 1e-4
    assert soft.horizontal_residual_fraction > 0.05
    assert stiff.peak_acceleration[0] == pytest.approx(1e4 * D)


def test_swing_and_slip_rings():
    s = analyze(Sinusoidal(137.79 * D, 120.0), angle_range=[300 * D, 300 * D])
    assert s.swing_span[0] == pytest.approx(2 * 137.79 * D)
    assert not s.needs_slip_rings and s.cable_ok
    c = analyze(Continuous(6 * D), angle_range=np.inf)
    assert c.needs_slip_rings and c.cable_ok and np.isinf(c.swing_span[0])
    r = analyze(Reversing(6 * D), angle_range=300 * D)
    assert not r.needs_slip_rings and r.cable_ok is False      # exactly one turn
    assert np.isinf(r.peak_acceleration[0])                    # ideal: instant reversal
    lag = analyze(LaggedReversing(6 * D), angle_range=360 * D)
    assert lag.swing[0, 0] < 0 and lag.swing[0, 1] > 2 * math.pi   # the lag overshoots
    assert lag.needs_slip_rings and lag.cable_ok is False


def test_window_of_several_periods_gives_the_same_means():
    law = LaggedReversing(6 * D, 360 * D, 10.0)
    one = analyze(law)
    three = analyze(law, window=3 * law.period, n_samples=3 * 4096)
    np.testing.assert_allclose(three.mean_C_ns, one.mean_C_ns, atol=1e-13)
    np.testing.assert_allclose(three.rate_rectification, one.rate_rectification,
                               atol=1e-15)


@pytest.mark.parametrize("kwargs, match", [
    (dict(n_samples=3), r"^n_samples must be at least 8 quadrature nodes, got 3$"),
    (dict(n_samples=64.5), r"^n_samples must be a whole number of quadrature nodes, got 64\.5$"),
    (dict(C_nb=np.eye(2)), r"^C_nb must be a 3x3 DCM or a callable of time, got shape "
                           r"\(2, 2\)$"),
    (dict(C_nb=lambda t: np.zeros((len(t), 2, 2))),
     r"^C_nb\(t\) must return shape t\.shape \+ \(3, 3\) = \(4096, 3, 3\) \(or \(3, 3\)\), got "
     r"\(4096, 2, 2\)$"),
    (dict(window=-1.0), r"^window must be a positive, finite time in s, got -1\.0$"),
    (dict(window=math.inf), r"^window must be a positive, finite time in s, got inf$"),
    (dict(window="1 min"), r"^window must be a time in s, got '1 min'$"),
], ids=["few-nodes", "fractional-nodes", "C_nb-shape", "C_nb-callable", "negative-window", "inf-window",
        "window-string"])
def test_bad_arguments(kwargs, match):
    with pytest.raises(ArgumentError, match=match):
        analyze(Sinusoidal(1, 10), **kwargs)


# ------------------------------------------------------------------ result and CLI

def test_result_dict_and_table():
    r = analyze(Indexing(scheme_positions("16-position")), angle_range=np.inf)
    assert isinstance(r, ModulationResult)
    d = r.to_dict()
    back = json.loads(dumps(d))
    for k in ("horizontal_residual_fraction", "vertical_residual_fraction", "mean_rate",
              "peak_rate", "swing"):
        assert k in back and k in back["units"]
    assert back["units"]["mean_rate"] == "rad/s" and back["units"]["swing"] == "rad"
    assert back["swing"] == pytest.approx(2 * math.pi)
    lines = modulation_table(r)
    assert lines[0] == f"# modulation analysis: {r.law}"
    assert "      [deg/s]     [deg/s]     [deg/s^2]    [deg]       [deg]" in lines
    assert "rectified drift per unit gyro error, horizontal / vertical [deg/h per ppm]:" \
        in lines
    assert "slip rings needed: no (a cable will do)" in lines          # a span of 360 deg
    assert lines[-1] == "turntable angle range: z unlimited, x unlimited; swing fits: yes"


def _run(argv):
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(argv)
    return code, out.getvalue(), err.getvalue()


def test_cli_json_default_design():
    code, out, _ = _run(["modulation", "--json"])
    assert code == 0
    data = json.loads(out)
    assert data["horizontal_residual_fraction"] < 1e-4           # 137.79 deg rounded
    assert data["vertical_residual_fraction"] == pytest.approx(1.0)
    assert data["swing"] == pytest.approx(2 * 137.79 * D)
    assert data["peak_rate"] == pytest.approx(137.79 * D * 2 * math.pi / 120, rel=1e-6)
    assert data["cable_ok"] is True and data["needs_slip_rings"] is False
    for k in ("mean_rate", "peak_rate", "swing", "horizontal_residual_fraction"):
        assert k in data["units"]


def test_cli_text_and_rejection():
    from insdesign.api import load_design
    from insdesign.core.errors import DesignError
    sets = ["rotation.law=lagged-reversing", "rotation.rate=6 deg/s",
            "turntable.angle_range=unlimited"]
    code, out, _ = _run(["modulation"] + [a for s in sets for a in ("--set", s)])
    law = LaggedReversing(6 * D, 360 * D, 10.0)
    assert code == 0
    assert out.splitlines()[1] == f"# modulation analysis: {law.describe()}"
    assert law.describe().startswith("lagged reversing, 6 deg/s commanded, tau 10 s, "
                                     "reversal on reaching the angle limits 0 / 360 deg;")
    sets = ["rotation.law=reversing", "rotation.rate=6 deg/s"]
    code, _, err = _run(["modulation"] + [a for s in sets for a in ("--set", s)])
    with pytest.raises(DesignError) as exc:
        load_design(None, sets)
    assert exc.value.key == "rotation.sweep"
    assert code == 2
    assert " ".join(err.split()) == f"insdesign: error: invalid design: {exc.value}"


def test_paper_numbers_study_fast(tmp_path):
    """The study runs (as CI runs it) and its JSON holds the paper's three numbers."""
    import os
    import subprocess
    import sys
    from pathlib import Path
    root = Path(__file__).resolve().parents[2]
    env = dict(os.environ, INSDESIGN_REPORTS=str(tmp_path))
    proc = subprocess.run([sys.executable, str(root / "studies" / "paper_numbers.py"),
                           "--fast"], env=env, capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((tmp_path / "studies" / "paper_numbers.json").read_text())
    assert round(data["compensating_amplitude_deg"], 2) == 137.79
    assert round(data["lagged_residual"], 2) == 0.22
    assert data["lagged_parameters"]["reversal"] == "angle"
    assert data["lagged_timer_residual"] != pytest.approx(data["lagged_residual"], abs=0.05)
    assert round(data["mean_rate_ratio"], 3) == 0.765
    assert data["mean_rate_ratio_numeric"] == pytest.approx(data["mean_rate_ratio"],
                                                            rel=1e-9)
    assert data["provenance"]["fast"] is True
    for f in ("paper_numbers_j0.png", "paper_numbers_lagged.png"):
        assert (tmp_path / "studies" / f).stat().st_size > 1000


# -------------------------------------------------------------- the claims against the covariance

def _staircase_prediction(law, lat, terms, sigma, t_out):
    """The navigation error that the modulation metrics predict for each gyro error term,
    by a path apart from the covariance engine: the law sampled densely, the drift per
    unit term ``f(t)`` integrated into the attitude staircase ``p(t)`` (cumulative
    trapezoid), its cycle mean ``A`` and mean drift ``T`` (plus the mean drift of the
    Earth rate that the gyros also sense, ``k Omega``-small but present), fed as an
    initial attitude error and a constant drift into the constant-coefficient Pinson
    model at rest (matrix exponential)."""
    from scipy.integrate import cumulative_trapezoid
    from scipy.linalg import expm

    from insdesign.core import earth
    from insdesign.models.error_model.pinson import nav_matrix, nav_state_names
    P = law.period
    ts = np.union1d(np.linspace(0.0, P, 400001), law.breakpoints())
    C = law.C_bs(ts)                                     # heading 0, level
    w_t = law.omega_bs_s(ts)
    w_e = np.einsum("kji,j->ki", C, earth.rate_n(lat))   # C_sn omega_ie_n
    F = nav_matrix(lat, 0.0, np.zeros(3), np.array([0.0, 0.0, float(earth.gravity(lat))]),
                   "none")
    names = nav_state_names("none")
    ip = [names.index(n) for n in ("phiE", "phiN", "phiU")]
    n = F.shape[0]
    out = {}
    for name in terms:
        kind, ax = name.split("_")
        i, j = ("xyz".index(ax[0]), "xyz".index(ax[-1]))
        if kind == "asg":
            f = C[:, :, j] * np.abs(w_t[:, j])[:, None]
            fe = C[:, :, j] * (np.abs(w_t[:, j] + w_e[:, j]) - np.abs(w_t[:, j]))[:, None]
        else:
            f = C[:, :, i] * w_t[:, j][:, None]
            fe = C[:, :, i] * w_e[:, j][:, None]
        T = np.trapezoid(f, ts, axis=0) / P
        p = cumulative_trapezoid(f - T, ts, axis=0, initial=0.0)
        A = np.trapezoid(p, ts, axis=0) / P
        Te = np.trapezoid(fe, ts, axis=0) / P
        M = np.zeros((n + 1, n + 1))
        M[:n, :n] = F
        M[ip, n] = T + Te
        x0 = np.zeros(n + 1)
        x0[ip], x0[n] = A, 1.0
        x = np.array([expm(M * tt) @ x0 for tt in t_out])
        ripple = float(np.max(np.linalg.norm((p - A)[:, :2], axis=1)))
        out[name] = dict(A=A, T=T, sigma=np.hypot(x[:, 0], x[:, 1]) * sigma[name],
                         ripple=ripple)
    return out


_GYRO_TERMS = ("sfg_x", "sfg_y", "sfg_z", "asg_x", "asg_y", "asg_z", "mg_xy", "mg_xz",
               "mg_yx", "mg_yz", "mg_zx", "mg_zy")


@pytest.mark.parametrize("scheme", sorted(SCHEMES))
def test_modulation_claims_hold_against_the_covariance(scheme):
    """Every built-in scheme (60 s dwells, 10 s turns, at rest at 34 deg for 6 h, perfect
    alignment, vertical channel held): for each gyro scale factor, asymmetry and
    misalignment alone, the budget's covariance sigma follows what the modulation metrics
    predict (the cycle-mean attitude error ``A`` of the rectified steps, and the mean drift
    ``T``): where both vanish, the sigma stays within the band below, bounded; where they
    do not, it grows as the prediction does.

    The band: what the prediction leaves out is the zero-mean ripple ``p - A`` of the
    staircase, a tilt at the cycle's harmonics that drives the Schuler loop off
    resonance: forced, ``g |p - A| (P / 2 pi)^2`` of position, and the Schuler
    oscillation its onset at t = 0 starts, larger by ``T_s / P``: ``g |p - A|_max P T_s /
    (2 pi)^2 / |1 - (P / T_s)^2|`` (the cycle well below the Schuler period here); and
    the Earth rate the gyros sense, a
    modulated bias of ``Omega`` per unit term whose cycle-mean offset (at most ``P/2``)
    is a tilt of ``R Omega P / 2``; times the term's sigma, allowed 1.5 times that plus
    2 % of the predicted peak and 0.5 m (the asymmetry's rectification of the Earth rate
    within the turns, 0.21 m measured). Measured: at most 0.54 of the
    tolerance (psins-16, mg_zx: 273 m of 510 m, where the 1120-s cycle's ripple is
    largest); the 16-position's z scale factor: 785.7 m against 785.2 m predicted."""
    from insdesign.analyses.budget import error_budget
    from insdesign.api import load_design
    from insdesign.core import earth
    from insdesign.models.error_model.layout import ErrorStateLayout
    from insdesign.models.imu.spec import ImuSpec
    from insdesign.models.rotation import law_from_design
    lat = 34 * D
    d = load_design(None, [
        "mission.profile=stationary", "mission.latitude=34 deg", "mission.duration=6 h",
        "mission.segments=[]", "mission.heading=0 deg", "rotation.law=indexing",
        f"rotation.scheme={scheme}", "rotation.dwell=60 s", "rotation.rotate_time=10 s",
        "alignment.mode=perfect", "analysis.vertical_channel=none",
        "turntable.angle_range=unlimited", "turntable.max_rate=100 deg/s",
        "turntable.max_torque=100 N*m", "analysis.output_step=120 s"])
    terms = ("scale-factor", "asymmetry", "misalignment")
    b = error_budget(d, terms=terms)
    law = law_from_design(d)
    res = analyze(law)
    lay = ErrorStateLayout(terms, "none")
    sigma = dict(zip(lay.names[lay.n_nav:], lay.initial_sigma(ImuSpec.from_design(d))))
    pred = _staircase_prediction(law, lat, _GYRO_TERMS, sigma, b.t)
    var, _ = b.quantity("horizontal")
    P, Ts = law.period, float(earth.schuler_period(lat))
    g = float(earth.gravity(lat))
    R = float(np.sqrt(np.prod(earth.principal_radii(lat))))
    worst, strong = 0.0, []
    for name in _GYRO_TERMS:
        kind, ax = name.split("_")
        i, j = "xyz".index(ax[0]), "xyz".index(ax[-1])
        # the metric itself against the independent staircase integral
        A_metric = res.asymmetry_offset[:, j] if kind == "asg" else res.rate_offset[:, i, j]
        np.testing.assert_allclose(A_metric, pred[name]["A"],
                                   atol=1e-6 * max(1.0, np.abs(A_metric).max()))
        cov = np.sqrt(var[b.names.index(name)])
        band = (g * pred[name]["ripple"] * P * Ts / (2 * math.pi) ** 2
                / abs(1 - (P / Ts) ** 2) + R * earth.RATE * P / 2) * sigma[name]
        err = np.max(np.abs(cov - pred[name]["sigma"]))
        tol = 1.5 * band + 0.02 * pred[name]["sigma"].max() + 0.5
        assert err <= tol, name
        worst = max(worst, err / tol)
        strong.append(pred[name]["sigma"].max() > 3 * tol)
        print(f"{scheme} {name}: cov end {cov[-1]:.4g} m, predicted {pred[name]['sigma'][-1]:.4g}"
              f" m, max error {err:.3g} m, tolerance {tol:.3g} m")
    # the check can fail: some term of every scheme persists far beyond its tolerance
    assert any(strong)
