"""The core against closed forms and scipy, for cases that planted bugs once showed no test caught.

Every expected value here is computed apart from tacan_core: by hand from the geometry
(a comment gives the derivation), or with scipy's ``Rotation`` (active rotations).
Tolerances are relative to the expected value's size.
"""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import tacan_core as core
from tacan_core import Harmonic, HarmonicMotion, Mast, ShipState, ShipTrack, Target, sample_times, ship_state, simulate, solve
from tacan_core.kinematics import paper

MAST = Mast(offset=50.0, bearing=math.pi / 3, height=30.0)
TARGET = (1000.0, 500.0, -150.0)


def lever_arm(mast):
    """r = (S cos P, -S sin P, -H), written here from docs/conventions.md."""
    return np.array([mast.offset * math.cos(mast.bearing), -mast.offset * math.sin(mast.bearing),
                     -mast.height])


def centre(position, heading, roll=0.0, pitch=0.0, yaw=0.0, mast=MAST):
    """h + (heading ∘ attitude) r, with scipy's active rotations."""
    rot = Rotation.from_euler("z", heading) * Rotation.from_euler("ZYX", [yaw, pitch, roll])
    return np.asarray(position, float) + rot.apply(lever_arm(mast))


def angle(u, v):
    u, v = np.asarray(u, float), np.asarray(v, float)
    return math.atan2(np.linalg.norm(np.cross(u, v)), float(u @ v))


# ------------------------------------------------------------------ solver singular ends
@pytest.mark.parametrize("batch", [False, True])
def test_zenith_flag_holds_near_vertical_and_only_there(batch):
    """f = (0, 0, -10); the line of sight (0, ε, -1000) is vertical to 1e-12 of its length
    for ε = 5e-10 (zenith: azimuth 0) and not for ε = ±5e-9 (azimuth ±π/2, starboard +)."""
    mast = Mast(0.0, 0.0, 10.0)
    for eps, zenith, azimuth in ((5e-10, True, 0.0), (-5e-10, True, 0.0),
                                 (5e-9, False, math.pi / 2), (-5e-9, False, -math.pi / 2)):
        target = (0.0, eps, -1010.0)
        ship = ShipState((0.0, 0.0, 0.0))
        if batch:
            ship = ShipState(np.zeros((2, 3)))
            target = np.array([target, target])
        sol = solve(mast, ship, target)
        assert np.all(sol.flags.zenith == zenith), eps
        np.testing.assert_allclose(sol.azimuth, azimuth, rtol=1e-15, atol=0)
        np.testing.assert_allclose(sol.elevation, math.atan2(1000.0, abs(eps)), rtol=1e-15)
        assert np.all(sol.pointing_error < 1e-12)


@pytest.mark.parametrize("batch", [False, True])
def test_target_dead_astern_at_heading_pi_is_plus_pi(batch):
    """Heading π (south), target due north: dead astern. atan2 gives -π here (the bow's
    sin π = 1.2e-16 makes the cross-track component -0.0...); the wrap to (-π, π] must
    turn it to +π, for Ψk and for α (α = Ψk - ψ with the ship level)."""
    ship, target = ShipState((0.0, 0.0, 0.0), heading=math.pi), (1000.0, 0.0, 0.0)
    if batch:
        ship, target = ShipState(np.zeros((3, 3)), heading=np.full(3, math.pi)), np.tile(target, (3, 1))
    sol = solve(Mast(0.0, 0.0, 0.0), ship, target)
    np.testing.assert_array_equal(sol.azimuth, math.pi)
    np.testing.assert_array_equal(sol.alpha, math.pi)
    np.testing.assert_allclose(sol.elevation, 0.0, atol=1e-15)


# ------------------------------------------------------------------ reference state
def stale_expectation(ship, ref, target, mast=MAST):
    """What a command computed for ``ref``'s position and heading (with the true attitude)
    gives on the true ship: f_cmd = h_ref + R(K_ref) R(att) r; the boresight is the
    reference's geographic direction to the target turned by K - K_ref about the vertical."""
    att = (ship.roll, ship.pitch, ship.yaw)
    f_cmd = centre(ref.position, ref.heading, *att, mast=mast)
    f_true = centre(ship.position, ship.heading, *att, mast=mast)
    u = np.asarray(target) - f_cmd
    b = Rotation.from_euler("z", ship.heading - ref.heading).apply(u / np.linalg.norm(u))
    return f_cmd, f_true, angle(b, np.asarray(target) - f_true)


def test_platform_centre_and_error_with_a_reference_state():
    ship = ShipState((300.0, 150.0, -2.0), heading=0.6, roll=0.05, pitch=-0.03, yaw=0.02)
    ref = ShipState((200.0, 100.0, -2.0), heading=0.5)
    f_cmd, f_true, err = stale_expectation(ship, ref, TARGET)
    sol = solve(MAST, ship, TARGET, reference=ref)
    np.testing.assert_allclose(sol.platform_centre, f_cmd, rtol=1e-12)
    np.testing.assert_allclose(sol.true_platform_centre, f_true, rtol=1e-12)
    assert sol.pointing_error == pytest.approx(err, rel=1e-9)
    assert err > 0.05                       # the case is not trivial


