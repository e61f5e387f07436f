"""numba kernels of the per-sample recurrences (servo loop, transmit inhibit), of the
realisation stage and of the aircraft's view.

Imported on first use only (numba itself takes about half a second to import), compiled
once and cached on disk next to this file (``cache=True``); :func:`warm_up` compiles or
loads them without doing any work, so that a server pays it at start-up, not in its first
request. Every kernel that loops over the samples releases Python's GIL
while it runs (``nogil=True``), so that a long one in a server's worker thread never
stalls its event loop. The algorithms are described in ``servo.py``, ``metrics.py`` and
``realisation.py``.

The realisation kernel writes no formula of its own: it runs
``kinematics.antenna.realise_sample`` (the solver's closed forms of ``exact.py``, written once
against a math namespace ``xp``) per sample, with ``xp = NUMBA``
(``kinematics/_compiled.py``), a namespace that numba compiles to ``math`` calls. numba's
cache knows only this file: a change to a function it compiles from another file is picked
up through :data:`_COMPILED_SOURCES` (a digest of
those files kept beside the cache; a different digest empties the kernel's cache).
"""

from __future__ import annotations

import inspect
import math
import threading

import numpy as np
from numba import njit
from numba.core.errors import UnsupportedBytecodeError

from ..kinematics import _compiled, _xp, antenna, exact, solver
from ..kinematics._compiled import HYPOT_LARGE, HYPOT_SMALL, NUMBA, hypot  # noqa: F401

_TWO_PI = 2.0 * math.pi


@njit(cache=True, inline="always")
def _wrap(x):
    """x wrapped to (−π, π]. Within |x| <= 3 the floor below is 0 and x − 0 is x: that
    common case skips the division."""
    if -3.0 <= x <= 3.0:
        return x
    y = x - _TWO_PI * math.floor((x + math.pi) / _TWO_PI)
    if y <= -math.pi:
        y += _TWO_PI
    elif y > math.pi:
        y -= _TWO_PI
    return y


@njit(cache=True, inline="always")
def _limited_step(th, vv, u, am, vm, h):
    """Constant acceleration clip(u, ±am) over h, velocity clipped at ±vm, exactly.

    Returns (theta, v, acceleration limited, rate limited)."""
    a = u
    acc_lim = False
    if a > am:
        a = am
        acc_lim = True
    elif a < -am:
        a = -am
        acc_lim = True
    if (vv >= vm and a >= 0.0) or (vv <= -vm and a <= 0.0):
        v_hold = vm if vv >= vm else -vm
        return th + v_hold * h, v_hold, acc_lim, True
    vn = vv + a * h
    if vn > vm:
        tau = (vm - vv) / a
        return th + vv * tau + 0.5 * a * tau * tau + vm * (h - tau), vm, acc_lim, True
    if vn < -vm:
        tau = (-vm - vv) / a
        return th + vv * tau + 0.5 * a * tau * tau - vm * (h - tau), -vm, acc_lim, True
    return th + vv * h + 0.5 * a * h * h, vn, acc_lim, False


