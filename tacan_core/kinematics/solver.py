"""``solve``: command angles, gimbal angles and pointing error for ship states.

The solver validates the inputs, evaluates the chosen model (``exact.py`` or the printed
``paper.py``) for the state the command is computed for, and then measures the result on
the *true* geometry: the boresight that the commanded α, γ, β give with the true
attitude, against the true line of sight from the true platform centre.

Three paths evaluate the same closed forms: a single sample of Python numbers on floats
(``_xp.SCALAR``, microseconds), a batch of the exact model through a numba kernel
(:func:`_solve_run`, :func:`exact_sample` and :func:`realised` per sample, compiled on
first use and cached on disk) and, where numba cannot compile them and for the paper's
model, numpy ufuncs over the batch (``_xp.ARRAY``, the reference path). They agree to
1e-12 rad, whatever the batch (``tests/test_solve_exact.py``).
"""

from __future__ import annotations

import collections
import math
import threading
from dataclasses import dataclass
from typing import Any

import numpy as np

from . import exact, paper
from ._xp import ARRAY, SCALAR
from ..errors import InputError
from .geometry import Mast, ShipState, as_float_array, as_vector_array

__all__ = ["MODELS", "MIN_RANGE_M", "Solution", "SolutionFlags", "solve", "gimbal_angles_only",
           "boresight_of", "pointing_error_of", "Command", "command", "true_geometry",
           "realise_angles", "realised"]

#: The models ``solve`` knows: the consistent one and the paper's printed one.
MODELS = ("exact", "paper")
#: A target closer than this to the platform centre [m] has no direction: ValueError.
MIN_RANGE_M = 1e-6


@dataclass(slots=True)
class SolutionFlags:
    """Per-sample singularity flags, each a bool array of the solution's shape.

    zenith
        The line of sight is vertical (target at the zenith or nadir of the platform):
        the azimuth Ψk is undefined and set to 0; the boresight is still exact.
    gimbal_lock
        cos γ < ``exact.GIMBAL_LOCK_COS`` (|γ| within about 1e-9 rad of 90°): α and β
        turn about the same axis, α is set to 0 and β takes the whole rotation.
    """

    zenith: Any
    gimbal_lock: Any

    def as_dict(self) -> dict[str, Any]:
        return {"zenith": self.zenith, "gimbal_lock": self.gimbal_lock}


@dataclass(slots=True)
class Solution:
    """What ``solve`` returns. Shapes: ``S`` is the broadcast shape of the inputs.

    Attributes
    ----------
    azimuth, elevation : shape S
        Command angles Ψk (from the bow, toward starboard) and βk (up) [rad].
    alpha, gamma, beta : shape S
        Gimbal angles [rad]: α about the deck normal, γ cross-level, β elevation.
    platform_centre : shape S + (3,)
        The platform centre f [m, NED] that the model computed the command for.
    true_platform_centre : shape S + (3,)
        Where f really is: h plus the ship's rotation of the mast [m, NED].
    range : shape S
        Distance from the true platform centre to the target [m].
    pointing_error : shape S
        Angle [rad] between the realised boresight and the true line of sight.
    boresight, line_of_sight : shape S + (3,)
        Unit vectors [NED] of the realised boresight and of the true line of sight.
    flags : SolutionFlags
    """

    azimuth: Any
    elevation: Any
    alpha: Any
    gamma: Any
    beta: Any
    platform_centre: np.ndarray
    true_platform_centre: np.ndarray
    range: Any
    pointing_error: Any
    boresight: np.ndarray
    line_of_sight: np.ndarray
    flags: SolutionFlags

    @property
    def shape(self) -> tuple[int, ...]:
        return np.shape(self.azimuth)


def _add(u, v):
    return (u[0] + v[0], u[1] + v[1], u[2] + v[2])


def _sub(u, v):
    return (u[0] - v[0], u[1] - v[1], u[2] - v[2])


def true_geometry(xp, mast, h, heading, t1, target):
    """cos K, sin K, the mast r in heading axes, and the true line of sight (from the true
    platform centre to the target) in heading axes, for the true position ``h``, heading
    and attitude elements ``t1`` (:func:`exact.attitude_elements`).

    ``T1ᵀ r`` is the consistent form of the lever-arm displacement printed before eq. (18)
    (errata E10): f = h + Rz(K)ᵀ T1ᵀ r."""
    ck, sk = xp.cos(heading), xp.sin(heading)
    r_true = exact.ship_to_heading(t1, mast.lever_arm)
    los_true = _sub(exact.geo_to_heading(ck, sk, _sub(target, h)), r_true)
    return ck, sk, r_true, los_true


