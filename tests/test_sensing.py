"""The continuous-time sensor, its coloured noise, the controller rate and the evaluation
rate, each against an independent reference (a closed form integrated by scipy, a brute
force search, an autocorrelation or Allan-deviation fit written here)."""

import math

import numpy as np
import pytest
from scipy import integrate, optimize

import tacan_core as core
from tacan_core import Harmonic, HarmonicMotion, InputError, Mast, Sensor, Servo, ShipState, ShipTrack, Target, simulate, simulate_blocks
from tacan_core.platform import sensing

LEVEL = Mast(0.0, 0.0, 0.0)            # S = H = 0: f at h
ABEAM = Target((0.0, 1e6, 0.0))        # starboard beam, on the horizon: error = |φ − φ sensed|
DEG = math.pi / 180

# ------------------------------------------------------------------ pure latency
AMP, PERIOD = 10 * DEG, 7.3
W = 2 * math.pi / PERIOD


def _dense_time_latency(tau, fu):
    """p95 and sup of e = |A sin ωt − A sin ω(t − a)| = 2A |sin(ωa/2)| |cos(ω(t − a/2))|
    with t uniform over the period and the age a uniform on [τ, τ + 1/fu), independent:
    P(e <= x) = fu ∫ (2/π) asin(min(1, x / (2A sin(ωa/2)))) da (scipy quad + brentq)."""
    span = 1.0 / fu
    peak = lambda a: 2 * AMP * math.sin(W * a / 2)          # noqa: E731
    cdf = lambda x: integrate.quad(lambda a: 2 / math.pi * math.asin(min(1.0, x / peak(a))),  # noqa: E731
                                   tau, tau + span, limit=200)[0] / span
    return optimize.brentq(lambda x: cdf(x) - 0.95, 1e-12, peak(tau + span), xtol=1e-14), peak(tau + span)


@pytest.mark.parametrize("rate", [50.0, 200.0, 1000.0])
@pytest.mark.parametrize("tau", [0.001, 0.005, 0.013, 0.020, 0.040])
def test_pure_latency_statistics_are_the_dense_time_closed_form(rate, tau):
    """A 50 Hz sensor with latency τ on a harmonic roll, the target abeam: p95 and max of the
    pointing error equal the dense-time closed form (age uniform on [τ, τ + 1/fu)) within
    2 % at output rates 50, 200 and 1000 Hz (the output samples alone, at 50 Hz against a
    50 Hz sensor, see τ rounded up to a whole update period instead)."""
    fu = 50.0
    res = simulate(LEVEL, ShipTrack(), HarmonicMotion(roll=Harmonic(AMP, PERIOD)), ABEAM, 73.0, rate,
                   sensor=Sensor(latency=tau, update_rate=fu))
    p95, peak = _dense_time_latency(tau, fu)
    assert res.summary.p95_pointing_error == pytest.approx(p95, rel=0.02)
    assert res.summary.max_pointing_error == pytest.approx(peak, rel=0.02)
    assert res.summary.max_pointing_error <= peak * (1 + 1e-9)
    assert res.warnings == ()


def test_pure_latency_at_the_output_samples_alone_sees_one_age():
    """Without oversampling (one evaluation sample per output sample, 50 Hz against a 50 Hz
    sensor) every sample sees the same age, one update period for 0 < τ <= 1/fu: p95 is that
    age's, 2A sin(ω/(2fu)) sin(0.95 π/2), off the dense-time value by more than the 2 %
    tolerance, and a warning names the field that decides it."""
    for tau in (0.001, 0.005, 0.015):
        res = simulate(LEVEL, ShipTrack(), HarmonicMotion(roll=Harmonic(AMP, PERIOD)), ABEAM, 73.0, 50.0,
                       sensor=Sensor(latency=tau, update_rate=50.0), oversampling=1)
        one_age = 2 * AMP * math.sin(W / 100.0) * math.sin(0.95 * math.pi / 2)
        assert res.summary.p95_pointing_error == pytest.approx(one_age, rel=0.005)
        assert abs(res.summary.p95_pointing_error / _dense_time_latency(tau, 50.0)[0] - 1) > 0.03
        assert [w[0] for w in res.warnings] == ["sensor.latency"]


