"""The presentation layer: number formatting (one way), noise shown as zero to the
precision of the computation, the one table of limits, and the sentences made from
results' numbers."""

import math

import pytest

from insdesign.core.format import (
    denoise,
    fmt,
    fmt_entry,
    fmt_pct,
    fmt_seconds,
    format_quantity,
    number,
)
from insdesign.core.units import parse_quantity

DEG = math.pi / 180


# ------------------------------------------------------------------ formatting

def test_fmt_shows_si_values_in_display_units():
    assert fmt(1852.0, "nmi") == "1 nmi"
    assert fmt(10000.0, "m") == "10000 m"          # written out, not 1e+04
    assert fmt(12345.6, "m") == "12346 m"
    assert fmt(math.inf, "deg") == "unlimited"
    assert fmt(-math.inf, "deg", inf="inf") == "-inf"
    assert fmt(math.nan, "m") == "nan"
    assert fmt(None, "m") == "-"
    assert fmt(0.25, "1") == "0.25" and fmt(0.25, "") == "0.25"
    assert fmt(20 * DEG, "deg/s") == "20 deg/s"
    assert fmt(0.01 * DEG / 3600, "deg/h", 3) == "0.01 deg/h"
    assert fmt(3.3e-5, "1", 3) == "3.3e-05"


def test_noise_is_zero_only_below_the_stated_precision():
    # a value the computation cannot resolve (|x| <= atol) is 0, never "-0"
    assert fmt(1.388e-16, "1", 3, atol=5e-15) == "0"
    assert fmt(-1.388e-16, "1", 3, atol=5e-15) == "0"
    assert fmt(1.13e-16 * DEG / 3600, "deg/h", 3, atol=1e-18) == "0 deg/h"
    # without a stated precision every value is shown as it is: no hidden threshold
    assert fmt(1.388e-16, "1", 4) == "1.388e-16"
    # above the precision, a small value is a value
    assert fmt(6e-15, "1", 3, atol=5e-15) == "6e-15"
    assert denoise(-0.0) == 0.0 and math.copysign(1, denoise(-0.0)) == 1
    assert denoise(-3e-17, 1e-16) == 0.0 and denoise(2e-16, 1e-16) == 2e-16
    assert number(-2e-18, "+11.6f", atol=1e-15) == "  +0.000000"
    assert number(2.147e-18, "11.4g", atol=1e-15) == "          0"
    assert number(2.147e-18, "11.4g") == "  2.147e-18"
    assert number(DEG, "9.4f", "deg") == "   1.0000"
    assert number(math.inf, "6.1f", "deg") == "   inf"


def test_entries_percentages_and_wall_times():
    assert fmt_entry(3.3e-5) == "+3.30e-05" and fmt_entry(-0.25) == "-0.2500"
    assert fmt_entry(0.0) == "0" and fmt_entry(-0.0) == "0"
    assert fmt_entry(1e-17, atol=4e-15) == "0" and fmt_entry(1e-17) == "+1.00e-17"
    assert fmt_pct(-99.0) == "-9900 %" and fmt_pct(0.1234) == "12.3 %"
    assert fmt_pct(None) == "-" and fmt_pct(1e-18, atol=1e-15) == "0 %"
    assert fmt_seconds(5e-6) == "< 1 ms" and fmt_seconds(0.0123) == "0.0123 s"
    assert fmt_seconds(None) == "-" and fmt_seconds(math.nan) == "-"
    assert fmt_seconds(12.34) == "12.3 s"


@pytest.mark.parametrize("value, unit, text", [
    (0.01 * DEG / 3600, "deg/h", "0.01 deg/h"), (137.79 * DEG, "deg", "137.79 deg"),
    (0.05, "kg*m^2", "0.05 kg*m^2"), (3600.0, "h", "1 h")],
    ids=["drift", "angle", "inertia", "time"])
def test_format_quantity_reads_back_through_the_units_parser(value, unit, text):
    assert format_quantity(value, unit) == text
    assert parse_quantity(text, unit) == pytest.approx(value, rel=1e-12)


# ------------------------------------------------------------------ precision of results

def _zero_law_cases():
    """Laws about the vertical that come back to their start (zero mean rate)."""
    from insdesign.models.rotation import (
        Indexing,
        Reversing,
        Sinusoidal,
        TrapezoidalReversing,
        scheme_positions,
    )
    return [Sinusoidal(137.79 * DEG, 120.0), Reversing(6 * DEG, 2 * math.pi),
            TrapezoidalReversing(6 * DEG, 2 * math.pi, 1 * DEG),
            Indexing(scheme_positions("4-position"))]


@pytest.mark.parametrize("law", _zero_law_cases(),
                         ids=["sinusoid", "reversing", "trapezoidal", "4-position"])
