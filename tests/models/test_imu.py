"""IMU synthesis against the truth's rates, and error injection against its definitions."""

import math

import numpy as np
import pytest

from insdesign.api import load_design
from insdesign.core.errors import ArgumentError
from insdesign.core.frames import rot
from insdesign.core.units import DEG_PER_H
from insdesign.models.imu.errors import ImuErrors, gauss_markov
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.imu.synthesis import synthesize_increments
from insdesign.models.rotation import RotationLaw, Sinusoidal
from insdesign.models.trajectory import build_trajectory

H = 0.01


class _DualSine(RotationLaw):
    """A two-axis test law: sines on the inner (z) and outer (x) axes."""

    name = "test-dual"
    axes = ("z", "x")
    period = 60.0

    def _evaluate(self, t):
        w = 2 * math.pi / self.period
        a = np.array([2.0, 0.7])[:, None]
        k = np.array([1.0, 2.0])[:, None]
        return (a * np.sin(k * w * t), a * k * w * np.cos(k * w * t),
                -a * (k * w) ** 2 * np.sin(k * w * t))


@pytest.fixture(scope="module")
def turn_window():
    """20 s of the default flight around the first turn's entry, at 100 Hz."""
    traj = build_trajectory(load_design())
    t = 1195.0 + H * np.arange(2001)
    return traj, t, traj.sample(t, full=False)


@pytest.mark.parametrize("law", [Sinusoidal(2.405, 120.0), _DualSine()],
                         ids=["sinusoidal-z", "dual-axis"])
def test_increments_match_block_rate_and_specific_force(turn_window, law):
    """dtheta and dv equal the integrals of omega_is_s = C_sb omega_ib_b + omega_bs_s and
    f_s = C_sb f_b over each step (4-point Gauss-Legendre of the truth, an independent
    path), up to the O(h^3) truncation of the coning/sculling formulas they invert."""
    traj, t, truth = turn_window
    ang = law.angles(t)
    inner, outer = ang[0], (ang[1] if len(law.axes) > 1 else None)
    dth, dv, q_ns = synthesize_increments(truth, inner, outer)
    x, w = np.polynomial.legendre.leggauss(4)
    I_w, I_f = np.zeros_like(dth), np.zeros_like(dv)
    for xi, wi in zip(x, w):
        tm = t[:-1] + 0.5 * H * (xi + 1)
        mid = traj.sample(tm)
        C_bs = law.C_bs(tm)
        a, r, _ = law.evaluate(tm)
        # omega_bs_s for C_bs = R_x(o) R_z(i): R_z(i)^T [o', 0, 0] + [0, 0, i']
        w_bs = np.zeros((len(tm), 3))
        w_bs[:, 2] = r[0]
        if outer is not None:
            w_bs += np.einsum("nji,nj->ni", rot("z", a[0]), np.stack(
                [r[1], np.zeros_like(tm), np.zeros_like(tm)], axis=1))
        I_w += 0.5 * H * wi * (np.einsum("nji,nj->ni", C_bs, mid.omega_ib_b) + w_bs)
        I_f += 0.5 * H * wi * np.einsum("nji,nj->ni", C_bs, mid.f_b)
    assert np.abs(I_w / H).max() > 0.2 and np.abs(I_f / H).max() > 15
    assert np.abs(dth - I_w).max() < 2e-7 * H     # [rad]; rates up to 0.5 rad/s
    assert np.abs(dv - I_f).max() < 3e-5 * H      # [m/s]; specific force up to 19 m/s^2
    # q_ns is the true block attitude C_nb C_bs
    from insdesign.core.frames import quat_to_dcm
    st = traj.sample(t[::500])
    assert np.allclose(quat_to_dcm(q_ns[::500]), st.C_nb @ law.C_bs(t[::500]), atol=1e-12)


def _x(n=2000, seed=1):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 1e-3, (n, 3)), rng.normal(0, 0.1, (n, 3))