def test_the_output_series_are_every_m_th_evaluation_sample():
    """The output series are the evaluation samples at the output times (the oversampled run
    and a run at the evaluation rate itself agree there), so series and summary are of
    the same run."""
    motion = HarmonicMotion(roll=Harmonic(AMP, PERIOD))
    sensor = Sensor(latency=0.007, update_rate=40.0)
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 10.0, 80.0, sensor=sensor, oversampling=8)
    dense = simulate(LEVEL, ShipTrack(), motion, ABEAM, 10.0, 640.0, sensor=sensor, oversampling=1)
    np.testing.assert_array_equal(res.t, np.arange(800) / 80.0)
    np.testing.assert_allclose(res.sensed, dense.sensed[::8], atol=1e-15)
    np.testing.assert_allclose(res.pointing_error, dense.pointing_error[::8], rtol=1e-9, atol=1e-15)
    assert res.summary.p95_pointing_error == pytest.approx(dense.summary.p95_pointing_error, rel=1e-9)


# ------------------------------------------------------------------ the update clock
@pytest.mark.parametrize("phase", [0.0, 0.004, 0.0249])
def test_the_value_used_is_the_last_update_measured_at_least_tau_before(phase):
    """t_u is the largest φ + j / fu <= t − τ (found here by searching the explicit list of
    update instants), and the sensed roll is the motion there: so φ [s] is the time of the
    update clock's tick after 0 (the form with φ in update periods is φ' = φ fu)."""
    tau, fu = 0.013, 40.0
    motion = HarmonicMotion(roll=Harmonic(0.2, 5.3))
    sensor = Sensor(latency=tau, update_rate=fu, update_phase=phase)
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 3.0, 100.0, sensor=sensor, oversampling=1)
    ticks = phase + np.arange(-10, 200) / fu
    want = ticks[np.searchsorted(ticks, res.t - tau + 1e-12, side="right") - 1]
    np.testing.assert_allclose(sensing.update_times(sensor, res.t), want, atol=1e-12)
    np.testing.assert_allclose(res.sensed[:, 0], 0.2 * np.sin(2 * np.pi * want / 5.3), atol=1e-12)
    age = res.t - want
    assert age.min() >= tau - 1e-12 and age.max() < tau + 1 / fu
    # the form ⌊(t − τ) fu − φ'⌋ / fu + φ' / fu holds with the phase in periods, φ' = φ fu
    p = phase * fu
    np.testing.assert_allclose(np.floor((res.t - tau) * fu - p + 1e-9) / fu + p / fu, want, atol=1e-12)


# ------------------------------------------------------------------ noise
def _noise(sensor, n, rate):
    """The sensor's noise alone: the sensed roll, pitch, yaw of a motionless ship."""
    t = np.arange(n) / rate
    zeros = np.zeros(n)
    ship = ShipState(np.zeros((n, 3)), zeros, zeros, zeros, zeros)
    still = lambda tm: (np.zeros_like(tm),) * 4              # noqa: E731
    got = sensing.sense(sensor, still, t, np.arange(n), ship, sensor.start())
    return np.stack([got.roll, got.pitch, got.yaw], axis=-1)


def _autocorrelation(x, lags):
    x = x - x.mean()
    return np.array([np.dot(x[:-k], x[k:]) / np.dot(x, x) * x.size / (x.size - k) for k in lags])


def test_gauss_markov_noise_has_its_rms_and_correlation_time():
    """σ = (1, 2, 0.5) mrad, T = (0.5, 2, 0.1) s at 100 Hz over 5000 s: RMS within 3 % of σ,
    T within 10 % from a least-squares fit of log ρ(k) = −k Δ / T over ρ > 0.2."""
    sigma, tc, rate = np.array([1e-3, 2e-3, 5e-4]), np.array([0.5, 2.0, 0.1]), 100.0
    x = _noise(Sensor(noise=tuple(sigma), noise_correlation_time=tuple(tc), update_rate=rate, seed=5),
               500_000, rate)
    np.testing.assert_allclose(np.sqrt(np.mean(x ** 2, axis=0)), sigma, rtol=0.03)
    for i in range(3):
        lags = np.arange(1, int(1.5 * tc[i] * rate) + 1)
        rho = _autocorrelation(x[:, i], lags)
        keep = rho > 0.2
        slope = np.sum(lags[keep] * np.log(rho[keep])) / np.sum(lags[keep] ** 2)
        assert -1.0 / (slope * rate) == pytest.approx(tc[i], rel=0.10)


