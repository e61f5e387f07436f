"""The realisation step on its own: ``boresight_of`` and ``pointing_error_of`` (the step
``solve`` uses, public for angles that come from elsewhere, such as a servo's output)."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from tacan_core import InputError, Mast, ShipState, solve
from tacan_core.kinematics import frames
from tacan_core.kinematics.solver import boresight_of, pointing_error_of

MAST = Mast(offset=50.0, bearing=math.pi / 3, height=30.0)
angle = st.floats(-math.pi, math.pi, allow_nan=False)


@settings(max_examples=200, deadline=None)
@given(angle, st.floats(-1.2, 1.2), st.floats(-1.2, 1.2), st.floats(-1, 1), angle, angle, angle)
def test_boresight_is_the_antenna_x_axis_through_the_matrices(k, roll, pitch, yaw, a, g, b):
    """Against frames' passive matrices: b = Rz(K)ᵀ T1ᵀ Tᵀ e_x (eqs. 10, 12)."""
    ship = ShipState((1.0, 2.0, 3.0), k, roll, pitch, yaw)
    m = (frames.gimbal_matrix(a, g, b) @ frames.attitude_matrix(roll, pitch, yaw)
         @ frames.rz(k))
    got = boresight_of(ship, a, g, b)
    np.testing.assert_allclose(got, m[0], rtol=0, atol=1e-14)


def test_level_ship_error_is_the_elevation_offset():
    """Ship level: α = Ψk, γ = 0, β = βk aim exactly; β off by δ misses by |δ| (analytic)."""
    ship = ShipState((0.0, 0.0, 0.0), 0.3)
    target = (1000.0, 400.0, -300.0)
    sol = solve(MAST, ship, target)
    assert sol.gamma == pytest.approx(0.0, abs=1e-15)
    delta = np.array([-0.2, -1e-6, 0.0, 1e-6, 0.3])
    err = pointing_error_of(MAST, ship, target, sol.alpha, sol.gamma, sol.beta + delta)
    np.testing.assert_allclose(err, np.abs(delta), rtol=1e-9, atol=1e-15)


def test_solve_pointing_error_is_this_step_at_its_own_angles():
    ship = ShipState(np.array([[200.0, 100.0, -2.0]] * 3), 0.5, [0.3, -0.2, 0.1], 0.1, 0.05)
    target = (1000.0, 500.0, -150.0)
    sol = solve(MAST, ship, target, lever_arm=False)    # a real error to reproduce
    got = pointing_error_of(MAST, ship, target, sol.alpha, sol.gamma, sol.beta)
    np.testing.assert_allclose(got, sol.pointing_error, rtol=1e-12)
    assert got.min() > 1e-3
    np.testing.assert_allclose(boresight_of(ship, sol.alpha, sol.gamma, sol.beta), sol.boresight,
                               rtol=0, atol=1e-15)


def test_bad_input_names_the_field():
    ship = ShipState((0.0, 0.0, 0.0), 0.0)
    with pytest.raises(InputError, match="^beta: non-finite"):
        pointing_error_of(MAST, ship, (1.0, 0.0, 0.0), 0.0, 0.0, [0.0, math.nan])
    with pytest.raises(InputError, match="^alpha: .*do not broadcast"):
        boresight_of(ship, [0.0, 0.1], 0.0, [0.0, 0.1, 0.2])
    with pytest.raises(InputError, match="^ship: expected a ShipState"):
        boresight_of((0, 0, 0), 0.0, 0.0, 0.0)


