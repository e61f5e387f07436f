"""The exact model: round trips, an independent formulation, broadcasting, paths."""

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings, strategies as st
from scipy.spatial.transform import Rotation

from tacan_core import Mast, ShipState, solve
from tacan_core.kinematics import frames

MAST = Mast(offset=50.0, bearing=math.pi / 3, height=30.0)
angle = st.floats(-math.pi, math.pi, allow_nan=False)
coord = st.floats(-2e4, 2e4, allow_nan=False)
pos = st.tuples(coord, coord, st.floats(-50, 50, allow_nan=False))
masts = st.builds(Mast, st.floats(0, 100), angle, st.floats(0, 60))


def far_enough(mast, h, target):
    """The target is clear of every place the platform centre can be."""
    return math.dist(h, target) > mast.offset + mast.height + 1e-3


def angle_between(u, v):
    """Angle between two vectors [rad], by atan2(|u x v|, u . v)."""
    return math.atan2(np.linalg.norm(np.cross(u, v)), float(np.dot(u, v)))


def scipy_reference(mast, ship, target, lever_arm=True):
    """The same computation with scipy's Rotation (active rotations), written apart."""
    heading = Rotation.from_euler("z", ship.heading)                 # heading axes -> geo
    attitude = Rotation.from_euler("ZYX", [ship.yaw, ship.pitch, ship.roll])  # ship -> heading
    r = np.array([mast.offset * math.cos(mast.bearing), -mast.offset * math.sin(mast.bearing),
                  -mast.height])
    f = np.asarray(ship.position) + (heading * attitude).apply(r) if lever_arm else \
        np.asarray(ship.position) + heading.apply(r)
    los_h = heading.inv().apply(np.asarray(target) - f)
    az = math.atan2(los_h[1], los_h[0])
    el = math.atan2(-los_h[2], math.hypot(los_h[0], los_h[1]))
    # antenna -> heading is Rz(az) Ry(el) active; antenna -> ship = attitude⁻¹ * that.
    antenna_in_ship = attitude.inv() * Rotation.from_euler("ZY", [az, el])
    # Gimbal: antenna -> ship = Rz(α) Rx(γ) Ry(β) active (intrinsic z, x', y'').
    alpha, gamma, beta = antenna_in_ship.as_euler("ZXY")
    return az, el, alpha, gamma, beta, f


@settings(max_examples=300, deadline=None)
@given(masts, pos, angle, st.floats(-1.2, 1.2), st.floats(-0.8, 0.8), angle, pos)
def test_exact_matches_scipy_formulation(mast, h, heading, roll, pitch, yaw, target):
    assume(far_enough(mast, h, target))
    ship = ShipState(position=h, heading=heading, roll=roll, pitch=pitch, yaw=yaw)
    sol = solve(mast, ship, target)
    # Angles are compared one by one, so the line of sight must not be near the vertical
    # (the azimuth of a line 3e-7 rad off the nadir is ill-conditioned: a 1e-16 change in
    # a component moves it by 1e-8; hypothesis found such a target 1 m below the mast).
    # Near-vertical lines are covered by the direction-based round trip below.
    assume(sol.range > 1.0 and not sol.flags.zenith and abs(math.cos(sol.gamma)) > 1e-3
           and abs(math.cos(sol.elevation)) > 1e-4)
    az, el, alpha, gamma, beta, f = scipy_reference(mast, ship, target)
    np.testing.assert_allclose(sol.platform_centre, f, atol=1e-9)
    for got, want in ((sol.azimuth, az), (sol.elevation, el), (sol.alpha, alpha),
                      (sol.gamma, gamma), (sol.beta, beta)):
        assert abs(frames.wrap_angle(got - want)) < 1e-8


@settings(max_examples=500, deadline=None)
@given(masts, pos, angle, angle, angle, angle, pos, st.booleans())
def test_round_trip_every_attitude(mast, h, heading, roll, pitch, yaw, target, lever_arm):
    """Paper section 4: turn the antenna axis through α, γ, β with the ship's motion; it
    must point along the commanded Ψk, βk (exact model, any attitude)."""
    assume(far_enough(mast, h, target))
    ship = ShipState(position=h, heading=heading, roll=roll, pitch=pitch, yaw=yaw)
    sol = solve(mast, ship, target, lever_arm=lever_arm)
    t1 = frames.attitude_matrix(roll, pitch, yaw)
    t = frames.gimbal_matrix(sol.alpha, sol.gamma, sol.beta)
    axis_h = t1.T @ t.T @ np.array([1.0, 0.0, 0.0])
    want = frames.command_matrix(sol.azimuth, sol.elevation).T @ np.array([1.0, 0.0, 0.0])
    err = math.atan2(np.linalg.norm(np.cross(axis_h, want)), axis_h @ want)
    assert err < 1e-9
    if lever_arm:
        assert sol.pointing_error <= 1e-9


