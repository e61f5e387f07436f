"""Where the second mutation sample of the core's sea, statistics and ensemble modules found
the tests short: each test states the behaviour and checks it against an independent
reference (a closed form, scipy, the data file read directly, a table that gives the
same answer another way)."""

from __future__ import annotations

import dataclasses
import math
import warnings
from pathlib import Path

import numpy as np
import pytest

from tacan_core import ensemble, waves
from tacan_core.errors import InputError
from tacan_core.sea import climate, hull, roll_damping
from tacan_core.sea.matfile import read_mat
from tacan_core.stats import extremes, significance

ROOT = Path(__file__).resolve().parents[1]
FRIGATE = waves.vessel("frigate")
KNOT = 1852.0 / 3600.0


# ---------------------------------------------------------------------- stats.extremes
def test_a_flat_topped_peak_is_its_sample_without_a_warning():
    """A peak whose parabola through the largest sample and its neighbours has zero
    curvature in floating point (1 − 2⁻⁵³ − 2·1 + 1 rounds to 0) is that sample, and the
    refinement's 0/0 or x/0 raises no RuntimeWarning."""
    top = 1.0
    x = np.array([0.0, top - 2.0 ** -53, top, top, 0.0])
    assert (x[1] - 2.0 * x[2]) + x[3] == 0.0     # the premise: the curvature rounds to zero
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        got = extremes.peaks(x)
    assert got.tolist() == [top]


def test_a_weibull_of_two_values_has_the_closed_form_shape():
    """For y = (1, c) the profile equation 1/k − M'/M + mean ln y = 0 becomes
    x tanh x = 1 with x = k ln(c) / 2 (and λ^k = (1 + c^k)/2): two values are enough."""
    from scipy.optimize import brentq

    c = math.e ** 1.5
    x = brentq(lambda x: x * math.tanh(x) - 1.0, 0.5, 2.0, xtol=1e-15)
    k = 2.0 * x / math.log(c)
    fit = extremes.weibull_fit([1.0, c])
    assert fit.shape == pytest.approx(k, rel=1e-10)
    assert fit.scale == pytest.approx(((1.0 + c ** k) / 2.0) ** (1.0 / k), rel=1e-10)
    with pytest.raises(ValueError, match="at least 2 finite values"):
        extremes.weibull_fit([1.0])


def _profile_maximum(y, u):
    """(k, k_max): scipy's bounded maximum over 1 <= k <= k_max = 700 / max ln(y/u) of the
    left-truncated Weibull's profile log-likelihood ℓ_p(k) = n ln k − n ln M(k) + (k − 1) Σ ln z,
    z = y/u, M(k) = mean(z^k − 1)."""
    from scipy.optimize import minimize_scalar

    log_z = np.log(np.asarray(y) / u)
    k_max = 700.0 / log_z.max()

    def minus_profile(k):
        m = np.mean(np.expm1(k * log_z))
        return -(log_z.size * math.log(k) - log_z.size * math.log(m) + (k - 1.0) * log_z.sum())

    best = minimize_scalar(minus_profile, bounds=(1.0, k_max), method="bounded", options={"xatol": 1e-9})
    return float(best.x), k_max


