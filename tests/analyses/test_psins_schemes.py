"""The published PSINS schemes (insdesign.models.rotation.indexing): the source's rows and
rotations reproduced by an independent composition, its timing, and its zero-phase
smoothing against scipy's filtfilt of the same filter."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.signal import filtfilt
from scipy.spatial.transform import Rotation

from insdesign.api import load_design
from insdesign.models.rotation import SCHEME_SOURCES, SCHEME_TIMINGS, law_from_design, scheme_law

#: PSINS demos/test_RSINS_2_axis.m, the rows of paras as printed there (k, Ux, Uy, Uz,
#: angle [deg]) before "paras(9:16,:)=paras([10,9,12,11,14,13,16,15],:)" and the y-z swap.
PSINS_2_AXIS = [(1, 0, 0, 1, 180), (2, 1, 0, 0, -180), (3, 0, 0, 1, 180), (4, 1, 0, 0, -180),
                (5, 1, 0, 0, -180), (6, 0, 0, 1, 180), (7, 1, 0, 0, -180), (8, 0, 0, 1, 180),
                (9, 0, 0, 1, -180), (10, 1, 0, 0, 180), (11, 0, 0, 1, -180),
                (12, 1, 0, 0, 180), (13, 1, 0, 0, 180), (14, 0, 0, 1, -180),
                (15, 1, 0, 0, 180), (16, 0, 0, 1, -180)]


def _psins_attitudes(rows, improved):
    """The block attitude after each row, composed as attrottt does (Cnb0 * rv2m(U
    angle): a turn about the block's own axis U), in the PSINS block frame, after the
    demo's reordering and its swap of the x and y columns."""
    rows = [list(r) for r in rows]
    if improved:
        rows[8:16] = [rows[i - 1] for i in (10, 9, 12, 11, 14, 13, 16, 15)]
    C, out = np.eye(3), []
    for _, ux, uy, uz, deg in rows:
        U = np.array([uy, ux, uz], float)                 # paras(:,2:3) = paras(:,[3,2])
        C = C @ Rotation.from_rotvec(U * math.radians(deg)).as_matrix()
        out.append(C)
    return out


#: This package's block axes in PSINS block axes' terms: x = PSINS y, y = -PSINS x.
M = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@pytest.mark.parametrize("name, improved", [("psins-16", True),
                                            ("psins-16-original", False)])
def test_the_two_axis_schemes_reproduce_the_source_rotations(name, improved):
    """At the middle of each rest, the law's C_bs is the source's block attitude (its
    rows composed independently), in this package's block axes, to rounding; the timing
    is the source's: 157.8 s rest, 315.6 s turn, 157.8 s rest per row."""
    law = scheme_law(name)
    assert law.period == pytest.approx(16 * (157.8 + 315.6 + 157.8))
    ref = _psins_attitudes(PSINS_2_AXIS, improved)
    t_rest = [157.8 + 631.2 * k + 315.6 + 157.8 for k in range(16)]   # after row k
    C = law.C_bs(np.array(t_rest))
    for k in range(16):
        np.testing.assert_allclose(C[k], M @ ref[k] @ M.T, atol=1e-12, err_msg=f"row {k}")
    # and before the first turn the block rests at the start
    np.testing.assert_allclose(law.C_bs(np.array([100.0]))[0], np.eye(3), atol=1e-12)
    assert SCHEME_SOURCES[name]["kind"] == "published"
    assert "WangShanpeng/PSINS" in SCHEME_SOURCES[name]["source"] or name != "psins-16"


def test_the_one_axis_scheme_is_the_source_sequence():
    """+180, -180, -180, +180 deg about z; 30 s rests either side of each 30 s turn."""
    law = scheme_law("psins-1axis-4")
    assert law.period == pytest.approx(4 * 90.0)
    t = np.array([30 + 90 * k + 30 + 15 for k in range(4)])
    ang = np.degrees(law.angles(t)[0])
    # 15 s from either turn the smoothing's tails, W tau/2 exp(-15 s / tau), remain:
    # 9.2e-7 deg measured
    np.testing.assert_allclose(ang, [180.0, 0.0, -180.0, 0.0], atol=2e-6)
    assert SCHEME_TIMINGS["psins-1axis-4"]["rotate_time"] == 30.0


def test_the_constant_rate_turn_is_psins_filtfilt_of_a_ramp():
    """attrottt's angle: a ramp over the turn, filtered forward and backward by the AR(1)
    filter of ar1coefs(ts, 10 ts) (scipy's filtfilt of the same coefficients, ts = 0.01 s
    here); the law's closed form agrees to 1e-6 of the turn's angle (measured 2.8e-7:
    the discrete filter against its continuous limit); the rate is the angle's
    derivative, and the peak acceleration W / (2 tau)."""
    law = scheme_law("psins-1axis-4")
    ts, tau, T = 0.01, 1.0, 30.0
    s = np.arange(-20.0, 60.0, ts)                # one row and its neighbours' rests
    ramp = np.clip(s / T, 0.0, 1.0) * math.pi
    a2 = math.exp(-ts / tau)
    ref = filtfilt([1 - a2], [1, -a2], ramp, padtype="constant", padlen=3000)
    ang = law.angles(s + 30.0)[0]                 # the first turn starts at the 30 s lead
    inner = (s > -15) & (s < 55)
    err = np.max(np.abs(ang[inner] - ref[inner])) / math.pi
    assert err < 1e-6
    a, r, c = law.evaluate(s + 30.0)
    np.testing.assert_allclose(r[0, 1:-1], np.gradient(a[0], ts)[1:-1], atol=1e-6)
    assert np.max(np.abs(c)) == pytest.approx(math.pi / T / (2 * tau), rel=1e-3)


def test_a_design_takes_the_source_timing_unless_it_sets_its_own():
    base = ["rotation.law=indexing", "rotation.scheme=psins-16",
            "turntable.angle_range=unlimited"]
    law = law_from_design(load_design(None, base))
    assert law.period == pytest.approx(10099.2) and law.profile == "constant-rate"
    own = law_from_design(load_design(None, base + ["rotation.dwell=60 s",
                                                    "rotation.rotate_time=10 s"]))
    assert own.period == pytest.approx(16 * 70.0) and own.lead == pytest.approx(30.0)
