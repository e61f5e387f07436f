"""The viewer in a real headless Chromium (Debian's, driven by Playwright for Python).

One viewer and one page are shared by the module's tests, which run in order:
the page connects and renders while the scenario plays; then the animation is
paused and the controls are moved from the page. Screenshots go to test-artifacts/.

Without /usr/bin/chromium the tests skip, except under CI (env CI set), where
they fail: CI must run them.
"""

from __future__ import annotations

import os
import re
import time

import numpy as np
import pytest

from web_support import (chromium_missing_reason, close_notifications, launch, lime_mask, magenta_mask,
                         open_viewer_page, screenshot, wait_frames, wait_until)

_REASON = chromium_missing_reason()
if _REASON is not None:
    if os.environ.get("CI"):
        pytest.fail(f"browser tests cannot run under CI: {_REASON}", pytrace=False)
    pytest.skip(f"browser tests skipped: {_REASON}", allow_module_level=True)

from playwright.sync_api import sync_playwright  # noqa: E402

import tacan_core as core  # noqa: E402
from tacan_core import frames  # noqa: E402
from web import transforms as tf  # noqa: E402
from web.model import evaluate  # noqa: E402
from web.viewer import start_viewer  # noqa: E402


@pytest.fixture(scope="module")
def viewer():
    v = start_viewer(host="127.0.0.1", port=0, scenario="paper-case-1")
    yield v
    v.stop()


@pytest.fixture(scope="module")
def page(viewer):
    console: list[str] = []
    with sync_playwright() as p:
        browser = launch(p)
        pg = open_viewer_page(browser, viewer.url, console)
        pg.console_lines = console
        yield pg
        browser.close()


def _slider_thumb(page, label: str):
    for_id = page.locator("label", has_text=label).first.get_attribute("for")
    return page.locator(f'[id="{for_id}"] [role="slider"]')


def _pointing_error_text(page) -> float:
    text = page.get_by_text(re.compile(r"pointing error: ")).first.inner_text()
    return float(re.search(r"pointing error: ([-0-9.]+)", text).group(1))


def _grey_mask(img: np.ndarray) -> np.ndarray:
    """Lit or shaded grey pixels (the hull's topsides, superstructure, mast)."""
    i = img.astype(int)
    spread = i.max(axis=-1) - i.min(axis=-1)
    mean = i.mean(axis=-1)
    return (spread < 22) & (mean > 60) & (mean < 240)


def _red_mask(img: np.ndarray) -> np.ndarray:
    """The hull bottom's anti-fouling red, lit or in shade."""
    i = img.astype(int)
    return (i[..., 0] > 50) & (i[..., 0] > 2.0 * i[..., 1]) & (i[..., 0] > 2.0 * i[..., 2])


def test_page_connects_plays_and_webgl_renders(viewer, page):
    assert any("WebGL support: true" in line for line in page.console_lines), page.console_lines[:10]
    assert len(viewer.server.get_clients()) == 1
    # it opens on a scenario already playing
    t0 = viewer.state.snapshot().t
    wait_until(lambda: viewer.state.snapshot().t > t0 + 0.3, timeout=10, what="time to advance")
    assert viewer.state.snapshot().playing
    # freeze a moment with the ship rolled and the rays long, and take the picture
    viewer.pause()
    viewer.set_time(8.8)
    wait_until(lambda: viewer.frame is not None and abs(viewer.frame.t - 8.8) < 1e-9, what="frame at t=8.8")
    page.locator('[data-dock-minimize]').first.dispatch_event("click")
    time.sleep(0.4)
    close_notifications(page)
    wait_frames(page, 4)
    img = screenshot(page, "viewer-paper-case-1")
    # hide the ship (with its mast, gimbal and boresight) and the line of sight: the
    # pixels that change are theirs, and they carry the ship's and the rays' colours
    viewer.scene.node("ship").visible = False
    viewer.scene.line_of_sight.visible = False
    time.sleep(0.4)
    wait_frames(page, 4)
    img2 = screenshot(page, "viewer-ship-and-rays-hidden")
    changed = np.any(np.abs(img.astype(int) - img2.astype(int)) > 25, axis=-1)
    counts = {name: int(np.count_nonzero(fn(img) & changed))
              for name, fn in (("hull grey", _grey_mask), ("bottom red", _red_mask), ("boresight magenta", magenta_mask),
                               ("line-of-sight lime", lime_mask))}
    assert counts["hull grey"] > 800 and counts["bottom red"] > 100, counts
    assert counts["boresight magenta"] > 40 and counts["line-of-sight lime"] > 40, counts
    viewer.scene.node("ship").visible = True
    viewer.scene.line_of_sight.visible = True
    page.locator('[data-dock-minimize]').first.dispatch_event("click")
    page.get_by_text("S offset [m]").first.wait_for(state="visible", timeout=10_000)


