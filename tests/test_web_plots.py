"""The viewer's charts (no browser): α plotted without ±180° jumps, the error axis' top."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tacan_core as core
from web import plots
from web.model import compute_series


@pytest.mark.parametrize("t_end", [10.0, 25.0, 50.0])
def test_alpha_chart_is_continuous_where_alpha_wraps(t_end):
    """frigate-ss5-helo: the helicopter astern puts α at ±180°; the wrapped series jumps
    by ~360° (checked, so this case exercises the unwrap), the plotted one does not."""
    series = compute_series(core.get_scenario("frigate-ss5-helo"))
    alpha = series.result.achieved[series.window(t_end, plots.WINDOW_S), 0]   # what the chart plots
    wrapped = np.degrees(alpha)
    assert np.max(np.abs(np.diff(wrapped))) > 300.0
    shown = plots.continuous_deg(alpha)
    assert np.max(np.abs(np.diff(shown))) < 10.0
    # the same angles, whole turns apart, and the last one is what the readout shows
    turns = (shown - wrapped) / 360.0
    np.testing.assert_allclose(turns, np.round(turns), atol=1e-9)
    assert shown[-1] == pytest.approx(wrapped[-1], abs=1e-9)
    assert np.ptp(shown) < 60.0      # the axis no longer spans ±200°


def test_continuous_deg_leaves_a_smooth_series_alone():
    a = np.linspace(-1.0, 1.0, 50)
    np.testing.assert_allclose(plots.continuous_deg(a), np.degrees(a), atol=1e-12)


@pytest.mark.parametrize("peak, top", [(0.0, 0.01), (1e-14, 0.01), (0.012, 0.02), (0.02, 0.02), (0.03, 0.05),
                                       (0.7, 1.0), (6.4, 10.0), (11.0, 20.0), (float("nan"), 0.01)])
def test_error_axis_top_is_a_round_number_at_or_above_the_peak(peak, top):
    got = plots.error_axis_top(np.array([0.0, peak]))
    assert got == pytest.approx(top)
    if math.isfinite(peak):
        assert got >= peak


def test_charts_leave_room_above_the_top_tick():
    """uPlot centres a tick label on its line: at the top edge half of it is clipped."""
    assert plots.CHART_PADDING[0] >= 10