def test_a_tight_cluster_far_above_the_threshold_fits_where_the_likelihood_peaks():
    """Excesses of 2 to 2.01 over a threshold of 1: the shape is near its bound
    700 / max ln(y/u) (about 0.8 of it for the moment estimate), where M(k) = mean(z^k − 1)
    reaches e^500; the fit is the maximum of the profile log-likelihood
    ℓ_p(k) = n ln k − n ln M(k) + (k − 1) Σ ln z found by scipy's bounded search, without
    an overflow or a warning."""
    y = np.random.default_rng(0).uniform(2.0, 2.01, 50)
    u = 1.0
    best_k, k_max = _profile_maximum(y, u)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        fit = extremes.weibull_fit(y, u)
    # ℓ_p is a difference of terms of 3e4 near a flat maximum: scipy's k is good to ~1e-6
    assert fit.shape == pytest.approx(best_k, rel=1e-5)
    assert 0.5 < fit.shape / k_max < 1.0
    m = np.mean(np.expm1(fit.shape * np.log(y / u)))
    assert math.log(fit.scale) == pytest.approx(math.log(u) + math.log(m) / fit.shape, rel=1e-12)
    # 1000 times the threshold with a spread of 1e-3: the maximum lies beyond the bound
    # (the moment estimate is 40 times it), a refusal that overflows nothing on the way
    far = np.random.default_rng(0).uniform(1000.0, 1001.0, 50)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ValueError, match="the likelihood has no maximum inside 1e-3 < k < 101 "):
            extremes.weibull_fit(far, 1.0)


# ---------------------------------------------------------------------- stats.significance
def test_two_sides_without_spread_and_equal_means_give_t_zero_and_the_pooled_df():
    """No spread on either side: t = 0 for equal means (the difference of the means is 0)
    with p = 1, and ν = n_a + n_b − 2, the Welch–Satterthwaite ν of two equal-sized sides
    of equal spread (computed here from the formula for a spread of 1)."""
    a, b = [2.5, 2.5, 2.5], [2.5, 2.5, 2.5]
    got = significance.welch_t_test(a, b)
    n = len(a)
    va = vb = 1.0 / n
    welch_df = (va + vb) ** 2 / (va ** 2 / (n - 1) + vb ** 2 / (n - 1))
    assert got.t == 0.0 and got.p == 1.0
    assert isinstance(got.df, float) and got.df == pytest.approx(welch_df, rel=1e-12)
    other = significance.welch_t_test([1.0, 1.0], [2.0, 2.0, 2.0])
    assert other.t == -math.inf and other.p == 0.0 and other.df == 3.0