@settings(max_examples=200, deadline=None)
@given(st.floats(-1e-7, 1e-7), angle, angle, st.sampled_from([-1.0, 1.0]))
def test_pointing_stays_exact_near_gimbal_lock(eps, heading, beta_k, sign):
    # Roll ±90° with Δ = 0 puts γ at ∓90°: the gimbal locks.
    ship = ShipState(position=(0.0, 0.0, 0.0), heading=heading, roll=sign * (math.pi / 2) + eps)
    target = (1000.0 * math.cos(heading), 1000.0 * math.sin(heading), -1000.0 * math.tan(0.3))
    sol = solve(Mast(0.0, 0.0, 0.0), ship, target)
    assert abs(abs(sol.gamma) - math.pi / 2) < 1e-6
    assert sol.pointing_error <= 1e-9
    assert all(math.isfinite(v) for v in (sol.alpha, sol.gamma, sol.beta))


def test_gimbal_lock_flag_and_alpha_zero():
    ship = ShipState(position=(0.0, 0.0, 0.0), roll=math.pi / 2)
    sol = solve(Mast(0.0, 0.0, 0.0), ship, (1000.0, 0.0, -200.0))
    assert sol.flags.gimbal_lock and sol.alpha == 0.0
    assert sol.pointing_error <= 1e-12
    ok = solve(Mast(0.0, 0.0, 0.0), ShipState((0.0, 0.0, 0.0), roll=0.3), (1000.0, 0.0, -200.0))
    assert not ok.flags.gimbal_lock


@pytest.mark.parametrize("sign", [-1.0, 1.0])
def test_zenith_and_nadir_are_flagged_and_finite(sign):
    ship = ShipState(position=(10.0, 20.0, 0.0), heading=0.4, roll=0.2, pitch=-0.1, yaw=0.3)
    mast = Mast(0.0, 0.0, 10.0)
    sol = solve(mast, ship, (10.0, 20.0, sign * 500.0), lever_arm=False)
    assert sol.flags.zenith and sol.azimuth == 0.0
    assert sol.elevation == pytest.approx(-sign * math.pi / 2)
    assert all(math.isfinite(v) for v in (sol.alpha, sol.gamma, sol.beta, sol.pointing_error))
    # lever_arm=False commands from f0 (attitude ignored); the boresight is vertical, the
    # true line of sight runs from the centre that the attitude moved.
    target = np.array([10.0, 20.0, sign * 500.0])
    f0, f_true = (scipy_reference(mast, ship, target, lever_arm=la)[5] for la in (False, True))
    assert sol.pointing_error == pytest.approx(angle_between(target - f0, target - f_true), rel=1e-9)
    exact = solve(mast, ShipState((10.0, 20.0, 0.0)), (10.0, 20.0, sign * 500.0))
    assert exact.flags.zenith and exact.pointing_error < 1e-12


def test_lever_arm_off_uses_section3_centre():
    ship = ShipState(position=(200.0, 100.0, -2.0), heading=math.pi / 6, roll=0.3, pitch=0.1)
    sol = solve(MAST, ship, (1000.0, 500.0, -150.0), lever_arm=False)
    pk = MAST.bearing - ship.heading
    np.testing.assert_allclose(sol.platform_centre,
                               [200 + 50 * math.cos(pk), 100 - 50 * math.sin(pk), -32.0])
    # The attitude moved f: the command misses by the angle between the two lines of sight.
    target = np.array([1000.0, 500.0, -150.0])
    f_true = scipy_reference(MAST, ship, target)[5]
    np.testing.assert_allclose(sol.true_platform_centre, f_true, rtol=1e-12)
    want = angle_between(target - sol.platform_centre, target - f_true)
    assert want > 1e-3 and sol.pointing_error == pytest.approx(want, rel=1e-9)


