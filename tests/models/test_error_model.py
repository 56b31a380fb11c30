"""Tests of the linear error model (5)-(7), the time-varying system and the engine."""

import math
import warnings

import control as ct
import numpy as np
import pytest
import scipy.linalg
from scipy.special import j0

from insdesign.core import earth
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.core.frames import skew
from insdesign.models import error_model as em
from insdesign.models.error_model import engine
from insdesign.models.rotation import NoRotation, Sinusoidal
from insdesign.models.trajectory import stationary_trajectory

LAT = math.radians(55.0)
DEG_H = math.radians(1.0) / 3600.0


def _random_dcm(rng):
    return scipy.linalg.expm(skew(rng.normal(size=3)))


# ------------------------------------------------------------------ nonlinear reference
def _rates(lat, h, V, C, f_s, w_s):
    """Nonlinear navigation equations (1): lat', lon', h', V', C' (ENU, C = C_ns)."""
    rm, rn = earth.principal_radii(lat, h)
    w_ie = earth.rate_n(lat)
    w_en = earth.transport_rate_n(lat, h, V)
    dlat = V[1] / rm
    dlon = V[0] / (rn * math.cos(lat))
    dV = C @ f_s - np.cross(2 * w_ie + w_en, V) + earth.gravity_n(lat, h)
    dC = C @ skew(w_s) - skew(w_ie + w_en) @ C
    return dlat, dlon, V[2], dV, dC


def _error(tr, co):
    """Error coordinates of a computed state relative to the true one (module docstring)."""
    lat, lon, h, V, C = tr
    rm, rn = earth.principal_radii(lat, h)
    S = co[4] @ C.T
    phi = 0.5 * np.array([S[2, 1] - S[1, 2], S[0, 2] - S[2, 0], S[1, 0] - S[0, 1]])
    return np.r_[(co[1] - lon) * rn * math.cos(lat), (co[0] - lat) * rm, co[2] - h,
                 co[3] - V, phi]


def _error_rate(tr, co, f_s, w_s, tau=0.05):
    """d(error)/dt along both flows: central differences in time, Richardson-extrapolated
    (a large ``tau`` keeps the round-off of ``(lat_c - lat) (M + h)`` small)."""
    def step(x, s):
        dlat, dlon, dh, dV, dC = _rates(x[0], x[2], x[3], x[4], f_s, w_s)
        return (x[0] + s * dlat, x[1] + s * dlon, x[2] + s * dh, x[3] + s * dV, x[4] + s * dC)

    def D(s):
        return (_error(step(tr, s), step(co, s)) - _error(step(tr, -s), step(co, -s))) / (2 * s)
    return (4 * D(tau) - D(2 * tau)) / 3


def _perturb(tr, e):
    lat, lon, h, V, C = tr
    rm, rn = earth.principal_radii(lat, h)
    return (lat + e[1] / rm, lon + e[0] / (rn * math.cos(lat)), h + e[2], V + e[3:6],
            scipy.linalg.expm(skew(e[6:9])) @ C)


@pytest.mark.parametrize("lat_deg,V", [(55.0, (150.0, 160.0, 5.0)), (-30.0, (-80.0, 200.0, -3.0)),
                                       (10.0, (0.0, 0.0, 0.0))], ids=["ne-climb", "south", "rest"])
def test_F_matches_jacobian_of_nonlinear_equations(lat_deg, V):
    rng = np.random.default_rng(7)
    lat = math.radians(lat_deg)
    C = _random_dcm(rng)
    f_n = np.array([0.3, -0.2, 9.9])
    f_s = C.T @ f_n
    w_s = rng.normal(size=3) * 1e-2
    tr = (lat, 0.4, 8000.0, np.array(V), C)
    F = em.nav_matrix(lat, 8000.0, V, f_n, vertical="free")
    scales = np.r_[200.0, 200.0, 50.0, 0.2, 0.2, 0.1, 2e-4, 2e-4, 1e-3]
    for _ in range(4):
        e = rng.normal(size=9) * scales
        d = 0.5 * (_error_rate(tr, _perturb(tr, e), f_s, w_s)
                   - _error_rate(tr, _perturb(tr, -e), f_s, w_s))
        lin = F @ e
        row_scale = np.abs(F) @ np.abs(e)
        assert np.all(np.abs(d - lin) <= 2e-5 * row_scale + 1e-14), (d - lin) / row_scale


