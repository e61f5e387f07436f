"""The platform as built: sensor, servo, realisation (twist), inhibit, against closed forms
and independent formulations (scipy)."""

import math

import numpy as np
import pytest
import scipy.linalg
import scipy.signal
from scipy.spatial.transform import Rotation

import tacan_core as core
from tacan_core import (Harmonic, HarmonicMotion, Inhibit, InputError, Mast, Sensor, Servo,
                        ShipTrack, Target, simulate, simulate_blocks)
from tacan_core.kinematics import exact, frames
from tacan_core.platform import servo as servo_stage
from tacan_core.kinematics._xp import ARRAY
from tacan_core.platform.realisation import twist_angle

DEG = math.pi / 180
LEVEL = Mast(0.0, 0.0, 0.0)            # S = H = 0: f at h
ABEAM = Target((0.0, 1e6, 0.0))        # starboard beam, on the horizon
AHEAD = Target((1e6, 0.0, 0.0))


# ------------------------------------------------------------------ building blocks
def test_transition_matrix_is_scipy_expm():
    wn, zeta, kf, h = 2 * math.pi * 4.0, 0.7, 1.0, 0.013
    f = np.array([[0, 1, 0, 0], [-wn * wn, -2 * zeta * wn, wn * wn, 2 * zeta * wn * kf],
                  [0, 0, 0, 1], [0, 0, 0, 0]], dtype=float)
    for hh in (h, 1.7, 1e-5):
        np.testing.assert_allclose(servo_stage.transition(wn, zeta, kf, hh),
                                   scipy.linalg.expm(f * hh)[:2], rtol=1e-12, atol=1e-11)


@pytest.mark.parametrize("n", [0, 1, 3, 4, 5, 8, 1001])
def test_column_peaks_are_numpy_abs_max(n):
    """The summary's one-pass peaks (four running maxima a column) against numpy, for
    every memory layout the chain passes and lengths around the unrolling."""
    from tacan_core.platform._kernels import column_peaks

    gen = np.random.default_rng(n)
    for x in (gen.normal(size=(n, 3)), gen.normal(size=(3, n)).T, gen.normal(size=(n, 4))[:, 1:]):
        want = np.abs(x).max(axis=0) if n else np.zeros(3)
        np.testing.assert_array_equal(column_peaks(x), want)


def test_every_sample_loop_kernel_releases_the_gil():
    """A long kernel in a server's worker thread must not stall its event loop."""
    from tacan_core.platform import _kernels

    for kernel in (_kernels.servo_run, _kernels.inhibit_run, _kernels.backward_differences,
                   _kernels.column_peaks, _kernels._realise_dispatcher):
        assert kernel.targetoptions.get("nogil") is True, kernel.__name__


def test_a_limited_axis_needing_too_many_sub_steps_is_refused_naming_it():
    """A run's cost is bounded by its samples: an axis with a limit whose fn needs more
    than MAX_SUBSTEPS sub-steps an interval is refused, not computed for minutes."""
    rate = 100.0
    fn_max = servo_stage.MAX_SUBSTEPS * servo_stage.SUBSTEP_CYCLES * rate   # 2 x the rate
    motion = HarmonicMotion(roll=Harmonic(5 * DEG, 8.0))
    for limits in ({"rate_limit": 1e-3 * DEG}, {"acceleration_limit": 1.0}, {"travel": (-0.5, 0.5)}):
        with pytest.raises(InputError) as err:
            simulate(LEVEL, ShipTrack(), motion, ABEAM, 1.0, rate,
                     servo=Servo(natural_frequency=2 * math.pi * 1e4, **limits))
        assert err.value.field == "servo.natural_frequency"
        with pytest.raises(InputError) as err:
            simulate(LEVEL, ShipTrack(), motion, ABEAM, 1.0, rate,
                     servo=Servo(natural_frequency={"alpha": 1.0, "gamma": 2 * math.pi * 1.01 * fn_max,
                                                    "beta": 1.0}, **limits))
        assert err.value.field == "servo.natural_frequency.gamma"
        # at the bound it runs, and so does any fn on an axis without limits
        simulate(LEVEL, ShipTrack(), motion, ABEAM, 1.0, rate,
                 servo=Servo(natural_frequency=2 * math.pi * fn_max, **limits))
    free = simulate(LEVEL, ShipTrack(), motion, ABEAM, 1.0, rate, servo=Servo(natural_frequency=2 * math.pi * 1e4))
    ideal = simulate(LEVEL, ShipTrack(), motion, ABEAM, 1.0, rate)
    # a 10 kHz linear loop follows the straight-line command to O((w dt)^2 / wn^2)
    np.testing.assert_allclose(free.achieved, ideal.achieved, atol=1e-6)


