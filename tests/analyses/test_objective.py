"""The navigation-error objective: closed forms, the covariance analysis (an independent
path) for every statistic, alignment mode and rotation, dual-axis and heading-isolated
laws, the fast gyrocompass against align, the phase-robust objective, bad inputs."""

import math

import numpy as np
import pytest
from _objective_reference import NumpyReference

from insdesign.analyses.alignment import align
from insdesign.analyses.covariance import covariance_analysis
from insdesign.analyses.objective import (
    OBJECTIVES,
    NavigationObjective,
    end_times,
    gm_quadratic,
    shifted,
)
from insdesign.analyses.objective.initial import InitialAlignment
from insdesign.api import load_design
from insdesign.core import earth
from insdesign.core.errors import ArgumentError, DesignError
from insdesign.models.imu.spec import ImuSpec
from insdesign.models.rotation import (
    Indexing,
    NoRotation,
    Sinusoidal,
    law_from_design,
    scheme_positions,
)

DEG = math.pi / 180
STATIONARY = ['mission.profile=stationary', 'mission.segments=[]']
PERFECT = ['alignment.mode=perfect']
GYRO_HELD = ['alignment.mode=gyrocompass', 'alignment.rotation=none']
GYRO_LAW = ['alignment.mode=gyrocompass', 'alignment.rotation=law']
#: a 1-h flight with two turns and a climb
SHORT_FLIGHT = ['mission.duration=1 h',
                'mission.segments=[{kind="straight", duration="15 min"}, '
                '{kind="turn", duration="30 s", heading_change="90 deg"}, '
                '{kind="straight", duration="20 min"}, '
                '{kind="climb", duration="3 min", altitude_change="800 m"}, '
                '{kind="turn", duration="40 s", heading_change="-120 deg"}]']


def test_schuler_closed_form_for_an_east_accel_bias():
    # stationary at the equator (no Foucault coupling), heading north, no rotation:
    # dE(t) = b / w_s^2 (1 - cos w_s t), w_s^2 = g / (N + h)
    d = load_design(overrides=STATIONARY + [
        'mission.latitude=0 deg', 'mission.altitude=0 m', 'mission.heading=0 deg',
        'mission.duration=1 h', 'imu.accel.bias=["100 ug","0 ug","0 ug"]'])
    ob = NavigationObjective(d, sources=["accel.bias"], kind="final")
    b = 100e-6 * earth.G0
    _, rn = earth.principal_radii(0.0, 0.0)
    ws = math.sqrt(earth.gravity(0.0, 0.0) / rn)
    expected = b / ws ** 2 * (1 - math.cos(ws * 3600.0))
    assert ob.sigma(NoRotation()) == pytest.approx(expected, rel=5e-3)
    # the end-window statistic averages the same closed form over the last 10%
    ew = NavigationObjective(d, sources=["accel.bias"], kind="end-window")
    t = ew.ends.times
    closed = (b / ws ** 2 * (1 - np.cos(ws * t))) ** 2
    assert ew.sigma(NoRotation()) == pytest.approx(math.sqrt(ew.ends.weights @ closed),
                                                   rel=5e-3)


MODES = {"perfect": ['alignment.mode=perfect'],
         "given": ['alignment.mode=given', 'alignment.tilt=0.5 arcmin',
                   'alignment.heading=3 arcmin', 'alignment.velocity=0.05 m/s',
                   'alignment.position=20 m'],
         "gyrocompass-none": ['alignment.mode=gyrocompass', 'alignment.rotation=none'],
         "gyrocompass-law": ['alignment.mode=gyrocompass', 'alignment.rotation=law']}

LAWS = {"sinusoid": lambda: Sinusoidal(2.4, 120.0),
        "4-position": lambda: Indexing(scheme_positions("4-position", 60.0, 10.0),
                                       scheme="4-position"),
        "dual-axis": lambda: Sinusoidal(2.0, 200.0, "z", 1.5, 300.0),
        "none": lambda: NoRotation()}


