"""Viewer load: scene updates per second and server CPU while animating, one headless client.

The viewer runs in a child process (so its CPU is measured alone, from
/proc/<pid>/stat); one headless Debian chromium (Playwright) opens the page and
stays connected while the scenario plays. Reported:

- server frames/s: frames the animation loop evaluated and pushed (one sample of the
  computed series + ~12 node updates each), counted in the child;
- client batches/s: message batches the page received per second. viser's page
  reads its websocket in a Web Worker (out of Playwright's sight), so the bench
  counts the worker's messages to the page, one per websocket message; viser
  sends a frame's updates, made inside ``server.atomic()``, together;
- server CPU: the child's user+system CPU time over the window, in % of one core;
- sea meshes/s: for an irregular sea (``frigate-ss5``, the opening scene, web/sea.py), how
  many times per second the wave-field mesh was recomputed and sent (one per frame);
- series: the time the viewer took to compute the opening configuration's series
  (``tacan_core.simulate``, web/model.py) and its samples; with ``--recompute-every S``
  the child changes the servo's bandwidth every S seconds while the page plays (a
  control change: the series is recomputed in the background), and the recomputes'
  times are reported beside the frames/s they left;
- plan-view redraws/s and whether the far-target marker shows (a geodetic preset such as
  ``straight-200nmi``: the target 370 km away is drawn as the direction marker).

    python bench/viewer_load.py [--seconds 20] [--scenario frigate-ss5] [--platform heavy-tacan]
                                [--recompute-every 2] [--json out.json]

Without ``--scenario`` the viewer opens on its opening scene (web.model.DEFAULT_SCENARIO
with DEFAULT_PLATFORM).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests"))


COUNT_WORKER_MESSAGES = """
window.__workerMessages = 0;
const _Worker = window.Worker;
window.Worker = class extends _Worker {
  constructor(...args) {
    super(...args);
    this.addEventListener("message", () => { window.__workerMessages += 1; });
  }
};
"""


def child(scenario: str | None, platform: str | None, recompute_every: float) -> None:
    import dataclasses
    import math

    from web.viewer import start_viewer

    v = start_viewer(host="127.0.0.1", port=0, scenario=scenario, platform=platform, verbose=False)
    series = v.series.get(v.state.config)
    meshes = [0]
    update = v.sea_surface.update

    def counted(config, frame):   # count the sea meshes sent (web/sea.py)
        sent = update(config, frame)
        meshes[0] += bool(sent)
        return sent

    v.sea_surface.update = counted
    print(f"PORT {v.port}", flush=True)
    print(f"SERIES {series.compute_s:.4f} {series.result.t.size}", flush=True)
    next_change, k = time.monotonic() + recompute_every, 0
    while True:
        time.sleep(0.5)
        print(f"FRAMES {time.monotonic():.4f} {v.frames_rendered} {v.errors} {meshes[0]}", flush=True)
        # the plan view's redraws and whether the far-target marker shows (web.planview, web.farfield)
        print(f"GEO {v.controls.planview.updates} {int(bool(v.farfield.far))}", flush=True)
        servo = v.state.config.servo
        if recompute_every and servo is not None and time.monotonic() >= next_change:
            k += 1
            cfg = v.state.update(servo=dataclasses.replace(servo, natural_frequency=2 * math.pi * (1.0 + k % 2)))
            next_change = time.monotonic() + recompute_every
            print(f"RECOMPUTE {v.series.get(cfg).compute_s:.4f}", flush=True)


def _cpu_seconds(pid: int) -> float:
    with open(f"/proc/{pid}/stat") as fh:
        fields = fh.read().rsplit(")", 1)[1].split()
    ticks = os.sysconf("SC_CLK_TCK")
    return (int(fields[11]) + int(fields[12])) / ticks   # utime, stime


def _rate(samples) -> float:
    if len(samples) < 2 or samples[-1][0] == samples[0][0]:
        return 0.0
    return (samples[-1][1] - samples[0][1]) / (samples[-1][0] - samples[0][0])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--warmup", type=float, default=6.0)
    ap.add_argument("--scenario", default=None, help="default: the viewer's opening scene")
    ap.add_argument("--platform", default=None, help="platform preset to apply (tacan_core.PLATFORMS)")
    ap.add_argument("--recompute-every", type=float, default=0.0,
                    help="change the servo bandwidth every this many seconds (0: never)")
    ap.add_argument("--browser-nice", type=int, default=0,
                    help="run chromium at this nice level (19: the browser's software rendering no longer "
                         "starves the viewer on a small machine, as a GPU-rendered browser would not)")
    ap.add_argument("--json", help="write the figures here")
    ap.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    args = ap.parse_args()
    if args.child:
        child(args.scenario, args.platform, args.recompute_every)
        return

    import threading

    from playwright.sync_api import sync_playwright
    from web_support import chromium_missing_reason, launch

    reason = chromium_missing_reason()
    if reason:
        sys.exit(f"viewer_load: {reason}")
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    cmd = [sys.executable, __file__, "--child", "--recompute-every", str(args.recompute_every)]
    cmd += [] if args.scenario is None else ["--scenario", args.scenario]
    cmd += [] if args.platform is None else ["--platform", args.platform]
    proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True, env=env, cwd=ROOT)
    frames: list[tuple[float, int, int, int]] = []
    recomputes: list[tuple[float, float]] = []
    port = series = None
    for line in proc.stdout:
        if line.startswith("PORT"):
            port = int(line.split()[1])
        elif line.startswith("SERIES"):
            series = (float(line.split()[1]), int(line.split()[2]))
            break
    if port is None or series is None:
        sys.exit("viewer_load: the viewer did not start")

    geo: list[tuple[float, int, int]] = []

    def reader():
        for line in proc.stdout:
            if line.startswith("GEO"):
                _, n, far = line.split()
                geo.append((time.monotonic(), int(n), int(far)))
            if line.startswith("FRAMES"):
                _, t, n, e, m = line.split()
                frames.append((float(t), int(n), int(e), int(m)))
            elif line.startswith("RECOMPUTE"):
                recomputes.append((time.monotonic(), float(line.split()[1])))

    threading.Thread(target=reader, daemon=True).start()
    try:
        with sync_playwright() as p:
            if args.browser_nice:
                import tempfile

                import web_support

                wrapper = Path(tempfile.mkdtemp()) / "chromium"
                wrapper.write_text(f'#!/bin/sh\nexec nice -n {args.browser_nice} {web_support.CHROMIUM} "$@"\n')
                wrapper.chmod(0o755)
                browser = p.chromium.launch(executable_path=str(wrapper), args=web_support.CHROMIUM_ARGS)
            else:
                browser = launch(p)
            page = browser.new_page(viewport={"width": 800, "height": 600})
            page.add_init_script(COUNT_WORKER_MESSAGES)
            page.goto(f"http://127.0.0.1:{port}")
            page.get_by_text("Scenario & playback").first.wait_for(timeout=60_000)
            time.sleep(args.warmup)   # past the first-load burst
            t0, c0, f0 = time.monotonic(), _cpu_seconds(proc.pid), len(frames)
            m0 = page.evaluate("window.__workerMessages")
            time.sleep(args.seconds)
            t1, c1 = time.monotonic(), _cpu_seconds(proc.pid)
            m1 = page.evaluate("window.__workerMessages")
            browser.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    window = [f for f in frames[f0:] if t0 <= f[0] <= t1] or frames[-2:]
    server_fps = (window[-1][1] - window[0][1]) / (window[-1][0] - window[0][0])
    during = [s for t, s in recomputes if t0 <= t <= t1]
    result = {
        "scenario": args.scenario or "(opening scene)",
        "platform": args.platform,
        "series_compute_s": round(series[0], 4),
        "series_samples": series[1],
        "recomputes_in_window": len(during),
        "recompute_s_max": round(max(during), 4) if during else None,
        "recompute_s_median": round(sorted(during)[len(during) // 2], 4) if during else None,
        "seconds": round(t1 - t0, 2),
        "server_frames_per_s": round(server_fps, 2),
        "sea_meshes_per_s": round((window[-1][3] - window[0][3]) / (window[-1][0] - window[0][0]), 2),
        "client_batches_per_s": round((m1 - m0) / (t1 - t0), 2),
        "server_cpu_percent_of_one_core": round(100.0 * (c1 - c0) / (t1 - t0), 1),
        "frame_errors": window[-1][2],
        "plan_view_redraws_per_s": round(_rate([g for g in geo if t0 <= g[0] <= t1] or geo[-2:]), 2),
        "far_target_marker": bool(geo and geo[-1][2]),
        "browser_nice": args.browser_nice,
        "load_average_1min_after": round(os.getloadavg()[0], 2),
        "cpus": os.cpu_count(),
        "python": sys.version.split()[0],
    }
    print(json.dumps(result, indent=2))
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2) + "\n")


if __name__ == "__main__":
    main()