def test_cross_axis_is_row_1_of_the_gimbal_matrix():
    rng = np.random.default_rng(0)
    a, g, b = rng.uniform(-3, 3, (3, 50))
    got = np.stack(exact.cross_axis_in_ship(ARRAY, a, g), axis=-1)
    np.testing.assert_allclose(got, frames.gimbal_matrix(a, g, b)[:, 1, :], atol=1e-15)


def test_twist_is_the_swing_twist_angle_of_scipy():
    """Twist = the twist part (about the line of sight) of the rotation from the ideal
    antenna frame to the achieved one, by quaternion projection (an independent form)."""
    rng = np.random.default_rng(1)
    n = 200
    los = rng.normal(size=(n, 3))
    los /= np.linalg.norm(los, axis=1)[:, None]
    az, el = np.arctan2(los[:, 1], los[:, 0]), np.arctan2(-los[:, 2], np.hypot(los[:, 0], los[:, 1]))
    ideal = Rotation.from_euler("ZY", np.stack([az, el], axis=-1))  # active: heading -> antenna axes
    perturb = Rotation.from_rotvec(rng.normal(size=(n, 3)) * 0.3)
    achieved = perturb * ideal
    m = achieved.as_matrix()                       # columns: antenna axes in heading axes
    got = twist_angle(ARRAY, tuple(m[:, :, 0].T), tuple(m[:, :, 1].T), tuple(los.T), 1.0)
    q = perturb.as_quat()                          # x, y, z, w (world frame rotation)
    want = 2 * np.arctan2(np.sum(q[:, :3] * los, axis=1), q[:, 3])
    want = np.remainder(want + np.pi, 2 * np.pi) - np.pi
    np.testing.assert_allclose(got, want, atol=1e-12)


def test_twist_of_a_pure_cross_level_rotation():
    """Ship level, target dead ahead, α = β = 0, γ = δ: the antenna turns about its
    boresight by +δ (y toward z), with no pointing error."""
    delta = np.array([0.01, -0.2, 0.5])
    ship = core.ShipState(position=np.zeros((3, 3)), heading=np.zeros(3), roll=np.zeros(3),
                          pitch=np.zeros(3), yaw=np.zeros(3))
    real = core.realisation.realise(LEVEL, ship, np.tile([1e4, 0.0, 0.0], (3, 1)),
                                    np.stack([np.zeros(3), delta, np.zeros(3)], axis=-1))
    np.testing.assert_allclose(real.twist_error, delta, atol=1e-15)
    np.testing.assert_allclose(real.pointing_error, 0.0, atol=1e-15)


# ------------------------------------------------------------------ ideal platform
def test_ideal_platform_unchanged_and_consistent():
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    res = sc.run()
    np.testing.assert_array_equal(res.pointing_error, res.solution.pointing_error)
    np.testing.assert_array_equal(res.commanded, res.achieved)
    assert res.transmitting.all() and res.summary.availability == 1.0
    assert res.summary.max_twist_error < 1e-12
    assert res.summary.peak_commanded_rate == res.summary.peak_rate
    # a simplification's twist is not zero: the lever arm off tilts the antenna frame
    import dataclasses
    off = dataclasses.replace(core.SCENARIOS["frigate-ss5-helo"], lever_arm=False).run()
    assert off.summary.max_twist_error > 1e-4


def test_perfect_sensor_and_unlimited_stiff_servo_reproduce_the_ideal():
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    ideal = simulate(sc.mast, sc.track, sc.motion, sc.target, 20.0, 50.0)
    res = simulate(sc.mast, sc.track, sc.motion, sc.target, 20.0, 50.0, sensor=Sensor())
    np.testing.assert_allclose(res.commanded, ideal.commanded, atol=1e-15)
    assert res.summary.max_pointing_error < 1e-12