@pytest.mark.parametrize("chunk_samples", [None, 2])      # 2: three samples in two chunks
def test_platform_centre_with_a_reference_state_in_a_batch(monkeypatch, chunk_samples):
    if chunk_samples is not None:
        monkeypatch.setattr(core.solver, "CHUNK_SAMPLES", chunk_samples)
    pos = np.array([[300.0, 150.0, -2.0], [-50.0, 20.0, 1.0], [10.0, -400.0, 0.0]])
    heading, roll = np.array([0.6, -1.0, 2.5]), np.array([0.05, -0.2, 0.1])
    ref = ShipState((200.0, 100.0, -2.0), heading=0.5)
    sol = solve(MAST, ShipState(pos, heading, roll), TARGET, reference=ref)
    for i in range(3):
        f_cmd, f_true, err = stale_expectation(ShipState(pos[i], heading[i], roll[i]), ref, TARGET)
        np.testing.assert_allclose(sol.platform_centre[i], f_cmd, rtol=1e-12)
        np.testing.assert_allclose(sol.true_platform_centre[i], f_true, rtol=1e-12)
        assert sol.pointing_error[i] == pytest.approx(err, rel=1e-9)
    assert sol.flags.zenith.dtype == bool and sol.flags.gimbal_lock.dtype == bool


# ------------------------------------------------------------------ lever arm off
def test_lever_arm_off_error_and_true_centre_against_scipy():
    """lever_arm=False commands from the section-3 centre f0 = h + R(K) r (attitude
    ignored); the true centre moves with the attitude. Error = ∠(A - f0, A - f_true)."""
    ship = ShipState((200.0, 100.0, -2.0), heading=math.pi / 6, roll=0.3, pitch=0.1, yaw=-0.05)
    sol = solve(MAST, ship, TARGET, lever_arm=False)
    f0 = centre(ship.position, ship.heading)
    f_true = centre(ship.position, ship.heading, ship.roll, ship.pitch, ship.yaw)
    np.testing.assert_allclose(sol.platform_centre, f0, rtol=1e-12)
    np.testing.assert_allclose(sol.true_platform_centre, f_true, rtol=1e-12)
    want = angle(np.subtract(TARGET, f0), np.subtract(TARGET, f_true))
    assert sol.pointing_error == pytest.approx(want, rel=1e-9)
    assert sol.range == pytest.approx(np.linalg.norm(np.subtract(TARGET, f_true)), rel=1e-12)


@pytest.mark.parametrize("model", ["exact", "paper"])
def test_range_check_on_the_commanded_centre_without_lever_arm(model):
    """With lever_arm=False the command is for f0 = h + R(K) r: a target at f0 has no
    direction there, even though the true centre (moved by the roll) is metres away."""
    ship = ShipState((200.0, 100.0, -2.0), heading=math.pi / 6, roll=0.3)
    f0 = tuple(float(v) for v in centre(ship.position, ship.heading))
    assert np.linalg.norm(np.subtract(f0, centre(ship.position, ship.heading, 0.3))) > 5.0
    with pytest.raises(ValueError, match=r"^target: at the platform centre"):
        solve(MAST, ship, f0, lever_arm=False, model=model)
    with pytest.raises(ValueError, match=r"^target: at the platform centre .* samples \[\(1,\)\]"):
        solve(MAST, ship, np.array([TARGET, f0]), lever_arm=False, model=model)
    solve(MAST, ship, f0, lever_arm=True)             # the true centre is elsewhere: fine


# ------------------------------------------------------------------ motion
def test_sway_is_to_starboard():
    """Heading east (π/2): starboard is south, so +1 m of sway moves h to x = -1."""
    track = ShipTrack((0.0, 0.0, 0.0), heading=math.pi / 2)
    s = ship_state(track, HarmonicMotion(sway=Harmonic(1.0, 4.0, math.pi / 2)), 0.0)
    np.testing.assert_allclose(s.position, [-1.0, 0.0, 0.0], atol=1e-15)
    s = ship_state(ShipTrack(heading=0.0), HarmonicMotion(sway=Harmonic(2.0, 4.0, math.pi / 2)), 0.0)
    np.testing.assert_allclose(s.position, [0.0, 2.0, 0.0], atol=1e-15)   # heading north: east


@pytest.mark.parametrize("heading", [0.0, 0.7, -2.9, math.pi])
def test_a_straight_track_takes_cos_k_once_with_the_same_numbers(heading):
    """On a straight track K is the same at every sample, so ``ship_state`` takes cos K and
    sin K once: the positions are those of h = track + Rz(K)ᵀ (surge, sway, heave) with
    cos K and sin K of every sample, bit for bit (a scalar and an array of one value give
    the same cosine), and a turning track is unchanged."""
    from tacan_core.earth import motion as motion_stage

    motion = HarmonicMotion(surge=Harmonic(0.7, 9.0), sway=Harmonic(1.3, 7.0, 0.4),
                            heave=Harmonic(0.9, 6.0), roll=Harmonic(0.1, 10.0))
    t = np.linspace(0.0, 300.0, 7001)
    for track in (ShipTrack((10.0, -5.0, 0.0), heading=heading, speed=7.5),
                  ShipTrack((10.0, -5.0, 0.0), heading=heading, speed=7.5, turn_rate=0.01)):
        pos, k = track.at(t)
        want = motion_stage._with_waves(pos, k, motion, t)         # cos, sin of every sample
        got = ship_state(track, motion, t)
        assert np.array_equal(got.position, want.position)
        assert np.array_equal(got.heading, want.heading)
        surge, sway, heave = motion.translation(t)
        c, s_ = np.cos(k), np.sin(k)
        np.testing.assert_allclose(got.position[:, 0], pos[:, 0] + c * surge - s_ * sway, atol=1e-12)
        np.testing.assert_allclose(got.position[:, 1], pos[:, 1] + s_ * surge + c * sway, atol=1e-12)