def test_constant_errors_follow_the_model():
    dth, dv = _x()
    M = np.array([[0, 1e-4, -2e-4], [3e-4, 0, 1e-4], [-1e-4, 2e-4, 0]])
    e = ImuErrors(gyro_bias=[1e-6, 0, -2e-6], gyro_scale_factor=[1e-4, -2e-4, 0],
                  gyro_asymmetry=[0, 5e-5, 0], gyro_misalignment=M,
                  accel_bias=[1e-3, 2e-3, 0], accel_scale_factor=[0, 0, 3e-4])
    y, z = e.apply(dth, dv, H)
    expect = dth + dth @ (M + np.diag([1e-4, -2e-4, 0])).T + np.abs(dth) * [0, 5e-5, 0] \
        + np.array([1e-6, 0, -2e-6]) * H
    assert np.allclose(y, expect, rtol=0, atol=1e-18)
    assert np.allclose(z, dv + dv * [0, 0, 3e-4] + np.array([1e-3, 2e-3, 0]) * H, atol=1e-16)
    assert e.seed is None and not e.random


def test_given_bias_is_exact():
    dth, dv = _x()
    b = 0.01 * DEG_PER_H
    e = ImuErrors.constant(gyro_bias_s=(b, 0, 0))
    y, z = e.apply(dth, dv, H)
    assert np.allclose((y - dth).sum(axis=0) / (len(y) * H), [b, 0, 0], rtol=1e-6, atol=0)
    assert np.array_equal(z, dv)


def test_white_noise_and_gauss_markov_statistics():
    n = 200_000
    z = np.zeros((n, 3))
    e = ImuErrors(gyro_noise=[1e-4, 2e-4, 0], accel_gm_sigma=[0, 1e-3, 0],
                  accel_gm_tau=[100.0, 5.0, 100.0], seed=7)
    y, v = e.apply(z, z, H)
    sd = y.std(axis=0)
    assert sd[0] == pytest.approx(1e-4 * math.sqrt(H), rel=0.01)
    assert sd[1] == pytest.approx(2e-4 * math.sqrt(H), rel=0.01)
    assert sd[2] == 0
    gm = v[:, 1] / H
    assert gm.std() == pytest.approx(1e-3, rel=0.1)   # 2000 s = 400 tau: ~5% sampling error
    lag = 100  # 1 s: autocorrelation exp(-1 / 5)
    r = np.corrcoef(gm[:-lag], gm[lag:])[0, 1]
    assert r == pytest.approx(math.exp(-lag * H / 5.0), abs=0.03)
    # seeded: same seed, same draw; another seed, another draw
    y2, _ = e.apply(z, z, H)
    y3, _ = e.with_seed(8).apply(z, z, H)
    assert np.array_equal(y, y2) and not np.allclose(y, y3)


def test_rate_random_walk_statistics_and_streaming():
    """A rate random walk K on the gyro y axis only, from a given start value: the walk's
    increments over 1000 s have variance K^2 1000 s (400 seeded realisations of the
    product's injection; tolerance: the two-sided 99.9 % chi-squared interval of 400
    draws, 0.78 .. 1.25; measured 1.06), its start is the given value, and the chunked
    stream is bit for bit the whole-mission apply."""
    K, dt, n = 1e-6, 1.0, 1001
    z = np.zeros((n, 3))
    ends = []
    for seed in range(400):
        e = ImuErrors(gyro_rrw=[0.0, K, 0.0], gyro_rw_initial=[0.0, 3e-6, 0.0], seed=seed)
        y, _ = e.apply(z, z, dt)
        if seed == 0:
            assert np.all(y[:, [0, 2]] == 0)
            # the first step is at the start value (the grid's linear interpolation
            # begins there): within one increment K sqrt(dt) of it
            assert abs(y[0, 1] / dt - 3e-6) < 5 * K
            st = e.stream(n, dt)
            parts = [st.apply(z[a:b], z[a:b])[0] for a, b in ((0, 7), (7, 500), (500, n))]
            assert np.array_equal(np.concatenate(parts), y)
        ends.append(y[-1, 1] / dt - y[0, 1] / dt)
    ratio = np.mean(np.square(ends)) / (K * K * (n - 1) * dt)
    assert 0.78 < ratio < 1.25, ratio