# ------------------------------------------------------------------ sensing
def test_pure_latency_peak_error():
    """Roll ±25° at 8 s, S = H = 0, target abeam on the horizon, 10 ms latency, ideal
    servo: error = |φ(t) − φ(t − τ)|, peak 2A sin(ωτ/2) = 0.196°."""
    amp, period, tau = 25 * DEG, 8.0, 0.010
    w = 2 * math.pi / period
    motion = HarmonicMotion(roll=Harmonic(amp, period))
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 16.0, 100.0, sensor=Sensor(latency=tau))
    peak = 2 * amp * math.sin(w * tau / 2)
    assert math.degrees(peak) == pytest.approx(0.19635, abs=5e-5)
    assert res.summary.max_pointing_error == pytest.approx(peak, rel=0.01)
    delta = np.abs(amp * np.sin(w * res.t) - amp * np.sin(w * (res.t - tau)))
    np.testing.assert_allclose(res.pointing_error, delta, rtol=1e-7, atol=1e-12)


@pytest.mark.parametrize("azimuth_deg", [30.0, 60.0, 135.0])
def test_latency_error_scales_with_the_sine_off_the_roll_axis(azimuth_deg):
    amp, period, tau = 25 * DEG, 8.0, 0.010
    w = 2 * math.pi / period
    xi = math.radians(azimuth_deg)       # angle between the line of sight and the roll axis
    target = Target((1e6 * math.cos(xi), 1e6 * math.sin(xi), 0.0))
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(roll=Harmonic(amp, period)), target,
                   16.0, 100.0, sensor=Sensor(latency=tau))
    assert res.summary.max_pointing_error == pytest.approx(
        2 * amp * math.sin(w * tau / 2) * math.sin(xi), rel=0.01)
    delta = amp * np.sin(w * res.t) - amp * np.sin(w * (res.t - tau))
    exact_err = 2 * np.arcsin(math.sin(xi) * np.sin(np.abs(delta) / 2))   # rotation about x
    np.testing.assert_allclose(res.pointing_error, exact_err, rtol=1e-6, atol=1e-12)


def test_white_roll_noise_gives_rms_sigma():
    sigma = 1e-3
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(), ABEAM, 1000.0, 100.0,
                   sensor=Sensor(noise=(sigma, 0.0, 0.0), seed=7))
    assert res.summary.rms_pointing_error == pytest.approx(sigma, rel=0.03)
    np.testing.assert_allclose(res.pointing_error, np.abs(res.sensed[:, 0]), atol=1e-15)


def test_bias_and_heading_error():
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(), ABEAM, 1.0, 10.0,
                   sensor=Sensor(bias=(0.002, 0.0, 0.0)))
    np.testing.assert_allclose(res.pointing_error, 0.002, rtol=1e-9)
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(), ABEAM, 1.0, 10.0,
                   sensor=Sensor(heading_error=0.003))
    np.testing.assert_allclose(res.pointing_error, 0.003, rtol=1e-9)
    # the bias is added: sensed = true + bias, per axis, under motion
    motion = HarmonicMotion(roll=Harmonic(0.1, 7.0), pitch=Harmonic(0.05, 5.0), yaw=Harmonic(0.02, 9.0))
    bias = (0.002, -0.001, 0.0005)
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 2.0, 10.0, sensor=Sensor(bias=bias))
    for i, (amp, period) in enumerate(((0.1, 7.0), (0.05, 5.0), (0.02, 9.0))):
        np.testing.assert_allclose(res.sensed[:, i], amp * np.sin(2 * np.pi * res.t / period) + bias[i],
                                   rtol=1e-12, atol=1e-15)


