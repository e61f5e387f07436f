"""The sensing stage: what the platform's attitude and heading reference reports.

A :class:`Sensor` turns the true attitude (φ, θ, ψ) and heading K into the values the
command is computed from: a pure delay (``latency``), an optional update rate with a
zero-order hold, white Gaussian noise per axis, a constant bias per axis and a constant
heading error. The delayed values are the motion *evaluated at the delayed time* (the
motion stage is a function of time), so the delay is exact, not interpolated from the
samples, and costs no buffer.

What it cannot do: the position h is taken as true (no GNSS error or delay: position
errors matter through the lever arm only, far below attitude errors for a distant
target); the target is known exactly; noise is white (no random walk, no coloured gyro
drift, no scale-factor or misalignment error); heading carries the same latency and
hold as the attitude but no noise of its own (put it in ``heading_error``); the motion
must be defined at t − latency, also before t = 0 (the sensor was running before the
run started).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import InputError
from .geometry import ShipState, check_scalar

__all__ = ["Sensor", "SensorState", "sense"]

#: Guard for floor((t - latency) * update_rate): a sample that falls on an update time up
#: to this fraction of an update period early still sees that update (rounding of k / rate).
_HOLD_GUARD = 1e-9


def _three(name: str, value: Any, *, minimum: float | None = None) -> tuple[float, float, float]:
    """One value for all three axes (roll, pitch, yaw) or one per axis."""
    if isinstance(value, (list, tuple, np.ndarray)):
        vals = list(value)
        if len(vals) != 3:
            raise InputError(name, f"expected one value or three (roll, pitch, yaw), got {len(vals)}")
        return tuple(check_scalar(f"{name}.{axis}", v, minimum=minimum)
                     for axis, v in zip(("roll", "pitch", "yaw"), vals))
    v = check_scalar(name, value, minimum=minimum)
    return (v, v, v)


@dataclass(frozen=True)
class Sensor:
    """The attitude and heading reference's errors.

    Parameters
    ----------
    latency : float
        Pure delay τ [s], >= 0: the value used at t is the one measured at t − τ.
    noise : float or (3,)
        Standard deviation of white Gaussian noise [rad] on roll, pitch, yaw (one value
        for all, or one per axis), >= 0; drawn once per update.
    bias : float or (3,)
        Constant offsets [rad] added to roll, pitch, yaw.
    heading_error : float
        Constant offset [rad] added to the heading K.
    update_rate : float or None
        Updates per second [Hz], > 0: the sensor measures at j / update_rate and holds
        each value until the next (zero-order hold). None: a new value every sample.
    seed : int or None
        Seed of the noise's random stream (numpy's default generator); None: fresh
        entropy (not reproducible).
    """

    latency: float = 0.0
    noise: Any = 0.0
    bias: Any = (0.0, 0.0, 0.0)
    heading_error: float = 0.0
    update_rate: float | None = None
    seed: int | None = 0
    _noise: tuple = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "latency", check_scalar("sensor.latency", self.latency,
                                                         minimum=0.0))
        object.__setattr__(self, "noise", _three("sensor.noise", self.noise, minimum=0.0))
        object.__setattr__(self, "bias", _three("sensor.bias", self.bias))
        object.__setattr__(self, "heading_error",
                           check_scalar("sensor.heading_error", self.heading_error))
        if self.update_rate is not None:
            object.__setattr__(self, "update_rate",
                               check_scalar("sensor.update_rate", self.update_rate,
                                            positive=True))
        if self.seed is not None and (isinstance(self.seed, bool) or
                                      not isinstance(self.seed, (int, np.integer))
                                      or self.seed < 0):
            raise InputError("sensor.seed", f"expected an integer >= 0 or None, got {self.seed!r}")
        object.__setattr__(self, "_noise", np.asarray(self.noise, dtype=float))

    def start(self) -> "SensorState":
        """The sensor's state before its first sample."""
        return SensorState(rng=np.random.default_rng(self.seed))


