"""Spectra, sea states, spreading, the irregular realisation and recorded motion."""

from __future__ import annotations

import math

import numpy as np
import pytest

import tacan_core as core
from tacan_core import InputError, waves
from tacan_core.sea.waves import harmonic_sum

integrate = pytest.importorskip("scipy.integrate")
interpolate = pytest.importorskip("scipy.interpolate")

THREE_HOURS = np.arange(1_080_000) / 100.0


# ---------------------------------------------------------------- spectra
@pytest.mark.parametrize("hs,tp", [(3.25, 9.7), (0.88, 7.5), (11.5, 16.4)])
def test_pierson_moskowitz_integrates_to_hs(hs, tp):
    """DNV-RP-C205's PM: ∫ S dω = Hs²/16 exactly (closed form), checked with quad."""
    s = waves.pierson_moskowitz(hs, tp)
    m0, _ = integrate.quad(s, 0.0, np.inf, limit=200)
    assert m0 == pytest.approx(hs ** 2 / 16, rel=1e-8)
    assert s.m0() == pytest.approx(hs ** 2 / 16, rel=1e-6)


@pytest.mark.parametrize("gamma", [1.0, 2.0, 3.3, 5.0, 7.0])
def test_jonswap_shape_and_normalisation(gamma):
    """Peak value A_γ γ S_PM(ωp); σ = 0.07 / 0.09 each side; 1 − 0.287 ln γ keeps
    4√m0 within 1.5 % of Hs (the DNV approximation; quad, independent)."""
    hs, tp = 3.25, 9.7
    s = waves.jonswap(hs, tp, gamma)
    pm = waves.pierson_moskowitz(hs, tp)
    wp = 2 * math.pi / tp
    a = 1 - 0.287 * math.log(gamma)
    assert s(wp) == pytest.approx(a * gamma * pm(wp), rel=1e-12)
    for sigma, x in ((0.07, wp * (1 - 0.07)), (0.09, wp * (1 + 0.09))):
        assert s(x) == pytest.approx(a * gamma ** math.exp(-0.5) * pm(x), rel=1e-12), sigma
    m0 = integrate.quad(s, 0.0, wp, limit=400)[0] + integrate.quad(s, wp, np.inf, limit=400)[0]
    assert 4 * math.sqrt(m0) == pytest.approx(hs, rel=0.015)
    assert s.m0() == pytest.approx(m0, rel=1e-5)


def test_dnv_gamma_rule_and_sea_states():
    assert waves.dnv_gamma(4.0, 3.6 * 2) == 5.0
    assert waves.dnv_gamma(4.0, 4.5 * 2) == pytest.approx(math.exp(5.75 - 1.15 * 4.5))
    assert waves.dnv_gamma(4.0, 5.0 * 2) == 1.0
    assert waves.jonswap(4.0, 8.0).gamma == pytest.approx(math.exp(5.75 - 1.15 * 4.0))
    table = {3: (0.88, 7.5), 4: (1.88, 8.8), 5: (3.25, 9.7), 6: (5.0, 12.4), 7: (7.5, 15.0),
             8: (11.5, 16.4)}  # Bales (1983)
    for n, (hs, tp) in table.items():
        s = waves.sea_state(n)
        assert (s.hs, s.tp, s.sea_state) == (hs, tp, n)
        assert s.gamma == waves.dnv_gamma(hs, tp)
    assert waves.sea_state(8).gamma == pytest.approx(math.exp(5.75 - 1.15 * 16.4 / math.sqrt(11.5)))
    assert waves.sea_state(0).hs == 0.0 and waves.sea_state(2).hs == 0.3
    assert waves.sea_state(5, gamma=3.3).gamma == 3.3


@pytest.mark.parametrize("call,field", [
    (lambda: waves.jonswap(-1.0, 9.0), "hs"), (lambda: waves.jonswap(3.0, 0.0), "tp"),
    (lambda: waves.jonswap(3.0, 9.0, 0.5), "gamma"), (lambda: waves.jonswap(float("nan"), 9.0), "hs"),
    (lambda: waves.sea_state(9), "sea_state"), (lambda: waves.sea_state(2.5), "sea_state"),
    (lambda: waves.Spectrum(3.0, 9.0, 2.0, kind="pierson-moskowitz"), "gamma"),
    (lambda: waves.Spectrum(3.0, 9.0, kind="bretschneider"), "spectrum"),
])
def test_spectrum_errors_name_the_field(call, field):
    with pytest.raises(InputError) as err:
        call()
    assert err.value.field == field


@pytest.mark.parametrize("s", [1.0, 2.0, 7.5, 40.0])
def test_spreading_density_integrates_to_one(s):
    total, _ = integrate.quad(lambda th: float(waves.spreading_density(th, s)), -math.pi / 2,
                              math.pi / 2, limit=200)
    assert total == pytest.approx(1.0, rel=1e-9)
    theta, weight = waves.spreading_quadrature(s)
    mean_cos2, _ = integrate.quad(lambda th: float(waves.spreading_density(th, s)) * math.cos(th) ** 2,
                                  -math.pi / 2, math.pi / 2)
    assert np.sum(weight * np.cos(theta) ** 2) == pytest.approx(mean_cos2, rel=1e-4)


# ---------------------------------------------------------------- response_rms
def _independent_rms(vessel, spectrum, beta, speed=0.0):
    """quad over ω of |H|² S, H from scipy's RegularGridInterpolator on Re and Im."""
    heads = np.append(vessel.headings, 2 * math.pi)
    table = np.concatenate([vessel.rao_table, vessel.rao_table[:, :, :1]], axis=2)
    out = {}
    for d, name in enumerate(waves.DOF):
        parts = []
        for part in (np.real, np.imag):
            if vessel.speeds.size == 1:
                parts.append(interpolate.RegularGridInterpolator((vessel.omega, heads), part(table[d, ..., 0])))
            else:
                parts.append(interpolate.RegularGridInterpolator((vessel.omega, heads, vessel.speeds),
                                                                 part(table[d])))

        def h2(w, parts=parts):
            w = min(max(w, vessel.omega[0]), vessel.omega[-1])
            p = [w, beta % (2 * math.pi)] + ([] if vessel.speeds.size == 1 else [speed])
            return float(parts[0](p)[0] ** 2 + parts[1](p)[0] ** 2)

        lo, hi = 0.05, vessel.omega[-1]
        var, _ = integrate.quad(lambda w: h2(w) * float(spectrum(w)), lo, hi, limit=400,
                                points=list(vessel.omega[(vessel.omega > lo) & (vessel.omega < hi)]))
        out[name] = math.sqrt(var)
    return out