def test_gauss_markov_helper_is_stationary():
    rng = np.random.default_rng(3)
    x = gauss_markov(50_000, 1.0, [0.0, 2.0, 0.0], [1.0, 10.0, 1.0], rng)
    assert np.all(x[:, 0] == 0)
    assert x[:, 1].std() == pytest.approx(2.0, rel=0.05)


def test_from_spec_is_seeded_and_scaled():
    spec = ImuSpec.from_design(load_design())
    a, b = ImuErrors.from_spec(spec, 11), ImuErrors.from_spec(spec, 11)
    c = ImuErrors.from_spec(spec, 12)
    assert np.array_equal(a.gyro_bias, b.gyro_bias) and not np.allclose(a.gyro_bias,
                                                                        c.gyro_bias)
    assert a.seed == 11 and a.random
    # draws are of the spec's order: within 5 sigma
    assert np.all(np.abs(a.gyro_bias) < 5 * spec.gyro.bias)
    assert np.all(np.diag(a.gyro_misalignment) == 0)
    assert np.array_equal(a.gyro_noise, spec.gyro.noise_density)
    # many draws: sample sigma of the bias matches the spec
    draws = np.array([ImuErrors.from_spec(spec, s).accel_bias for s in range(400)])
    assert draws.std(axis=0) == pytest.approx(spec.accel.bias, rel=0.15)


def test_angle_readings():
    e = ImuErrors(angle_bias=[1e-5, 2e-5], angle_noise=[0, 0])
    i, o = e.angle_readings(np.zeros(4), None)
    assert np.allclose(i, 1e-5) and o is None
    with pytest.raises(ArgumentError, match="seed"):
        ImuErrors(angle_noise=[1e-5, 0]).angle_readings(np.zeros(3), None)


@pytest.mark.parametrize("kw, words", [
    ({"gyro_bias": [1, 2]}, "shape (3,)"),
    ({"gyro_noise": [-1, 0, 0]}, ">= 0"),
    ({"accel_gm_tau": [0, 1, 1]}, "> 0"),
    ({"gyro_misalignment": np.ones((2, 2))}, "shape (3, 3)"),
    ({"accel_bias": [np.nan, 0, 0]}, "finite"),
], ids=["bad-shape", "negative-noise", "zero-tau", "bad-matrix", "nan"])
def test_bad_errors(kw, words):
    with pytest.raises(ArgumentError) as exc:
        ImuErrors(**kw)
    assert words in str(exc.value)


def test_random_errors_need_a_seed():
    dth, dv = _x(10)
    with pytest.raises(ArgumentError, match="needs a seed"):
        ImuErrors(gyro_noise=[1e-4, 0, 0]).apply(dth, dv, H)


def test_synthesis_needs_two_instants(turn_window):
    _, t, truth = turn_window
    from dataclasses import replace
    one = replace(truth, t=truth.t[:1])
    with pytest.raises(ArgumentError, match="two"):
        synthesize_increments(one, np.zeros(1))


def test_lever_arm_adds_centripetal_and_tangential_force():
    """A block turning about z with its accelerometers 0.1 m off the axis: the extra
    specific force is omega' x r + omega x (omega x r), with omega the table rate."""
    from insdesign.models.trajectory import stationary_trajectory
    tr = stationary_trajectory(0.9, 0.0, 130.0)
    t = H * np.arange(12001)
    truth = tr.sample(t, full=False)
    law = Sinusoidal(2.405, 30.0)
    inner = law.angles(t)[0]
    r = np.array([0.1, 0.0, 0.0])
    _, dv0, _ = synthesize_increments(truth, inner)
    _, dv1, _ = synthesize_increments(truth, inner, lever_arm_s=r)
    tm = 0.5 * (t[1:] + t[:-1])
    _, w, wd = law.evaluate(tm)
    expect = np.stack([-w[0] ** 2 * r[0], wd[0] * r[0], np.zeros_like(tm)], axis=1)
    got = (dv1 - dv0) / H
    assert np.abs(got[5:-5] - expect[5:-5]).max() < 1e-3 * np.abs(expect).max()
    assert np.abs(expect).max() > 0.02