# ---------------------------------------------------------------------- sea.climate
def test_a_table_of_exactly_max_cells_is_accepted_and_one_more_refused():
    n = climate.MAX_CELLS
    hs = [0.1 * (1 + i // 100) for i in range(n)]          # 0.1 to 10 m
    tz = [1.0 + 0.2 * (i % 100) for i in range(n)]          # 1 to 20.8 s
    got = climate.from_table(hs, tz, [1] * n, kind="count")
    assert got.hs_m.size == n
    assert got.probability == pytest.approx(np.full(n, 1.0 / n), rel=1e-12)
    with pytest.raises(InputError) as err:
        climate.from_table(hs + [11.0], tz + [5.0], [1] * (n + 1), kind="count")
    assert err.value.field == "climate"
    assert err.value.reason == f"{n + 1} cells exceed the limit of {n}"


def test_an_inline_table_is_refused_under_the_field_name_given():
    with pytest.raises(InputError) as err:
        climate.get_climate({"hs_m": [1.0], "tz_s": [0.5], "count": [1]}, field_name="sweep.climate")
    assert err.value.field == "sweep.climate"
    assert err.value.reason == "row 1: tz_s must be in [1, 28] s, got 0.5"


# ---------------------------------------------------------------------- sea.roll_damping
def test_the_viscous_damping_is_the_sum_of_the_authors_parts():
    """The first hull of tests/test_mutants_roll_damping.py: B̂_F + B̂_E + B̂_BK of
    ``rolldecayestimators.simplified_ikeda`` (M. Alexandersson's conversion of the
    authors' ``Roll_Damping.for``), times the scale; at zero speed there is no lift."""
    h = roll_damping.HullForm(150.0, 25.0, 8.0, 0.70, 0.98, -2.0, bilge_keel_span=0.6,
                              bilge_keel_length=40.0)
    want = 2.8025234826251e-05 + 0.000984173940645125 + 0.00575438787989995
    assert roll_damping.viscous_roll_damping(h, 0.45, math.radians(10.0)) / h.scale() == \
        pytest.approx(want, rel=1e-12)


@pytest.mark.parametrize("omega", [0.0, -0.5])
def test_a_roll_frequency_not_above_zero_is_refused_naming_it(omega):
    h = roll_damping.HullForm(150.0, 25.0, 8.0, 0.70, 0.98, -2.0)
    with pytest.raises(InputError) as err:
        roll_damping.components(h, omega, 0.1)
    assert err.value.field == "omega" and err.value.reason == f"must be > 0, got {omega}"


def test_a_linearisation_out_of_iterations_is_refused_naming_the_roll_damping():
    """One secant step from 0.6 rad cannot reach the fixed point (about 0.1 rad in a
    beam sea of sea state 5, tests/test_hull.py)."""
    start = dataclasses.replace(FRIGATE, roll_amplitude=0.6)
    with pytest.raises(InputError) as err:
        roll_damping.linearise_for_sea(start, waves.sea_state(5), math.pi / 2, 15 * KNOT, None,
                                       FRIGATE.roll_natural_frequency, max_iterations=1)
    assert err.value.field == "roll_damping"
    assert err.value.reason == "the roll linearisation did not converge in 1 iterations"


# ---------------------------------------------------------------------- sea.hull
def test_the_rigid_body_mass_matrix_gives_the_momenta_of_a_body():
    """M ν for ν = (v, ω) about a point O, the centre of mass at r from O, is the momentum
    m (v + ω × r) and the moment of momentum about O, r × m (v + ω × r) + I_G ω."""
    m, r, k = 3.0e6, np.array([1.5, -0.7, 2.0]), np.array([5.0, 30.0, 31.0])
    big = hull.rigid_body_inertia(m, r, k)
    rng = np.random.default_rng(3)
    for _ in range(3):
        v, w = rng.normal(size=3), rng.normal(size=3)
        p = m * (v + np.cross(w, r))
        h = np.cross(r, p) + m * k ** 2 * w
        np.testing.assert_allclose(big @ np.concatenate([v, w]), np.concatenate([p, h]),
                                   rtol=1e-12, atol=1e-6)


def _box_sections(first_half_breadth_m: float):
    """Three stations of a 10 m wide, 4 m deep box, the aft one of the given half-breadth."""
    x = np.array([0.0, 20.0, 40.0])
    yz = np.array([[[0.0, 0.0], [b, 0.0], [b, 4.0]]
                   for b in (first_half_breadth_m, 5.0, 5.0)])
    return x, yz


def _areas(verts, faces):
    p = verts[faces]
    return 0.5 * np.linalg.norm(np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1]), axis=1)


def test_a_pointed_stern_gets_no_transom_and_a_square_one_does():
    """The aft station of zero breadth closes the hull itself: no transom fan of
    zero-area triangles; an immersed square stern gets the fan (one triangle per
    section segment)."""
    x, yz = _box_sections(0.0)
    verts, faces = hull.sections_mesh(x, yz, 4.0)
    assert len(faces) == 3 * 2                     # 3 gaps between the 4 stations (stem added), 2 segments
    assert np.all(_areas(verts, faces) > 1.0)
    x, yz = _box_sections(5.0)
    verts, faces = hull.sections_mesh(x, yz, 4.0)
    assert len(faces) == 3 * 2 + 2
    # the transom closes the aft end: its area is the section's, 5 m x 4 m (the half hull)
    fan = faces[-2:]
    assert _areas(verts, fan).sum() == pytest.approx(5.0 * 4.0, rel=1e-12)


def test_headings_that_do_not_increase_are_refused():
    with pytest.raises(InputError) as err:
        dataclasses.replace(FRIGATE, headings=FRIGATE.headings[::-1])
    assert err.value.field == "vessel.headings"
    assert err.value.reason == "must be increasing headings in [0, 2π)"


