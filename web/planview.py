"""The plan view: the ship's track and the aircraft's path seen from above, in the GUI.

Coordinates are km east and north of the ship's start, asked of tacan_core:

- a geodetic scenario: the azimuthal equidistant map about the track's start that
  tacan_core's flat-Earth mode uses (``tacan_core.placement`` of the scenario with
  ``earth="flat"``: distance and bearing from the start are true);
- a flat ``ShipTrack``: its NED plane (x north, y east), shifted to the ship's start.

The ship's path is its track (no wave motion); the aircraft's is its true position.
The paths are evaluated once per change of track, target or duration (vectorised over
``PATH_SAMPLES`` times across the scenario), the current positions at ``PLAN_HZ`` (and
at once on a change of the state).

Drawn as an SVG in a viser HTML element: an orbit, or an approach seen from a moving
ship, is not a function of east, and uPlot's aligned mode (the one viser's data tuple
carries) needs x sorted.

What it cannot do: zoom or pan (the view fits both paths; a ship's 2 km beside a
370 km leg is a dot), show the Earth's curvature (it is a map), or show the wave motion.
"""

from __future__ import annotations

import dataclasses
import html
import math
import time
from dataclasses import dataclass

import numpy as np
import tacan_core as core

__all__ = ["PATH_SAMPLES", "PLAN_HZ", "plan_points", "plan_paths", "PlanPaths", "render_svg", "PlanView"]

PATH_SAMPLES = 241
PLAN_HZ = 2.0
SHIP_COLOR = "#4666c8"
TARGET_COLOR = "#282828"
SHIP_NOW_COLOR = "#2040d0"
TARGET_NOW_COLOR = "#ff8c00"
#: the SVG's size in its own units, and the plot area's margins (left, right, top, bottom)
WIDTH, HEIGHT = 320.0, 240.0
MARGIN = (46.0, 10.0, 10.0, 30.0)


def plan_points(config, t) -> tuple[np.ndarray, np.ndarray]:
    """The ship's track point and the aircraft at time(s) ``t`` [s], each shape
    ``t.shape + (2,)``: (east, north) [m] of the ship's start (see the module's note)."""
    t = np.asarray(t, dtype=float)
    if config.geodetic:
        flat = dataclasses.replace(config.track, earth="flat", refraction="none")
        where = core.placement(flat, config.target, t)
        ship, target = where.ship, where.target_true
    else:
        ship = config.track.at(t)[0] - np.asarray(config.track.position, dtype=float)
        target = np.asarray(config.target.at(t), dtype=float) - np.asarray(config.track.position, dtype=float)
    return np.asarray(ship)[..., [1, 0]], np.asarray(target)[..., [1, 0]]


@dataclass(frozen=True)
class PlanPaths:
    """The paths over the scenario: ``t`` (N,) [s]; ``ship``, ``target`` (N, 2) [m]."""

    t: np.ndarray
    ship: np.ndarray
    target: np.ndarray
    origin: str   # what (0, 0) is, for the caption


def plan_paths(config, samples: int = PATH_SAMPLES) -> PlanPaths:
    """Both paths over [0, duration], one vectorised evaluation."""
    t = np.linspace(0.0, max(float(config.duration), 0.0), samples)
    ship, target = plan_points(config, t)
    if config.geodetic:
        lat, lon, _ = config.track.origin
        origin = (f"ship's start {abs(math.degrees(lat)):.3f}° {'N' if lat >= 0 else 'S'} "
                  f"{abs(math.degrees(lon)):.3f}° {'E' if lon >= 0 else 'W'}; azimuthal equidistant map")
    else:
        origin = "ship's start; flat NED plane"
    return PlanPaths(t, ship, target, origin)


def _nice_step(span: float, ticks: int = 4) -> float:
    """The 1, 2 or 5 × 10^k step that gives about ``ticks`` intervals over ``span``."""
    raw = span / ticks
    k = 10.0 ** math.floor(math.log10(raw))
    for m in (1.0, 2.0, 5.0, 10.0):
        if m * k >= raw * (1.0 - 1e-6):
            return m * k
    return 10.0 * k  # pragma: no cover


def _fmt(x: float) -> str:
    return f"{x:.1f}"


