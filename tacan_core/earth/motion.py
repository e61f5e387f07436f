"""Ship motion in waves, the ship's track, and the target's motion; the motion stage.

Units: radians, metres, seconds. Angles and translations of the wave motion are
relative to the heading frame (surge along the bow, sway to starboard, heave down);
the track moves the heading frame itself (position h and heading K change in time).

:func:`scene` is the one place where a track, a wave motion and a target are combined.
The type of the track chooses the world: a :class:`ShipTrack` (and a :class:`Target` in
NED metres) is the flat NED plane of the paper; a geodetic track
(:mod:`tacan_core.flightpaths`) puts the ship on the WGS-84 ellipsoid, and its ``earth``
field chooses between the tangent frame at the ship's *current* position (``"wgs84"``,
the frame its attitude is measured in) and the flat plane at the track's start
(``"flat"``, for comparison). The attitude always comes from the wave motion relative to
the local level; nothing here can model a heading that differs from the course (crab).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import geodesy
from ..errors import InputError
from .flightpaths import is_geodetic_target, is_geodetic_track
from ..kinematics.geometry import ShipState, as_float_array, as_vector_array, check_scalar

__all__ = ["Harmonic", "HarmonicMotion", "ShipTrack", "Target", "LEVEL_OFF_ACCELERATION", "ship_state", "reference_state",
           "scene", "placement", "sight", "attitude_at"]


@dataclass(frozen=True)
class Harmonic:
    """One degree of freedom: ``amplitude * sin(2π t / period + phase)``.

    Parameters
    ----------
    amplitude : float
        [rad] for roll, pitch, yaw; [m] for heave, sway, surge. Any sign.
    period : float
        [s], > 0.
    phase : float
        [rad], at t = 0.

    A Harmonic does not know which degree of freedom it drives: its errors name
    ``amplitude``, ``period`` or ``phase`` alone, and whoever builds it for a degree of
    freedom prefixes the path (``err.within("motion.roll")`` gives ``motion.roll.period``).
    """

    amplitude: float
    period: float
    phase: float = 0.0

    def __post_init__(self) -> None:
        object.__setattr__(self, "amplitude", check_scalar("amplitude", self.amplitude))
        object.__setattr__(self, "period", check_scalar("period", self.period, positive=True))
        object.__setattr__(self, "phase", check_scalar("phase", self.phase))

    def __call__(self, t):
        """The value at time(s) ``t`` [s]; same shape as ``t``."""
        with np.errstate(over="ignore", invalid="ignore"):
            x = np.multiply(2.0 * math.pi / self.period, np.asarray(t, float))
        if not np.isfinite(x).all():          # a period so short that 2π t / period overflows
            raise InputError("period", f"too short: 2π t / period overflows for {self.period:g} s "
                                       "at the times asked for")
        if np.ndim(x) == 0:
            return self.amplitude * np.sin(x + self.phase)
        x += self.phase                       # in place: one (N,) array, not three
        np.sin(x, out=x)
        x *= self.amplitude
        return x


_DOF = ("roll", "pitch", "yaw", "heave", "sway", "surge")


@dataclass(frozen=True)
class HarmonicMotion:
    """The ship's oscillation in waves, one :class:`Harmonic` (or ``None``) per degree of freedom.

    roll, pitch, yaw are φ, θ, ψ of ``T1 = Rx(φ) Ry(θ) Rz(ψ)`` [rad]; heave (down), sway
    (starboard), surge (forward) [m] displace h in the heading frame.
    """

    roll: Harmonic | None = None
    pitch: Harmonic | None = None
    yaw: Harmonic | None = None
    heave: Harmonic | None = None
    sway: Harmonic | None = None
    surge: Harmonic | None = None

    def __post_init__(self) -> None:
        for name in _DOF:
            value = getattr(self, name)
            if value is not None and not isinstance(value, Harmonic):
                raise InputError(f"motion.{name}", f"expected a Harmonic or None, "
                                                   f"got {type(value).__name__}")

    @classmethod
    def paper(cls) -> "HarmonicMotion":
        """The paper's section-4 motion: φ = sin(2πt/6.5), θ = 0.5 sin(2πt/3.5),
        ψ = 0.5 sin(2πt/10), read as radians as printed (a 57° roll)."""
        return cls(roll=Harmonic(1.0, 6.5), pitch=Harmonic(0.5, 3.5), yaw=Harmonic(0.5, 10.0))

    def value(self, name: str, t):
        """One degree of freedom at time(s) ``t``; zeros where it is ``None``."""
        h = getattr(self, name)
        if h is None:
            return np.zeros(np.shape(t))
        try:
            return h(t)
        except InputError as exc:
            raise exc.within(f"motion.{name}") from None

    def attitude(self, t):
        """``(roll, pitch, yaw)`` [rad] at time(s) ``t``, each of ``t``'s shape."""
        return tuple(self.value(n, t) for n in ("roll", "pitch", "yaw"))

    def translation(self, t):
        """``(surge, sway, heave)`` [m] in heading axes at time(s) ``t``."""
        return tuple(self.value(n, t) for n in ("surge", "sway", "heave"))

    def fastest_angular_frequency(self) -> float:
        """max 2π/period over the degrees of freedom in use [rad/s] (0 if none)."""
        return max((2 * math.pi / h.period for h in (getattr(self, n) for n in _DOF)
                    if h is not None and h.amplitude != 0.0), default=0.0)