@pytest.mark.parametrize("name,beta_deg,speed,spec", [
    ("supply", 90.0, 0.0, waves.jonswap(3.25, 9.7, 3.3)),
    ("supply", 150.0, 0.0, waves.sea_state(6)),
    ("s175", 120.0, 5.144444, waves.sea_state(5)),
    ("s175", 60.0, 3.0, waves.sea_state(7)),
])
def test_response_rms_against_scipy_integration(name, beta_deg, speed, spec):
    v = waves.vessel(name)
    ours = v.response_rms(spec, math.radians(beta_deg), speed)
    ref = _independent_rms(v, spec, math.radians(beta_deg), speed)
    for dof in waves.DOF:
        assert ours[dof] == pytest.approx(ref[dof], rel=2e-3, abs=1e-6 * max(ref.values())), dof


def test_response_rms_reference_figures():
    """The reference figures of docs/seas.md: supply vessel, beam sea, sea state 5 with γ = 3.3, zero speed:
    roll about 2.16° RMS and heave about 0.85 m."""
    r = waves.vessel("supply").response_rms(waves.sea_state(5, gamma=3.3), math.pi / 2)
    assert math.degrees(r["roll"]) == pytest.approx(2.16, abs=0.005)
    assert r["heave"] == pytest.approx(0.85, abs=0.005)


def test_spread_response_is_the_average_over_directions():
    v = waves.vessel("supply")
    spec = waves.sea_state(5)
    s = 4.0
    want = {}
    # independent: quad over θ of D(θ) σ²(β + θ) with σ² from the long-crested rms
    for dof in ("roll", "heave", "pitch"):
        var, _ = integrate.quad(
            lambda th: float(waves.spreading_density(th, s))
            * v.response_rms(spec, math.pi / 2 + th)[dof] ** 2, -math.pi / 2, math.pi / 2,
            points=np.radians(np.arange(-80.0, 81.0, 10.0)),  # the table's heading kinks
            limit=50, epsabs=0, epsrel=1e-5)
        want[dof] = math.sqrt(var)
    got = v.response_rms(spec, math.pi / 2, spreading=s)
    for dof in ("roll", "heave", "pitch"):
        assert got[dof] == pytest.approx(want[dof], rel=2e-3), dof


# ---------------------------------------------------------------- the realisation
def test_blocked_sum_equals_direct_summation():
    """The blocked phasor product against cos summed directly, on 3 h grids (uniform,
    shifted by ±1 ms as simulate asks) and on arbitrary times."""
    rng = np.random.default_rng(0)
    m = 200
    omega = rng.uniform(0.2, 3.0, m) * np.where(rng.random(m) < 0.2, -1, 1)
    c = rng.normal(size=(3, m)) + 1j * rng.normal(size=(3, m))
    scale = np.abs(c).sum(axis=1)
    for t in (THREE_HOURS[:200_000] * 5.4 + 1e-3, THREE_HOURS[-70_000:] - 1e-3):
        got = harmonic_sum(c, omega, t)
        idx = rng.choice(t.size, 300, replace=False)
        want = np.array([[np.sum(np.abs(c[d]) * np.cos(omega * t[i] + np.angle(c[d]))) for i in idx]
                         for d in range(3)])
        assert np.max(np.abs(got[:, idx] - want) / scale[:, None]) < 1e-12
    t = rng.uniform(0, 10_800, 5000)
    got = harmonic_sum(c, omega, t)
    want = np.array([np.cos(np.outer(t, omega) + np.angle(c[d])) @ np.abs(c[d]) for d in range(3)])
    assert np.max(np.abs(got - want) / scale[:, None]) < 1e-12
    assert harmonic_sum(c, omega, 12.5).shape == (3,)


@pytest.mark.parametrize("n", [4096, 30_000, 70_001, 300_000])
def test_blocked_sum_of_every_block_size_equals_direct_summation(n):
    """Grids whose length picks blocks of 128, 256, 512 and 1024 samples (the power of
    two nearest 2√N) against cosines summed directly, 1e-12 of Σ|c|."""
    rng = np.random.default_rng(n)
    m = 200
    omega = rng.uniform(0.2, 3.0, m) * np.where(rng.random(m) < 0.2, -1, 1)
    c = rng.normal(size=(2, m)) + 1j * rng.normal(size=(2, m))
    t = 17.0 + np.arange(n) / 50.0
    got = harmonic_sum(c, omega, t)
    idx = np.concatenate([[0, n - 1], rng.choice(n, 200, replace=False)])
    want = np.array([np.cos(np.outer(t[idx], omega) + np.angle(c[d])) @ np.abs(c[d])
                     for d in range(2)])
    assert np.max(np.abs(got[:, idx] - want) / np.abs(c).sum(axis=1)[:, None]) < 1e-12
    assert waves._block_samples(n) == {4096: 128, 30_000: 256, 70_001: 512, 300_000: 1024}[n]


def test_shifted_series_is_the_series_at_the_shifted_times():
    """The sea at t + s by phasors turned by e^{iωs} (one sum for every shift) against the
    series evaluated at t + s, on a blocked grid and on a few samples (direct sum)."""
    motion = core.SCENARIOS["frigate-ss5"].motion
    scale = np.abs(motion.coefficients).sum(axis=1)
    for t in (np.arange(30_000) / 50.0, np.array([0.0, 3.3, 599.98])):
        shifts = (-1e-3, 0.0, 2.5e-3)
        got = motion.shifted_series(t, shifts, ("heave", "roll", "pitch"))
        assert got.shape == (3, 3) + t.shape
        for k, s in enumerate(shifts):
            want = motion.series(t + s, ("heave", "roll", "pitch"))
            rows = [waves.DOF.index(d) for d in ("heave", "roll", "pitch")]
            assert np.max(np.abs(got[k] - want) / scale[rows][:, None]) < 1e-13