_true_geometry = true_geometry        # the name docs/equations.md and older callers use


def _realise(xp, t1, los_true, alpha, gamma, beta, trig=None):
    """The realisation step on components: the boresight that α, γ, β give on the true
    ship, in heading axes, ``T1ᵀ T(α, γ, β)ᵀ e_x`` (eqs. 10, 12), and its angle [rad] to
    the true line of sight ``los_true`` (heading axes). The one place this step is
    written: :func:`solve`, :func:`realised` (the realisation stage, compiled by numba),
    :func:`boresight_of` and :func:`pointing_error_of` call it."""
    b_head = exact.ship_to_heading(t1, exact.boresight_in_ship(xp, alpha, gamma, beta, trig))
    return b_head, exact.angle_between(xp, b_head, los_true)


def exact_sample(xp, mast, h, heading, att, target, h_cmd, heading_cmd, lever_arm, same_state):
    """The exact model's command on components, with the true geometry it is measured on:
    one sample on floats (``_xp.SCALAR`` or, compiled, ``_compiled.NUMBA``) or whole
    arrays (``_xp.ARRAY``). The one place the exact command is composed.

    ``h``, ``target`` 3-tuples [m, NED], ``heading`` K and ``att`` (φ, θ, ψ) [rad] of the
    true ship; ``h_cmd``, ``heading_cmd`` the state the command is for, unused where
    ``same_state`` (the command is then for the true state). ``mast`` is anything with a
    ``lever_arm``. Returns ``(azimuth, elevation, alpha, gamma, beta, f_cmd, dist_cmd,
    zenith, gimbal_lock, (ck, sk, t1, r_true, los_true), range)``: the command (eqs. 1, 3,
    13-15 and their compensated forms, see :func:`_evaluate`), cos and sin of the true
    heading, the true attitude elements, mast and line of sight in heading axes
    (:func:`true_geometry`) and the length of that line of sight [m].
    """
    trig = exact.attitude_trig(xp, att[0], att[1], att[2])
    t1 = exact.attitude_elements(trig)
    ck, sk, r_true, los_true = true_geometry(xp, mast, h, heading, t1, target)
    if same_state:
        h_cmd, ckc, skc = h, ck, sk
    else:
        ckc, skc = xp.cos(heading_cmd), xp.sin(heading_cmd)
    r_cmd = r_true if lever_arm else mast.lever_arm
    if lever_arm and same_state:
        los_cmd = los_true
    else:
        los_cmd = _sub(exact.geo_to_heading(ckc, skc, _sub(target, h_cmd)), r_cmd)
    azimuth, elevation, dist_cmd, zenith, cmd_trig = exact.command_angles(xp, los_cmd)
    f_cmd = _add(h_cmd, exact.heading_to_geo(ckc, skc, r_cmd))
    alpha, gamma, beta, lock = exact.gimbal_angles(xp, cmd_trig, trig)
    if lever_arm and same_state:
        # the command's line of sight is the true one: its length, computed the same way
        # (command_angles: hypot(hypot(x, y), z)), is the same number
        rng = dist_cmd
    else:
        rng = xp.hypot(xp.hypot(los_true[0], los_true[1]), los_true[2])
    return (azimuth, elevation, alpha, gamma, beta, f_cmd, dist_cmd, zenith, lock,
            (ck, sk, t1, r_true, los_true), rng)