def _statistic(ob, cov):
    """The objective's statistic of a covariance analysis (the independent path)."""
    idx = np.searchsorted(cov.t, ob.ends.times - 1e-6)
    assert np.allclose(cov.t[idx], ob.ends.times)
    if ob.kind == "final-cep":
        return cov.final_cep
    if ob.kind == "peak":
        return float(np.max(cov.horizontal_sigma[idx]))
    return math.sqrt(float(ob.ends.weights @ cov.horizontal_sigma[idx] ** 2))


@pytest.mark.parametrize("law", list(LAWS))
@pytest.mark.parametrize("mode", list(MODES))
def test_objective_is_the_covariance_of_the_design_alignment(mode, law):
    """For every alignment mode and rotation and every kind of law, each statistic of
    the objective equals the same statistic of the covariance analysis (a P-propagation
    of the augmented model from align's joint covariance: its own discretisation, Gauss
    nodes, noise handling). Measured on this 1-h flight with turns and a climb, over
    all modes and statistics: sinusoid (2.4 rad / 120 s, 7 deg per 1-s step) up to
    9.3e-4 (the law and the body attitude sampled at the step midpoints against the
    covariance's 4-node quadrature), 4-position 2.5e-4, dual-axis 4.3e-4, none 1.5e-4
    (the turns within a step); every mode is within these. Tolerances about 1.5x."""
    d = load_design(overrides=SHORT_FLIGHT + MODES[mode] + ['turntable.angle_range=unlimited'])
    lw = LAWS[law]()
    cov = covariance_analysis(d, law=lw)
    tol = {"sinusoid": 1.4e-3, "4-position": 4e-4, "dual-axis": 6.5e-4, "none": 2.5e-4}[law]
    kinds = OBJECTIVES if mode == "gyrocompass-law" else ("end-window", "final-cep")
    for kind in kinds:
        ob = NavigationObjective(d, kind=kind, phases=1)
        assert ob.sigma(lw) == pytest.approx(_statistic(ob, cov), rel=tol), kind


@pytest.mark.parametrize("vertical", ["none", "free"])
def test_the_other_vertical_channels_agree_with_the_covariance(vertical):
    """A 7-state navigation model (vertical channel held) and a free vertical channel,
    from the law's own gyrocompass: measured 3.1e-5 and 2.8e-5; tolerance 1e-4."""
    d = load_design(overrides=SHORT_FLIGHT + GYRO_LAW
                    + [f'analysis.vertical_channel={vertical}'])
    lw = Sinusoidal(2.4, 300.0)
    cov = covariance_analysis(d, law=lw)
    for kind in ("final", "final-cep"):
        ob = NavigationObjective(d, kind=kind, phases=1)
        assert ob.sigma(lw) == pytest.approx(_statistic(ob, cov), rel=1e-4), kind


@pytest.mark.parametrize("profile", ["stationary", "flight"])
def test_default_mission_agrees_with_the_covariance(profile):
    """The 3-h default mission from its gyrocompass: measured 6e-7 stationary, 3.5e-6
    on the flight (end-window); tolerance 1e-5 and 3e-5."""
    d = load_design(overrides=(STATIONARY if profile == "stationary" else [])
                    + ['alignment.mode=gyrocompass', 'alignment.rotation=none'])
    law = law_from_design(d)
    ob = NavigationObjective(d, phases=1)
    cov = covariance_analysis(d, law=law)
    tol = 1e-5 if profile == "stationary" else 3e-5
    assert ob.sigma(law) == pytest.approx(_statistic(ob, cov), rel=tol)


@pytest.mark.slow
def test_the_alignment_flips_the_ranking_of_issue_20():
    """Issue 20: from a perfect alignment 137.37 deg / 434.8 s beats 137.79 deg /
    2700 s (4432 vs 5305 m end-window); from the design's gyrocompass the ranking flips
    (20715 vs 20089 m), and the objective's order is the covariance's in both cases."""
    laws = [Sinusoidal(math.radians(137.37), 434.8), Sinusoidal(math.radians(137.79), 2700.0)]
    for mode, first_wins in (("perfect", True), ("gyrocompass", False)):
        d = load_design(overrides=[f'alignment.mode={mode}', 'alignment.rotation=none'])
        ob = NavigationObjective(d, phases=1)
        obj = ob.sigmas(laws)
        cov = [_statistic(ob, covariance_analysis(d, law=lw)) for lw in laws]
        assert (obj[0] < obj[1]) == first_wins == (cov[0] < cov[1]), mode
        np.testing.assert_allclose(obj, cov, rtol=3e-5)