@pytest.fixture(scope="module")
def ss5_supply():
    return waves.IrregularMotion(waves.jonswap(3.25, 9.7, 3.3), "supply", math.pi / 2, seed=1)


def test_realised_hs_over_three_hours(ss5_supply):
    """4·std of the realised elevation within 3 % of Hs over 3 h."""
    for motion in (ss5_supply, waves.IrregularMotion(waves.sea_state(7), "s175", 2.5, 5.0, seed=4)):
        z = motion.elevation(THREE_HOURS)
        assert 4 * np.std(z) == pytest.approx(motion.spectrum.hs, rel=0.03)


CASES = [
    ("supply", 90.0, 0.0, None, waves.jonswap(3.25, 9.7, 3.3)),
    ("supply", 135.0, 0.0, None, waves.sea_state(6)),
    ("supply", 180.0, 0.0, 10.0, waves.sea_state(5)),
    ("s175", 90.0, 0.0, None, waves.sea_state(6)),
    ("s175", 150.0, 5.144444, None, waves.sea_state(7)),
    ("s175", 45.0, 7.716667, None, waves.sea_state(6)),   # following quarter: ω_e folds
    ("s175", 120.0, 3.9, 4.0, waves.sea_state(5)),        # between table speeds, spread
    ("frigate", 120.0, 7.7, None, waves.sea_state(5)),
    ("frigate", 60.0, 7.7, None, waves.sea_state(6)),
    ("frigate", 90.0, 7.7, None, waves.sea_state(5)),
    ("frigate-box", 120.0, 7.7, None, waves.sea_state(5)),
]


@pytest.mark.parametrize("name,beta_deg,speed,spread,spec", CASES)
def test_time_domain_rms_matches_response_rms(name, beta_deg, speed, spread, spec):
    """3 h at 100 Hz, 200 components: roll, pitch and heave RMS within 5 %."""
    motion = waves.IrregularMotion(spec, name, math.radians(beta_deg), speed, spread, seed=7)
    want = motion.response_rms()
    x = motion.series(THREE_HOURS, ("roll", "pitch", "heave"))
    for dof, series in zip(("roll", "pitch", "heave"), x):
        if want[dof] < 1e-3 * (1.0 if dof == "heave" else math.radians(1)):
            continue  # nothing to measure (roll in head seas)
        assert np.sqrt(np.mean(series ** 2)) == pytest.approx(want[dof], rel=0.05), dof


def test_seed_reproduces_and_draws_in_the_documented_order():
    spec = waves.sea_state(5)
    a = waves.IrregularMotion(spec, "supply", 1.0, seed=11, spreading=5.0)
    b = waves.IrregularMotion(spec, "supply", 1.0, seed=11, spreading=5.0)
    c = waves.IrregularMotion(spec, "supply", 1.0, seed=12, spreading=5.0)
    t = np.linspace(0, 100, 50)
    np.testing.assert_array_equal(a.series(t), b.series(t))
    assert not np.allclose(a.series(t), c.series(t))
    u = np.random.default_rng(11).random(3 * 200)
    np.testing.assert_array_equal(a.phase, 2 * math.pi * u[200:400])
    assert np.all(np.diff(a.omega) > 0)
    lo, hi = spec.band(1e-5)   # the band of the spectral moments (99.999 % of the energy)
    assert lo <= a.omega[0] and a.omega[-1] <= hi


@pytest.mark.parametrize("beta_deg,speed", [(180.0, 0.0), (150.0, 7.0), (20.0, 8.0), (90.0, 4.0)])
def test_the_ship_rides_the_earth_fixed_sea(beta_deg, speed):
    """wave_elevation at the ship's position on a straight track is the elevation the
    motion responds to (encounter frequency, folding in following seas included)."""
    track = core.ShipTrack(position=(120.0, -40.0, 0.0), heading=math.radians(35), speed=speed)
    m = waves.IrregularMotion(waves.sea_state(5), "frigate", math.radians(beta_deg), speed, seed=3)
    if beta_deg == 20.0:
        assert np.any(m.omega_e < 0)
    t = np.linspace(0.0, 300.0, 41)
    pos, _ = track.at(t)
    field = np.array([m.wave_elevation(p[0], p[1], ti, track) for p, ti in zip(pos, t)])
    np.testing.assert_allclose(field, m.elevation(t), rtol=0, atol=1e-9 * m.spectrum.hs)


def test_grid_elevation_equals_pointwise():
    m = waves.IrregularMotion(waves.sea_state(6), "s175", 2.0, 5.0, spreading=3.0, seed=2)
    x = np.linspace(-300, 300, 17)
    y = np.linspace(-200, 250, 13)
    track = core.ShipTrack(position=(10.0, 20.0, 0.0), heading=1.0, speed=5.0)
    grid = m.wave_elevation_grid(x, y, 42.0, track)
    xx, yy = np.meshgrid(x, y, indexing="ij")
    np.testing.assert_allclose(grid, m.wave_elevation(xx, yy, 42.0, track), atol=1e-10)
    assert grid.shape == (17, 13)


def test_simulate_takes_irregular_motion_and_blocks_agree():
    m = waves.IrregularMotion(waves.sea_state(5), "frigate", math.radians(120), 7.7, seed=1)
    sc = core.SCENARIOS["frigate-ss5"]
    whole = core.simulate(sc.mast, sc.track, m, sc.target, 200.0, 50.0)
    assert whole.summary.max_pointing_error < 1e-9
    roll, _, _ = m.attitude(whole.t)
    np.testing.assert_array_equal(whole.roll, roll)
    blocks = list(core.simulate_blocks(sc.mast, sc.track, m, sc.target, 200.0, 50.0,
                                       block_samples=4500))
    np.testing.assert_allclose(np.concatenate([b.solution.alpha for b in blocks]),
                               whole.solution.alpha, rtol=0, atol=1e-12)