def test_an_excitation_table_that_starts_past_zero_interpolates_at_its_own_headings():
    """The frigate's tables without their 0 heading: at each heading they keep, the RAO is
    the full table's (both interpolate at a node)."""
    cut = dataclasses.replace(FRIGATE, headings=FRIGATE.headings[1:],
                              excitation=FRIGATE.excitation[:, :, 1:])
    w = np.array([0.4, 0.7, 1.1])
    for beta in FRIGATE.headings[1:]:
        np.testing.assert_allclose(cut.rao(w, beta), FRIGATE.rao(w, beta), rtol=1e-9, atol=1e-12)


def test_a_shipx_vessel_keeps_its_length_and_its_damping_table():
    """MSS's supply vessel (tests/data/supply.mat): the particulars are main's Lpp, B, T,
    GM_T, C_B, and damping[i] is the struct's B[:, :, i] (read here from the file)."""
    data = read_mat(ROOT / "tests" / "data" / "supply.mat")["vessel"]
    v = hull.hull_from_mss(data, "supply-shipx")
    main = data["main"]
    assert v.particulars == pytest.approx({"length_m": float(main["Lpp"]), "beam_m": float(main["B"]),
                                           "draught_m": float(main["T"]), "gm_m": float(main["GM_T"]),
                                           "block_coefficient": float(main["C_B"])})
    assert v.particulars["length_m"] == pytest.approx(82.8, abs=1e-4)
    b = np.asarray(data["B"], float)
    for i in (0, 17, b.shape[2] - 1):
        np.testing.assert_array_equal(v.damping[i], b[:, :, i])


# ---------------------------------------------------------------------- ensemble
def test_a_reseeded_short_crested_sea_keeps_its_spreading():
    """The reseeded motion is the motion built afresh with the new seed: same spreading,
    the same component headings."""
    spec = waves.sea_state(4)
    motion = waves.IrregularMotion(spec, "supply", 2.0, 0.0, spreading=3.0, seed=1, components=20)
    got, sensor = ensemble.reseeded(motion, None, 9)
    want = waves.IrregularMotion(spec, "supply", 2.0, 0.0, spreading=3.0, seed=9, components=20)
    assert sensor is None and got.spreading == 3.0 and got.seed == 9
    np.testing.assert_array_equal(got.heading, want.heading)
    np.testing.assert_array_equal(got.coefficients, want.coefficients)


def test_an_interval_pair_splits_at_its_first_equals_sign():
    """``"interval=figure"``: the interval field is the top-level name before the first
    ``=``, the figure the rest (here a nested key holding an ``=``)."""
    runs = [{"lo": [0.0, 0.0], "f": {"a=b": v}} for v in (1.0, 2.0, 3.0)]
    out = ensemble.combine(runs, [0, 1, 2], intervals=["lo=f.a=b"])
    values = np.array([1.0, 2.0, 3.0])
    t95 = 0.9 / math.sqrt(2 * 0.95 * 0.05)    # Student's t with 2 df: t_p = (2p − 1)/√(2p(1 − p))
    half = t95 * values.std(ddof=1) / math.sqrt(3)
    assert out["lo"] == pytest.approx([2.0 - half, 2.0 + half], rel=1e-12)


def test_a_capytaine_dataset_gives_its_panel_count_to_the_provenance():
    """compute_capytaine records the panels of the whole hull (both mirrored halves of
    the sections' mesh) in the dataset; the vessel read from it keeps them."""
    cpt = pytest.importorskip("capytaine", reason="the 'hull' extra (capytaine) is not installed")
    cpt.set_logging("ERROR")
    x, yz = hull.read_sections(ROOT / "tacan_core" / "sea" / "data" / "dtmb5415_sections.csv")
    verts, faces = hull.sections_mesh(x, yz, 6.15, stations=4, points=3)
    ds = hull.compute_capytaine(verts, faces, omega=[0.4, 0.8], wave_directions=[math.pi],
                                center_of_mass=(70.0, 0.0, 1.4), gyradii=(7.6, 35.5, 35.5))
    v = waves.vessel_from_capytaine(ds)
    assert v.provenance["panels"] == 2 * len(faces)