def test_modulation_precision_bounds_the_rounding_of_exact_zeros(law):
    """Quantities that vanish in exact arithmetic under a rotation about the vertical
    (the vertical drift that a z scale-factor error rectifies is mean(phi') = 0 over a
    period; the cross terms of mean(C_ns) between the vertical and the horizontal) are
    computed as rounding noise: the result's own bound covers them, and it is far below
    every quantity that is not zero."""
    from insdesign.analyses.modulation import analyze
    from insdesign.core.frames import dcm_from_euler
    r = analyze(law, C_nb=dcm_from_euler(30 * DEG, 0.0, 0.0))
    e = r.abserr
    # exact zeros: mean(C_ns)[U, x], [U, y], [E, z], [N, z]; the vertical z-scale-factor
    # drift; every rate-rectified horizontal term of a z-only rotation
    for i, j in ((2, 0), (2, 1), (0, 2), (1, 2)):
        assert abs(r.mean_C_ns[i, j]) <= e["mean_C_ns"]
    assert abs(r.rate_rectification[2, 2, 2]) <= e["rate_rectification"]
    assert r.scale_factor_vertical <= e["scale_factor_vertical"]
    assert r.misalignment_vertical <= e["misalignment_vertical"]
    # real values are far above the bound: the vertical residual is 1, and the
    # asymmetry rectifies the mean |rate| into the vertical
    assert r.vertical_residual_fraction == pytest.approx(
        1.0, abs=e["vertical_residual_fraction"])
    assert r.asymmetry_vertical > 1e6 * e["asymmetry_vertical"]
    assert e["mean_C_ns"] < 1e-13                 # a bound of rounding, not of physics


def test_modulation_table_shows_noise_as_zero_and_values_as_values():
    """Issue 14: the default law's rectified drifts of 2.1e-18 and 3.0e-18 deg/h per ppm
    are rounding noise (exact zeros), and the ideal reversing law's residual 3.6e-17 too;
    the text shows them as 0 and keeps the real 3.3e-05 residual."""
    from insdesign.analyses.modulation import analyze
    from insdesign.core.frames import dcm_from_euler
    from insdesign.models.rotation import Reversing, Sinusoidal
    from insdesign.presentation.modulation import modulation_table
    r = analyze(Sinusoidal(137.79 * DEG, 120.0), C_nb=dcm_from_euler(30 * DEG, 0.0, 0.0))
    assert 0 < r.scale_factor_vertical < 1e-16 and 0 < r.misalignment_horizontal < 1e-16
    text = modulation_table(r)
    assert "  scale factor            0 /           0" in text
    drift = r.asymmetry_vertical * 1e-6 / (DEG / 3600)        # deg/h per ppm
    assert f"  asymmetry               0 / {drift:11.4g}" in text
    assert "  misalignment            0 /           0   (per urad)" in text
    assert f"horizontal residual fraction  {r.horizontal_residual_fraction:10.6f}   " \
           "(largest, over bias directions)" in text
    assert r.horizontal_residual_fraction > 1e9 * r.abserr["horizontal_residual_fraction"]
    rev = analyze(Reversing(6 * DEG, 2 * math.pi))
    assert 0 < rev.horizontal_residual_fraction < 1e-15
    assert fmt(rev.horizontal_residual_fraction, "1", 3,
               atol=rev.abserr["horizontal_residual_fraction"]) == "0"
    table = modulation_table(rev)
    assert "horizontal residual fraction    0.000000   (largest, over bias directions)" \
        in table
    # a negative rounding residue of mean(C_ns) is not shown as "-0.000000"
    assert rev.mean_C_ns[0, 0] < 0 and abs(rev.mean_C_ns[0, 0]) < 1e-15
    assert "  nav E     +0.000000   +0.000000   +0.000000 " in table


# ------------------------------------------------------------------ sentences from numbers

def _optimum(**kw):
    import types
    base = dict(sensitivity={}, active_constraints=[], solver_status="Solve_Succeeded",
                message="optimum found")
    base.update(kw)
    return types.SimpleNamespace(**base)