def test_sensed_attitude_is_true_plus_bias_plus_the_seeded_noise():
    """The sensing stage alone, without latency or update rate: sensed = true + bias + σ n,
    n the seed's standard normal stream drawn (N, 3) in sample order (numpy's generator)."""
    from tacan_core import ShipState
    from tacan_core.platform import sensing

    n = 50
    t = np.arange(n) / 10.0
    roll, pitch = 0.1 * np.sin(t), 0.05 * np.cos(t)
    ship = ShipState(np.zeros((n, 3)), np.full(n, 0.3), roll, pitch, np.zeros(n))
    sensor = Sensor(noise=(1e-3, 2e-3, 3e-3), bias=(4e-3, -5e-3, 6e-3), seed=11)
    got = sensing.sense(sensor, None, t, np.arange(n), ship, sensor.start())
    draws = np.random.default_rng(11).standard_normal((n, 3)) * [1e-3, 2e-3, 3e-3]
    for i, true in enumerate((roll, pitch, np.zeros(n))):
        np.testing.assert_allclose((got.roll, got.pitch, got.yaw)[i], true + sensor.bias[i] + draws[:, i],
                                   rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(got.heading, 0.3, rtol=1e-15)


def test_a_rate_limited_servo_flags_its_samples_in_the_series():
    """Roll 0.2 rad over 4 s asks the γ axis for up to 0.2·2π/4 = 0.31 rad/s; a servo
    limited to 0.1 rad/s never exceeds it, and the series flags the samples where it holds it."""
    motion = HarmonicMotion(roll=Harmonic(0.2, 4.0))
    res = simulate(LEVEL, ShipTrack(), motion, AHEAD, 8.0, 50.0,
                   servo=Servo(natural_frequency=5.0, rate_limit=0.1))
    flags = res.rate_limited
    assert flags.shape == (res.t.size, 3) and flags[:, 1].mean() > 0.2
    speed = np.abs(np.diff(res.achieved[:, 1])) * 50.0        # mean rate over each interval
    assert speed.max() == pytest.approx(0.1, rel=1e-6) and np.all(speed <= 0.1 * (1 + 1e-9))
    assert speed[flags[1:, 1]].mean() > 0.09 and not flags[:, 0].any()


def test_a_servo_started_from_integer_commands_carries_float_commands():
    """The state ``start`` gives is carried and written in place by the loop: integer
    commands at the start must not make it an integer state (1.5 rad kept, not 1)."""
    state = servo_stage.start(Servo(natural_frequency=5.0), np.array([0, 0, 0]), np.array([1, 0, 0]), 0.01)
    np.testing.assert_array_equal(state.raw_command, [1.0, 0.0, 0.0])
    servo_stage.run(Servo(natural_frequency=5.0), np.array([[1.5, 0.25, -0.5]]), 0.01, state)
    np.testing.assert_array_equal(state.raw_command, [1.5, 0.25, -0.5])


def test_update_rate_holds_each_measurement():
    motion = HarmonicMotion(roll=Harmonic(0.2, 5.3))
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 3.0, 100.0,
                   sensor=Sensor(update_rate=10.0, latency=0.02))
    j = np.floor((res.t - 0.02) * 10.0 + 1e-9)
    np.testing.assert_allclose(res.sensed[:, 0], 0.2 * np.sin(2 * np.pi * (j / 10.0) / 5.3),
                               atol=1e-15)
    changes = np.flatnonzero(np.diff(res.sensed[:, 0]))
    np.testing.assert_array_equal(changes, np.flatnonzero(np.diff(j)))


# ------------------------------------------------------------------ servo: linear
@pytest.mark.parametrize("feedforward", [False, True])
@pytest.mark.parametrize("period, rate", [(2.0, 10.0), (4.0, 50.0), (8.0, 200.0), (4.0, 13.0)])
def test_linear_servo_amplitude_ratio_is_h_of_j_omega(period, rate, feedforward):
    """Roll only, target dead ahead: γc = −φ. The achieved γ's amplitude and phase at the
    roll frequency are those of H(jω) (scipy.signal.freqs)."""
    wn, zeta = 2 * math.pi * 0.3, 0.4
    w = 2 * math.pi / period
    servo = Servo(natural_frequency=wn, damping=zeta, feedforward=feedforward)
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(roll=Harmonic(5 * DEG, period)), AHEAD,
                   40.0 + 5 * period, rate, servo=servo)
    keep = res.t >= 40.0                          # the start-up transient has decayed (e^-30)
    t = res.t[keep]
    basis = np.stack([np.sin(w * t), np.cos(w * t)], axis=-1)
    (cs, cc), *_ = np.linalg.lstsq(basis, res.achieved[keep, 1], rcond=None)
    (ds, dc), *_ = np.linalg.lstsq(basis, res.commanded[keep, 1], rcond=None)
    got = complex(cs, cc) / complex(ds, dc)       # phasor ratio (sin, cos) -> e^{jωt}
    b = [2 * zeta * wn, wn * wn] if feedforward else [wn * wn]
    _, h = scipy.signal.freqs(b, [1.0, 2 * zeta * wn, wn * wn], worN=[w])
    assert abs(got) == pytest.approx(abs(h[0]), rel=0.01)
    assert abs(np.angle(got / h[0])) < 0.01
    # The only departure: the straight-line (first-order hold) command between samples,
    # whose fundamental is the sampled sine's times sinc²(ω dt / 2) (its harmonics near the
    # sample rate, aliased back onto ω by the sampling, add a few 1e-5 at 5 samples a second).
    hold = np.sinc(w / rate / 2 / np.pi) ** 2
    assert abs(got) == pytest.approx(abs(h[0]) * hold, rel=1e-4)
    assert abs(got) == pytest.approx(abs(servo.response(w)[1]), rel=0.01)


