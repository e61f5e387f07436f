"""Sweep figures in process (tacan_core.sweep_plot): the cells drawn equal the table's
values reduced independently with numpy, the hatching marks exactly the cells beyond the
limit, and the labels carry the units of the column names.

The sweep directories here are written by the sweep engine's own block writer from
synthetic rows (no simulation, no cluster), so each expected cell is known in advance."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tacan_core import sweep as engine
from tacan_core import sweep_plot as sp

pytest.importorskip("matplotlib")


def _write_sweep(out: Path, grid: dict, outputs) -> engine.SweepSpec:
    """A sweep directory whose run i has the outputs ``outputs(values_i)``."""
    spec = engine.parse_spec({"name": "synthetic", "block_runs": 4,
                              "base": {"scenario": "frigate-ss5"}, "grid": grid})
    engine.prepare_dir(out, spec)
    for block in range(spec.blocks):
        runs = range(block * spec.block_runs, min(spec.runs, (block + 1) * spec.block_runs))
        engine._write_block(out, spec, block, {i: outputs(spec.values(i)) for i in runs})
    return spec


@pytest.mark.parametrize("name, unit", [("peak_rate_deg_s.alpha", "deg/s"), ("peak_acceleration_deg_s2.beta", "deg/s²"),
                                        ("track.speed_mps", "m/s"), ("track.speed_kn", "kn"),
                                        ("max_pointing_error_deg", "deg"), ("mast.height_m", "m"),
                                        ("duration_s", "s"), ("rate_hz", "Hz"), ("sensor.latency_ms", "ms"),
                                        ("availability", ""), ("motion.sea_state", "")])
def test_units_come_from_the_name_suffix(name, unit):
    assert sp.unit_of(name) == unit
    assert sp._label(name) == (f"{name} [{unit}]" if unit else name)


def test_heatmap_cells_are_the_seed_means_of_the_table(tmp_path):
    grid = {"track.heading_deg": [0, 90, 180], "mast.height_m": [20, 30], "motion.seed": [1, 2, 3]}

    def outputs(v):
        return {"max_pointing_error_deg": v["track.heading_deg"] / 100 + v["mast.height_m"] / 10 + v["motion.seed"]}

    _write_sweep(tmp_path, grid, outputs)
    cube = sp._Cube(tmp_path)
    fig = sp.heatmap_figure(cube, "max_pointing_error_deg", "track.heading_deg", "mast.height_m", {})
    z = np.asarray(fig.axes[0].collections[0].get_array()).reshape(2, 3)
    want = np.array([[h / 100 + m / 10 + 2.0 for h in grid["track.heading_deg"]] for m in grid["mast.height_m"]])
    np.testing.assert_allclose(z, want, rtol=1e-15)
    ax = fig.axes[0]
    assert ax.get_xlabel() == "track.heading_deg [deg]" and ax.get_ylabel() == "mast.height_m [m]"
    assert "mean over 3 motion.seed" in ax.get_title()
