"""Statistics of a run's figures: extremes of a series and intervals over seeds (numpy only).

- :func:`peaks`: the largest value of each excursion of a series above its mean, refined
  by a parabola through the largest sample and its neighbours.
- :func:`weibull_fit`: a two-parameter Weibull fitted by maximum likelihood to data
  above a threshold (Newton's method on the profile equation for the shape), with the
  covariance of the estimates from the observed information.
- :func:`most_probable_maximum`: the most probable maximum (MPM) of a series over a
  duration, from the Weibull of the highest half of its peaks, with a 90 % interval by
  the delta method.
- :func:`exceedance`: P(x > level) at the probabilities of :data:`EXCEEDANCE_PROBABILITIES`.
- :func:`student_t_quantile` and :func:`ci90`: the Student-t interval of a mean.

What it cannot do: the peaks are treated as independent draws (true for the maxima of
separate excursions of a narrow-band process, approximate for a broad-band one); the
MPM extrapolates the highest half of the peaks with a Weibull, so a tail that departs
from it (a rare saturation event) is represented only if its peaks are common enough
to shape the fit; the interval of the MPM covers the sampling error of the fit only,
not the model's.
"""

from __future__ import annotations

import math

import numpy as np

from .significance import student_t_sf

__all__ = ["EXCEEDANCE_PROBABILITIES", "MIN_PEAKS", "MIN_EXCEEDANCE_SAMPLES", "peaks",
           "weibull_fit", "WeibullFit", "TAIL_FRACTION", "most_probable_maximum", "MostProbableMaximum",
           "exceedance", "student_t_quantile", "ci90", "MIN_SCALE"]

#: P(x > level) at which :func:`exceedance` gives the level.
EXCEEDANCE_PROBABILITIES = (0.5, 0.2, 0.1, 0.05, 0.02, 0.01, 0.005, 0.002, 0.001, 1e-4, 1e-5, 1e-6)
#: A probability is reported only when at least this many samples lie above its level.
MIN_EXCEEDANCE_SAMPLES = 10
#: Fewest peaks a Weibull is fitted to (fewer: no MPM).
MIN_PEAKS = 10
#: Fraction of the highest peaks the Weibull of :func:`most_probable_maximum` is fitted to.
TAIL_FRACTION = 0.5
#: z of the two-sided 90 % normal interval (Φ⁻¹(0.95)).
Z90 = 1.6448536269514722


def peaks(x: np.ndarray, level: float | None = None) -> np.ndarray:
    """(P,) the largest value of each complete excursion of ``x`` above ``level``.

    An excursion is a run of consecutive samples above ``level`` (default the mean of
    ``x``); runs touching the first or the last sample are incomplete and left out. Each
    peak is the vertex of the parabola through the largest sample of the run and its two
    neighbours (exact for a sampled parabola; for a sinusoid of unit amplitude sampled n
    times a period the error falls from up to 1 − cos(π/n) ≈ (π/n)²/2 of the largest
    sample to below (2π/n)⁴/32: 2e-4 instead of 0.012 at n = 20).
    """
    x = np.asarray(x, dtype=float).reshape(-1)
    if x.size < 3:
        return np.empty(0)
    level = float(np.mean(x)) if level is None else float(level)
    above = x > level
    change = np.diff(above.astype(np.int8))
    starts = np.flatnonzero(change == 1) + 1            # first sample of a run
    stops = np.flatnonzero(change == -1) + 1            # first sample after a run
    if above[0]:
        stops = stops[1:]                               # the run at the start is incomplete
    starts = starts[:stops.size]                        # a run still open at the end too
    if starts.size == 0:
        return np.empty(0)
    # the largest sample of each run: its maximum, then the first sample that reaches it
    inside = np.repeat(np.arange(starts.size), stops - starts)
    where = _ranges(starts, stops)
    values = x[where]
    top = np.maximum.reduceat(values, np.concatenate([[0], np.cumsum(stops - starts)[:-1]]))
    hit = values == top[inside]
    _, first = np.unique(inside[hit], return_index=True)
    idx = where[np.flatnonzero(hit)[first]]
    y0, ym, yp = x[idx], x[idx - 1], x[idx + 1]
    curv = ym - 2.0 * y0 + yp
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = y0 - (yp - ym) ** 2 / (8.0 * curv)
    return np.where(curv < 0, vertex, y0)


def _ranges(starts: np.ndarray, stops: np.ndarray) -> np.ndarray:
    """The indices of every [start, stop) in turn, concatenated (vectorised ``arange``s)."""
    lengths = stops - starts
    offsets = np.repeat(starts - np.concatenate([[0], np.cumsum(lengths)[:-1]]), lengths)
    return np.arange(int(lengths.sum())) + offsets