def test_irregular_motion_errors():
    spec = waves.sea_state(5)
    for kwargs, field in (({"seed": -1}, "seed"), ({"components": 0}, "components"),
                          ({"spreading": -2.0}, "spreading"), ({"speed": 2.0}, "speed"),
                          ({"wave_heading": float("inf")}, "wave_heading")):
        args = {"spectrum": spec, "vessel": "supply", "wave_heading": 1.0, **kwargs}
        with pytest.raises(InputError) as err:
            waves.IrregularMotion(**args)
        assert err.value.field == field
    calm = waves.IrregularMotion(waves.sea_state(0), "supply", 1.0)
    assert np.all(calm.series(np.linspace(0, 10, 11)) == 0.0)


# ---------------------------------------------------------------- recorded motion
def test_recorded_motion_is_exact_for_quadratics_and_replays_samples():
    t = np.sort(np.random.default_rng(1).uniform(0, 60, 200))
    t[0], t[-1] = 0.0, 60.0
    q = 0.01 * t ** 2 - 0.3 * t + 1.0
    rec = waves.RecordedMotion(t, q, 0.5 * q, -q, heave=2 * q)
    tt = np.linspace(0, 60, 997)
    want = 0.01 * tt ** 2 - 0.3 * tt + 1.0
    roll, pitch, yaw = rec.attitude(tt)
    np.testing.assert_allclose(roll, want, atol=1e-12)
    np.testing.assert_allclose(yaw, -want, atol=1e-12)
    np.testing.assert_allclose(rec.translation(tt)[2], 2 * want, atol=1e-12)
    np.testing.assert_array_equal(rec.translation(tt)[0], 0.0)
    np.testing.assert_allclose(rec.attitude(t)[0], q, atol=1e-14)


def test_recorded_csv_and_simulate(tmp_path):
    t = np.arange(0, 30.0001, 0.1)
    path = tmp_path / "mru.csv"
    with open(path, "w") as fh:
        fh.write("t_s,roll_deg,pitch_deg,yaw_deg,heave_m,comment\n")
        for ti in t:
            fh.write(f"{ti:.3f},{10 * math.sin(0.7 * ti):.9f},{2 * math.sin(1.1 * ti):.9f},"
                     f"{179.9 + 0.5 * ti:.6f},{math.sin(0.5 * ti):.9f},x\n")
    rec = waves.RecordedMotion.from_csv(path)
    roll, _, yaw = rec.attitude(np.array([10.05]))
    assert math.degrees(roll[0]) == pytest.approx(10 * math.sin(0.7 * 10.05), abs=2e-3)
    assert math.degrees(yaw[0]) == pytest.approx(179.9 + 0.5 * 10.05, abs=1e-6)  # no ±180° jump
    sc = core.SCENARIOS["frigate-ss5"]
    res = core.simulate(sc.mast, sc.track, rec, sc.target, 30.0, 20.0)
    assert res.summary.max_pointing_error < 1e-9
    with pytest.raises(InputError, match="outside the recorded span") as err:
        core.simulate(sc.mast, sc.track, rec, sc.target, 31.0, 20.0)
    assert err.value.field == "motion.t"


@pytest.mark.parametrize("text,field,match", [
    ("t_s,roll_deg,pitch_deg\n0,1,2\n", "motion.columns", "yaw_deg"),
    ("t_s,roll_deg,pitch_deg,yaw_deg\n0,1,2,3\n0,1,2,3\n", "motion.t", "strictly increasing"),
    ("t_s,roll_deg,pitch_deg,yaw_deg\n0,1,2,3\n1,1,x,3\n", "motion.pitch_deg", "not a number"),
    ("t_s,roll_deg,pitch_deg,yaw_deg\n0,1,2,3\nnan,1,2,3\n", "motion.t", "non-finite"),
    ("t_s,roll_deg,pitch_deg,yaw_deg\n0,1,2,3\n", "motion.t", "at least 2"),
])
def test_recorded_csv_errors(tmp_path, text, field, match):
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(InputError, match=match) as err:
        waves.RecordedMotion.from_csv(p)
    assert err.value.field == field


def test_harmonic_sum_on_an_uneven_grid_is_the_direct_sum():
    """5 000 times (above the blocked path's threshold) that are not an even grid: the sum
    is Re Σ c e^{iωt} summed directly, not the uniform-grid recurrence."""
    rng = np.random.default_rng(5)
    t = np.sort(rng.uniform(0.0, 300.0, 5000))
    omega = np.linspace(0.3, 1.8, 40)
    coeff = rng.normal(size=(2, 40)) + 1j * rng.normal(size=(2, 40))
    want = np.array([[sum((c * np.exp(1j * w * tk)).real for c, w in zip(row, omega)) for tk in t[:50]]
                     for row in coeff])
    got = waves.harmonic_sum(coeff, omega, t)
    np.testing.assert_allclose(got[:, :50], want, rtol=1e-9, atol=1e-9 * np.abs(coeff).sum())
    direct = (coeff @ np.exp(1j * np.outer(omega, t))).real
    np.testing.assert_allclose(got, direct, rtol=1e-9, atol=1e-9 * np.abs(coeff).sum())


def test_irregular_motion_refuses_what_is_not_a_vessel():
    with pytest.raises(InputError) as err:
        waves.IrregularMotion(waves.sea_state(5), 3, 0.0, 0.0)
    assert str(err.value) == "vessel: expected a Vessel or a name, got int"


# ---------------------------------------------------------------- edges (mutmut survivors)
@pytest.mark.parametrize("s", [0.5, 1.0, 2.0])
def test_spreading_density_is_zero_from_a_right_angle_on(s):
    """D(θ) = 0 for |θ| >= π/2 (the docstring's definition): exactly zero at ±π/2, where
    cos θ rounds to 6e-17 and cos^2s θ would leave a tiny positive density."""
    theta = np.array([-math.pi, -0.5 * math.pi, 0.5 * math.pi, 2.0, 3.0])
    np.testing.assert_array_equal(waves.spreading_density(theta, s), 0.0)
    inside = waves.spreading_density(np.array([0.0, 1.0]), s)
    norm = math.gamma(s + 1) / (math.sqrt(math.pi) * math.gamma(s + 0.5))
    np.testing.assert_allclose(inside, norm * np.cos([0.0, 1.0]) ** (2 * s), rtol=1e-13)