def test_fastest_angular_frequency_ignores_zero_amplitudes():
    m = HarmonicMotion(roll=Harmonic(0.1, 9.0), pitch=Harmonic(0.05, 3.5), heave=Harmonic(0.0, 1.0))
    assert m.fastest_angular_frequency() == pytest.approx(2 * math.pi / 3.5, rel=1e-15)
    assert HarmonicMotion().fastest_angular_frequency() == 0.0
    assert HarmonicMotion(surge=Harmonic(1.0, 2.0)).fastest_angular_frequency() == \
        pytest.approx(math.pi, rel=1e-15)


# ------------------------------------------------------------------ sample times
@pytest.mark.parametrize("duration, rate, n", [(1.26, 10.0, 13), (1.24, 10.0, 12), (0.06, 10.0, 1),
                                               (2.0, 10.0, 20), (0.5, 3.0, 2)])
def test_sample_count_rounds_duration_times_rate(duration, rate, n):
    t = sample_times(duration, rate)
    assert t.shape == (n,)
    np.testing.assert_array_equal(t, np.arange(n) / rate)


def test_sample_count_below_one_half_is_no_sample():
    with pytest.raises(ValueError, match=r"^samples: duration \* rate = 0.4 gives no sample"):
        sample_times(0.04, 10.0)
    assert sample_times(100.0, 1.0, max_samples=100).size == 100
    with pytest.raises(ValueError, match=r"^samples: duration \* rate = 101 exceeds the limit of 100"):
        sample_times(101.0, 1.0, max_samples=100)


# ------------------------------------------------------------------ summary
H_M, D_M, AMP, PERIOD = 20.0, 2000.0, 0.2, 8.0
W = 2 * math.pi / PERIOD


def test_summary_of_a_run_with_real_errors_against_closed_forms():
    """Mast straight up (H), roll φ(t) = a sin ωt, target level with f0 at distance D dead
    ahead, lever arm off. The command points along A - f0 = (D, 0, 0); the true centre is
    h + (0, H sin φ, -H cos φ), so the error is atan(2H |sin(φ/2)| / D) at every sample
    (|A - f0 - (A - f_true)| = 2H |sin(φ/2)|). γ = -φ, α = β = 0."""
    res = simulate(Mast(0.0, 0.0, H_M), ShipTrack(), HarmonicMotion(roll=Harmonic(AMP, PERIOD)),
                   Target((D_M, 0.0, -H_M)), 8.0, 10.0, lever_arm=False)
    phi = AMP * np.sin(W * np.arange(80) / 10.0)
    err = np.arctan2(2 * H_M * np.abs(np.sin(phi / 2)), D_M)
    np.testing.assert_allclose(res.solution.pointing_error, err, rtol=1e-9, atol=1e-15)
    s = res.summary
    assert s.max_pointing_error == pytest.approx(math.atan2(2 * H_M * math.sin(AMP / 2), D_M), rel=1e-9)
    assert s.rms_pointing_error == pytest.approx(math.sqrt(np.sum(err ** 2) / 80), rel=1e-9)
    assert s.rms_pointing_error < 0.75 * s.max_pointing_error     # not the maximum
    assert s.peak_rate["gamma"] == pytest.approx(AMP * W, rel=1e-6)
    assert s.peak_acceleration["gamma"] == pytest.approx(AMP * W * W, rel=1e-6)


@pytest.mark.parametrize("dof, axis, amp", [("yaw", "alpha", 0.3), ("roll", "gamma", 0.25),
                                            ("pitch", "beta", 0.15)])
def test_peak_rate_and_acceleration_per_axis(dof, axis, amp):
    """Mast at h, target far ahead at h's level: Ψk = βk = 0 for any attitude, so
    T = T1ᵀ, and one degree of freedom moves one gimbal axis only: yaw ψ -> α = -ψ,
    roll φ -> γ = -φ, pitch θ -> β = -θ. Peaks a ω (at t = 0) and a ω² (at t = T/4, a
    sample at 10 Hz); the other axes stay at 0."""
    res = simulate(Mast(0.0, 0.0, 0.0), ShipTrack(), HarmonicMotion(**{dof: Harmonic(amp, PERIOD)}),
                   Target((1e5, 0.0, 0.0)), PERIOD, 10.0)
    i = core.simulation.GIMBAL_AXES.index(axis)
    t = res.t
    np.testing.assert_allclose(res.gimbal_rate[:, i], -amp * W * np.cos(W * t), rtol=0, atol=1e-6 * amp * W)
    np.testing.assert_allclose(res.gimbal_acceleration[:, i], amp * W * W * np.sin(W * t), rtol=0,
                               atol=1e-6 * amp * W * W)
    for other in core.simulation.GIMBAL_AXES:
        rate, accel = res.summary.peak_rate[other], res.summary.peak_acceleration[other]
        if other == axis:
            assert rate == pytest.approx(amp * W, rel=1e-6)
            assert accel == pytest.approx(amp * W * W, rel=1e-6)
        else:
            assert rate < 1e-9 * amp * W and accel < 1e-6 * amp * W * W, other


