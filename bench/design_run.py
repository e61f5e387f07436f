"""A design run against one ``solve`` of its samples, and what a run costs.

    python bench/design_run.py                 # the ratios, stage by stage, the cost model
    python bench/design_run.py --quick         # the ratios only
    python bench/design_run.py --json out.json
    python bench/design_run.py --quick --worker-malloc   # glibc's malloc as a sweep worker has it

The run of a design sweep: 600 s at 50 Hz (30 000 samples) of the frigate in the irregular
sea state 5 (``frigate-ss5``, 200 components), the ``heavy-tacan`` platform (sensor, servo,
inhibit) and the aircraft's view (``tacan_core.observe``), exactly what a sweep's run
computes (``server.wire.simulate.run_simulation``) less the wire conversion; beside it the
ideal platform's run (no sensor, no servo: the rate stencil) and ``solve`` of the same
30 000 samples (the numpy reference path). Goals: the design run at most 3x the solve,
the ideal one at most 2x.

Method: one process, BLAS on one thread (as in a dask worker), the three timed in turn
(interleaved, so a change of the machine's load hits each alike), best of ``--repeat``,
CPU time (``--wall``: wall-clock); the ratios are of the best times. The load average is printed with
every figure: on a shared machine they are upper bounds. Then the stages of each run
(the motion stage ``scene``, the sensor, the command, the servo, the realisation,
``observe``) and the cost model: a run's time against its duration, its sample rate, the
sea's components and the platform's stages, each varied alone from the design run; and
the cold start of the numba kernels (``bench/simulate.py``'s: a fresh interpreter with an
empty kernel cache, then with it filled).
"""

from __future__ import annotations

import os

for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import tacan_core as core  # noqa: E402
from tacan_core import PLATFORMS, SCENARIOS, observe, simulate, solve  # noqa: E402
from tacan_core.earth.motion import attitude_at, scene  # noqa: E402
from tacan_core.sea.waves import IrregularMotion  # noqa: E402

SC = SCENARIOS["frigate-ss5"]
HEAVY = PLATFORMS["heavy-tacan"]
DURATION_S, RATE_HZ = 600.0, 50.0


def load() -> str:
    return "load average %.2f %.2f %.2f" % os.getloadavg()


#: The clock: CPU time of this process (numpy, BLAS and numba run on one thread here), which
#: a loaded machine inflates far less than wall time; ``--wall`` for wall-clock time.
CLOCK = time.process_time


def best(fn, repeat: int) -> float:
    out = []
    for _ in range(repeat):
        t0 = CLOCK()
        fn()
        out.append(CLOCK() - t0)
    return min(out)


def design_run(sc=SC, duration=DURATION_S, rate=RATE_HZ, sensor=HEAVY.sensor, servo=HEAVY.servo,
               inhibit=HEAVY.inhibit):
    """A sweep's run: ``simulate`` and ``observe`` (server.wire.simulate.run_simulation's steps)."""
    res = simulate(sc.mast, sc.track, sc.motion, sc.target, duration, rate, sensor=sensor,
                   servo=servo, inhibit=inhibit)
    return res, observe(sc.track, sc.target, res)


def ratios(repeat: int) -> dict[str, float]:
    t = core.sample_times(DURATION_S, RATE_HZ)
    ship, target = scene(SC.track, SC.motion, SC.target, t)
    # The evaluation samples the design run steps its servo and realisation at (m per
    # output sample: docs/servo.md "Rates"): solve of as many samples is the per-sample
    # baseline at the rate the model is evaluated at.
    m = core.evaluation_plan(RATE_HZ, HEAVY.sensor, HEAVY.servo).oversampling
    ship_e, target_e = scene(SC.track, SC.motion, SC.target, np.arange(t.size * m) / (RATE_HZ * m))
    fns = {"solve": lambda: solve(SC.mast, ship, target),
           "solve_eval": lambda: solve(SC.mast, ship_e, target_e),
           "design": design_run,
           "ideal": lambda: design_run(sensor=None, servo=None, inhibit=None),
           "full_sea": full_rate_sea_design_run}
    for fn in fns.values():
        fn()                                           # warm: imports, numba's cache
    times = {k: [] for k in fns}
    for _ in range(repeat):                            # interleaved
        for k, fn in fns.items():
            times[k].append(best(fn, 1))
    b = {k: min(v) for k, v in times.items()}
    return {"solve_s": b["solve"], "design_s": b["design"], "ideal_s": b["ideal"],
            "design_full_sea_s": b["full_sea"], "evaluation_samples": t.size * m,
            "solve_evaluation_samples_s": b["solve_eval"],
            "design_over_solve_evaluation_samples": b["design"] / b["solve_eval"],
            "design_over_solve": b["design"] / b["solve"], "ideal_over_solve": b["ideal"] / b["solve"],
            "design_full_sea_over_solve": b["full_sea"] / b["solve"]}