@njit(cache=True, nogil=True)
def servo_run(raw, dt, wn, zeta, kf, vmax, amax, lo, hi, travel, mf, mh, ms, msub,
              theta, vel, cprev, rawprev, out_theta, out_v, out_a, rate_flag, acc_flag,
              travel_flag):
    """Step the three axes' servos through the commanded samples ``raw`` (3, N); the
    outputs are (3, N) too.

    State ``theta``, ``vel``, ``cprev`` (the last command as the servo saw it: unwrapped,
    or clipped to travel) and ``rawprev`` (the last raw command) hold the values at the
    sample before ``raw[0]`` and are updated in place. ``mf``, ``mh``, ``ms`` (3, 2, 4) are
    the exact transition rows of the linear loop over dt, dt / 2 and dt / msub.
    """
    n = raw.shape[1]
    for j in range(3):
        th = theta[j]
        vv = vel[j]
        cp = cprev[j]
        rp = rawprev[j]
        w2 = wn[j] * wn[j]
        d2 = 2.0 * zeta[j] * wn[j]
        ff = kf[j]
        vm = vmax[j]
        am = amax[j]
        m = msub[j]
        h = dt / m
        lo_j = lo[j]
        hi_j = hi[j]
        has_travel = travel[j]
        for k in range(n):
            r = raw[j, k]
            if has_travel:
                c = r
                if c < lo_j:
                    c = lo_j
                    travel_flag[j, k] = True
                elif c > hi_j:
                    c = hi_j
                    travel_flag[j, k] = True
            else:
                c = cp + _wrap(r - rp)
            rp = r
            s = (c - cp) / dt
            fs = ff * s
            # The whole interval at once: exact for the linear loop (straight-line command).
            th1 = mf[j, 0, 0] * th + mf[j, 0, 1] * vv + mf[j, 0, 2] * cp + mf[j, 0, 3] * s
            v1 = mf[j, 1, 0] * th + mf[j, 1, 1] * vv + mf[j, 1, 2] * cp + mf[j, 1, 3] * s
            thm = mh[j, 0, 0] * th + mh[j, 0, 1] * vv + mh[j, 0, 2] * cp + mh[j, 0, 3] * s
            vmid = mh[j, 1, 0] * th + mh[j, 1, 1] * vv + mh[j, 1, 2] * cp + mh[j, 1, 3] * s
            u0 = w2 * (cp - th) + d2 * (fs - vv)
            um = w2 * (cp + 0.5 * dt * s - thm) + d2 * (fs - vmid)
            u1 = w2 * (c - th1) + d2 * (fs - v1)
            ok = (abs(u0) <= am and abs(um) <= am and abs(u1) <= am and abs(v1) <= vm
                  and abs(vmid) <= vm)
            if ok and has_travel:
                ok = lo_j <= th1 <= hi_j and lo_j <= thm <= hi_j
            if ok:
                th = th1
                vv = v1
            else:
                # A limit is reached in this interval: sub-steps of h, each exact for the
                # linear loop where it is within the limits, or for the limited motion.
                for i in range(m):
                    c0 = cp + s * (h * i)
                    a0 = w2 * (c0 - th) + d2 * (fs - vv)
                    th1 = ms[j, 0, 0] * th + ms[j, 0, 1] * vv + ms[j, 0, 2] * c0 + ms[j, 0, 3] * s
                    v1 = ms[j, 1, 0] * th + ms[j, 1, 1] * vv + ms[j, 1, 2] * c0 + ms[j, 1, 3] * s
                    a1 = w2 * (c0 + s * h - th1) + d2 * (fs - v1)
                    if abs(a0) <= am and abs(a1) <= am and abs(v1) <= vm:
                        th = th1
                        vv = v1
                    else:
                        th, vv, al, rl = _limited_step(th, vv, a0, am, vm, h)
                        if al:
                            acc_flag[j, k] = True
                        if rl:
                            rate_flag[j, k] = True
                    if has_travel:
                        if th > hi_j:
                            th = hi_j
                            if vv > 0.0:
                                vv = 0.0
                        elif th < lo_j:
                            th = lo_j
                            if vv < 0.0:
                                vv = 0.0
            # The acceleration at the end of the interval, as applied.
            a = w2 * (c - th) + d2 * (fs - vv)
            if a > am:
                a = am
            elif a < -am:
                a = -am
            if (vv >= vm and a > 0.0) or (vv <= -vm and a < 0.0):
                a = 0.0
            if has_travel and ((th >= hi_j and a > 0.0) or (th <= lo_j and a < 0.0)):
                a = 0.0
            cp = c
            if not has_travel and abs(cp) > 4.0 * math.pi:
                turns = _TWO_PI * math.floor((cp + math.pi) / _TWO_PI)
                cp -= turns
                th -= turns
            out_theta[j, k] = th if has_travel else _wrap(th)
            out_v[j, k] = vv
            out_a[j, k] = a
        theta[j] = th
        vel[j] = vv
        cprev[j] = cp
        rawprev[j] = rp


@njit(cache=True, nogil=True)
def inhibit_run(t, err, off_above, on_below, max_delay, state, out):
    """Transmit inhibit with hysteresis over the samples; ``state`` = [transmitting (1/0),
    time of the first sample above ``off_above`` while transmitting (NaN: none)]. A cut-off,
    once due, happens at the first sample at or after that time + ``max_delay`` (1 ns of
    rounding tolerated)."""
    tx = state[0] > 0.5
    pending = state[1]
    for k in range(t.shape[0]):
        if tx:
            if math.isnan(pending) and err[k] > off_above:
                pending = t[k]
            if not math.isnan(pending) and t[k] >= pending + max_delay - 1e-9:
                tx = False
                pending = math.nan
        elif err[k] < on_below:
            tx = True
        out[k] = tx
    state[0] = 1.0 if tx else 0.0
    state[1] = pending