@dataclass(frozen=True)
class ShipTrack:
    """The heading frame's motion: constant speed over ground along the heading and a
    constant rate of turn (a straight line or a circle).

    Parameters
    ----------
    position : (3,) array_like
        h at t = 0 [m, NED].
    heading : float
        K at t = 0 [rad].
    speed : float
        Speed over ground along the heading [m/s].
    turn_rate : float
        dK/dt [rad/s], positive to starboard.
    """

    position: Any = (0.0, 0.0, 0.0)
    heading: float = 0.0
    speed: float = 0.0
    turn_rate: float = 0.0

    def __post_init__(self) -> None:
        pos = as_vector_array("track.position", self.position)
        if pos.shape != (3,):
            raise InputError("track.position", f"expected [x, y, z], got shape {pos.shape}")
        object.__setattr__(self, "position", tuple(float(v) for v in pos))
        object.__setattr__(self, "heading", check_scalar("track.heading", self.heading))
        object.__setattr__(self, "speed", check_scalar("track.speed", self.speed))
        object.__setattr__(self, "turn_rate", check_scalar("track.turn_rate", self.turn_rate))

    def at(self, t):
        """``(position, heading)`` of the heading frame at time(s) ``t``:
        shapes ``t.shape + (3,)`` and ``t.shape``."""
        t = np.asarray(t, dtype=float)
        if self.turn_rate == 0.0:
            # a straight line: the same numbers as below (sinc(0) = 1 exactly), without
            # evaluating them per sample
            chord = self.speed * t
            c, s = np.cos(self.heading), np.sin(self.heading)
        else:
            half = 0.5 * self.turn_rate * t
            # Arc length v t along a circle, written so that turn_rate -> 0 is exact:
            # chord = v t sinc(r t / 2), at the mean heading K0 + r t / 2.
            chord = self.speed * t * np.sinc(half / math.pi)
            mean = self.heading + half
            c, s = np.cos(mean), np.sin(mean)
        pos = np.empty(t.shape + (3,))
        for i, (origin, direction) in enumerate(zip(self.position, (c, s))):
            np.multiply(chord, direction, out=pos[..., i])       # a column at a time
            pos[..., i] += origin
        pos[..., 2] = self.position[2]
        return pos, self.heading_at(t)

    def heading_at(self, t):
        """K at time(s) ``t`` [rad]: ``heading + turn_rate * t``."""
        return self.heading + self.turn_rate * np.asarray(t, dtype=float)


#: Vertical acceleration [m/s²] of a :class:`Target`'s level-off (0.05 g, a gentle
#: round-out); more where the level is nearer than w² / (2 · this) for a vertical speed w.
LEVEL_OFF_ACCELERATION = 0.5


