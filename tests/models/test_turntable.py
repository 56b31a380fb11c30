"""Turntable model: torque, power and margins against closed forms; bad inputs."""

import math

import numpy as np
import pytest

from insdesign.api import load_design
from insdesign.core.errors import ArgumentError, DesignError, InfeasibleDesignError
from insdesign.models.limits import LIMITS, load_verdict, margin_text
from insdesign.models.rotation import (
    Indexing,
    NoRotation,
    Sinusoidal,
    TrapezoidalReversing,
    scheme_positions,
)
from insdesign.models.turntable import Turntable, sinusoid_load, sinusoid_peaks
from insdesign.models.turntable_load import turntable_load
from insdesign.presentation.limits import load_summary

DEG = math.pi / 180


def table(**kw):
    base = dict(inertia=0.05, max_torque=0.4, max_rate=20 * DEG, max_power=math.inf,
                angle_range=300 * DEG, viscous_friction=0.002, coulomb_friction=0.01)
    base.update(kw)
    return Turntable(**base)


def test_from_design_reads_the_turntable_section():
    tt = Turntable.from_design(load_design())
    assert tt.inertia.tolist() == [0.05, 0.05]
    assert tt.max_torque[0] == pytest.approx(0.4)
    assert tt.max_rate[0] == pytest.approx(20 * DEG)
    assert tt.angle_range[0] == pytest.approx(300 * DEG)
    assert math.isinf(tt.max_power[0])
    assert tt.coulomb_friction[0] == pytest.approx(0.01)


@pytest.mark.parametrize("A_deg, T, J, b, Tc", [(137.79, 120.0, 0.05, 0.002, 0.01),
                                                 (90.0, 10.0, 0.3, 0.0, 0.0),
                                                 (170.0, 30.0, 0.01, 0.05, 0.02)],
                         ids=["paper", "inertia-only", "friction-heavy"])
def test_sinusoid_closed_forms_match_the_sampled_torque(A_deg, T, J, b, Tc):
    law = Sinusoidal(A_deg * DEG, T)
    tt = table(inertia=J, viscous_friction=b, coulomb_friction=Tc, angle_range=math.inf)
    load = turntable_load(law, tt, samples=200_000)
    cf = sinusoid_peaks(A_deg * DEG, T, J, b, Tc)
    assert load.margin("torque").peak == pytest.approx(cf["torque"], rel=1e-6)
    assert load.margin("rate").peak == pytest.approx(cf["rate"], rel=1e-9)
    assert load.margin("angle_range").peak == pytest.approx(2 * A_deg * DEG, rel=1e-9)
    # time of the torque peak (torque is J acc + b rate + Tc sign(rate))
    tq = tt.torque("z", *law.evaluate(np.array([cf["torque_time"]]))[1:])
    assert abs(tq[0, 0]) == pytest.approx(cf["torque"], rel=1e-9)
    # mean |rate| = 4 A / T
    assert np.mean(np.abs(load.rate["z"])) == pytest.approx(cf["mean_rate"], rel=1e-6)


def test_the_sinusoid_loads_are_one_formula_on_numbers_and_casadi_symbols():
    """The optimiser's constraints (CasADi expressions of amplitude and period) and the
    numbers are the same formula: equal to the last bit at a point."""
    ca = pytest.importorskip("casadi")
    x = ca.MX.sym("x", 2)
    sym = sinusoid_load(x[0], x[1], 0.05, 0.002, 0.01, ca.sqrt)
    f = ca.Function("f", [x], [sym["torque"], sym["rate"], sym["acceleration"],
                               ca.vertcat(*sym["power"])])
    num = sinusoid_load(2.4, 120.0, 0.05, 0.002, 0.01)
    tq, rate, acc, power = (np.asarray(v, float).ravel() for v in f([2.4, 120.0]))
    assert tq[0] == num["torque"] and rate[0] == num["rate"]
    assert acc[0] == num["acceleration"] and power.tolist() == num["power"]
    assert sinusoid_peaks(2.4, 120.0, 0.05, 0.002, 0.01)["torque"] == num["torque"]
    assert max(num["power"]) == pytest.approx(turntable_load(
        Sinusoidal(2.4, 120.0), table(inertia=0.05, viscous_friction=0.002,
                                      coulomb_friction=0.01, angle_range=math.inf),
        samples=200_000).margin("power").peak, rel=1e-3)