def test_reference_state_models_stale_translation():
    ship = ShipState(position=(300.0, 150.0, -2.0), heading=0.6, roll=0.05)
    ref = ShipState(position=(200.0, 100.0, -2.0), heading=0.5)
    target = (1000.0, 500.0, -150.0)
    stale = solve(MAST, ship, target, reference=ref)
    fresh = solve(MAST, ship, target)
    assert fresh.pointing_error < 1e-12
    # The stale command's direction, turned by K - K_ref about the vertical, against the
    # true line of sight (scipy: f_cmd = h_ref + R(K_ref) R(att) r).
    f_cmd = scipy_reference(MAST, ShipState(ref.position, ref.heading, 0.05), target)[5]
    f_true = scipy_reference(MAST, ship, target)[5]
    u = np.subtract(target, f_cmd)
    b = Rotation.from_euler("z", ship.heading - ref.heading).apply(u)
    np.testing.assert_allclose(stale.platform_centre, f_cmd, rtol=1e-12)
    assert stale.pointing_error == pytest.approx(angle_between(b, np.subtract(target, f_true)), rel=1e-9)
    # The command is the one the reference ship would have got (same attitude).
    at_ref = solve(MAST, ShipState(ref.position, ref.heading, 0.05), target)
    assert stale.azimuth == pytest.approx(at_ref.azimuth, abs=1e-12)
    assert stale.alpha == pytest.approx(at_ref.alpha, abs=1e-12)
    # A reference equal to the ship changes nothing.
    same = solve(MAST, ship, target, reference=ShipState(ship.position, ship.heading))
    assert same.alpha == pytest.approx(fresh.alpha, abs=1e-14)


def test_scalar_and_array_paths_agree():
    rng = np.random.default_rng(1)
    n = 50
    ship = ShipState(position=rng.normal(size=(n, 3)) * 300, heading=rng.uniform(-3, 3, n),
                     roll=rng.normal(size=n) * 0.4, pitch=rng.normal(size=n) * 0.2,
                     yaw=rng.normal(size=n) * 0.2)
    target = rng.normal(size=(n, 3)) * 3000
    batch = solve(MAST, ship, target)
    for i in range(n):
        one = solve(MAST, ShipState(tuple(float(v) for v in ship.position[i]),
                                    float(ship.heading[i]), float(ship.roll[i]),
                                    float(ship.pitch[i]), float(ship.yaw[i])),
                    tuple(float(v) for v in target[i]))
        assert isinstance(one.alpha, float)
        for name in ("azimuth", "elevation", "alpha", "gamma", "beta", "range"):
            assert getattr(one, name) == pytest.approx(getattr(batch, name)[i], abs=1e-12)
        np.testing.assert_allclose(one.boresight, batch.boresight[i], atol=1e-13)


def test_broadcasting_shapes_and_chunked_path(monkeypatch):
    from tacan_core.kinematics import solver
    t = np.linspace(0, 10, 12).reshape(3, 4)
    ship = ShipState(position=(0.0, 0.0, 0.0), roll=0.2 * np.sin(t), pitch=0.0, yaw=0.0)
    targets = np.array([[1000.0, 0.0, -100.0], [0.0, 1000.0, -100.0], [-500, 10, 5],
                        [3, 4, -5]])
    sol = solve(MAST, ship, targets)          # (3, 4) attitudes with (4, 3) targets
    assert sol.alpha.shape == (3, 4) and sol.boresight.shape == (3, 4, 3)
    assert sol.flags.zenith.shape == (3, 4)
    monkeypatch.setattr(solver, "CHUNK_SAMPLES", 5)   # force the blockwise path
    chunked = solve(MAST, ship, targets)
    for name in ("alpha", "gamma", "beta", "pointing_error"):
        np.testing.assert_array_equal(getattr(chunked, name), getattr(sol, name))
    np.testing.assert_array_equal(chunked.platform_centre, sol.platform_centre)


def test_angles_wrapped():
    rng = np.random.default_rng(2)
    n = 10_000
    sol = solve(MAST, ShipState(rng.normal(size=(n, 3)) * 100, rng.uniform(-10, 10, n),
                                rng.uniform(-3, 3, n), rng.uniform(-3, 3, n),
                                rng.uniform(-10, 10, n)), rng.normal(size=(n, 3)) * 1000)
    for name in ("azimuth", "elevation", "alpha", "gamma", "beta"):
        a = getattr(sol, name)
        assert np.all(a > -np.pi) and np.all(a <= np.pi)
    assert np.all(sol.pointing_error <= 1e-9)