def test_a_likelihood_still_rising_at_the_shape_bound_is_refused():
    """Excesses of 2 to 2.001 over a threshold of 1: the profile log-likelihood
    ℓ_p(k) = n ln k − n ln M(k) + (k − 1) Σ ln z still rises at the bound k_max = 700 / max ln z
    (scipy's bounded search ends at the bound), so the likelihood has no maximum inside the
    range, and the fit is refused rather than returned at the bound."""
    y = np.random.default_rng(0).uniform(2.0, 2.001, 50)
    best_k, k_max = _profile_maximum(y, 1.0)
    assert best_k > k_max * (1 - 1e-6)          # the premise: no interior maximum
    with pytest.raises(ValueError, match="the likelihood has no maximum inside"):
        extremes.weibull_fit(y, 1.0)


def test_a_sections_file_with_other_than_four_columns_is_refused(tmp_path):
    """The sections file's four columns (station_x_m, point, y_m, z_m): a fifth column is
    refused naming the file, not read as a shifted table, and the bundled file reads."""
    src = Path(hull.__file__).with_name("data") / "dtmb5415_sections.csv"
    x, yz = hull.read_sections(src)
    lines = src.read_text().splitlines()
    extra = tmp_path / "five.csv"
    extra.write_text("\n".join([lines[0] + ",extra"] + [ln + ",0" for ln in lines[1:]]) + "\n")
    with pytest.raises(InputError) as e:
        hull.read_sections(extra)
    assert e.value.field == "sections"
    assert e.value.reason == f"{extra}: expected 4 columns (station_x_m, point, y_m, z_m), got 5"
    assert yz.shape == (x.size, int(np.loadtxt(src, delimiter=",", skiprows=1)[:, 1].max()) + 1, 2)


def test_a_record_of_no_duration_has_no_peak_rate_and_no_maximum():
    """A record of 0 s gives no peak rate (n_D = 0, so q n_D <= 1): the MPM and its
    interval are None, as documented, rather than a division by zero."""
    x = np.sin(np.linspace(0.0, 40.0 * np.pi, 4001)) * np.linspace(1.0, 2.0, 4001)
    got = extremes.most_probable_maximum(x, 0.0, 10_800.0)
    assert got.peak_rate == 0.0 and got.value is None and got.ci90 is None


def test_the_mean_curve_of_one_point_curves_is_their_mean_level():
    """Exceedance curves of one point each, in the wire's object form: the mean curve is the
    mean level at that probability (the level's key read from the point itself)."""
    curves = [[{"error_deg": 0.1, "probability": 0.5}], [{"error_deg": 0.3, "probability": 0.5}]]
    assert ensemble._curve_mean(curves) == [{"error_deg": pytest.approx(0.2, abs=1e-15), "probability": 0.5}]


def test_a_cell_at_the_longest_period_is_a_cell_and_an_unknown_spectrum_is_named():
    """Tz is documented in [1, 28] s, both ends included: a cell at 28 s is read, one at
    28.5 s refused; converting a period for a spectrum the climates do not know is refused
    naming ``spectrum``."""
    c = climate.from_table([2.0, 3.0], [climate.MAX_TZ_S, 9.5], [1, 3])
    assert sorted(float(t) for t in c.tz_s) == [9.5, 28.0]
    with pytest.raises(InputError) as e:
        climate.from_table([2.0], [28.5], [1])
    assert e.value.field == "climate"
    with pytest.raises(InputError) as e:
        climate.tp_from_tz(8.0, "bretschneider")
    assert (e.value.field, e.value.reason) == ("spectrum", "must be pierson-moskowitz or jonswap, got 'bretschneider'")