def _evaluate(xp, mast, h, heading, att, target, h_cmd, heading_cmd, lever_arm, model,
              realise=True):
    """The whole computation on components; returns a dict of raw outputs.

    The corrections (18), (19) and (25), (26) are never formed as differences: the
    command is computed directly for the centre it is meant for (the displaced f with
    ``lever_arm``, the reference's h and K otherwise), which is what adding them back in
    (20)–(22) and (27)–(29) amounts to (errata E14, E20).

    With ``realise=False`` only the command (angles, f, flags and distances: what the
    command stage and the rate stencil of ``simulate`` need) is returned.
    """
    if h_cmd is None:                      # the command is for the true state
        h_cmd, heading_cmd = h, heading
    same_state = h_cmd is h and heading_cmd is heading
    if model == "exact":
        (azimuth, elevation, alpha, gamma, beta, f_cmd, dist_cmd, zenith, lock,
         (ck, sk, t1, r_true, los_true), rng) = exact_sample(
            xp, mast, h, heading, att, target, h_cmd, heading_cmd, lever_arm, same_state)
    else:
        roll, pitch, yaw = att
        t1 = exact.attitude_elements(exact.attitude_trig(xp, roll, pitch, yaw))
        ck, sk, r_true, los_true = true_geometry(xp, mast, h, heading, t1, target)
        h_eff = h_cmd
        if lever_arm:
            h_eff = _add(h_cmd, paper.printed_displacement(t1, mast))
        azimuth, elevation, f_cmd, zenith = paper.command_angles(h_eff, heading_cmd, target, mast)
        dist_cmd = np.sqrt(sum((t - f) ** 2 for t, f in zip(target, f_cmd)))
        alpha, gamma, beta = paper.gimbal_angles(azimuth, elevation, roll, pitch, yaw)
        lock = np.cos(gamma) < exact.GIMBAL_LOCK_COS
        rng = xp.hypot(xp.hypot(los_true[0], los_true[1]), los_true[2])
    if not realise:
        return dict(azimuth=azimuth, elevation=elevation, alpha=alpha, gamma=gamma, beta=beta,
                    f_cmd=f_cmd, range=rng, dist_cmd=dist_cmd, zenith=zenith, gimbal_lock=lock)
    return dict(azimuth=azimuth, elevation=elevation, alpha=alpha, gamma=gamma, beta=beta,
                f_cmd=f_cmd, range=rng, dist_cmd=dist_cmd, zenith=zenith, gimbal_lock=lock,
                **_without(realise_angles(xp, h, ck, sk, t1, r_true, los_true, rng, alpha, gamma,
                                          beta), "boresight_heading"))


def _without(d, key):
    d.pop(key)
    return d


def realise_angles(xp, h, ck, sk, t1, r_true, los_true, rng, alpha, gamma, beta):
    """Put gimbal angles on the true ship and measure them against the true line of sight.

    ``h``, ``ck``, ``sk``, ``t1``, ``r_true``, ``los_true`` are the true position, cos and
    sin of the true heading, the true attitude elements, the mast and the line of sight in
    heading axes (:func:`true_geometry`), ``rng`` the length of ``los_true``. Returns a
    dict: ``pointing_error`` [rad], ``f_true`` (the true platform centre [m, NED]),
    ``boresight`` (unit, NED), ``line_of_sight`` (unit, NED) and ``boresight_heading``
    (the boresight in heading axes): :func:`realised` by name.
    """
    error, f_true, b_head, bore, los = realised(
        xp, h, ck, sk, t1, r_true, los_true, rng, alpha, gamma, beta,
        exact.gimbal_trig(xp, alpha, gamma, beta))
    return dict(pointing_error=error, f_true=f_true, boresight_heading=b_head, boresight=bore,
                line_of_sight=los)


def realised(xp, h, ck, sk, t1, r_true, los_true, rng, alpha, gamma, beta, trig):
    """:func:`realise_angles` as a tuple ``(pointing_error, f_true, boresight_heading,
    boresight, line_of_sight)``, given ``trig`` = :func:`exact.gimbal_trig` of α, γ, β:
    the form that compiles with numba (the realisation stage's per-sample kernel)."""
    b_head, error = _realise(xp, t1, los_true, alpha, gamma, beta, trig)
    f_true = _add(h, exact.heading_to_geo(ck, sk, r_true))
    los_geo = exact.heading_to_geo(ck, sk, los_true)
    d = xp.divisor(rng)
    return (error, f_true, b_head, exact.heading_to_geo(ck, sk, b_head),
            (los_geo[0] / d, los_geo[1] / d, los_geo[2] / d))


def _check_range(raw, shape):
    close = np.asarray((raw["dist_cmd"] < MIN_RANGE_M) | (raw["range"] < MIN_RANGE_M))
    if not close.any():
        return
    d = np.broadcast_to(np.minimum(raw["dist_cmd"], raw["range"]), shape)
    if shape == ():
        raise InputError("target", f"at the platform centre (distance {float(d):.3g} m "
                                   f"< {MIN_RANGE_M} m)")
    close = np.broadcast_to(close, shape)
    idx = [tuple(int(i) for i in row) for row in np.argwhere(close)[:5]]
    raise InputError(
        "target", f"at the platform centre (distance < {MIN_RANGE_M} m) at samples "
        f"{idx}, distances {[float(d[i]) for i in idx]} m", [i[0] for i in idx if i])


# --------------------------------------------------------------------- fast path
_NUMBER = (float, int)