@njit(cache=True, nogil=True)
def backward_differences(history, c, dt, rate, acc):
    """rate[k] = wrap(c[k] - c[k-1]) / dt and acc[k] = (wrap(c[k] - c[k-1]) -
    wrap(c[k-1] - c[k-2])) / dt² for the (N, 3) commands ``c``, ``history`` the two before."""
    for j in range(c.shape[1]):
        before = _wrap(history[1, j] - history[0, j])
        last = history[1, j]
        for k in range(c.shape[0]):
            step = _wrap(c[k, j] - last)
            rate[k, j] = step / dt
            acc[k, j] = (step - before) / (dt * dt)
            before = step
            last = c[k, j]


@njit(cache=True, inline="always")
def _wrap_remainder(x):
    """``frames.wrap_angle`` of a float, the same operations as numpy's (numba's float ``%``
    is Python's, numpy's remainder: fmod moved to the divisor's sign), so that the result
    is numpy's bit for bit). Within one turn either side fmod is exact, so the common
    case needs no division."""
    y = x + math.pi
    if 0.0 <= y < _TWO_PI:
        y -= math.pi
    elif -_TWO_PI < y < 0.0:
        y = (y + _TWO_PI) - math.pi
    else:
        y = y % _TWO_PI - math.pi
    if y <= -math.pi:
        y += _TWO_PI
    return y


@njit(cache=True, nogil=True)
def first_order_hold(c, steps, j0, e0, n, setpoint):
    """The controller's setpoint at the evaluation samples e = e0, e0 + 1, .. (``simulation
    ._Chain._controller`` describes it): at e = j n + i (0 <= i < n) it is
    wrap(c[j−1] + (i / n) steps[j]). ``c`` (R, 3): the controller samples j0, j0 + 1, ..;
    ``steps`` (R, 3): steps[r] = wrap(c[r] − c[r−1]) (``simulation._hold_steps``);
    ``setpoint`` (N, 3), any layout."""
    for a in range(3):
        r = e0 // n - j0                          # e = (r + j0) n + i
        i = e0 - (r + j0) * n
        for q in range(setpoint.shape[0]):
            setpoint[q, a] = _wrap_remainder(c[r - 1, a] + (i / n) * steps[r, a])
            i += 1
            if i == n:
                i = 0
                r += 1


@njit(cache=True, nogil=True)
def column_peaks(x):
    """max |x[:, j]| for each column j of a 2-D array, in one pass (four running maxima
    per column, so that the comparisons do not wait on each other; NaN is skipped)."""
    out = np.zeros(x.shape[1])
    n = x.shape[0]
    for j in range(x.shape[1]):
        m0 = m1 = m2 = m3 = 0.0
        k = 0
        while k + 4 <= n:
            v0 = abs(x[k, j])
            v1 = abs(x[k + 1, j])
            v2 = abs(x[k + 2, j])
            v3 = abs(x[k + 3, j])
            if v0 > m0:
                m0 = v0
            if v1 > m1:
                m1 = v1
            if v2 > m2:
                m2 = v2
            if v3 > m3:
                m3 = v3
            k += 4
        while k < n:
            v = abs(x[k, j])
            if v > m0:
                m0 = v
            k += 1
        out[j] = max(max(m0, m1), max(m2, m3))
    return out


#: The functions the realisation kernel compiles from other files (each written once,
#: for every namespace).
_COMPILED = (
    exact.attitude_trig, exact.attitude_elements, exact.ship_to_heading, exact.heading_to_geo,
    exact.geo_to_heading, exact.gimbal_trig, exact.boresight_in_ship, exact.cross_axis_in_ship,
    exact.angle_between, solver._add, solver._sub, solver.true_geometry, solver._realise,
    solver.realised, antenna.twist_angle, antenna.realise_sample,
    # the aircraft's view (view_run)
    exact.heading_to_ship, exact.rotate_x, exact.rotate_y, antenna.bearing_elevation_xp,
    antenna.view_sample)