def test_wave_elevation_off_the_track_is_the_documented_sum():
    """ζ(x, y, t) = Σ a_i cos(ω_i t − k_i ((x − x0) cos μ_i + (y − y0) sin μ_i) + ε_i) with
    μ_i = K0 + β_i, summed directly at points away from the ship's track (on the track
    only cos(K0 − μ_i) enters, which cannot tell K0 + β from K0 − β)."""
    k0 = math.radians(35)
    track = core.ShipTrack(position=(120.0, -40.0, 0.0), heading=k0, speed=5.0)
    m = waves.IrregularMotion(waves.sea_state(5), "frigate", math.radians(60), 5.0,
                              spreading=4.0, seed=3, components=60)
    rng = np.random.default_rng(8)
    x, y, t = rng.uniform(-800, 800, 9), rng.uniform(-800, 800, 9), 17.3
    k = m.omega ** 2 / 9.81
    mu = k0 + m.heading
    want = np.array([np.sum(m.amplitude * np.cos(m.omega * t - k * ((xi - 120.0) * np.cos(mu)
                                                                   + (yi + 40.0) * np.sin(mu)) + m.phase))
                     for xi, yi in zip(x, y)])
    scale = m.amplitude.sum()
    np.testing.assert_allclose(m.wave_elevation(x, y, t, track), want, rtol=0, atol=1e-11 * scale)
    grid = m.wave_elevation_grid(x, y[:3], t, track)
    np.testing.assert_allclose(np.diag(grid[:3]), want[:3], rtol=0, atol=1e-11 * scale)


def test_a_beam_sea_runs_toward_starboard():
    """One long-crested component, β = π/2, ship heading east (K0 = π/2): the crest runs
    south at the phase speed c = g/ω, so ζ(x − c τ, y, t + τ) = ζ(x, y, t), and along the
    crest (east-west) the elevation does not change."""
    track = core.ShipTrack(position=(0.0, 0.0, 0.0), heading=0.5 * math.pi, speed=0.0)
    m = waves.IrregularMotion(waves.sea_state(5), "supply", 0.5 * math.pi, 0.0, seed=5,
                              components=1)
    c = 9.81 / m.omega[0]
    a = m.amplitude[0]
    for tau in (1.7, 4.0):
        here = m.wave_elevation(30.0, 10.0, 2.0, track)
        there = m.wave_elevation(30.0 - c * tau, 10.0, 2.0 + tau, track)
        assert float(there) == pytest.approx(float(here), abs=1e-9 * a)
        moved_north = m.wave_elevation(30.0 + c * tau, 10.0, 2.0 + tau, track)
        assert abs(float(moved_north) - float(here)) > 1e-3 * a
    np.testing.assert_allclose(m.wave_elevation(30.0, [-400.0, 0.0, 250.0], 2.0, track),
                               float(m.wave_elevation(30.0, 10.0, 2.0, track)), atol=1e-9 * a)


def test_fastest_angular_frequency_is_the_largest_encounter_frequency():
    """max_i |ω_i − ω_i² U cos β_i / g| (the encounter frequency), here in a following
    quartering sea at speed where some components fold to negative ω_e."""
    m = waves.IrregularMotion(waves.sea_state(6), "s175", math.radians(30), 7.7, seed=2)
    w_e = m.omega - m.omega ** 2 * 7.7 * np.cos(m.heading) / 9.81
    assert np.any(w_e < 0)
    assert m.fastest_angular_frequency() == pytest.approx(np.max(np.abs(w_e)), rel=1e-14)


def test_sea_field_errors_name_the_argument():
    m = waves.IrregularMotion(waves.sea_state(4), "supply", 1.0, seed=1, components=20)
    for call, field in ((lambda: m.wave_elevation(0.0, 0.0, float("nan")), "t"),
                        (lambda: m.wave_elevation([0.0, float("inf")], 0.0, 1.0), "x"),
                        (lambda: m.wave_elevation_grid([0.0], [float("nan")], 1.0), "y"),
                        (lambda: m.wave_elevation_grid([float("nan")], [0.0], 1.0), "x"),
                        (lambda: m.wave_elevation_grid([0.0], [0.0], float("inf")), "t")):
        with pytest.raises(InputError) as err:
            call()
        assert err.value.field == field
    with pytest.raises(InputError) as err:
        waves.RecordedMotion.from_arrays([0.0, 1.0], [0.0, float("nan")], [0.0, 0.0], [0.0, 0.0])
    assert err.value.field == "motion.roll" and err.value.indices == (1,)


def test_recorded_csv_header_and_path_errors(tmp_path):
    empty = tmp_path / "empty.csv"
    empty.write_text("")
    with pytest.raises(InputError) as err:
        waves.RecordedMotion.from_csv(empty)
    assert err.value.field == "motion.columns"
    assert err.value.reason == (f"{empty} lacks the column(s) t_s, roll_deg, pitch_deg, yaw_deg "
                                "(header: empty)")
    two = tmp_path / "two.csv"
    two.write_text("t_s, roll_deg ,heave_m\n0,1,2\n1,1,2\n")
    with pytest.raises(InputError) as err:
        waves.RecordedMotion.from_csv(two)
    assert err.value.reason == (f"{two} lacks the column(s) pitch_deg, yaw_deg "
                                "(header: t_s, roll_deg, heave_m)")
    missing = tmp_path / "nowhere.csv"
    with pytest.raises(InputError) as err:
        waves.RecordedMotion.from_csv(missing)
    assert err.value.field == "motion.path"
    assert err.value.reason.startswith(f"cannot read {missing}: ")