def test_sensor_errors_enter_through_C_ns_eq7():
    rng = np.random.default_rng(1)
    C = _random_dcm(rng)
    sys = em.error_model(LAT, C_ns=C)
    assert list(sys.input_labels) == ["bax", "bay", "baz", "bgx", "bgy", "bgz"]
    assert list(sys.state_labels) == list(em.NAV_STATES)
    B = sys.B
    np.testing.assert_allclose(B[3:6, 0:3], C)
    np.testing.assert_allclose(B[6:9, 3:6], C)
    assert not np.any(B[0:3]) and not np.any(B[3:6, 3:6]) and not np.any(B[6:9, 0:3])
    # named indexing survives
    sub = sys["dN", "bgx"]
    assert sub.output_labels == ["dN"] and sub.input_labels == ["bgx"]


def test_vertical_options():
    g = float(earth.gravity(LAT, 0.0))
    rm, rn = earth.principal_radii(LAT, 0.0)
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        free = em.error_model(LAT, vertical="free")
    assert any(issubclass(x.category, em.UnstableVerticalWarning) for x in w)
    up = free.info.unstable_poles
    assert up.size == 1
    # the free vertical channel's pole: sqrt(-dg/dh), close to sqrt(2 g / R)
    assert abs(up[0].real / math.sqrt(2 * g / math.sqrt(rm * rn)) - 1) < 0.01
    baro = em.error_model(LAT, vertical="baro-damped")
    assert baro.info.unstable_poles.size == 0
    wv, z = em.BARO_NATURAL_FREQUENCY, em.BARO_DAMPING
    expected = np.roots([1, 2 * z * wv, wv ** 2])
    p = baro.poles()
    for q in expected:   # the Coriolis coupling to the horizontal shifts them by ~5e-7
        assert np.min(np.abs(p - q)) < 1e-4 * wv
    none = em.error_model(LAT, vertical="none")
    assert none.nstates == 7 and "dU" not in none.state_labels


@pytest.mark.parametrize("vertical", ["baro-damped", "none"])
def test_expm_matches_scipy(vertical):
    """The engine's one matrix exponential (compiled shared-power Taylor series, scaling
    and squaring for long steps) against scipy's Pade expm: the 9-state and the 7-state
    (padded) navigation matrices at several points of a flight, at the step and at the
    quadrature nodes, for steps from 0.01 s to 600 s (where the series gives way to
    scaling and squaring)."""
    Fs = em.nav_matrix(np.radians([10.0, 40.0, 70.0]), 1000.0, (200.0, 30.0, 1.0),
                       (0.5, 0.2, 9.8), vertical=vertical)
    for h in (0.01, 0.5, 1.0, 30.0, 600.0):
        sv = np.r_[h, h - em.gauss_nodes(h, 4)[0]]
        E = em.expm_steps(Fs, sv)
        assert E.shape == (3, 5) + Fs.shape[1:]
        for i, f in enumerate(Fs):
            for j, s in enumerate(sv):
                ref = scipy.linalg.expm(f * s)
                tol = 1e-14 if h <= 30.0 else 1e-10
                assert np.abs(E[i, j] - ref).max() <= tol * np.abs(ref).max(), (h, s)


def test_expm_of_general_matrices_and_bad_shapes():
    """Dense random matrices (no nilpotent structure: the series runs long, or scaling and
    squaring takes over) and a shape the engine does not take."""
    rng = np.random.default_rng(3)
    M = rng.normal(size=(5, 4, 4))
    E = em.expm_steps(M, [1.0, 0.25, 3.0])
    for k in range(5):
        for j, s in enumerate((1.0, 0.25, 3.0)):
            ref = scipy.linalg.expm(M[k] * s)
            np.testing.assert_allclose(E[k, j], ref, rtol=1e-11, atol=1e-12 * np.abs(ref).max())
    with pytest.raises(ArgumentError, match=r"at most 9 states.*\(2, 10, 10\)"):
        em.expm_steps(np.zeros((2, 10, 10)), [1.0])


