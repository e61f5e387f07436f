"""Camera presets (per browser tab) and following the moving ship."""

from __future__ import annotations

import threading

import numpy as np

from .transforms import wxyz_to_matrix

NEAR, FAR = 0.5, 40000.0

#: preset -> (tracked point, offset from it in heading-frame axes, look-at offset in heading-frame
#: axes, follow vertical motion). The look-at offsets put the ship left of centre, clear of the GUI panel.
PRESETS = {
    "follow": ("h", np.array([-150.0, -120.0, -75.0]), np.array([-25.0, 30.0, -12.0]), False),
    "gimbal": ("f", np.array([-13.0, -11.0, -6.0]), np.array([-1.0, 2.0, 0.0]), True),
    "top": ("h", np.array([-2.0, 0.0, -330.0]), np.array([0.0, 45.0, 0.0]), False),
}


def _points(poses):
    return {"h": np.asarray(poses.heading.position, float), "f": np.asarray(poses.platform_centre, float)}


def preset_view(name: str, poses) -> tuple[np.ndarray, np.ndarray]:
    """Camera position and look-at point for a preset, for the given poses."""
    point, offset, look, _ = PRESETS[name]
    base = _points(poses)[point]
    heading = wxyz_to_matrix(poses.heading.wxyz)  # heading frame -> world
    return base + heading @ offset, base + heading @ look


class CameraRig:
    """Keeps each tab's camera on the ship (or the gimbal) while the user orbits."""

    def __init__(self, server) -> None:
        self.server = server
        self._lock = threading.Lock()
        self._mode: dict[int, str | None] = {}
        self._last: dict[int, np.ndarray] = {}
        self._pending: dict[int, str] = {}

    def set_initial(self, poses) -> None:
        pos, look = preset_view("follow", poses)
        cam = self.server.initial_camera
        cam.position = tuple(pos)
        cam.look_at = tuple(look)
        cam.near, cam.far = NEAR, FAR

    def connect(self, client_id: int) -> None:
        with self._lock:
            self._mode[client_id] = "follow"
            self._pending[client_id] = "follow"

    def disconnect(self, client_id: int) -> None:
        with self._lock:
            for d in (self._mode, self._last, self._pending):
                d.pop(client_id, None)

    def request(self, client_id: int, preset: str | None) -> None:
        """Switch a tab to a preset at the next frame (None: stop following)."""
        with self._lock:
            self._mode[client_id] = preset
            self._last.pop(client_id, None)
            if preset is not None:
                self._pending[client_id] = preset

    def has_pending(self) -> bool:
        with self._lock:
            return bool(self._pending)

    def mode(self, client_id: int) -> str | None:
        with self._lock:
            return self._mode.get(client_id)

    def update(self, poses) -> None:
        """Call once per frame (inside ``server.atomic()``)."""
        clients = self.server.get_clients()
        pts = _points(poses)
        with self._lock:
            items = [(cid, self._mode.get(cid), self._pending.pop(cid, None)) for cid in clients]
        for cid, mode, pending in items:
            client = clients[cid]
            cam = client.camera
            if cam.update_timestamp == 0.0:  # no camera message from the tab yet
                if pending is not None:
                    with self._lock:
                        self._pending.setdefault(cid, pending)
                continue
            if pending is not None:
                pos, look = preset_view(pending, poses)
                cam.near, cam.far = NEAR, FAR
                cam.position = pos
                cam.look_at = look
                with self._lock:
                    self._last[cid] = pts[PRESETS[pending][0]].copy()
                continue
            if mode is None:
                continue
            point, _, _, vertical = PRESETS[mode]
            now = pts[point]
            with self._lock:
                last = self._last.get(cid)
                self._last[cid] = now.copy()
            if last is None:
                continue
            delta = now - last
            if not vertical:
                delta[2] = 0.0
            if np.any(np.abs(delta) > 1e-4):
                cam.position = np.asarray(cam.position) + delta