def test_simulate_blocks_keeps_the_sample_limit_and_block_size():
    sc = core.SCENARIOS["paper-case-1"]
    args = (sc.mast, sc.track, sc.motion, sc.target)
    with pytest.raises(ValueError, match=r"^samples: .* exceeds the limit of 100"):
        next(core.simulate_blocks(*args, 10.0, 11.0, max_samples=100))
    blocks = list(core.simulate_blocks(*args, 1.0, 10.0, block_samples=4, lever_arm=False,
                                       translation=False, model="paper"))
    assert [b.t.size for b in blocks] == [4, 4, 2]
    whole = simulate(*args, 1.0, 10.0, lever_arm=False, translation=False, model="paper")
    np.testing.assert_array_equal(np.concatenate([b.solution.pointing_error for b in blocks]),
                                  whole.solution.pointing_error)
    with pytest.raises(ValueError, match=r"^block_samples: must be > 0"):
        next(core.simulate_blocks(*args, 1.0, 10.0, block_samples=0))


# ------------------------------------------------------------------ errors
def test_input_error_within_prefixes_the_field_and_keeps_the_rest():
    err = core.InputError("roll.period", "must be > 0, got -1", [3, 7])
    inner = err.within("motion")
    assert isinstance(inner, core.InputError) and isinstance(inner, ValueError)
    assert (inner.field, inner.reason, inner.indices) == ("motion.roll.period", "must be > 0, got -1", (3, 7))
    assert str(inner) == "motion.roll.period: must be > 0, got -1"
    same = err.within("")
    assert (same.field, same.indices) == ("roll.period", (3, 7))
    assert core.InputError("x", "bad").indices is None


def test_unknown_scenario_error_text():
    assert str(core.UnknownScenarioError("scenario: unknown name 'x'")) == "scenario: unknown name 'x'"
    assert str(core.UnknownScenarioError()) == "unknown scenario"
    with pytest.raises(core.UnknownScenarioError) as exc:
        core.get_scenario("nope")
    head = "scenario: unknown name 'nope'; known: "
    assert str(exc.value).startswith(head + "paper-case-1, paper-case-2, ")
    assert str(exc.value)[len(head):].split(", ") == list(core.SCENARIOS)


def test_non_finite_listing_stops_at_five_with_an_ellipsis():
    roll = np.zeros(20)
    roll[[2, 4, 6, 8, 10, 12]] = np.nan
    with pytest.raises(core.InputError) as exc:
        solve(MAST, ShipState((0.0, 0.0, 0.0), roll=roll), TARGET)
    assert exc.value.reason == "non-finite value(s) [(2,), (4,), (6,), (8,), (10,), ...]"
    assert exc.value.indices == (2, 4, 6, 8, 10)
    roll[12] = 0.0
    with pytest.raises(core.InputError) as exc:
        solve(MAST, ShipState((0.0, 0.0, 0.0), roll=roll), TARGET)
    assert exc.value.reason == "non-finite value(s) [(2,), (4,), (6,), (8,), (10,)]"


# ------------------------------------------------------------------ what mutation testing found
def test_inputs_are_normalised_to_python_floats():
    """Numpy scalars and integers come out as floats (what the fast path and the server's
    JSON expect), tuples for positions."""
    h = Harmonic(np.array(0.5), np.int64(8), np.float32(0.25))
    assert [type(v) for v in (h.amplitude, h.period, h.phase)] == [float, float, float]
    assert (h.amplitude, h.period, h.phase) == (0.5, 8.0, 0.25)
    tr = ShipTrack(position=np.array([1, 2, 3]), heading=np.int64(1), speed=np.array(2),
                   turn_rate=np.float32(0.5))
    assert tr.position == (1.0, 2.0, 3.0) and type(tr.position) is tuple
    assert [type(v) for v in (tr.heading, tr.speed, tr.turn_rate)] == [float, float, float]
    tg = Target(np.array([1, 2, 3]), [0, 0, 1])
    assert (tg.position, tg.velocity) == ((1.0, 2.0, 3.0), (0.0, 0.0, 1.0))


@pytest.mark.parametrize("build, field", [
    (lambda: Harmonic(float("nan"), 1.0), "amplitude"),
    (lambda: Harmonic(1.0, 1.0, float("inf")), "phase"),
    (lambda: Harmonic(1.0, -1.0), "period"),
    (lambda: ShipTrack(position=(0.0, float("nan"), 0.0)), "track.position"),
    (lambda: ShipTrack(heading=float("nan")), "track.heading"),
    (lambda: ShipTrack(speed=float("inf")), "track.speed"),
    (lambda: ShipTrack(turn_rate=float("nan")), "track.turn_rate"),
    (lambda: Target((0.0, 0.0, float("nan"))), "target.position"),
    (lambda: ship_state(ShipTrack(), HarmonicMotion(), [0.0, float("nan")]), "t"),
    (lambda: solve(MAST, ShipState((0.0, 0.0, 0.0)), TARGET,
                   reference=ShipState((0.0, float("nan"), 0.0))), "reference.position"),
    (lambda: solve(MAST, ShipState((0.0, 0.0, 0.0)), TARGET,
                   reference=ShipState((0.0, 0.0, 0.0), heading=[0.0, float("inf")])),
     "reference.heading"),
])
def test_input_errors_name_their_field(build, field):
    with pytest.raises(core.InputError) as exc:
        build()
    assert exc.value.field == field and str(exc.value).startswith(f"{field}: ")