def test_discretize_without_grid_attitude_and_block_attitude():
    """attitude=False leaves the step matrices unchanged; block_attitude reproduces the
    grid attitude at any subset of the times (flight and stationary)."""
    from insdesign.api import load_design
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    d = load_design()
    law = law_from_design(d)
    for traj in (build_trajectory(d), None):
        t = np.arange(0.0, 301.0) + (1000.0 if traj is not None else 0.0)
        full = em.discretize(t, law, traj, lat=LAT, layout=_tv_layout())
        bare = em.discretize(t, law, traj, lat=LAT, layout=_tv_layout(), attitude=False)
        assert bare.C_ns is None and bare.J is None
        for name in ("A", "Bz", "Gam"):
            np.testing.assert_array_equal(getattr(bare, name), getattr(full, name))
        C, J = em.block_attitude(law, em.resolve_trajectory(traj, LAT), t[::37])
        np.testing.assert_allclose(C, full.C_ns[::37], rtol=0, atol=1e-15)
        np.testing.assert_allclose(J, full.J[::37], rtol=0, atol=1e-15)


@pytest.mark.parametrize("vertical", ["baro-damped", "none"])
def test_flight_step_matrices_match_their_definition(vertical):
    """The compiled step quadrature along a flight (9 states, and 7 states embedded in 9)
    against its definition evaluated directly with scipy's expm, for a few steps."""
    from insdesign.api import load_design
    from insdesign.models.imu.spec import ImuSpec
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    d = load_design()
    spec, law, traj = ImuSpec.from_design(d), law_from_design(d), build_trajectory(d)
    layout = em.ErrorStateLayout.from_spec(spec, ("bias", "gauss-markov", "scale-factor"),
                                           vertical, 1)
    noise = em.noise_densities(spec)
    t = 2000.0 + np.arange(6.0)
    disc = em.discretize(t, law, traj, layout=layout, noise=noise)
    nn, nz, h = layout.n_nav, layout.n_sensor, 1.0
    tau, w = em.gauss_nodes(h, em.QUADRATURE_NODES)
    o = nn
    qgm = np.zeros(nz)
    qgm[layout.slices["gm_a"].start - o:layout.slices["gm_a"].stop - o] = \
        2 * noise["gm_sigma_a"] ** 2 / layout.gm_tau_accel
    qgm[layout.slices["gm_g"].start - o:layout.slices["gm_g"].stop - o] = \
        2 * noise["gm_sigma_g"] ** 2 / layout.gm_tau_gyro
    Fz = layout.sensor_dynamics()
    I1, I2 = engine._gm_step_integrals(np.where(Fz < 0, -1.0 / np.where(Fz < 0, Fz, -1.0),
                                                np.inf), h)
    qw = np.diag(np.concatenate([noise["vrw"], noise["arw"]]) ** 2)
    for k in range(t.size - 1):
        sm = traj.sample(np.array([t[k] + 0.5 * h]))
        F = em.nav_matrix(sm.lat[0], sm.alt[0], sm.V_n[0], sm.f_n[0], vertical)
        b = em.block_state(law, traj, t[k] + tau)
        H = layout.sensor_coupling(b.f_s, b.omega_is_s)                 # (nq, 6, nz)
        G = em.input_matrix(b.C_ns, vertical)                           # (nq, nn, 6)
        EG = np.array([scipy.linalg.expm(F * (h - tj)) for tj in tau]) @ G
        Gam = np.einsum("j,jab->ab", w, EG)
        Bz = np.einsum("j,jab,jbc,jc->ac", w, EG, H, np.exp(Fz[None] * tau[:, None]))
        Bm = np.einsum("j,jab,jbc->ac", w / h, G, H)
        Qnn = np.einsum("j,jab,bc,jdc->ad", w, EG, qw, EG) + (Bm * qgm * I2) @ Bm.T
        for got, ref in ((disc.A[k], scipy.linalg.expm(F * h)), (disc.Gam[k], Gam),
                         (disc.Bz[k], Bz), (disc.Qnn[k], Qnn), (disc.Qnz[k], Bm * qgm * I1)):
            assert got.shape == ref.shape
            assert np.abs(got - ref).max() <= 1e-13 * np.abs(ref).max()


