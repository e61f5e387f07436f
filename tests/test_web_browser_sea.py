"""The irregular sea in a real headless Chromium: the rendered sea changes with Hs.

One viewer (frigate-ss5 on the box frigate, paused at t = 20 s) and one page. From the page, Hs is set to
0 (the slider's Home key: a flat sea), then typed into the slider's number box (1.5 m,
then 6 m). After each change the test waits for the server's state, for a frame rendered
with it, and for the page to stop changing (two screenshots alike), never for a time.
The ship, the rays, the target and the geographic axes are hidden (they move with the
sea), so what changes on screen is the sea: the pixels over the sea move away from the
flat sea's more for 6 m than for 1.5 m, and their shading spreads. On the server, the
mesh's heights scale with Hs.

Without /usr/bin/chromium the tests skip, except under CI (env CI set), where they fail.
"""

from __future__ import annotations


import numpy as np
import pytest

from web_support import (close_notifications, dock, running_viewer, screenshot, settled_screenshot, wait_until,
                         require_chromium)
from web_support import browser, page  # noqa: F401  (the module's shared fixtures)

require_chromium()

from tacan_core import waves  # noqa: E402

T_S = 20.0


@pytest.fixture(scope="module")
def viewer():
    with running_viewer(scenario="frigate-ss5", autoplay=False) as v:
        # a linear vessel: the computed frigate's roll damping depends on Hs, and with it the
        # bins its component frequencies are drawn in (so its sea is not a scaled copy)
        v.controls.sea.vessel.value = "frigate-box"
        wait_until(lambda: isinstance(v.state.config.motion, waves.IrregularMotion)
                   and v.state.config.motion.vessel.name == "frigate-box", what="the box frigate on the server")
        v.set_time(T_S)
        yield v


def _slider_box(page, label: str):
    """The slider labelled ``label`` and the number box beside it."""
    for_id = page.locator("label", has_text=label).first.get_attribute("for")
    slider = page.locator(f'[id="{for_id}"]')
    return slider.locator('[role="slider"]'), slider.locator("xpath=..").locator('input:not([type="hidden"])').first


def _sea_mask(img: np.ndarray) -> np.ndarray:
    """Pixels of the sea's blue (lit or in shade), below the sky, clear of the gizmo."""
    i = img.astype(int)
    mask = (i[..., 2] > i[..., 0] + 30) & (i[..., 2] > 80)
    mask[-100:, :100] = False      # viser's orientation gizmo
    mask[:70, 380:] = False        # the folded GUI panel's title bar
    return mask


def _set_hs(viewer, page, hs: float, how: str) -> None:
    dock(page, minimized=False, probe="Hs [m]")
    thumb, box = _slider_box(page, "Hs [m]")
    if how == "home":
        thumb.focus()
        page.keyboard.press("Home")
    else:
        box.fill(f"{hs:g}")
        box.press("Tab")
    wait_until(lambda: isinstance(viewer.state.config.motion, waves.IrregularMotion)
               and viewer.state.config.motion.spectrum.hs == hs, what=f"Hs = {hs} on the server")
    wait_until(lambda: viewer.rendered_config.motion is viewer.state.config.motion
               and viewer.sea_surface.t == T_S, what=f"a frame rendered with Hs = {hs}")
    dock(page, minimized=True, probe="Hs [m]")
    close_notifications(page)


def test_the_rendered_sea_changes_with_hs(viewer, page):
    # the ship, rays, target and axes move with the sea: hide them, so that the sea alone changes
    for handle in (viewer.scene.node("ship"), viewer.scene.line_of_sight, viewer.scene.target,
                   viewer.scene.geo_axes):
        handle.visible = False
    pictures, heights = {}, {}

    def figures(mask):
        """Over ``mask``: each picture's departure from the flat sea's pixels, and the
        spread of its shading (the mean gradient of its luminance)."""
        def departure(img):
            return float(np.abs(img.astype(int) - pictures[0.0].astype(int)).sum(axis=-1)[mask].mean())

        def spread(img):
            lum = img.astype(float).mean(axis=-1)
            gy, gx = np.gradient(lum)
            return float(np.hypot(gx, gy)[mask].mean())

        return {hs: (departure(img), spread(img)) for hs, img in pictures.items()}

    def shown(hs):
        """Whether the page shows the whole ``hs`` sea against the lower ones, and the figures,
        over the pixels that are sea in both the flat picture and this one."""
        mask = _sea_mask(pictures[0.0]) & _sea_mask(pictures[hs])
        f = figures(mask)
        (d, s), (_, s0) = f[hs], f[0.0]
        if hs == 1.5:
            return d > 0.2 and s > s0, f
        d15, s15 = f[1.5]
        return (d15 > 0.2 and d > 2.0 * d15 and s > s15 > s0 and s > 1.1 * s0
                and mask.sum() > 50_000), f

    for hs, how in ((0.0, "home"), (1.5, "type"), (6.0, "type")):
        _set_hs(viewer, page, hs, how)
        with viewer.holding_frame():
            heights[hs] = viewer.sea_surface.heights.copy()
            z = np.asarray(viewer.sea_surface.mesh.vertices, float)[: heights[hs].size, 2].copy()
            origin = viewer.sea_surface.origin.copy()
        np.testing.assert_allclose(z, -heights[hs].ravel(), atol=1e-4)   # what the page was sent
        pictures[hs] = settled_screenshot(page, f"sea-hs-{hs:g}", timeout=60)
        heights[hs, "origin"] = origin
        if hs == 0.0:
            continue
        # A settled page can still hold a frame from before the new mesh had arrived over the
        # websocket, or one drawn while it arrived (its departure already large, its ripples
        # not yet all drawn): wait for the page to show the whole of this sea (a state: both
        # its departure and its spread), bounded by the timeout.
        last = {}

        def shows_this_sea():
            pictures[hs] = screenshot(page, f"sea-hs-{hs:g}")
            ok, last["figures"] = shown(hs)
            return ok

        try:
            wait_until(shows_this_sea, timeout=60)
        except TimeoutError:
            raise AssertionError(f"the {hs:g} m sea not shown on the page within 60 s; the last (departure, "
                                 f"spread) by Hs: {last.get('figures')}") from None
    # the server: a flat sea at Hs 0; heights proportional to Hs at the same instant and place
    assert np.all(heights[0.0] == 0.0)
    np.testing.assert_array_equal(heights[1.5, "origin"], heights[6.0, "origin"])
    np.testing.assert_allclose(heights[6.0], 4.0 * heights[1.5], atol=1e-6 * np.abs(heights[6.0]).max())
    assert heights[6.0].std() > 1.0
    # the page (waited for above, stated here): over the sea, the pictures depart from the
    # flat sea's, and more for 6 m; their shading spreads more with Hs
    _, f = shown(6.0)
    (_, s0), (d15, s15), (d6, s6) = f[0.0], f[1.5], f[6.0]
    print("departure", d15, d6, "spread", s0, s15, s6)   # shown if the test fails
    # (measured on the box frigate's scene, headless swiftshader 800x600: departure 0.49 and
    # 1.7-1.9; spread 0.43, 0.44, 0.49-0.51; the 6 m spread was 0.63 on an earlier scene, for
    # which a factor 1.2 over the flat sea's was set)
    assert d15 > 0.2 and d6 > 2.0 * d15, (d15, d6)
    assert s6 > s15 > s0 and s6 > 1.1 * s0, (s0, s15, s6)