def test_fast_gyrocompass_equals_align():
    """The compiled filter of the law-dependent gyrocompass against align itself
    (Joseph form, scaled): measured 6e-14 in P_nn and 3e-11 in P_nz (relative to the
    largest entry); tolerance 1e-9."""
    d = load_design(overrides=['alignment.mode=gyrocompass', 'alignment.rotation=law',
                               'turntable.angle_range=unlimited'])
    spec = ImuSpec.from_design(d)
    for law in (Sinusoidal(2.3, 434.8), LAWS["dual-axis"](), LAWS["4-position"](),
                Indexing(scheme_positions("16-position", 30.0, 5.0), scheme="16-position")):
        fast = InitialAlignment(d, spec, "baro-damped", fast=True).for_law(law)
        ref = align(d, law=law, spec=spec,
                    layout=InitialAlignment(d, spec, "baro-damped").layout(law))
        assert fast.sensor_names == tuple(ref.sensor_names)
        assert np.max(np.abs(fast.P_nn - ref.P_nav)) < 1e-9 * np.max(np.abs(ref.P_nav))
        assert np.max(np.abs(fast.P_nz - ref.P_nz)) < 1e-9 * np.max(np.abs(ref.P_nz))


def test_merged_sensor_states_equal_the_unmerged_filter(monkeypatch):
    """A level block turning about the vertical senses the constant g on its
    accelerometers: each accelerometer bias and the scale factor or misalignment that
    senses g drive the filter alike, so the fast gyrocompass filters their sum (3 states
    fewer on the default design). The cross covariances it returns equal those of the
    unmerged filter: measured 7.5e-15 in P_nn, 9.3e-13 in P_nz (relative to the largest
    entry; the g the block senses is constant to rounding); tolerance 5e-12."""
    from insdesign.analyses.objective import gyrocompass as G
    d = load_design(overrides=GYRO_LAW)
    spec = ImuSpec.from_design(d)
    law = Sinusoidal(2.4, 120.0)
    merged = InitialAlignment(d, spec, "baro-damped").for_law(law)
    assert merged.settings["states_merged"] == 3

    def unmerged(rows, vals, live, const):
        cols = np.flatnonzero(live)
        owner = np.full(rows.size, -1)
        owner[cols] = np.arange(cols.size)
        return cols, owner, np.where(live, 1.0, 0.0)
    monkeypatch.setattr(G, "_merge_proportional", unmerged)
    ref = InitialAlignment(d, spec, "baro-damped").for_law(law)
    assert ref.settings["states_merged"] == 0
    assert np.max(np.abs(merged.P_nn - ref.P_nn)) < 5e-12 * np.max(np.abs(ref.P_nn))
    assert np.max(np.abs(merged.P_nz - ref.P_nz)) < 5e-12 * np.max(np.abs(ref.P_nz))


def _dense_filter(A, Bz, Qnn, Qnz, d, qzz, Pnn, Pnz, Pzz, iv, hv, r):
    """The filter of kernels.gyrocompass.gyrocompass_filter on the dense augmented matrices,
    in the Joseph form (numpy, written apart from the compiled loop)."""
    N, nn, nz = Bz.shape
    P = np.block([[Pnn, Pnz], [Pnz.T, Pzz]])
    H = np.zeros((iv.size, nn + nz))
    H[np.arange(iv.size), iv] = hv
    R = r * np.eye(iv.size)
    for k in range(N):
        Phi = np.block([[A, Bz[k]], [np.zeros((nz, nn)), np.diag(d)]])
        Q = np.block([[Qnn[min(k, len(Qnn) - 1)], Qnz[min(k, len(Qnz) - 1)]],
                      [Qnz[min(k, len(Qnz) - 1)].T, np.diag(qzz)]])
        P = Phi @ P @ Phi.T + Q
        K = np.linalg.solve(H @ P @ H.T + R, H @ P).T
        J = np.eye(nn + nz) - K @ H
        P = J @ P @ J.T + K @ R @ K.T
    return P[:nn, :nn], P[:nn, nn:]