def test_a_hull_form_without_block_or_midship_fullness_or_with_keels_too_long_is_refused():
    """The form coefficients are in (0, 1]: 0 is refused naming the coefficient; bilge keels
    longer than the ship are refused naming both lengths."""
    base = dict(length=142.0, beam=19.06, draught=6.15, block_coefficient=0.5,
                midship_coefficient=0.8, og=0.0)
    for name in ("block_coefficient", "midship_coefficient"):
        with pytest.raises(InputError) as e:
            roll_damping.HullForm(**{**base, name: 0.0})
        assert (e.value.field, e.value.reason) == (f"hull.{name}", "must be > 0, got 0.0")
    with pytest.raises(InputError) as e:
        roll_damping.HullForm(**base, bilge_keel_span=0.6, bilge_keel_length=150.0)
    assert (e.value.field, e.value.reason) == ("hull.bilge_keel_length",
                                               "150 m is longer than the ship (142 m)")


def test_a_station_whose_waterline_carries_rounding_noise_makes_one_station_of_the_lid():
    """The lid's stations are the hull's waterline stations, a station's vertices within
    1e-9 m of each other counted as one (the noise a mesh from another tool carries): the
    square-sterned box of 40 m by 10 m with a stem 10 m ahead, its transom's centre
    3e-10 m off its station, gets a lid of 3 strips x 3 panels covering the half waterplane
    5 m x 40 m + 5 m x 10 m / 2 = 225 m², and no sliver strip between the two x."""
    x, yz = _box_sections(5.0)
    verts, faces = hull.sections_mesh(x, yz, 4.0)
    on_waterline = np.abs(verts[:, 2]) < 1e-9
    centre = np.flatnonzero(on_waterline & (verts[:, 1] == 0.0) & (np.abs(verts[:, 0]) < 1e-9))
    assert centre.size == 1                     # the premise: the transom's centre at the aft station
    noisy = verts.copy()
    noisy[centre, 0] += 3e-10
    lid_v, lid_f = hull._lid_half(noisy)
    stations = np.unique(lid_v[:, 0])
    assert stations == pytest.approx([0.0, 20.0, 40.0, 50.0], abs=1e-9)
    assert len(lid_f) == 3 * 3
    areas = _areas(lid_v, lid_f)
    assert areas.sum() == pytest.approx(5.0 * 40.0 + 0.5 * 5.0 * 10.0, rel=1e-12)
    assert areas.min() > 1.0


def _toy_roll(response):
    """A vessel of the kind ``linearise_for_sea`` takes (a dataclass with a roll amplitude and
    an RAO), whose roll RAO is ``response(φ_a)`` at every frequency and heading; it keeps
    the amplitudes it was asked about and, as HullVessel does, refuses a negative one."""

    @dataclasses.dataclass(frozen=True)
    class Toy:
        roll_amplitude: float
        asked: list = dataclasses.field(default_factory=list)

        def __post_init__(self):
            if self.roll_amplitude < 0:
                raise InputError("vessel.roll_amplitude", f"must be >= 0, got {self.roll_amplitude:g}")

        def rao(self, omega, wave_heading, speed=0.0):
            self.asked.append(self.roll_amplitude)
            out = np.zeros((6,) + np.broadcast(omega, wave_heading).shape, complex)
            out[3] = response(self.roll_amplitude)
            return out

    return Toy


def _unit_gain_frequency(spectrum):
    """The ω_n at which the equivalent amplitude 1.880 σ_φ̇ / ω_n of a roll RAO of 1 is 1:
    σ_φ̇² = ∫ ω² S dω at zero speed in a long-crested sea, on the documented grid (801
    frequencies over 99.99 % of the energy), so that g(φ) is the toy's response(φ)."""
    omega = np.linspace(*spectrum.band(1e-4), 801)
    return roll_damping.LINEARISATION * math.sqrt(np.trapezoid(omega ** 2 * spectrum(omega), omega))


def _rising(amplitude):
    """A roll response that grows with the amplitude, 0.1 + 1.5 φ − φ² (fixed point
    (1/2 + √0.65) / 2 of g = this), for which a secant step can leave φ > 0."""
    return 0.1 + 1.5 * amplitude - amplitude * amplitude


