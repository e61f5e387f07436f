"""The viewer's state (what the controls edit), its computed series, and one frame.

With a sensor or a servo the platform's state is not a function of t (the servo has
memory), so the viewer does not evaluate a frame from t: when the configuration changes
(a control, a scenario load, the start) it computes the scenario's whole series once
with ``tacan_core.simulate`` (:func:`compute_series`, at :func:`display_rate`), in a
background thread (:class:`SeriesStore`); every frame, and the time slider, then
*index* that series (``SimulationResult.sample_index``, :meth:`Series.frame`). A
:class:`Series` is immutable and is swapped in whole, so a frame never sees half of one.

Everything comes from tacan_core: ``simulate`` (motion, sensing, command, servo,
realisation and metrics stages) for the series; ``scene``, ``reference_state`` and
``solve`` for :func:`evaluate` of a bare configuration (the ideal platform at any t).
Nothing here computes kinematics.

What it cannot do: show an instant between two samples of the series (a frame shows the
nearest sample: steps of 1/``DISPLAY_RATE_HZ`` s of scenario time, visible only in slow
motion); show a configuration before its series is computed (until then the frames show
the previous one, see :class:`SeriesStore`); a configuration the core refuses anywhere in
its run shows as a model error for the whole run, not only at the instants concerned.
"""

from __future__ import annotations

import dataclasses
import threading
import time
from dataclasses import dataclass

import numpy as np
import tacan_core as core
from tacan_core.kinematics.geometry import check_scalar
from tacan_core.sea.waves import single_threaded_blas

from .geo import rest_height
from .transforms import ScenePoses, scene_poses

#: The viewer opens on a realistic scene (``ViewerState(None)``, ``tacan view``): the frigate
#: in the irregular NATO sea state 5 with a TACAN-class platform (sensor, servo, inhibit)
#: applied. (The paper's case 1 rolls the ship ±57°, which puts the platform under water;
#: the paper's cases stay in the scenario dropdown, and open as the ideal platform.)
DEFAULT_SCENARIO = "frigate-ss5"
DEFAULT_PLATFORM = "heavy-tacan"

#: The series' sample rate [Hz]: above the 30 frames/s the viewer draws, so that playing
#: at 1x never repeats a sample. A series holds at most MAX_SERIES_SAMPLES samples (300 s
#: at 50 Hz, about 0.1-0.2 s to compute with a servo on the 2-core machine); a longer
#: scenario is sampled more coarsely (display_rate).
DISPLAY_RATE_HZ = 50.0
MAX_SERIES_SAMPLES = 15_000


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
    """One evaluated instant (one sample of a :class:`Series`, or :func:`evaluate`).

    ``solution`` is the series' sample: its ``alpha``, ``gamma``, ``beta``, ``azimuth``,
    ``elevation`` are the *command*; its ``boresight``, ``line_of_sight``,
    ``true_platform_centre``, ``range`` and ``pointing_error`` the realisation of the
    *achieved* angles on the true ship. ``poses`` turn the gimbal by the achieved angles.
    """

    t: float
    ship: object        # tacan_core.ShipState (scalar)
    target: np.ndarray  # NED
    solution: object    # tacan_core.Solution (scalar)
    poses: ScenePoses
    heave: float        # h's vertical offset from the track's rest height [m, z down]
    commanded: np.ndarray | None = None   # (3,) α, γ, β the command asks for [rad]
    achieved: np.ndarray | None = None    # (3,) α, γ, β the servo reached (the gimbal drawn) [rad]
    pointing_error: float = 0.0           # achieved boresight vs true line of sight [rad]
    transmitting: bool = True             # False while the transmit inhibit holds
    twist_error: float | None = None      # [rad]; None from evaluate() (not computed there)
    index: int | None = None              # the sample of the series; None from evaluate()
    below_surface: bool = False           # the target is under the sea (tacan_core Sight.below_surface)


def _solve_at(config: Config, t):
    """The ship state, target and solution at time(s) ``t`` (scalar or array)."""
    ship, target = core.scene(config.track, config.motion, config.target, t)
    reference = None if config.translation else core.reference_state(config.track)
    sol = core.solve(config.mast, ship, target, lever_arm=config.lever_arm, model=config.model,
                     reference=reference)
    return ship, target, sol


def _heave(config: Config, ship) -> float:
    return float(np.asarray(ship.position, dtype=float).reshape(3)[2]) - rest_height(config.track)