def test_compiled_gyrocompass_filter_equals_the_dense_filter():
    """kernels.gyrocompass.gyrocompass_filter (compiled with reordered sums, on its blocks) against
    the dense Joseph-form filter on seeded random inputs (Gauss-Markov and constant
    sensor states, per-step noise): measured 5e-16 in P_nn, 1.8e-15 in P_nz (relative to the
    largest entry); tolerance 2e-14."""
    from insdesign.kernels.gyrocompass import gyrocompass_filter
    rng = np.random.default_rng(20261222)
    N, nn, nz = 60, 5, 7
    A = np.eye(nn) + 0.05 * rng.standard_normal((nn, nn))
    Bz = 0.1 * rng.standard_normal((N, nn, nz))
    G = 0.01 * rng.standard_normal((N, nn, nn))
    Qnn = G @ np.swapaxes(G, 1, 2)
    d = np.r_[np.ones(nz - 2), 0.99, 0.95]
    qzz = np.r_[np.zeros(nz - 2), 1e-4, 3e-4]
    Qnz = np.zeros((N, nn, nz))
    Qnz[:, :, -2:] = 1e-5 * rng.standard_normal((N, nn, 2))
    L = rng.standard_normal((nn + nz, nn + nz))
    P0 = L @ L.T / (nn + nz) + np.eye(nn + nz)
    iv, hv, r = np.array([1, 2, 3]), np.array([1.0, 2.0, 0.5]), 0.01
    want = _dense_filter(A, Bz, Qnn, Qnz, d, qzz, P0[:nn, :nn], P0[:nn, nn:],
                         P0[nn:, nn:], iv, hv, r)
    got = gyrocompass_filter(A, Bz, Qnn, Qnz, d, qzz, P0[:nn, :nn].copy(),
                             P0[:nn, nn:].copy(), P0[nn:, nn:].copy(), iv, hv, r)
    for g, w in zip(got, want):
        assert np.max(np.abs(g - w)) < 2e-14 * np.max(np.abs(w))


def test_the_law_alignment_depends_on_the_law_and_none_does_not():
    d = load_design(overrides=STATIONARY + ['mission.duration=1 h',
                                            'alignment.mode=gyrocompass', 'alignment.rotation=law'])
    ob = NavigationObjective(d, phases=1)
    a, b = (ob.initial_state_terms(lw) for lw in (Sinusoidal(2.4, 120.0), NoRotation()))
    assert not np.allclose(a["P_nz"], b["P_nz"])
    d = d.with_overrides(['alignment.rotation=none'])
    ob = NavigationObjective(d, phases=1)
    a, b = (ob.initial_state_terms(lw) for lw in (Sinusoidal(2.4, 120.0), NoRotation()))
    np.testing.assert_array_equal(a["P_nz"], b["P_nz"])


def test_initial_state_terms_rebuild_the_alignment_term():
    """The pieces a caller can build the objective from: ``Y P_nn Y^T`` plus the cross
    terms with the kernel vectors gives the objective's alignment term."""
    d = load_design(overrides=SHORT_FLIGHT + GYRO_HELD)
    ob = NavigationObjective(d, phases=1, kind="final")
    law = Sinusoidal(2.4, 120.0)
    it = ob.initial_state_terms(law)
    Y = it["response"]
    assert Y.shape == (1, 2, 9) and len(it["kernel_index"]) == it["P_nz"].shape[1]
    sums = ob._sums(**ob._batch([law]))
    cov = np.einsum("mai,ij,mbj->mab", Y, it["P_nn"], Y)
    for c, where in enumerate(it["kernel_index"]):
        if where is None:
            continue
        arr, t, q = where
        k = (sums.dp if arr == "dp" else sums.dg)[t, 0, q].reshape(-1, 2)
        y = Y @ it["P_nz"][:, c]
        cov = cov + y[:, :, None] * k[:, None, :] + k[:, :, None] * y[:, None, :]
    assert ob.terms([law])["alignment"][0] == pytest.approx(np.trace(cov[0]), rel=1e-12)