def test_sample_rate_does_not_change_the_answer():
    """The frigate at 50, 100 and 400 Hz, compared at common times after the start-up
    transient. Linear loop: the runs differ only by the straight-line interpolation of the
    command, O(dt²) (halving dt divides the difference by 4). With rate and acceleration
    limits reached ~half the time: a few µrad."""
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    kw = dict(natural_frequency=2 * math.pi * 1.0, damping=0.7)

    def differences(servo):
        runs = [simulate(sc.mast, sc.track, sc.motion, sc.target, 30.0, r, servo=servo)
                for r in (50.0, 100.0, 400.0)]
        keep = slice(250, None)                   # after the start-up transient (5 s)
        base = runs[-1].achieved[::8][keep]
        return [np.max(np.abs(frames.wrap_angle(res.achieved[::step][keep] - base)))
                for res, step in zip(runs[:-1], (1, 2))], runs[-1]

    (d50, d100), _ = differences(Servo(**kw))
    assert d50 < 1e-5 and 3.0 < d50 / d100 < 5.0
    (d50, d100), fine = differences(Servo(**kw, rate_limit=8 * DEG, acceleration_limit=30 * DEG))
    assert fine.summary.rate_saturation["gamma"] > 0.2
    assert d50 < 2e-5 and d100 < 1e-5


def test_velocity_lag_without_feedforward():
    """A ramp command c = v t: the lag is 2ζv/ωn without feed-forward, 0 with it."""
    wn, zeta, v, dt = 6.0, 0.5, 0.3, 0.01
    cmd = np.zeros((3000, 3))
    cmd[:, 1] = v * dt * np.arange(1, 3001)
    for ff, lag in ((False, 2 * zeta * v / wn), (True, 0.0)):
        s = Servo(natural_frequency=wn, damping=zeta, feedforward=ff)
        st = servo_stage.start(s, np.array([0.0, -v * dt, 0.0]), np.zeros(3), dt)
        out = servo_stage.run(s, cmd, dt, st)
        lag_got = frames.wrap_angle(cmd[-1, 1] - out.angles[-1, 1])
        assert lag_got == pytest.approx(lag, abs=1e-12)


# ------------------------------------------------------------------ servo: limits
def test_rate_limit_step_response_is_the_analytic_one():
    """A step D under a rate limit (no acceleration limit), from rest: the linear loop's
    step response until the rate reaches the limit, a ramp at the limit until the demanded
    acceleration changes sign (error 2ζ vmax / ωn), then the linear loop's free response
    from there. Phases 1 and 3 by scipy's expm, the switching time by brentq."""
    from scipy.optimize import brentq

    wn, zeta, vmax, big, dt = 8.0, 0.7, 0.5, 1.0, 0.001
    s = Servo(natural_frequency=wn, damping=zeta, rate_limit=vmax, feedforward=False)
    n = 3000
    cmd = np.full((n, 3), big)
    st = servo_stage.ServoState(theta=np.zeros(3), rate=np.zeros(3), command=np.full(3, big),
                                raw_command=np.full(3, big))
    out = servo_stage.run(s, cmd, dt, st)
    t = dt * np.arange(1, n + 1)
    a = np.array([[0.0, 1.0], [-wn * wn, -2 * zeta * wn]])      # (error-free) x = (θ - D, θ')

    def free(x0, tt):
        return scipy.linalg.expm(a * tt) @ x0

    x_start = np.array([-big, 0.0])
    t_a = brentq(lambda tt: free(x_start, tt)[1] - vmax, 1e-9, 0.13)
    e_a = -free(x_start, t_a)[0]
    e0 = 2 * zeta * vmax / wn
    t_b = t_a + (e_a - e0) / vmax
    want = np.empty(n)
    for i, ti in enumerate(t):
        if ti <= t_a:
            want[i] = big + free(x_start, ti)[0]
        elif ti <= t_b:
            want[i] = big - e_a + vmax * (ti - t_a)
        else:
            want[i] = big + free(np.array([-e0, vmax]), ti - t_b)[0]
    np.testing.assert_allclose(out.angles[:, 1], want, atol=1e-6 * big)
    assert np.max(np.abs(out.rate[:, 1])) <= vmax
    assert out.rate_limited[:, 1].sum() == pytest.approx((t_b - t_a) / dt, abs=2)


