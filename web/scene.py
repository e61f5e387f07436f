"""The viser scene: NED world, sea, ship, mast, gimbal hierarchy, rays, target.

The scene holds no kinematics: :meth:`Scene.apply` takes a
:class:`web.transforms.ScenePoses` (built from a tacan_core solution) and copies
its positions and quaternions onto the nodes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import viser

from viser import transforms as vtf

from . import geometry as geo
from .transforms import CHAIN, GIMBAL_AXES, ScenePoses, mast_vector

# Colours (RGB 0-255). The browser tests look for the ship's and the rays' colours.
HULL_COLOR = (150, 156, 166)        # haze grey topsides
BOTTOM_COLOR = (170, 40, 30)        # anti-fouling red below the boot-top
DECK_COLOR = (110, 114, 122)
MAST_COLOR = (200, 200, 205)
RING_COLORS = {a.node: a.color for a in GIMBAL_AXES}   # azimuth blue, cross-level teal, elevation gold
ANTENNA_COLOR = (235, 235, 235)
BORESIGHT_COLOR = (255, 0, 255)     # magenta: where the antenna points
BORESIGHT_INHIBITED_COLOR = (120, 120, 128)  # grey: the same, while transmission is inhibited
LINE_OF_SIGHT_COLOR = (130, 255, 0)  # lime: where the target really is
TARGET_COLOR = (40, 40, 40)
SEA_COLOR = (30, 85, 135)
LEVER_ARM_COLOR = (255, 255, 255)

#: Scene node names of the kinematic chain (web.transforms.CHAIN), each the child of the one before.
NODE_NAMES = {key: "/" + "/".join(CHAIN[: i + 1]) for i, key in enumerate(CHAIN)}


@dataclass(frozen=True)
class HullDims:
    length: float = 140.0
    beam: float = 16.0
    freeboard: float = 7.0
    draught: float = 5.0
    waterline: float = 2.0   # z of the waterline in the ship frame (z down, origin h)

    @property
    def deck(self) -> float:
        return self.waterline - self.freeboard


def hull_dims_for(mast, rest_height: float) -> HullDims:
    """Hull proportions that carry the mast's foot on the deck's length.

    ``rest_height`` is h's z in NED at rest (the sea surface is z = 0), so the
    waterline lies at ship-frame z = -rest_height.
    """
    r = mast_vector(mast)
    length = max(140.0, abs(r[0]) / 0.42)
    return HullDims(length=length, beam=length / 8.5, waterline=float(np.clip(-rest_height, -6.0, 10.0)))


SEA_PATCH = 720.0
#: half-width of the open sea square that moves with the ship [m]: the scene's extent (a target
#: farther than this from f is drawn as a direction marker at this distance, web.farfield)
OPEN_SEA_HALF_WIDTH_M = 12000.0
SEA_WAVELENGTH = 48.0


class Scene:
    """Builds the scene once and moves its nodes every frame."""

    def __init__(self, server: viser.ViserServer, mast, rest_height: float) -> None:
        self.server = server
        self.sc = server.scene
        self._range_drawn = -1.0
        self._label_text = ""
        sc = self.sc
        sc.set_up_direction("-z")
        sc.configure_environment_map(None)
        sc.configure_default_lights(True, cast_shadow=False)
        sc.add_light_hemisphere("/lights/sky", sky_color=(210, 225, 255), ground_color=(60, 60, 70), intensity=1.2)
        sc.add_light_directional("/lights/sun", color=(255, 255, 250), intensity=1.6,
                                 wxyz=_look_wxyz(np.array([0.4, 0.3, 1.0])))
        self._build_world()
        self._handles: dict[str, object] = {}
        for key, name in NODE_NAMES.items():
            self._handles[key] = sc.add_frame(name, show_axes=(key == "heading"), axes_length=12.0,
                                              axes_radius=0.35, origin_radius=0.8)
        sc.add_label("/heading/label", "h", position=(0.0, 0.0, 1.5), font_screen_scale=0.9)
        self._build_gimbal()
        self.hull_dims = None
        self.mast = None
        self.set_geometry(mast, rest_height)
        self.boresight = sc.add_line_segments(
            NODE_NAMES["antenna"] + "/boresight", np.zeros((1, 2, 3)), BORESIGHT_COLOR,
            thickness=5.0, thickness_units="screen")
        # the line of sight is a posed node at the true f with the ray along its +x, like the
        # boresight under the antenna node: a frame then changes only poses, which the browser
        # applies together (a line's points arrive out of step with the poses)
        self.transmitting = True   # the boresight's colour: magenta, grey while inhibited
        self.line_of_sight = self._handles["line_of_sight"] = sc.add_frame("/line_of_sight", show_axes=False)
        self.line_of_sight_ray = sc.add_line_segments(
            "/line_of_sight/ray", np.zeros((1, 2, 3)), LINE_OF_SIGHT_COLOR, thickness=4.0, thickness_units="screen")
        self.target = sc.add_frame("/target", show_axes=False)
        v, f = geo.aircraft(28.0)
        self.aircraft = sc.add_mesh_simple("/target/aircraft", v, f, color=TARGET_COLOR, side="double",
                                           flat_shading=True)
        sc.add_icosphere("/target/halo", radius=5.0, color=(255, 255, 255), opacity=0.35)
        # anchored at its left end: the text runs right from the target, so a target near the
        # left edge of the default follow view keeps its whole label in the picture
        self.target_label = sc.add_label("/target/label", "target", position=(0.0, 0.0, -20.0),
                                         anchor="bottom-left")

    # --- static parts -------------------------------------------------------------

    def _build_world(self) -> None:
        sc = self.sc
        self.sea = sc.add_frame("/sea", show_axes=False)
        v, f = geo.wave_patch(SEA_PATCH, 90, SEA_WAVELENGTH, 0.6)
        sc.add_mesh_simple("/sea/surface", v, f, color=SEA_COLOR, side="double", opacity=0.85,
                           receive_shadow=False, cast_shadow=False)
        # the open sea beyond the wave patch: a square with the patch cut out, so that only
        # one translucent layer lies over the grid anywhere
        far, near = OPEN_SEA_HALF_WIDTH_M, SEA_PATCH / 2
        ring = [(-far, -far), (far, -far), (far, far), (-far, far), (-near, -near), (near, -near), (near, near),
                (-near, near)]
        flat = (np.array([(x, y, 0.0) for x, y in ring], np.float32),
                np.array([[0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]],
                         np.uint32))
        sc.add_mesh_simple("/sea/far", *flat, color=SEA_COLOR, side="double", opacity=0.85,
                           receive_shadow=False, cast_shadow=False)
        # a geographic grid under the water shows the ship's way over the ground
        sc.add_grid("/geo/grid", width=6000.0, height=6000.0, plane="xy", cell_size=25.0, section_size=100.0,
                    cell_color=(150, 180, 210), section_color=(190, 215, 240), position=(0.0, 0.0, 3.0),
                    fade_distance=3000.0, shadow_opacity=0.0)
        # geographic axes at the NED origin: N (x), E (y), D (z)
        length = 60.0
        pts = np.array([[[0, 0, -2], [length, 0, -2]], [[0, 0, -2], [0, length, -2]], [[0, 0, -2], [0, 0, length]]],
                       dtype=float)
        self.geo_axes = sc.add_line_segments("/geo/axes", pts, np.array([[(230, 60, 60)] * 2, [(60, 200, 60)] * 2, [(60, 60, 230)] * 2]),
                             thickness=5.0, thickness_units="screen")
        for name, pos in (("N", (length + 4, 0, -2)), ("E", (0, length + 4, -2)), ("D", (0, 0, length + 4))):
            sc.add_label(f"/geo/{name}", name, position=pos, anchor="center-center", font_screen_scale=1.3)

    def _build_gimbal(self) -> None:
        """One mesh per ring of GIMBAL_AXES: each turns about its own axis on pins into
        its parent and carries the next ring's pins (the antenna's boresight is +x)."""
        sc, n = self.sc, NODE_NAMES
        az, cl, el = GIMBAL_AXES

        def along(axis: int, length: float) -> np.ndarray:
            v = np.zeros(3)
            v[axis] = length
            return v

        # azimuth: a turntable under f, about its axis, and a fork carrying the cross-level pins
        base = along(az.axis, 1.6)
        table = geo.disc(base, az.axis, 2.2, 0.35)
        fork = geo.merge(geo.tube(base + along(cl.axis, 2.9), along(cl.axis, 2.9), 0.18),
                         geo.tube(base - along(cl.axis, 2.9), -along(cl.axis, 2.9), 0.18),
                         geo.tube(base - along(cl.axis, 2.9), base + along(cl.axis, 2.9), 0.18))
        sc.add_mesh_simple(n[az.node] + "/ring", *geo.merge(table, fork), color=az.color)
        # cross-level: a ring in the plane of its own and the next ring's axes, on pins along its axis
        v, f = geo.merge(geo.torus(2.6, 0.13, 3 - cl.axis - el.axis),
                         geo.tube(along(cl.axis, 2.5), along(cl.axis, 2.9), 0.12),
                         geo.tube(along(cl.axis, -2.5), along(cl.axis, -2.9), 0.12))
        sc.add_mesh_simple(n[cl.node] + "/ring", v, f, color=cl.color)
        # elevation: a yoke ring facing the boresight (x), on pins along its axis
        v, f = geo.merge(geo.torus(2.0, 0.11, 0), geo.tube(along(el.axis, 1.95), along(el.axis, 2.55), 0.1),
                         geo.tube(along(el.axis, -1.95), along(el.axis, -2.55), 0.1))
        sc.add_mesh_simple(n[el.node] + "/yoke", v, f, color=el.color)
        # antenna: a dish facing +x and a feed along the boresight
        v, f = geo.merge(geo.disc((0.2, 0, 0), 0, 1.6, 0.18), geo.tube((0, 0, 0), (2.4, 0, 0), 0.12, radius1=0.05),
                         geo.tube(along(el.axis, -1.9), along(el.axis, 1.9), 0.08))
        sc.add_mesh_simple(n["antenna"] + "/dish", v, f, color=ANTENNA_COLOR)

    def set_geometry(self, mast, rest_height: float) -> None:
        """(Re)draw the hull for ``rest_height`` and the mast for S, P, H."""
        dims = hull_dims_for(mast, rest_height)
        if dims != self.hull_dims:
            self.hull_dims = dims
            self._draw_hull(dims)
        if mast != self.mast:
            self.mast = mast
            self._draw_mast(mast, dims)

    def _draw_hull(self, d: HullDims) -> None:
        sc = self.sc
        top, bottom = geo.hull_parts(d.length, d.beam, d.waterline, d.freeboard, d.draught)
        sc.add_mesh_simple("/heading/ship/hull", *top, color=HULL_COLOR, side="double")
        sc.add_mesh_simple("/heading/ship/bottom", *bottom, color=BOTTOM_COLOR, side="double")
        v, f = geo.superstructure(d.length, d.beam, d.waterline, d.freeboard)
        sc.add_mesh_simple("/heading/ship/superstructure", v, f, color=DECK_COLOR, flat_shading=True)

    def _draw_mast(self, mast, d: HullDims) -> None:
        sc = self.sc
        r = mast_vector(mast)
        self._handles["platform"].position = r
        foot = np.array([r[0], r[1], d.deck])
        top = r + np.array([0.0, 0.0, 1.6])
        parts = []
        if top[2] < foot[2] - 0.1:
            parts.append(geo.tube(foot, top, 0.9, 12, radius1=0.5))
        half = d.beam / 2
        if abs(r[1]) > half or abs(r[0]) > d.length / 2:
            edge = np.array([np.clip(r[0], -d.length / 2, d.length / 2), np.clip(r[1], -half, half), d.deck])
            parts.append(geo.tube(edge, foot, 0.6, 10))   # a boom out to the mast foot
        if parts:
            sc.add_mesh_simple("/heading/ship/mast", *geo.merge(*parts), color=MAST_COLOR)
        else:
            sc.remove_by_name("/heading/ship/mast")
        sc.add_line_segments("/heading/ship/lever_arm", np.array([[[0.0, 0.0, 0.0], r]]), LEVER_ARM_COLOR,
                             thickness=1.5, thickness_units="screen")
        sc.add_label("/heading/ship/platform/label", "f", position=(0.0, 0.0, -3.5), font_screen_scale=0.9)

    # --- per frame ----------------------------------------------------------------

    def node(self, key: str):
        """The viser handle of a chain node ("heading", "ship", ..., "antenna")."""
        return self._handles[key]

    def apply(self, poses: ScenePoses, heave: float, label: str | None = None,
              target_heading: float = 0.0) -> None:
        """Copy one state's poses onto the scene (call inside ``server.atomic()``)."""
        h = self._handles
        h["heading"].position = poses.heading.position
        h["heading"].wxyz = poses.heading.wxyz
        h["ship"].wxyz = poses.ship.wxyz
        h["platform"].position = poses.platform.position
        for axis in GIMBAL_AXES:
            h[axis.node].wxyz = getattr(poses, axis.node).wxyz
        h["line_of_sight"].position = poses.line_of_sight_pose.position
        h["line_of_sight"].wxyz = poses.line_of_sight_pose.wxyz
        rng = poses.range
        if abs(rng - self._range_drawn) > 1e-3 * max(rng, 1.0):   # lengths only: a range changes slowly
            self._range_drawn = rng
            self.boresight.points = boresight_dashes(rng)
            self.line_of_sight_ray.points = np.array([[[0.0, 0.0, 0.0], [rng, 0.0, 0.0]]])
        self.target.position = poses.target
        self.target.wxyz = (math.cos(target_heading / 2), 0.0, 0.0, math.sin(target_heading / 2))
        hx, hy = poses.heading.position[:2]
        self.sea.position = (round(hx / SEA_WAVELENGTH) * SEA_WAVELENGTH,
                             round(hy / (0.6 * SEA_WAVELENGTH)) * 0.6 * SEA_WAVELENGTH, heave)
        if label is not None and label != self._label_text:
            self._label_text = label
            self.target_label.text = label


    def set_transmitting(self, transmitting: bool) -> None:
        """Magenta boresight while transmitting, grey while the transmit inhibit holds (sent
        only when it changes; call inside ``server.atomic()``)."""
        transmitting = bool(transmitting)
        if transmitting != self.transmitting:
            self.transmitting = transmitting
            rgb = BORESIGHT_COLOR if transmitting else BORESIGHT_INHIBITED_COLOR
            self.boresight.colors = np.array(rgb, dtype=np.uint8)


BORESIGHT_DASHES = 60


def boresight_dashes(length: float, dashes: int = BORESIGHT_DASHES) -> np.ndarray:
    """The boresight ray along the antenna's +x, dashed so that the line of sight
    shows between the dashes where the two coincide."""
    k = np.arange(dashes, dtype=float)
    start, end = k / dashes * length, (k + 0.55) / dashes * length
    pts = np.zeros((dashes, 2, 3))
    pts[:, 0, 0], pts[:, 1, 0] = start, end
    return pts


def _look_wxyz(direction: np.ndarray) -> np.ndarray:
    """Orientation whose +z axis points along ``direction`` (for a directional light)."""
    z = direction / np.linalg.norm(direction)
    x = np.cross([0.0, 1.0, 0.0], z)
    x /= np.linalg.norm(x)
    return vtf.SO3.from_matrix(np.stack([x, np.cross(z, x), z], axis=1)).wxyz
