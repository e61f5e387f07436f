"""Geodetic scenarios in the viewer (no browser): the far-target marker and its label,
the plan view, the flat-only controls, and ``tacan view`` on a geodetic preset.

Independent references: the marker's direction against the scene's own target and f;
the label's figures against pymap3d's ``geodetic2aer`` from the antenna's geodetic
position and against the published radio-horizon rule; the plan view's paths against
closed forms (a ship due north from the origin of an azimuthal equidistant map is at
(0, v t)) and against pymap3d's Vincenty inverse from the start.
"""

from __future__ import annotations

import dataclasses
import math
import os
import re
import signal
import subprocess
import sys
import threading
from pathlib import Path

import numpy as np
import pymap3d
import pytest

import tacan_core as core
from web import farfield, geo, planview
from web.model import evaluate
from web.viewer import start_viewer
from web_support import wait_until

ROOT = Path(__file__).resolve().parents[1]
GEODETIC = ("straight-200nmi", "orbit-100nmi", "approach-20nmi")
DEG = 180.0 / math.pi


@pytest.fixture(scope="module")
def viewer():
    v = start_viewer(host="127.0.0.1", port=0, scenario="paper-case-1", autoplay=False, verbose=False, token=None)
    yield v
    v.stop()


def _label_numbers(text: str) -> dict:
    m = re.search(r"far target\s+([-0-9.]+) km\nbrg ([-0-9.]+)°\s+el ([-0-9.]+)°", text)
    assert m, text
    out = {"range_km": float(m.group(1)), "bearing_deg": float(m.group(2)), "elevation_deg": float(m.group(3))}
    app = re.search(r"apparent ([-0-9.]+)°", text)
    if app:
        out["apparent_deg"] = float(app.group(1))
    return out


# --- the far-target marker ----------------------------------------------------------

@pytest.mark.parametrize("name", GEODETIC)
@pytest.mark.parametrize("t", [0.0, 37.3, 250.0])
def test_marker_lies_on_the_core_line_of_sight(name, t):
    cfg = core.get_scenario(name)
    frame = evaluate(cfg, t)
    pos, u = farfield.marker_position(frame.solution)
    f = np.asarray(frame.solution.true_platform_centre, float).reshape(3)
    # on tacan_core's line of sight, to machine precision, at the scene's edge
    los = np.asarray(frame.solution.line_of_sight, float).reshape(3)
    np.testing.assert_allclose((pos - f) / farfield.EXTENT_M, los, rtol=0, atol=4e-16)
    assert np.linalg.norm(pos - f) == pytest.approx(farfield.EXTENT_M, rel=1e-15)
    # and toward the target of the scene itself (independently: target - f)
    d = frame.target - f
    np.testing.assert_allclose(u, d / np.linalg.norm(d), rtol=0, atol=1e-12)


@pytest.mark.parametrize("name", ["orbit-100nmi", "approach-20nmi", "straight-200nmi"])
def test_label_figures_equal_sight_and_pymap3d(name):
    cfg = core.get_scenario(name)
    t = 12.5
    frame = evaluate(cfg, t)
    s = farfield.sight_of(cfg, t, frame.solution)
    got = _label_numbers(farfield.far_label(s, cfg.track.refraction))
    # the label's figures are sight's, rounded to the digits shown
    assert got["range_km"] == pytest.approx(float(s.range) / 1000, abs=0.0051)
    assert got["bearing_deg"] == pytest.approx(float(s.azimuth) * DEG, abs=0.051)
    assert got["elevation_deg"] == pytest.approx(float(s.elevation) * DEG, abs=0.0051)
    # independently: pymap3d from the antenna's geodetic position (f in the tangent frame
    # at the ship's reference point) to the target's
    lat, lon, h, _ = cfg.track.geodetic(t)
    f = np.asarray(frame.solution.true_platform_centre, float).reshape(3)
    flat, flon, fh = pymap3d.ned2geodetic(*f, float(lat), float(lon), float(h), deg=False)
    tlat, tlon, th = cfg.target.geodetic(np.array(t), cfg.track)
    az, el, rng = pymap3d.geodetic2aer(float(tlat), float(tlon), float(th), flat, flon, fh, deg=False)
    assert got["range_km"] == pytest.approx(rng / 1000, abs=0.0051)
    assert got["bearing_deg"] == pytest.approx(az * DEG, abs=0.051)
    assert got["elevation_deg"] == pytest.approx(el * DEG, abs=0.0051)
    if cfg.track.refraction == "4/3":   # the apparent elevation: r / (8 R) above the true one near 0°
        assert got["apparent_deg"] - got["elevation_deg"] == pytest.approx(rng / (8 * 6.371e6) * DEG, rel=0.05)
    else:
        assert "apparent_deg" not in got
    assert "BELOW" not in farfield.far_label(s, cfg.track.refraction)