class WeibullFit(tuple):
    """``(shape k, scale λ, cov)``: F(y) = 1 − exp(−(y/λ)^k); ``cov`` the 2×2 covariance of
    (k, λ) from the inverse of the observed information at the estimate."""

    __slots__ = ()

    def __new__(cls, shape: float, scale: float, cov: np.ndarray):
        return super().__new__(cls, (shape, scale, cov))

    shape = property(lambda self: self[0])
    scale = property(lambda self: self[1])
    cov = property(lambda self: self[2])


#: Smallest Weibull scale λ :func:`weibull_fit` returns (and 1 / it the largest): λ² and the
#: information's n k² / λ² stay floats.
MIN_SCALE = 1e-150


def _profile_terms(log_z: np.ndarray, truncated: bool, k: float) -> tuple[float, float, float]:
    """(M, M', M'') of M(k) = mean(z^k − 1) (``truncated``: the data divided by the
    threshold) or mean(z^k), and its first two derivatives in k, for z = exp(``log_z``)."""
    zk = np.exp(k * log_z)
    m0 = float(np.mean(np.expm1(k * log_z))) if truncated else float(np.mean(zk))
    return m0, float(np.mean(zk * log_z)), float(np.mean(zk * log_z ** 2))


def weibull_fit(y, threshold: float = 0.0, tol: float = 1e-12, max_iter: int = 200) -> WeibullFit:
    """Maximum-likelihood two-parameter Weibull (location 0) of data ``y`` observed above
    ``threshold`` u >= 0 (left-truncated; u = 0: a complete sample).

    Given y > u, (y/λ)^k − (u/λ)^k is exponential with mean 1, so the log-likelihood

        ℓ = n ln k − n k ln λ + (k − 1) Σ ln y − Σ [(y/λ)^k − (u/λ)^k]

    is maximised over λ by λ^k = M(k) = mean(y^k − u^k), leaving the profile
    ℓ_p(k) = n ln k − n ln M(k) + (k − 1) Σ ln y − n, whose stationary point solves

        g(k) = 1/k − M'(k)/M(k) + mean(ln y) = 0

    (for u = 0 the equation of Cohen, A. C. (1965), "Maximum likelihood estimation in the
    Weibull distribution based on complete and on censored samples", Technometrics 7(4),
    579-588, whose root is unique). The root is found by Newton's method on g from the
    moment estimate k₀ = π / (√6 · std(ln y)), inside a bracket [lo, hi] with g(lo) > 0 >
    g(hi) that shrinks at every step (a step leaving it bisects instead). The data are
    divided by u (by their geometric mean when u = 0) first.

    The covariance of (k, λ) is the inverse of the observed information −∂²ℓ at the
    estimate, where Σ (a_i − b) = n with a_i = (y_i/λ)^k, b = (u/λ)^k:

        −ℓ_kk = n/k² + Σ (a_i ln²(y_i/λ) − b ln²(u/λ)),   −ℓ_λλ = n k²/λ²,
        −ℓ_kλ = −(k/λ) Σ (a_i ln(y_i/λ) − b ln(u/λ)).

    Parameters
    ----------
    y : (n,) array_like
        Finite, > ``threshold``, n >= 2 and not all equal.
    threshold : float
        u >= 0.

    Returns
    -------
    WeibullFit

    Raises
    ------
    ValueError
        For data outside the above, when Newton's method does not converge, when the
        likelihood has no maximum inside 1e-3 < k < 700 / max|ln z|, or when its maximum's
        scale λ is outside :data:`MIN_SCALE` to 1 / :data:`MIN_SCALE` (a root at k of the
        order of 1e-3, where ln λ = ln u + ln M(k) / k runs to −10⁴: excesses with a tail
        heavier than any Weibull's, or peaks of rounding noise).
    """
    y = np.asarray(y, dtype=float).reshape(-1)
    u = float(threshold)
    if not u >= 0 or not math.isfinite(u):
        raise ValueError("weibull_fit needs a finite threshold >= 0")
    if y.size < 2 or not np.all(np.isfinite(y)) or np.any(y <= u):
        raise ValueError("weibull_fit needs at least 2 finite values above the threshold")
    log_y = np.log(y)
    if not float(np.ptp(log_y)) > 0:
        raise ValueError("weibull_fit needs values that are not all equal")
    n = y.size
    centre = math.log(u) if u > 0 else float(np.mean(log_y))
    log_z = log_y - centre
    truncated = u > 0
    mean_log_z = float(np.mean(log_z))

    def g_and_slope(k: float) -> tuple[float, float]:
        m0, m1, m2 = _profile_terms(log_z, truncated, k)
        # the slope's variance term as m2/m0 − (m1/m0)², not (m2 m0 − m1²)/m0²: m0 reaches
        # e^700 inside the bracket, and m0² would overflow (OverflowError)
        return 1.0 / k - m1 / m0 + mean_log_z, -1.0 / k ** 2 - (m2 / m0 - (m1 / m0) ** 2)

    k_min, k_max = 1e-3, 700.0 / max(float(np.max(np.abs(log_z))), 1e-300)
    lo, hi = k_min, k_max
    k = min(max(math.pi / (math.sqrt(6.0) * float(np.std(log_y))), 2 * lo), 0.5 * hi)
    for _ in range(max_iter):
        g, slope = g_and_slope(k)
        if g > 0:
            lo = k
        else:
            hi = k
        new = k - g / slope if slope < 0 else 0.5 * (lo + hi)
        if not lo < new < hi:
            new = 0.5 * (lo + hi)
        if abs(new - k) <= tol * k:
            k = new
            break
        k = new
    else:
        raise ValueError("weibull_fit: Newton's method did not converge")
    m0, _, _ = _profile_terms(log_z, truncated, k)
    if not (m0 > 0 and math.isfinite(m0)) or not k_min * (1 + 1e-6) < k < k_max * (1 - 1e-6):
        raise ValueError("weibull_fit: the likelihood has no maximum inside 1e-3 < k < "
                         f"{k_max:.3g} for these data")
    log_scale = centre + math.log(m0) / k
    scale = math.exp(log_scale)
    if not MIN_SCALE < scale < 1.0 / MIN_SCALE:
        # a stationary point at a shape so small (a tail heavier than any Weibull's, the
        # likelihood rising toward k -> 0) that λ, or the λ² of its information, is no float
        raise ValueError(f"weibull_fit: the likelihood's maximum, at k = {k:.3g}, has a scale "
                         f"exp({log_scale:.4g}) outside {MIN_SCALE:g} to {1.0 / MIN_SCALE:g}")
    lr = log_y - log_scale
    a = np.exp(k * lr)
    lu = math.log(u) - log_scale if u > 0 else 0.0
    b = math.exp(k * lu) if u > 0 else 0.0
    s1 = float(np.dot(a, lr)) - b * lu * n
    s2 = float(np.dot(a, lr ** 2)) - b * lu ** 2 * n
    info = np.array([[n / k ** 2 + s2, -(k / scale) * s1],
                     [-(k / scale) * s1, n * k ** 2 / scale ** 2]])
    return WeibullFit(k, scale, np.linalg.inv(info))