def test_a_correlation_time_of_zero_is_white_noise_per_update():
    """T = 0 keeps the white noise drawn once per update (the same stream as before)."""
    a = _noise(Sensor(noise=1e-3, update_rate=50.0, seed=2), 4000, 200.0)
    b = _noise(Sensor(noise=1e-3, noise_correlation_time=0.0, update_rate=50.0, seed=2), 4000, 200.0)
    np.testing.assert_array_equal(a, b)
    held = a[::4]
    assert abs(_autocorrelation(held[:, 0], [1])[0]) < 0.05       # independent from update to update


def _allan_deviation(theta, dt, m):
    """Overlapping Allan deviation of the rate whose integral is ``theta`` (samples dt
    apart) at τ = m dt: σ²(τ) = <(θ[k+2m] − 2θ[k+m] + θ[k])²> / (2 τ²) (IEEE Std 952, C.1)."""
    d = theta[2 * m:] - 2 * theta[m:-m] + theta[:-2 * m]
    return math.sqrt(np.mean(d ** 2) / (2 * (m * dt) ** 2))


def test_angle_random_walk_has_slope_minus_half_at_the_stated_density():
    """N = 0.5 °/√h (roll), 0.1 °/√h (pitch), 0 (yaw): the rate's Allan deviation from the
    angle has slope −1/2 within 10 % over τ = 0.1 .. 100 s and reads N at τ = 1 s within 10 %;
    through the wire units of /simulate (1 °/√h = (π/180) / 60 rad/√s)."""
    from server.wire import platform as platform_wire

    wire = platform_wire.SensorIn(angle_random_walk_deg_rt_h=[0.5, 0.1, 0.0], update_rate_hz=10.0, seed=3)
    sensor = platform_wire.sensor_to_core(wire)
    density = np.array([0.5, 0.1]) * math.radians(1.0) / 60.0            # rad/√s
    x = _noise(sensor, 400_000, 10.0)                                    # 40000 s at 10 Hz
    taus = np.array([1, 3, 10, 30, 100, 300, 1000])                      # samples: 0.1 .. 100 s
    for i in range(2):
        adev = np.array([_allan_deviation(x[:, i], 0.1, m) for m in taus])
        slope = np.polyfit(np.log(taus * 0.1), np.log(adev), 1)[0]
        assert slope == pytest.approx(-0.5, rel=0.10)
        assert _allan_deviation(x[:, i], 0.1, 10) == pytest.approx(density[i], rel=0.10)
    np.testing.assert_array_equal(x[:, 2], 0.0)


def test_bias_instability_is_the_peak_of_the_rate_allan_deviation():
    """B = 10 °/h (an Xsens MTi-1-class MEMS gyro): the Allan deviation of the modelled rate
    bias peaks at B within 10 %, near 1.89 T_b (T_b = BIAS_CORRELATION_TIME_S)."""
    b = 10.0 * math.radians(1.0) / 3600.0
    x = _noise(Sensor(bias_instability=(b, 0.0, 0.0), update_rate=1.0, seed=8), 2_000_000, 1.0)
    taus = np.unique(np.logspace(1, 3.3, 25).astype(int))
    adev = np.array([_allan_deviation(x[:, 0], 1.0, m) for m in taus])
    assert adev.max() == pytest.approx(b, rel=0.10)
    assert 0.5 * 1.89 * sensing.BIAS_CORRELATION_TIME_S < taus[adev.argmax()] < 2 * 1.89 * sensing.BIAS_CORRELATION_TIME_S