def _low_airliner():
    """straight-200nmi with the airliner at 1 000 m: 370 km away, beyond the radio horizon
    of a 25 m antenna (4.12 (√25 + √1000) km = 151 km, the published rule)."""
    sc = core.get_scenario("straight-200nmi")
    return dataclasses.replace(sc, target=dataclasses.replace(sc.target, height=1000.0))


def test_a_target_below_the_horizon_is_labelled_so():
    cfg = _low_airliner()
    frame = evaluate(cfg, 0.0)
    s = farfield.sight_of(cfg, 0.0, frame.solution)
    assert float(s.range) > 2 * 4.12e3 * (math.sqrt(25.0) + math.sqrt(1000.0))
    text = farfield.far_label(s, "4/3")
    assert "BELOW THE RADIO HORIZON" in text
    under_km = float(re.search(r"ray ([-0-9.]+) km under", text).group(1))
    assert under_km == pytest.approx(-float(s.clearance) / 1000, abs=0.0051) and under_km > 0
    assert "BELOW THE HORIZON" in farfield.far_label(s, "none")


def test_viewer_shows_marker_for_far_and_aircraft_for_near_targets(viewer):
    try:
        viewer.controls.scenario.value = "straight-200nmi"
        frame = viewer.render_now(force_side_panels=True)
        ff = viewer.farfield
        assert ff.far and ff.node.visible and not viewer.scene.target.visible
        np.testing.assert_allclose(ff.node.position, farfield.marker_position(frame.solution)[0], atol=1e-9)
        assert ff.label.text == ff.text and viewer.controls.far_text.visible
        assert _label_numbers(ff.text) == _label_numbers(
            farfield.far_label(farfield.sight_of(viewer.state.config, frame.t, frame.solution), "4/3"))
        assert ff.sphere.visible and not ff.sphere_below.visible
        # below the horizon: the other colour, and said
        viewer.state.update(target=_low_airliner().target)
        viewer.render_now(force_side_panels=True)
        assert ff.sphere_below.visible and not ff.sphere.visible
        assert "BELOW THE RADIO HORIZON" in ff.text and "violet" in viewer.controls.far_text.content
        # the approach comes within the scene's extent: the aircraft again, no marker
        viewer.controls.scenario.value = "approach-20nmi"
        viewer.set_time(480.0)
        frame = viewer.render_now(force_side_panels=True)
        assert frame.poses.range < farfield.EXTENT_M
        assert not ff.far and not ff.node.visible and viewer.scene.target.visible
        assert not viewer.controls.far_text.visible
        # the aircraft icon's heading is its motion seen from the ship: ahead, closing in
        # along the 180° radial while the ship sails north (ground track due north)
        heading = geo.target_heading_at(viewer.state.config, 480.0)
        assert math.cos(heading) > 0.999
    finally:
        viewer.controls.scenario.value = "paper-case-1"
    frame = viewer.render_now(force_side_panels=True)
    assert not viewer.farfield.far and viewer.scene.target.visible and viewer.errors == 0


def test_a_flat_far_target_gets_the_marker_too(viewer):
    try:
        viewer.controls.target_pos.value = (200_000.0, 50_000.0, -9_000.0)
        frame = viewer.render_now(force_side_panels=True)
        assert viewer.farfield.far
        got = _label_numbers(viewer.farfield.text)
        d = np.array([200_000.0, 50_000.0, -9_000.0]) - np.asarray(frame.solution.true_platform_centre).reshape(3)
        assert got["range_km"] == pytest.approx(np.linalg.norm(d) / 1000, abs=0.0051)
        assert got["bearing_deg"] == pytest.approx(math.degrees(math.atan2(d[1], d[0])), abs=0.051)
        assert got["elevation_deg"] == pytest.approx(math.degrees(math.atan2(-d[2], math.hypot(d[0], d[1]))),
                                                     abs=0.0051)
    finally:
        viewer.controls.scenario.value = "paper-case-1"


# --- the plan view ------------------------------------------------------------------

@pytest.mark.parametrize("name", GEODETIC)
def test_plan_paths_are_the_core_positions_on_the_start_map(name):
    cfg = core.get_scenario(name)
    paths = planview.plan_paths(cfg)
    assert paths.t.shape == (planview.PATH_SAMPLES,) and paths.t[-1] == cfg.duration
    # the ship sails due north from the map's origin: (0, v t) exactly (a meridian)
    np.testing.assert_allclose(paths.ship[:, 1], cfg.track.speed * paths.t, rtol=1e-9, atol=1e-6)
    np.testing.assert_allclose(paths.ship[:, 0], 0.0, atol=1e-6)
    # the aircraft: distance and azimuth from the start (pymap3d's Vincenty inverse) of
    # the core's geodetic positions
    lat0, lon0, _ = cfg.track.origin
    tlat, tlon, _ = cfg.target.geodetic(paths.t, cfg.track)
    s, az = pymap3d.vincenty.vdist(np.full(paths.t.shape, lat0), np.full(paths.t.shape, lon0), tlat, tlon, deg=False)
    np.testing.assert_allclose(paths.target[:, 0], s * np.sin(az), rtol=1e-9, atol=1e-4)
    np.testing.assert_allclose(paths.target[:, 1], s * np.cos(az), rtol=1e-9, atol=1e-4)