def test_power_of_a_frictionless_sinusoid():
    # P = J phi'' phi' = -J A^2 w^3 sin cos, peak J A^2 w^3 / 2
    A, T, J = 2.0, 20.0, 0.2
    w = 2 * math.pi / T
    tt = table(inertia=J, viscous_friction=0, coulomb_friction=0)
    load = turntable_load(Sinusoidal(A, T), tt, samples=100_000)
    assert load.margin("power").peak == pytest.approx(J * A * A * w ** 3 / 2, rel=1e-8)
    assert np.allclose(load.power["z"], load.torque["z"] * load.rate["z"])


def test_trapezoidal_reversing_peak_torque_and_power():
    v, a, S = 10 * DEG, 2 * DEG, 300 * DEG
    tt = table(inertia=0.5, max_power=0.01)
    load = turntable_load(TrapezoidalReversing(v, S, a), tt, samples=400_000)
    peak = 0.5 * a + 0.002 * v + 0.01          # end of the acceleration phase
    assert load.margin("torque").peak == pytest.approx(peak, rel=1e-5)
    assert load.margin("power").peak == pytest.approx(peak * v, rel=1e-4)
    assert load.margin("rate").peak == pytest.approx(v, rel=1e-9)
    assert load.margin("angle_range").peak == pytest.approx(S, rel=1e-9)


def test_infeasible_law_is_diagnosed_with_numbers_and_time():
    # peak torque 0.05 * 2.4048 * (2 pi / 2)^2 ~ 1.19 N*m at a 2 s period
    law = Sinusoidal(2.40483, 2.0)
    tt = table(max_rate=1000 * DEG, angle_range=math.inf)
    load = turntable_load(law, tt)
    assert not load.feasible
    msg = load_verdict(load.margins)
    assert load_summary(load)["message"] == msg
    cf = sinusoid_peaks(2.40483, 2.0, 0.05, 0.002, 0.01)
    assert msg.startswith("This law is not feasible on this turntable: peak torque "
                          f"{cf['torque']:.3g} N*m > limit 0.4 N*m at t = ")
    t_peak = float(msg.split("at t = ")[1].split(" s")[0])
    # |torque| peaks twice per period, at the closed-form time and half a period later
    gap = (t_peak - cf["torque_time"]) % 1.0
    assert min(gap, 1.0 - gap) < 0.01
    assert [m.name for m in load.violations] == ["torque"]
    with pytest.raises(InfeasibleDesignError, match="^This law is not feasible on this "
                                                    "turntable: peak torque "):
        load.raise_if_infeasible()


def test_swing_beyond_the_cable_and_slip_rings():
    law = Sinusoidal(170 * DEG, 120.0)
    bad = turntable_load(law, table())
    assert [m.name for m in bad.violations] == ["angle_range"]
    assert load_verdict(bad.margins) == (
        "This law is not feasible on this turntable: swing 340 deg > limit 300 deg "
        "(axis z).")
    ok = turntable_load(law, table(angle_range=math.inf))
    assert ok.feasible and ok.margin("angle_range").margin == 1.0


def test_margin_fractions():
    law = Sinusoidal(137.79 * DEG, 120.0)
    load = turntable_load(law, table())
    m = load.margin("rate")
    assert m.margin == pytest.approx(1 - m.peak / (20 * DEG))
    assert load.feasible
    # the swing, 275.6 of 300 deg, is the smallest margin (8%)
    assert load_summary(load)["message"] == (
        "This law is feasible on this turntable; the smallest margin is 8% (swing "
        "276 deg <= limit 300 deg (axis z)).")
    assert margin_text(m) == "peak rate 7.21 deg/s <= limit 20 deg/s at t = 0.0 s (axis z)"
    s = load_summary(load)
    assert s["feasible"] and {d["name"] for d in s["margins"]} == {
        "torque", "rate", "power", "angle_range"}


