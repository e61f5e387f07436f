"""Geodetic scenarios in the viewer: what the scene needs from a track that is not a
flat ``ShipTrack``, asked of tacan_core (no geodesy here).

For a geodetic track (``GeodeticTrack``, ``WaypointTrack``) ``tacan_core.scene`` works in
the NED frame tangent to the ellipsoid at the ship's *current* reference point
(``earth="wgs84"``): the ship stays at the origin plus its wave translation, and the
target is where it is seen from there. The viewer draws that frame as its world, so
the geographic grid and the N, E, D axes move with the ship; the plan view
(``web.planview``) shows the way over the ground.

What it cannot do: edit a geodetic track or target (the controls edit flat ones only;
``web.controls_geo``).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from typing import Any

import numpy as np
import tacan_core as core

__all__ = ["rest_height", "slider_track", "vector_target", "TargetHeading", "describe"]

DEG = 180.0 / math.pi


@functools.lru_cache(maxsize=32)
def rest_height(track) -> float:
    """z [m, down] of the ship's reference point h at rest, in the scene's frame.

    A flat ``ShipTrack``'s own z; 0 for a geodetic track (the frame's origin is h, or
    the flat map's height is relative to the start). Asked of ``tacan_core.ship_state``
    without waves, once per track.
    """
    state = core.ship_state(track, core.HarmonicMotion(), 0.0)
    return float(np.asarray(state.position, dtype=float).reshape(3)[2])


@dataclass(frozen=True)
class _TrackView:
    heading: float
    speed: float
    turn_rate: float


def slider_track(track) -> Any:
    """What the K, speed and turn-rate sliders show: the track itself when flat; for a
    geodetic track its course at t = 0 (the heading K), speed over ground, no turn."""
    if not core.is_geodetic_track(track):
        return track
    course = float(np.asarray(track.geodetic(0.0)[3]).reshape(()))
    return _TrackView(course, float(track.speed), 0.0)


def vector_target(target) -> Any:
    """What the target's N, E, D vectors show: the target when it is a ``Target``, else
    zeros (the vectors are hidden for a geodetic target)."""
    if core.is_geodetic_target(target):
        return core.Target((0.0, 0.0, 0.0))
    return target


class _Later:
    """A target ``dt`` [s] later (per sample), for a finite difference in one frame."""

    def __init__(self, target, dt) -> None:
        self._target, self._dt = target, np.asarray(dt, dtype=float)


class _LaterGeodetic(_Later):
    def geodetic(self, t, track=None):
        return self._target.geodetic(np.asarray(t, dtype=float) + self._dt, track)


class _LaterNED(_Later):
    def at(self, t):
        return self._target.at(np.asarray(t, dtype=float) + self._dt)


def target_heading_at(config, t: float, dt: float = 1.0) -> float:
    """True heading [rad] of the target's motion over the next ``dt`` s, in the scene's
    frame at ``t`` (the tangent frame at the ship for ``"wgs84"``): both positions are
    placed by ``tacan_core.placement`` from the ship's position at ``t``. 0 when it
    does not move."""
    later = (_LaterGeodetic if core.is_geodetic_target(config.target) else _LaterNED)(
        config.target, np.array([0.0, dt]))
    where = core.placement(config.track, later, np.array([t, t], dtype=float))
    step = where.target_true[1] - where.target_true[0]
    return float(math.atan2(step[1], step[0])) if math.hypot(step[0], step[1]) > 1e-6 else 0.0


class TargetHeading:
    """The aircraft icon's heading for a geodetic scenario, re-evaluated only when
    ``due`` (the label's rate) or when the configuration changes."""

    def __init__(self) -> None:
        self._config = None
        self._value = 0.0

    def __call__(self, config, t: float, due: bool) -> float:
        if due or config is not self._config:
            self._config = config
            self._value = target_heading_at(config, t)
        return self._value


def _latlon(lat: float, lon: float) -> str:
    lon_deg = ((lon * DEG + 180.0) % 360.0) - 180.0
    return (f"{abs(lat * DEG):.3f}° {'N' if lat >= 0 else 'S'} "
            f"{abs(lon_deg):.3f}° {'E' if lon_deg >= 0 else 'W'}")


def describe(config) -> str:
    """A short markdown description of a geodetic scenario's track and target (the
    controls cannot edit them)."""
    tr, tg = config.track, config.target
    lat0, lon0, h0 = tr.origin
    kind = type(tr).__name__
    if isinstance(tr, core.GeodeticTrack):
        track = f"{kind}: from {_latlon(lat0, lon0)}, course {tr.course * DEG:.1f}°, {tr.speed:.2f} m/s"
    else:
        track = f"{kind}: {len(tr.waypoints)} waypoints from {_latlon(lat0, lon0)}, {tr.speed:.2f} m/s"
    world = f"earth {tr.earth}, refraction {tr.refraction}"
    if isinstance(tg, (core.GeodeticTarget, core.StraightLeg)):
        target = f"{type(tg).__name__} from {_latlon(tg.latitude, tg.longitude)} at {tg.height:,.0f} m"
        if isinstance(tg, core.StraightLeg):
            target += f", course {tg.course * DEG:.1f}°, {tg.speed:g} m/s, climb {tg.climb_rate:g} m/s"
    elif isinstance(tg, core.Orbit):
        target = (f"Orbit about {_latlon(tg.latitude, tg.longitude)}, radius {tg.radius / 1000:g} km "
                  f"at {tg.height:,.0f} m, {tg.speed:g} m/s")
    elif isinstance(tg, core.Approach):
        target = (f"Approach on the {tg.radial * DEG:05.1f}° radial from {tg.start_range / 1852:.1f} nmi, "
                  f"glide slope {tg.glide_slope * DEG:.1f}°, {tg.speed:g} m/s")
    else:
        target = type(tg).__name__
    return (f"**Geodetic scenario** ({world}): the ship's track and the target are set by the "
            f"preset; the N,E,D vectors edit flat targets only.\n\n- Ship: {track}\n- Target: {target}")