solver.register_compiled()                   # the same registration, whichever comes first
_compiled.jitable(*_COMPILED)

_COMPILED_SOURCES = sorted({inspect.getsourcefile(f) for f in _COMPILED}
                           | {_xp.__file__, _compiled.__file__})
_Arm = solver._Arm


def _realise_run(lever_arm, pos, heading, roll, pitch, yaw, target, angles, err, twist, rng,
                 bore, los, f_true, every):
    """``antenna.realise_sample`` for each of the N samples: inputs (N, 3) and (N,),
    outputs ``err``, ``twist`` (N,) and, of every ``every``-th sample (0, every, 2 every,
    ..: M = ceil(N / every) of them), ``rng`` (M,), ``bore``, ``los``, ``f_true`` (3, M)."""
    arm = _Arm(lever_arm)
    i = 0
    q = 0
    for k in range(heading.shape[0]):
        e, tw, r, b, l, f = antenna.realise_sample(
            NUMBA, arm, (pos[k, 0], pos[k, 1], pos[k, 2]), heading[k],
            (roll[k], pitch[k], yaw[k]), (target[k, 0], target[k, 1], target[k, 2]),
            angles[k, 0], angles[k, 1], angles[k, 2])
        err[k] = e
        twist[k] = tw
        if i == 0:
            rng[q] = r
            for c in range(3):
                bore[c, q] = b[c]
                los[c, q] = l[c]
                f_true[c, q] = f[c]
            q += 1
        i += 1
        if i == every:
            i = 0


#: One signature, arrays of any layout ((N, 3) C arrays, (3, N) buffers seen as (N, 3)).
_REALISE_SIGNATURE = (
    "void(UniTuple(float64, 3), float64[:, :], float64[:], float64[:], float64[:], "
    "float64[:], float64[:, :], float64[:, :], float64[:], float64[:], float64[:], "
    "float64[:, :], float64[:, :], float64[:, :], int64)")
_realise_dispatcher = njit(cache=True, nogil=True, error_model="numpy")(_realise_run)
_realise_ready = False
_realise_lock = threading.Lock()


def _sources_digest() -> str:
    return _compiled.sources_digest(_COMPILED_SOURCES)


def _check_compiled_sources(kernel) -> None:
    """Empty ``kernel``'s on-disk cache when a file it compiles functions from has
    changed since the cache was written (numba itself checks only this file)."""
    _compiled.check_compiled_sources(kernel, _sources_digest())


def _realise_arrays(lever_arm, pos, heading, roll, pitch, yaw, target, angles, err, twist, rng,
                    bore, los, f_true, every):
    """``antenna.realise_sample`` on whole arrays (numpy, ``_xp.ARRAY``): the same
    functions as the kernel, vectorised, the same arguments as :func:`_realise_run`. Used
    only where numba cannot compile those functions (see :func:`realise_run`)."""
    e, tw, r, b, l, f = antenna.realise_sample(
        _xp.ARRAY, _Arm(lever_arm), tuple(pos[:, i] for i in range(3)), heading,
        (roll, pitch, yaw), tuple(target[:, i] for i in range(3)),
        angles[:, 0], angles[:, 1], angles[:, 2])
    err[:], twist[:], rng[:] = e, tw, r[::every]
    for i in range(3):
        bore[i], los[i], f_true[i] = b[i][::every], l[i][::every], f[i][::every]


#: Why the kernel could not be compiled (None: it is compiled, or not tried yet).
realise_unavailable: str | None = None


def realise_run(*args) -> None:
    """Run the realisation kernel (compiled or loaded on the first call).

    When numba cannot compile the functions the kernel composes because they are no longer
    plain functions (mutmut, ``tools/mutation/mutation``, wraps each one in a trampoline whose
    bytecode numba does not support), the same functions run on whole numpy arrays
    instead (:func:`_realise_arrays`: equal to a few ulp, slower), with one warning.
    """
    global _realise_ready, realise_unavailable
    if not _realise_ready and realise_unavailable is None:   # once decided, no lock
        with _realise_lock:                   # the first calls may come from several threads
            if not _realise_ready and realise_unavailable is None:
                realise_unavailable = _compiled.compile_or_explain(
                    _realise_dispatcher, _REALISE_SIGNATURE, _sources_digest(), "realisation")
                _realise_ready = realise_unavailable is None
    if _realise_ready:
        _realise_dispatcher(*args)
    else:
        _realise_arrays(*args)