def test_plan_paths_of_a_flat_scenario_are_its_ned_plane():
    cfg = core.get_scenario("frigate-ss5")
    paths = planview.plan_paths(cfg)
    v, x0 = cfg.track.speed, np.asarray(cfg.track.position)
    np.testing.assert_allclose(paths.ship, np.stack([0 * paths.t, v * paths.t], axis=-1), atol=1e-9)
    pos, vel = np.asarray(cfg.target.position), np.asarray(cfg.target.velocity)
    expected = pos[None] + vel[None] * paths.t[:, None] - x0[None]
    np.testing.assert_allclose(paths.target, expected[:, [1, 0]], atol=1e-9)
    # the airliner's start in straight-200nmi: 200 nmi due east of the ship's start
    start = planview.plan_points(core.get_scenario("straight-200nmi"), 0.0)[1]
    np.testing.assert_allclose(start, [200 * 1852.0, 0.0], atol=1e-3)


def test_plan_view_svg_draws_both_paths_and_the_current_positions():
    cfg = core.get_scenario("orbit-100nmi")
    paths = planview.plan_paths(cfg)
    ship, target = planview.plan_points(cfg, 100.0)
    svg = planview.render_svg(paths, ship, target)
    for ident in ("plan-ship-track", "plan-target-path"):
        pts = re.search(rf'id="{ident}" points="([^"]+)"', svg).group(1).split()
        assert len(pts) == planview.PATH_SAMPLES
    now = re.search(r'id="plan-target-now"[^>]*data-east-km="([-0-9.]+)" data-north-km="([-0-9.]+)"', svg)
    np.testing.assert_allclose([float(now.group(1)), float(now.group(2))], target / 1000, atol=1e-6)
    # north up, east right: the drawn point of the target is where its km put it, on one scale
    xy = [tuple(map(float, p.split(","))) for p in
          re.search(r'id="plan-target-path" points="([^"]+)"', svg).group(1).split()]
    (x0, y0), (x1, y1) = xy[0], xy[-1]
    d_km = (paths.target[-1] - paths.target[0]) / 1000
    assert np.sign(x1 - x0) == np.sign(d_km[0]) and np.sign(y0 - y1) == np.sign(d_km[1])
    assert (x1 - x0) / d_km[0] == pytest.approx((y0 - y1) / d_km[1], rel=0.02)


def test_plan_paths_once_per_change_markers_at_a_low_rate(viewer, monkeypatch):
    clock = [1000.0]
    monkeypatch.setattr(planview.time, "monotonic", lambda: clock[0])
    calls = []
    real = planview.plan_paths
    monkeypatch.setattr(planview, "plan_paths", lambda cfg, *a, **k: calls.append(cfg.name) or real(cfg, *a, **k))
    pv = planview.PlanView(viewer.server.gui)
    cfg = core.get_scenario("straight-200nmi")
    pv.update(cfg, 0.0)
    content0 = pv.html.content
    for k in range(30):                   # frames within one plan period: no new paths, no redraw
        pv.update(cfg, 0.1 * k)
    assert calls == ["straight-200nmi"] and pv.html.content == content0 and pv.updates == 1
    clock[0] += 1.0 / planview.PLAN_HZ    # the next period: the markers move, the paths stay
    pv.update(cfg, 60.0)
    assert calls == ["straight-200nmi"] and pv.updates == 2 and pv.html.content != content0
    pv.update(dataclasses.replace(cfg, lever_arm=False), 60.0)   # a change that moves no path
    assert calls == ["straight-200nmi"]
    pv.update(dataclasses.replace(cfg, duration=100.0), 60.0)    # one that does: at once
    assert calls == ["straight-200nmi"] * 2 and pv.updates == 3
    pv.html.remove()


# --- the controls -------------------------------------------------------------------