def test_recorded_span_error_lists_the_first_ten_samples_outside():
    rec = waves.RecordedMotion([0.0, 1.0, 2.0], [0.0, 0.1, 0.2], [0.0] * 3, [0.0] * 3)
    t = np.concatenate([np.linspace(0.0, 2.0, 5), 2.5 + np.arange(14.0)])  # 14 outside, from 5 on
    with pytest.raises(InputError) as err:
        rec.attitude(t)
    assert err.value.field == "motion.t"
    assert err.value.indices == tuple(range(5, 15))
    assert err.value.reason == "t = 2.5 s is outside the recorded span [0, 2] s"


@pytest.mark.parametrize("earth", ["wgs84", "flat"])
def test_ship_state_on_a_geodetic_track_in_an_irregular_sea(earth):
    """Due north at U from 56° N: on the WGS-84 track the ship is at the moving frame's
    origin plus its wave translation; on the flat plane it is U t north of the start
    (the meridian arc) plus the translation. Course 0, so surge is north, sway east."""
    from tacan_core.earth.flightpaths import GeodeticTrack
    from tacan_core.earth.motion import ship_state

    u = 7.7
    track = GeodeticTrack(latitude=math.radians(56.0), longitude=math.radians(3.0), course=0.0,
                          speed=u, earth=earth)
    m = waves.IrregularMotion(waves.sea_state(5), "frigate", math.radians(120), u, seed=1,
                              components=50)
    t = np.linspace(0.0, 120.0, 7)
    ship = ship_state(track, m, t)
    surge, sway, heave = m.translation(t)
    north = u * t if earth == "flat" else 0.0
    np.testing.assert_allclose(ship.position, np.stack([north + surge, sway, heave], axis=-1),
                               rtol=0, atol=1e-6)
    np.testing.assert_array_equal(ship.roll, m.attitude(t)[0])


def test_scenario_solve_at_keeps_the_scenario_model():
    """frigate-ss5 (irregular sea) with the printed model: Scenario.solve_at solves with
    model="paper", whose lever arm misses (errata E10: pointing error above 1e-3 rad)
    where the exact model points to 1e-9, and it equals simulate's series at those times."""
    import dataclasses

    sc = dataclasses.replace(core.SCENARIOS["frigate-ss5"], model="paper", duration=2.0)
    res = sc.run()
    idx = [0, 37, 99]
    _, _, sol = sc.solve_at(res.t[idx])
    np.testing.assert_array_equal(sol.alpha, res.solution.alpha[idx])
    assert np.max(sol.pointing_error) > 1e-3
    _, _, exact = dataclasses.replace(sc, model="exact").solve_at(res.t[idx])
    assert np.max(exact.pointing_error) < 1e-9


# ---------------------------------------------------------------- more edges (mutmut survivors)
@pytest.mark.parametrize("seed", [True, 2.5, -1, "1"])
def test_seed_must_be_a_non_negative_integer(seed):
    with pytest.raises(InputError) as err:
        waves.IrregularMotion(waves.sea_state(4), "supply", 1.0, seed=seed, components=10)
    assert (err.value.field, err.value.reason) == ("seed", f"must be an integer >= 0, got {seed!r}")


def test_spreading_quadrature_by_hand():
    """s = 1, five points over [−π/2, π/2]: D ∝ cos²θ = 0, ½, 1, ½, 0, trapezoid end
    weights halved (zero here), normalised: 0, ¼, ½, ¼, 0."""
    theta, weight = waves.spreading_quadrature(1.0, 5)
    np.testing.assert_allclose(theta, [-math.pi / 2, -math.pi / 4, 0.0, math.pi / 4, math.pi / 2],
                               rtol=0, atol=1e-15)
    np.testing.assert_allclose(weight, [0.0, 0.25, 0.5, 0.25, 0.0], rtol=0, atol=1e-15)
    theta, weight = waves.spreading_quadrature(None)
    assert theta.tolist() == [0.0] and weight.tolist() == [1.0]


def test_one_component_and_read_only_realisation():
    """components = 1 is allowed: one wave over the whole band, a = √(2 S(ω₁) (ω_hi − ω_lo));
    the realisation's arrays cannot be changed behind its coefficients' back."""
    spec = waves.sea_state(5)
    m = waves.IrregularMotion(spec, "supply", 1.0, seed=3, components=1)
    lo, hi = spec.band(1e-5)
    assert m.omega.shape == (1,) and lo <= m.omega[0] <= hi
    assert m.amplitude[0] == pytest.approx(math.sqrt(2 * float(spec(m.omega[0])) * (hi - lo)), rel=1e-12)
    for name in ("omega", "phase", "heading", "amplitude", "omega_e", "coefficients"):
        with pytest.raises(ValueError, match="read-only"):
            getattr(m, name)[0] = 0.0


def test_series_errors_name_t():
    m = waves.IrregularMotion(waves.sea_state(4), "supply", 1.0, seed=1, components=10)
    for call in (lambda: m.series([0.0, float("nan")]), lambda: m.attitude(float("inf")),
                 lambda: m.translation([float("nan")]), lambda: m.elevation(float("nan"))):
        with pytest.raises(InputError) as err:
            call()
        assert err.value.field == "t"


def _pm_closed_form(hs, tp, w):
    wp = 2 * math.pi / tp
    return 5.0 / 16.0 * hs ** 2 * wp ** 4 * w ** -5.0 * np.exp(-1.25 * (w / wp) ** -4)


def test_spectrum_in_double_precision_and_zero_at_and_below_zero():
    """S(ω) is evaluated in float64 whatever the input's dtype (float32 frequencies give the
    closed form at those frequencies to 1e-13), and is 0 for ω <= 0 (ω = 0 included)."""
    w32 = np.array([0.4, 0.65, 1.3], dtype=np.float32)
    for spec in (waves.pierson_moskowitz(3.25, 9.7), waves.jonswap(3.25, 9.7, 3.3)):
        got = spec(w32)
        assert got.dtype == np.float64
        want = spec(w32.astype(np.float64))
        np.testing.assert_allclose(got, want, rtol=1e-13)
        np.testing.assert_array_equal(spec(np.array([-1.0, 0.0])), 0.0)
        assert float(spec(0.0)) == 0.0
    np.testing.assert_allclose(waves.pierson_moskowitz(3.25, 9.7)(w32),
                               _pm_closed_form(3.25, 9.7, w32.astype(np.float64)), rtol=1e-13)