def test_each_phase_is_the_covariance_of_the_shifted_law():
    """Phase p flies the law started p T / P into its cycle from the alignment of the
    unshifted law: the covariance analysis with that law and that alignment agrees:
    measured 3.1e-5 at offset 0 and 5.3e-4 at 100 s (the objective's 1-s grid: its
    misalignment term at that offset moves from 2.4e-3 to 4e-5 of the covariance's
    when the objective step goes from 1 s to 0.25 s; the covariance is converged at
    1 s to 1e-4). The mean is the root mean square of the phase values."""
    d = load_design(overrides=SHORT_FLIGHT + GYRO_LAW)
    law = Sinusoidal(2.4, 300.0)
    ob = NavigationObjective(d, phases=3, kind="final")
    vals = ob.phase_values(law)
    assert ob.phase_offsets(law).tolist() == pytest.approx([0.0, 100.0, 200.0])
    st = InitialAlignment(d, ob.spec, "baro-damped")
    al = align(d, law=law, spec=ob.spec, layout=st.layout(law))
    for off, v in zip(ob.phase_offsets(law), vals):
        cov = covariance_analysis(d, law=shifted(law, off), alignment=al)
        assert v == pytest.approx(cov.final_horizontal_sigma, rel=1e-3)
    assert ob.sigma(law) == pytest.approx(math.sqrt(np.mean(vals ** 2)), rel=1e-12)
    worst = NavigationObjective(d, phases=3, kind="final", phase_statistic="worst")
    assert worst.sigma(law) == pytest.approx(vals.max(), rel=1e-12)
    assert len(ob.phase_values(NoRotation())) == 1          # no period: one phase


@pytest.mark.slow
def test_the_phase_robust_objective_does_not_reward_timing_luck():
    """Issue 20's fragile case: a 16-position scheme with 1.244 s dwells on the default
    flight (perfect alignment), rotate 24.44 s vs 24.64 s: 2846 vs 1882 m at phase 0
    (a ratio of 1.51; the covariance gives 2844 and 1881 m, 6.1e-4: 24-s turns on the
    1-s grid); over 8 phases the mean values are 2341 vs 2205 m (1.06) and each law's
    phase values spread by more than 25%."""
    d = load_design(overrides=PERFECT + ['turntable.angle_range=unlimited'])
    one = NavigationObjective(d, phases=1)
    rob = NavigationObjective(d, phases=8)
    laws = [Indexing(scheme_positions("16-position", 1.244, r), scheme="16-position")
            for r in (24.44, 24.64)]
    p1 = one.sigmas(laws)
    cov = [_statistic(one, covariance_analysis(d, law=lw)) for lw in laws]
    np.testing.assert_allclose(p1, cov, rtol=1e-3)
    assert p1[0] / p1[1] > 1.4
    p8 = rob.sigmas(laws)
    assert abs(p8[0] / p8[1] - 1) < 0.1
    for lw in laws:
        v = rob.phase_values(lw)
        assert v.size == 8 and v.max() / v.min() > 1.25


def test_dual_axis_indexing_agrees_with_the_covariance_analysis():
    """A 16-position law drives both axes (C_bs = R_x(outer) R_z(inner))."""
    d = load_design(overrides=SHORT_FLIGHT + ['rotation.law=indexing',
                               'rotation.scheme=16-position', 'rotation.dwell=60 s',
                               'rotation.rotate_time=10 s', 'turntable.angle_range=unlimited',
                               'alignment.mode=gyrocompass', 'alignment.rotation=law'])
    law = law_from_design(d)
    assert law.axes == ("z", "x")
    ob = NavigationObjective(d, kind="end-window", substeps=4, phases=1)
    assert ob.sigma(law) == pytest.approx(_statistic(ob, covariance_analysis(d, law=law)),
                                          rel=2e-3)