def evaluate(source, t: float) -> Frame:
    """The frame at time ``t`` [s].

    ``source`` is a :class:`Series` (the frame of its sample nearest to ``t``: what the
    viewer draws) or a configuration: the ideal platform (no sensor, servo, inhibit) is
    then solved at ``t`` itself, the kinematic model alone (per-frame evaluation); a
    configuration with a sensor, servo or inhibit has no state at a bare ``t``, so its
    series is computed (:func:`compute_series`) and indexed.
    """
    if isinstance(source, Series):
        return source.frame(t)
    config = source
    if not is_ideal(config):
        return compute_series(config).frame(t)
    ship, target, sol = _solve_at(config, float(t))
    target = np.asarray(target, dtype=float).reshape(3)
    poses = scene_poses(config.mast, ship, sol, target)
    angles = np.array([float(sol.alpha), float(sol.gamma), float(sol.beta)])
    below = below_surface(config, float(t), sol.true_platform_centre)
    return Frame(float(t), ship, target, sol, poses, _heave(config, ship), commanded=angles, achieved=angles,
                 pointing_error=float(sol.pointing_error), below_surface=bool(below))


def below_surface(config: Config, t, antenna) -> np.ndarray:
    """``tacan_core.sight(...).below_surface``: the target under the sea at time(s) ``t``
    (antenna: the true platform centre f, shape ``t.shape + (3,)``)."""
    return np.asarray(core.sight(config.track, config.target, t, antenna).below_surface)


def is_ideal(config: Config) -> bool:
    """No sensor, servo or inhibit: the kinematic model alone."""
    return config.sensor is None and config.servo is None and config.inhibit is None


def with_platform(config: Config, platform) -> Config:
    """``config`` with the sensor, servo and inhibit of a ``tacan_core.Platform`` (or its name)."""
    p = core.get_platform(platform) if isinstance(platform, str) else platform
    return dataclasses.replace(config, sensor=p.sensor, servo=p.servo, inhibit=p.inhibit)


def opening_config(scenario: str | None = None, platform: str | None = None) -> Config:
    """The configuration a viewer opens on: ``scenario`` as the preset defines it (the
    presets have the ideal platform), with ``platform`` applied when given; without a
    scenario, DEFAULT_SCENARIO with ``platform`` or DEFAULT_PLATFORM."""
    if scenario is None:
        scenario, platform = DEFAULT_SCENARIO, platform or DEFAULT_PLATFORM
    config = core.get_scenario(scenario)
    return config if platform is None else with_platform(config, platform)


# --- the computed series -----------------------------------------------------------

def display_rate(duration: float) -> float:
    """The series' rate [Hz] for a run of ``duration`` [s]: DISPLAY_RATE_HZ, lowered so that
    the series holds at most MAX_SERIES_SAMPLES samples."""
    duration = check_scalar("duration", duration, positive=True)
    return min(DISPLAY_RATE_HZ, MAX_SERIES_SAMPLES / duration)


def _solution_sample(sol, i: int):
    """Sample ``i`` of an (N,)-shaped tacan_core Solution, as a scalar Solution."""
    fields = {f.name: np.asarray(getattr(sol, f.name))[i] for f in dataclasses.fields(sol) if f.name != "flags"}
    flags = type(sol.flags)(np.asarray(sol.flags.zenith)[i], np.asarray(sol.flags.gimbal_lock)[i])
    return type(sol)(**fields, flags=flags)


@dataclass(frozen=True, eq=False)
class Series:
    """A configuration's computed run (immutable; swapped in whole).

    Attributes
    ----------
    config : Config
        The configuration it was computed for (the very object: identity says whether a
        series is current).
    rate : float
        Samples per second [Hz] (:func:`display_rate`).
    result : tacan_core.SimulationResult
        ``simulate``'s series, N = round(duration * rate) samples.
    compute_s : float
        Wall-clock time its computation took [s].
    below_surface : (N,) bool or None
        The target under the sea, per sample (:func:`below_surface`); None: never.
    """

    config: Config
    rate: float
    result: core.SimulationResult
    compute_s: float = 0.0
    below_surface: np.ndarray | None = None

    def index(self, t) -> int:
        """The sample nearest to ``t`` [s] (clipped to the run)."""
        return int(self.result.sample_index(float(t)))

    def frame(self, t) -> Frame:
        """The frame of the sample nearest to ``t`` [s]: the gimbal posed from the achieved
        angles, the rays from the realisation (achieved boresight, true line of sight)."""
        res, cfg = self.result, self.config
        i = self.index(t)
        ship = core.ShipState(position=np.asarray(res.position[i], dtype=float), heading=res.heading[i],
                              roll=res.roll[i], pitch=res.pitch[i], yaw=res.yaw[i])
        sol = _solution_sample(res.solution, i)
        target = np.asarray(res.target[i], dtype=float).reshape(3)
        achieved = np.asarray(res.achieved[i], dtype=float)
        poses = scene_poses(cfg.mast, ship, sol, target, angles=achieved)
        return Frame(float(res.t[i]), ship, target, sol, poses, _heave(cfg, ship),
                     commanded=np.asarray(res.commanded[i], dtype=float), achieved=achieved,
                     pointing_error=float(res.pointing_error[i]), transmitting=bool(res.transmitting[i]),
                     twist_error=float(res.twist_error[i]), index=i,
                     below_surface=self.below_surface is not None and bool(self.below_surface[i]))

    def window(self, t_end: float, span: float) -> slice:
        """The samples of ``[t_end - span, t_end]`` (at least two where the run has them)."""
        n = self.result.t.size
        i1 = self.index(t_end)
        i0 = self.index(max(0.0, float(t_end) - span))
        if i1 <= i0 and n > 1:
            i1 = min(i0 + 1, n - 1)
            i0 = i1 - 1
        return slice(i0, i1 + 1)