def test_flat_only_controls_are_disabled_for_a_geodetic_scenario(viewer):
    c = viewer.controls
    assert "straight-200nmi" in c.scenario.options and "paper-case-1" in c.scenario.options
    try:
        c.scenario.value = "orbit-100nmi"
        sc = core.get_scenario("orbit-100nmi")
        assert all(h.disabled for h in (c.K, c.ship_speed, c.turn_rate, c.translation))
        assert not c.target_pos.visible and not c.target_vel.visible and c.geo.note.visible
        assert "Orbit" in c.geo.note.content and "radius 20 km" in c.geo.note.content
        # the sliders show the geodetic track's course and speed
        assert c.K.value == pytest.approx(0.0) and c.ship_speed.value == pytest.approx(sc.track.speed)
        # a server-side move of a disabled slider changes nothing
        c.K.value = 90.0
        assert viewer.state.config.track == sc.track
        frame = viewer.render_now(force_side_panels=True)
        assert math.isfinite(frame.poses.pointing_error) and viewer.errors == 0
        # other controls still work on a geodetic scenario
        c.S.value = 20.0
        assert viewer.state.config.mast.offset == 20.0
    finally:
        c.scenario.value = "paper-case-1"
    assert not any(h.disabled for h in (c.K, c.ship_speed, c.turn_rate, c.translation, c.target_pos))
    assert c.target_pos.visible and c.target_vel.visible and not c.geo.note.visible


def test_flat_only_validators_refuse_while_geodetic_and_check_otherwise(viewer):
    from test_web_access import Attacker

    a = Attacker(f"ws://127.0.0.1:{viewer.port}").join()
    try:
        wait_until(lambda: len(viewer.server.get_clients()) >= 1, what="the socket counts as a client")
        k = a.uuid_of("K heading [°]")
        viewer.controls.scenario.value = "straight-200nmi"
        track = viewer.state.config.track
        rejected = viewer.firewall.rejected
        a.send_update(k, {"value": 45.0})
        wait_until(lambda: viewer.firewall.rejected == rejected + 1, what="the update refused")
        assert viewer.state.config.track == track
        viewer.controls.scenario.value = "paper-case-1"
        a.send_update(k, {"value": 1e6})               # the slider's own validator still runs
        wait_until(lambda: viewer.firewall.rejected == rejected + 2, what="the out-of-range update refused")
        a.send_update(k, {"value": 45.0})
        wait_until(lambda: viewer.state.config.track.heading == pytest.approx(math.radians(45.0)),
                   what="a valid heading applied to the flat scenario")
    finally:
        a.close()
        viewer.controls.scenario.value = "paper-case-1"


def test_read_only_viewer_keeps_flat_controls_disabled():
    v = start_viewer(host="0.0.0.0", port=0, scenario="straight-200nmi", autoplay=False, token=None)
    try:
        assert v.readonly and v.controls.K.disabled
        v.controls.scenario.value = "paper-case-1"
        assert v.controls.K.disabled and v.controls.target_pos.disabled
    finally:
        v.stop()


# --- tacan view --scenario <geodetic> ------------------------------------------------

def test_tacan_view_starts_on_a_geodetic_preset():
    import httpx
    from server_support import ctrl_c_as_in_a_terminal, free_port

    port = free_port()
    env = {k: v for k, v in os.environ.items() if k != "TACAN_API_TOKEN"}
    env["PYTHONPATH"] = str(ROOT)
    env["PYTHONFAULTHANDLER"] = "1"                    # a stack dump on SIGABRT (below)
    proc = subprocess.Popen([sys.executable, "-m", "tacan_cli", "view", "--scenario", "straight-200nmi",
                             "--host", "127.0.0.1", "--viewer-port", str(port)], cwd=ROOT, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, start_new_session=True,
                            preexec_fn=ctrl_c_as_in_a_terminal)
    lines: list[str] = []
    reader = threading.Thread(target=lambda: lines.extend(proc.stdout), daemon=True)
    reader.start()
    try:
        line = wait_until(lambda: next((x for x in lines if x.startswith("tacan viewer:")), None)
                          or (proc.poll() is not None and "exited"), timeout=120, what="the viewer's console line")
        assert line != "exited", "".join(lines)
        assert f"http://127.0.0.1:{port}" in line and "scenario straight-200nmi" in line
        assert httpx.get(f"http://127.0.0.1:{port}/", timeout=10).status_code == 200
        proc.send_signal(signal.SIGINT)                 # Ctrl-C: the viewer stops, exit status 0
        try:
            status = proc.wait(timeout=120)             # the same bound as the start (a loaded machine)
        except subprocess.TimeoutExpired:
            # still running: SIGABRT makes faulthandler write every thread's stack, so that the
            # failure says where the viewer hung
            proc.send_signal(signal.SIGABRT)
            proc.wait(30)
            reader.join(10)                             # the output's end: every line read
            raise AssertionError("the viewer did not stop within 120 s of SIGINT:\n" + "".join(lines))
        assert status == 0, "".join(lines)
        assert not any("model error" in x or "Traceback" in x for x in lines), "".join(lines)
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait()