def _scalar3(v):
    if type(v) in (tuple, list) and len(v) == 3:
        x, y, z = v
        if type(x) in _NUMBER and type(y) in _NUMBER and type(z) in _NUMBER:
            x, y, z = float(x), float(y), float(z)
            if math.isfinite(x + y + z):
                return (x, y, z)
    return None


def _scalar1(v):
    if type(v) in _NUMBER:
        v = float(v)
        if math.isfinite(v):
            return v
    return None


def _scalar_state(state: ShipState):
    h = _scalar3(state.position)
    vals = (_scalar1(state.heading), _scalar1(state.roll), _scalar1(state.pitch),
            _scalar1(state.yaw))
    if h is None or None in vals:
        return None
    return h, vals


def _solve_scalar(mast, ship, target, lever_arm, reference):
    s = _scalar_state(ship)
    t = _scalar3(target)
    r = _scalar_state(reference) if reference is not None else s
    if s is None or t is None or r is None:
        return None
    h, (heading, roll, pitch, yaw) = s
    raw = _evaluate(SCALAR, mast, h, heading, (roll, pitch, yaw), t,
                    h if reference is None else r[0],
                    heading if reference is None else r[1][0], lever_arm, "exact")
    if raw["dist_cmd"] < MIN_RANGE_M or raw["range"] < MIN_RANGE_M:
        _check_range(raw, ())
    vectors = np.array((raw["f_cmd"], raw["f_true"], raw["boresight"], raw["line_of_sight"]))
    return Solution(
        azimuth=raw["azimuth"], elevation=raw["elevation"], alpha=raw["alpha"],
        gamma=raw["gamma"], beta=raw["beta"], platform_centre=vectors[0],
        true_platform_centre=vectors[1], range=raw["range"],
        pointing_error=raw["pointing_error"], boresight=vectors[2], line_of_sight=vectors[3],
        flags=SolutionFlags(raw["zenith"], raw["gimbal_lock"]))


# --------------------------------------------------------------------- array path
def _array_state(prefix: str, state: ShipState):
    pos = as_vector_array(f"{prefix}.position", state.position)
    return ((pos[..., 0], pos[..., 1], pos[..., 2]), as_float_array(f"{prefix}.heading", state.heading),
            tuple(as_float_array(f"{prefix}.{n}", getattr(state, n)) for n in ("roll", "pitch", "yaw")))


#: Large batches are evaluated in blocks of this many samples, each one vectorised: the
#: temporaries then stay in the CPU cache (about 1.5x faster at 10^6 samples).
CHUNK_SAMPLES = 16384

_VECTORS = ("f_cmd", "f_true", "boresight", "line_of_sight")


def _evaluate_in_chunks(mast, h, heading, att, t, h_cmd, heading_cmd, lever_arm, shape,
                        same_state, realise):
    n = math.prod(shape)

    def flat(a):
        return np.broadcast_to(a, shape).reshape(n)

    h, t, att = tuple(map(flat, h)), tuple(map(flat, t)), tuple(map(flat, att))
    heading = flat(heading)
    if same_state:
        h_cmd, heading_cmd = h, heading
    else:
        h_cmd, heading_cmd = tuple(map(flat, h_cmd)), flat(heading_cmd)
    out: dict[str, Any] = {}
    for start in range(0, n, CHUNK_SAMPLES):
        sl = slice(start, start + CHUNK_SAMPLES)
        raw = _evaluate(ARRAY, mast, tuple(c[sl] for c in h), heading[sl],
                        tuple(c[sl] for c in att), tuple(c[sl] for c in t),
                        None if same_state else tuple(c[sl] for c in h_cmd),
                        None if same_state else heading_cmd[sl], lever_arm, "exact", realise)
        if not out:
            out = {k: (tuple(np.empty(n) for _ in range(3)) if k in _VECTORS else
                       np.empty(n, dtype=np.asarray(v).dtype)) for k, v in raw.items()}
        for k, v in raw.items():
            if k in _VECTORS:
                for dst, src in zip(out[k], v):
                    dst[sl] = src
            else:
                out[k][sl] = v
    return {k: (tuple(c.reshape(shape) for c in v) if k in _VECTORS else v.reshape(shape))
            for k, v in out.items()}