def test_angles_only_path_equals_solve():
    from tacan_core.kinematics.solver import gimbal_angles_only
    rng = np.random.default_rng(4)
    n = 40_000                                   # above CHUNK_SAMPLES: the blockwise path
    ship = ShipState(rng.normal(size=(n, 3)) * 100, rng.uniform(-3, 3, n),
                     rng.normal(size=n) * 0.3, rng.normal(size=n) * 0.1, rng.normal(size=n) * 0.1)
    target = rng.normal(size=(n, 3)) * 2000
    ref = ShipState((0.0, 0.0, 0.0), 0.2)
    for kw in (dict(), dict(lever_arm=False), dict(reference=ref), dict(model="paper")):
        if kw.get("model") == "paper":
            ship_, target_ = ShipState((200.0, 100.0, -2.0), 0.5, ship.roll, ship.pitch, ship.yaw), \
                (1000.0, 500.0, -150.0)
        else:
            ship_, target_ = ship, target
        sol = solve(MAST, ship_, target_, **kw)
        for got, want in zip(gimbal_angles_only(MAST, ship_, target_, **kw),
                             (sol.alpha, sol.gamma, sol.beta)):
            np.testing.assert_array_equal(got, want)


def test_command_with_its_defaults_is_the_exact_lever_arm_command():
    """``solver.command`` with no options: the exact model with lever-arm compensation,
    against the scipy formulation, as arrays even for one sample."""
    from tacan_core.kinematics.solver import command
    rng = np.random.default_rng(8)
    n = 20
    ship = ShipState(rng.normal(size=(n, 3)) * 100, rng.uniform(-3, 3, n),
                     rng.normal(size=n) * 0.3, rng.normal(size=n) * 0.1, rng.normal(size=n) * 0.1)
    target = rng.normal(size=(n, 3)) * 2000 + [0.0, 0.0, -500.0]
    c = command(MAST, ship, target)
    for i in range(n):
        one = ShipState(ship.position[i], ship.heading[i], ship.roll[i], ship.pitch[i], ship.yaw[i])
        az, el, alpha, gamma, beta, f = scipy_reference(MAST, one, target[i])
        np.testing.assert_allclose(c.platform_centre[i], f, rtol=1e-12, atol=1e-9)
        for got, want in ((c.azimuth[i], az), (c.elevation[i], el), (c.alpha[i], alpha),
                          (c.gamma[i], gamma), (c.beta[i], beta)):
            assert abs(frames.wrap_angle(got - want)) < 1e-9
    single = command(MAST, ShipState((0.0, 0.0, 0.0), 0.3), (1000.0, 400.0, -300.0))
    assert isinstance(single.alpha, np.ndarray) and single.alpha.shape == ()


# ------------------------------------------------------------ the compiled path
ANGLES = ("azimuth", "elevation", "alpha", "gamma", "beta")


def _samples_with_edges(n, seed):
    """``n`` random ship states and targets, then the edge rows: targets straight above
    and below the true platform centre (zenith, nadir) and ships rolled ±90° with the
    target dead ahead (gimbal lock), at several headings."""
    gen = np.random.default_rng(seed)
    pos = gen.normal(size=(n, 3)) * 300.0
    heading, roll = gen.uniform(-4, 4, n), gen.normal(size=n) * 0.4
    pitch, yaw = gen.normal(size=n) * 0.2, gen.normal(size=n) * 0.2
    target = gen.normal(size=(n, 3)) * 3000.0
    edges_pos, edges_att, edges_target = [], [], []
    for k in (-3.0, 0.0, 0.7, math.pi):
        for sign in (-1.0, 1.0):
            ship = ShipState((10.0, -20.0, 1.0), k, 0.2, -0.1, 0.3)
            f = solve(MAST, ship, (5e3, 0.0, 0.0)).true_platform_centre
            edges_pos.append(ship.position)
            edges_att.append((k, 0.2, -0.1, 0.3))
            edges_target.append(f + (0.0, 0.0, sign * 500.0))               # zenith, nadir
            lock = ShipState((10.0, -20.0, 1.0), k, sign * math.pi / 2)
            f = solve(MAST, lock, (5e3, 0.0, 0.0)).true_platform_centre
            edges_pos.append(lock.position)
            edges_att.append((k, sign * math.pi / 2, 0.0, 0.0))
            edges_target.append(f + 1000.0 * np.array([math.cos(k), math.sin(k), -math.tan(0.3)]))
    att = np.array(edges_att)
    ship = ShipState(np.concatenate([pos, edges_pos]), np.concatenate([heading, att[:, 0]]),
                     np.concatenate([roll, att[:, 1]]), np.concatenate([pitch, att[:, 2]]),
                     np.concatenate([yaw, att[:, 3]]))
    return ship, np.concatenate([target, edges_target])