@pytest.mark.parametrize("call,field,reason", [
    (lambda: waves.pierson_moskowitz(float("nan"), 9.0), "hs", "must be finite, got nan"),
    (lambda: waves.pierson_moskowitz(3.0, 0.0), "tp", "must be > 0, got 0.0"),
    (lambda: waves.pierson_moskowitz(3.0, -4.0), "tp", "must be > 0, got -4.0"),
    (lambda: waves.Spectrum(3.0, 50.0), "tp", "must be within 1 to 40 s, got 50"),
])
def test_spectrum_validation_reasons(call, field, reason):
    with pytest.raises(InputError) as err:
        call()
    assert (err.value.field, err.value.reason) == (field, reason)


def test_spectrum_stores_floats():
    s = waves.Spectrum(np.int64(3), 9, 2)
    assert (type(s.hs), type(s.tp), type(s.gamma)) == (float, float, float)
    assert (s.hs, s.tp, s.gamma) == (3.0, 9.0, 2.0)


def test_harmonic_in_double_precision():
    """A sinusoid of float32 times is A sin(2π t / T + φ) in float64 at those times."""
    h = core.Harmonic(math.radians(15), 9.0, 0.5)
    t32 = np.linspace(0.0, 300.0, 101, dtype=np.float32)
    t64 = t32.astype(np.float64)
    got = h(t32)
    assert got.dtype == np.float64
    np.testing.assert_allclose(got, math.radians(15) * np.sin(2 * math.pi * t64 / 9.0 + 0.5),
                               rtol=0, atol=1e-14)


def test_a_flat_track_refuses_a_geodetic_target_and_sight_names_t():
    from tacan_core.earth.flightpaths import StraightLeg
    from tacan_core.earth.motion import scene, sight

    track = core.ShipTrack(position=(0.0, 0.0, 0.0), heading=0.0, speed=5.0)
    m = waves.IrregularMotion(waves.sea_state(4), "frigate", 2.0, 5.0, seed=1, components=10)
    leg = StraightLeg(math.radians(56.5), math.radians(3.0), height=3000.0, course=0.0, speed=100.0)
    want = ("target", "a geodetic target needs a geodetic ship track (GeodeticTrack or "
                      "WaypointTrack), not a flat ShipTrack")
    for call in (lambda: scene(track, m, leg, np.zeros(2)),
                 lambda: sight(track, leg, np.zeros(2), np.zeros((2, 3)))):
        with pytest.raises(InputError) as err:
            call()
        assert (err.value.field, err.value.reason) == want
    with pytest.raises(InputError) as err:
        sight(track, core.Target((1000.0, 0.0, -100.0)), [0.0, float("nan")], np.zeros((2, 3)))
    assert err.value.field == "t"


def test_band_of_a_pierson_moskowitz_spectrum_is_its_closed_form():
    """S_PM's energy below ω is exp(−5/4 (ωp/ω)⁴) of the whole (∫ A ω⁻⁵ e^{−Bω⁻⁴} dω =
    A/(4B) e^{−Bω⁻⁴}), so the band holding all but ``lost`` (half each side) is
    ω = ωp (5/4 / −ln F)^¼ at F = lost/2 and 1 − lost/2; by default lost = 1e-3."""
    spec = waves.pierson_moskowitz(3.0, 9.0)
    wp = 2 * math.pi / 9.0

    def edge(fraction):
        return wp * (1.25 / -math.log(fraction)) ** 0.25

    for lost, band in ((1e-3, spec.band()), (1e-2, spec.band(1e-2))):
        np.testing.assert_allclose(band, (edge(lost / 2), edge(1 - lost / 2)), rtol=2e-3)
    # a sea with no energy the grid can hold (Hs² underflows): the band falls back to 0.5 to 5 ωp
    assert waves.pierson_moskowitz(1e-200, 9.0).band() == (0.5 * wp, 5.0 * wp)


def test_recorded_motion_messages_name_the_row_and_the_margin(tmp_path):
    p = tmp_path / "bad.csv"
    p.write_text("t_s,roll_deg,pitch_deg,yaw_deg\n0,1,2,3\n1,1,x,3\n")
    with pytest.raises(InputError) as err:
        waves.RecordedMotion.from_csv(p)
    assert err.value.reason == f"row 3 of {p}: 'x' is not a number"   # line 3 of the file
    missing = tmp_path / "nowhere.csv"
    with pytest.raises(InputError) as err:
        waves.RecordedMotion.from_csv(missing)
    assert err.value.reason == f"cannot read {missing}: No such file or directory"
    with pytest.raises(InputError) as err:
        waves.RecordedMotion([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0], margin=-0.5)
    assert (err.value.field, err.value.reason) == ("margin", "must be >= 0, got -0.5")


def test_two_recorded_samples_are_joined_by_a_straight_line():
    """With two samples the slopes are the chord's: the record is linear between them,
    here from t = 2 s to 4 s (not from 0, so that t[1] - t[0] differs from t[1] + t[0])."""
    rec = waves.RecordedMotion([2.0, 4.0], [0.0, 0.2], [0.1, -0.1], [0.0, 0.0])
    roll, pitch, _ = rec.attitude(np.array([2.5, 3.0, 3.5]))
    np.testing.assert_allclose(roll, [0.05, 0.1, 0.15], rtol=1e-13)
    np.testing.assert_allclose(pitch, [0.05, 0.0, -0.05], rtol=1e-13, atol=1e-15)


def test_spectrum_bounds_and_float32_spreading():
    """Hs above 30 m and non-positive Tp are refused, each naming its field; the spreading
    density of float32 directions is computed in double."""
    with pytest.raises(InputError) as err:
        waves.Spectrum(hs=30.5, tp=12.0)
    assert (err.value.field, err.value.reason) == ("hs", "must be <= 30 m (no sea is higher), got 30.5")
    for tp in (0.0, -5.0):
        with pytest.raises(InputError) as err:
            waves.jonswap(3.0, tp)
        assert err.value.field == "tp"
    th = np.array([0.1, -0.7, 1.2], dtype=np.float32)
    np.testing.assert_allclose(waves.spreading_density(th, 3.0), waves.spreading_density(th.astype(float), 3.0),
                               rtol=1e-14, atol=0)


