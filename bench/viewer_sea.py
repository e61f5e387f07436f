"""The viewer's irregular sea (web/sea.py): cost per frame and accuracy of the mesh.

Per frame: ``SeaSurface.update`` on a running viser server with no client (the grid
``wave_elevation_grid`` with single-threaded BLAS, the vertex copy and viser's message
queueing) and, in the same run, the grid alone with the default BLAS threads and with
one thread (threadpoolctl).

Accuracy: the mesh is exact at its vertices (``wave_elevation_grid`` there); between
them it is linear over its triangles. At ``--samples`` random points of the mesh, the
RMS of (triangulated mesh − full field ``wave_elevation``), relative to the field's RMS
there, within 150 m of the ship and over the whole mesh, for the frigate presets of sea
states 3, 5 and 7, on the viewer's graded grid and on uniform ones.

    python bench/viewer_sea.py [--frames 300] [--samples 20000] [--json out.json]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import tacan_core as core  # noqa: E402
from web import sea  # noqa: E402


def mesh_surface(heights: np.ndarray, xs: np.ndarray, ys: np.ndarray, x, y) -> np.ndarray:
    """The triangulated mesh (``sea.grid_faces``' diagonal from (i, j) to (i+1, j+1)) at
    points (x, y) inside it; ``heights[i, j]`` at (xs[i], ys[j]) (rectilinear grid)."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    i = np.clip(np.searchsorted(xs, x, side="right") - 1, 0, xs.size - 2)
    j = np.clip(np.searchsorted(ys, y, side="right") - 1, 0, ys.size - 2)
    fu, fv = (x - xs[i]) / (xs[i + 1] - xs[i]), (y - ys[j]) / (ys[j + 1] - ys[j])
    z00, z10, z01, z11 = heights[i, j], heights[i + 1, j], heights[i, j + 1], heights[i + 1, j + 1]
    lower = z00 + fu * (z10 - z00) + fv * (z11 - z10)   # fu >= fv: triangle (i,j), (i+1,j), (i+1,j+1)
    upper = z00 + fv * (z01 - z00) + fu * (z11 - z01)   # fv > fu: triangle (i,j), (i,j+1), (i+1,j+1)
    return np.where(fu >= fv, lower, upper)


#: grids compared: name -> vertex offsets [m]
GRIDS = {
    "graded 5 m / 20 m (default)": sea.grid_offsets(),
    "uniform 5 m": np.arange(-72, 73) * 5.0,
    "uniform 10 m": np.arange(-36, 37) * 10.0,
    "uniform 20 m": np.arange(-18, 19) * 20.0,
}


def accuracy(scenario: str, grid: str, samples: int, t: float = 37.0, seed: int = 0) -> dict:
    cfg = core.get_scenario(scenario)
    m, tr = cfg.motion, cfg.track
    off = GRIDS[grid]
    ship = core.ship_state(tr, m, t)
    x0, y0 = np.round(np.asarray(ship.position, float)[:2] / 20.0) * 20.0
    with sea.single_threaded_blas():
        h = m.wave_elevation_grid(x0 + off, y0 + off, t, tr)
    rng = np.random.default_rng(seed)
    out = {"scenario": scenario, "grid": grid, "vertices": off.size ** 2}
    for zone, half in (("within 150 m", 150.0), ("whole mesh", off[-1])):
        px, py = x0 + rng.uniform(-half, half, samples), y0 + rng.uniform(-half, half, samples)
        with sea.single_threaded_blas():
            full = m.wave_elevation(px, py, t, tr)
        mesh = mesh_surface(h, x0 + off, y0 + off, px, py)
        rms = float(np.sqrt(np.mean(full ** 2)))
        err = float(np.sqrt(np.mean((mesh - full) ** 2)))
        out[zone] = {"field_rms_m": round(rms, 4), "error_rms_m": round(err, 4), "relative": round(err / rms, 4)}
    return out


def frame_costs(frames: int) -> dict:
    import viser
    from threadpoolctl import threadpool_limits  # noqa: F401  (the bench needs it as the viewer does)

    from web.model import evaluate

    cfg = core.get_scenario("frigate-ss5")
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)

    class _Scene:   # the schematic sea the surface hides
        sea = server.scene.add_frame("/sea", show_axes=False)

    surface = sea.SeaSurface(server, _Scene())
    evs = [evaluate(cfg, 0.05 * k) for k in range(frames)]
    out = {}
    try:
        ts = []
        for f in evs:
            t0 = time.perf_counter()
            with server.atomic():
                surface.update(cfg, f)
            ts.append(time.perf_counter() - t0)
        out["update_ms_median"] = round(1e3 * float(np.median(ts)), 3)
        out["update_ms_p95"] = round(1e3 * float(np.percentile(ts, 95)), 3)
        x = surface.offsets
        for label, ctx in (("grid_default_blas", None), ("grid_single_thread_blas", sea.single_threaded_blas)):
            ts = []
            for k, f in enumerate(evs):
                t0 = time.perf_counter()
                if ctx is None:
                    cfg.motion.wave_elevation_grid(x + k, x, f.t, cfg.track)
                else:
                    with ctx():
                        cfg.motion.wave_elevation_grid(x + k, x, f.t, cfg.track)
                ts.append(time.perf_counter() - t0)
            out[f"{label}_ms_median"] = round(1e3 * float(np.median(ts)), 3)
            out[f"{label}_ms_p95"] = round(1e3 * float(np.percentile(ts, 95)), 3)
    finally:
        server.stop()
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--frames", type=int, default=300)
    ap.add_argument("--samples", type=int, default=20000)
    ap.add_argument("--json")
    args = ap.parse_args()
    result = {"grid": {"vertices_per_side": sea.grid_offsets().size,
                       "components": core.get_scenario("frigate-ss5").motion.components},
              "per_frame": frame_costs(args.frames), "accuracy": []}
    for scenario in ("frigate-ss3", "frigate-ss5", "frigate-ss7"):
        for grid in GRIDS:
            result["accuracy"].append(accuracy(scenario, grid, args.samples))
    result["load_average_1min"] = round(os.getloadavg()[0], 2)
    print(json.dumps(result, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