def test_a_secant_step_below_zero_falls_back_to_the_relaxed_step():
    """g(φ) = 0.1 + 1.5 φ − φ² from φ = 0.05: the plain step gives 0.1725; the secant of
    r(φ) = g(φ) − φ through (0.05, 0.1225) and (0.1725, 0.1565) crosses zero at −0.39, so the next
    amplitude is the relaxed (0.1725 + g(0.1725)) / 2 = 0.2507, and the iteration ends at
    the fixed point (1/2 + √0.65) / 2 of g (within the tolerance 1e-4)."""
    spec = waves.sea_state(5)
    law = _rising
    toy = _toy_roll(law)(0.05)
    got = roll_damping.linearise_for_sea(toy, spec, math.pi / 2, 0.0, None, _unit_gain_frequency(spec))
    a0, a1 = 0.05, law(0.05)
    r0, r1 = a1 - a0, law(a1) - a1
    assert a1 - r1 * (a1 - a0) / (r1 - r0) < 0  # the premise: the secant step leaves φ > 0
    assert toy.asked[:3] == pytest.approx([a0, a1, 0.5 * (a1 + law(a1))], rel=1e-12)
    assert got.roll_amplitude == pytest.approx((0.5 + math.sqrt(0.65)) / 2, rel=1e-4)


def test_a_start_whose_residual_is_exactly_the_tolerance_is_accepted():
    """The documented stop |g(φ) − φ| <= tol g(φ) holds with equality: from φ = 0.6 of
    g(φ) = 0.1 + 1.5 φ − φ² (about 0.64), a tol for which tol·g(0.6) is |g(0.6) − 0.6|
    exactly (searched among the floats next to the quotient) returns g(0.6), the first
    evaluation, not a later iterate (g(g(0.6)) is 0.6504)."""
    spec = waves.sea_state(5)
    law = _rising
    wn = _unit_gain_frequency(spec)
    toy = _toy_roll(law)
    g0 = roll_damping.linearise_for_sea(toy(0.6), spec, math.pi / 2, 0.0, None, wn, tol=1.0).roll_amplitude
    assert g0 == pytest.approx(0.64, rel=1e-12)
    d = abs(g0 - 0.6)
    near = [d / g0]
    for toward in (0.0, 1.0):
        t = d / g0
        for _ in range(4):
            t = float(np.nextafter(t, toward))
            near.append(t)
    exact = [t for t in near if t * g0 == d]
    assert exact                                # the premise: the boundary is representable
    got = roll_damping.linearise_for_sea(toy(0.6), spec, math.pi / 2, 0.0, None, wn, tol=exact[0])
    assert got.roll_amplitude == g0


@pytest.fixture(scope="module")
def oblique_case():
    """A coarse DTMB 5415 (4 stations x 3 points: 20 panels) in fresh water (ρ = 1000
    kg/m³) at 2 frequencies, for waves running 45° to port and 45° to starboard of +x
    (Capytaine's directions ±π/4), computed with Capytaine."""
    cpt = pytest.importorskip("capytaine", reason="the 'hull' extra (capytaine) is not installed")
    cpt.set_logging("ERROR")
    x, yz = hull.read_sections(ROOT / "tacan_core" / "sea" / "data" / "dtmb5415_sections.csv")
    verts, faces = hull.sections_mesh(x, yz, 6.15, stations=4, points=3)
    return hull.compute_capytaine(verts, faces, omega=[0.4, 0.8], wave_directions=[math.pi / 4, -math.pi / 4],
                                  center_of_mass=(70.0, 0.0, 1.4), gyradii=(7.6, 35.5, 35.5), rho=1000.0)