def test_recorded_csv_translations_come_from_their_columns(tmp_path):
    p = tmp_path / "rec.csv"
    p.write_text("t_s,roll_deg,pitch_deg,yaw_deg,surge_m,sway_m,heave_m\n"
                 "0,0,0,0,1,2,3\n1,0,0,0,1,2,3\n2,0,0,0,1,2,3\n")
    rec = waves.RecordedMotion.from_csv(p)
    surge, sway, heave = rec.translation(np.array([0.5, 1.5]))
    np.testing.assert_allclose([surge, sway, heave], [[1.0, 1.0], [2.0, 2.0], [3.0, 3.0]], rtol=1e-14)


def test_spreading_quantile_is_the_exact_inverse_cdf_of_cos2s():
    """The directions of a short-crested sea are quantiles of cos^2s: θ(u) with
    ∫_{−π/2}^{θ} D = u. Compared with the exact CDF, F(θ) = ½ + ½ sign θ I_{sin²θ}(½, s + ½)
    (the regularised incomplete beta function), inverted by root finding, at 203 levels u
    across (0, 1) and into both tails, for s from 0.1 to MAX_SPREADING. The tolerance is
    relative to the spread: 5e-4 of the standard deviation of θ (at s = 1000, 1.1e-5 rad),
    which the 8193-point table meets with margin; a table twice as coarse does not."""
    special = pytest.importorskip("scipy.special")
    optimize = pytest.importorskip("scipy.optimize")

    def cdf(th, s):
        return 0.5 + 0.5 * math.copysign(1.0, th) * special.betainc(0.5, s + 0.5, math.sin(th) ** 2)

    u = np.concatenate([(np.arange(200) + 0.5) / 200, [1e-6, 1e-4, 1 - 1e-4]])
    for s in (0.1, 1.0, 2.0, 10.0, 75.0, waves.MAX_SPREADING):
        want = np.array([optimize.brentq(lambda th: cdf(th, s) - v, -0.5 * math.pi, 0.5 * math.pi,
                                         xtol=1e-15) for v in u])
        sigma = math.sqrt(integrate.quad(lambda th: th * th * waves.spreading_density(th, s),
                                         -0.5 * math.pi, 0.5 * math.pi, points=[0.0], limit=200)[0])
        got = waves._spreading_quantile(u, s)
        assert np.max(np.abs(got - want)) < 5e-4 * sigma, s


def test_kept_factors_give_the_sum_recomputed_and_large_ones_are_not_kept():
    """harmonic_sum keeps the last few small block factors (the attitude, translation and
    sensor of one run share them): a sum with them kept equals the sum recomputed bit for
    bit, and a factor above waves._KEEP_BYTES is recomputed, not kept."""
    motion = core.SCENARIOS["frigate-ss5"].motion
    t = np.arange(30_000) / 50.0
    waves._within_block_kept.cache_clear()
    waves._block_starts_kept.cache_clear()
    first = motion.series(t, ("roll",))
    kept = motion.series(t, ("roll",))
    assert waves._within_block_kept.cache_info().hits == 1
    assert waves._block_starts_kept.cache_info().hits == 1
    np.testing.assert_array_equal(kept, first)
    waves._within_block_kept.cache_clear()
    np.testing.assert_array_equal(motion.series(t, ("roll",)), first)
    rng = np.random.default_rng(3)
    omega = rng.uniform(0.2, 3.0, 3000)                    # 3000 × 1024 × 16 B = 49 MB
    before = waves._within_block_kept.cache_info().currsize
    harmonic_sum(np.ones((1, 3000), complex), omega, np.arange(300_000) / 50.0)
    assert waves._within_block_kept.cache_info().currsize == before



def _blas_threads() -> set[int]:
    import threadpoolctl

    return {lib["num_threads"] for lib in threadpoolctl.threadpool_info() if lib["user_api"] == "blas"}


def test_single_threaded_blas_holds_one_thread_while_any_thread_is_inside_and_restores_after():
    """OpenBLAS has one thread count per process: when two threads overlap in the context
    (a server's requests; the viewer's loop and its series), the first one leaving must not
    give the second, still inside, the old count back, nor leave the count at one after both
    have left. The interleaving is forced with events (states, no timing)."""
    import threading

    import threadpoolctl

    if not _blas_threads():
        pytest.skip("no BLAS library that threadpoolctl can control")
    with threadpoolctl.threadpool_limits(limits=2, user_api="blas"):
        assert _blas_threads() == {2}
        a_inside, b_inside, a_left = threading.Event(), threading.Event(), threading.Event()
        seen: dict[str, set[int]] = {}

        def a():
            with waves.single_threaded_blas():
                a_inside.set()
                assert b_inside.wait(30)
                seen["a"] = _blas_threads()
            a_left.set()

        def b():
            assert a_inside.wait(30)
            with waves.single_threaded_blas():
                b_inside.set()
                assert a_left.wait(30)
                seen["b after a left"] = _blas_threads()
                x = harmonic_sum(np.ones((1, 3), complex), np.array([0.3, 0.5, 0.9]), np.arange(4096) * 0.02)
                seen["b after a product"] = _blas_threads()
            seen["x"] = x

        threads = [threading.Thread(target=f) for f in (a, b)]
        for th in threads:
            th.start()
        for th in threads:
            th.join(60)
        assert not any(th.is_alive() for th in threads)
        assert seen["a"] == seen["b after a left"] == seen["b after a product"] == {1}
        assert _blas_threads() == {2}            # the count found before, once both have left
        # and the product inside equals the direct sum of its three cosines
        t = np.arange(4096) * 0.02
        np.testing.assert_allclose(seen["x"][0], sum(np.cos(w * t) for w in (0.3, 0.5, 0.9)), atol=1e-12)
