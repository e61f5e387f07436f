"""``simulate``: the platform over a stretch of the ship's motion, as a chain of stages.

    motion (motion.scene) -> sensing (sensing.py) -> command (command.py)
        -> servo (servo.py) -> realisation (realisation.py) -> metrics (metrics.py)

This module only orchestrates them and carries their state from one block of samples to
the next (:func:`simulate_blocks`), so that blocks of any size give the series of one
:func:`simulate` bit for bit.

Without ``sensor`` and ``servo`` the platform is ideal (today's model): the command is
computed from the true state, the gimbal follows it exactly, and the gimbal rates and
accelerations are central differences of the *continuous-time* model (the whole solve
evaluated at t ± δ, δ = ``RATE_STEP_S``), not of the sampled series, so they do not
depend on the sample rate (an irregular sea at t ± δ is one harmonic sum of turned
phasors, :func:`_stencil_motions`, not two more evaluations of the sea). For a harmonic
of angular frequency ω the truncation error is (ωδ)²/6 of the rate and (ωδ)²/12 of the
acceleration, relative: 5e-7 and 3e-7 for the paper's fastest motion (3.5 s), 1e-7 for
a 9 s roll; rounding adds about 1e-12 rad/s and 1e-8 rad/s² (``tests/test_simulation.py``
checks both against closed forms). Peaks are
taken over the samples: a peak between two samples is missed by at most
1 - cos(ω / (2 rate)) relative (2e-5 for a 3.5 s motion at 100 Hz).

With a sensor or a servo, the achieved rates and accelerations are the servo's own
(exact at the samples); the commanded ones are backward differences of the commanded
samples (command.py). The chain then starts two evaluation samples before t = 0, so that
the servo starts in step with its command (angle and rate).

**Rates.** Three rates are physics, one is bookkeeping (:func:`evaluation_plan`,
docs/servo.md "Rates"): the sensor's update clock (``Sensor.update_rate``,
``update_phase``), the controller's loop rate (``controller_rate``, by default the
sensor's update rate when there is a servo: the command is computed from the sensed state
at j / controller_rate, and the setpoint the servo follows is the straight line from the
controller's previous output to its latest, over one controller period: a causal
first-order hold, one period behind), and the *evaluation rate* rate × oversampling at
which the chain is stepped and the summary's statistics are taken. The output series are
every ``oversampling``-th evaluation sample, so the series and the statistics are of the
same run. The automatic oversampling sees each controller period at
``CONTROLLER_SAMPLES`` points, or without a controller each sensor update period (the
held value's age span [τ, τ + 1/f_u)) at ``AGE_SAMPLES``; a rate too low for the
dynamics is a warning (``SimulationResult.warnings``) naming the field.

**Multi-rate evaluation.** Only the servo's recurrence, the realisation's errors and the
statistics run at the evaluation rate. The sensor and the command are computed at the
controller instants (or, without a controller, at every evaluation sample); the
controller's first-order hold is a numba kernel over the evaluation samples, its rate
and acceleration (constant over a controller period) are taken once a period; the
command's other fields, the sensed state and the realisation's vectors (``realise``'s
``output_every``) are kept at the output samples alone.
The true motion the realisation needs at the evaluation samples is, for an irregular
sea (a motion with ``series_and_rate`` and ``hermite_bound``), the harmonic sum and its
exact time derivative at nodes every p evaluation samples (p the largest divisor of the
oversampling whose bound h⁴/384 · Σ|c| ω⁴, h = p / evaluation rate, is within
``HERMITE_TOLERANCE_RAD`` = 1e-9 rad and ``HERMITE_TOLERANCE_M`` = 1e-7 m for every
degree of freedom: the output samples for the presets), interpolated by cubic Hermite
between them; where no p > 1 meets the bound the sum is evaluated at every sample. The
pointing error then moves by at most about the sum of the attitude errors (3e-9 rad);
the servo, whose command comes from the controller instants, is unchanged bit for bit
(``tests/test_simulation.py`` compares both paths on ``frigate-ss5``).

What it cannot do: the controller's setpoint is a first-order hold one period behind (a
zero-order hold with the rate fed forward, half a period behind on average, needs a servo
input the loop's kernel does not take); without a controller rate (no servo, or a sensor
without update rate) the command is computed at every evaluation sample, so a noisy
sensor's steps reach a servo at the evaluation rate (a warning says so); the run starts
in step with the command, not from rest; a
recorded motion (one with a time array ``t``) is held at its first sample before it
starts, where the pre-roll and the sensor's delay reach.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass

import math

import numpy as np

from .platform import command as command_stage
from .platform import metrics
from .platform import servo as servo_stage
from .errors import InputError
from .kinematics.frames import wrap_angle
from .kinematics.geometry import Mast, ShipState, check_scalar
from .platform.metrics import Inhibit, Summary
from .earth.motion import HarmonicMotion, ShipTrack, Target, attitude_at, reference_state, scene
from .platform.realisation import realise
from .platform.sensing import Sensor, sense
from .platform.servo import Servo
from .kinematics.solver import Solution, SolutionFlags, gimbal_angles_only, solve

__all__ = ["MAX_SIMULATION_SAMPLES", "RATE_STEP_S", "BLOCK_SAMPLES", "SimulationResult", "Summary",
           "simulate", "simulate_blocks", "sample_times", "solve_at", "EvaluationPlan",
           "evaluation_plan", "AGE_SAMPLES", "CONTROLLER_SAMPLES", "LOOP_RATE_PER_FN",
           "MAX_OVERSAMPLING"]

#: The most samples ``simulate`` computes by default (memory: about 1 kB a sample).
MAX_SIMULATION_SAMPLES = 2_000_000
#: Step δ [s] of the central differences for gimbal rates and accelerations.
RATE_STEP_S = 1e-3
GIMBAL_AXES = ("alpha", "gamma", "beta")
#: Samples per block of :func:`simulate_blocks` (bounded memory for long runs).
BLOCK_SAMPLES = 65_536
#: Samples the chain runs before t = 0 (sensor + servo): the servo starts from the command's
#: angle and rate at the last of them.
PRE_ROLL_SAMPLES = 2
#: The automatic oversampling evaluates at least this many samples per sensor update
#: period, so that the statistics see the held value's whole age span [τ, τ + 1/f_u)
#: (the largest age is then missed by at most 1/64 of a period: docs/servo.md "Rates").
AGE_SAMPLES = 64
#: The automatic oversampling evaluates at least this many samples per controller period:
#: the setpoint is continuous there, so the pointing statistics converge with a few (p95 to
#: 3e-4 at 4 and 1e-4 at 16, max and RMS to 2e-5), the peak achieved acceleration, which
#: jumps at controller instants and is seen one evaluation step later, as O(1 / samples):
#: −1.0 % at 16 (docs/servo.md "Rates").
CONTROLLER_SAMPLES = 16
#: A servo loop run (controller rate, else evaluation rate) below this many times its
#: natural frequency fn is warned about.
LOOP_RATE_PER_FN = 10.0
#: Largest oversampling (evaluation samples per output sample).
MAX_OVERSAMPLING = 10_000
#: The irregular sea is evaluated (with its exact rates) every p evaluation samples and
#: interpolated between by cubic Hermite where its error bound (``hermite_bound``) is
#: within these for every degree of freedom: attitude [rad], translation [m].
HERMITE_TOLERANCE_RAD, HERMITE_TOLERANCE_M = 1e-9, 1e-7


@dataclass(frozen=True)
class SimulationResult:
    """A simulated time series of N samples.

    Attributes
    ----------
    t : (N,) [s]
    roll, pitch, yaw, heading : (N,) [rad], the true ship
    position : (N, 3) h [m, NED]
    target : (N, 3) A [m, NED]
    solution : Solution of shape (N,)
        The command (computed from the sensed state) and its realisation by the
        *achieved* angles on the true ship: ``alpha``, ``gamma``, ``beta``, ``azimuth``,
        ``elevation``, ``platform_centre`` and ``flags`` are the command's;
        ``true_platform_centre``, ``range``, ``pointing_error``, ``boresight`` and
        ``line_of_sight`` the realisation's. On the ideal platform it is ``solve``'s.
    gimbal_rate, gimbal_acceleration : (N, 3), columns α, γ, β [rad/s], [rad/s²]
        Of the achieved motion.
    summary : Summary
    commanded, achieved : (N, 3)
        Commanded and achieved α, γ, β [rad].
    commanded_rate, commanded_acceleration : (N, 3) [rad/s], [rad/s²]
    pointing_error : (N,) [rad]
        Achieved boresight against the true line of sight.
    twist_error : (N,) [rad]
        Rotation of the antenna about its boresight (docs/conventions.md).
    transmitting : (N,) bool
    sensed : (N, 4) or None
        Sensed roll, pitch, yaw, heading [rad] (None without a sensor).
    rate_limited, acceleration_limited, travel_limited : (N, 3) bool
        The servo reached its rate or acceleration limit in the interval ending at the
        sample, or its command was clipped to travel (all False without a servo).
    warnings : tuple of (field, message)
        Rates too low for the dynamics (:func:`evaluation_plan`), each naming the
        ``simulate`` argument to change.
    """

    t: np.ndarray
    roll: np.ndarray
    pitch: np.ndarray
    yaw: np.ndarray
    heading: np.ndarray
    position: np.ndarray
    target: np.ndarray
    solution: Solution
    gimbal_rate: np.ndarray
    gimbal_acceleration: np.ndarray
    summary: Summary
    commanded: np.ndarray | None = None
    achieved: np.ndarray | None = None
    commanded_rate: np.ndarray | None = None
    commanded_acceleration: np.ndarray | None = None
    pointing_error: np.ndarray | None = None
    twist_error: np.ndarray | None = None
    transmitting: np.ndarray | None = None
    sensed: np.ndarray | None = None
    rate_limited: np.ndarray | None = None
    acceleration_limited: np.ndarray | None = None
    travel_limited: np.ndarray | None = None
    warnings: tuple = ()

    def sample_index(self, t) -> np.ndarray | int:
        """Index of the sample nearest to time(s) ``t`` [s], clipped to the series (what a
        viewer scrubbing a computed series looks up)."""
        times = np.asarray(self.t)
        i = np.clip(np.searchsorted(times, t), 1, times.size - 1) if times.size > 1 else \
            np.zeros(np.shape(t), dtype=np.intp)
        if times.size > 1:
            i = np.where(np.abs(times[i - 1] - t) <= np.abs(times[i] - t), i - 1, i)
        return int(i) if np.ndim(i) == 0 else i


def sample_times(duration: float, rate: float, max_samples: int = MAX_SIMULATION_SAMPLES):
    """t_k = k / rate for k = 0 .. N-1, N = round(duration * rate) (end exclusive).

    Raises :class:`InputError` naming ``duration`` or ``rate`` when either is not finite and
    positive, and ``samples`` when N < 1 or N > ``max_samples``.
    """
    duration = check_scalar("duration", duration, positive=True)
    rate = check_scalar("rate", rate, positive=True)
    n = duration * rate
    if not n < 1e15:
        raise InputError("samples", f"duration * rate = {n:g} exceeds the limit of {max_samples}")
    n = int(round(n))
    if n < 1:
        raise InputError("samples", f"duration * rate = {duration * rate:g} gives no sample")
    if n > max_samples:
        raise InputError("samples", f"duration * rate = {n} exceeds the limit of {max_samples}")
    return np.arange(n) / rate


# ------------------------------------------------------------------ rates
@dataclass(frozen=True)
class EvaluationPlan:
    """How a run is evaluated (:func:`evaluation_plan`).

    Attributes
    ----------
    oversampling : int
        m: evaluation samples per output sample (evaluation rate = m × rate).
    controller_rate : float or None
        The controller's rate [Hz] (given, or the sensor's update rate by default); None:
        the command at every evaluation sample.
    controller_every : int or None
        n: evaluation samples per controller sample (None without a controller rate).
    warnings : tuple of (field, message)
    """

    oversampling: int
    controller_rate: float | None
    controller_every: int | None
    warnings: tuple = ()


def _whole(ratio: float) -> int | None:
    """``ratio`` as a whole number when it is one to rounding, else None."""
    if not 0.5 <= ratio < 1e15:
        return None
    n = round(ratio)
    return int(n) if n >= 1 and abs(ratio - n) <= 1e-9 * n else None


def _commensurate(rate: float, controller_rate: float) -> int | None:
    """The smallest q <= MAX_OVERSAMPLING with q × rate a whole multiple of controller_rate
    (every controller instant then falls on an evaluation instant), or None."""
    return next((q for q in range(1, MAX_OVERSAMPLING + 1) if _whole(q * rate / controller_rate)),
                None)


def evaluation_plan(rate: float, sensor: Sensor | None = None, servo: Servo | None = None,
                    controller_rate: float | None = None,
                    oversampling: int | None = None) -> EvaluationPlan:
    """The evaluation rate, the controller rate and its place in it, and the warnings of a
    run (docs/servo.md, "Rates").

    Parameters
    ----------
    rate : float
        Output samples per second [Hz].
    sensor, servo : optional
        As for :func:`simulate`.
    controller_rate : float or None
        [Hz], > 0: q × rate must be a whole multiple of it for some whole q <= 10^4 (every
        controller instant an evaluation instant; the oversampling is then a multiple of
        q). None: with a servo and a sensor with an update rate, the sensor's update rate
        (a controller in step with its sensor, where rate allows it); else none.
    oversampling : int or None
        m >= 1 evaluation samples per output sample; None: the smallest multiple of q that
        sees each controller period at ``CONTROLLER_SAMPLES`` points, or without a
        controller each sensor update period at ``AGE_SAMPLES`` points (a held value's age
        span [τ, τ + 1/f_u), whose error jumps at each update); 1 with neither.

    Returns
    -------
    EvaluationPlan

    Raises
    ------
    InputError
        Naming ``rate``, ``controller_rate`` or ``oversampling``.
    """
    rate = check_scalar("rate", rate, positive=True)
    warnings = []
    step = 1                                    # m must be a multiple of this
    if controller_rate is not None:
        controller_rate = check_scalar("controller_rate", controller_rate, positive=True)
        if not rate / controller_rate <= 1e9:
            raise InputError("controller_rate", f"must be at least rate / 1e9 = {rate / 1e9:g} Hz, "
                                                f"got {controller_rate:g}")
        step = _commensurate(rate, controller_rate)
        if step is None:
            raise InputError("controller_rate", f"no whole number q <= {MAX_OVERSAMPLING} makes "
                                                f"q * rate ({rate:g} Hz) a whole multiple of "
                                                f"{controller_rate:g} Hz (every controller instant "
                                                f"must be an evaluation instant)")
    elif servo is not None and sensor is not None and sensor.update_rate is not None:
        step = _commensurate(rate, sensor.update_rate)
        if step is None or (isinstance(oversampling, (int, np.integer)) and oversampling >= 1
                            and oversampling % step):
            step = 1
            warnings.append(("controller_rate", f"unset, and the sensor's update rate "
                                                f"{sensor.update_rate:g} Hz does not fit rate "
                                                f"{rate:g} Hz and oversampling {oversampling}: the "
                                                f"servo follows the held command at every evaluation "
                                                f"sample, so its accelerations depend on the "
                                                f"evaluation rate"))
        else:
            controller_rate = float(sensor.update_rate)
    # The rate at which the command's held value changes: the controller's, else the sensor's.
    held = controller_rate if controller_rate is not None else (
        sensor.update_rate if sensor is not None else None)
    if oversampling is not None:
        if isinstance(oversampling, bool) or not isinstance(oversampling, (int, np.integer)) \
                or not 1 <= oversampling <= MAX_OVERSAMPLING:
            raise InputError("oversampling", f"expected a whole number 1 .. {MAX_OVERSAMPLING} "
                                             f"or None, got {oversampling!r}")
        m = int(oversampling)
        if m % step:
            raise InputError("oversampling", f"must be a multiple of {step} (so that every controller "
                                             f"instant is an evaluation instant), got {m}")
    else:
        points = AGE_SAMPLES if controller_rate is None else CONTROLLER_SAMPLES
        need = 1 if held is None else math.ceil(points * held / rate * (1 - 1e-12))
        m = min(MAX_OVERSAMPLING // step * step, step * max(1, math.ceil(need / step)))
    eval_rate = m * rate
    every = None if controller_rate is None else int(round(eval_rate / controller_rate))
    if servo is not None:
        fn = float(np.max(servo.axes["wn"])) / (2 * math.pi)
        loop = controller_rate if controller_rate is not None else eval_rate
        if loop < LOOP_RATE_PER_FN * fn:
            warnings.append(("controller_rate" if controller_rate is not None else "rate",
                             f"the servo loop runs at {loop:g} Hz, below {LOOP_RATE_PER_FN:g} x its "
                             f"natural frequency {fn:g} Hz"))
    if held is not None and eval_rate < (AGE_SAMPLES if controller_rate is None else
                                         CONTROLLER_SAMPLES) * held * (1 - 1e-12):
        if controller_rate is None:
            where = ("sensor.latency" if 0.0 < sensor.latency < 1.0 / rate and m == 1
                     else "oversampling")
            warnings.append((where, f"the held sensor value's age spans [{sensor.latency:g}, "
                                    f"{sensor.latency + 1 / sensor.update_rate:g}) s but is evaluated "
                                    f"every {1 / eval_rate:g} s only (fewer than {AGE_SAMPLES} points "
                                    f"an update): the statistics depend on the rate"))
        else:
            warnings.append(("oversampling", f"a controller period is evaluated at {eval_rate / held:g} "
                                             f"points only (fewer than {CONTROLLER_SAMPLES}): the statistics "
                                             f"depend on the rate"))
    if sensor is not None and sensor.update_rate is None and sensor.noisy:
        warnings.append(("sensor.update_rate", "noise without an update rate is drawn at every "
                                               "evaluation sample: its effect depends on the rate"))
    return EvaluationPlan(oversampling=m, controller_rate=controller_rate, controller_every=every,
                          warnings=tuple(warnings))


def _evaluation_times(t: np.ndarray, m: int, eval_rate: float) -> np.ndarray:
    """The m evaluation times t_k + i / eval_rate (i = 0 .. m − 1) of each output time."""
    return t if m == 1 else (t[:, None] + np.arange(m) / eval_rate).ravel()


def _every(x, m: int):
    """Every m-th sample (the output samples) of an evaluation-rate array, or x itself."""
    return x if m == 1 or x is None else x[::m]


def _decimate(res: "SimulationResult", m: int, t: np.ndarray) -> "SimulationResult":
    """The output samples (every m-th) of an evaluation-rate result; its summary kept."""
    sol = res.solution
    solution = Solution(**{name: _every(getattr(sol, name), m) for name in (
        "azimuth", "elevation", "alpha", "gamma", "beta", "platform_centre",
        "true_platform_centre", "range", "pointing_error", "boresight", "line_of_sight")},
        flags=type(sol.flags)(_every(sol.flags.zenith, m), _every(sol.flags.gimbal_lock, m)))
    arrays = {name: _every(getattr(res, name), m) for name in (
        "roll", "pitch", "yaw", "heading", "position", "target", "gimbal_rate",
        "gimbal_acceleration", "commanded", "achieved", "commanded_rate",
        "commanded_acceleration", "pointing_error", "twist_error", "transmitting", "sensed",
        "rate_limited", "acceleration_limited", "travel_limited")}
    return SimulationResult(t=t, solution=solution, summary=res.summary, warnings=res.warnings,
                            **arrays)


def _stencil_angles(mast, track, motion, target, t, lever_arm, reference, model):
    """(N, 3) gimbal angles α, γ, β at times ``t``."""
    ship, target_t = scene(track, motion, target, t)
    return np.stack(gimbal_angles_only(mast, ship, target_t, lever_arm=lever_arm, model=model,
                                       reference=reference), axis=-1)


# ---------------------------------------------------------------- the sea of the stencil
_ATTITUDE, _TRANSLATION = ("roll", "pitch", "yaw"), ("surge", "sway", "heave")


class _Evaluated:
    """A wave motion already evaluated at the times ``t``: ``attitude`` and
    ``translation`` at exactly those times return the values, at any others they ask
    the motion itself (what :func:`scene` calls)."""

    def __init__(self, motion, t: np.ndarray, values: np.ndarray) -> None:
        self.motion, self.t = motion, t
        self._attitude, self._translation = tuple(values[:3]), tuple(values[3:])

    def _same(self, t) -> bool:
        return t is self.t or (np.shape(t) == self.t.shape and np.array_equal(t, self.t))

    def attitude(self, t):
        return self._attitude if self._same(t) else self.motion.attitude(t)

    def translation(self, t):
        return self._translation if self._same(t) else self.motion.translation(t)


def _stencil_motions(motion, t: np.ndarray):
    """``[(t − δ, motion), (t + δ, motion)]``: the rate stencil's times and the motion
    to evaluate there.

    A motion with ``shifted_series`` (the irregular sea) is evaluated once for both: one
    harmonic sum over ``t`` whose rows are the components turned by e^{∓iωδ}, so that
    the sea's exponentials are not computed again for each side (equal to evaluating it
    at t ± δ up to rounding, ``tests/test_simulation.py``). The samples at t themselves
    are the motion's own (bit for bit what :func:`scene` gives at t). Any other motion is
    asked at t ± δ."""
    steps = (-RATE_STEP_S, RATE_STEP_S)
    times = [t + step for step in steps]
    shifted = getattr(motion, "shifted_series", None)
    if shifted is None:
        return [(ts, motion) for ts in times]
    values = shifted(t, steps, _ATTITUDE + _TRANSLATION)
    return [(ts, _Evaluated(motion, ts, v)) for ts, v in zip(times, values)]


def _hermite_every(motion, m: int, dt: float) -> int:
    """p: the largest divisor of ``m`` whose node step p·dt [s] keeps the cubic Hermite
    interpolation of ``motion`` within ``HERMITE_TOLERANCE_RAD`` / ``_M`` (1: no
    interpolation; also for a motion without ``series_and_rate`` / ``hermite_bound``)."""
    if m == 1 or not hasattr(motion, "hermite_bound") or not hasattr(motion, "series_and_rate"):
        return 1
    tol = np.array([HERMITE_TOLERANCE_RAD] * 3 + [HERMITE_TOLERANCE_M] * 3)
    per_s4 = motion.hermite_bound(1.0, _ATTITUDE + _TRANSLATION)     # the bound is ∝ h⁴
    for p in range(m, 1, -1):
        if m % p == 0 and np.all(per_s4 * (p * dt) ** 4 <= tol):
            return p
    return 1


def _hermite_motion(motion, p: int, dt: float, times: np.ndarray, e: np.ndarray):
    """``motion`` at the evaluation ``times`` (evaluation indices ``e``, consecutive, times
    e·dt), as an :class:`_Evaluated`: the sea and its exact rates at the nodes j·p·dt
    (one harmonic sum, ``series_and_rate``), cubic Hermite between them. Its error is at
    most ``motion.hermite_bound(p·dt)`` (:func:`_hermite_every` keeps it within the
    tolerances); at the nodes (every output sample) the values are the sum's own."""
    from .sea.waves import hermite_weights

    j0, j1 = int(e[0]) // p, int(e[-1]) // p + 1
    h = p * dt
    nodes = motion.series_and_rate(np.arange(j0, j1 + 1) * h, _ATTITUDE + _TRANSLATION)
    y, slope = nodes[0], nodes[1] * h                           # (6, J + 1)
    w = np.stack(hermite_weights(np.arange(p) / p))              # (4, p)
    a = np.stack([y[:, :-1], slope[:, :-1], y[:, 1:], slope[:, 1:]], axis=-1)  # (6, J, 4)
    values = (a @ w).reshape(6, -1)[:, int(e[0]) - j0 * p:int(e[-1]) - j0 * p + 1]
    return _Evaluated(motion, times, values)


