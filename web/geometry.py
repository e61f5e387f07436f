"""Meshes built in code from vertices (no downloaded assets).

Every function returns ``(vertices (V, 3) float32, faces (F, 3) uint32)`` in the
local frame of the node that will carry it. Frames are z-down (NED-like): x
forward, y starboard, z down, so "up" is -z.
"""

from __future__ import annotations

import math

import numpy as np

Mesh = tuple[np.ndarray, np.ndarray]


def _pack(vertices, faces) -> Mesh:
    return np.asarray(vertices, dtype=np.float32), np.asarray(faces, dtype=np.uint32)


def merge(*meshes: Mesh) -> Mesh:
    vs, fs, n = [], [], 0
    for v, f in meshes:
        vs.append(v)
        fs.append(f + n)
        n += len(v)
    return _pack(np.concatenate(vs), np.concatenate(fs))


def box(center, size) -> Mesh:
    cx, cy, cz = center
    sx, sy, sz = (s / 2.0 for s in size)
    v = np.array([[cx + dx * sx, cy + dy * sy, cz + dz * sz]
                  for dx in (-1, 1) for dy in (-1, 1) for dz in (-1, 1)])
    # vertex index = 4*ix + 2*iy + iz
    f = [(0, 1, 3), (0, 3, 2), (4, 6, 7), (4, 7, 5),   # -x, +x
         (0, 4, 5), (0, 5, 1), (2, 3, 7), (2, 7, 6),   # -y, +y
         (0, 2, 6), (0, 6, 4), (1, 5, 7), (1, 7, 3)]   # -z, +z
    return _pack(v, f)


def tube(p0, p1, radius: float, segments: int = 12, radius1: float | None = None) -> Mesh:
    """A closed cylinder (or cone frustum) from p0 to p1."""
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    axis = p1 - p0
    length = np.linalg.norm(axis)
    if length < 1e-9:
        axis, length = np.array([0.0, 0.0, -1.0]), 1e-9
    a = axis / length
    helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    u = np.cross(a, helper)
    u /= np.linalg.norm(u)
    w = np.cross(a, u)
    r1 = radius if radius1 is None else radius1
    ang = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    ring = np.cos(ang)[:, None] * u + np.sin(ang)[:, None] * w
    v = np.concatenate([p0 + radius * ring, p1 + r1 * ring, [p0, p1]])
    c0, c1 = 2 * segments, 2 * segments + 1
    f = []
    for i in range(segments):
        j = (i + 1) % segments
        f += [(i, j, segments + j), (i, segments + j, segments + i), (c0, j, i), (c1, segments + i, segments + j)]
    return _pack(v, f)


def torus(radius: float, tube_radius: float, normal_axis: int, segments: int = 40, sides: int = 8) -> Mesh:
    """A ring of major radius ``radius`` around the coordinate axis ``normal_axis``."""
    u_ax, w_ax = [a for a in range(3) if a != normal_axis]
    v = []
    for i in range(segments):
        t = 2 * math.pi * i / segments
        cx, cy = math.cos(t), math.sin(t)
        for j in range(sides):
            s = 2 * math.pi * j / sides
            rr = radius + tube_radius * math.cos(s)
            p = [0.0, 0.0, 0.0]
            p[u_ax] = rr * cx
            p[w_ax] = rr * cy
            p[normal_axis] = tube_radius * math.sin(s)
            v.append(p)
    f = []
    for i in range(segments):
        i2 = (i + 1) % segments
        for j in range(sides):
            j2 = (j + 1) % sides
            a, b, c, d = i * sides + j, i2 * sides + j, i2 * sides + j2, i * sides + j2
            f += [(a, b, c), (a, c, d)]
    return _pack(v, f)


def disc(center, normal_axis: int, radius: float, thickness: float, segments: int = 24) -> Mesh:
    c = np.asarray(center, float)
    n = np.zeros(3)
    n[normal_axis] = thickness / 2
    return tube(c - n, c + n, radius, segments)


def hull(length: float, beam: float, waterline: float, freeboard: float, draught: float,
         stations: int = 28) -> Mesh:
    """A ship's hull: a fine bow, a transom stern, a flat deck.

    ``waterline`` is the waterline's z in the node frame (z down), the deck is
    ``freeboard`` above it and the keel ``draught`` below it. Returns the topsides
    and bottom as one mesh; use :func:`hull_parts` for two colours.
    """
    top, bottom = hull_parts(length, beam, waterline, freeboard, draught, stations)
    return merge(top, bottom)


def _half_breadth(x: np.ndarray, length: float, beam: float) -> np.ndarray:
    xi = x / (length / 2)  # -1 stern .. +1 bow
    fwd = np.clip((xi - 0.15) / 0.85, 0.0, 1.0)
    aft = np.clip((-xi - 0.55) / 0.45, 0.0, 1.0)
    return beam / 2 * (1 - fwd ** 2.2) * (1 - 0.25 * aft ** 2) + 0.02