def render_svg(paths: PlanPaths, ship_now, target_now) -> str:
    """The plan view as an SVG string, north up, one scale on both axes [km]."""
    ship_km, target_km = paths.ship / 1000.0, paths.target / 1000.0
    now_s, now_t = np.asarray(ship_now, float).reshape(2) / 1000.0, np.asarray(target_now, float).reshape(2) / 1000.0
    pts = np.concatenate([ship_km, target_km, now_s[None], now_t[None], np.zeros((1, 2))])
    lo, hi = pts.min(axis=0), pts.max(axis=0)
    span = max(float(np.max(hi - lo)), 1.0)
    centre = (lo + hi) / 2.0
    left, right, top, bottom = MARGIN
    w, h = WIDTH - left - right, HEIGHT - top - bottom
    scale = min(w / max(hi[0] - lo[0], span * 0.05, 1.0), h / max(hi[1] - lo[1], span * 0.05, 1.0)) / 1.08
    cx, cy = left + w / 2.0, top + h / 2.0

    def xy(p):
        p = np.asarray(p, float)
        return cx + (p[..., 0] - centre[0]) * scale, cy - (p[..., 1] - centre[1]) * scale

    def polyline(p_km, colour, width, ident):
        x, y = xy(p_km)
        points = " ".join(f"{_fmt(a)},{_fmt(b)}" for a, b in zip(x, y))
        return (f'<polyline id="{ident}" points="{points}" fill="none" stroke="{colour}" '
                f'stroke-width="{width}" stroke-linejoin="round"/>')

    out = [f'<svg id="tacan-plan-view" xmlns="http://www.w3.org/2000/svg" viewBox="0 0 {WIDTH:g} {HEIGHT:g}" '
           f'width="100%" style="display:block;font-family:sans-serif">',
           f'<rect x="{left}" y="{top}" width="{w}" height="{h}" fill="#f4f7fb" stroke="#99a"/>']
    # grid and tick labels (km), both axes at one step
    step = _nice_step(max(w, h) / scale, 5)
    x0_km, x1_km = centre[0] - (w / 2) / scale, centre[0] + (w / 2) / scale
    y0_km, y1_km = centre[1] - (h / 2) / scale, centre[1] + (h / 2) / scale
    for v in np.arange(math.ceil(x0_km / step), math.floor(x1_km / step) + 1) * step:
        x = xy(np.array([v, 0.0]))[0]
        out.append(f'<line x1="{_fmt(x)}" y1="{top}" x2="{_fmt(x)}" y2="{top + h}" stroke="#dde"/>')
        out.append(f'<text x="{_fmt(x)}" y="{top + h + 11}" font-size="9" text-anchor="middle" '
                   f'fill="#445">{v:g}</text>')
    for v in np.arange(math.ceil(y0_km / step), math.floor(y1_km / step) + 1) * step:
        y = xy(np.array([0.0, v]))[1]
        out.append(f'<line x1="{left}" y1="{_fmt(y)}" x2="{left + w}" y2="{_fmt(y)}" stroke="#dde"/>')
        out.append(f'<text x="{left - 3}" y="{_fmt(y + 3)}" font-size="9" text-anchor="end" fill="#445">{v:g}</text>')
    out.append(f'<text x="{cx}" y="{HEIGHT - 3}" font-size="10" text-anchor="middle" fill="#223">east [km]</text>')
    out.append(f'<text x="10" y="{cy}" font-size="10" text-anchor="middle" fill="#223" '
               f'transform="rotate(-90 10 {cy})">north [km]</text>')
    out.append(polyline(target_km, TARGET_COLOR, 1.5, "plan-target-path"))
    out.append(polyline(ship_km, SHIP_COLOR, 2.5, "plan-ship-track"))
    (sx, sy), (tx, ty) = xy(now_s), xy(now_t)
    out.append(f'<line id="plan-sight" x1="{_fmt(sx)}" y1="{_fmt(sy)}" x2="{_fmt(tx)}" y2="{_fmt(ty)}" '
               f'stroke="#64b400" stroke-width="1" stroke-dasharray="4 3"/>')
    out.append(f'<circle id="plan-ship-now" cx="{_fmt(sx)}" cy="{_fmt(sy)}" r="4.5" fill="{SHIP_NOW_COLOR}" '
               f'data-east-km="{now_s[0]:.6f}" data-north-km="{now_s[1]:.6f}"/>')
    out.append(f'<circle id="plan-target-now" cx="{_fmt(tx)}" cy="{_fmt(ty)}" r="4.5" fill="{TARGET_NOW_COLOR}" '
               f'stroke="#222" data-east-km="{now_t[0]:.6f}" data-north-km="{now_t[1]:.6f}"/>')
    out.append(f'<text x="{left + 4}" y="{top + 11}" font-size="9" fill="{SHIP_NOW_COLOR}">● ship</text>')
    out.append(f'<text x="{left + 44}" y="{top + 11}" font-size="9" fill="#b06000">● aircraft</text>')
    out.append("</svg>")
    out.append(f'<div style="font-size:11px;color:#445">(0, 0): {html.escape(paths.origin)}</div>')
    return "".join(out)


class PlanView:
    """The plan view's HTML element; :meth:`update` from the render loop."""

    def __init__(self, gui) -> None:
        self.html = gui.add_html("")
        self.paths: PlanPaths | None = None
        self._config = None
        self._key = None
        self._next = 0.0
        self.updates = 0

    def update(self, config, t: float, force: bool = False) -> None:
        """Recompute the paths if the track, target or duration changed; redraw the
        current positions at ``PLAN_HZ`` or when ``force``."""
        if config is not self._config:
            self._config = config
            key = (config.track, config.target, config.duration)
            if key != self._key:
                self._key = key
                self.paths = plan_paths(config)
                force = True
        now = time.monotonic()
        if not force and now < self._next:
            return
        self._next = now + 1.0 / PLAN_HZ
        ship_now, target_now = plan_points(config, float(t))
        content = render_svg(self.paths, ship_now, target_now)
        if content != self.html.content:
            self.html.content = content
            self.updates += 1