# --------------------------------------------------------------------- compiled path
def _solve_run(xp, lever_arm_m, same_state, lever_arm, realise, hx, hy, hz, heading, roll,
               pitch, yaw, tx, ty, tz, cx, cy, cz, cheading, azimuth, elevation, alpha, gamma,
               beta, rng, zenith, lock, f_cmd, error, f_true, bore, los):
    """:func:`exact_sample` and, with ``realise``, :func:`realised` for each of the N
    samples, compiled by numba with ``xp = _compiled.NUMBA``: the exact model's array path.

    Inputs (N,) components of h, K, φ, θ, ψ, the target and (unless ``same_state``) the
    reference's h and K; outputs (N,) and (N, 3) (the realisation's (0, 3) where not
    ``realise``). Returns how many samples have the target within ``MIN_RANGE_M`` of the
    commanded or the true platform centre (the caller then reports them)."""
    arm = _Arm(lever_arm_m)
    close = 0
    for k in range(heading.shape[0]):
        h = (hx[k], hy[k], hz[k])
        (az, el, a, g, b, f, d, zen, lk, (ck, sk, t1, r_true, los_true), r) = exact_sample(
            xp, arm, h, heading[k], (roll[k], pitch[k], yaw[k]), (tx[k], ty[k], tz[k]),
            (cx[k], cy[k], cz[k]), cheading[k], lever_arm, same_state)
        azimuth[k], elevation[k], alpha[k], gamma[k], beta[k] = az, el, a, g, b
        rng[k], zenith[k], lock[k] = r, zen, lk
        for i in range(3):
            f_cmd[k, i] = f[i]
        if d < MIN_RANGE_M or r < MIN_RANGE_M:
            close += 1
        if realise:
            e, ft, _, bo, lo = realised(xp, h, ck, sk, t1, r_true, los_true, r, a, g, b,
                                        exact.gimbal_trig(xp, a, g, b))
            error[k] = e
            for i in range(3):
                f_true[k, i], bore[k, i], los[k, i] = ft[i], bo[i], lo[i]
    return close


#: ``mast`` inside a kernel: anything with a ``lever_arm`` (3-tuple, ship axes [m]).
_Arm = collections.namedtuple("_Arm", "lever_arm")
#: The compiled :func:`_solve_run` (None: not built yet), or why it cannot be.
_kernel = None
solve_unavailable: str | None = None
_kernel_lock = threading.Lock()


def register_compiled():
    """Let numba compile the functions :func:`_solve_run` composes (each written once, for
    every namespace; ``platform/_kernels.py`` composes some of them too): its two per-sample
    compositions, :func:`exact_sample` and :func:`realised`, inlined into the loop.
    Returns them all."""
    from . import _compiled, _xp

    leaves = (exact.attitude_trig, exact.attitude_elements, exact.ship_to_heading,
              exact.geo_to_heading, exact.heading_to_geo, exact.command_angles,
              exact.boresight_in_ship, exact.angle_between, _xp.wrap_pi, _add, _sub,
              true_geometry, _realise)
    inlined = (exact_sample, realised, exact.gimbal_angles, exact.gimbal_trig)
    _compiled.jitable(*leaves)
    _compiled.jitable(*inlined, inline=True)
    return leaves + inlined


def compiled_kernel():
    """The exact model's compiled kernel (compiled, or loaded from numba's cache, on the
    first call), or None where numba cannot compile the functions it composes (a mutmut
    trampoline: :attr:`solve_unavailable` says why; the numpy path is then used)."""
    global _kernel, solve_unavailable
    if _kernel is not None or solve_unavailable is not None:
        return _kernel
    with _kernel_lock:                     # the first calls may come from several threads
        if _kernel is None and solve_unavailable is None:
            import inspect

            from numba import njit, types

            from . import _compiled, _xp

            sources = sorted({inspect.getsourcefile(f) for f in register_compiled()}
                             | {_xp.__file__, _compiled.__file__})
            f8, ro = types.float64, types.Array(types.float64, 1, "A", readonly=True)
            out, vec = types.float64[::1], types.float64[:, ::1]
            flag, b = types.boolean[::1], types.boolean
            signature = types.int64(_compiled.NAMESPACE_TYPE, types.UniTuple(f8, 3), b, b, b,
                                    *[ro] * 14, *[out] * 6, flag, flag, vec, out, vec, vec, vec)
            kernel = njit(cache=True, nogil=True, error_model="numpy")(_solve_run)
            solve_unavailable = _compiled.compile_or_explain(
                kernel, signature, _compiled.sources_digest(sources), "solver")
            if solve_unavailable is None:
                _kernel = kernel
    return _kernel