def test_acceleration_limit_gives_the_parabola_then_the_ramp():
    wn, zeta, vmax, amax, dt = 20.0, 0.7, 0.5, 2.0, 0.001
    s = Servo(natural_frequency=wn, damping=zeta, rate_limit=vmax, acceleration_limit=amax)
    cmd = np.full((400, 3), 1.0)
    st = servo_stage.ServoState(theta=np.zeros(3), rate=np.zeros(3), command=np.ones(3),
                                raw_command=np.ones(3))
    out = servo_stage.run(s, cmd, dt, st)
    t = dt * np.arange(1, 401)
    ta = vmax / amax
    want = np.where(t <= ta, 0.5 * amax * t * t, 0.5 * amax * ta * ta + vmax * (t - ta))
    np.testing.assert_allclose(out.angles[:, 0], want, atol=1e-12)
    assert np.all(np.abs(out.acceleration) <= amax) and np.all(np.abs(out.rate) <= vmax)


def test_rate_limit_below_the_commanded_peak_is_never_exceeded():
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    limit = 8 * DEG                      # the commanded γ peaks near 10.5 °/s
    res = simulate(sc.mast, sc.track, sc.motion, sc.target, 60.0, 100.0,
                   servo=Servo(natural_frequency=2 * math.pi * 2.0, rate_limit=limit))
    assert res.summary.peak_commanded_rate["gamma"] > 1.2 * limit
    assert np.max(np.abs(res.gimbal_rate)) <= limit
    assert res.summary.peak_rate["gamma"] == limit
    assert 0.05 < res.summary.rate_saturation["gamma"] < 0.95
    assert res.summary.max_pointing_error > 0.5 * DEG


def test_travel_limits_clip_count_and_flag():
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    res = simulate(sc.mast, sc.track, sc.motion, sc.target, 30.0, 50.0,
                   servo=Servo(natural_frequency=20.0, travel={"gamma": (-0.2, 0.2)}))
    beyond = np.abs(res.commanded[:, 1]) > 0.2
    assert beyond.any()
    np.testing.assert_array_equal(res.travel_limited[:, 1], beyond)
    assert res.summary.travel_limit_hits == {"alpha": 0, "gamma": int(beyond.sum()), "beta": 0}
    assert np.all(np.abs(res.achieved[:, 1]) <= 0.2)


def test_alpha_wrap_does_not_spin_the_long_way():
    """A target astern: α passes ±180° at every yaw swing; the servo follows the short way."""
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(yaw=Harmonic(0.5, 10.0)),
                   Target((-1e5, 0.0, -100.0)), 40.0, 20.0,
                   servo=Servo(natural_frequency=2 * math.pi * 2.0))
    assert np.ptp(res.commanded[:, 0]) > math.pi          # the command does wrap
    assert np.max(np.abs(res.gimbal_rate[:, 0])) < 0.4     # 0.31 rad/s commanded peak
    assert res.summary.max_pointing_error < 0.01