def test_mast_slider_moves_server_state_and_platform(viewer, page):
    before = viewer.state.config.mast
    thumb = _slider_thumb(page, "S offset [m]")
    thumb.focus()
    page.keyboard.press("End")     # S to its maximum
    wait_until(lambda: viewer.state.config.mast.offset == 150.0, what="S = 150 on the server")
    mast = viewer.state.config.mast
    assert (mast.bearing, mast.height) == (before.bearing, before.height)
    wait_until(lambda: np.allclose(viewer.scene.node("platform").position, tf.mast_vector(mast), atol=1e-9),
               what="platform node at the new mast top")
    # the scene's chain still ends on the core's true platform centre and boresight
    frame = evaluate(viewer.state.config, viewer.state.snapshot().t)
    chain = [viewer.scene.node(n) for n in tf.CHAIN]
    world = tf.compose([tf.Pose(np.asarray(h.position, float), np.asarray(h.wxyz, float)) for h in chain])
    np.testing.assert_allclose(world[:3, 3], frame.solution.true_platform_centre, atol=1e-9)
    np.testing.assert_allclose(world[:3, 0], frame.solution.boresight, atol=1e-9)
    # H too, with the arrow keys: two steps of 0.5 m down
    thumb = _slider_thumb(page, "H height [m]")
    thumb.focus()
    page.keyboard.press("ArrowLeft")
    page.keyboard.press("ArrowLeft")
    wait_until(lambda: viewer.state.config.mast.height == before.height - 1.0, what="H = 29 on the server")


def test_wave_amplitude_slider_changes_motion_and_ship_attitude(viewer, page):
    q_before = np.asarray(viewer.scene.node("ship").wxyz, float).copy()
    thumb = _slider_thumb(page, "Roll amplitude [°]")
    thumb.focus()
    page.keyboard.press("Home")    # roll amplitude to zero
    wait_until(lambda: viewer.state.config.motion.roll is None, what="no roll on the server")
    cfg = viewer.state.config
    t = viewer.state.snapshot().t
    expected = tf.scene_poses(cfg.mast, core.ship_state(cfg.track, cfg.motion, t),
                              evaluate(cfg, t).solution, cfg.target.at(t)).ship.wxyz
    wait_until(lambda: np.allclose(viewer.scene.node("ship").wxyz, expected, atol=1e-12), what="ship node re-posed")
    assert not np.allclose(q_before, expected, atol=1e-3)
    # the ship now has no roll: the ship node's quaternion is yaw and pitch only
    ship = core.ship_state(cfg.track, cfg.motion, t)
    T1 = frames.ry(float(ship.pitch)) @ frames.rz(float(ship.yaw))
    np.testing.assert_allclose(tf.wxyz_to_matrix(viewer.scene.node("ship").wxyz), T1.T, atol=1e-12)


def test_compensation_toggle_changes_pointing_error_readout(viewer, page):
    wait_until(lambda: _pointing_error_text(page) < 1e-3, what="exact model: zero pointing error shown")
    page.locator("label", has_text="Lever arm").first.dispatch_event("click")
    wait_until(lambda: viewer.state.config.lever_arm is False, what="lever arm off on the server")
    err = wait_until(lambda: _pointing_error_text(page) > 0.01 and _pointing_error_text(page),
                     what="pointing error readout to rise")
    expected = float(np.degrees(viewer.frame.solution.pointing_error))
    assert err == pytest.approx(expected, abs=2e-4)
    screenshot(page, "viewer-lever-arm-off")
    page.locator("label", has_text="Lever arm").first.dispatch_event("click")
    wait_until(lambda: viewer.state.config.lever_arm is True, what="lever arm on again")
    wait_until(lambda: _pointing_error_text(page) < 1e-3, what="pointing error back to zero")


def test_camera_preset_moves_only_this_tabs_camera(viewer, page):
    client = next(iter(viewer.server.get_clients().values()))
    before = np.asarray(client.camera.position, float).copy()
    page.get_by_role("button", name="Close-up on the gimbal").dispatch_event("click")
    f = viewer.frame.poses.platform_centre
    wait_until(lambda: np.linalg.norm(np.asarray(client.camera.position) - f) < 40.0, what="camera near f")
    assert np.linalg.norm(before - f) > 40.0
