"""The passive matrices against scipy's Rotation, and the paper's printed (10), (12)."""

import numpy as np
import pytest
from hypothesis import given, strategies as st
from scipy.spatial.transform import Rotation

from tacan_core import frames

angles = st.floats(-4.0, 4.0, allow_nan=False)


@given(angles)
def test_elementary_rotations_are_scipy_passive(a):
    # A passive matrix is the transpose of scipy's active one about the same axis.
    for fn, axis in ((frames.rx, "x"), (frames.ry, "y"), (frames.rz, "z")):
        np.testing.assert_allclose(fn(a), Rotation.from_euler(axis, a).as_matrix().T, atol=1e-15)


@given(angles, angles, angles)
def test_attitude_matrix_is_intrinsic_zyx(roll, pitch, yaw):
    # T1 = Rx Ry Rz passive == (active intrinsic Z-Y'-X'' yaw, pitch, roll) transposed.
    active = Rotation.from_euler("ZYX", [yaw, pitch, roll]).as_matrix()
    np.testing.assert_allclose(frames.attitude_matrix(roll, pitch, yaw), active.T, atol=1e-14)


@given(angles, angles, angles)
def test_gimbal_matrix_matches_printed_eq12(a, g, b):
    ca, sa, cg, sg, cb, sb = np.cos(a), np.sin(a), np.cos(g), np.sin(g), np.cos(b), np.sin(b)
    printed = np.array([
        [cb * ca - sb * sa * sg, cb * sa + sb * sg * ca, -sb * cg],
        [-cg * sa, cg * ca, sg],
        [sb * ca + cb * sa * sg, sb * sa - cb * sg * ca, cg * cb]])
    np.testing.assert_allclose(frames.gimbal_matrix(a, g, b), printed, atol=1e-14)


def test_printed_eq10_first_row_is_wrong_and_corrected_form_is_right():
    phi, th, psi = 0.3, -0.4, 0.7
    t1 = frames.attitude_matrix(phi, th, psi)
    assert t1[0, 1] == pytest.approx(np.sin(psi) * np.cos(th), abs=1e-15)
    assert abs(t1[0, 1] - np.sin(psi) * np.sin(th)) > 0.1


def test_matrices_broadcast_and_are_orthonormal():
    a = np.linspace(-3, 3, 24).reshape(2, 3, 4)
    m = frames.attitude_matrix(a, 0.5 * a, -a)
    assert m.shape == (2, 3, 4, 3, 3)
    np.testing.assert_allclose(m @ np.swapaxes(m, -1, -2), np.broadcast_to(np.eye(3), m.shape),
                               atol=1e-14)


@given(st.floats(-1e6, 1e6, allow_nan=False))
def test_wrap_angle_range(a):
    w = frames.wrap_angle(a)
    assert -np.pi < w <= np.pi
    assert np.isclose(np.cos(w), np.cos(a), atol=1e-9) and np.isclose(np.sin(w), np.sin(a), atol=1e-9)


def test_wrap_angle_maps_minus_pi_to_pi():
    assert frames.wrap_angle(-np.pi) == np.pi
    assert frames.wrap_angle(np.pi) == np.pi