def _solve_compiled(kernel, mast, h, heading, att, t, h_cmd, heading_cmd, lever_arm, shape,
                    same_state, realise):
    """The array path of the exact model through the compiled kernel: the outputs as
    arrays of ``shape`` (``S + (3,)`` for vectors); None where a target is within
    ``MIN_RANGE_M`` of the platform centre (the numpy path then reports it)."""
    from ._compiled import NUMBA

    n = math.prod(shape)

    def flat(a):
        return np.broadcast_to(a, shape).reshape(n)

    h, t, att, heading = tuple(map(flat, h)), tuple(map(flat, t)), tuple(map(flat, att)), \
        flat(heading)
    if same_state:
        h_cmd, heading_cmd = h, heading
    else:
        h_cmd, heading_cmd = tuple(map(flat, h_cmd)), flat(heading_cmd)
    # the outputs in their final shapes, written by the kernel through flat views
    raw = {k: np.empty(shape) for k in ("azimuth", "elevation", "alpha", "gamma", "beta",
                                        "range")}
    raw.update(zenith=np.empty(shape, dtype=bool), gimbal_lock=np.empty(shape, dtype=bool),
               f_cmd=np.empty(shape + (3,)))
    vectors = ("f_true", "boresight", "line_of_sight")
    unused = np.empty((0, 3))                 # the realisation's outputs, not wanted
    if realise:
        raw.update(pointing_error=np.empty(shape), **{k: np.empty(shape + (3,)) for k in vectors})
    close = kernel(NUMBA, tuple(float(v) for v in mast.lever_arm), same_state, lever_arm,
                   realise, *h, heading, *att, *t, *h_cmd, heading_cmd,
                   *(raw[k].reshape(n) for k in ("azimuth", "elevation", "alpha", "gamma",
                                                 "beta", "range", "zenith", "gimbal_lock")),
                   raw["f_cmd"].reshape(n, 3),
                   raw["pointing_error"].reshape(n) if realise else unused[:, 0],
                   *(raw[k].reshape(n, 3) if realise else unused for k in vectors))
    return None if close else raw


def _solve_array(mast, ship, target, lever_arm, model, reference, realise=True, compiled=True):
    h, heading, att = _array_state("ship", ship)
    tgt = as_vector_array("target", target)
    t = (tgt[..., 0], tgt[..., 1], tgt[..., 2])
    if reference is None:
        h_cmd, heading_cmd = h, heading
        ref_shapes = {}
    else:
        h_cmd, heading_cmd, _ = _array_state("reference", reference)
        ref_shapes = {"reference.position": np.shape(h_cmd[0]) + (3,),
                      "reference.heading": np.shape(heading_cmd)}
    shapes = {"ship.position": np.shape(h[0]) + (3,), "ship.heading": np.shape(heading),
              "ship.roll": np.shape(att[0]), "ship.pitch": np.shape(att[1]),
              "ship.yaw": np.shape(att[2]), "target": np.shape(t[0]) + (3,), **ref_shapes}
    try:
        shape = np.broadcast_shapes(*[s[:-1] if n.endswith(("position", "target")) else s
                                      for n, s in shapes.items()])
    except ValueError:
        listed = ", ".join(f"{n} {s}" for n, s in shapes.items())
        raise InputError("ship", f"batch shapes do not broadcast: {listed}") from None
    kernel = compiled_kernel() if compiled and model == "exact" else None
    if kernel is not None:
        raw = _solve_compiled(kernel, mast, h, heading, att, t, h_cmd, heading_cmd, lever_arm,
                              shape, reference is None, realise)
        if raw is not None:
            return _as_solution(raw, shape) if realise else {
                k: raw[k] for k in ("azimuth", "elevation", "alpha", "gamma", "beta", "f_cmd",
                                    "zenith", "gimbal_lock")}
    with np.errstate(invalid="ignore", divide="ignore"):
        if model == "exact" and math.prod(shape) > CHUNK_SAMPLES:
            raw = _evaluate_in_chunks(mast, h, heading, att, t, h_cmd, heading_cmd,
                                      lever_arm, shape, reference is None, realise)
        else:
            raw = _evaluate(ARRAY, mast, h, heading, att, t, h_cmd, heading_cmd, lever_arm,
                            model, realise)
    _check_range(raw, shape)
    if not realise:
        # f as an (..., 3) view of a (3, ...) array: written one component at a time
        return {k: (np.moveaxis(np.stack([np.broadcast_to(x, shape) for x in raw[k]]), 0, -1)
                    if k == "f_cmd" else np.broadcast_to(raw[k], shape))
                for k in ("azimuth", "elevation", "alpha", "gamma", "beta", "f_cmd", "zenith",
                          "gimbal_lock")}

    def full(x):
        x = np.broadcast_to(x, shape)
        return x[()] if shape == () else np.array(x)

    def vec(c):
        return np.stack([np.broadcast_to(x, shape) for x in c], axis=-1)

    return _as_solution({k: vec(v) if k in _VECTORS else full(v) for k, v in raw.items()},
                        shape)