def test_no_rotation_needs_no_torque():
    load = turntable_load(NoRotation(), table())
    assert load.margin("torque").peak == 0.0 and load.feasible


@pytest.mark.parametrize("field, value", [("inertia", -1.0), ("inertia", 0.0),
                                          ("max_torque", float("nan")),
                                          ("viscous_friction", -0.1),
                                          ("max_rate", math.inf)])
def test_bad_parameters_name_the_key(field, value):
    with pytest.raises(DesignError, match=f"turntable.{field}"):
        table(**{field: value})


def test_bad_axis_and_samples():
    tt = table()
    with pytest.raises(ArgumentError, match=r"unknown turntable parameters \['torque'\]"):
        tt.replace(torque=1.0)
    assert tt.replace(max_torque=0.5).max_torque.tolist() == [0.5, 0.5]
    with pytest.raises(DesignError, match="rotation.axis"):
        tt.axis("y")
    with pytest.raises(ArgumentError, match="samples must be at least 16, got 3"):
        turntable_load(Sinusoidal(1.0, 10.0), tt, samples=3)
    with pytest.raises(ArgumentError, match="duration must be a positive number"):
        turntable_load(Sinusoidal(1.0, 10.0), tt, duration=-1.0)
    load = turntable_load(Sinusoidal(1.0, 10.0), tt)
    with pytest.raises(ArgumentError, match="no margin 'torque' for axis 'x'"):
        load.margin("torque", "x")


def test_margin_words_name_the_limit_its_unit_and_an_impulsive_peak():
    """The one table of limits: each margin is worded with its display unit, an
    unlimited limit says so, and an instant rate reversal needs an infinite torque."""
    from insdesign.models.turntable_load import Margin
    assert margin_text(Margin("power", "x", 2.5, math.inf, 1.25)) == (
        "peak power 2.5 W <= limit no limit at t = 1.2 s (axis x)")
    assert margin_text(Margin("torque", "z", math.inf, 0.4, 30.0)) == (
        "peak torque infinite (an instant rate reversal) > limit 0.4 N*m at t = 30.0 s "
        "(axis z)")
    assert margin_text(Margin("angle_range", "z", 2 * math.pi, 300 * DEG)) == (
        "swing 360 deg > limit 300 deg (axis z)")
    assert {k: (v.key, v.unit) for k, v in LIMITS.items()} == {
        "torque": ("turntable.max_torque", "N*m"), "rate": ("turntable.max_rate", "deg/s"),
        "power": ("turntable.max_power", "W"),
        "angle_range": ("turntable.angle_range", "deg")}
    assert LIMITS["rate"].scale == pytest.approx(DEG)


# ===================================================================== gimbal dynamics

def _rot(axis, a):
    c, s = np.cos(a), np.sin(a)
    out = np.zeros(np.shape(a) + (3, 3))
    i, j = {"x": (1, 2), "y": (2, 0), "z": (0, 1)}[axis]
    k = 3 - i - j
    out[..., k, k] = 1.0
    out[..., i, i] = out[..., j, j] = c
    out[..., i, j], out[..., j, i] = -s, s
    return out


def _omega_from(C, t, h):
    """Body rate in the body's own axes from C(t) (frame to inertial): [w x] = C^T C'."""
    dC = (C(t + h) - C(t - h)) / (2 * h)
    W = np.swapaxes(C(t), -1, -2) @ dC
    return np.stack([W[..., 2, 1], W[..., 0, 2], W[..., 1, 0]], -1)


