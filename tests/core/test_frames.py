"""Frames, DCMs and quaternions: round trips, orthonormality, eq. (2) and eq. (4)."""

import numpy as np
import pytest
from hypothesis import assume, given
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from insdesign.core import frames as fr
from insdesign.core.errors import ArgumentError

finite = st.floats(-10.0, 10.0, allow_nan=False)
rotvecs = arrays(float, 3, elements=st.floats(-3.0, 3.0))
quats = arrays(float, 4, elements=st.floats(-1.0, 1.0)).filter(
    lambda q: np.linalg.norm(q) > 1e-3)


@given(quats)
def test_quat_dcm_round_trip_and_orthonormality(q):
    C = fr.quat_to_dcm(q)
    np.testing.assert_allclose(C @ C.T, np.eye(3), atol=1e-12)
    assert np.linalg.det(C) == pytest.approx(1.0, abs=1e-12)
    q2 = fr.dcm_to_quat(C)
    # q and -q are the same rotation
    assert abs(q2 @ fr.quat_normalize(q)) == pytest.approx(1.0, abs=1e-9)
    np.testing.assert_allclose(fr.quat_to_dcm(q2), C, atol=1e-12)


@given(rotvecs)
def test_rotvec_round_trip(r):
    assume(np.linalg.norm(r) < np.pi - 1e-6)   # the angle is wrapped into [0, pi]
    np.testing.assert_allclose(fr.quat_to_rotvec(fr.quat_from_rotvec(r)), r, atol=1e-9)


@given(quats, quats)
def test_product_composes_dcms_and_conjugate_inverts(p, q):
    p, q = fr.quat_normalize(p), fr.quat_normalize(q)
    np.testing.assert_allclose(fr.quat_to_dcm(fr.quat_mult(p, q)),
                               fr.quat_to_dcm(p) @ fr.quat_to_dcm(q), atol=1e-12)
    np.testing.assert_allclose(fr.quat_to_dcm(fr.quat_conj(p)), fr.quat_to_dcm(p).T,
                               atol=1e-12)
    ident = fr.quat_normalize(fr.quat_mult(p, fr.quat_conj(p)))
    np.testing.assert_allclose(ident, [1, 0, 0, 0], atol=1e-12)


@given(rotvecs, arrays(float, 3, elements=finite))
def test_quaternion_rotates_vectors_like_its_dcm(r, v):
    q = fr.quat_from_rotvec(r)
    qv = np.concatenate([[0.0], v])
    rotated = fr.quat_mult(fr.quat_mult(q, qv), fr.quat_conj(q))[1:]
    np.testing.assert_allclose(rotated, fr.quat_to_dcm(q) @ v, atol=1e-9)
    np.testing.assert_allclose(fr.dcm_from_rotvec(r) @ r, r, atol=1e-9)  # axis is fixed


def test_rot_z_and_skew():
    C = fr.rot("z", np.pi / 2)
    np.testing.assert_allclose(C @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    a, b = np.array([1.0, 2, 3]), np.array([-2.0, 0.5, 4])
    np.testing.assert_allclose(fr.skew(a) @ b, np.cross(a, b))
    assert fr.rot("x", np.zeros(5)).shape == (5, 3, 3)
    with pytest.raises(ArgumentError, match="axis must be one of 'x', 'y', 'z', not 'w'"):
        fr.rot("w", 0.0)


def test_small_rotation_vector_series():
    r = np.array([1e-10, -2e-10, 3e-10])
    np.testing.assert_allclose(fr.quat_to_rotvec(fr.quat_from_rotvec(r)), r, rtol=1e-9)


# ---------------------------------------------------------------- eq. (4)
def test_euler_hand_cases():
    # level, heading east: the nose (body y) points east, the right wing (body x) south
    D = fr.dcm_from_euler(np.pi / 2, 0.0, 0.0)
    np.testing.assert_allclose(D @ [0, 1, 0], [1, 0, 0], atol=1e-15)
    np.testing.assert_allclose(D @ [1, 0, 0], [0, -1, 0], atol=1e-15)
    # 30 deg nose up, heading north: the nose points north and up
    D = fr.dcm_from_euler(0.0, np.radians(30), 0.0)
    np.testing.assert_allclose(D @ [0, 1, 0], [0, np.cos(np.pi / 6), 0.5], atol=1e-15)
    # 20 deg right wing down, heading north
    D = fr.dcm_from_euler(0.0, 0.0, np.radians(20))
    assert (D @ [1, 0, 0])[2] == pytest.approx(-np.sin(np.radians(20)))


@given(st.floats(-7.0, 7.0), st.floats(-1.6, 1.6), st.floats(-3.2, 3.2))
def test_euler_dcm_is_the_product_of_elementary_rotations(h, p, r):
    """dcm_from_euler (written out element by element) is R_z(-heading) R_x(pitch)
    R_y(roll) of the package convention, and an orthonormal DCM."""
    D = fr.dcm_from_euler(h, p, r)
    np.testing.assert_allclose(D, fr.rot("z", -h) @ fr.rot("x", p) @ fr.rot("y", r),
                               atol=1e-15)
    np.testing.assert_allclose(D @ D.T, np.eye(3), atol=1e-15)


@given(st.floats(0, 2 * np.pi - 1e-9), st.floats(-1.5, 1.5), st.floats(-3.1, 3.1))
def test_euler_round_trip(h, p, r):
    out = fr.euler_from_dcm(fr.dcm_from_euler(h, p, r))
    np.testing.assert_allclose(out, (h, p, r), atol=1e-9)


# ---------------------------------------------------------------- eq. (2)
def test_position_hand_cases():
    B = fr.C_ne_from_position(0.0, 0.0)  # equator, Greenwich: east = e_y, north = e_z
    np.testing.assert_allclose(B, [[0, 1, 0], [0, 0, 1], [1, 0, 0]], atol=1e-15)
    lat, lon, alpha = fr.position_from_C_ne(B)
    assert (lat, lon, alpha) == pytest.approx((0, 0, 0), abs=1e-15)
    B = fr.C_ne_from_position(np.radians(55), np.radians(37.6), np.radians(10))
    np.testing.assert_allclose(B @ B.T, np.eye(3), atol=1e-15)
    out = fr.position_from_C_ne(B)
    np.testing.assert_allclose(np.degrees(out), [55, 37.6, 10], atol=1e-12)
    # up axis in e is the ellipsoid normal
    np.testing.assert_allclose(B[2], [np.cos(np.radians(55)) * np.cos(np.radians(37.6)),
                                      np.cos(np.radians(55)) * np.sin(np.radians(37.6)),
                                      np.sin(np.radians(55))], atol=1e-15)