def _as_solution(raw, shape):
    """A :class:`Solution` of outputs that have their final shapes (``S``, ``S + (3,)``);
    floats and bools where ``S = ()``."""
    def one(x):
        return x[()] if shape == () else x

    return Solution(
        azimuth=one(raw["azimuth"]), elevation=one(raw["elevation"]), alpha=one(raw["alpha"]),
        gamma=one(raw["gamma"]), beta=one(raw["beta"]), platform_centre=raw["f_cmd"],
        true_platform_centre=raw["f_true"], range=one(raw["range"]),
        pointing_error=one(raw["pointing_error"]), boresight=raw["boresight"],
        line_of_sight=raw["line_of_sight"],
        flags=SolutionFlags(one(raw["zenith"]), one(raw["gimbal_lock"])))


def _realised(mast, ship, target, alpha, gamma, beta):
    """Validated, broadcast inputs of the realisation step; returns (b_head, error, K trig, shape)."""
    if not isinstance(ship, ShipState):
        raise InputError("ship", f"expected a ShipState, got {type(ship).__name__}")
    h, heading, att = _array_state("ship", ship)
    gimbal = tuple(as_float_array(n, v) for n, v in (("alpha", alpha), ("gamma", gamma),
                                                      ("beta", beta)))
    parts = [h[0], heading, *att, *gimbal]
    if target is not None:
        tgt = as_vector_array("target", target)
        target = (tgt[..., 0], tgt[..., 1], tgt[..., 2])
        parts.append(target[0])
    try:
        shape = np.broadcast_shapes(*(np.shape(p) for p in parts))
    except ValueError:
        raise InputError("alpha", "the gimbal angles, ship and target do not broadcast: "
                         + ", ".join(str(np.shape(p)) for p in parts)) from None
    trig = exact.attitude_trig(ARRAY, *att)
    t1 = exact.attitude_elements(trig)
    ck, sk = np.cos(heading), np.sin(heading)
    los = (1.0, 0.0, 0.0) if target is None else \
        true_geometry(ARRAY, mast, h, heading, t1, target)[3]
    b_head, error = _realise(ARRAY, t1, los, *gimbal)
    return b_head, error, (ck, sk), shape


def boresight_of(ship: ShipState, alpha, gamma, beta) -> np.ndarray:
    """The unit boresight [NED] that gimbal angles α, γ, β [rad] give on ``ship``.

    ``Rz(K)ᵀ T1ᵀ T(α, γ, β)ᵀ e_x``: the antenna's x axis (eq. 12) carried through the
    ship's attitude (eq. 10) and heading into geographic axes. This is the realisation
    step of :func:`solve`, for angles that come from elsewhere (a servo's output).

    Parameters
    ----------
    ship : ShipState
        The true ship state(s): heading K and attitude φ, θ, ψ [rad] (the position is
        not used).
    alpha, gamma, beta : array_like
        Gimbal angles [rad]; broadcast with the ship's fields to the shape ``S``.

    Returns
    -------
    ndarray, shape ``S + (3,)``
    """
    b_head, _, (ck, sk), shape = _realised(None, ship, None, alpha, gamma, beta)
    return np.stack([np.broadcast_to(c, shape)
                     for c in exact.heading_to_geo(ck, sk, b_head)], axis=-1)


def pointing_error_of(mast: Mast, ship: ShipState, target, alpha, gamma, beta) -> np.ndarray:
    """The angle [rad] between :func:`boresight_of` and the true line of sight.

    The line of sight runs from the true platform centre ``h + Rz(K)ᵀ T1ᵀ r`` to the
    target; the angle is ``atan2(|b × l|, b · l)``. ``solve(...).pointing_error`` is this
    function at ``solve``'s own α, γ, β.

    Parameters
    ----------
    mast : Mast
    ship : ShipState
        The true ship state(s).
    target : array_like, shape (3,) or (..., 3)
        A [m, NED].
    alpha, gamma, beta : array_like
        Gimbal angles [rad].

    Returns
    -------
    ndarray, shape ``S`` (the broadcast shape of every input)
    """
    if not isinstance(mast, Mast):
        raise InputError("mast", f"expected a Mast, got {type(mast).__name__}")
    _, error, _, shape = _realised(mast, ship, target, alpha, gamma, beta)
    return np.array(np.broadcast_to(error, shape))