def test_gimbal_torques_are_the_rate_of_change_of_angular_momentum():
    """Euler's equations of the two gimbal bodies against an independent numerical
    derivative of their angular momenta, for a tumbling vehicle and both axes turning."""
    I = np.array([0.21, 0.33, 0.4])
    Jo = 0.15
    tt = Turntable(inertia=[I[2], Jo + I[0]], max_torque=1.0, max_rate=1.0,
                   block_inertia=I)

    def body(t):                                  # C_ib: a smooth tumble
        return (_rot("z", 0.3 * np.sin(0.7 * t) + 0.1 * t) @ _rot("y", 0.2 * np.cos(1.3 * t))
                @ _rot("x", 0.25 * np.sin(2.1 * t + 0.4)))

    def alpha(t):
        return 1.1 * np.sin(0.9 * t) + 0.3, 1.1 * 0.9 * np.cos(0.9 * t), \
            -1.1 * 0.81 * np.sin(0.9 * t)

    def beta(t):
        return 0.8 * np.cos(0.5 * t), -0.4 * np.sin(0.5 * t), -0.2 * np.cos(0.5 * t)

    def outer(t):
        return body(t) @ _rot("x", beta(t)[0])

    def inner(t):
        return outer(t) @ _rot("z", alpha(t)[0])

    t = np.linspace(0.3, 9.0, 23)
    h = 1e-4
    w_b = _omega_from(body, t, h)
    wd_b = (_omega_from(body, t + h, h) - _omega_from(body, t - h, h)) / (2 * h)
    tau_in, tau_out = tt.gimbal_torques(*alpha(t), *beta(t), w_b, wd_b)

    def H_s(tt_):                                  # inner body's momentum, inertial axes
        return np.einsum("nij,nj->ni", inner(tt_), I * _omega_from(inner, tt_, h))

    def H_o(tt_):
        return np.einsum("nij,nj->ni", outer(tt_), Jo * _omega_from(outer, tt_, h))

    k = 1e-3
    M_s = (H_s(t + k) - H_s(t - k)) / (2 * k)
    M_tot = M_s + (H_o(t + k) - H_o(t - k)) / (2 * k)
    inner_axis = inner(t)[:, :, 2]
    outer_axis = outer(t)[:, :, 0]
    assert np.allclose(tau_in, np.einsum("ni,ni->n", M_s, inner_axis), rtol=0, atol=2e-6)
    assert np.allclose(tau_out, np.einsum("ni,ni->n", M_tot, outer_axis), rtol=0, atol=2e-6)
    assert np.max(np.abs(tau_out)) > 0.05       # the test moves the bodies hard


def test_outer_axis_sees_the_inner_gimbal_inertia_of_the_inner_angle():
    """Still vehicle, inner axis at rest at angle a, outer sinusoid: tau = (J_o + I_x cos^2
    a + I_y sin^2 a) beta'' + b beta' (closed form)."""
    I = np.array([0.2, 0.5, 0.6])
    tt = Turntable(inertia=[0.6, 0.3], max_torque=1.0, max_rate=1.0, block_inertia=I,
                   viscous_friction=[0.0, 0.01])
    t = np.linspace(0, 10, 101)
    b, db, ddb = 0.7 * np.sin(t), 0.7 * np.cos(t), -0.7 * np.sin(t)
    for a in (0.0, 0.4, np.pi / 2):
        z = np.zeros_like(t)
        _, tau = tt.gimbal_torques(z + a, z, z, b, db, ddb)
        J = 0.3 - 0.2 + 0.2 * np.cos(a) ** 2 + 0.5 * np.sin(a) ** 2
        assert np.allclose(tau, J * ddb + 0.01 * db, rtol=0, atol=1e-14)
        assert tt.outer_inertia(a) == pytest.approx(J, rel=1e-14)


