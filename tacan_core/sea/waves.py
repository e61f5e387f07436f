"""Irregular seas and recorded motion: wave spectra, sea states, directional spreading, the
ship's irregular six-degree-of-freedom motion through its RAOs, and replayed logs.

Units: radians, metres, seconds. See docs/seas.md for the formulas, sources and
validation figures.

- Spectra (:func:`jonswap`, :func:`pierson_moskowitz`) in the DNV-RP-C205 (2010) form;
  γ by the DNV rule when not given; :func:`sea_state` from the NATO table (Bales 1983).
- Spreading: cos^2s about the mean direction, one direction per component.
- :class:`IrregularMotion`: a sum of ``components`` regular waves, each moving the ship
  through the vessel's complex RAO at the encounter frequency
  ω_e = ω − ω² U cos β / g. The component frequencies are drawn in bins of equal energy
  of the wave *and* response spectra (so that a narrow roll resonance gets its share),
  uniformly within each bin; amplitudes are √(2 S(ω_i) Δω_i) (deterministic, so the
  variance of the realisation is the quadrature of the spectrum), phases uniform.
  ``numpy.random.default_rng(seed)`` draws, in this order, the in-bin positions, the
  phases, the positions within the direction strata and the permutation that assigns
  the strata to the frequencies: one seed gives the same series on every machine.
- :class:`RecordedMotion`: a log of a motion reference unit, replayed by cubic Hermite
  interpolation.

What it cannot do: the relative wave heading is fixed (the wave field turns with the
ship: on a turning track the real heading to the waves changes by the turned angle,
which this model ignores); the ship's speed through the water is the ``speed`` given
here, which must match the track's; deep water (k = ω²/g); linear waves and responses.
"""

from __future__ import annotations

import contextlib
import csv
import functools
import math
import threading
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..kinematics.geometry import as_float_array, check_scalar
from .spectra import (GRAVITY, MAX_SPREADING, SEA_STATES, SPECTRA, Spectrum, _check_spreading,  # noqa: F401
                      _spreading_quantile, dnv_gamma, encounter_frequency, jonswap,
                      pierson_moskowitz, quadrature_frequencies, response_variance_density,
                      sea_state, spreading_density, spreading_quadrature)
from .hull import HullVessel, vessel_from_capytaine
from .rao import DOF, Vessel
from .vessels import ParametricVessel, TableVessel, vessel, vessel_from_mss

__all__ = ["Spectrum", "jonswap", "pierson_moskowitz", "dnv_gamma", "sea_state", "SEA_STATES",
           "spreading_density", "spreading_quadrature", "IrregularMotion", "RecordedMotion",
           "vessel", "vessel_from_mss", "vessel_from_capytaine", "Vessel", "TableVessel",
           "ParametricVessel", "HullVessel", "DOF",
           "response_variance_density", "encounter_frequency", "MAX_COMPONENTS", "MAX_SPREADING"]

#: Most components of a realisation.
MAX_COMPONENTS = 5000


# ---------------------------------------------------------------------- realisation
def _check_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise InputError("seed", f"must be an integer >= 0, got {seed!r}")
    return int(seed)


def _uniform_grid(t: np.ndarray) -> tuple[float, float] | None:
    """(t0, dt) when ``t`` (1-D, >= 2 samples) is t0 + k dt to within 8 ulp of max |t|."""
    n = t.size
    dt = (t[-1] - t[0]) / (n - 1)
    if not dt > 0:
        return None
    k = np.arange(n)
    tol = 8 * np.finfo(float).eps * max(float(np.max(np.abs(t))), abs(dt))
    if float(np.max(np.abs(t - (t[0] + k * dt)))) > tol:
        return None
    return float(t[0]), float(dt)


#: Most samples per block of the blocked evaluation (see :func:`harmonic_sum`).
_BLOCK = 1024
#: Below this many samples the sum is evaluated directly.
_DIRECT = 4096


def _block_samples(n: int) -> int:
    """B of the blocked sum: the power of two nearest 2√N, at most 1024 (128 from 4096
    samples, 256 for 30 000, 1024 from about 190 000). (N/B + B)·M complex exponentials
    are fewest at B = √N; a B above it shortens the other factor's construction
    (M·D·N/B products), and 2√N was the fastest for D = 3, 6 and 12 rows at 30 000
    samples (``bench/design_run.py``'s stages)."""
    return int(min(_BLOCK, 1 << round(math.log2(2.0 * math.sqrt(n)))))