@dataclass(frozen=True)
class Target:
    """A target fixed (``velocity`` 0) or moving at constant velocity, optionally levelling
    off at a height.

    Parameters
    ----------
    position : (3,) array_like
        A at t = 0 [m, NED].
    velocity : (3,) array_like
        [m/s, NED].
    level_height : float or None
        A height [m above the sea surface z = 0, i.e. -z] at which a climb or descent
        toward it levels off: the vertical speed w = |velocity[2]| holds until the height
        is w² / (2 a) away, then falls to 0 at a constant a = LEVEL_OFF_ACCELERATION
        (a round-out, continuous in velocity), and the target flies on level at
        ``level_height``; the horizontal velocity never changes. With a nearer level
        (or at t = 0 already inside the round-out) a = w² / (2 d), d the height to go.
        A target level at t = 0, or moving away from ``level_height``, never reaches
        it and keeps its velocity. None: the velocity holds for all t.

    A target is not stopped at the sea surface: one below it is flagged per sample
    (``Sight.below_surface``, :func:`sight`).
    """

    position: Any
    velocity: Any = (0.0, 0.0, 0.0)
    level_height: float | None = None

    def __post_init__(self) -> None:
        for name in ("position", "velocity"):
            v = as_vector_array(f"target.{name}", getattr(self, name))
            if v.shape != (3,):
                raise InputError(f"target.{name}", f"expected [x, y, z], got shape {v.shape}")
            object.__setattr__(self, name, tuple(float(c) for c in v))
        if self.level_height is not None:
            object.__setattr__(self, "level_height", check_scalar("target.level_height",
                                                                  self.level_height))

    def level_off(self) -> tuple[float, float, float] | None:
        """``(t1, t2, a)``: the round-out's start and end [s] and its deceleration [m/s²],
        or None when the target never reaches ``level_height``."""
        if self.level_height is None:
            return None
        w = self.velocity[2]                       # down +
        to_go = -self.level_height - self.position[2]   # [m] down + to the level
        if w == 0.0 or to_go == 0.0 or (to_go > 0.0) != (w > 0.0):
            return None
        w, d = abs(w), abs(to_go)
        a = max(LEVEL_OFF_ACCELERATION, w * w / (2.0 * d))
        t1 = (d - w * w / (2.0 * a)) / w
        return t1, t1 + w / a, a

    def at(self, t):
        """A at time(s) ``t`` [m, NED]; shape ``t.shape + (3,)``."""
        t = np.asarray(t, dtype=float)
        out = np.empty(t.shape + (3,))
        for i in range(3):                    # a column at a time: no (N, 3) temporary
            np.multiply(self.velocity[i], t, out=out[..., i])
            out[..., i] += self.position[i]
        level = self.level_off()
        if level is not None:                 # the round-out: z loses a (t - t1)² / 2 toward w
            t1, t2, a = level
            sense = math.copysign(1.0, self.velocity[2])
            tau = np.clip(t, t1, t2) - t1
            out[..., 2] -= sense * (0.5 * a * tau * tau + a * (t2 - t1) * (np.maximum(t, t2) - t2))
        return out


def _with_waves(pos, heading, motion, t, heading_trig=None) -> ShipState:
    """h = track point + Rz(K)ᵀ (surge, sway, heave); φ, θ, ψ from the motion.

    ``heading_trig``: (cos K, sin K) as floats where K is the same at every sample (a
    straight track), so that they are not evaluated per sample; None: from ``heading``."""
    surge, sway, heave = motion.translation(t)
    ck, sk = (np.cos(heading), np.sin(heading)) if heading_trig is None else heading_trig
    pos = np.array(pos, dtype=float)          # a column at a time, in place
    pos[..., 0] += ck * surge - sk * sway
    pos[..., 1] += sk * surge + ck * sway
    pos[..., 2] += heave
    roll, pitch, yaw = motion.attitude(t)
    return ShipState(position=pos, heading=heading, roll=roll, pitch=pitch, yaw=yaw)


def ship_state(track: ShipTrack, motion: HarmonicMotion, t) -> ShipState:
    """The true ship state at time(s) ``t`` [s]: the track plus the wave motion.

    h = track position + Rz(K)ᵀ (surge, sway, heave); K from the track; φ, θ, ψ from the
    motion. Shapes: ``t.shape + (3,)`` for the position, ``t.shape`` for the angles.
    For a geodetic track, h is in the scene's local frame (see :func:`scene`).
    """
    t = as_float_array("t", t)
    if is_geodetic_track(track):
        return scene_parts(track, motion, None, t)[0]
    pos, heading = track.at(t)
    straight = isinstance(track, ShipTrack) and track.turn_rate == 0.0 and np.ndim(heading) > 0
    trig = (math.cos(track.heading), math.sin(track.heading)) if straight else None
    return _with_waves(pos, heading, motion, t, trig)


def placement(track, target, t) -> geodesy.Placement:
    """Ship and target of a geodetic track in the scene's local frame at time(s) ``t``.

    A target with ``geodetic(t, track)`` is placed from its latitude, longitude and
    height; a :class:`Target` in NED metres is taken in the tangent frame at the track's
    start (``"wgs84"``) or on the flat plane itself (``"flat"``).
    """
    t = as_float_array("t", t)
    return _place(track, target, t, track.geodetic(t))


def _place(track, target, t, geo) -> geodesy.Placement:
    lat, lon, h, _ = geo
    kw = dict(earth=track.earth, refraction=track.refraction, origin=track.origin)
    if is_geodetic_target(target):
        return geodesy.place((lat, lon, h), target.geodetic(t, track), **kw)
    return geodesy.place((lat, lon, h), target_ned=target.at(t), **kw)