def compute_series(config: Config) -> Series:
    """``tacan_core.simulate`` of ``config`` (its sensor, servo and inhibit) over its duration
    at :func:`display_rate`. Raises what the core raises (``InputError`` naming the field)."""
    rate = display_rate(config.duration)
    start = time.perf_counter()
    # One evaluation sample per displayed sample: the viewer's budget is its displayed
    # samples, so its statistics are those of the display rate (/simulate's converge).
    # The whole computation on one BLAS thread, as the animation loop's frames: the thread
    # count is the process's, so holding it here keeps the loop's frames from changing it
    # under this thread's products (tacan_core.sea.waves.single_threaded_blas).
    with single_threaded_blas():
        result = dataclasses.replace(config, rate=rate).run(max_samples=MAX_SERIES_SAMPLES + 1,
                                                            oversampling=1)
    below = below_surface(config, result.t, result.solution.true_platform_centre)
    return Series(config, rate, result, time.perf_counter() - start, below_surface=below)


class SeriesStore:
    """Computes series in one background thread, the latest configuration asked for first.

    :meth:`lookup` never blocks (the animation loop calls it every frame): it gives the
    series of ``config`` when it is ready, raises the error its computation raised, or
    returns None after asking the worker for it. :meth:`get` waits for it. A request for
    a newer configuration replaces an older one not yet started (dragging a slider
    computes the configurations it passes only as fast as the worker gets to them).
    Series are built whole before they are published, under the lock, so a reader gets
    either the previous series or the new one, never a part.
    """

    def __init__(self, compute=compute_series) -> None:
        self._compute = compute
        self._cond = threading.Condition()
        self._wanted: Config | None = None     # next to compute
        self._busy: Config | None = None       # being computed
        self._done: Series | None = None       # the latest computed
        self._failed: tuple[Config, BaseException] | None = None
        self._stopped = False
        self.computed = 0                      # series computed so far
        self._thread = threading.Thread(target=self._run, name="tacan-viewer-series", daemon=True)
        self._thread.start()

    def _ready(self, config: Config) -> Series | None:
        if self._done is not None and self._done.config is config:
            return self._done
        if self._failed is not None and self._failed[0] is config:
            raise self._failed[1]
        if self._wanted is not config and self._busy is not config:
            self._wanted = config
            self._cond.notify_all()
        return None

    def lookup(self, config: Config) -> Series | None:
        """The series of ``config`` if computed (else None, and it is asked for)."""
        with self._cond:
            return self._ready(config)

    def get(self, config: Config, timeout: float | None = None) -> Series:
        """The series of ``config``, waiting for it (TimeoutError after ``timeout`` s)."""
        deadline = None if timeout is None else time.monotonic() + timeout
        with self._cond:
            while True:
                series = self._ready(config)
                if series is not None:
                    return series
                if self._stopped:
                    raise RuntimeError("viewer series: the store is stopped")
                left = None if deadline is None else deadline - time.monotonic()
                if left is not None and left <= 0:
                    raise TimeoutError("viewer series: not computed in time")
                self._cond.wait(left)

    @property
    def pending(self) -> bool:
        """A computation is asked for or running."""
        with self._cond:
            return self._wanted is not None or self._busy is not None

    def stop(self) -> None:
        with self._cond:
            self._stopped = True
            self._cond.notify_all()

    def _run(self) -> None:
        while True:
            with self._cond:
                while self._wanted is None and not self._stopped:
                    self._cond.wait()
                if self._stopped:
                    return
                config, self._wanted, self._busy = self._wanted, None, self._wanted
            try:
                series, error = self._compute(config), None
            except Exception as exc:   # published to whoever asks for this config
                series, error = None, exc
            with self._cond:
                self._busy = None
                if series is not None:
                    self._done = series
                    self.computed += 1
                else:
                    self._failed = (config, error)
                self._cond.notify_all()


class ViewerState:
    """Thread-safe holder of the shared state (one per viewer, shared by all tabs).

    ``ViewerState()`` opens on DEFAULT_SCENARIO with DEFAULT_PLATFORM; a named
    ``scenario`` opens as its preset defines it, with ``platform`` applied when given.
    """

    def __init__(self, scenario: str | None = None, playing: bool = True, speed: float = 1.0,
                 platform: str | None = None) -> None:
        self._lock = threading.Lock()
        self._config = opening_config(scenario, platform)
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
        """Load a preset as it is defined, its own platform included (the ideal one for
        every preset today): a platform set before does not carry over silently (the
        platform folder says which applies; ``web.controls_platform``)."""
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