def _assert_close(got, want, names, vectors=()):
    """Angles [rad] to 1e-12 (mod 2π), metres to 1e-12 of their scale, flags equal."""
    for name in names:
        a, b = np.asarray(getattr(got, name)), np.asarray(getattr(want, name))
        assert a.shape == b.shape, name
        if name in ("range", "platform_centre", "true_platform_centre"):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max(), err_msg=name)
        elif name in ("boresight", "line_of_sight"):
            np.testing.assert_allclose(a, b, rtol=0, atol=1e-12, err_msg=name)
        else:
            assert np.abs(frames.wrap_angle(a - b)).max() <= 1e-12, name
    for name in ("zenith", "gimbal_lock"):
        np.testing.assert_array_equal(getattr(got.flags, name), getattr(want.flags, name))


@pytest.mark.parametrize("lever_arm", [True, False])
@pytest.mark.parametrize("reference", [None, "one", "per sample"])
def test_the_compiled_path_is_the_numpy_path_to_1e12(lever_arm, reference):
    """The exact model's compiled kernel (every array call when numba can compile it)
    against the numpy evaluation of the same closed forms (``compiled=False``, the
    reference path): every output of ``solve`` and of ``command``, over random states and
    the singular ones (zenith, nadir, gimbal lock), lever arm on and off, with and
    without a reference state."""
    from tacan_core.kinematics import solver

    assert solver.compiled_kernel() is not None, solver.solve_unavailable
    ship, target = _samples_with_edges(3000, seed=11)
    n = len(ship.heading)
    ref = {None: None, "one": ShipState((40.0, -30.0, 2.0), 0.25),
           "per sample": ShipState(ship.position + 5.0, ship.heading - 0.01 * np.arange(n) / n)
           }[reference]
    args = (MAST, ship, target, lever_arm, "exact", ref)
    fast, slow = solver._solve_array(*args), solver._solve_array(*args, compiled=False)
    _assert_close(fast, slow, ANGLES + ("pointing_error", "range", "platform_centre",
                                        "true_platform_centre", "boresight", "line_of_sight"))
    if lever_arm and reference is None:                 # the edge rows are what they claim
        assert fast.flags.zenith[-16:].sum() == 8 and fast.flags.gimbal_lock[-16:].sum() == 8
        assert fast.pointing_error.max() < 1e-12
    fast, slow = (solver._solve_array(*args, realise=False, compiled=c) for c in (True, False))
    for name in ANGLES:
        assert np.abs(frames.wrap_angle(fast[name] - slow[name])).max() <= 1e-12, name
    np.testing.assert_allclose(fast["f_cmd"], slow["f_cmd"], rtol=0,
                               atol=1e-12 * np.abs(slow["f_cmd"]).max())
    for name in ("zenith", "gimbal_lock"):
        np.testing.assert_array_equal(fast[name], slow[name])