# ------------------------------------------------------------------ the realisation stage
def _matrix_oracle(mast, ship, target, angles):
    """The realisation by 3x3 matrix products of frames.py (an independent formulation
    of the closed forms the numba kernel runs): boresight, true platform centre, line of
    sight, range, pointing error, and the twist by quaternion projection (scipy)."""
    from scipy.spatial.transform import Rotation

    t1 = frames.attitude_matrix(ship.roll, ship.pitch, ship.yaw)      # ship <- heading
    to_ship = t1 @ frames.rz(ship.heading)                             # ship <- NED
    m = frames.gimbal_matrix(*angles.T) @ to_ship                      # rows: antenna axes, NED
    f_true = ship.position + np.einsum("nji,j->ni", to_ship, np.asarray(mast.lever_arm))
    los = target - f_true
    rng = np.linalg.norm(los, axis=1)
    unit = los / rng[:, None]
    bore = m[:, 0]
    err = np.arctan2(np.linalg.norm(np.cross(bore, unit), axis=1), np.sum(bore * unit, axis=1))
    # ideal antenna frame: x on the line of sight, y horizontal (z down x l), z = x × y
    y_d = np.stack([-unit[:, 1], unit[:, 0], np.zeros(len(unit))], axis=1)
    y_d /= np.linalg.norm(y_d, axis=1)[:, None]
    ideal = np.stack([unit, y_d, np.cross(unit, y_d)], axis=2)       # columns: axes
    q = Rotation.from_matrix(np.transpose(m, (0, 2, 1)) @ np.transpose(ideal, (0, 2, 1))).as_quat()
    twist = 2 * np.arctan2(np.sum(q[:, :3] * unit, axis=1), q[:, 3])
    twist = np.remainder(twist + np.pi, 2 * np.pi) - np.pi
    return err, twist, rng, bore, unit, f_true