def test_shape_and_type_errors_of_the_motion_stage():
    with pytest.raises(ValueError, match=r"^track\.position: expected \[x, y, z\], got shape \(1, 3\)$"):
        ShipTrack(position=[[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match=r"^target\.velocity: expected \[x, y, z\], got shape \(2, 3\)$"):
        Target((0.0, 0.0, 0.0), [[1.0, 2.0, 3.0]] * 2)
    with pytest.raises(ValueError, match=r"^motion\.pitch: expected a Harmonic or None, got float$"):
        HarmonicMotion(pitch=1.0)
    with pytest.raises(ValueError, match=r"^reference: expected a ShipState or None, got tuple$"):
        core.solver.gimbal_angles_only(MAST, ShipState((0.0, 0.0, 0.0)), TARGET, reference=(0, 0, 0))
    with pytest.raises(ValueError, match=r"^mast: expected a Mast, got dict$") as exc:
        core.solver.pointing_error_of({"offset": 0.0}, ShipState((0.0, 0.0, 0.0)), TARGET, 0.0, 0.0, 0.0)
    assert exc.value.field == "mast"


def test_track_at_integer_times_keeps_the_fractional_depth():
    pos, heading = ShipTrack((0.0, 0.0, -1.5), heading=0.25, speed=2.0).at(np.arange(3))
    np.testing.assert_array_equal(pos[:, 2], -1.5)
    np.testing.assert_allclose(pos[:, 0], 2.0 * np.arange(3) * math.cos(0.25), rtol=1e-15)
    np.testing.assert_array_equal(heading, 0.25)


def test_reference_state_is_the_track_start():
    ref = core.reference_state(ShipTrack((1.0, 2.0, 3.0), heading=0.7, speed=5.0))
    assert ref.position == (1.0, 2.0, 3.0) and ref.heading == 0.7
    assert (ref.roll, ref.pitch, ref.yaw) == (0.0, 0.0, 0.0)


def test_scenario_run_passes_its_sample_limit():
    with pytest.raises(ValueError, match=r"^samples: duration \* rate = 2000 exceeds the limit of 100$"):
        core.SCENARIOS["paper-case-1"].run(max_samples=100)


def test_sample_limit_messages_for_huge_products():
    with pytest.raises(ValueError, match=r"^samples: duration \* rate = inf exceeds the limit of 2000000$"):
        sample_times(1e200, 1e200)
    with pytest.raises(ValueError, match=r"^samples: duration \* rate = 1e\+15 exceeds the limit of 2000000$"):
        sample_times(1e15, 1.0)


def test_translation_off_holds_the_command_so_the_rates_are_zero():
    """No waves, ship sailing north at 10 m/s, target 1 km east of the start, mast at h.
    Compensated: α = Ψk = atan2(1000, -v t), α' = 1000 v / (v² t² + 1000²), 0.01 rad/s at
    t = 0. Uncompensated, the command is held for the start: every rate is 0."""
    args = (Mast(0.0, 0.0, 0.0), ShipTrack(speed=10.0), HarmonicMotion(), Target((0.0, 1000.0, 0.0)), 5.0, 2.0)
    held = simulate(*args, translation=False)
    assert max(held.summary.peak_rate.values()) == 0.0
    np.testing.assert_allclose(held.solution.pointing_error, np.arctan2(10.0 * held.t, 1000.0), rtol=1e-12, atol=1e-15)
    # the same through the sensor stage (an ideal sensor): the command is still held
    sensed = simulate(*args, translation=False, sensor=core.Sensor())
    np.testing.assert_allclose(sensed.commanded[:, 0], math.pi / 2, rtol=1e-12)  # east of the start
    np.testing.assert_allclose(sensed.pointing_error, np.arctan2(10.0 * sensed.t, 1000.0), rtol=1e-12, atol=1e-15)
    live = simulate(*args)
    t = live.t
    np.testing.assert_allclose(live.gimbal_rate[:, 0], 1e4 / (100 * t ** 2 + 1e6), rtol=1e-6)
    assert live.summary.peak_rate["alpha"] == pytest.approx(0.01, rel=1e-6)


def test_paper_model_rates_are_of_the_paper_model():
    """The rate stencil evaluates the same model as the samples: central differences (2 ms)
    of solve(model="paper") at the sample times."""
    sc = core.SCENARIOS["paper-case-1"]
    res = simulate(sc.mast, sc.track, sc.motion, sc.target, 1.0, 10.0, model="paper", lever_arm=False)
    ang = []
    for dt in (-2e-3, 0.0, 2e-3):
        ship, tgt = core.scene(sc.track, sc.motion, sc.target, res.t + dt)
        sol = solve(sc.mast, ship, tgt, model="paper", lever_arm=False)
        ang.append(np.stack([sol.alpha, sol.gamma, sol.beta], axis=-1))
    rate = (core.frames.wrap_angle(ang[2] - ang[1]) + core.frames.wrap_angle(ang[1] - ang[0])) / 4e-3
    np.testing.assert_allclose(res.gimbal_rate, rate, rtol=0, atol=1e-5 * np.abs(rate).max())


@pytest.mark.parametrize("batch", [False, True])
def test_minimum_range_is_exclusive_for_either_distance(batch):
    """MIN_RANGE_M = 1e-6 m: a target exactly 1e-6 m away is solved, closer is refused; for
    the commanded distance (lever arm off, f0 = (0, 0, -H)) and for the true one
    (a reference 5 m away)."""
    def run(target, **kw):
        ship = ShipState(kw.pop("position", (0.0, 0.0, 0.0)), roll=kw.pop("roll", 0.0))
        if batch:
            ship = ShipState(np.tile(ship.position, (2, 1)), roll=np.full(2, ship.roll))
            target = np.tile(target, (2, 1))
        return solve(kw.pop("mast"), ship, target, **kw)

    high = Mast(0.0, 0.0, 16.0)
    run((1e-6, 0.0, -16.0), mast=high, lever_arm=False, roll=0.2)          # dist_cmd == 1e-6
    with pytest.raises(ValueError, match="at the platform centre"):
        run((0.9e-6, 0.0, -16.0), mast=high, lever_arm=False, roll=0.2)
    ref = ShipState((5.0, 0.0, 0.0))
    run((1e-6, 0.0, 0.0), mast=Mast(0.0, 0.0, 0.0), reference=ref)        # range == 1e-6
    with pytest.raises(ValueError, match="at the platform centre"):
        run((0.9e-6, 0.0, 0.0), mast=Mast(0.0, 0.0, 0.0), reference=ref)


def test_range_error_lists_five_samples():
    f0 = solve(MAST, ShipState((0.0, 0.0, 0.0)), TARGET).platform_centre
    with pytest.raises(ValueError) as exc:
        solve(MAST, ShipState((0.0, 0.0, 0.0)), np.tile(f0, (7, 1)))
    assert "at samples [(0,), (1,), (2,), (3,), (4,)], distances" in str(exc.value)


# ------------------------------------------------------------------ the printed model's edges
def test_paper_undefined_lists_the_samples():
    ship = ShipState(np.zeros((3, 3)))
    targets = np.array([[1000.0, 0.0, -100.0], [0.0, 0.0, -500.0], [0.0, 0.0, -600.0]])
    with pytest.raises(core.paper.PaperModelUndefined) as exc:
        solve(MAST, ship, targets, model="paper")
    assert str(exc.value) == (
        "target: model='paper' is undefined where the target is vertically above or below the "
        "ship's centre h (eq. 3 divides by |hc| = 0) at samples [(1,), (2,)]; use model='exact'")
    many = np.tile([0.0, 0.0, -500.0], (7, 1))
    with pytest.raises(core.paper.PaperModelUndefined, match=r"at samples \[\(0,\), \(1,\), \(2,\), \(3,\), \(4,\)\];"):
        solve(MAST, ShipState(np.zeros((7, 3))), many, model="paper")
    with pytest.raises(core.paper.PaperModelUndefined, match=r"\(eq\. 3 divides by \|hc\| = 0\); use"):
        solve(MAST, ShipState((0.0, 0.0, 0.0)), (0.0, 0.0, -500.0), model="paper")


def test_paper_zenith_near_vertical_above_the_platform():
    """Eq. (1) at a target 1000 m above f (plus ε across): zenith for ε/dist below 1e-12,
    where Ψk = 0 and βk = π/2 exactly; not for ε = 1e-8 (Ψk = ±π/2 from the bow)."""
    f = np.asarray(paper.section3_centre((0.0, 0.0, 0.0), 0.0, MAST))
    for eps, zenith in ((5e-10, True), (1e-8, False)):
        sol = solve(MAST, ShipState((0.0, 0.0, 0.0)), tuple(f + (0.0, eps, -1000.0)), lever_arm=False,
                    model="paper")
        assert bool(sol.flags.zenith) is zenith
        if zenith:
            assert (float(sol.azimuth), float(sol.elevation)) == (0.0, math.pi / 2)
        else:
            assert abs(float(sol.azimuth)) == pytest.approx(math.pi / 2, rel=1e-6)


@pytest.mark.parametrize("sign, roll, az", [(1, -1.3812213700073914, 2.952017696802288),
                                            (-1, 1.414795240340664, -2.9855915671355606)])
def test_paper_gamma_at_its_bound_despite_rounding(sign, roll, az):
    """θ = 90° and Δ + φ = ±π/2: eq. (14) gives sin γ = ∓1, whose rounded value here is
    ∓(1 + 2.2e-16); the printed model must clip it, not return NaN."""
    a, g, b = paper.gimbal_angles(np.array(az), np.array(0.3), np.array(roll), np.array(math.pi / 2),
                                  np.array(0.0))
    assert float(g) == -sign * math.pi / 2
    assert np.isfinite(a) and np.isfinite(b)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_paper_azimuth_with_the_target_on_the_mast_line(side):
    """The target's foot on the line h f' (ahead of h: ∠f'hc = 0; behind: π), where the
    cosine of eq. (3) rounds to ±(1 + 2.2e-16): clipped, the printed azimuth is the exact one
    (to the arc cosine's sqrt(ε) conditioning)."""
    p, k, r = -2.930941225589648, 1.1913748518778293, 2185.9749830569763
    mast = Mast(50.0, p, 30.0)
    target = (side * r * math.cos(p - k), -side * r * math.sin(p - k), -500.0)
    pp = solve(mast, ShipState((0.0, 0.0, 0.0), k), target, lever_arm=False, model="paper")
    ex = solve(mast, ShipState((0.0, 0.0, 0.0), k), target, lever_arm=False)
    assert float(pp.azimuth) == pytest.approx(ex.azimuth, abs=1e-7)
    assert float(pp.elevation) == pytest.approx(ex.elevation, abs=1e-12)


def test_paper_model_raises_no_floating_point_warnings():
    """Eq. (13) divides by sin Δ, zero for a target dead ahead; eq. (1) divides 0 by 0 for a
    target at f. The printed model handles both without numpy warnings."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        mast = Mast(50.0, 0.0, 30.0)                                  # f on the bow line
        sol = solve(mast, ShipState((0.0, 0.0, 0.0)), (1000.0, 0.0, -150.0), lever_arm=False, model="paper")
        assert float(sol.alpha) == 0.0 and float(sol.azimuth) == 0.0
        with pytest.raises(ValueError, match=r"^target: at the platform centre"):
            solve(mast, ShipState((0.0, 0.0, 0.0)), (50.0, 0.0, -30.0), lever_arm=False, model="paper")


def test_broadcast_error_names_every_field_with_its_shape():
    with pytest.raises(ValueError) as exc:
        solve(Mast(50.0, 1.0, 30.0), ShipState(np.zeros((3, 3)), heading=np.zeros(2), yaw=np.zeros(4)),
              np.ones((3, 3)) * 1000, reference=ShipState(np.zeros((5, 3)), heading=np.zeros(6)))
    assert str(exc.value) == (
        "ship: batch shapes do not broadcast: ship.position (3, 3), ship.heading (2,), ship.roll (), "
        "ship.pitch (), ship.yaw (4,), target (3, 3), reference.position (5, 3), reference.heading (6,)")
    with pytest.raises(ValueError, match=r"ship\.pitch \(2,\), ship\.yaw \(\), target \(4, 3\)$"):
        solve(MAST, ShipState((0.0, 0.0, 0.0), pitch=np.zeros(2)), np.ones((4, 3)) * 1000)


@pytest.mark.parametrize("field", ["position", "heading", "roll", "pitch", "yaw", "target"])
def test_a_batch_in_one_field_alone_sets_the_shape(field):
    n = 3
    kw = dict(position=(200.0, 100.0, -2.0), heading=0.5, roll=0.1, pitch=0.05, yaw=0.02)
    target = TARGET
    if field == "target":
        target = np.array([TARGET, (900.0, 0.0, -10.0), (0.0, 800.0, -50.0)])
    elif field == "position":
        kw["position"] = np.array([kw["position"]] * n) + np.arange(n)[:, None]
    else:
        kw[field] = kw[field] + 0.01 * np.arange(n)
    sol = solve(MAST, ShipState(**kw), target)
    assert sol.alpha.shape == (n,) and sol.boresight.shape == (n, 3)
    for i in range(n):
        one = {k: (v[i] if np.ndim(v) and (k != "position" or np.ndim(v) == 2) else v) for k, v in kw.items()}
        single = solve(MAST, ShipState(**one), target[i] if field == "target" else target)
        assert sol.alpha[i] == pytest.approx(single.alpha, rel=1e-12)


def test_array_path_outputs_are_scalars_or_writeable_arrays():
    """A single sample given as numpy values comes back as numpy scalars; a batch as
    arrays that own their data (not read-only broadcast views)."""
    one = solve(MAST, ShipState(np.zeros(3), np.float64(0.1)), TARGET)
    assert type(one.alpha) is np.float64 and type(one.pointing_error) is np.float64
    many = solve(MAST, ShipState(np.zeros((2, 3))), TARGET)
    for a in (many.alpha, many.range, many.flags.zenith, many.boresight, many.platform_centre):
        assert a.flags.writeable and a.flags.owndata


def test_booleans_and_scalar_non_finite_messages():
    with pytest.raises(core.InputError) as exc:
        solve(MAST, ShipState((0.0, 0.0, 0.0), roll=np.array([True, False])), TARGET)
    assert (exc.value.field, exc.value.reason) == ("ship.roll", "expected numbers, got booleans")
    with pytest.raises(core.InputError) as exc:
        solve(MAST, ShipState((0.0, 0.0, 0.0), roll=float("nan")), TARGET)
    assert str(exc.value) == "ship.roll: non-finite value(s)" and exc.value.indices is None


def test_large_paper_batch_is_the_printed_model():
    """Above CHUNK_SAMPLES the exact model is evaluated in blocks; the printed one never is."""
    n = core.solver.CHUNK_SAMPLES + 5
    roll = np.linspace(-0.3, 0.3, n)
    ship = ShipState((200.0, 100.0, -2.0), math.pi / 6, roll)
    big = solve(MAST, ship, TARGET, model="paper")
    small = solve(MAST, ShipState((200.0, 100.0, -2.0), math.pi / 6, roll[[0, -1]]), TARGET, model="paper")
    np.testing.assert_array_equal(big.alpha[[0, -1]], small.alpha)
    assert big.pointing_error.max() > 1e-3            # the printed lever arm misses (errata E10)


def test_exact_model_raises_no_floating_point_warnings_at_the_centre():
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        f = solve(MAST, ShipState((0.0, 0.0, 0.0)), TARGET).platform_centre
        with pytest.raises(ValueError, match=r"^target: at the platform centre"):
            solve(MAST, ShipState(np.zeros((2, 3))), np.array([TARGET, f]))
        sol = solve(Mast(0.0, 0.0, 10.0), ShipState(np.zeros((1, 3))), (0.0, 0.0, -500.0))
        assert sol.flags.zenith.all()


# Hs [m], Tp [s] of NATO sea states 3-7 (Bales 1983), as pinned in docs/seas.md.
NATO = {3: (0.88, 7.5), 4: (1.88, 8.8), 5: (3.25, 9.7), 6: (5.0, 12.4), 7: (7.5, 15.0)}


@pytest.mark.parametrize("n", sorted(NATO))
def test_frigate_sea_state_presets_are_what_their_description_says(n):
    """frigate-ss<n>: the parametric frigate at 15 kn (7.7167 m/s) due north, NATO sea
    state n, long-crested waves 120° off the bow, 200 components, seed 1; mast 12 m aft and
    25 m up; the aircraft from 10 km at 600 m; 300 s at 50 Hz."""
    sc = core.get_scenario(f"frigate-ss{n}")
    m = sc.motion
    assert sc.name == f"frigate-ss{n}" and f"NATO sea state {n} " in sc.description
    assert (m.spectrum.hs, m.spectrum.tp, m.spectrum.sea_state) == (*NATO[n], n)
    assert m.vessel.name == "frigate" and m.seed == 1 and m.components == 200
    assert m.speed == pytest.approx(7.716666666666667, rel=1e-12)
    assert m.wave_heading == pytest.approx(2 * math.pi / 3, rel=1e-12)
    assert (sc.mast.offset, sc.mast.bearing, sc.mast.height) == (12.0, math.pi, 25.0)
    assert sc.track.speed == pytest.approx(7.716666666666667, rel=1e-12) and sc.track.heading == 0.0
    np.testing.assert_allclose(sc.target.position, [10_000 * math.cos(math.pi / 6), 5000.0, -600.0], rtol=1e-12)
    assert (sc.duration, sc.rate) == (300.0, 50.0)
    rms = m.response_rms()
    assert f"roll {math.degrees(rms['roll']):.2f}°" in sc.description


def test_printed_equations_called_directly_raise_no_floating_point_warnings():
    """paper.gimbal_angles and paper.command_angles are used outside solve (reproduce,
    errata): eq. (13) divides by sin Δ = 0 for Δ = 0, eq. (1) divides 0 by 0 for a target
    at f; both are handled without numpy warnings, without solve's error state."""
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        a, g, b = paper.gimbal_angles(np.array(0.0), np.array(0.2), np.array(0.0), np.array(0.0),
                                      np.array(0.0))
        assert (float(a), float(g)) == (0.0, 0.0) and float(b) == pytest.approx(0.2, rel=1e-15)   # β = βk
        mast = Mast(50.0, 0.0, 30.0)
        f = paper.section3_centre((0.0, 0.0, 0.0), 0.0, mast)
        az, el, _, zenith = paper.command_angles((np.array(0.0), np.array(0.0), np.array(0.0)), np.array(0.0),
                                                 f, mast)
        assert bool(zenith) and float(az) == 0.0


def test_check_scalar_messages_in_full():
    with pytest.raises(core.InputError) as exc:
        Mast(-1, 0.0, 1.0)
    assert str(exc.value) == "mast.offset: must be >= 0.0, got -1.0"
    with pytest.raises(core.InputError) as exc:
        Mast(1.0, 0.0, "30")
    assert str(exc.value) == "mast.height: expected a real number, got str"
    with pytest.raises(core.InputError) as exc:
        Harmonic(1.0, 0.0)
    assert str(exc.value) == "period: must be > 0, got 0.0"


def test_single_sample_fast_path_returns_python_floats_and_refuses_zero_range():
    sol = solve(MAST, ShipState((200.0, 100.0, -2.0), 0.5, 0.1), TARGET)
    assert type(sol.alpha) is float and type(sol.pointing_error) is float and type(sol.range) is float
    with pytest.raises(ValueError, match=r"^target: at the platform centre \(distance 0 m"):
        solve(Mast(0.0, 0.0, 0.0), ShipState((0.0, 0.0, 0.0)), (0.0, 0.0, 0.0))


def test_printed_arccot_0_pi_reading_and_undefined_samples():
    """E8's (0, π) reading of ctg⁻¹ for a level ship, where (13) is ctg⁻¹(cot Δ): α = Δ mod π,
    and 0 (arccot(+∞)) at Δ = 0. A sample without a value (here NaN) is named in the error."""
    d = np.array([0.0, -0.3, 0.3, 1.2])
    z = np.zeros_like(d)
    a, _, _ = paper.gimbal_angles(d, z + 0.2, z, z, z, arccot_0_pi=True)
    np.testing.assert_allclose(a, np.mod(d, np.pi), rtol=1e-15, atol=0)
    a, _, _ = paper.gimbal_angles(d, z + 0.2, z, z, z)
    np.testing.assert_allclose(a, d, rtol=1e-15, atol=0)
    with pytest.raises(paper.PaperModelUndefined) as exc:
        paper.gimbal_angles(d, z + 0.2, np.array([0.1, np.nan, 0.0, np.nan]), z, z)
    assert exc.value.field == "ship" and exc.value.indices == (1, 3)
    assert "at samples [(1,), (3,)]" in exc.value.reason


@pytest.mark.parametrize("scale", [1 / 26, 100.0])
@pytest.mark.parametrize("batch", [False, True])
def test_line_of_sight_is_the_unit_vector_to_the_target_near_and_far(scale, batch):
    """With S = H = 0 the true platform centre is h whatever the attitude: the line of
    sight is (A - h) / |A - h|, here along (3, 4, -12) / 13, at 0.5 m (under the 1 m a
    zero-length guard could confuse with a length) and at 1300 m."""
    h, d = (10.0, -5.0, 2.0), np.array([3.0, 4.0, -12.0]) * scale
    target = tuple(float(v) for v in np.add(h, d))
    ship = ShipState(h, 0.7, 0.1, -0.05, 0.2)
    if batch:
        ship = ShipState(np.array([h, h]), np.full(2, 0.7), np.full(2, 0.1), np.full(2, -0.05),
                         np.full(2, 0.2))
        target = np.array([target, target])
    sol = solve(Mast(0.0, 0.0, 0.0), ship, target)
    np.testing.assert_allclose(np.asarray(sol.range), 13.0 * scale, rtol=1e-12)
    np.testing.assert_allclose(np.reshape(sol.line_of_sight, (-1, 3)),
                               np.broadcast_to(np.array([3.0, 4.0, -12.0]) / 13.0, (2 if batch else 1, 3)),
                               rtol=1e-12, atol=1e-15)