def full_rate_sea_design_run():
    """The design run with the sea evaluated at every evaluation sample (the harmonic
    sum at 16 x 30 000 times) instead of cubic Hermite between the output samples."""
    from tacan_core import simulation

    keep = simulation._hermite_every
    simulation._hermite_every = lambda motion, m, dt: 1
    try:
        return design_run()
    finally:
        simulation._hermite_every = keep


def stages(repeat: int) -> dict[str, float]:
    """Each stage of the design run alone, on the run's own inputs [s]: the controller's
    stages at the controller instants (here the output samples), the servo, the
    realisation and the summary at the m = 16 evaluation samples an output sample."""
    from tacan_core import simulation
    from tacan_core.platform import _kernels, metrics

    t = core.sample_times(DURATION_S, RATE_HZ)
    ship, target = scene(SC.track, SC.motion, SC.target, t)
    res, _ = design_run()
    ideal, _ = design_run(sensor=None, servo=None, inhibit=None)
    plan = core.evaluation_plan(RATE_HZ, HEAVY.sensor, HEAVY.servo)
    m = plan.oversampling
    dt = 1.0 / (RATE_HZ * m)
    e = np.arange(t.size * m)
    te = e * dt
    ship_e, target_e = scene(SC.track, SC.motion, SC.target, te)
    cmd = np.ascontiguousarray(res.commanded)
    table = np.concatenate([cmd[:1], cmd[:1], cmd])
    steps, crate, cacc = simulation._hold_steps(table, RATE_HZ)
    crate, cacc = crate[2:], cacc[2:]                        # the setpoint's rates, per period
    setpoint = np.empty((3, e.size)).T
    _kernels.first_order_hold(table, steps, -2, 0, m, setpoint)
    state = lambda: core.servo.start(HEAVY.servo, setpoint[0], setpoint[1], dt)  # noqa: E731
    disc = core.servo._Discretised(HEAVY.servo, dt)
    sensed = core.ShipState(position=ship.position, heading=res.sensed[:, 3], roll=res.sensed[:, 0],
                            pitch=res.sensed[:, 1], yaw=res.sensed[:, 2])
    achieved = core.servo.run(HEAVY.servo, setpoint, dt, state(), disc)
    real = core.realisation.realise(SC.mast, ship_e, target_e, achieved.angles)
    return {
        "sea at t: scene (6 DOF, harmonic sum)": best(lambda: scene(SC.track, SC.motion, SC.target, t), repeat),
        "sea at t ± δ (the stencil's 12 rows)": best(lambda: SC.motion.shifted_series(t, (-1e-3, 1e-3)), repeat),
        "sensor's attitude (3 DOF at t − latency)": best(lambda: attitude_at(SC.track, SC.motion, t - 0.02), repeat),
        "command (angles, command.py)": best(lambda: core.command.command(SC.mast, sensed, target), repeat),
        f"sea at m = {m} x t: harmonic sum (the full-rate path)": best(lambda: scene(SC.track, SC.motion, SC.target, te), max(1, repeat // 3)),
        f"sea at m x t: Hermite from the sea and rates at t": best(lambda: scene(SC.track, simulation._hermite_motion(SC.motion, m, dt, te, e), SC.target, te), repeat),
        "first-order hold at m x t (numba)": best(lambda: _kernels.first_order_hold(table, steps, -2, 0, m, setpoint), repeat),
        "servo at m x t (numba)": best(lambda: core.servo.run(HEAVY.servo, setpoint, dt, state(), disc), repeat),
        "realisation at m x t (numba)": best(lambda: core.realisation.realise(SC.mast, ship_e, target_e, achieved.angles, output_every=m), repeat),
        "inhibit and summary at m x t": best(lambda: metrics.summarise(real.pointing_error, real.twist_error, metrics.inhibit(HEAVY.inhibit, te, real.pointing_error, metrics.start_inhibit()), achieved.rate, achieved.acceleration, crate, cacc, achieved, True, record=DURATION_S), repeat),
        "observe (sight, aircraft view)": best(lambda: observe(SC.track, SC.target, res), repeat),
        "observe, ideal run": best(lambda: observe(SC.track, SC.target, ideal), repeat),
        "solve (numpy, full)": best(lambda: solve(SC.mast, ship, target), repeat),
    }


def cost_model(repeat: int) -> list[dict]:
    """The design run with one input varied at a time: duration, rate, components, stages."""
    rows = []

    def row(kind, value, **kw):
        rows.append({"vary": kind, "value": value,
                     "samples": round(kw.get("duration", DURATION_S) * kw.get("rate", RATE_HZ)),
                     "run_s": best(lambda: design_run(**kw), repeat), "load": os.getloadavg()[0]})

    for d in (150.0, 300.0, 600.0, 1200.0):
        row("duration_s", d, duration=d)
    for r in (25.0, 50.0, 100.0):
        row("rate_hz", r, rate=r)
    m = SC.motion
    for n in (50, 100, 200, 400):
        motion = IrregularMotion(m.spectrum, m.vessel, m.wave_heading, m.speed, m.spreading, m.seed, n)
        row("components", n, sc=dataclasses.replace(SC, motion=motion))
    for name, kw in (("ideal (stencil rates)", dict(sensor=None, servo=None, inhibit=None)),
                     ("sensor only", dict(servo=None, inhibit=None)),
                     ("servo only", dict(sensor=None, inhibit=None)),
                     ("sensor + servo", dict(inhibit=None)),
                     ("sensor + servo + inhibit (heavy-tacan)", {})):
        row("stages", name, **kw)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    ap.add_argument("--quick", action="store_true", help="the ratios only")
    ap.add_argument("--json", metavar="FILE")
    ap.add_argument("--wall", action="store_true", help="wall-clock instead of CPU time")
    ap.add_argument("--no-cold", action="store_true", help="skip the cold start (fresh interpreters)")
    ap.add_argument("--worker-malloc", action="store_true",
                    help="glibc's malloc as in a sweep worker: dask's nanny's MALLOC_TRIM_THRESHOLD_=65536 "
                         "(this script restarts itself with it), then tacan_core.study.sweep.tune_worker_malloc")
    args = ap.parse_args(argv)
    if args.worker_malloc and os.environ.get("MALLOC_TRIM_THRESHOLD_") != "65536":
        # glibc reads the variable when the process starts: start again with it
        os.execve(sys.executable, [sys.executable, *sys.argv],
                  {**os.environ, "MALLOC_TRIM_THRESHOLD_": "65536"})
    global CLOCK
    if args.wall:
        CLOCK = time.perf_counter
    malloc = "glibc's default"
    if args.worker_malloc:
        from tacan_core.study.sweep import tune_worker_malloc

        malloc = "a sweep worker's (tuned)" if tune_worker_malloc() else "the nanny's (not tuned)"
    print(f"tacan_core {core.__version__}, numpy {np.__version__}, {os.cpu_count()} cores, {load()}; "
          f"malloc: {malloc}")
    core.servo.warm_up()
    fig = {"ratios": ratios(args.repeat), "load_ratios": os.getloadavg()}
    r = fig["ratios"]
    print(f"\n{DURATION_S:g} s at {RATE_HZ:g} Hz, frigate-ss5, best of {args.repeat}, interleaved, "
          f"{'wall-clock' if args.wall else 'CPU'} time ({load()})")
    print(f"  solve (30 000 samples)      {r['solve_s'] * 1e3:7.1f} ms")
    print(f"  design run (heavy-tacan)    {r['design_s'] * 1e3:7.1f} ms  = {r['design_over_solve']:.2f}x solve (goal <= 3)")
    print(f"  ideal run                   {r['ideal_s'] * 1e3:7.1f} ms  = {r['ideal_over_solve']:.2f}x solve (goal <= 2)")
    print(f"  design run, sea at every evaluation sample "
          f"{r['design_full_sea_s'] * 1e3:7.1f} ms  = {r['design_full_sea_over_solve']:.2f}x solve")
    print(f"  solve of the design run's {r['evaluation_samples']:,} evaluation samples "
          f"{r['solve_evaluation_samples_s'] * 1e3:7.1f} ms: the design run is "
          f"{r['design_over_solve_evaluation_samples']:.2f}x it")
    if not args.quick:
        fig["stages"] = stages(args.repeat)
        print(f"\nstages alone, best of {args.repeat} ({load()})")
        for k, v in fig["stages"].items():
            print(f"  {k:<42} {v * 1e3:7.1f} ms")
        fig["cost_model"] = cost_model(max(3, args.repeat // 2))
        print(f"\ncost of a design run, one input varied ({load()})")
        for c in fig["cost_model"]:
            print(f"  {c['vary']:<11} {str(c['value']):<40} {c['samples']:>7} samples {c['run_s'] * 1e3:8.1f} ms"
                  f"  {c['run_s'] / c['samples'] * 1e6:6.2f} µs/sample  (load {c['load']:.1f})")
    if not args.quick and not args.no_cold:
        fig["cold_start"] = cold_start()
        print(f"\ncold start in a fresh interpreter: import, warm_up (every numba kernel), first "
              f"simulate [s] ({load()})")
        for label, (imp, warm, first) in fig["cold_start"]:
            print(f"  {label:<13} {imp:6.3f} {warm:6.3f} {first:6.3f}")
    if args.json:
        Path(args.json).write_text(json.dumps(fig, indent=2) + "\n")
    return 0


def cold_start():
    """``bench/simulate.py``'s cold start (an empty numba cache, then the filled one)."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("bench_simulate", Path(__file__).with_name("simulate.py"))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.cold_start()


if __name__ == "__main__":
    raise SystemExit(main())