def _check_options(mast, ship, lever_arm, model, reference):
    if not isinstance(mast, Mast):
        raise InputError("mast", f"expected a Mast, got {type(mast).__name__}")
    if not isinstance(ship, ShipState):
        raise InputError("ship", f"expected a ShipState, got {type(ship).__name__}")
    if reference is not None and not isinstance(reference, ShipState):
        raise InputError("reference", f"expected a ShipState or None, got {type(reference).__name__}")
    if model not in MODELS:
        raise InputError("model", f"must be one of {MODELS}, got {model!r}")
    if not isinstance(lever_arm, (bool, np.bool_)):
        raise InputError("lever_arm", f"expected a bool, got {type(lever_arm).__name__}")


@dataclass(slots=True)
class Command:
    """What :func:`command` returns: the command part of a :class:`Solution`, arrays of
    the broadcast shape ``S``.

    Attributes
    ----------
    azimuth, elevation : shape S
        Ψk, βk [rad].
    alpha, gamma, beta : shape S
        Gimbal angles [rad].
    platform_centre : shape S + (3,)
        The platform centre f [m, NED] the command was computed for.
    flags : SolutionFlags
    """

    azimuth: Any
    elevation: Any
    alpha: Any
    gamma: Any
    beta: Any
    platform_centre: np.ndarray
    flags: SolutionFlags


def command(mast: Mast, ship: ShipState, target, lever_arm: bool = True, model: str = "exact",
            reference: ShipState | None = None) -> Command:
    """The command of :func:`solve` (command and gimbal angles, f, flags) without the
    realisation on the true ship (pointing error, boresight, ...): about 30 % cheaper.
    Same arguments and errors; always arrays."""
    _check_options(mast, ship, lever_arm, model, reference)
    raw = _solve_array(mast, ship, target, bool(lever_arm), model, reference, realise=False)
    return Command(azimuth=raw["azimuth"], elevation=raw["elevation"], alpha=raw["alpha"],
                   gamma=raw["gamma"], beta=raw["beta"], platform_centre=raw["f_cmd"],
                   flags=SolutionFlags(raw["zenith"], raw["gimbal_lock"]))


def gimbal_angles_only(mast: Mast, ship: ShipState, target, lever_arm: bool = True,
                       model: str = "exact", reference: ShipState | None = None):
    """``(alpha, gamma, beta)`` [rad] of :func:`solve`, without the realisation on the true
    ship (pointing error, boresight, ...): about 30 % cheaper. Same arguments and errors."""
    c = command(mast, ship, target, lever_arm, model, reference)
    return c.alpha, c.gamma, c.beta


def solve(mast: Mast, ship: ShipState, target, lever_arm: bool = True, model: str = "exact",
          reference: ShipState | None = None) -> Solution:
    """Command and gimbal angles that aim the antenna at ``target``, and their error.

    Parameters
    ----------
    mast : Mast
        S, P, H of the platform.
    ship : ShipState
        The true ship state(s): h [m, NED], K, φ, θ, ψ [rad].
    target : array_like, shape (3,) or (..., 3)
        The target A [m, NED].
    lever_arm : bool
        Compensate the platform's displacement by the ship's rotation (paper section 5).
        Off: the command is computed for the section-3 platform centre (attitude ignored).
    model : {"exact", "paper"}
        ``"exact"``: the consistent model. ``"paper"``: the printed equations (1)-(3),
        (13)-(15) and, with ``lever_arm``, (16)-(22), with typographic damage repaired.
    reference : ShipState, optional
        The position and heading the command is computed for, while the ship is really at
        ``ship`` (paper section 6 without translation compensation). The attitude always
        comes from ``ship``. Default: the ship's own state (translation compensated).

    Returns
    -------
    Solution
        Arrays of the broadcast shape ``S``; for a single sample given as Python numbers
        and 3-tuples (the fast path), floats, bools and (3,) arrays.

    Raises
    ------
    ValueError
        A message naming the field for non-finite or malformed input, unknown ``model``,
        shapes that do not broadcast, a target within ``MIN_RANGE_M`` of the platform
        centre, or (``model="paper"``) samples where the printed equations are undefined.
    """
    _check_options(mast, ship, lever_arm, model, reference)
    if model == "exact":
        sol = _solve_scalar(mast, ship, target, bool(lever_arm), reference)
        if sol is not None:
            return sol
    return _solve_array(mast, ship, target, bool(lever_arm), model, reference)