# ------------------------------------------------------------------ inhibit
def test_inhibit_on_a_scripted_trace():
    t = np.arange(6000) / 1000.0
    err = np.full(t.size, 0.1)
    err[(t >= 1.0) & (t < 2.0)] = 0.6      # above 0.5° for a second
    err[(t >= 2.0) & (t < 3.0)] = 0.3      # between the thresholds: stays off
    err[(t >= 3.0) & (t < 3.5)] = 0.19     # below 0.2°: resumes
    err[(t >= 4.0) & (t < 4.02)] = 0.55    # a 20 ms blip: still cut (latched)
    err[(t >= 4.02) & (t < 4.5)] = 0.25
    spec = Inhibit(off_above=0.5 * DEG, on_below=0.2 * DEG, max_delay=0.1)
    tx = core.metrics.inhibit(spec, t, np.radians(err))
    first_above = t[np.argmax(err > 0.5)]
    first_off = t[np.argmax(~tx)]
    assert 0.0 <= first_off - first_above <= 0.1 + 1e-12
    assert not tx[(t >= 1.1) & (t < 3.0)].any()
    back = t[np.flatnonzero(tx & (t > 1.1))[0]]
    assert back == 3.0                        # the first sample below 0.2°
    assert tx[(t >= 3.0) & (t < 4.1)].all()   # the blip keeps transmitting until 4.1 s ...
    assert not tx[(t >= 4.1) & (t < 4.5)].any()  # ... then stops, and 0.25° is not below 0.2°
    assert tx[t >= 4.5].all()
    # in blocks, with the state carried
    state = core.metrics.start_inhibit()
    parts = [core.metrics.inhibit(spec, t[i:i + 777], np.radians(err[i:i + 777]), state)
             for i in range(0, t.size, 777)]
    np.testing.assert_array_equal(np.concatenate(parts), tx)


def test_inhibit_in_a_simulation_counts_availability():
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    res = simulate(sc.mast, sc.track, sc.motion, sc.target, 60.0, 100.0,
                   servo=Servo(natural_frequency=2 * math.pi * 0.5, damping=0.7),
                   inhibit=Inhibit())
    assert 0.0 < res.summary.availability < 1.0
    assert res.summary.availability == pytest.approx(res.transmitting.mean())
    assert res.summary.interruptions >= 1


# ------------------------------------------------------------------ blocks
# 1 and 2: blocks no longer than the two samples of history the commanded rate and
# acceleration (a three-point stencil) carry over a block's start; 3, 97: longer ones;
# N = 2003 (a prime) leaves a partial last block for every size but 1
@pytest.mark.parametrize("block", [1, 2, 3, 97, 999, 4096])
def test_blocks_concatenate_bit_for_bit_with_state(block):
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    kw = dict(sensor=Sensor(latency=0.013, noise=(2e-4, 1e-4, 5e-5), bias=1e-4, update_rate=64.0,
                            seed=3),
              servo=Servo(natural_frequency={"alpha": 6.0, "gamma": 12.0, "beta": 12.0},
                          rate_limit=8 * DEG, acceleration_limit=40 * DEG,
                          travel={"gamma": (-0.25, 0.25)}),
              inhibit=Inhibit(max_delay=0.05))
    whole = simulate(sc.mast, sc.track, sc.motion, sc.target, 20.03, 100.0, **kw)
    parts = list(simulate_blocks(sc.mast, sc.track, sc.motion, sc.target, 20.03, 100.0,
                                 block_samples=block, **kw))
    assert whole.t.size == 2003 and len(parts) == -(-2003 // block)
    assert (block == 1 or 2003 % block) and sum(p.t.size for p in parts) == 2003
    for name in ("t", "commanded", "achieved", "pointing_error", "twist_error", "transmitting",
                 "gimbal_rate", "gimbal_acceleration", "commanded_rate", "commanded_acceleration",
                 "sensed", "rate_limited", "acceleration_limited", "travel_limited"):
        np.testing.assert_array_equal(np.concatenate([getattr(p, name) for p in parts]),
                                      getattr(whole, name), err_msg=name)
    assert whole.summary.rate_saturation["gamma"] > 0 and whole.summary.travel_limit_hits["gamma"] > 0
    assert 0 < whole.summary.availability < 1


# ------------------------------------------------------------------ validation
@pytest.mark.parametrize("make, field", [
    (lambda: Sensor(latency=-0.1), "sensor.latency"),
    (lambda: Sensor(noise=(1e-3, -1e-3, 0.0)), "sensor.noise.pitch"),
    (lambda: Sensor(update_rate=0.0), "sensor.update_rate"),
    (lambda: Sensor(seed=-1), "sensor.seed"),
    (lambda: Servo(natural_frequency=0.0), "servo.natural_frequency"),
    (lambda: Servo(natural_frequency=1.0, damping=0.0), "servo.damping"),
    (lambda: Servo(natural_frequency=1.0, rate_limit=-1.0), "servo.rate_limit"),
    (lambda: Servo(natural_frequency=1.0, acceleration_limit={"beta": 0.0}),
     "servo.acceleration_limit.beta"),
    (lambda: Servo(natural_frequency={"alpha": 1.0}), "servo.natural_frequency.gamma"),
    (lambda: Servo(natural_frequency=1.0, travel={"gamma": (0.1, 0.5)}), "servo.travel.gamma"),
    (lambda: Servo(natural_frequency=1.0, travel={"delta": (-0.1, 0.5)}), "servo.travel"),
    (lambda: Inhibit(off_above=0.001, on_below=0.002), "inhibit.on_below"),
    (lambda: Inhibit(max_delay=-1.0), "inhibit.max_delay"),
    (lambda: simulate(LEVEL, ShipTrack(), HarmonicMotion(), AHEAD, 1.0, 10.0, servo=3.0), "servo"),
])
def test_bad_settings_name_the_field(make, field):
    with pytest.raises(InputError) as err:
        make()
    assert err.value.field == field


def test_sample_index_looks_up_the_nearest_sample():
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(), AHEAD, 1.0, 10.0)
    assert res.sample_index(0.0) == 0 and res.sample_index(0.34) == 3 and res.sample_index(0.36) == 4
    assert res.sample_index(-5.0) == 0 and res.sample_index(99.0) == 9
    np.testing.assert_array_equal(res.sample_index(np.array([0.05, 0.51, 0.89])), [0, 5, 9])
    assert type(res.sample_index(0.34)) is int  # a scalar time gives a Python int (web/model.py)
    two = simulate(LEVEL, ShipTrack(), HarmonicMotion(), AHEAD, 0.2, 10.0)  # t = 0, 0.1 s
    assert [two.sample_index(t) for t in (-1.0, 0.04, 0.06, 0.1, 5.0)] == [0, 0, 1, 1, 1]
    one = simulate(LEVEL, ShipTrack(), HarmonicMotion(), AHEAD, 0.1, 10.0)  # t = 0 alone
    assert one.sample_index(3.0) == 0 and type(one.sample_index(3.0)) is int


