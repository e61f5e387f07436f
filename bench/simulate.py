"""Benchmark of the simulation chain: 10^6 samples with sensor, servo, inhibit,
realisation and summary, against ``solve`` alone on the same samples, in the same run.

Goals: the whole chain under 1 s, and at most 2x ``solve`` alone. Also: the stages one by
one, the ideal platform (stencil rates), and the cold start of the numba kernels (a fresh
interpreter, with an empty cache and with the cache filled).

The chain is evaluated at its output samples (``oversampling=1``) by default, as these
goals were stated: with the automatic evaluation rate (``--oversampling 0``) a controller
period is seen at ``simulation.CONTROLLER_SAMPLES`` points, 16 times the samples, and
10^6 output samples exceed ``MAX_SIMULATION_SAMPLES`` unless ``max_samples`` is raised
(the bench raises it to what it asks for).

Usage: ``python bench/simulate.py [--samples N] [--repeat R] [--oversampling K] [--no-cold]``.
"""

from __future__ import annotations

import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np

import tacan_core as core
from tacan_core import Inhibit, Sensor, Servo, simulate, solve
from tacan_core.earth.motion import scene

SC = core.SCENARIOS["frigate-ss5-harmonic"]
RATE_HZ = 100.0
SENSOR = Sensor(latency=0.005, noise=1e-4, update_rate=100.0, seed=1)
SERVO = Servo(natural_frequency=2 * math.pi * 4.0, damping=0.7, rate_limit=math.radians(60),
              acceleration_limit=math.radians(300), travel={"gamma": (-0.6, 0.6),
                                                              "beta": (-0.3, 1.6)})
INHIBIT = Inhibit(off_above=math.radians(0.5), on_below=math.radians(0.2), max_delay=0.1)


#: The clock of the comparisons: CPU time of this process (numpy and numba run on one
#: thread here), which a loaded machine inflates far less than wall time; "--wall" for
#: wall-clock time.
CLOCK = time.process_time


def best(fn, repeat):
    times = []
    for _ in range(repeat):
        t0 = CLOCK()
        fn()
        times.append(CLOCK() - t0)
    return min(times)


def load() -> str:
    try:
        return "load average %.2f %.2f %.2f on %d cores" % (*os.getloadavg(), os.cpu_count())
    except OSError:
        return "load unknown"


COLD = r"""
import time; t0 = time.perf_counter()
import math, tacan_core as core
from tacan_core import servo, Servo, Sensor, Inhibit, simulate
t1 = time.perf_counter(); servo.warm_up(); t2 = time.perf_counter()
sc = core.SCENARIOS["frigate-ss5-harmonic"]
simulate(sc.mast, sc.track, sc.motion, sc.target, 1.0, 100.0, sensor=Sensor(latency=0.005),
         servo=Servo(natural_frequency=25.0), inhibit=Inhibit())
t3 = time.perf_counter()
print(f"{t1 - t0:.3f} {t2 - t1:.3f} {t3 - t2:.3f}")
"""


def cold_start() -> list[tuple[str, list[float]]]:
    """(import, warm_up, first 100-sample simulate) [s] in fresh interpreters."""
    out = []
    with tempfile.TemporaryDirectory() as cache:
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        for label in ("empty cache", "cache filled"):
            text = subprocess.run([sys.executable, "-c", COLD], env=env, check=True,
                                  capture_output=True, text=True).stdout.split()
            out.append((label, [float(x) for x in text]))
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--samples", type=int, default=1_000_000)
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--oversampling", type=int, default=1,
                    help="evaluation samples per output sample (0: automatic)")
    ap.add_argument("--no-cold", action="store_true")
    ap.add_argument("--wall", action="store_true", help="wall-clock instead of CPU time")
    args = ap.parse_args()
    global CLOCK
    if args.wall:
        CLOCK = time.perf_counter
    n = args.samples
    duration = n / RATE_HZ
    print(f"tacan_core {core.__version__}, numpy {np.__version__}, {load()}")
    print(f"N = {n} samples (frigate-ss5-harmonic at {RATE_HZ:g} Hz), oversampling "
          f"{args.oversampling or 'automatic'}; "
          f"{'wall-clock' if args.wall else 'CPU'} time, best of {args.repeat}\n")
    core.servo.warm_up()
    t = np.arange(n) / RATE_HZ
    ship, target = scene(SC.track, SC.motion, SC.target, t)

    oversampling = args.oversampling or None
    limit = n * (args.oversampling or core.simulation.MAX_OVERSAMPLING)

    def chain():
        return simulate(SC.mast, SC.track, SC.motion, SC.target, duration, RATE_HZ,
                        sensor=SENSOR, servo=SERVO, inhibit=INHIBIT,
                        oversampling=oversampling, max_samples=limit)

    res = chain()
    # solve and the chain alternately, so that a change of the machine's load hits both
    pair = {"solve": [], "chain": []}
    for _ in range(args.repeat):
        pair["solve"].append(best(lambda: solve(SC.mast, ship, target), 1))
        pair["chain"].append(best(chain, 1))
    rows = [
        ("solve alone (same samples)", min(pair["solve"])),
        ("chain: sensor+servo+inhibit+realisation+summary", min(pair["chain"])),
        ("ideal platform (stencil rates)", best(lambda: simulate(
            SC.mast, SC.track, SC.motion, SC.target, duration, RATE_HZ), args.repeat)),
        ("  motion stage (scene)", best(lambda: scene(SC.track, SC.motion, SC.target, t),
                                       args.repeat)),
        ("  servo stage (numba)", best(lambda: core.servo.run(
            SERVO, res.commanded, 1 / RATE_HZ, core.servo.start(SERVO, res.commanded[0],
                                                                res.commanded[1], 0.01)),
            args.repeat)),
        ("  realisation stage (numba)", best(lambda: core.realisation.realise(
            SC.mast, ship, target, res.achieved), args.repeat)),
    ]
    width = max(len(r[0]) for r in rows)
    for name, sec in rows:
        print(f"{name:<{width}}  {sec:8.3f} s  {n / sec / 1e6:6.2f} M samples/s")
    ratio = rows[1][1] / rows[0][1]
    pairwise = sorted(c / s_ for c, s_ in zip(pair["chain"], pair["solve"]))
    print(f"\nchain / solve = {ratio:.2f} (best of each; goal <= 2), pairwise median "
          f"{pairwise[len(pairwise) // 2]:.2f} (min {pairwise[0]:.2f}, max {pairwise[-1]:.2f} "
          f"over {len(pairwise)} pairs); chain = {rows[1][1]:.3f} s (goal < 1 s)")
    s = res.summary
    print(f"run: max {math.degrees(s.max_pointing_error):.4f} deg, p99 "
          f"{math.degrees(s.p99_pointing_error):.4f} deg, availability {s.availability:.4f}")
    if not args.no_cold:
        print("\ncold start in a fresh interpreter: import, warm_up, first simulate [s]")
        for label, (imp, warm, first) in cold_start():
            print(f"  {label:<13} {imp:6.3f} {warm:6.3f} {first:6.3f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