#: Largest factor [bytes] :func:`harmonic_sum` keeps for the next sum (four of each kind
#: at most: 32 MB); larger ones (thousands of components, 10^6 samples) are recomputed.
_KEEP_BYTES = 4 * 2 ** 20


def _within_block(omega_key: bytes, b: int, dt: float) -> np.ndarray:
    """[cos ωτ_j, −sin ωτ_j] (B × 2M) for τ_j = j dt, j < B, read-only: the factor every
    sum over a grid of step ``dt`` shares (the motion stage's attitude, translation and
    sensor evaluate it for the same ω and dt; the last few small ones are kept)."""
    if len(omega_key) * 2 * b > _KEEP_BYTES:
        return _within_block_of(omega_key, b, dt)
    return _within_block_kept(omega_key, b, dt)


def _within_block_of(omega_key: bytes, b: int, dt: float) -> np.ndarray:
    p = np.exp(1j * np.outer(np.arange(b) * dt, np.frombuffer(omega_key)))
    pm = np.concatenate([p.real, -p.imag], axis=1)
    pm.setflags(write=False)
    return pm


def _block_starts(omega_key: bytes, t0: float, step: float, nb: int) -> np.ndarray:
    """e^{iωT_b} (M × nb) for T_b = t0 + b·step, read-only (shared by the sums over the
    same times: the attitude and the translation; the last few small ones are kept)."""
    if len(omega_key) * 2 * nb > _KEEP_BYTES:
        return _block_starts_of(omega_key, t0, step, nb)
    return _block_starts_kept(omega_key, t0, step, nb)


def _block_starts_of(omega_key: bytes, t0: float, step: float, nb: int) -> np.ndarray:
    e = np.exp(1j * np.outer(np.frombuffer(omega_key), t0 + np.arange(nb) * step))
    e.setflags(write=False)
    return e


_within_block_kept = functools.lru_cache(maxsize=4)(_within_block_of)
_block_starts_kept = functools.lru_cache(maxsize=4)(_block_starts_of)


@functools.lru_cache(maxsize=1)
def _blas() -> "threadpoolctl.ThreadpoolController":  # noqa: F821
    import threadpoolctl

    return threadpoolctl.ThreadpoolController()


#: Holders of :func:`single_threaded_blas` in this process, and the BLAS libraries with the
#: thread counts the first holder found.
_BLAS_LOCK = threading.Lock()
_blas_holders = 0
_blas_found: list = []


def _set_blas_threads(lib, n: int) -> None:
    # threadpoolctl >= 3.8 lets only one "controlling" thread change OpenBLAS's count (a
    # silent no-op in any other thread while that one holds a limit); this context
    # serialises its holders itself, so it sets the count directly.
    getattr(lib, "_real_set_num_threads", lib.set_num_threads)(n)


@contextlib.contextmanager
def single_threaded_blas():
    """A context in which BLAS runs on one thread (about 8 µs to enter, 1 µs nested).

    A multi-threaded matrix product sums in another order than a single-threaded one, and
    the rates' stencil differences amplify that rounding to about 1e-10 relative: the
    same run gave other bits in a sweep's worker (one BLAS thread) than in a server or a
    user's process. One thread everywhere gives the same bits wherever it runs.

    OpenBLAS has one thread count for the whole process, so the context is shared by the
    threads that hold it: the first to enter sets one thread, the last to leave restores
    the count it found, under one lock. Holders that overlap in several threads (a
    server's requests; the viewer's loop and its series) so never see the count change
    while they are inside, nor change it under one another's running product. (A
    threadpoolctl limit per thread did not give that: its limit is process-wide, is not
    thread-safe, and since threadpoolctl 3.8 is a no-op in any thread but the first.)
    What it cannot do: a thread that runs BLAS without holding the context gets whatever
    count is set when it starts a product."""
    global _blas_holders, _blas_found
    with _BLAS_LOCK:
        if _blas_holders == 0:
            libs = _blas().select(user_api="blas").lib_controllers
            _blas_found = [(lib, lib.get_num_threads()) for lib in libs]
            for lib, _ in _blas_found:
                _set_blas_threads(lib, 1)
        _blas_holders += 1
    try:
        yield
    finally:
        with _BLAS_LOCK:
            _blas_holders -= 1
            if _blas_holders == 0:
                for lib, n in _blas_found:
                    if n is not None:
                        _set_blas_threads(lib, n)
                _blas_found = []