def test_recorded_motion_with_latency_and_servo_holds_the_first_sample():
    """A record starts at t = 0: the pre-roll and the sensor's delay reach before it, where
    the record is held; after τ the error is the latency's |φ(t) − φ(t − τ)|."""
    t = np.arange(0.0, 20.0, 0.05)
    roll = np.radians(10.0) * np.sin(2 * np.pi * t / 8.0)
    motion = core.RecordedMotion(t, roll, np.zeros_like(t), np.zeros_like(t))
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 19.0, 50.0, sensor=Sensor(latency=0.04),
                   servo=Servo(natural_frequency=2 * math.pi * 20.0))
    assert np.isfinite(res.pointing_error).all()
    np.testing.assert_allclose(res.sensed[:3, 0], 0.0, atol=1e-15)     # held before the record
    late = res.t > 2.0
    want = np.abs(motion.attitude(res.t[late])[0] - motion.attitude(res.t[late] - 0.04)[0])
    np.testing.assert_allclose(res.pointing_error[late], want, atol=1e-5)   # + the 20 Hz servo lag


def test_the_kernels_wrap_is_the_floor_formula_bit_for_bit():
    """``_kernels._wrap`` returns x itself within |x| <= 3 (where the floor is 0) and the
    floor formula x − 2π floor((x + π) / 2π), kept in (−π, π], elsewhere: the same bits as
    the formula for every x, the boundaries of both branches and ±π included."""
    import math

    from numba import njit

    from tacan_core.platform import _kernels

    @njit
    def wrapped(x, out):
        for k in range(x.size):
            out[k] = _kernels._wrap(x[k])

    def formula(x):
        y = x - 2 * math.pi * math.floor((x + math.pi) / (2 * math.pi))
        return y + 2 * math.pi if y <= -math.pi else (y - 2 * math.pi if y > math.pi else y)

    gen = np.random.default_rng(8)
    edges = np.array([3.0, -3.0, math.pi, -math.pi, 0.0, -0.0, 2 * math.pi, -2 * math.pi, 1e6])
    x = np.concatenate([gen.uniform(-4, 4, 20000), gen.uniform(-1e4, 1e4, 5000), edges,
                        np.nextafter(edges, np.inf), np.nextafter(edges, -np.inf)])
    out = np.empty_like(x)
    wrapped(x, out)
    want = np.array([formula(v) for v in x])
    assert np.array_equal(out.view(np.int64), want.view(np.int64))
    assert np.all((out > -math.pi) & (out <= math.pi))