@pytest.mark.parametrize("block", [3, 97, 999])
def test_blocks_concatenate_bit_for_bit_with_coloured_noise_a_controller_and_oversampling(block):
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    kw = dict(sensor=Sensor(latency=0.013, noise=(2e-4, 1e-4, 5e-5), bias=1e-4, update_rate=64.0, seed=3,
                            noise_correlation_time=(0.2, 0.0, 1.0), angle_random_walk=1e-4,
                            bias_instability=1e-5, update_phase=0.004),
              servo=Servo(natural_frequency={"alpha": 6.0, "gamma": 12.0, "beta": 12.0},
                          rate_limit=8 * DEG, acceleration_limit=40 * DEG, travel={"gamma": (-0.25, 0.25)}),
              inhibit=core.Inhibit(max_delay=0.05), controller_rate=32.0, oversampling=6)
    whole = simulate(sc.mast, sc.track, sc.motion, sc.target, 20.0, 64.0, **kw)
    parts = list(simulate_blocks(sc.mast, sc.track, sc.motion, sc.target, 20.0, 64.0, block_samples=block, **kw))
    assert len(parts) == -(-1280 // block)
    for name in ("t", "commanded", "achieved", "pointing_error", "twist_error", "transmitting",
                 "gimbal_rate", "gimbal_acceleration", "commanded_rate", "commanded_acceleration",
                 "sensed", "rate_limited", "acceleration_limited", "travel_limited"):
        np.testing.assert_array_equal(np.concatenate([getattr(p, name) for p in parts]),
                                      getattr(whole, name), err_msg=name)
    assert whole.summary.rate_saturation["gamma"] > 0


# ------------------------------------------------------------------ the controller rate
def test_the_controller_setpoint_is_the_causal_first_order_hold_of_its_samples():
    """A perfect gimbal (no servo) follows the controller's setpoint: at t in [t_j, t_j+1]
    the straight line from the command at t_j−1 to the one at t_j. On a roll with the target
    abeam the pointing error is then |φ(t) − (φ(t_j−1) + s (φ(t_j) − φ(t_j−1)))|,
    s = (t − t_j) fc; the commanded angles and rate are that line and its slope, with the
    commands c_j of a plain run at the controller rate."""
    fc, rate = 25.0, 200.0
    motion = HarmonicMotion(roll=Harmonic(0.1, 4.1))
    res = simulate(LEVEL, ShipTrack(), motion, ABEAM, 4.0, rate, sensor=Sensor(), controller_rate=fc)
    assert res.warnings == ()
    j = np.floor(res.t * fc + 1e-9).astype(int)
    s = (res.t * fc - j)[:, None]
    roll = lambda t: 0.1 * np.sin(2 * np.pi * t / 4.1)       # noqa: E731
    setpoint = roll((j - 1) / fc) + s[:, 0] * (roll(j / fc) - roll((j - 1) / fc))
    np.testing.assert_allclose(res.pointing_error, np.abs(roll(res.t) - setpoint), atol=1e-12)
    plain = simulate(LEVEL, ShipTrack(), motion, ABEAM, 4.0 + 1 / fc, fc, sensor=Sensor())
    keep = j >= 1                                              # c_{j−1} of the plain run from j = 1 on
    before, now = plain.commanded[j[keep] - 1], plain.commanded[j[keep]]
    np.testing.assert_allclose(res.commanded[keep], before + s[keep] * (now - before), atol=1e-12)
    np.testing.assert_allclose(res.commanded_rate[keep], (now - before) * fc, atol=1e-10)


@pytest.mark.parametrize("with_servo", [True, False])
def test_the_controller_rate_peaks_are_those_of_every_evaluation_sample(with_servo):
    """The setpoint's rate and acceleration are taken once a controller period (they are
    constant over it): the summary's peaks of a run evaluated 16 times an output sample
    equal the largest values of the same run output at every evaluation sample, for the
    whole run and for blocks whose edges fall inside controller periods (24 evaluation
    samples a period, 112 a block); the output series are every 16th of the fine run's."""
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    sensor = Sensor(latency=0.02, noise=0.01 * DEG, update_rate=50.0, seed=4)
    servo = Servo(natural_frequency=2 * math.pi * 3.0, damping=0.7) if with_servo else None
    kw = dict(sensor=sensor, servo=servo, controller_rate=800.0 / 24)
    coarse = simulate(sc.mast, sc.track, sc.motion, sc.target, 12.0, 50.0, oversampling=16, **kw)
    fine = simulate(sc.mast, sc.track, sc.motion, sc.target, 12.0, 800.0, oversampling=1, **kw)
    names = ["commanded_rate", "commanded_acceleration"] + (
        [] if with_servo else ["gimbal_rate", "gimbal_acceleration"])
    for name in names:
        np.testing.assert_allclose(getattr(coarse, name), getattr(fine, name)[::16],
                                   rtol=1e-9, atol=1e-9)
    for field, series in (("peak_commanded_rate", "commanded_rate"),
                          ("peak_commanded_acceleration", "commanded_acceleration")):
        peaks = np.max(np.abs(getattr(fine, series)), axis=0)
        got = [getattr(coarse.summary, field)[a] for a in ("alpha", "gamma", "beta")]
        np.testing.assert_allclose(got, peaks, rtol=1e-9)
        assert min(got) > 0
    blocks = list(simulate_blocks(sc.mast, sc.track, sc.motion, sc.target, 12.0, 50.0,
                                  block_samples=7, oversampling=16, **kw))
    for i, block in enumerate(blocks):
        part = fine.commanded_acceleration[i * 7 * 16:(i + 1) * 7 * 16]
        got = [block.summary.peak_commanded_acceleration[a] for a in ("alpha", "gamma", "beta")]
        np.testing.assert_allclose(got, np.max(np.abs(part), axis=0), rtol=1e-9)


def test_with_noise_and_a_controller_rate_the_achieved_acceleration_does_not_depend_on_the_rates():
    """A 100 Hz noisy sensor (white per update) and a 4 Hz servo, controller at 100 Hz: the
    peak achieved acceleration and the p95 do not depend on the output rate (50 .. 400 Hz at
    one evaluation rate, 3200 Hz: equal to 1e-6) and converge in the evaluation rate (the
    acceleration jumps at each controller instant and is seen one evaluation step later:
    within 2 % at 800 Hz, 0.5 % at 3200 Hz of 6400 Hz). The default controller rate is
    the sensor's; a setpoint stepped at the evaluation rate grows with it."""
    sc = core.SCENARIOS["frigate-ss5-harmonic"]
    sensor = Sensor(latency=0.005, noise=0.01 * DEG, update_rate=100.0, seed=1)
    servo = Servo(natural_frequency=2 * math.pi * 4.0, damping=0.7)

    def run(rate, m):
        res = simulate(sc.mast, sc.track, sc.motion, sc.target, 30.0, rate, sensor=sensor, servo=servo,
                       controller_rate=100.0, oversampling=m)
        assert [w[0] for w in res.warnings] == (["oversampling"] if m * rate < 1600 else [])
        return res.summary.peak_acceleration["gamma"], res.summary.p95_pointing_error

    same = np.array([run(rate, int(3200 / rate)) for rate in (50.0, 100.0, 200.0, 400.0)])
    np.testing.assert_allclose(same, same[[0]].repeat(4, axis=0), rtol=1e-6)
    fine, coarse = np.array(run(400.0, 16)), np.array(run(50.0, 16))
    np.testing.assert_allclose(same[0], fine, rtol=0.005)
    np.testing.assert_allclose(coarse, fine, rtol=0.02)
    # by default the controller runs at the sensor's update rate: the same run
    default = simulate(sc.mast, sc.track, sc.motion, sc.target, 30.0, 100.0, sensor=sensor, servo=servo,
                       oversampling=32)
    assert default.summary.peak_acceleration["gamma"] == pytest.approx(same[0, 0], rel=1e-9)
    # a setpoint stepped at every evaluation sample (controller = evaluation rate) is not a
    # physics rate: the held noise's steps reach the servo one evaluation step wide
    steps = [simulate(sc.mast, sc.track, sc.motion, sc.target, 30.0, 100.0, sensor=sensor, servo=servo,
                      controller_rate=100.0 * m, oversampling=m).summary.peak_acceleration["gamma"]
             for m in (8, 32)]
    assert steps[1] > 2 * steps[0] > 4 * same[0, 0]


# ------------------------------------------------------------------ rules and bad input
def test_the_automatic_oversampling_sees_the_age_span_at_64_points_a_controller_period_at_16():
    plan = core.evaluation_plan(50.0, Sensor(update_rate=50.0))
    assert plan.oversampling == 64 and plan.controller_rate is None and plan.warnings == ()
    assert core.evaluation_plan(1000.0, Sensor(update_rate=50.0)).oversampling == 4
    assert core.evaluation_plan(100.0, Sensor(latency=0.01)).oversampling == 1
    assert core.evaluation_plan(100.0).oversampling == 1
    # a controller faster than the output: m a multiple of controller_rate / rate
    plan = core.evaluation_plan(50.0, Sensor(update_rate=20.0), controller_rate=150.0)
    assert plan.oversampling == 48 and plan.controller_every == 16        # 16 a controller period
    plan = core.evaluation_plan(50.0, Sensor(update_rate=200.0), controller_rate=25.0)   # not the sensor's
    assert plan.oversampling == 8 and plan.controller_every == 16
    assert core.evaluation_plan(200.0, controller_rate=50.0, oversampling=3).controller_every == 12
    # 30 Hz out, 50 Hz controller: 5 output samples span 3 controller periods, m a multiple of 5
    plan = core.evaluation_plan(30.0, controller_rate=50.0)
    assert (plan.oversampling, plan.controller_every) == (30, 18)
    # with a servo the controller defaults to the sensor's update rate (where the rates fit)
    servo = Servo(natural_frequency=2 * math.pi)
    plan = core.evaluation_plan(100.0, Sensor(update_rate=50.0), servo)
    assert (plan.controller_rate, plan.oversampling, plan.controller_every) == (50.0, 8, 16)
    assert core.evaluation_plan(100.0, Sensor(update_rate=50.0)).controller_rate is None   # no servo
    odd = core.evaluation_plan(100.0, Sensor(update_rate=100 / math.pi), servo)
    assert odd.controller_rate is None and [w[0] for w in odd.warnings] == ["controller_rate"]


def test_a_servo_loop_below_ten_times_its_natural_frequency_is_warned_about():
    servo = Servo(natural_frequency=2 * math.pi * 4.0)
    assert [w[0] for w in core.evaluation_plan(30.0, servo=servo).warnings] == ["rate"]
    assert core.evaluation_plan(40.0, servo=servo).warnings == ()
    warned = core.evaluation_plan(400.0, servo=servo, controller_rate=20.0).warnings
    assert [w[0] for w in warned] == ["controller_rate"] and "20 Hz" in warned[0][1]


@pytest.mark.parametrize("make, field", [
    (lambda: Sensor(update_phase=0.01), "sensor.update_phase"),                   # no clock
    (lambda: Sensor(update_rate=50.0, update_phase=0.02), "sensor.update_phase"),  # a whole period
    (lambda: Sensor(update_rate=50.0, update_phase=-0.001), "sensor.update_phase"),
    (lambda: Sensor(noise_correlation_time=-1.0), "sensor.noise_correlation_time"),
    (lambda: Sensor(noise_correlation_time=(0.1, math.nan, 0.0)), "sensor.noise_correlation_time.pitch"),
    (lambda: Sensor(noise_correlation_time=1e7), "sensor.noise_correlation_time"),
    (lambda: Sensor(angle_random_walk=(0.0, 0.0, -1e-5)), "sensor.angle_random_walk.yaw"),
    (lambda: Sensor(bias_instability=-1e-6), "sensor.bias_instability"),
    (lambda: core.evaluation_plan(100.0, controller_rate=100 / math.pi), "controller_rate"),
    (lambda: core.evaluation_plan(100.0, controller_rate=0.0), "controller_rate"),
    (lambda: core.evaluation_plan(50.0, controller_rate=5e-324), "controller_rate"),       # found by the fuzzer
    (lambda: core.evaluation_plan(1e300, controller_rate=1e-300), "controller_rate"),
    (lambda: core.evaluation_plan(100.0, oversampling=0), "oversampling"),
    (lambda: core.evaluation_plan(100.0, oversampling=2.0), "oversampling"),
    (lambda: core.evaluation_plan(50.0, controller_rate=150.0, oversampling=4), "oversampling"),
    (lambda: core.evaluation_plan(30.0, controller_rate=50.0, oversampling=3), "oversampling"),
    (lambda: simulate(LEVEL, ShipTrack(), HarmonicMotion(), ABEAM, 100.0, 100.0,
                      sensor=Sensor(update_rate=100.0), max_samples=100_000), "samples"),
])
def test_bad_rates_and_noise_name_the_field(make, field):
    with pytest.raises(InputError) as err:
        make()
    assert err.value.field == field


def test_an_oversampling_that_does_not_fit_the_default_controller_drops_it_with_a_warning():
    servo = Servo(natural_frequency=2 * math.pi)
    plan = core.evaluation_plan(25.0, Sensor(update_rate=100.0), servo, oversampling=1)
    assert plan.oversampling == 1 and plan.controller_rate is None
    assert [w[0] for w in plan.warnings][0] == "controller_rate"
    assert core.evaluation_plan(25.0, Sensor(update_rate=100.0), servo, oversampling=8).controller_rate == 100.0