# ------------------------------------------------------------------ the aircraft's view
@njit(cache=True, nogil=True, error_model="numpy")
def _view_run(heading, kc, roll, pitch, yaw, alpha, gamma, beta, azimuth, elevation, los, out):
    """``antenna.view_sample`` for each of the N samples: inputs (N,) and the line of
    sight (N, 3) (normalised here, as ``aircraft_view`` does), output (6, N)."""
    for k in range(heading.shape[0]):
        n = math.sqrt(los[k, 0] * los[k, 0] + los[k, 1] * los[k, 1] + los[k, 2] * los[k, 2])
        r = antenna.view_sample(NUMBA, heading[k], kc[k], (roll[k], pitch[k], yaw[k]),
                                 (los[k, 0] / n, los[k, 1] / n, los[k, 2] / n), alpha[k],
                                 gamma[k], beta[k], azimuth[k], elevation[k])
        for i in range(6):
            out[i, k] = r[i]


#: Why the view kernel could not be compiled (None: compiled, or not tried yet).
view_unavailable: str | None = None
_view_ready = False


def view_run(*args) -> bool:
    """Run the aircraft-view kernel (compiled or loaded from the cache on the first
    call); False, and nothing written, where numba cannot compile ``view_sample`` (a
    mutmut trampoline; one warning): the caller then takes the numpy path."""
    global _view_ready, view_unavailable
    if not _view_ready and view_unavailable is None:
        with _realise_lock:
            if not _view_ready and view_unavailable is None:
                _check_compiled_sources(_view_run)
                try:
                    _view_run(*args)
                except UnsupportedBytecodeError as exc:
                    view_unavailable = _compiled.explain_unavailable(exc, "aircraft-view",
                                                                     stacklevel=2)
                    return False
                _view_ready = True
                return True
    if not _view_ready:
        return False
    _view_run(*args)
    return True


def warm_up() -> None:
    """Compile (or load from the cache) every kernel on a tiny input, and ``solve``'s
    (``kinematics.solver.compiled_kernel``)."""
    solver.compiled_kernel()
    z3 = np.zeros(3)
    inf3 = np.full(3, np.inf)
    m = np.zeros((3, 2, 4))
    m[:, 0, 0] = 1.0
    m[:, 1, 1] = 1.0
    raw = np.zeros((3, 2))
    flags = np.zeros((3, 2), dtype=np.bool_)
    servo_run(raw, 0.01, np.ones(3), np.ones(3), np.ones(3), inf3, inf3, -inf3, inf3,
              np.zeros(3, dtype=np.bool_), m, m, m, np.ones(3, dtype=np.int64), z3.copy(),
              z3.copy(), z3.copy(), z3.copy(), np.zeros((3, 2)), np.zeros((3, 2)),
              np.zeros((3, 2)), flags.copy(), flags.copy(), flags.copy())
    # every memory layout the callers pass: C, F ((3, N) buffers seen as (N, 3)) and
    # non-contiguous (a slice of those)
    for layout in (np.zeros((2, 3)), np.zeros((3, 2)).T, np.zeros((3, 3)).T[1:]):
        column_peaks(layout)
        backward_differences(np.zeros((2, 3)), layout, 0.01, np.zeros((3, 2)).T,
                             np.zeros((3, 2)).T)
    hold = np.zeros((3, 2)).T
    first_order_hold(np.zeros((3, 3)), np.zeros((3, 3)), 0, 4, 2, hold)
    inhibit_run(np.zeros(2), np.zeros(2), 1.0, 0.5, 0.1, np.array([1.0, np.nan]),
                np.zeros(2, dtype=np.bool_))
    view_run(*(np.zeros(1) for _ in range(10)), np.ones((1, 3)), np.zeros((6, 1)))
    out = np.zeros((3, 1))
    realise_run((0.0, 0.0, 0.0), np.zeros((1, 3)), *(np.zeros(1) for _ in range(4)),
                np.ones((1, 3)), np.zeros((1, 3)), np.zeros(1), np.zeros(1), np.zeros(1),
                out, out.copy(), out.copy(), 1)