def hull_parts(length, beam, waterline, freeboard, draught, stations=28) -> tuple[Mesh, Mesh]:
    xs = np.linspace(-length / 2, length / 2, stations)
    b = _half_breadth(xs, length, beam)
    deck_z = waterline - freeboard
    boot_z = waterline + 0.15 * draught
    # sheer: the deck rises toward the bow
    sheer = -0.06 * freeboard * np.clip(xs / (length / 2), 0, 1) ** 2 * 4
    keel = waterline + draught * (1 - np.clip((xs / (length / 2) - 0.75) / 0.25, 0, 1) ** 2)

    # topsides: per station [port deck, port boot, stbd boot, stbd deck]; bottom: [port boot, keel, stbd boot]
    top_v, bot_v = [], []
    for x, bb, s, k in zip(xs, b, sheer, keel):
        top_v += [(x, -bb, deck_z + s), (x, -0.97 * bb, boot_z), (x, 0.97 * bb, boot_z), (x, bb, deck_z + s)]
        bot_v += [(x, -0.97 * bb, boot_z), (x, -0.45 * bb, (boot_z + k) / 2 + 0.15 * draught), (x, 0.0, k),
                  (x, 0.45 * bb, (boot_z + k) / 2 + 0.15 * draught), (x, 0.97 * bb, boot_z)]
    top_f, bot_f = [], []
    for i in range(stations - 1):
        a, c = 4 * i, 4 * (i + 1)
        top_f += [(a, c, c + 1), (a, c + 1, a + 1),            # port side
                  (a + 2, c + 2, c + 3), (a + 2, c + 3, a + 3),  # starboard side
                  (a, a + 3, c + 3), (a, c + 3, c)]              # deck (seen from above)
        a, c = 5 * i, 5 * (i + 1)
        for j in range(4):
            bot_f += [(a + j, c + j, c + j + 1), (a + j, c + j + 1, a + j + 1)]
    # transom
    top_f += [(0, 1, 2), (0, 2, 3)]
    bot_f += [(0, 1, 2), (0, 2, 3), (0, 3, 4)]
    top = _pack(top_v, top_f)
    bot = _pack(bot_v, bot_f)
    # the sides are drawn double-sided by the caller, so winding is not critical
    return top, bot


def superstructure(length: float, beam: float, waterline: float, freeboard: float) -> Mesh:
    deck = waterline - freeboard
    h1, h2 = 0.45 * freeboard + 2.0, 0.35 * freeboard + 1.5
    parts = [
        box((0.12 * length, 0.0, deck - h1 / 2), (0.22 * length, 0.55 * beam, h1)),               # deckhouse
        box((0.16 * length, 0.0, deck - h1 - h2 / 2), (0.09 * length, 0.45 * beam, h2)),         # bridge
        box((-0.05 * length, 0.0, deck - h1 * 1.2 / 2), (0.08 * length, 0.25 * beam, h1 * 1.2)),  # funnel
        box((-0.28 * length, 0.0, deck - h1 * 0.4), (0.18 * length, 0.5 * beam, h1 * 0.8)),      # hangar
    ]
    return merge(*parts)


def aircraft(span: float) -> Mesh:
    """A simple aircraft marker, nose along +x, wings along y, z down."""
    L = span * 0.9
    fus = tube((-L / 2, 0, 0), (L / 2, 0, 0), span * 0.05, 10, radius1=span * 0.015)
    wing = _pack([(0.1 * L, 0, 0), (-0.15 * L, -span / 2, 0), (-0.25 * L, -span / 2, 0), (-0.1 * L, 0, 0),
                  (-0.15 * L, span / 2, 0), (-0.25 * L, span / 2, 0)],
                 [(0, 1, 2), (0, 2, 3), (0, 3, 5), (0, 5, 4)])
    tail = _pack([(-0.35 * L, 0, 0), (-0.5 * L, 0, -0.22 * span), (-0.5 * L, 0, 0),
                  (-0.4 * L, -0.2 * span, 0), (-0.5 * L, -0.2 * span, 0), (-0.4 * L, 0.2 * span, 0),
                  (-0.5 * L, 0.2 * span, 0)],
                 [(0, 1, 2), (0, 3, 4), (0, 4, 2), (0, 2, 6), (0, 6, 5)])
    return merge(fus, wing, tail)


def wave_patch(size: float, cells: int, wavelength: float, amplitude: float) -> Mesh:
    """A square of sea, centred on the node origin, with a gentle swell (z down).

    The swell repeats every ``wavelength`` along x and every ``wavelength * 0.6``
    along y, so the patch can be moved by whole periods without a visible jump.
    """
    n = cells + 1
    g = np.linspace(-size / 2, size / 2, n)
    X, Y = np.meshgrid(g, g, indexing="ij")
    kx, ky = 2 * math.pi / wavelength, 2 * math.pi / (0.6 * wavelength)
    Z = amplitude * np.sin(kx * X) + 0.3 * amplitude * np.sin(ky * Y)
    v = np.stack([X.ravel(), Y.ravel(), Z.ravel()], -1)
    f = []
    for i in range(cells):
        for j in range(cells):
            a = i * n + j
            f += [(a, a + n + 1, a + n), (a, a + 1, a + n + 1)]
    return _pack(v, f)