def test_vehicle_motion_and_the_load_on_a_manoeuvring_vehicle():
    from insdesign.models.trajectory import build_trajectory
    from insdesign.models.turntable import vehicle_motion, vehicle_torque_bounds
    d = load_design()
    m = vehicle_motion(build_trajectory(d))
    assert m.t.size > 100 and m.peak_acceleration > 1e-3
    # the angular acceleration: a central difference, checked with a coarser one
    tr = build_trajectory(d)
    wd = np.gradient(tr.sample(m.t).omega_ib_b[:, 2], m.t)
    smooth = np.abs(np.diff(m.omega_dot_ib_b[:, 2], prepend=0)) < 1e-3
    assert np.allclose(wd[smooth][1:-1], m.omega_dot_ib_b[smooth, 2][1:-1], atol=2e-3)
    still = vehicle_motion(build_trajectory(load_design(overrides=[
        "mission.profile=stationary"])))
    assert still.t.size == 0 and still.peak_acceleration == 0.0
    tt = Turntable.from_design(d)
    law = Sinusoidal(2.4, 120.0)
    moving = turntable_load(law, tt, motion=m)
    at_rest = turntable_load(law, tt)
    assert moving.margin("torque").peak > at_rest.margin("torque").peak
    assert moving.still_peak_torque["z"] == pytest.approx(at_rest.margin("torque").peak)
    # the optimiser's bound holds over the mission, for a single and a dual-axis law
    B = vehicle_torque_bounds(tt, m, ("z",))
    dev = np.abs(moving.mission_torque["z"] - tt.gimbal_torques(
        *law.evaluate(m.t), *(np.zeros(m.t.size),) * 3)[0])
    assert np.max(dev) <= B["z"] * (1 + 1e-12)
    tt2 = Turntable(inertia=[0.4, 0.7], max_torque=1.0, max_rate=1.0,
                    block_inertia=[0.3, 0.35, 0.4])
    dual = Indexing(scheme_positions("16-position", 30.0, 12.0), scheme="16-position")
    a, da, dda = dual.evaluate(m.t)
    tq = tt2.gimbal_torques(a[0], da[0], dda[0], a[1], da[1], dda[1],
                            m.omega_ib_b, m.omega_dot_ib_b)
    tq0 = tt2.gimbal_torques(a[0], da[0], dda[0], a[1], da[1], dda[1])
    B = vehicle_torque_bounds(tt2, m, ("z", "x"), float(np.max(np.abs(da[0]))),
                              float(np.max(np.abs(da[1]))), simultaneous=False)
    for i, ax in enumerate("zx"):
        assert np.max(np.abs(tq[i] - tq0[i])) <= B[ax]


@pytest.mark.parametrize("block, match", [
    ([0.1, 0.1, 0.5], "triangle inequality"),
    ([0.3, 0.3, 0.2], "differs from the block's z inertia"),
    ([0.6, 0.1, 0.05], "triangle inequality"),
    ([-1.0, 0.1, 0.05], "three positive, finite principal inertias")])
def test_block_inertia_is_checked_against_the_axes(block, match):
    with pytest.raises(DesignError, match=match):
        Turntable(inertia=[0.05, 0.5], max_torque=1.0, max_rate=1.0, block_inertia=block)
    with pytest.raises(DesignError, match="the outer axis carries the block"):
        Turntable(inertia=[0.05, 0.02], max_torque=1.0, max_rate=1.0,
                  block_inertia=[0.03, 0.03, 0.05])


def test_block_inertia_is_a_design_key_with_units():
    d = load_design(overrides=['turntable.inertia=["0.4 kg*m^2", "0.6 kg*m^2"]',
                               'turntable.block_inertia=["0.3 kg*m^2", "0.35 kg*m^2", '
                               '"0.4 kg*m^2"]'])
    tt = Turntable.from_design(d)
    assert tt.principal_inertia.tolist() == [0.3, 0.35, 0.4]
    assert tt.outer_gimbal_inertia == pytest.approx(0.3)
    assert d.display("turntable.block_inertia") == ["0.3 kg*m^2", "0.35 kg*m^2",
                                                    "0.4 kg*m^2"]