class MostProbableMaximum(tuple):
    """``(value, ci90, peaks, peak_rate, fit)``: the MPM [unit of the series], its 90 %
    interval (low, high), the number of peaks fitted, peaks per second [1/s] and the
    :class:`WeibullFit` of the excesses (None when there were too few peaks)."""

    __slots__ = ()

    def __new__(cls, value, ci90, n_peaks, peak_rate, fit):
        return super().__new__(cls, (value, ci90, n_peaks, peak_rate, fit))

    value = property(lambda self: self[0])
    ci90 = property(lambda self: self[1])
    n_peaks = property(lambda self: self[2])
    peak_rate = property(lambda self: self[3])
    fit = property(lambda self: self[4])


def most_probable_maximum(x, record_s: float, duration_s: float,
                          tail: float = TAIL_FRACTION) -> MostProbableMaximum:
    """The most probable maximum of the process sampled in ``x`` over ``duration_s`` [s].

    The peaks of ``x`` (:func:`peaks`, one per excursion above the mean of ``x``) over the
    record of ``record_s`` [s] give n_D = (peaks / record_s) · ``duration_s`` peaks
    expected in the duration. The highest fraction q = ``tail`` of the peaks, those above
    u (the (1 − q) quantile of the peaks), are fitted by a Weibull with location 0
    left-truncated at u (:func:`weibull_fit`; location 0 is the natural origin of a
    magnitude such as the pointing error, and the mean of a zero-mean response). Fitting
    the tail and not the body matters for a non-Gaussian series: for the pointing error
    of a delayed sensor, a fit to every peak puts the MPM 10 % below every one of 20
    observed 3 h maxima, a fit to the highest half inside their spread
    (``tests/test_extremes.py``). The MPM is the characteristic largest peak,
    P(peak > x) = q · P(peak > x | peak > u) = 1/n_D (Ochi, M. K. (1973), "On prediction of
    extreme values", J. Ship Research 17(1), 29-37: the mode of the largest of n_D
    independent peaks to leading order in ln n_D):

        MPM = λ ((u/λ)^k + ln(q n_D))^{1/k}.

    For a narrow-band zero-mean Gaussian process of standard deviation σ the peaks are
    Rayleigh (k = 2, λ = σ√2, one per zero up-crossing, at any u) and this is
    σ√(2 ln n_D). The interval is MPM ± 1.645 SE, SE by the delta method from the fit's
    covariance (central differences of the MPM in k and λ; it leaves out the uncertainty
    of u and of the peak rate). With fewer than :data:`MIN_PEAKS` peaks in the tail, or
    q n_D <= 1, or a likelihood without a maximum, the value and interval are None.

    Returns
    -------
    MostProbableMaximum
    """
    x = np.asarray(x, dtype=float).reshape(-1)
    p = peaks(x)
    rate = p.size / record_s if record_s > 0 else 0.0
    p = p[p > 0]
    none = MostProbableMaximum(None, None, int(p.size), rate, None)
    if p.size == 0:
        return none
    u = float(np.quantile(p, 1.0 - tail)) if tail < 1.0 else 0.0
    top = p[p > u]
    q = top.size / p.size
    big_l = math.log(max(q * rate * duration_s, 1e-300))
    if top.size < MIN_PEAKS or not big_l > 0 or float(np.ptp(top)) == 0:
        return none
    try:
        fit = weibull_fit(top, u)
    except ValueError:        # no maximum of the likelihood (e.g. peaks of rounding noise)
        return none

    def mpm(k: float, lam: float) -> float:
        return lam * ((u / lam) ** k + big_l) ** (1.0 / k)

    hk, hl = 1e-6 * fit.shape, 1e-6 * fit.scale
    try:
        value = mpm(fit.shape, fit.scale)
        grad = np.array([(mpm(fit.shape + hk, fit.scale) - mpm(fit.shape - hk, fit.scale)) / (2 * hk),
                         (mpm(fit.shape, fit.scale + hl) - mpm(fit.shape, fit.scale - hl)) / (2 * hl)])
    except OverflowError:     # a fit so heavy-tailed that its MPM is no float
        return none
    if not (math.isfinite(value) and np.all(np.isfinite(grad))):
        return none
    se = math.sqrt(max(float(grad @ fit.cov @ grad), 0.0))
    return MostProbableMaximum(value, (value - Z90 * se, value + Z90 * se), int(p.size), rate, fit)