def test_what_relaxing_a_limit_buys_is_made_once_from_the_sensitivity():
    from insdesign.presentation.optimum import constraint_rows, relaxing_buys, relaxing_text
    # -2 m per rad/s of rate limit: 1 deg/s more lowers the objective by 2 pi/180 m
    gain = 2.0 * DEG
    assert relaxing_text("rate", -2.0) == (
        f"another 1 deg/s of rate would lower the objective by {gain:.3g} m "
        f"(d objective / d limit = {-gain:+.3g} m per deg/s)")
    # a limit whose relaxation costs: 0.1 N*m more raises the objective by 0.05 m
    assert relaxing_text("torque", 0.5) == (
        "another 0.1 N*m of torque would raise the objective by 0.05 m "
        "(d objective / d limit = +0.5 m per N*m)")
    assert relaxing_text("angle_range", 0.0) == (
        "another 10 deg of swing would not change the objective (zero multiplier)")
    opt = _optimum(sensitivity={"torque": 0.0, "rate": -2.0, "angle_range": 0.0},
                   active_constraints=["rate", "period_max"])
    assert relaxing_buys(opt) == [relaxing_text("rate", -2.0)]
    rows = {r["name"]: r for r in constraint_rows(opt)}
    assert list(rows) == ["torque", "rate", "power", "angle_range", "period_max"]
    assert rows["rate"] == {"name": "rate", "active": True, "sensitivity": -2.0,
                            "worth": relaxing_text("rate", -2.0)}
    assert rows["torque"]["worth"] == ("not active: relaxing it gains nothing at this "
                                       "optimum (d objective / d limit = +0 m per N*m)")
    assert rows["power"]["worth"] == "no such limit on this turntable"
    assert rows["period_max"]["worth"] == "a bound of the search box (not a turntable limit)"


def test_infeasibility_is_worded_from_its_numbers():
    from insdesign.optimization import Infeasibility
    from insdesign.optimization.infeasibility import infeasibility_message
    rec = Infeasibility("limit", "trapezoidal-reversing", "rate", 0.5 * DEG, 0.25 * DEG,
                        {"rate": 0.5 * DEG, "acceleration": 0.01 * DEG})
    assert infeasibility_message(rec) == (
        "turntable.max_rate 0.25 deg/s is below the 0.5 deg/s that the slowest admissible "
        "reversing law (0.5 deg/s, 0.01 deg/s^2) needs (exceeded by 0.25 deg/s, 100%); no "
        "trapezoidal-reversing law within the bounds meets this limit")
    rec = Infeasibility("scheme_swing", "indexing", "angle_range", 2 * math.pi, math.pi,
                        {"scheme": "8-position"})
    assert infeasibility_message(rec) == (
        "turntable.angle_range 180 deg is less than the 360 deg swing of the 8-position "
        "scheme (exceeded by 180 deg); use slip rings or a scheme with a smaller swing")
    rec = Infeasibility("swing", "free-form", "angle_range", 275.58 * DEG, 100 * DEG)
    assert infeasibility_message(rec) == (
        "turntable.angle_range 100 deg is too small for a periodic law that cancels the "
        "mean horizontal projection (a swing of about 275.6 deg is needed)")
    rec = Infeasibility("no_start", "indexing", law={"torque": 0.4, "rate": 20 * DEG})
    assert infeasibility_message(rec) == ("no starting point of the indexing family meets "
                                          "the turntable limits (torque 0.4 N*m, rate "
                                          "20 deg/s)")
    exc = rec.error()
    assert str(exc) == infeasibility_message(rec) and exc.infeasibility is rec


def test_settings_codes_are_worded_for_the_json_and_the_report():
    from insdesign.presentation.covariance import alignment_text, covariance_settings
    from insdesign.presentation.simulation import simulation_info
    s = {"initial_alignment": "attitude", "initial_attitude_sigma": [1e-4, 1e-4, 2e-3],
         "cep": "exact", "growth": "least-squares", "process_noise": "arw-vrw-gauss-markov",
         "step_s": 1.0}
    out = covariance_settings(s)
    assert out["initial_alignment"] == alignment_text(s) == (
        "attitude sigma [0.0001, 0.0001, 0.002] rad, zero position/velocity")
    assert out["growth"] == "least-squares slope of sigma_h(t) over the whole mission"
    assert out["step_s"] == 1.0 and s["cep"] == "exact"        # the input is not changed
    assert simulation_info({"initial_alignment": "perfect", "steps": 3}) == {
        "initial_alignment": "perfect (true initial attitude, velocity and position)",
        "steps": 3}


def test_pareto_points_are_worded_from_their_status_codes():
    import types

    from insdesign import optimization as opt
    from insdesign.optimization import Infeasibility
    from insdesign.presentation.optimum import pareto_status_texts
    why = Infeasibility("friction", "sinusoidal", "coulomb_friction", 0.01, 0.005)
    curve = types.SimpleNamespace(status=[opt.OPTIMAL, opt.INFEASIBLE, opt.NOT_CONVERGED],
                                  solver_status=["Solve_Succeeded", "",
                                                 "Maximum_Iterations_Exceeded"],
                                  infeasibility=[None, why, None])
    assert pareto_status_texts(curve) == [
        "Solve_Succeeded",
        "Infeasible: turntable.max_torque 0.005 N*m cannot even overcome the Coulomb "
        "friction 0.01 N*m (exceeded by 0.005 N*m); no rotation law can move this table",
        "Maximum_Iterations_Exceeded"]