def test_constant_response_matches_forced_response_without_rotation():
    """Stationary and not rotating, the model is LTI: compare with python-control."""
    t = np.arange(0.0, 7201.0, 10.0)
    bg = np.array([0.01, -0.02, 0.03]) * DEG_H
    ba = np.array([1e-4, -5e-5, 2e-4])
    r = em.constant_error_response(t, NoRotation(), lat=LAT, gyro_bias_s=bg, accel_bias_s=ba)
    sys = em.error_model(LAT)
    u = np.repeat(np.r_[ba, bg][:, None], t.size, axis=1)
    ref = ct.forced_response(sys, t, u).outputs.T
    scale = np.abs(ref).max(axis=0)
    assert np.all(np.abs(r.states - ref).max(axis=0) <= 1e-8 * scale)
    np.testing.assert_allclose(r.position_error_n, r.states[:, 0:3])


def _tv_layout():
    return em.ErrorStateLayout(terms=("bias", "scale-factor", "misalignment", "asymmetry"))


def test_engine_matches_python_control_time_varying_simulation():
    """The engine against ct.input_output_response of the nlsys, with the table rate in F."""
    law = Sinusoidal(math.radians(137.79), 60.0)
    layout = _tv_layout()
    rng = np.random.default_rng(11)
    z0 = np.zeros(layout.n_sensor)
    z0[:6] = np.r_[rng.normal(size=3) * 1e-3, rng.normal(size=3) * 0.05 * DEG_H]
    z0[6:] = rng.normal(size=layout.n_sensor - 6) * 1e-4
    t = np.arange(0.0, 601.0, 1.0)
    sys = em.error_system(law, lat=LAT, layout=layout)
    x0 = np.r_[np.zeros(9), z0]
    resp = ct.input_output_response(sys, t, 0.0, x0, solve_ivp_method="DOP853",
                                    solve_ivp_kwargs={"max_step": 1.0, "rtol": 1e-11,
                                                      "atol": 1e-16})
    ref = resp.outputs.T
    disc = em.discretize(t, law, lat=LAT, layout=layout)
    X = em.propagate_states(disc, np.zeros(9), z0)
    scale = np.abs(ref).max(axis=0)
    rel = np.abs(X - ref).max(axis=0) / scale
    assert np.all(rel < 1e-6), rel


def test_nlsys_without_max_step_is_the_documented_pitfall():
    """Without max_step, RK45 steps over the rotation and is silently wrong (documented)."""
    assert "max_step" in em.error_system.__doc__
    law = Sinusoidal(math.radians(137.79), 120.0)
    layout = em.ErrorStateLayout(terms=("bias",))
    b = 0.01 * DEG_H
    x0 = np.zeros(layout.n)
    x0[layout.index("bg_x")] = x0[layout.index("bg_y")] = b
    t = np.arange(0.0, 3601.0, 10.0)
    bad = ct.input_output_response(em.error_system(law, lat=LAT, layout=layout), t, 0.0,
                                   x0).outputs[:2, -1]
    good = em.constant_error_response(np.arange(0.0, 3601.0), law, lat=LAT,
                                      gyro_bias_s=(b, b, 0.0)).position_error_n[-1, :2]
    assert np.max(np.abs(bad - good)) > 0.5 * np.max(np.abs(good))