def percentiles(x: np.ndarray, q=(95.0, 99.0)) -> tuple[float, ...]:
    """Percentiles of the samples (linear interpolation between order statistics)."""
    return tuple(float(v) for v in np.percentile(x, q))


def exceedance(x, probabilities=EXCEEDANCE_PROBABILITIES) -> list[tuple[float, float]]:
    """``[(level, probability), ...]``: the level that a fraction ``probability`` of the
    samples of ``x`` exceed, P(x > level) = probability, i.e. the (1 − p) percentile with
    linear interpolation between order statistics (as :func:`percentiles`: the level
    at 0.05 is the 95th percentile). Probabilities with fewer than
    :data:`MIN_EXCEEDANCE_SAMPLES` samples above their level are left out."""
    x = np.asarray(x, dtype=float).reshape(-1)
    kept = [p for p in probabilities if p * x.size >= MIN_EXCEEDANCE_SAMPLES]
    if not kept:
        return []
    levels = percentiles(x, [100.0 * (1.0 - p) for p in kept])
    return [(float(v), float(p)) for v, p in zip(levels, kept)]


def student_t_quantile(p: float, nu: int) -> float:
    """The p-quantile (p in (0.5, 1)) of Student's t with ``nu`` >= 1 degrees of freedom:
    P(T <= t) = p, from the upper tail P(T > t) = 1 − p
    (:func:`tacan_core.stats.significance.student_t_sf`) by bisection on θ = arctan(t / √ν)
    (to 1e-15 rad)."""
    if not 0.5 < p < 1.0 or int(nu) != nu or nu < 1:
        raise ValueError("student_t_quantile needs 0.5 < p < 1 and an integer nu >= 1")
    target = 1.0 - p
    lo, hi = 0.0, 0.5 * math.pi
    while hi - lo > 1e-15:
        mid = 0.5 * (lo + hi)
        if student_t_sf(math.sqrt(nu) * math.tan(mid), nu) > target:
            lo = mid
        else:
            hi = mid
    return math.sqrt(nu) * math.tan(0.5 * (lo + hi))


def ci90(values) -> tuple[float, float] | None:
    """The 90 % Student-t confidence interval of the mean of ``values`` (independent
    draws, one per seed): mean ± t₀.₉₅,ₙ₋₁ · s / √n, s the sample standard deviation.
    None for fewer than 2 values."""
    v = np.asarray(values, dtype=float).reshape(-1)
    if v.size < 2:
        return None
    mean = float(np.mean(v))
    half = student_t_quantile(0.95, v.size - 1) * float(np.std(v, ddof=1)) / math.sqrt(v.size)
    return (mean - half, mean + half)
