"""The viewer's state (what the controls edit) and one frame's evaluation.

Evaluation calls tacan_core only: ``scene`` for the ship and the target,
``reference_state`` when translation compensation is off, and ``solve`` for the
command and gimbal angles. Nothing here computes kinematics.
"""

from __future__ import annotations

import dataclasses
import threading
from dataclasses import dataclass

import numpy as np
import tacan_core as core
from tacan_core.geometry import check_scalar

from .geo import rest_height
from .transforms import ScenePoses, scene_poses

DEFAULT_SCENARIO = "paper-case-1"


#: The viewer's state is a tacan_core scenario that the controls edit with
#: ``dataclasses.replace`` (its ``rate`` is unused: the viewer samples at its frame rate).
Config = core.Scenario


@dataclass(frozen=True)
class Snapshot:
    config: Config
    t: float
    playing: bool
    speed: float
    version: int   # increments on every change of config or time made by a control


@dataclass(frozen=True)
class Frame:
    """One evaluated instant."""

    t: float
    ship: object        # tacan_core.ShipState (scalar)
    target: np.ndarray  # NED
    solution: object    # tacan_core.Solution (scalar)
    poses: ScenePoses
    heave: float        # h's vertical offset from the track's rest height [m, z down]


def _solve_at(config: Config, t):
    """The ship state, target and solution at time(s) ``t`` (scalar or array)."""
    ship, target = core.scene(config.track, config.motion, config.target, t)
    reference = None if config.translation else core.reference_state(config.track)
    sol = core.solve(config.mast, ship, target, lever_arm=config.lever_arm, model=config.model,
                     reference=reference)
    return ship, target, sol


def evaluate(config: Config, t: float) -> Frame:
    ship, target, sol = _solve_at(config, float(t))
    target = np.asarray(target, dtype=float).reshape(3)
    poses = scene_poses(config.mast, ship, sol, target)
    heave = float(np.asarray(ship.position, dtype=float).reshape(3)[2]) - rest_height(config.track)
    return Frame(float(t), ship, target, sol, poses, heave)


def evaluate_window(config: Config, t_end: float, span: float, samples: int):
    """The gimbal angles and pointing error over ``[t_end - span, t_end]`` (vectorised)."""
    t = np.linspace(max(0.0, t_end - span), max(t_end, 1e-6), samples)
    return t, _solve_at(config, t)[2]


class ViewerState:
    """Thread-safe holder of the shared state (one per viewer, shared by all tabs)."""

    def __init__(self, scenario: str = DEFAULT_SCENARIO, playing: bool = True, speed: float = 1.0) -> None:
        self._lock = threading.Lock()
        self._config = core.get_scenario(scenario)
        self._t = 0.0
        self._playing = playing
        self._speed = speed
        self._version = 0

    def snapshot(self) -> Snapshot:
        with self._lock:
            return Snapshot(self._config, self._t, self._playing, self._speed, self._version)

    @property
    def config(self) -> Config:
        with self._lock:
            return self._config

    def update(self, **changes) -> Config:
        """Replace fields of the config (``mast=..., lever_arm=...``)."""
        with self._lock:
            self._config = dataclasses.replace(self._config, **changes)
            self._version += 1
            return self._config

    def load_scenario(self, name: str) -> Config:
        config = core.get_scenario(name)
        with self._lock:
            self._config = config
            self._t = 0.0
            self._version += 1
            return config

    def set_time(self, t: float) -> None:
        """Jump to ``t`` [s], clipped to [0, duration]; a non-finite ``t`` raises InputError."""
        t = check_scalar("time", t)
        with self._lock:
            self._t = float(np.clip(t, 0.0, self._config.duration))
            self._version += 1

    def set_playing(self, playing: bool) -> None:
        with self._lock:
            self._playing = bool(playing)
            self._version += 1

    def set_speed(self, speed: float) -> None:
        """Playback speed (scenario seconds per second), finite and >= 0, else InputError."""
        speed = check_scalar("speed", speed, minimum=0.0)
        with self._lock:
            self._speed = speed

    def advance(self, dt: float) -> float:
        """Move time on by ``dt * speed`` when playing (wrapping at the duration)."""
        with self._lock:
            if self._playing:
                d = self._config.duration
                self._t = (self._t + dt * self._speed) % d if d > 0 else 0.0
            return self._t
