"""The viewer on a geodetic preset: docs/img/viewer-geodetic.png.

Run: ``python docs/plots/viewer_geodetic.py`` (needs Debian's chromium and Playwright).
``straight-200nmi`` at t = 150 s, paused, the camera turned toward the aircraft 376 km
away: the orange far-target marker and its label at the scene's edge, the plan view and
the panel's far-target text; the GUI's Readouts, Camera and Compensation folders folded.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
OUT = ROOT / "docs" / "img" / "viewer-geodetic.png"


def main() -> None:
    from playwright.sync_api import sync_playwright

    from web import farfield
    from web.viewer import start_viewer
    from web_support import close_notifications, launch, wait_frames, wait_until

    v = start_viewer(host="127.0.0.1", port=0, scenario="straight-200nmi", verbose=False, token=None,
                     autoplay=False)
    try:
        with sync_playwright() as p:
            browser = launch(p)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.goto(v.url)
            page.get_by_text("Scenario & playback").first.wait_for(timeout=60_000)
            v.set_time(150.0)
            page.get_by_text(re.compile(r"t =\s+150\.00 s")).first.wait_for(timeout=60_000)
            for name in ("Readouts", "Camera (this tab)", "Compensation"):
                page.get_by_text(name, exact=True).first.click()
            client_id = next(iter(v.server.get_clients()))
            v.cameras.request(client_id, None)          # stop following: the camera is ours
            with v.holding_frame() as (frame, _cfg):
                _marker, u = farfield.marker_position(frame.solution)
                f = np.asarray(frame.solution.true_platform_centre, float).reshape(3)
            ahead = np.array([u[0], u[1], 0.0]) / np.hypot(u[0], u[1])
            left = np.array([-ahead[1], ahead[0], 0.0])
            eye = f - 300.0 * ahead + 140.0 * left + np.array([0.0, 0.0, -70.0])
            client = v.server.get_clients()[client_id]
            client.camera.position = eye
            client.camera.look_at = f + 1500.0 * ahead + 700.0 * left + np.array([0.0, 0.0, -150.0])
            wait_until(lambda: np.linalg.norm(np.asarray(client.camera.position) - eye) < 1.0, what="the camera")
            close_notifications(page)
            page.get_by_text("Scenario & playback").first.scroll_into_view_if_needed()
            wait_frames(page, 5)
            page.screenshot(path=str(OUT))
            browser.close()
    finally:
        v.stop()
    print(f"wrote {OUT}", file=sys.stderr)


if __name__ == "__main__":
    main()