def test_the_outer_axis_cancels_the_vertical_gyro_bias():
    """About the vertical alone a vertical gyro bias survives; the outer axis' flips
    modulate it."""
    d = load_design(overrides=STATIONARY + ['mission.duration=2 h',
                                            'imu.gyro.bias=["0 deg/h","0 deg/h","0.05 deg/h"]',
                                            'turntable.angle_range=unlimited'])
    ob = NavigationObjective(d, sources=["gyro.bias"], kind="final", phases=1)
    single = Indexing(scheme_positions("4-position", 60.0, 10.0), scheme="4-position")
    dual = Indexing(scheme_positions("16-position", 60.0, 10.0), scheme="16-position")
    assert ob.sigma(dual) < 0.1 * ob.sigma(single)


def test_a_batch_equals_the_laws_one_by_one():
    d = load_design(overrides=SHORT_FLIGHT + GYRO_LAW)
    ob = NavigationObjective(d, phases=2)
    laws = [Sinusoidal(2.4, 100.0), Sinusoidal(2.0, 333.0), NoRotation(),
            Indexing(scheme_positions("16-position", 30.0, 5.0), scheme="16-position"),
            Sinusoidal(1.0, 50.0, "z", 1.5, 70.0)]
    batch = ob.sigmas(laws)
    one = [ob.sigma(lw) for lw in laws]
    assert np.allclose(batch, one, rtol=1e-12, atol=0)
    b = ob.breakdown(laws[0])
    assert sum(math.copysign(v * v, v) for v in b.values()) == pytest.approx(
        one[0] ** 2, rel=1e-12)


@pytest.mark.parametrize("kind, substeps", [("end-window", 1), ("mission-rms", 1),
                                             ("final", 3)])
def test_the_compiled_pass_equals_the_numpy_reference(kind, substeps):
    """The compiled pass (kernels factored through the 9 error states at the end times,
    one loop over the grid) against the array products on the kernels themselves
    (tests/_objective_reference.py): every sensor term of a sinusoid, a dual-axis
    sinusoid, a 16-position indexing law and no rotation on a flight with turns and a
    climb. Anisotropic noise densities make the white-noise term law-dependent (the
    compiled pass then forms it per law)."""
    d = load_design(overrides=SHORT_FLIGHT + PERFECT + [
        'imu.gyro.arw=["0.002 deg/sqrt(h)","0.003 deg/sqrt(h)","0.004 deg/sqrt(h)"]'])
    fast = NavigationObjective(d, kind=kind, substeps=substeps, phases=1)
    ref = NumpyReference(NavigationObjective(d, kind=kind, substeps=substeps, phases=1))
    laws = [Sinusoidal(2.4, 100.0), Sinusoidal(1.0, 50.0, "z", 1.5, 70.0),
            Indexing(scheme_positions("16-position", 30.0, 5.0), scheme="16-position"),
            NoRotation()]
    got, want = fast.terms(laws), ref.terms(laws)
    assert set(got) == set(want) == set(fast.term_names)
    assert len(fast.term_names) == 11           # every sensor source group is exercised
    for name in want:
        assert np.all(want[name] > 0), name
        np.testing.assert_allclose(got[name], want[name], rtol=1e-12, atol=0,
                                   err_msg=name)


def test_heading_isolated_law_is_seen_alike_by_the_objective_and_the_covariance():
    """The isolated law's angles come from one place (its evaluate): the covariance
    engine and the objective agree on it as on any law, from the law's own alignment."""
    d = load_design(overrides=SHORT_FLIGHT + ['rotation.heading_isolation=on',
                               'rotation.law=indexing', 'rotation.scheme=4-position',
                               'rotation.dwell=100 s', 'rotation.rotate_time=10 s',
                               'turntable.angle_range=unlimited'] + GYRO_LAW)
    law = law_from_design(d)
    assert law.follows_vehicle
    ob = NavigationObjective(d, kind="final", substeps=4, phases=1)
    assert ob.sigma(law) == pytest.approx(_statistic(ob, covariance_analysis(d, law=law)),
                                          rel=2e-3)
    # a shifted isolated law shifts its command, not the vehicle's heading
    assert shifted(law, 30.0).follows_vehicle