def harmonic_sum(coeff: np.ndarray, omega: np.ndarray, t) -> np.ndarray:
    """x_d(t) = Re Σ_i c_{d,i} e^{i ω_i t} for every row d of ``coeff``, at times ``t``.

    Exact at any times. For a uniform grid t_k = t0 + k dt (what ``simulate`` asks for)
    it splits t = T_b + τ_j into blocks of B samples (:func:`_block_samples`: the power
    of two nearest 2√N, at most 1024): e^{iωt} = e^{iωT_b} e^{iωτ_j}, so the sum
    becomes one real matrix product [cos ωτ, −sin ωτ] (B×2M) @ [Re; Im](c e^{iωT_b})
    (2M × blocks·D), about 2·N·M·D multiply-adds and (N/B + B)·M complex exponentials
    instead of N·M. Rounding: the phase ω T_b + ω τ_j is formed from two terms of at
    most ω·max|t| each, so it carries the same ~1e-16·ω·max|t| error as a direct ω·t;
    the result agrees with a direct summation to about 1e-12 of Σ|c| for 3 h at
    3 rad/s (``tests/test_waves.py``). More rows cost only their share of the matrix
    product: the series at t + s for several shifts s are one call with the rows
    c e^{iωs} (:meth:`IrregularMotion.shifted_series`). The product runs on one BLAS
    thread (:func:`single_threaded_blas`), so a run gives the same bits in a sweep's worker,
    a server and a user's process.

    Parameters
    ----------
    coeff : (D, M) complex
    omega : (M,) [rad/s]
    t : float or array_like [s]

    Returns
    -------
    ndarray, shape ``(D,) + t.shape``
    """
    t = np.asarray(t, dtype=float)
    shape = t.shape
    flat = t.reshape(-1)
    n = flat.size
    d = coeff.shape[0]
    grid = _uniform_grid(flat) if n >= _DIRECT else None
    if grid is None:
        out = np.empty((d, n))
        step = max(1, 262144 // max(omega.size, 1))
        for s0 in range(0, n, step):
            e = np.exp(1j * np.outer(flat[s0:s0 + step], omega))
            with single_threaded_blas():
                out[:, s0:s0 + step] = (e @ coeff.T).real.T
        return out.reshape((d,) + shape)
    t0, dt = grid
    b = _block_samples(n)
    nb = -(-n // b)
    key = np.ascontiguousarray(omega, dtype=float).tobytes()
    pm = _within_block(key, b, dt)                               # (B, 2M)
    e = _block_starts(key, t0, b * dt, nb)                       # (M, nb)
    er, ei = e.real[:, None, :], e.imag[:, None, :]
    cr, ci = coeff.real.T[:, :, None], coeff.imag.T[:, :, None]
    qm = np.empty((2, omega.size, d, nb))                        # [Re; Im](c e^{iωT_b}), (2M, D·nb)
    tmp = np.empty((omega.size, d, nb))
    np.multiply(er, cr, out=qm[0])
    qm[0] -= np.multiply(ei, ci, out=tmp)
    np.multiply(er, ci, out=qm[1])
    qm[1] += np.multiply(ei, cr, out=tmp)
    with single_threaded_blas():                                     # the same bits everywhere
        x = pm @ qm.reshape(2 * omega.size, d * nb)              # (B, D·nb)
    x = x.reshape(b, d, nb).transpose(1, 2, 0).reshape(d, nb * b)[:, :n]
    return x.reshape((d,) + shape)


class IrregularMotion:
    """The ship's motion in an irregular sea: the motion protocol of ``scene``/``simulate``.

    Parameters
    ----------
    spectrum : Spectrum
    vessel : Vessel or str
        A vessel, or a name for :func:`vessel`.
    wave_heading : float
        Mean relative wave heading β [rad], as in MSS: 0 a following sea (waves running
        toward the bow's direction), π/2 waves running toward starboard, π a head sea.
    speed : float
        Ship speed U [m/s] through the water (give the track's speed).
    spreading : float or None
        s of cos^2s spreading; None for a long-crested sea.
    seed : int
        >= 0; ``numpy.random.default_rng(seed)``.
    components : int
        Number of regular waves, 1 to :data:`MAX_COMPONENTS`.

    Attributes
    ----------
    omega, heading, amplitude, phase, omega_e : (M,) arrays
        Each component's wave frequency [rad/s], relative heading [rad], amplitude [m],
        phase at t = 0 at the ship's start [rad], encounter frequency [rad/s] (negative
        where a following sea overtakes the ship more slowly than it runs: the ship then
        sees the component's crests pass from bow to stern; the signed value keeps each
        component's phase relations between degrees of freedom exact).
    coefficients : (6, M) complex
        H a e^{iε} per degree of freedom (:data:`DOF`).
    """

    def __init__(self, spectrum: Spectrum, vessel: Vessel | str, wave_heading: float,
                 speed: float = 0.0, spreading: float | None = None, seed: int = 1,
                 components: int = 200) -> None:
        from . import vessels as _vessels

        if not isinstance(spectrum, Spectrum):
            raise InputError("spectrum", f"expected a Spectrum, got {type(spectrum).__name__}")
        v = _vessels.vessel(vessel) if isinstance(vessel, str) else vessel
        if not isinstance(v, Vessel):
            raise InputError("vessel", f"expected a Vessel or a name, got {type(vessel).__name__}")
        self.spectrum = spectrum
        self.wave_heading = check_scalar("wave_heading", wave_heading)
        self.speed = v.check_speed(speed, "speed")
        self.spreading = _check_spreading(spreading)
        # the vessel linearised for this sea (its viscous roll damping: Vessel.for_sea)
        self.vessel = v = v.for_sea(spectrum, self.wave_heading, self.speed, self.spreading)
        self.seed = _check_seed(seed)
        if isinstance(components, bool) or not isinstance(components, (int, np.integer)) or \
                not 1 <= components <= MAX_COMPONENTS:
            raise InputError("components", f"must be an integer from 1 to {MAX_COMPONENTS}, "
                                           f"got {components!r}")
        self.components = m = int(components)
        rng = np.random.default_rng(self.seed)
        u_bin, u_phase, u_dir = rng.random(m), rng.random(m), rng.random(m)
        # directions: stratified quantiles (one per 1/m of the spreading), assigned to the
        # frequencies in a random order
        u_dir = (rng.permutation(m) + u_dir) / m
        edges = self._bin_edges(m)
        self.omega = edges[:-1] + u_bin * np.diff(edges)
        self.phase = 2 * math.pi * u_phase
        theta = np.zeros(m) if self.spreading is None else _spreading_quantile(u_dir, self.spreading)
        self.heading = self.wave_heading + theta
        self.amplitude = np.sqrt(2.0 * spectrum(self.omega) * np.diff(edges))
        self.omega_e = encounter_frequency(self.omega, self.heading, self.speed)
        h = v.rao(self.omega, self.heading, self.speed)
        wave = self.amplitude * np.exp(1j * self.phase)
        self.coefficients = h * wave
        self._wave = wave[None, :]
        for a in (self.omega, self.phase, self.heading, self.amplitude, self.omega_e,
                  self.coefficients):
            a.setflags(write=False)

    def __repr__(self) -> str:
        s = self.spectrum
        return (f"IrregularMotion({s.kind} Hs={s.hs:g} m Tp={s.tp:g} s γ={s.gamma:.3g}, "
                f"vessel={self.vessel.name!r}, wave_heading={math.degrees(self.wave_heading):g}°, "
                f"speed={self.speed:g} m/s, spreading={self.spreading}, seed={self.seed}, "
                f"components={self.components})")

    def _bin_edges(self, m: int) -> np.ndarray:
        """Edges of ``m`` bins of equal weight of the mixture of the normalised wave
        spectrum and the normalised variance density of every degree of freedom, over the
        band of the frequency-domain moments (:func:`quadrature_frequencies`): a response
        peak in the spectrum's tail, where the bins of a narrower band would cut it, is
        sampled (and the realisation's variance is that of ``response_rms``)."""
        w = quadrature_frequencies(self.spectrum)
        lo, hi = w[0], w[-1]
        s = self.spectrum(w)
        theta, weight = spreading_quadrature(self.spreading, 91)
        resp = response_variance_density(self.vessel, self.spectrum, w, self.wave_heading,
                                         self.speed, theta, weight)
        mix = np.zeros_like(w)
        for density in (s, *resp):
            total = np.trapezoid(density, w)
            if total > 0:
                mix += density / total
        if not np.any(mix > 0):
            return np.linspace(lo, hi, m + 1)
        mix += 1e-3 * mix.max()  # a floor: no bin is ever infinitely wide
        cum = np.concatenate([[0.0], np.cumsum(0.5 * (mix[1:] + mix[:-1]) * np.diff(w))])
        return np.interp(np.linspace(0.0, cum[-1], m + 1), cum, w)

    # ------------------------------------------------------------------ protocol
    def series(self, t, dofs=DOF) -> np.ndarray:
        """The named degrees of freedom at time(s) ``t`` [s]: shape ``(len(dofs),) + t.shape``."""
        t = as_float_array("t", t)
        rows = [DOF.index(d) for d in dofs]
        return harmonic_sum(self.coefficients[rows], self.omega_e, t)

    def shifted_series(self, t, shifts, dofs=DOF) -> np.ndarray:
        """The named degrees of freedom at times ``t + s`` for each shift ``s`` [s] in
        ``shifts``: shape ``(len(shifts), len(dofs)) + t.shape``.

        One :func:`harmonic_sum` over ``t`` with the rows c e^{iω_e s} (a shift of time
        is a turn of each component's phasor), so that the exponentials are computed once
        for every shift (``simulate``'s rate stencil t, t ± δ). Equals :meth:`series` at
        ``t + s`` up to rounding: the phase is ω_e t + ω_e s instead of ω_e (t + s)
        (``tests/test_waves.py``).
        """
        t = as_float_array("t", t)
        shifts = np.asarray(shifts, dtype=float).reshape(-1)
        rows = self.coefficients[[DOF.index(d) for d in dofs]]
        turn = np.exp(1j * np.outer(shifts, self.omega_e))             # (S, M)
        coeff = (turn[:, None, :] * rows[None, :, :]).reshape(-1, self.omega_e.size)
        out = harmonic_sum(coeff, self.omega_e, t)
        return out.reshape((shifts.size, len(rows)) + t.shape)

    def series_and_rate(self, t, dofs=DOF) -> np.ndarray:
        """The named degrees of freedom and their exact time derivatives at time(s) ``t``:
        shape ``(2, len(dofs)) + t.shape`` (values [rad or m], then rates [rad/s or m/s]).

        One :func:`harmonic_sum` with the rows c and iω_e c (d/dt Re c e^{iωt} =
        Re iω c e^{iωt}): what a cubic Hermite interpolation between the samples needs
        (:meth:`hermite_bound`; ``simulation.py``'s evaluation samples).
        """
        t = as_float_array("t", t)
        rows = self.coefficients[[DOF.index(d) for d in dofs]]
        out = harmonic_sum(np.concatenate([rows, rows * (1j * self.omega_e)]), self.omega_e, t)
        return out.reshape((2, len(rows)) + t.shape)

    def hermite_bound(self, step, dofs=DOF) -> np.ndarray:
        """Bound [rad or m] on the error of the cubic Hermite interpolation of each named
        degree of freedom from its values and exact rates at samples ``step`` [s] apart:
        shape ``(len(dofs),)``.

        The remainder of the two-point Hermite cubic on [t0, t0 + h] is
        f⁽⁴⁾(ξ) s² (1 − s)² h⁴ / 4! at t0 + s h (the Hermite interpolation error: Burden and
        Faires, *Numerical Analysis*, section 3.4), at most h⁴ / 384 · max |f⁽⁴⁾|, and
        |f⁽⁴⁾| <= Σ_i |c_i| ω_i⁴ for a harmonic sum (``tests/test_simulation.py`` checks
        the interpolation against the sum itself).
        """
        rows = self.coefficients[[DOF.index(d) for d in dofs]]
        return float(step) ** 4 / 384.0 * (np.abs(rows) @ self.omega_e ** 4)

    def attitude(self, t):
        """``(roll, pitch, yaw)`` [rad] at time(s) ``t``, each of ``t``'s shape."""
        return tuple(self.series(t, ("roll", "pitch", "yaw")))

    def translation(self, t):
        """``(surge, sway, heave)`` [m] in heading axes (heave down) at time(s) ``t``."""
        return tuple(self.series(t, ("surge", "sway", "heave")))

    def fastest_angular_frequency(self) -> float:
        """max |ω_e| over the components [rad/s]."""
        return float(np.max(np.abs(self.omega_e)))

    # ------------------------------------------------------------------ the sea itself
    def elevation(self, t) -> np.ndarray:
        """Wave elevation ζ [m, up +] at the ship's reference point (moving with it) at ``t``."""
        t = as_float_array("t", t)
        return harmonic_sum(self._wave, self.omega_e, t)[0]

    def _field(self, track):
        """(origin [m, NED], propagation directions μ_i [rad] from north) of the sea."""
        if track is None:
            return (0.0, 0.0), self.heading
        x0, y0, _ = track.position
        return (x0, y0), track.heading + self.heading

    def wave_elevation(self, x, y, t: float, track=None) -> np.ndarray:
        """The same sea in the earth frame: ζ(x, y, t) [m, up +] at north ``x``, east ``y``.

        ζ = Σ a_i cos(ω_i t − k_i ((x − x0) cos μ_i + (y − y0) sin μ_i) + ε_i), k_i = ω_i²/g,
        μ_i = K0 + β_i the direction the component runs toward. With ``track`` (a
        ``ShipTrack``; K0 and (x0, y0) its start) the ship on a straight track at
        ``self.speed`` rides exactly this sea; without it the field's origin is (0, 0)
        and the ship's heading north. ``x`` and ``y`` broadcast; ``t`` a scalar [s].
        """
        x, y = np.broadcast_arrays(as_float_array("x", x), as_float_array("y", y))
        t = check_scalar("t", t)
        (x0, y0), mu = self._field(track)
        k = self.omega ** 2 / GRAVITY
        c = self.amplitude * np.exp(1j * (self.omega * t + self.phase))
        out = np.empty(x.shape)
        xf, yf, of = (x - x0).reshape(-1), (y - y0).reshape(-1), out.reshape(-1)
        step = max(1, 262144 // self.components)
        for s0 in range(0, xf.size, step):
            arg = np.outer(xf[s0:s0 + step], k * np.cos(mu)) + np.outer(yf[s0:s0 + step], k * np.sin(mu))
            of[s0:s0 + step] = (np.exp(-1j * arg) @ c).real
        return out

    def wave_elevation_grid(self, x, y, t: float, track=None) -> np.ndarray:
        """:meth:`wave_elevation` on the grid ``x[i]``, ``y[j]`` (1-D): shape (len(x), len(y)).

        Separable, e^{−ik(x cos μ + y sin μ)} = e^{−ikx cos μ} e^{−iky sin μ}, so one
        complex matrix product: a 64×64 grid of 200 components costs well under 1 ms
        (``bench/waves.py``), which leaves a viewer its 30 frames/s.
        """
        x = as_float_array("x", x).reshape(-1)
        y = as_float_array("y", y).reshape(-1)
        t = check_scalar("t", t)
        (x0, y0), mu = self._field(track)
        k = self.omega ** 2 / GRAVITY
        c = self.amplitude * np.exp(1j * (self.omega * t + self.phase))
        ex = np.exp(-1j * np.outer(x - x0, k * np.cos(mu))) * c
        ey = np.exp(-1j * np.outer(y - y0, k * np.sin(mu)))
        return (ex @ ey.T).real

    def response_rms(self) -> dict[str, float]:
        """The vessel's frequency-domain RMS in this sea (:meth:`Vessel.response_rms`)."""
        return self.vessel.response_rms(self.spectrum, self.wave_heading, self.speed,
                                        self.spreading)


# ---------------------------------------------------------------------- recorded motion
_REC_ANGLES = ("roll", "pitch", "yaw")
_REC_TRANSLATIONS = ("surge", "sway", "heave")


class RecordedMotion:
    """A recorded ship motion (a motion reference unit's log), replayed.

    Between samples each degree of freedom is a cubic Hermite curve through the samples
    with slopes from the three-point (non-uniform) central difference, one-sided at the
    ends: continuous rates, finite accelerations, and exact for quadratics in t. Angles
    are unwrapped first (a yaw log crossing ±180° does not spin the ship). Times
    slightly outside the span (up to ``margin``, default 1 ms, the rate stencil of
    ``simulate``) extend the end segments; further out is an :class:`InputError`.

    Parameters
    ----------
    t : (N,) array_like
        Times [s], finite, strictly increasing, N >= 2.
    roll, pitch, yaw : (N,) array_like
        [rad].
    surge, sway, heave : (N,) array_like, optional
        [m] in heading axes (heave down); zero when absent.
    margin : float
        [s], >= 0.
    """

    def __init__(self, t, roll, pitch, yaw, surge=None, sway=None, heave=None,
                 margin: float = 1e-3) -> None:
        t = as_float_array("motion.t", t)
        if t.ndim != 1 or t.size < 2:
            raise InputError("motion.t", f"needs at least 2 samples in a 1-D list, got shape {t.shape}")
        step = np.diff(t)
        bad = np.flatnonzero(~(step > 0))
        if bad.size:
            raise InputError("motion.t", f"times must be strictly increasing; not at sample "
                                         f"{int(bad[0]) + 1} ({t[bad[0]]:g} then {t[bad[0] + 1]:g} s)",
                             indices=(bad + 1)[:10])
        self.t = t
        self.margin = check_scalar("margin", margin)
        if self.margin < 0:
            raise InputError("margin", f"must be >= 0, got {self.margin:g}")
        self._values, self._slopes = {}, {}
        given = dict(roll=roll, pitch=pitch, yaw=yaw, surge=surge, sway=sway, heave=heave)
        for name, v in given.items():
            if v is None:
                v = np.zeros(t.size)
            a = as_float_array(f"motion.{name}", v)
            if a.shape != t.shape:
                raise InputError(f"motion.{name}", f"has {a.size} samples, t has {t.size}")
            if name in _REC_ANGLES:
                a = np.unwrap(a)
            self._values[name] = a
            with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
                slopes = self._slopes[name] = _hermite_slopes(t, a)
            bad = np.flatnonzero(~np.isfinite(slopes))
            if bad.size:                      # samples so close that the slope overflows
                raise InputError("motion.t", f"samples too close together: the slope of {name} "
                                             f"overflows at sample {int(bad[0])} (t = {t[bad[0]]:g} s)",
                                 indices=bad[:10])
        for a in (*self._values.values(), *self._slopes.values()):
            a.setflags(write=False)

    @classmethod
    def from_arrays(cls, t_s, roll_deg, pitch_deg, yaw_deg, surge_m=None, sway_m=None,
                    heave_m=None, margin: float = 1e-3) -> "RecordedMotion":
        """From arrays in the log's units: seconds, degrees, metres."""
        def rad(name, v):
            return np.radians(as_float_array(f"motion.{name}", v))
        return cls(t_s, rad("roll", roll_deg), rad("pitch", pitch_deg), rad("yaw", yaw_deg),
                   surge_m, sway_m, heave_m, margin)

    @classmethod
    def from_csv(cls, path: str | Path, margin: float = 1e-3) -> "RecordedMotion":
        """From a CSV file with a header: ``t_s, roll_deg, pitch_deg, yaw_deg`` and
        optionally ``surge_m, sway_m, heave_m`` (any order, other columns ignored)."""
        required = ("t_s", "roll_deg", "pitch_deg", "yaw_deg")
        optional = ("surge_m", "sway_m", "heave_m")
        try:
            with open(path, newline="") as fh:
                reader = csv.reader(fh)
                header = [h.strip() for h in next(reader, [])]
                rows = [r for r in reader if r and any(c.strip() for c in r)]
        except OSError as exc:
            raise InputError("motion.path", f"cannot read {path}: {exc.strerror or exc}") from None
        except (UnicodeDecodeError, csv.Error) as exc:
            raise InputError("motion.path", f"{path} is not a readable CSV file: {exc}") from None
        missing = [c for c in required if c not in header]
        if missing:
            raise InputError("motion.columns", f"{path} lacks the column(s) {', '.join(missing)} "
                                               f"(header: {', '.join(header) or 'empty'})")
        cols: dict[str, np.ndarray] = {}
        for name in required + optional:
            if name not in header:
                continue
            j = header.index(name)
            values = np.empty(len(rows))
            for i, r in enumerate(rows):
                try:
                    values[i] = float(r[j])
                except (IndexError, ValueError):
                    raise InputError(f"motion.{name}", f"row {i + 2} of {path}: "
                                     f"{r[j] if j < len(r) else 'nothing'!r} is not a number",
                                     indices=(i,)) from None
            cols[name] = values
        return cls.from_arrays(cols["t_s"], cols["roll_deg"], cols["pitch_deg"], cols["yaw_deg"],
                               cols.get("surge_m"), cols.get("sway_m"), cols.get("heave_m"),
                               margin)

    @property
    def span(self) -> tuple[float, float]:
        """(first, last) recorded time [s]."""
        return float(self.t[0]), float(self.t[-1])

    def value(self, name: str, t) -> np.ndarray:
        """One degree of freedom at time(s) ``t``."""
        t = as_float_array("t", t)
        lo, hi = self.span
        out = (t < lo - self.margin) | (t > hi + self.margin)
        if np.any(out):
            idx = np.flatnonzero(out.reshape(-1))
            raise InputError("motion.t", f"t = {t.reshape(-1)[idx[0]]:g} s is outside the "
                                         f"recorded span [{lo:g}, {hi:g}] s", indices=idx[:10])
        tk, yk, mk = self.t, self._values[name], self._slopes[name]
        i = np.clip(np.searchsorted(tk, t, side="right") - 1, 0, tk.size - 2)
        h = tk[i + 1] - tk[i]
        h00, h10, h01, h11 = hermite_weights((t - tk[i]) / h)
        return h00 * yk[i] + h10 * h * mk[i] + h01 * yk[i + 1] + h11 * h * mk[i + 1]

    def attitude(self, t):
        """``(roll, pitch, yaw)`` [rad] at time(s) ``t``."""
        return tuple(self.value(n, t) for n in _REC_ANGLES)

    def translation(self, t):
        """``(surge, sway, heave)`` [m] at time(s) ``t``."""
        return tuple(self.value(n, t) for n in _REC_TRANSLATIONS)

    def samples(self, name: str) -> np.ndarray:
        """The recorded samples of one degree of freedom (angles unwrapped) [rad or m]."""
        return self._values[name]


def hermite_weights(s):
    """The cubic Hermite basis (h00, h10, h01, h11) at s in [0, 1]: the interpolant on
    [t0, t0 + h] is h00 y0 + h10 h y0' + h01 y1 + h11 h y1' at t0 + s h."""
    return (2 * s ** 3 - 3 * s ** 2 + 1, s ** 3 - 2 * s ** 2 + s, -2 * s ** 3 + 3 * s ** 2,
            s ** 3 - s ** 2)


def _hermite_slopes(t: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Slopes at the samples: three-point central difference on a non-uniform grid
    (exact for quadratics), three-point one-sided at the ends (two-point for N = 2)."""
    m = np.empty_like(y)
    if t.size == 2:
        m[:] = (y[1] - y[0]) / (t[1] - t[0])
        return m
    h0, h1 = np.diff(t)[:-1], np.diff(t)[1:]
    d0, d1 = np.diff(y)[:-1] / h0, np.diff(y)[1:] / h1
    m[1:-1] = (h1 * d0 + h0 * d1) / (h0 + h1)
    # ends: the derivative of the quadratic through the first (last) three samples
    m[0] = d0[0] - h0[0] * (d1[0] - d0[0]) / (h0[0] + h1[0])
    m[-1] = d1[-1] + h1[-1] * (d1[-1] - d0[-1]) / (h0[-1] + h1[-1])
    return m