@dataclass
class SensorState:
    """What the sensor carries from one block of samples to the next: the noise's random
    stream, and the last update's index and noise (the zero-order hold)."""

    rng: np.random.Generator
    last_update: int | None = None
    last_noise: np.ndarray = field(default_factory=lambda: np.zeros(3))


def _update_indices(sensor: Sensor, t: np.ndarray, k: np.ndarray) -> np.ndarray:
    """Index j of the update seen at each sample (non-decreasing)."""
    if sensor.update_rate is None:
        return k
    return np.floor((t - sensor.latency) * sensor.update_rate + _HOLD_GUARD).astype(np.int64)


def _measurement_time(sensor: Sensor, j: np.ndarray, t: np.ndarray) -> np.ndarray:
    """When update(s) j were measured [s]: j / update_rate, or t - latency per sample."""
    return t - sensor.latency if sensor.update_rate is None else j / sensor.update_rate


def sense(sensor: Sensor, attitude_at, t: np.ndarray, k: np.ndarray, ship: ShipState,
          state: SensorState) -> ShipState:
    """The sensed ship state at the sample times ``t``.

    Parameters
    ----------
    sensor : Sensor
    attitude_at : callable
        ``attitude_at(times) -> (roll, pitch, yaw, heading)``: the true attitude and
        heading [rad] at any times [s] (the motion stage, ``motion.attitude_at``).
    t : (N,) [s]
        Sample times, increasing.
    k : (N,) int
        Their sample indices (the noise of a sample without update rate is drawn per
        index, so that blocks of any size draw the same stream).
    ship : ShipState
        The true ship at ``t`` (reused when there is neither latency nor hold).
    state : SensorState
        Carried across calls; updated in place.

    Returns
    -------
    ShipState
        The true position; the sensed heading, roll, pitch and yaw [rad].
    """
    j = _update_indices(sensor, t, k)
    # Samples that see a new update (the first of each run of equal j): the motion is
    # evaluated, and the noise drawn, once per update.
    new = np.empty(j.size, dtype=bool)
    new[0] = True
    np.not_equal(j[1:], j[:-1], out=new[1:])
    every = bool(new.all())
    slot = None if every else np.cumsum(new) - 1
    if sensor.update_rate is None and sensor.latency == 0.0:
        true = [np.asarray(getattr(ship, n), dtype=float) for n in ("roll", "pitch", "yaw", "heading")]
    else:
        times = _measurement_time(sensor, j, t)
        true = attitude_at(times if every else times[new])
        true = [np.broadcast_to(np.asarray(v, dtype=float), (int(new.sum()),)) for v in true]
        if slot is not None:
            true = [v[slot] for v in true]
    noise = _noise(sensor, j, new, slot, state)
    att = [v + b for v, b in zip(true[:3], sensor.bias)]
    if noise is not None:
        for i, a in enumerate(att):
            a += noise[:, i]                  # in place: (v + b) + n, as before
    return ShipState(position=ship.position, heading=true[3] + sensor.heading_error,
                     roll=att[0], pitch=att[1], yaw=att[2])


def _noise(sensor: Sensor, j: np.ndarray, new: np.ndarray, slot, state: SensorState):
    """(N, 3) noise of the updates ``j``, drawn in order from the stream, once per update
    (an update already drawn in the previous block keeps its noise)."""
    if not np.any(sensor._noise > 0.0):
        return None
    carried = j[0] == state.last_update
    fresh = new.copy()
    fresh[0] = not carried
    draws = state.rng.standard_normal((int(np.count_nonzero(fresh)), 3))
    for i in range(3):                        # × σ per axis, a column at a time, in place
        draws[:, i] *= sensor._noise[i]
    if slot is None and not carried:
        out = draws
    else:
        table = np.concatenate([state.last_noise[None, :], draws])
        out = table[np.cumsum(fresh)]
    state.last_update = int(j[-1])
    state.last_noise = out[-1].copy()
    return out