def test_substeps_average_a_fast_turn():
    """A turn sampled at 1 s midpoints: at 10 s (the indexing family's shortest, 8 steps)
    four Gauss nodes per step change nothing visible; a 4 s turn needs them."""
    d = load_design(overrides=SHORT_FLIGHT + PERFECT)
    mid, fine = NavigationObjective(d, phases=1), NavigationObjective(d, substeps=4, phases=1)
    law = Indexing(scheme_positions("4-position", 60.0, 10.0), scheme="4-position")
    assert abs(mid.sigma(law) / fine.sigma(law) - 1) < 1e-4
    law = Indexing(scheme_positions("4-position", 60.0, 4.0), scheme="4-position")
    assert 5e-3 < abs(mid.sigma(law) / fine.sigma(law) - 1) < 5e-2


def test_gauss_markov_form_matches_the_exact_double_sum():
    rng = np.random.default_rng(3)
    a = rng.normal(size=(400, 2))
    ratio = 0.02
    R = np.exp(-ratio * np.abs(np.arange(400)[:, None] - np.arange(400)[None, :]))
    exact = np.einsum("in,ij,jn->n", a, R, a)
    assert gm_quadratic(a, ratio) == pytest.approx(exact, rel=1e-12)


def test_end_times_and_weights():
    f = end_times("final", 100, 2.0)
    assert f.index.tolist() == [100] and f.weights.tolist() == [1.0]
    assert end_times("final-cep", 100, 2.0).index.tolist() == [100]
    w = end_times("end-window", 10800, 1.0, 0.1)
    assert w.times[0] == pytest.approx(9720.0) and w.times[-1] == 10800.0
    assert w.weights.sum() == pytest.approx(1.0) and np.all(w.weights > 0)
    # trapezoid weights of a uniform average: the mean of t is the window's middle
    assert w.weights @ w.times == pytest.approx(10260.0)
    r = end_times("mission-rms", 10800, 1.0)
    # sigma(0) = 0: the first trapezoid half-weight is dropped with it
    h = r.times[0]
    assert r.window == 1.0 and r.weights.sum() + h / 2 / 10800 == pytest.approx(1.0)
    np.testing.assert_array_equal(end_times("peak", 10800, 1.0).times, r.times)
    assert OBJECTIVES[0] == "end-window"


def test_the_design_keys_select_the_statistic_and_the_phases():
    d = load_design(overrides=['analysis.objective=mission-rms'])
    assert NavigationObjective(d).kind == "mission-rms"
    ob = NavigationObjective(load_design())
    assert ob.kind == "end-window" and ob.phases == 4 and ob.phase_statistic == "mean"
    d = load_design(overrides=['analysis.objective_window=0.2',
                               'analysis.objective=final-cep',
                               'analysis.objective_phases=8',
                               'analysis.objective_phase_statistic=worst'])
    ob = NavigationObjective(d)
    assert ob.window == 0.0 and ob.kind == "final-cep"
    s = ob.settings()
    assert (s["phases"], s["phase_statistic"], s["alignment"]) == (8, "worst",
                                                                   "gyrocompass")


def test_bad_inputs_are_typed_errors_that_name_them():
    d = load_design(overrides=SHORT_FLIGHT)
    with pytest.raises(DesignError, match="analysis.objective: unknown objective 'max'"):
        NavigationObjective(d, kind="max")
    with pytest.raises(DesignError, match="analysis.objective_window"):
        NavigationObjective(d, window=1.5)
    with pytest.raises(ArgumentError, match=r"unknown error sources \['gyro.bogus'\]"):
        NavigationObjective(d, sources=["gyro.bogus"])
    with pytest.raises(ArgumentError, match="substeps must be a whole number >= 1"):
        NavigationObjective(d, substeps=0)
    with pytest.raises(DesignError, match="analysis.covariance_step"):
        NavigationObjective(d, dt=-1.0)
    with pytest.raises(DesignError, match="analysis.objective_phases"):
        NavigationObjective(d, phases=0)
    with pytest.raises(DesignError, match="analysis.objective_phase_statistic"):
        NavigationObjective(d, phase_statistic="median")
    with pytest.raises(DesignError, match="analysis.objective: 'max' is not one of"):
        load_design(overrides=['analysis.objective=max'])