def _fig12_study():
    """The figure-1 study script, imported by its path (studies/ is not a package)."""
    import importlib.util
    import sys
    from pathlib import Path
    if "fig12_growth_ratio" not in sys.modules:
        path = Path(__file__).resolve().parents[2] / "studies" / "fig12_growth_ratio.py"
        spec = importlib.util.spec_from_file_location("fig12_growth_ratio", path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod          # dataclasses look the module up there
        spec.loader.exec_module(mod)
    return sys.modules["fig12_growth_ratio"]


def test_growth_ratio_matches_j0_figures_1_2():
    """Paper's figs 1-2 from the linear model (the study's sweep): ratio vs |J0(phi_m)|
    (eq. 13) within 0.02."""
    amps = np.radians(np.arange(0.0, 181.0, 1.0))
    r = _fig12_study().growth_ratio_vs_amplitude(amps, period=120.0, lat=LAT,
                                                 duration=3 * 3600.0)
    assert abs(r.growth_lat_ref) > 0.1 and abs(r.growth_lon_ref) > 0.1   # m/s, not tiny
    assert np.max(np.abs(np.abs(r.ratio_lat) - np.abs(j0(amps)))) < 0.02
    assert np.max(np.abs(np.abs(r.ratio_lon) - np.abs(j0(amps)))) < 0.02
    # the zero of J0: the growth nearly vanishes at 137.79 deg (sign change around it)
    i = int(np.argmin(np.abs(amps - math.radians(137.79))))
    assert abs(r.ratio_lat[i]) < 0.01 and r.ratio_lat[i - 10] > 0 > r.ratio_lat[i + 10]


def test_growth_ratio_one_period_shortcut_equals_the_whole_grid():
    """The study discretises one law period and repeats it (stationary and periodic); the
    engine on the whole grid gives the same position errors."""
    amps = np.radians([40.0, 137.79])
    study = _fig12_study()
    r = study.growth_ratio_vs_amplitude(amps, duration=1800.0)
    for i, a in enumerate(amps):
        c = em.constant_error_response(r.t, Sinusoidal(a, 120.0), lat=LAT,
                                       gyro_bias_s=(study.BIAS, study.BIAS, 0.0))
        np.testing.assert_allclose(r.position_error_n[i], c.position_error_n[:, :2],
                                   rtol=1e-9, atol=1e-9)
    with pytest.raises(ArgumentError, match="whole number of steps"):
        study.growth_ratio_vs_amplitude(amps, period=120.5)


def test_error_response_is_named_time_response():
    t = np.arange(0.0, 601.0, 1.0)
    resp = em.error_response(t, Sinusoidal(1.0, 120.0), np.r_[0, 0, 0, 1e-7, 0, 0], lat=LAT)
    assert isinstance(resp, ct.TimeResponseData)
    assert resp.output_labels[:3] == ["dE", "dN", "dU"]
    assert resp.input_labels == list(em.SENSOR_INPUTS)
    c = em.constant_error_response(t, Sinusoidal(1.0, 120.0), lat=LAT,
                                   gyro_bias_s=(1e-7, 0, 0))
    np.testing.assert_allclose(resp.outputs.T, c.states, rtol=1e-12, atol=1e-15)
    r2 = c.to_response()
    assert r2.output_labels == resp.output_labels
    np.testing.assert_array_equal(r2.outputs, resp.outputs)


def test_angle_sensor_error_only_affects_body_attitude_output():
    layout = em.ErrorStateLayout(terms=("bias", "angle-sensor"))
    disc = em.discretize(np.arange(0.0, 11.0), Sinusoidal(1.0, 60.0), lat=LAT, layout=layout)
    sl = layout.slices["angle"]
    o = layout.n_nav
    assert not np.any(disc.Bz[:, :, sl.start - o:sl.stop - o])
    sys = em.augmented_error_model(layout, LAT, C_ns=np.eye(3))
    Cout = sys.C
    # psi = phi - C_ns J eps: at zero table angle, the inner-angle error is a heading error
    iU = sys.output_labels.index("psiU")
    assert Cout[iU, layout.index("ang_inner")] == -1.0


def test_gauss_markov_and_sensor_coupling():
    layout = em.ErrorStateLayout(terms=("gauss-markov", "scale-factor", "misalignment",
                                        "asymmetry"),
                                 gm_tau_gyro=(100.0, 200.0, 300.0))
    d = layout.sensor_dynamics()
    np.testing.assert_allclose(d[3:6], [-1 / 100, -1 / 200, -1 / 300])
    f = np.array([0.1, 0.2, 9.8])
    w = np.array([1e-3, -2e-3, 0.1])
    H = layout.sensor_coupling(f, w)
    # r = H z, r = [da_s; dw_s]: the error model of insdesign.models.imu.spec, entry by entry
    col = {name: layout.index(name) - layout.n_nav for name in layout.names[layout.n_nav:]}
    expect = np.zeros_like(H)
    for i, a in enumerate("xyz"):
        expect[i, col[f"gma_{a}"]] = expect[3 + i, col[f"gmg_{a}"]] = 1.0   # biases
        expect[i, col[f"sfa_{a}"]] = f[i]                                   # scale factors
        expect[3 + i, col[f"sfg_{a}"]] = w[i]
        expect[3 + i, col[f"asg_{a}"]] = abs(w[i])                          # asymmetry
        for j, b in enumerate("xyz"):          # axis i senses the input about axis j
            if i != j:
                expect[i, col[f"ma_{a}{b}"]] = f[j]
                expect[3 + i, col[f"mg_{a}{b}"]] = w[j]
    np.testing.assert_array_equal(H, expect)
    # stacked over time, as the engine calls it
    Hk = layout.sensor_coupling(np.stack([f, 2 * f]), np.stack([w, -w]))
    np.testing.assert_array_equal(Hk[0], H)
    assert Hk[1, 0, col["sfa_x"]] == 2 * f[0] and Hk[1, 5, col["asg_z"]] == abs(w[2])


# ------------------------------------------------------------------ bad inputs
def test_pole_latitude_is_a_clear_error():
    """A latitude is a function argument here (designs are checked at load): ArgumentError,
    which is also a ValueError, naming the argument."""
    with pytest.raises(ArgumentError, match=r"\(lat\) is at or too near a pole"):
        em.error_model(math.radians(90.0))
    with pytest.raises(ArgumentError, match="89.99"):
        em.constant_error_response(np.arange(3.0), NoRotation(), lat=-math.pi / 2)
    with pytest.raises(ValueError):
        em.nav_matrix(float("nan"), 0.0, (0, 0, 0), (0, 0, 9.8))


def test_negative_correlation_time_is_a_clear_error():
    with pytest.raises(DesignError, match="correlation time"):
        em.ErrorStateLayout(terms=("gauss-markov",), gm_tau_gyro=(-1.0, 100.0, 100.0))


def test_other_bad_inputs():
    with pytest.raises(ArgumentError, match=r"'damped' \(vertical\) is not one of free"):
        em.error_model(LAT, vertical="damped")
    with pytest.raises(ArgumentError, match="time grid t must be uniform"):
        em.constant_error_response(np.array([0.0, 1.0, 3.0]), NoRotation(), lat=LAT)
    with pytest.raises(ArgumentError, match="unknown error term"):
        em.ErrorStateLayout(terms=("bias", "vibration"))
    with pytest.raises(ArgumentError, match=r"latitude \(lat, rad\)"):
        em.constant_error_response(np.arange(3.0), NoRotation())
    with pytest.raises(ArgumentError, match=r"sensor_errors must have shape \(6,\)"):
        em.error_response(np.arange(5.0), NoRotation(), np.zeros(5), lat=LAT)
    with pytest.raises(ArgumentError, match="no state 'dX'"):
        em.ErrorStateLayout().index("dX")


class _Moving:
    """A stationary trajectory that does not say so: forces the general per-step path."""

    stationary = False

    def __init__(self, lat):
        self._t = stationary_trajectory(lat, 0.0, 1e5)

    def sample(self, t):
        return self._t.sample(t)


def test_periodic_compaction_and_general_path_agree():
    law = Sinusoidal(math.radians(100.0), 30.0)
    layout = _tv_layout()
    t = np.arange(0.0, 301.0, 1.0)
    fast = em.discretize(t, law, lat=LAT, layout=layout)
    slow = em.discretize(t, law, _Moving(LAT), layout=layout)
    assert fast.periodic_steps == 30 and slow.periodic_steps == 300
    rng = np.random.default_rng(2)
    z0 = rng.normal(size=layout.n_sensor) * 1e-4
    a = em.propagate_states(fast, np.zeros(9), z0, u=np.r_[1e-4, 0, 0, 0, 1e-7, 0])
    b = em.propagate_states(slow, np.zeros(9), z0, u=np.r_[1e-4, 0, 0, 0, 1e-7, 0])
    scale = np.abs(b).max(axis=0)
    assert np.all(np.abs(a - b).max(axis=0) <= 1e-10 * scale)


def test_engine_along_the_flight_against_python_control():
    """Along the default flight F_n(t) varies: the engine freezes it at mid-step, a
    second-order scheme. Measured: 2.2e-7 relative at 1 s in straight flight; through the
    30 s turn at 20 min 3.5e-4 at a 1 s step, 3.6e-5 at 0.5 s, 8.9e-6 at 0.25 s."""
    from insdesign.api import load_design
    from insdesign.models.rotation import law_from_design
    from insdesign.models.trajectory import build_trajectory
    d = load_design()
    law, traj = law_from_design(d), build_trajectory(d)
    layout = _tv_layout()
    rng = np.random.default_rng(11)
    z0 = np.zeros(layout.n_sensor)
    z0[:6] = np.r_[rng.normal(size=3) * 1e-3, rng.normal(size=3) * 0.05 * DEG_H]
    z0[6:] = rng.normal(size=layout.n_sensor - 6) * 1e-4
    sys = em.error_system(law, traj, layout=layout)
    kw = {"solve_ivp_method": "DOP853",
          "solve_ivp_kwargs": {"max_step": 1.0, "rtol": 1e-11, "atol": 1e-16}}
    t = np.arange(300.0, 601.0, 1.0)           # straight and level
    ref = ct.input_output_response(sys, t, 0.0, np.r_[np.zeros(9), z0], **kw).outputs.T
    X = em.propagate_states(em.discretize(t, law, traj, layout=layout), np.zeros(9), z0)
    assert np.all(np.abs(X - ref).max(axis=0) / np.abs(ref).max(axis=0) < 1e-6)
    t = np.arange(1150.0, 1451.0, 1.0)         # through the first turn
    ref = ct.input_output_response(sys, t, 0.0, np.r_[np.zeros(9), z0],
                                   solve_ivp_method="DOP853",
                                   solve_ivp_kwargs={"max_step": 1.0, "rtol": 1e-11,
                                                     "atol": 1e-16}).outputs.T
    scale = np.abs(ref).max(axis=0)
    for step, tol in ((1.0, 1e-3), (0.25, 2e-5)):
        tt = np.arange(1150.0, 1451.0, step)
        X = em.propagate_states(em.discretize(tt, law, traj, layout=layout), np.zeros(9), z0)
        rel = np.abs(X[::int(round(1 / step))] - ref).max(axis=0) / scale
        assert np.all(rel < tol), (step, rel)


class _WrongPeriod(Sinusoidal):
    """A law whose ``period`` attribute (50 s) does not match its motion (60 s)."""

    def __init__(self):
        super().__init__(1.0, 60.0)
        self._true = Sinusoidal(1.0, 60.0)
        self.period = 50.0

    def _evaluate(self, t):
        return self._true._evaluate(t)


def test_compaction_refused_when_the_law_does_not_repeat():
    t = np.arange(0.0, 301.0, 1.0)
    disc = em.discretize(t, _WrongPeriod(), lat=LAT)
    assert disc.periodic_steps == 300
    ok = em.discretize(t, Sinusoidal(1.0, 60.0), lat=LAT)
    assert ok.periodic_steps == 60


@pytest.mark.parametrize("tau", [0.5, 10.0, 3600.0, 1e9])
def test_gauss_markov_step_integrals(tau):
    from scipy.integrate import quad
    h = 1.0
    I1, I2 = engine._gm_step_integrals(np.array([tau]), h)

    def g(u):
        return tau * -np.expm1(-u / tau)
    r1 = quad(lambda u: g(u) * np.exp(-u / tau), 0, h, epsabs=1e-16, epsrel=1e-13)[0]
    r2 = quad(lambda u: g(u) ** 2, 0, h, epsabs=1e-16, epsrel=1e-13)[0]
    assert I1[0] == pytest.approx(r1, rel=1e-10) and I2[0] == pytest.approx(r2, rel=1e-10)


def test_table_rate_matches_the_rotation_module_dual_axis():
    """omega_bs_s used for the sensed rate agrees with RotationLaw.omega_bs_s (16-position)."""
    from insdesign.api import load_design
    from insdesign.models.rotation import law_from_design
    d = load_design(None, ['rotation.law=indexing', 'rotation.scheme=16-position',
                           'turntable.angle_range=unlimited'])
    law = law_from_design(d)
    assert "x" in law.axes
    t = np.linspace(0.0, law.period, 2001)
    w, J, _ = em.table_motion(law, t)
    np.testing.assert_allclose(w, law.omega_bs_s(t), rtol=0, atol=1e-15)