def test_the_answer_does_not_depend_on_the_batch():
    """The same samples solved in one call, in pieces of several sizes (arrays of one
    sample included), broadcast to a (N / 4, 4) batch, and one by one as Python numbers
    (the scalar fast path): equal to 1e-12."""
    ship, target = _samples_with_edges(1500, seed=12)
    n = len(ship.heading)
    whole = solve(MAST, ship, target)

    def piece(sl):
        return solve(MAST, ShipState(ship.position[sl], ship.heading[sl], ship.roll[sl],
                                     ship.pitch[sl], ship.yaw[sl]), target[sl])

    names = ANGLES + ("pointing_error", "range", "platform_centre", "true_platform_centre",
                      "boresight", "line_of_sight")
    for size in (1, 7, 1000):
        parts = [piece(slice(s, s + size)) for s in range(0, n, size)]
        joined = type(whole)(**{f: np.concatenate([getattr(p, f) for p in parts])
                                for f in names}, flags=type(whole.flags)(
            *(np.concatenate([getattr(p.flags, g) for p in parts])
              for g in ("zenith", "gimbal_lock"))))
        _assert_close(joined, whole, names)
    grid = solve(MAST, ShipState(ship.position.reshape(-1, 4, 3), ship.heading.reshape(-1, 4),
                                 ship.roll.reshape(-1, 4), ship.pitch.reshape(-1, 4),
                                 ship.yaw.reshape(-1, 4)), target.reshape(-1, 4, 3))
    assert grid.alpha.shape == (n // 4, 4) and grid.boresight.shape == (n // 4, 4, 3)
    for name in names:
        want = getattr(whole, name)
        np.testing.assert_array_equal(np.reshape(getattr(grid, name), np.shape(want)), want)
    for i in list(range(0, n, 97)) + list(range(n - 16, n)):
        one = solve(MAST, ShipState(tuple(ship.position[i].tolist()), float(ship.heading[i]),
                                    float(ship.roll[i]), float(ship.pitch[i]), float(ship.yaw[i])),
                    tuple(target[i].tolist()))
        assert type(one.alpha) is float                     # the scalar path
        for name in ANGLES + ("pointing_error",):
            assert abs(frames.wrap_angle(getattr(one, name) - getattr(whole, name)[i])) <= 1e-12
        for name in ("range", "platform_centre", "true_platform_centre"):
            np.testing.assert_allclose(getattr(one, name), getattr(whole, name)[i], rtol=1e-12)
        np.testing.assert_allclose(one.boresight, whole.boresight[i], rtol=0, atol=1e-12)
        assert one.flags.zenith == whole.flags.zenith[i]
        assert one.flags.gimbal_lock == whole.flags.gimbal_lock[i]


@pytest.mark.parametrize("lever_arm", [True, False])
def test_the_compiled_path_reports_a_close_target_as_the_numpy_path(lever_arm):
    """A target at the platform centre in the compiled path: the numpy path's error
    (field, reason, samples and distances: the kernel hands such a batch to it)."""
    from tacan_core.errors import InputError
    from tacan_core.kinematics import solver

    ship, target = _samples_with_edges(40, seed=13)
    centres = solve(MAST, ship, target, lever_arm=lever_arm).platform_centre
    target[[3, 17, 30]] = centres[[3, 17, 30]] + 1e-9
    errors = []
    for compiled in (True, False):
        with pytest.raises(InputError) as info:
            solver._solve_array(MAST, ship, target, lever_arm, "exact", None, compiled=compiled)
        errors.append((info.value.field, info.value.reason, info.value.indices))
    assert errors[0] == errors[1] and errors[0][0] == "target" and errors[0][2] == (3, 17, 30)
    assert errors[0][1].startswith("at the platform centre (distance < 1e-06 m) at samples "
                                   "[(3,), (17,), (30,)], distances [")


def test_where_numba_cannot_compile_the_kernel_solve_takes_the_numpy_path(monkeypatch):
    """A function the kernel composes that numba cannot compile (mutmut's trampolines,
    tools/mutation/mutation): one warning, the reason kept, and ``solve`` answers through
    the numpy path."""
    from numba.core.errors import UnsupportedBytecodeError

    from tacan_core.kinematics import _compiled, solver

    class Uncompilable:
        __name__ = "kernel"

        class _cache:
            cache_path = None

        def compile(self, signature):
            raise UnsupportedBytecodeError("Use of unsupported opcode (X) found\nmore")

    with pytest.warns(RuntimeWarning, match="the solver kernel cannot be compiled"):
        assert _compiled.compile_or_explain(Uncompilable(), None, "", "solver") == \
            "Use of unsupported opcode (X) found"
    ship, target = _samples_with_edges(50, seed=14)
    monkeypatch.setattr(solver, "_kernel", None)
    monkeypatch.setattr(solver, "solve_unavailable", "a trampoline")
    got = solve(MAST, ship, target)
    want = solver._solve_array(MAST, ship, target, True, "exact", None, compiled=False)
    for name in ANGLES + ("pointing_error", "boresight"):
        np.testing.assert_array_equal(getattr(got, name), getattr(want, name))