def scene_parts(track, motion, target, t):
    """``(ship, placement)`` of a geodetic track at times ``t`` (placement None without a
    target): the ship at the frame's origin plus its wave translation."""
    if target is None:
        lat, lon, h, course = track.geodetic(t)
        ship_ned = (np.zeros(np.shape(lat) + (3,)) if track.earth == "wgs84" else
                    geodesy.flat_ned(lat, lon, h, *track.origin))
        return _with_waves(ship_ned, course, motion, t), None
    geo = track.geodetic(t)
    course = geo[3]
    where = _place(track, target, t, geo)
    return _with_waves(where.ship, course, motion, t), where


def scene(track, motion, target, t):
    """The motion stage: the true ship state and the target at time(s) ``t`` [s].

    The one place where a track, a wave motion and a target are put together in a
    common frame; every consumer (``simulate``, the viewer) calls it.

    Parameters
    ----------
    track : ShipTrack, GeodeticTrack or WaypointTrack
        The heading frame's motion. A :class:`ShipTrack` is the flat NED model. A
        geodetic track (``tacan_core.flightpaths``) with ``earth="wgs84"`` gives the
        state in the tangent NED frame at the ship's current reference point: h is the
        wave translation alone (the frame moves with the ship), K the course there, the
        target exact through ECEF (turned up to its apparent elevation with
        ``refraction="4/3"``). With ``earth="flat"`` both are on the flat plane at the
        track's start.
    motion
        Any wave motion with ``attitude(t)`` and ``translation(t)`` (``HarmonicMotion``,
        the irregular and recorded motions).
    target
        A :class:`Target` (``at(t)`` in NED metres), or, with a geodetic track, a
        geodetic target (``geodetic(t, track)``: ``GeodeticTarget``, ``StraightLeg``,
        ``Orbit``, ``Approach``).
    t : float or array_like
        Times [s].

    Returns
    -------
    ship : ShipState
        Position of shape ``t.shape + (3,)``, angles of shape ``t.shape``.
    target : ndarray, shape ``t.shape + (3,)``
        A [m, NED] in the same frame as the ship's position.
    """
    if is_geodetic_track(track):
        t = as_float_array("t", t)
        ship, where = scene_parts(track, motion, target, t)
        return ship, where.target
    _refuse_mixed(target)
    return ship_state(track, motion, t), target.at(t)


def attitude_at(track, motion, t):
    """The motion stage's attitude and heading alone, ``(roll, pitch, yaw, heading)`` [rad]
    at time(s) ``t`` [s] (what an attitude sensor measures; cheaper than :func:`scene`)."""
    t = as_float_array("t", t)
    heading = track.geodetic(t)[3] if is_geodetic_track(track) else track.heading_at(t)
    return (*motion.attitude(t), heading)


def _refuse_mixed(target) -> None:
    if is_geodetic_target(target):
        raise InputError("target", "a geodetic target needs a geodetic ship track "
                                   "(GeodeticTrack or WaypointTrack), not a flat ShipTrack")


def sight(track, target, t, antenna) -> geodesy.Sight:
    """Range, true bearing and elevation, refraction and the below-horizon flag per sample.

    Parameters
    ----------
    track, target, t
        As for :func:`scene`.
    antenna : array_like, shape ``t.shape + (3,)``
        The antenna, i.e. the true platform centre f of the solution [m], in the scene's
        frame (``Solution.true_platform_centre``).

    For a flat :class:`ShipTrack` the Earth is flat: no horizon, no refraction, heights
    are -z.
    """
    t = as_float_array("t", t)
    if is_geodetic_track(track):
        return geodesy.sight(placement(track, target, t), antenna)
    _refuse_mixed(target)
    tgt = np.asarray(target.at(t), dtype=float)
    zero = np.zeros(np.shape(tgt)[:-1])
    flat = geodesy.Placement(np.zeros_like(tgt), tgt, tgt, zero, -tgt[..., 2], zero, zero,
                             "flat", "none")
    return geodesy.sight(flat, antenna)


def reference_state(track) -> ShipState:
    """The state an uncompensated command uses: the track's start, no wave motion.

    Only its position and heading matter (``solve``'s ``reference``). Defined for the
    flat :class:`ShipTrack` only: for a geodetic track the frame moves with the ship.
    """
    if is_geodetic_track(track):
        raise InputError("translation", "the uncompensated command (paper section 6) is "
                                        "defined for a flat ShipTrack only; a geodetic "
                                        "track's frame moves with the ship")
    return ShipState(position=track.position, heading=track.heading)
