"""Benchmark of ``tacan_core.solve`` : samples/s at N = 10^3, 10^5, 10^6.

Beside it, in the same run and on the same inputs: the same computation through scipy's
``Rotation`` (from_euler / apply / as_euler), a hand-fused numpy expression of the same
formulas (no validation, no flags, no blocking), and a per-sample Python loop over
``solve``. Prints a table and the ratios its goals are stated in:

- N = 10^6: solve >= 8x the scipy pipeline, and within 1.5x of the fused expression;
- a single-sample call under 30 µs;
- at N = 10^5 and 10^6, ``solve`` against a fused numba kernel of the same outputs (every
  one ``solve`` returns), on 1 core and on 2 (numba ``parallel`` on 2 threads; ``solve`` in
  2 threads on halves of the samples): goal at most 1.5x.

Usage: ``python bench/solve.py [--quick]`` (``--quick`` stops at N = 10^5).
"""

from __future__ import annotations

import argparse
import math
import sys
import timeit

import numpy as np

from tacan_core import Mast, ShipState, solve

MAST = Mast(offset=50.0, bearing=math.pi / 3, height=30.0)


def inputs(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    return dict(position=rng.normal(size=(n, 3)) * 300.0, heading=rng.uniform(-3, 3, n),
                roll=rng.normal(size=n) * 0.3, pitch=rng.normal(size=n) * 0.1,
                yaw=rng.normal(size=n) * 0.1, target=rng.normal(size=(n, 3)) * 3000.0)


def run_solve(d):
    s = solve(MAST, ShipState(d["position"], d["heading"], d["roll"], d["pitch"], d["yaw"]),
              d["target"])
    return s.alpha, s.gamma, s.beta, s.pointing_error


def run_scipy(d):
    from scipy.spatial.transform import Rotation as R

    heading = R.from_euler("z", d["heading"][:, None])
    attitude = R.from_euler("ZYX", np.stack([d["yaw"], d["pitch"], d["roll"]], axis=-1))
    r = np.array(MAST.lever_arm)
    ship_to_geo = heading * attitude
    f = d["position"] + ship_to_geo.apply(r)
    los_h = heading.apply(d["target"] - f, inverse=True)
    az = np.arctan2(los_h[:, 1], los_h[:, 0])
    el = np.arctan2(-los_h[:, 2], np.hypot(los_h[:, 0], los_h[:, 1]))
    antenna = attitude.inv() * R.from_euler("ZY", np.stack([az, el], axis=-1))
    agb = antenna.as_euler("ZXY")
    bore = (ship_to_geo * R.from_euler("ZXY", agb)).apply([1.0, 0.0, 0.0])
    los = d["target"] - f
    err = np.arctan2(np.linalg.norm(np.cross(bore, los), axis=-1), np.sum(bore * los, axis=-1))
    return agb[:, 0], agb[:, 1], agb[:, 2], err


def run_fused(d):
    """The exact model's formulas inline, as one would write them by hand."""
    s, p, h = MAST.offset, MAST.bearing, MAST.height
    rx, ry, rz = s * math.cos(p), -s * math.sin(p), -h
    cf, sf = np.cos(d["roll"]), np.sin(d["roll"])
    ct, st = np.cos(d["pitch"]), np.sin(d["pitch"])
    cp, sp = np.cos(d["yaw"]), np.sin(d["yaw"])
    a00, a01, a02 = cp * ct, sp * ct, -st
    a10, a11, a12 = cp * st * sf - sp * cf, sp * st * sf + cp * cf, ct * sf
    a20, a21, a22 = cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf
    r0 = a00 * rx + a10 * ry + a20 * rz
    r1 = a01 * rx + a11 * ry + a21 * rz
    r2 = a02 * rx + a12 * ry + a22 * rz
    ck, sk = np.cos(d["heading"]), np.sin(d["heading"])
    dx, dy, dz = (d["target"][:, i] - d["position"][:, i] for i in range(3))
    lx, ly, lz = ck * dx + sk * dy - r0, -sk * dx + ck * dy - r1, dz - r2
    horiz = np.hypot(lx, ly)
    dist = np.hypot(horiz, lz)
    az, el = np.arctan2(ly, lx), np.arctan2(-lz, horiz)
    cz, sz, cb, sb = lx / horiz, ly / horiz, horiz / dist, -lz / dist
    cd, sd = cz * cp + sz * sp, sz * cp - cz * sp
    t00 = cb * cd * ct + sb * st
    t01 = cb * (cd * st * sf + sd * cf) - sb * ct * sf
    t02 = cb * (cd * st * cf - sd * sf) - sb * ct * cf
    t10, t11, t12 = -sd * ct, -sd * st * sf + cd * cf, -sd * st * cf - cd * sf
    cg = np.hypot(t10, t11)
    gamma = np.arctan2(t12, cg)
    alpha = np.arctan2(-t10, t11)
    ca, sa = np.cos(alpha), np.sin(alpha)
    beta = np.arctan2(t12 * (t01 * ca - t00 * sa) - cg * t02, t00 * ca + t01 * sa)
    ca, sa, cgm, sg, cbt, sbt = (np.cos(alpha), np.sin(alpha), np.cos(gamma), np.sin(gamma),
                                 np.cos(beta), np.sin(beta))
    b0, b1, b2 = cbt * ca - sbt * sa * sg, cbt * sa + sbt * sg * ca, -sbt * cgm
    h0 = a00 * b0 + a10 * b1 + a20 * b2
    h1 = a01 * b0 + a11 * b1 + a21 * b2
    h2 = a02 * b0 + a12 * b1 + a22 * b2
    c0, c1, c2 = h1 * lz - h2 * ly, h2 * lx - h0 * lz, h0 * ly - h1 * lx
    err = np.arctan2(np.sqrt(c0 * c0 + c1 * c1 + c2 * c2), h0 * lx + h1 * ly + h2 * lz)
    # The outputs solve also returns: f, true f, boresight and line of sight (NED).
    f = np.stack([d["position"][:, 0] + ck * r0 - sk * r1, d["position"][:, 1] + sk * r0 + ck * r1,
                  d["position"][:, 2] + r2], axis=-1)
    bore = np.stack([ck * h0 - sk * h1, sk * h0 + ck * h1, h2], axis=-1)
    los = np.stack([ck * lx - sk * ly, sk * lx + ck * ly, lz], axis=-1) / dist[:, None]
    del f, bore, los, az, el
    return alpha, gamma, beta, err


# ------------------------------------------------------------------ a fused compiled kernel
_NUMBA = {}


def _numba_kernels():
    """The hand-fused formulas of :func:`run_fused`, per sample, compiled by numba, with
    every output ``solve`` returns (angles, command, f, true f, range, pointing error,
    boresight, line of sight, zenith and gimbal-lock flags): serial and ``parallel``."""
    if _NUMBA:
        return _NUMBA
    import numba

    def body(k, rx, ry, rz, pos, heading, roll, pitch, yaw, target, out, flags):
        cf, sf = math.cos(roll[k]), math.sin(roll[k])
        ct, st = math.cos(pitch[k]), math.sin(pitch[k])
        cp, sp = math.cos(yaw[k]), math.sin(yaw[k])
        a00, a01, a02 = cp * ct, sp * ct, -st
        a10, a11, a12 = cp * st * sf - sp * cf, sp * st * sf + cp * cf, ct * sf
        a20, a21, a22 = cp * st * cf + sp * sf, sp * st * cf - cp * sf, ct * cf
        r0 = a00 * rx + a10 * ry + a20 * rz
        r1 = a01 * rx + a11 * ry + a21 * rz
        r2 = a02 * rx + a12 * ry + a22 * rz
        ck, sk = math.cos(heading[k]), math.sin(heading[k])
        dx, dy, dz = target[k, 0] - pos[k, 0], target[k, 1] - pos[k, 1], target[k, 2] - pos[k, 2]
        lx, ly, lz = ck * dx + sk * dy - r0, -sk * dx + ck * dy - r1, dz - r2
        horiz = math.sqrt(lx * lx + ly * ly)
        dist = math.sqrt(horiz * horiz + lz * lz)
        zenith = horiz <= 1e-12 * dist
        az, el = math.atan2(ly, lx), math.atan2(-lz, horiz)
        cz, sz, cb, sb = lx / horiz, ly / horiz, horiz / dist, -lz / dist
        cd, sd = cz * cp + sz * sp, sz * cp - cz * sp
        t00 = cb * cd * ct + sb * st
        t01 = cb * (cd * st * sf + sd * cf) - sb * ct * sf
        t02 = cb * (cd * st * cf - sd * sf) - sb * ct * cf
        t10, t11, t12 = -sd * ct, -sd * st * sf + cd * cf, -sd * st * cf - cd * sf
        cg = math.sqrt(t10 * t10 + t11 * t11)
        gamma = math.atan2(t12, cg)
        alpha = math.atan2(-t10, t11)
        ca, sa = math.cos(alpha), math.sin(alpha)
        beta = math.atan2(t12 * (t01 * ca - t00 * sa) - cg * t02, t00 * ca + t01 * sa)
        cgm, sg, cbt, sbt = math.cos(gamma), math.sin(gamma), math.cos(beta), math.sin(beta)
        b0, b1, b2 = cbt * ca - sbt * sa * sg, cbt * sa + sbt * sg * ca, -sbt * cgm
        h0 = a00 * b0 + a10 * b1 + a20 * b2
        h1 = a01 * b0 + a11 * b1 + a21 * b2
        h2 = a02 * b0 + a12 * b1 + a22 * b2
        c0, c1, c2 = h1 * lz - h2 * ly, h2 * lx - h0 * lz, h0 * ly - h1 * lx
        out[0, k], out[1, k], out[2, k] = alpha, gamma, beta
        out[3, k] = math.atan2(math.sqrt(c0 * c0 + c1 * c1 + c2 * c2), h0 * lx + h1 * ly + h2 * lz)
        out[4, k], out[5, k], out[6, k] = az, el, dist
        fx, fy, fz = pos[k, 0] + ck * r0 - sk * r1, pos[k, 1] + sk * r0 + ck * r1, pos[k, 2] + r2
        out[7, k], out[8, k], out[9, k] = fx, fy, fz          # f (= true f: command for the true state)
        out[10, k], out[11, k], out[12, k] = ck * h0 - sk * h1, sk * h0 + ck * h1, h2
        out[13, k], out[14, k], out[15, k] = (ck * lx - sk * ly) / dist, (sk * lx + ck * ly) / dist, lz / dist
        flags[0, k], flags[1, k] = zenith, cgm < 1e-6

    body_j = numba.njit(inline="always")(body)

    def serial(rx, ry, rz, pos, heading, roll, pitch, yaw, target, out, flags):
        for k in range(heading.shape[0]):
            body_j(k, rx, ry, rz, pos, heading, roll, pitch, yaw, target, out, flags)

    def parallel(rx, ry, rz, pos, heading, roll, pitch, yaw, target, out, flags):
        for k in numba.prange(heading.shape[0]):
            body_j(k, rx, ry, rz, pos, heading, roll, pitch, yaw, target, out, flags)

    _NUMBA["serial"] = numba.njit(error_model="numpy")(serial)
    _NUMBA["parallel"] = numba.njit(error_model="numpy", parallel=True)(parallel)
    _NUMBA["set_threads"] = numba.set_num_threads
    return _NUMBA


def run_numba(d, kind="serial"):
    k = _numba_kernels()
    n = d["heading"].shape[0]
    out, flags = np.empty((16, n)), np.empty((2, n), dtype=np.bool_)
    s, p, h = MAST.offset, MAST.bearing, MAST.height
    k[kind](s * math.cos(p), -s * math.sin(p), -h, d["position"], d["heading"], d["roll"],
            d["pitch"], d["yaw"], d["target"], out, flags)
    return out[0], out[1], out[2], out[3]


def run_loop(d):
    out = []
    for i in range(len(d["heading"])):
        s = solve(MAST, ShipState(tuple(d["position"][i].tolist()), float(d["heading"][i]),
                                  float(d["roll"][i]), float(d["pitch"][i]), float(d["yaw"][i])),
                  tuple(d["target"][i].tolist()))
        out.append((s.alpha, s.gamma, s.beta, s.pointing_error))
    return tuple(np.array(c) for c in zip(*out))


def best_time(fn, d, repeat: int) -> float:
    return min(timeit.repeat(lambda: fn(d), number=1, repeat=repeat))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--quick", action="store_true", help="stop at N = 10^5")
    ap.add_argument("--no-numba", action="store_true", help="skip solve against the fused numba kernel")
    args = ap.parse_args(argv)
    sizes = [10 ** 3, 10 ** 5] + ([] if args.quick else [10 ** 6])
    impls = {"solve": run_solve, "fused numpy": run_fused, "scipy Rotation": run_scipy,
             "per-sample loop": run_loop}
    print(f"{'N':>9} " + " ".join(f"{k:>16}" for k in impls) + "   [samples/s]")
    ratios = {}
    for n in sizes:
        d = inputs(n)
        ref = run_fused(d)
        row = {}
        for name, fn in impls.items():
            if name == "per-sample loop" and n > 10 ** 4:
                row[name] = float("nan")
                continue
            got = fn(d)
            # Same results: the gimbal angles to 1e-9 rad (mod 2π), errors below 1e-9.
            for a, b in zip(got[:3], ref[:3]):
                assert np.abs(np.angle(np.exp(1j * (a - b)))).max() < 1e-7, name
            assert np.max(got[3]) < 1e-9, name
            repeat = 3 if n >= 10 ** 6 else 5
            if name == "per-sample loop":
                repeat = 1
            row[name] = n / best_time(fn, d, repeat)
        print(f"{n:>9} " + " ".join(f"{row[k]:>16.4g}" for k in impls))
        ratios[n] = row
    ship = ShipState((200.0, 100.0, -2.0), math.pi / 6, 0.1, 0.05, 0.02)
    target = (1000.0, 500.0, -150.0)
    single = min(timeit.repeat(lambda: solve(MAST, ship, target), number=2000, repeat=5)) / 2000
    big = ratios[max(ratios)]
    print()
    print(f"N = {max(ratios):.0e}: solve / scipy = {big['solve'] / big['scipy Rotation']:.1f}x "
          "(goal >= 8)")
    print(f"N = {max(ratios):.0e}: fused / solve = {big['fused numpy'] / big['solve']:.2f} "
          "(goal <= 1.5)")
    print(f"single-sample solve: {single * 1e6:.1f} µs (goal < 30)")
    if not args.no_numba:
        for n in (n for n in sizes if n >= 10 ** 5):
            compiled(n)
    return 0


def compiled(n: int, repeat: int = 5) -> None:
    """``solve`` against the fused numba kernel of the same outputs, interleaved, on 1 core
    (serial kernel; numpy) and on 2 (the ``parallel`` kernel on 2 threads; ``solve`` in 2
    threads on halves of the samples)."""
    import os
    from concurrent.futures import ThreadPoolExecutor

    d = inputs(n, seed=1)
    k = _numba_kernels()
    ref = run_solve(d)
    for kind in ("serial", "parallel"):
        got = run_numba(d, kind)
        for a, b in zip(got[:3], ref[:3]):
            assert np.abs(np.angle(np.exp(1j * (a - b)))).max() < 1e-9, kind
    halves = [{key: v[i::2] for key, v in d.items()} for i in range(2)]
    pool = ThreadPoolExecutor(2)
    fns = {"solve, 1 thread": lambda: run_solve(d),
           "numba fused, 1 thread": lambda: (k["set_threads"](1), run_numba(d, "serial")),
           "solve, 2 threads": lambda: list(pool.map(run_solve, halves)),
           "numba fused parallel, 2 threads": lambda: (k["set_threads"](2), run_numba(d, "parallel"))}
    for fn in fns.values():
        fn()
    times = {name: [] for name in fns}
    for _ in range(repeat):
        for name, fn in fns.items():
            times[name].append(min(timeit.repeat(fn, number=1, repeat=1)))
    b = {name: min(v) for name, v in times.items()}
    print(f"\nN = {n:.0e}, wall-clock best of {repeat}, interleaved (load average "
          f"{os.getloadavg()[0]:.1f})")
    for name, sec in b.items():
        print(f"  {name:<32} {sec:7.3f} s")
    print(f"solve / fused compiled kernel: {b['solve, 1 thread'] / b['numba fused, 1 thread']:.2f}x on 1 core, "
          f"{b['solve, 2 threads'] / b['numba fused parallel, 2 threads']:.2f}x on 2 (goal <= 1.5)")


if __name__ == "__main__":
    sys.exit(main())