def _ship_slice(ship: ShipState, sl: slice) -> ShipState:
    return ShipState(position=np.asarray(ship.position)[sl], heading=np.asarray(ship.heading)[sl],
                     roll=np.asarray(ship.roll)[sl], pitch=np.asarray(ship.pitch)[sl],
                     yaw=np.asarray(ship.yaw)[sl])


class _Chain:
    """The stages of one run and the state they carry from block to block."""

    def __init__(self, mast, track, motion, target, rate, lever_arm, translation, model,
                 sensor, servo, inhibit, controller_rate=None, oversampling=None,
                 mpm_duration=metrics.MPM_DURATION_S):
        for name, value, kind in (("sensor", sensor, Sensor), ("servo", servo, Servo),
                                  ("inhibit", inhibit, Inhibit)):
            if value is not None and not isinstance(value, kind):
                raise InputError(name, f"expected a {kind.__name__} or None, "
                                       f"got {type(value).__name__}")
        self.mast, self.track, self.motion, self.target = mast, track, motion, target
        self.plan = evaluation_plan(rate, sensor, servo, controller_rate, oversampling)
        self.m = self.plan.oversampling
        self.output_rate = rate
        self.rate = rate * self.m                       # the evaluation rate
        self.dt = 1.0 / self.rate
        self.controller_rate = self.plan.controller_rate
        self.controller = None                          # the last three controller samples
        self.lever_arm, self.translation, self.model = lever_arm, translation, model
        self.sensor, self.servo, self.inhibit = sensor, servo, inhibit
        self.mpm_duration = check_scalar("mpm_duration", mpm_duration, positive=True)
        self.ideal = sensor is None and servo is None
        self.reference = None if translation else reference_state(track)
        self.sensor_state = sensor.start() if sensor is not None else None
        self.discretised = (servo_stage._Discretised(servo, self.dt)
                            if servo is not None else None)
        self.hermite_every = 1 if self.ideal else _hermite_every(motion, self.m, self.dt)
        self.history: np.ndarray | None = None          # the last two commanded samples
        self.servo_state = None
        self.inhibit_state = metrics.start_inhibit()

    def _in_record(self, times):
        """Times clipped to a recorded motion's start (``motion.t[0]``): before it the
        record is held at its first sample (the pre-roll and the sensor's delay reach
        back before t = 0). Other motions are functions of any time."""
        start = getattr(self.motion, "t", None)
        if isinstance(start, np.ndarray) and start.ndim == 1 and start.size:
            return np.maximum(times, start[0])
        return times

    # ------------------------------------------------------------------ one block
    def block(self, t: np.ndarray, k0: int) -> SimulationResult:
        te = _evaluation_times(t, self.m, self.rate)
        if not self.ideal:
            return self._chain_block(te, k0 * self.m, t)
        res = self._ideal_block(te)
        return res if self.m == 1 else _decimate(res, self.m, t)

    def _finish(self, t, ship, target_t, solution, commanded, achieved, rate_, accel,
                crate, cacc, pointing_error, twist, sensed=None, servo_out=None, out_t=None,
                at_outputs=None):
        """The summary of the evaluation samples ``t``; with ``out_t`` (the output times)
        the series are every m-th of them and ``solution`` and ``sensed`` are given at
        the output samples already, else the series are the evaluation samples.
        ``at_outputs``: series given at the output samples already (``gimbal_rate``,
        ``gimbal_acceleration``, ``commanded_rate``, ``commanded_acceleration``), whose
        arguments above then hold only values whose peaks are theirs over ``t`` (a
        controller's, one per period)."""
        was_transmitting = bool(self.inhibit_state[0] > 0.5)
        transmitting = metrics.inhibit(self.inhibit, t, pointing_error, self.inhibit_state)
        summary = metrics.summarise(pointing_error, twist, transmitting, rate_, accel, crate,
                                    cacc, servo_out, was_transmitting, record=t.size / self.rate,
                                    mpm_duration=self.mpm_duration)
        m = 1 if out_t is None else self.m
        no_flags = np.zeros((-(-commanded.shape[0] // m), 3), dtype=bool)
        flags = {name: no_flags if servo_out is None else _every(getattr(servo_out, name), m)
                 for name in ("rate_limited", "acceleration_limited", "travel_limited")}
        series = {"gimbal_rate": _every(rate_, m), "gimbal_acceleration": _every(accel, m),
                  "commanded_rate": _every(crate, m), "commanded_acceleration": _every(cacc, m)}
        series.update(at_outputs or {})
        return SimulationResult(
            t=t if out_t is None else out_t, roll=_every(ship.roll, m),
            pitch=_every(ship.pitch, m), yaw=_every(ship.yaw, m),
            heading=_every(np.asarray(ship.heading), m), position=_every(ship.position, m),
            target=_every(target_t, m), solution=solution, summary=summary,
            commanded=_every(commanded, m), achieved=_every(achieved, m), **series,
            pointing_error=_every(pointing_error, m), twist_error=_every(twist, m),
            transmitting=_every(transmitting, m), sensed=sensed, **flags,
            warnings=self.plan.warnings)

    def _ideal_block(self, t):
        """The ideal platform (stateless: any slice of times)."""
        mast, track, motion, target = self.mast, self.track, self.motion, self.target
        ship, target_t, sol = solve_at(mast, track, motion, target, t,      # motion, command
                                       self.lever_arm, self.translation, self.model)
        around = _stencil_motions(motion, t)
        angles = np.stack([sol.alpha, sol.gamma, sol.beta], axis=-1)
        prev, nxt = (_stencil_angles(mast, track, m, target, ts, self.lever_arm,
                                     self.reference, self.model) for ts, m in around)
        up, down = wrap_angle(nxt - angles), wrap_angle(angles - prev)
        rate_ = (up + down) / (2.0 * RATE_STEP_S)
        accel = (up - down) / RATE_STEP_S ** 2
        twist = realise(mast, ship, target_t, angles).twist_error            # realisation
        return self._finish(t, ship, target_t, sol, angles, angles, rate_, accel, rate_, accel,
                            sol.pointing_error, twist)

    def _chain_block(self, t, k0, out_t):
        """Sensor and/or servo: the stages in turn, with their state carried; ``t`` the
        evaluation times (from evaluation index ``k0``), ``out_t`` the output times."""
        first = self.history is None
        pre = PRE_ROLL_SAMPLES if first else 0
        k = np.arange(k0 - pre, k0 + t.size)
        times = np.concatenate([k[:pre] / self.rate, t]) if pre else t
        motion = (self.motion if self.hermite_every == 1 else
                  _hermite_motion(self.motion, self.hermite_every, self.dt, times, k))
        ship_all, target_all = scene(self.track, motion, self.target,              # motion
                                     self._in_record(times) if pre else times)
        out = slice(pre, None, self.m)                  # the output samples among ``times``
        if self.controller_rate is None:
            sensed_ship, cmd = self._sense_and_command(times, k, ship_all, target_all)
            commanded_all = command_stage.stack(cmd)
            per_period = None
            held = {"azimuth": cmd.azimuth[out], "elevation": cmd.elevation[out],
                    "platform_centre": cmd.platform_centre[out],
                    "zenith": cmd.flags.zenith[out], "gimbal_lock": cmd.flags.gimbal_lock[out],
                    "sensed": None if self.sensor is None else np.stack(
                        [np.asarray(getattr(sensed_ship, n))[out]
                         for n in ("roll", "pitch", "yaw", "heading")]).T}
        else:                                                   # a controller of its own rate
            commanded_all, per_period, outputs, held = self._controller(k, out)
        if first:
            self.history = commanded_all[:pre]
            if self.servo is not None:
                self.servo_state = servo_stage.start(self.servo, commanded_all[0],
                                                     commanded_all[1], self.dt)
        sl = slice(pre, None)
        commanded = commanded_all[sl]
        ship = _ship_slice(ship_all, sl) if pre else ship_all
        target_t = target_all[sl]
        if per_period is None:
            crate, cacc = command_stage.commanded_rates(self.history, commanded, self.dt)
            outputs = None
        else:           # per controller period (their peaks are those of every sample)
            crate, cacc = per_period
        self.history = np.concatenate([self.history, commanded[-2:]])[-2:]
        servo_out = None
        if self.servo is not None:                                                  # servo
            servo_out = servo_stage.run(self.servo, commanded, self.dt, self.servo_state,
                                        self.discretised)
            achieved, rate_, accel = servo_out.angles, servo_out.rate, servo_out.acceleration
        else:
            achieved, rate_, accel = commanded, crate, cacc
        m = self.m                                       # the vectors at the output samples only
        real = realise(self.mast, ship, target_t, achieved, output_every=m)           # realisation
        solution = Solution(
            azimuth=held["azimuth"], elevation=held["elevation"], alpha=_every(commanded[:, 0], m),
            gamma=_every(commanded[:, 1], m), beta=_every(commanded[:, 2], m),
            platform_centre=held["platform_centre"],
            true_platform_centre=real.true_platform_centre,
            range=real.range, pointing_error=_every(real.pointing_error, m),
            boresight=real.boresight, line_of_sight=real.line_of_sight,
            flags=SolutionFlags(held["zenith"], held["gimbal_lock"]))
        at_outputs = None if outputs is None else {"commanded_rate": outputs[0],
                                                   "commanded_acceleration": outputs[1]}
        if at_outputs is not None and self.servo is None:           # the gimbal's are the setpoint's
            at_outputs.update(gimbal_rate=outputs[0], gimbal_acceleration=outputs[1])
        return self._finish(t, ship, target_t, solution, commanded, achieved, rate_, accel,      # metrics
                            crate, cacc, real.pointing_error, real.twist_error, held["sensed"],
                            servo_out, out_t=out_t, at_outputs=at_outputs)

    def _sense_and_command(self, times, k, ship, target):
        """The sensing and command stages at ``times`` (indices ``k`` for the noise)."""
        if self.sensor is not None:                                                 # sensing
            sensed_ship = sense(self.sensor, lambda tm: attitude_at(self.track, self.motion,
                                                                    self._in_record(tm)),
                                times, k, ship, self.sensor_state)
        else:
            sensed_ship = ship
        cmd = command_stage.command(self.mast, sensed_ship, target,                 # command
                                    lever_arm=self.lever_arm, model=self.model,
                                    reference=self.reference)
        return sensed_ship, cmd

    def _controller(self, e: np.ndarray, out: slice):
        """The controller at its own rate, seen at the evaluation samples ``e``.

        The command is computed at the controller instants j / controller_rate (every
        ``n`` evaluation samples); at evaluation sample e = j n + i (0 <= i < n) the servo's
        setpoint is c[j−1] + (i / n) wrap(c[j] − c[j−1]) (the causal first-order hold, one
        controller period behind), its rate wrap(c[j] − c[j−1]) f_c and acceleration
        (wrap(c[j] − c[j−1]) − wrap(c[j−1] − c[j−2])) f_c²; the command's other fields and
        the sensed state are controller sample j's, returned at the samples ``out`` of
        ``e`` only (the output samples). The last three controller samples are carried to
        the next block.

        Returns ``(setpoint, (rate, acceleration), (rate_out, acceleration_out), held)``:
        the setpoint (N, 3) at every sample of ``e``; its rate and acceleration once per
        controller period that the samples from ``out.start`` on fall in (constant over a
        period: their peaks are those of every sample), and at the output samples; the
        held fields at the output samples.
        """
        n = self.plan.controller_every
        j_first, j_last = int(e[0]) // n - 2, int(e[-1]) // n
        done = self.controller
        start = j_first if done is None else done["j"][-1] + 1
        fresh = np.arange(start, j_last + 1)
        if fresh.size:
            tc = fresh / self.controller_rate
            ship_c, target_c = scene(self.track, self.motion, self.target, self._in_record(tc))
            sensed_c, cmd_c = self._sense_and_command(tc, fresh, ship_c, target_c)
            new = {"j": fresh, "c": command_stage.stack(cmd_c),
                   "azimuth": cmd_c.azimuth, "elevation": cmd_c.elevation,
                   "platform_centre": cmd_c.platform_centre, "zenith": cmd_c.flags.zenith,
                   "gimbal_lock": cmd_c.flags.gimbal_lock,
                   "sensed": np.stack([np.broadcast_to(np.asarray(getattr(sensed_c, a), dtype=float),
                                                       fresh.shape)
                                       for a in ("roll", "pitch", "yaw", "heading")], axis=-1)}
            done = new if done is None else {key: np.concatenate([done[key], new[key]])
                                             for key in new}
        from .platform._kernels import first_order_hold

        steps, crate, cacc = _hold_steps(done["c"], self.controller_rate)
        setpoint = np.empty((3, e.size)).T                       # an (N, 3) view
        first_order_hold(np.ascontiguousarray(done["c"]), steps, int(done["j"][0]), int(e[0]),
                         n, setpoint)
        self.controller = {key: v[-3:] for key, v in done.items()}
        j0 = done["j"][0]
        row = np.floor_divide(e[out], n) - j0                    # row of c[j] in the table
        held = {key: done[key][row] for key in ("azimuth", "elevation", "platform_centre",
                                                "zenith", "gimbal_lock")}
        held["sensed"] = done["sensed"][row] if self.sensor is not None else None
        # The rows the samples from ``out.start`` on fall in (each at least once: consecutive
        # samples, n to a row), for the summary's peaks, and their values at the outputs.
        rows = slice(int(e[out.start]) // n - j0, int(e[-1]) // n - j0 + 1)
        return setpoint, (crate[rows], cacc[rows]), (crate[row], cacc[row]), held


def _hold_steps(c: np.ndarray, fc: float):
    """The controller's first-order hold per row of its table ``c`` (R, 3) of samples
    [rad] at ``fc`` [Hz]: ``(steps, rate, acceleration)``, each (R, 3), steps[r] =
    wrap(c[r] − c[r−1]), rate = steps f_c and acceleration (steps[r] − steps[r−1]) f_c²,
    which hold over the whole period the row starts (NaN where a row has no predecessor)."""
    steps = np.full(c.shape, np.nan)
    steps[1:] = wrap_angle(np.diff(c, axis=0))
    return steps, steps * fc, np.diff(steps, axis=0, prepend=np.nan) * fc ** 2


def simulate(mast: Mast, track: ShipTrack, motion: HarmonicMotion, target: Target,
             duration: float, rate: float, lever_arm: bool = True, translation: bool = True,
             model: str = "exact", max_samples: int = MAX_SIMULATION_SAMPLES,
             sensor: Sensor | None = None, servo: Servo | None = None,
             inhibit: Inhibit | None = None, controller_rate: float | None = None,
             oversampling: int | None = None, mpm_duration: float = metrics.MPM_DURATION_S,
             seeds=None) -> SimulationResult:
    """Simulate the platform over ``duration`` [s] at ``rate`` [Hz].

    Parameters
    ----------
    mast, track, motion, target
        The platform geometry, the ship's track, its wave motion (any object with
        ``attitude(t)`` and ``translation(t)``), the target.
    duration : float
        [s], > 0.
    rate : float
        Samples per second [Hz], > 0; N = round(duration * rate) samples.
    lever_arm : bool
        Compensate the mast's displacement by the ship's rotation (paper section 5).
    translation : bool
        Compensate the ship's translation (paper section 6). Off: every command is computed
        for the track's start (position and heading at t = 0, no wave motion).
    model : {"exact", "paper"}
    max_samples : int
        Upper limit on N; :class:`InputError` above it.
    sensor : Sensor, optional
        The attitude sensor's errors; None: the true state (a perfect sensor).
    servo : Servo, optional
        The gimbal's servo loops; None: the gimbal follows the command exactly.
    inhibit : Inhibit, optional
        Transmit inhibit on the pointing error; None: always transmitting.
    controller_rate : float, optional
        The controller's loop rate [Hz] (:func:`evaluation_plan`); None: the sensor's update
        rate with a servo and a held sensor, else the command at every evaluation sample.
    oversampling : int, optional
        Evaluation samples per output sample; None: automatic (:func:`evaluation_plan`).
        N × oversampling counts against ``max_samples``.
    mpm_duration : float
        [s], > 0: the duration of the summary's most probable maximum of the pointing
        error (default 3 h).
    seeds : int or sequence of int, optional
        An ensemble (:mod:`tacan_core.ensemble`): a count n (seeds 0 .. n − 1) or a list
        of seeds; each reseeds the irregular sea and the sensor's noise. Every figure of
        the summary is then the mean over the seeds and ``summary.ensemble`` holds each
        seed's value and the 90 % Student-t interval of the mean; the time series are
        the first seed's. N × oversampling × seeds must not exceed ``max_samples``
        (:class:`InputError` naming ``seeds``). None: one run, as given.

    Returns
    -------
    SimulationResult
        The output samples; ``summary`` is of the evaluation samples.
    """
    if seeds is not None:
        return _simulate_seeds(mast, track, motion, target, duration, rate, lever_arm,
                               translation, model, max_samples, sensor, servo, inhibit,
                               controller_rate, oversampling, mpm_duration, seeds)
    chain, t = _prepare(mast, track, motion, target, duration, rate, lever_arm, translation,
                        model, max_samples, sensor, servo, inhibit, controller_rate, oversampling,
                        mpm_duration)
    return chain.block(t, 0)


def _prepare(mast, track, motion, target, duration, rate, lever_arm, translation, model,
             max_samples, sensor, servo, inhibit, controller_rate, oversampling,
             mpm_duration=metrics.MPM_DURATION_S):
    """The chain of a run and its output times (N × oversampling checked against the limit)."""
    t = sample_times(duration, rate, max_samples)
    chain = _Chain(mast, track, motion, target, float(rate), lever_arm, translation, model,
                   sensor, servo, inhibit, controller_rate, oversampling, mpm_duration)
    if t.size * chain.m > max_samples:
        raise InputError("samples", f"duration * rate * oversampling = {t.size} * {chain.m} = "
                                    f"{t.size * chain.m} exceeds the limit of {max_samples}")
    return chain, t


def _simulate_seeds(mast, track, motion, target, duration, rate, lever_arm, translation, model,
                    max_samples, sensor, servo, inhibit, controller_rate, oversampling,
                    mpm_duration, seeds):
    """:func:`simulate` over the seeds of ``seeds``: the first seed's result with the
    ensemble's summary."""
    import dataclasses

    from . import ensemble

    seeds = ensemble.seed_list(seeds)
    m = evaluation_plan(rate, sensor, servo, controller_rate, oversampling).oversampling
    ensemble.check_cost(sample_times(duration, rate, max_samples).size * m, seeds, max_samples)
    inputs = dict(mast=mast, track=track, motion=motion, target=target, duration=duration,
                  rate=rate, lever_arm=lever_arm, translation=translation, model=model,
                  max_samples=max_samples, sensor=sensor, servo=servo, inhibit=inhibit,
                  controller_rate=controller_rate, oversampling=oversampling,
                  mpm_duration=mpm_duration)
    first, summaries = None, []
    for each in ensemble.each_seed(inputs, seeds):
        res = simulate(**each)
        first = res if first is None else first
        summaries.append(dataclasses.asdict(res.summary))
    combined = ensemble.combine(summaries, seeds, ("mpm_pointing_error_ci90=mpm_pointing_error",))
    combined["mpm_pointing_error_ci90"] = (None if combined["mpm_pointing_error_ci90"] is None
                                           else tuple(combined["mpm_pointing_error_ci90"]))
    combined["exceedance"] = tuple(combined["exceedance"])
    return dataclasses.replace(first, summary=Summary(**combined))


def simulate_blocks(mast: Mast, track: ShipTrack, motion: HarmonicMotion, target: Target,
                    duration: float, rate: float, lever_arm: bool = True,
                    translation: bool = True, model: str = "exact",
                    max_samples: int = MAX_SIMULATION_SAMPLES,
                    block_samples: int = BLOCK_SAMPLES, sensor: Sensor | None = None,
                    servo: Servo | None = None, inhibit: Inhibit | None = None,
                    controller_rate: float | None = None, oversampling: int | None = None,
                    mpm_duration: float = metrics.MPM_DURATION_S) -> Iterator[SimulationResult]:
    """:func:`simulate`, computed and yielded in consecutive blocks of at most
    ``block_samples`` samples, so that a long run never holds all its samples.

    The sensor's random stream and hold, the servo's state and the inhibit's state are
    carried from block to block, so concatenating the blocks' series gives
    :func:`simulate`'s series bit for bit; each block's ``summary`` covers that block
    only. Inputs are validated before the first block.
    """
    chain, t = _prepare(mast, track, motion, target, duration, rate, lever_arm, translation,
                        model, max_samples, sensor, servo, inhibit, controller_rate, oversampling,
                        mpm_duration)
    block_samples = int(check_scalar("block_samples", block_samples, positive=True))
    return _blocks(chain, t, block_samples)


def _blocks(chain, t, block_samples):
    for start in range(0, t.size, block_samples):
        yield chain.block(t[start:start + block_samples], start)


def solve_at(mast: Mast, track: ShipTrack, motion: HarmonicMotion, target: Target, t,
             lever_arm: bool = True, translation: bool = True, model: str = "exact"):
    """The ideal platform at time(s) ``t`` [s]: the motion stage, then :func:`solve`.

    The one place where a scenario is solved at given times (``simulate``, the viewer and
    ``Scenario.solve_at`` call it). Arguments as in :func:`simulate`.

    Returns
    -------
    ship : ShipState
        The true ship state, of ``t``'s shape.
    target : ndarray, shape ``t.shape + (3,)``
        A [m, NED].
    solution : Solution
        Of ``t``'s shape.
    """
    ship, target_t = scene(track, motion, target, t)
    reference = None if translation else reference_state(track)
    return ship, target_t, solve(mast, ship, target_t, lever_arm=lever_arm, model=model,
                                 reference=reference)