def test_realise_takes_integer_inputs_as_floats():
    """Positions, angles and targets given as integers are the same numbers as floats
    (the compiled kernel takes float64 alone): checked against the matrix products."""
    from tacan_core.platform.realisation import realise

    ship = ShipState(np.array([[10, -20, 3], [0, 5, -1], [7, 7, 0]]), np.array([0, 1, -2]),
                     np.array([0, 0, 1]), np.zeros(3, dtype=int), np.array([1, 0, 0]))
    target = np.array([[2000, 300, -400], [-1500, 800, -50], [100, -3000, -900]])
    angles = np.array([[0, 0, 0], [1, 0, -1], [-2, 1, 0]])
    got = realise(MAST, ship, target, angles)
    float_ship = ShipState(*(np.asarray(getattr(ship, a), float)
                             for a in ("position", "heading", "roll", "pitch", "yaw")))
    err, twist, rng, bore, unit, f_true = _matrix_oracle(MAST, float_ship, target.astype(float),
                                                         angles.astype(float))
    np.testing.assert_allclose(got.pointing_error, err, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got.twist_error, twist, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(got.range, rng, rtol=1e-12)
    np.testing.assert_allclose(got.boresight, bore, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.line_of_sight, unit, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.true_platform_centre, f_true, rtol=1e-12)


def test_realise_matches_matrix_products_and_swing_twist():
    from tacan_core.platform.realisation import realise

    gen = np.random.default_rng(7)
    n = 400
    ship = ShipState(gen.uniform(-50, 50, (n, 3)), gen.uniform(-np.pi, np.pi, n),
                     gen.uniform(-0.5, 0.5, n), gen.uniform(-0.3, 0.3, n), gen.uniform(-0.2, 0.2, n))
    target = gen.uniform(-2e4, 2e4, (n, 3)) * [1, 1, 0.2] + [0, 0, -3e3]
    sol = solve(MAST, ship, target)
    angles = np.stack([sol.alpha, sol.gamma, sol.beta], axis=1) + gen.normal(0, 0.05, (n, 3))
    got = realise(MAST, ship, target, angles)
    err, twist, rng, bore, unit, f_true = _matrix_oracle(MAST, ship, target, angles)
    assert err.max() > 0.05 and np.abs(twist).max() > 0.05          # not a trivial case
    np.testing.assert_allclose(got.pointing_error, err, rtol=1e-10, atol=1e-14)
    np.testing.assert_allclose(got.twist_error, twist, rtol=0, atol=1e-12)
    np.testing.assert_allclose(got.range, rng, rtol=1e-14)
    np.testing.assert_allclose(got.boresight, bore, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.line_of_sight, unit, rtol=0, atol=1e-14)
    np.testing.assert_allclose(got.true_platform_centre, f_true, rtol=1e-14, atol=1e-12)
    # solve measures its own command the same way (numpy evaluation of the same functions)
    at_command = realise(MAST, ship, target, np.stack([sol.alpha, sol.gamma, sol.beta], axis=1))
    np.testing.assert_allclose(at_command.pointing_error, sol.pointing_error, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(at_command.range, sol.range, rtol=1e-15)
    # any memory layout of the inputs: the same numbers
    f_order = realise(MAST, ship, np.asfortranarray(target), np.asfortranarray(angles))
    np.testing.assert_array_equal(f_order.pointing_error, got.pointing_error)
    np.testing.assert_array_equal(f_order.twist_error, got.twist_error)


@pytest.mark.parametrize("every", [1, 2, 7, 16, 400, 401, 1000])
def test_output_every_keeps_every_kth_vector_and_every_error(every):
    """``output_every = k``: the errors of every sample, and range, boresight, line of
    sight and platform centre of samples 0, k, 2k, .. (ceil(N / k) of them), each the
    same number as in the full realisation, in the kernel and in the numpy fallback."""
    from tacan_core.platform import _kernels
    from tacan_core.platform.realisation import realise

    gen = np.random.default_rng(11)
    n = 400
    ship = ShipState(gen.uniform(-50, 50, (n, 3)), gen.uniform(-np.pi, np.pi, n),
                     gen.uniform(-0.5, 0.5, n), gen.uniform(-0.3, 0.3, n), gen.uniform(-0.2, 0.2, n))
    target = gen.uniform(-2e4, 2e4, (n, 3)) * [1, 1, 0.2] + [0, 0, -3e3]
    angles = gen.normal(0, 0.5, (n, 3))
    full = realise(MAST, ship, target, angles)
    part = realise(MAST, ship, target, angles, output_every=every)
    kept = -(-n // every)
    assert part.range.shape == (kept,) and part.boresight.shape == (kept, 3)
    np.testing.assert_array_equal(part.pointing_error, full.pointing_error)
    np.testing.assert_array_equal(part.twist_error, full.twist_error)
    for name in ("range", "boresight", "line_of_sight", "true_platform_centre"):
        np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[::every])
    inputs, out = _kernel_args(n, 12)
    out = [out[0], out[1], np.empty(kept), *(np.empty((3, kept)) for _ in range(3))]
    arrays = [x.copy() for x in out]
    _kernels.realise_run(*inputs, *out, every)
    _kernels._realise_arrays(*inputs, *arrays, every)
    for got, want in zip(arrays, out):
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)


@pytest.mark.parametrize("bad", [0, -3, 1.5, True, "2", None])
def test_output_every_refuses_what_is_not_a_whole_number_from_one(bad):
    from tacan_core.errors import InputError
    from tacan_core.platform.realisation import realise

    ship = ShipState(np.zeros((2, 3)), np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
    with pytest.raises(InputError) as err:
        realise(MAST, ship, np.array([[1e3, 0, -100]] * 2), np.zeros((2, 3)), output_every=bad)
    assert err.value.field == "output_every" and "whole number >= 1" in str(err.value)


def test_numba_hypot_is_libm_hypot_within_two_ulp():
    """The realisation kernel's hypot (a square root where nothing can overflow or
    underflow, math.hypot elsewhere) against math.hypot, over 600 decades and the
    special values."""
    from numba import njit

    from tacan_core.platform import _kernels

    hyp = njit(lambda a, b: _kernels.hypot(a, b))
    gen = np.random.default_rng(3)
    a = gen.normal(size=4000) * 10.0 ** gen.uniform(-300, 300, 4000)
    b = gen.normal(size=4000) * 10.0 ** gen.uniform(-300, 300, 4000)
    b[:2000] = a[:2000] * 10.0 ** gen.uniform(-3, 3, 2000)              # comparable sizes
    for x, y in zip(a, b):
        want = math.hypot(x, y)
        assert abs(hyp(x, y) - want) <= 2 * math.ulp(want), (x, y)
    for x, y in ((0.0, 0.0), (-0.0, 3.0), (math.inf, math.nan), (math.nan, 1.0),
                 (-math.inf, 2.0), (1e308, 1e308), (5e-324, 5e-324), (3.0, -4.0)):
        want, got = math.hypot(x, y), hyp(x, y)
        assert got == want or (math.isnan(got) and math.isnan(want)), (x, y, got)


def test_a_changed_source_file_empties_the_realisation_kernel_cache(monkeypatch, tmp_path):
    """numba's cache checks only the kernel's own file; the functions the realisation
    kernel compiles live elsewhere, so their files' digest is kept beside the cache and a
    different one flushes it."""
    from tacan_core.platform import _kernels

    flushed = []

    class FakeCache:
        cache_path = str(tmp_path)

        def flush(self):
            flushed.append(True)

    class FakeKernel:
        __name__ = "kernel"
        _cache = FakeCache()

    stamp = tmp_path / "kernel.sources"
    stamp.write_text(_kernels._sources_digest())
    _kernels._check_compiled_sources(FakeKernel())
    assert flushed == []                                      # the same sources: kept
    monkeypatch.setattr(_kernels, "_sources_digest", lambda: "another digest")
    _kernels._check_compiled_sources(FakeKernel())
    assert flushed == [True] and stamp.read_text() == "another digest"


def _kernel_args(n, seed):
    rs = np.random.default_rng(seed)
    inputs = [(1.0, -2.0, 3.0), rs.normal(size=(n, 3)) * 50.0, *(rs.normal(size=n) for _ in range(4)),
              rs.normal(size=(n, 3)) * 1e4, rs.normal(size=(n, 3))]
    outputs = [np.empty(n), np.empty(n), np.empty(n), np.empty((3, n)), np.empty((3, n)), np.empty((3, n))]
    return inputs, outputs


def test_the_numpy_fallback_equals_the_kernel():
    """``_realise_arrays`` (the same functions on whole numpy arrays) against the compiled
    kernel: pointing error, twist, range, boresight, line of sight, platform centre."""
    from tacan_core.platform import _kernels

    inputs, kernel_out = _kernel_args(700, 5)
    arrays_out = [x.copy() for x in kernel_out]
    _kernels.realise_run(*inputs, *kernel_out, 1)
    _kernels._realise_arrays(*inputs, *arrays_out, 1)
    for got, want in zip(arrays_out, kernel_out):
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)


def test_an_uncompilable_kernel_falls_back_to_numpy_with_a_warning(monkeypatch):
    """mutmut wraps every function in a trampoline numba cannot compile (tools/mutation/mutation);
    the realisation then runs on numpy arrays, says so once, and gives the same numbers."""
    from numba.core.errors import UnsupportedBytecodeError

    from tacan_core.platform import _kernels

    class Uncompilable:
        class _cache:
            cache_path = ""

        def compile(self, signature):
            raise UnsupportedBytecodeError("Use of unsupported opcode (DICT_MERGE) found")

    inputs, kernel_out = _kernel_args(300, 6)
    _kernels.realise_run(*inputs, *kernel_out, 1)            # the real kernel
    monkeypatch.setattr(_kernels, "_realise_dispatcher", Uncompilable())
    monkeypatch.setattr(_kernels, "_realise_ready", False)
    monkeypatch.setattr(_kernels, "realise_unavailable", None)
    fallback_out = [x.copy() * np.nan for x in kernel_out]
    with pytest.warns(RuntimeWarning, match="cannot be compiled.*DICT_MERGE"):
        _kernels.realise_run(*inputs, *fallback_out, 1)
    assert "DICT_MERGE" in _kernels.realise_unavailable
    for got, want in zip(fallback_out, kernel_out):
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-13)
    again = [x * np.nan for x in kernel_out]
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("error")                      # no second warning, no second try
        _kernels.realise_run(*inputs, *again, 1)
    np.testing.assert_array_equal(again[0], fallback_out[0])
