"""Live readouts (markdown) and uPlot charts of the gimbal angles and pointing error."""

from __future__ import annotations

import math

import numpy as np
import viser.uplot as uplot

from .model import Config, evaluate_window

WINDOW_S = 10.0
SAMPLES = 200
DEG = 180.0 / math.pi


def readout_markdown(frame, config: Config) -> str:
    """The readout text for one frame. The browser tests parse the pointing-error line."""
    p = frame.poses
    flags = []
    if p.zenith:
        flags.append("zenith")
    if p.gimbal_lock:
        flags.append("gimbal lock")
    comp = (f"lever arm {'on' if config.lever_arm else 'off'}, translation {'on' if config.translation else 'off'}, "
            f"model {config.model}")
    return "\n".join([
        f"t = {frame.t:6.2f} s &nbsp; ({comp})",
        "",
        "| | deg |",
        "|---|---:|",
        f"| α (azimuth ring) | {p.alpha * DEG:9.3f} |",
        f"| γ (cross-level) | {p.gamma * DEG:9.3f} |",
        f"| β (elevation) | {p.beta * DEG:9.3f} |",
        f"| Ψk (command az.) | {p.azimuth_command * DEG:9.3f} |",
        f"| βk (command el.) | {p.elevation_command * DEG:9.3f} |",
        "",
        f"**pointing error: {p.pointing_error * DEG:.4f}°** &nbsp; range {p.range:,.0f} m"
        + (f" &nbsp; ⚠ {', '.join(flags)}" if flags else ""),
    ])


def target_label(frame) -> str:
    p = frame.poses
    return (f"target  {p.range / 1000:.2f} km\nΨk {p.azimuth_command * DEG:.1f}°  "
            f"βk {p.elevation_command * DEG:.1f}°")


class Plots:
    """Two uPlot charts over the last WINDOW_S seconds of the current configuration.

    The window is re-evaluated (vectorised ``tacan_core.solve``) from the current
    controls, so the plots follow scrubbing and parameter changes at once.
    """

    def __init__(self, gui) -> None:
        empty = (np.zeros(2), np.zeros(2), np.zeros(2), np.zeros(2))
        self.angles = gui.add_uplot(
            data=empty,
            series=(
                uplot.Series(label="t [s]"),
                uplot.Series(label="α [°]", stroke="#4670c8", width=2),
                uplot.Series(label="γ [°]", stroke="#28a096", width=2),
                uplot.Series(label="β [°]", stroke="#d7a528", width=2),
            ),
            title="Gimbal angles",
            scales={"x": uplot.Scale(time=False, auto=True)},
            legend=uplot.Legend(show=True),
            height=170,
        )
        self.error = gui.add_uplot(
            data=(np.zeros(2), np.zeros(2)),
            series=(uplot.Series(label="t [s]"), uplot.Series(label="pointing error [°]", stroke="#ff00ff", width=2)),
            title="Pointing error",
            scales={"x": uplot.Scale(time=False, auto=True)},
            legend=uplot.Legend(show=True),
            height=140,
        )
        self._ymax = None

    def update(self, config: Config, t: float) -> None:
        ts, sol = evaluate_window(config, t, WINDOW_S, SAMPLES)
        self.angles.data = (ts, np.asarray(sol.alpha) * DEG, np.asarray(sol.gamma) * DEG, np.asarray(sol.beta) * DEG)
        err = np.asarray(sol.pointing_error) * DEG
        # a y range of at least 0..0.01 degree, so the exact model's rounding noise
        # (~1e-14 degree) plots as the flat zero it is
        top = float(np.max(err)) if err.size else 0.0
        ymax = max(0.01, float(10 ** np.ceil(np.log10(top * 1.05))) if top > 0 else 0.01)
        if ymax / 2 > top * 1.05 and ymax > 0.01:
            ymax /= 2
        if ymax != self._ymax:
            self._ymax = ymax
            self.error.scales = {"x": uplot.Scale(time=False, auto=True), "y": uplot.Scale(auto=False, range=(0, ymax))}
        self.error.data = (ts, err)