def test_headings_on_one_side_are_mirrored_with_sway_roll_and_yaw_negated(oblique_case):
    """Capytaine's direction π/4 alone is mirrored to the other side: the excitation read at
    the project's 45° (Capytaine's −π/4, not solved) is the one Capytaine solved at −π/4,
    all six forces (the hull is symmetric; the solutions agree to 1e-5)."""
    ds = oblique_case
    both = hull.from_capytaine_axes(ds)
    one = hull.from_capytaine_axes(ds.sel(wave_direction=[math.pi / 4]))
    np.testing.assert_allclose(np.degrees(one["headings"]), [45.0, 315.0])
    np.testing.assert_allclose(np.degrees(both["headings"]), [45.0, 315.0])
    scale = np.abs(both["excitation"]).max(axis=(1, 2))[:, None, None]
    np.testing.assert_allclose(one["excitation"] / scale, both["excitation"] / scale, atol=1e-5)
    # the premise: sway, roll and yaw are excited (the mirror's signs are seen)
    assert np.all(np.abs(both["excitation"][[1, 3, 5], :, 0]) > 0.01 * scale[[1, 3, 5], :, 0])


def test_a_capytaine_dataset_gives_its_date_hull_and_density_to_the_provenance(oblique_case):
    """The provenance of a vessel read from a dataset: ``date`` is its
    ``creation_of_dataset`` attribute ("unknown" without one), ``hull`` its ``hull``
    attribute, ``rho`` its rho coordinate, and the viscous roll damping is that of the
    hull form in water of that density."""
    ds = oblique_case.assign_attrs(hull="DTMB 5415, coarse")
    particulars = dict(length_m=142.0, beam_m=19.06, draught_m=6.15, block_coefficient=0.507,
                       midship_coefficient=0.815, og_m=-1.4)
    v = hull.vessel_from_capytaine(ds, particulars=particulars)
    assert v.provenance["date"] == str(ds.attrs["creation_of_dataset"])
    assert v.provenance["hull"] == "DTMB 5415, coarse"
    assert v.provenance["rho"] == float(ds.coords["rho"].values.reshape(-1)[0]) == 1000.0
    form = roll_damping.HullForm(142.0, 19.06, 6.15, 0.507, 0.815, -1.4, density=1000.0)
    want = roll_damping.components(form, v.roll_natural_frequency, v.roll_amplitude, 0.0)
    got = v.roll_damping_parts()
    assert got.pop("extra") == 0.0
    assert got == pytest.approx(want, rel=1e-12)
    undated = ds.copy()
    undated.attrs = {k: a for k, a in ds.attrs.items() if k != "creation_of_dataset"}
    assert hull.vessel_from_capytaine(undated).provenance["date"] == "unknown"


def test_a_hull_vessel_passes_its_iteration_budget_to_the_linearisation():
    """``for_sea``'s ``max_iterations`` is the linearisation's: one secant step from
    0.6 rad is refused, as the linearisation itself refuses it."""
    start = dataclasses.replace(FRIGATE, roll_amplitude=0.6)
    with pytest.raises(InputError) as err:
        start.for_sea(waves.sea_state(5), math.pi / 2, 15 * KNOT, max_iterations=1)
    assert err.value.field == "roll_damping"
    assert err.value.reason == "the roll linearisation did not converge in 1 iterations"
    assert start.for_sea(waves.sea_state(5), math.pi / 2, 15 * KNOT).roll_amplitude < 0.6


def test_a_dataset_read_without_a_name_is_called_capytaine_and_a_file_by_its_stem(oblique_case, tmp_path):
    """The vessel of a dataset given without a name is called ``capytaine``; one read from a
    NetCDF file without a name is called by the file's stem; a name given is kept."""
    pytest.importorskip("h5netcdf", reason="the 'hull' extra (xarray's NetCDF engine) is not installed")
    import capytaine as cpt

    assert hull.vessel_from_capytaine(oblique_case).name == "capytaine"
    assert hull.vessel_from_capytaine(oblique_case, name="mine").name == "mine"
    path = tmp_path / "coarse_5415.nc"
    cpt.export_dataset(str(path), oblique_case, format="netcdf")
    assert hull.vessel_from_capytaine(path).name == "coarse_5415"
