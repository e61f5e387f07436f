"""The computed frigate (DTMB 5415 from Capytaine tables), the Capytaine reader and the
viscous roll damping (tacan_core.sea.hull, tacan_core.sea.roll_damping)."""

import dataclasses
import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from tacan_core import waves
from tacan_core.sea import hull, roll_damping
from tacan_core.errors import InputError
from tacan_core.sea.vessels import GRAVITY

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = ROOT / "tacan_core" / "sea" / "data" / "dtmb5415_sections.csv"
FRIGATE = waves.vessel("frigate")
KNOT = 1852.0 / 3600.0


def _capytaine():
    return pytest.importorskip("capytaine", reason="the 'hull' extra (capytaine) is not installed")


# ---------------------------------------------------------------------- the Capytaine reader
@pytest.fixture(scope="module")
def small_case(tmp_path_factory):
    """A coarse DTMB 5415 (10 stations x 4 points: 62 panels) at 3 frequencies and 3
    directions, computed with Capytaine, and its NetCDF file."""
    cpt = _capytaine()
    cpt.set_logging("ERROR")
    x, yz = hull.read_sections(SECTIONS)
    verts, faces = hull.sections_mesh(x, yz, 6.15, stations=10, points=4)
    ds = hull.compute_capytaine(verts, faces, omega=[0.3, 0.55, 0.9],
                                wave_directions=[0.0, math.pi / 2, math.pi],
                                center_of_mass=(70.0, 0.0, 1.4), gyradii=(7.6, 35.5, 35.5))
    path = tmp_path_factory.mktemp("capytaine") / "small.nc"
    cpt.export_dataset(str(path), ds)
    return ds, path


DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")


def _by_hand(ds, dofs, direction):
    """Capytaine's own convention, solved apart from tacan_core: [−ω²(M + A) − iωB + C] X
    = F (e^{−iωt}, z up) at one wave direction, for the degrees of freedom ``dofs``."""
    sel = dict(radiating_dof=list(dofs), influenced_dof=list(dofs))
    out = []
    for w in ds.omega.values:
        m = ds.inertia_matrix.sel(**sel).values
        c = ds.hydrostatic_stiffness.sel(**sel).values
        a = ds.added_mass.sel(omega=w, **sel).transpose("influenced_dof", "radiating_dof").values
        b = ds.radiation_damping.sel(omega=w, **sel).transpose("influenced_dof", "radiating_dof").values
        f = ds.excitation_force.sel(omega=w, wave_direction=direction,
                                    influenced_dof=list(dofs)).values
        # the wave referred to the rotation centre (x_r, y_r) instead of the origin
        x_r, y_r, _ = ds.rotation_center.values.reshape(-1)
        f = f * np.exp(-1j * w ** 2 / GRAVITY * (x_r * math.cos(direction) + y_r * math.sin(direction)))
        out.append(np.linalg.solve(-w ** 2 * (m + a) - 1j * w * b + c, f))
    return np.array(out).T   # (dofs, omega)


def test_capytaine_dataset_gives_the_hand_solved_motion(small_case):
    """The six degrees of freedom solved by hand from the dataset's coefficients in
    Capytaine's convention; the vessel's RAO is the conjugate with sway, heave, pitch and
    yaw negated (y port, z up → y starboard, z down). Capytaine's direction π (head sea)
    is the project's 180°, its π/2 (waves running toward port) the project's 270°. The
    mirrored mesh decouples surge, heave, pitch from sway, roll, yaw: each 3x3 block
    alone gives the same motion (to 1e-5: the lid)."""
    ds, _ = small_case
    v = waves.vessel_from_capytaine(ds)
    w = ds.omega.values
    sign = np.array([[1], [-1], [-1], [1], [-1], [-1]])
    for direction, heading in ((math.pi, math.pi), (math.pi / 2, 1.5 * math.pi), (0.0, 0.0)):
        want = np.conj(_by_hand(ds, DOFS, direction)) * sign
        np.testing.assert_allclose(v.rao(w, heading), want, rtol=1e-9, atol=1e-12)
    vertical = np.conj(_by_hand(ds, ("Surge", "Heave", "Pitch"), math.pi)) * sign[[0, 2, 4]]
    np.testing.assert_allclose(v.rao(w, math.pi)[[0, 2, 4]], vertical, rtol=1e-5)
    lateral = np.conj(_by_hand(ds, ("Sway", "Roll", "Yaw"), math.pi / 2)) * sign[[1, 3, 5]]
    np.testing.assert_allclose(v.rao(w, 1.5 * math.pi)[[1, 3, 5]], lateral, rtol=1e-4, atol=1e-8)
    # heave alone (one degree of freedom): within its coupling to pitch in the longer
    # waves (5 % at 0.3 and 0.55 rad/s; 24 % at 0.9, where pitch is near resonance)
    one = ds.sel(radiating_dof="Heave", influenced_dof="Heave")
    f = one.excitation_force.sel(wave_direction=math.pi).values
    z = (-w ** 2 * (one.inertia_matrix.values + one.added_mass.values) - 1j * w * one.radiation_damping.values
         + one.hydrostatic_stiffness.values)
    np.testing.assert_allclose(np.abs(v.rao(w, math.pi)[2])[:2], np.abs(f / z)[:2], rtol=0.05)


def test_capytaine_netcdf_file_reads_as_the_dataset(small_case):
    ds, path = small_case
    a = waves.vessel_from_capytaine(ds)
    b = waves.vessel_from_capytaine(path)
    assert b.name == "small" and b.provenance["solver"] == "Capytaine"
    assert b.provenance["solver_version"] == _capytaine().__version__
    w, beta = np.linspace(0.2, 1.0, 9), np.linspace(0.0, 2 * math.pi, 7)[:, None]
    np.testing.assert_allclose(b.rao(w, beta, 3.0), a.rao(w, beta, 3.0), rtol=1e-12, atol=1e-15)
    # the three directions 0, 90, 180 are mirrored to the other side
    np.testing.assert_allclose(np.degrees(b.headings), [0, 90, 180, 270])


def test_reader_refuses_what_is_not_an_equation_of_motion(small_case, tmp_path):
    ds, _ = small_case
    with pytest.raises(InputError) as err:
        waves.vessel_from_capytaine(ds.drop_vars("hydrostatic_stiffness"))
    assert err.value.field == "vessel" and "hydrostatic_stiffness" in err.value.reason
    with pytest.raises(InputError) as err:
        waves.vessel_from_capytaine(ds.sel(radiating_dof=["Heave", "Pitch"]))
    assert "Surge" in err.value.reason
    with pytest.raises(InputError) as err:
        waves.vessel_from_capytaine(tmp_path / "absent.nc")
    assert err.value.field == "vessel" and "no such file" in err.value.reason
    bad = tmp_path / "bad.nc"
    bad.write_bytes(b"not a netcdf file at all")
    with pytest.raises(InputError) as err:
        waves.vessel_from_capytaine(bad)
    assert err.value.field == "vessel" and "not a readable NetCDF file" in err.value.reason
    with pytest.raises(InputError) as err:
        waves.vessel_from_capytaine(42)
    assert "xarray Dataset" in err.value.reason


def test_without_the_extra_the_runtime_and_the_frigate_still_work():
    """capytaine and xarray blocked: tacan_core imports, the bundled frigate moves, and the
    solver and the NetCDF reader each say in one line which extra they need."""
    code = (
        "import sys\n"
        "for m in ('capytaine', 'xarray', 'h5netcdf', 'scipy'): sys.modules[m] = None\n"
        "import tacan_core, math\n"
        "from tacan_core import waves, hull\n"
        "from tacan_core.errors import InputError\n"
        "v = waves.vessel('frigate'); assert abs(v.rao(0.5, math.pi, 7.7)[2]) > 0\n"
        "for call in (lambda: hull.compute_capytaine([], [], omega=[1], wave_directions=[0],"
        " center_of_mass=(0, 0, 0), gyradii=(1, 1, 1)),"
        " lambda: waves.vessel_from_capytaine('x.nc')):\n"
        "    try: call()\n"
        "    except InputError as e: print(e.reason)\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT,
                         timeout=120)
    assert out.returncode == 0, out.stderr
    lines = out.stdout.strip().splitlines()
    assert len(lines) == 2 and all("'hull' extra" in line for line in lines)


# ---------------------------------------------------------------------- the bundled frigate
def test_frigate_provenance_and_box():
    p = FRIGATE.provenance
    for key in ("hull", "panels", "solver", "solver_version", "frequencies", "headings_deg", "date"):
        assert p[key], key
    assert "DTMB 5415" in p["hull"] and p["solver"] == "Capytaine" and p["panels"] >= 300
    assert isinstance(FRIGATE, waves.HullVessel)
    box = waves.vessel("frigate-box")
    assert isinstance(box, waves.ParametricVessel) and "model" in box.description


def test_frigate_long_wave_limits():
    """Waves far longer than the ship (λ 6.2 km at 0.1 rad/s): heave → −ζ (down +),
    head-sea pitch → i k (bow up ahead of the crest), beam-sea roll → i k (the ship
    follows the wave slope; within 5 %: at 0.1 rad/s the roll is 4 % below its
    resonance's quasi-static range), sway → −i (the orbital motion)."""
    w = 0.1
    k = w ** 2 / GRAVITY
    head = FRIGATE.rao(w, math.pi)
    assert head[2] == pytest.approx(-1.0, abs=0.01)
    assert head[4] / (1j * k) == pytest.approx(1.0, abs=0.01)
    beam = FRIGATE.rao(w, math.pi / 2)
    assert beam[3] / (1j * k) == pytest.approx(1.0, abs=0.05)
    assert beam[1] == pytest.approx(-1j, abs=0.02)
    assert abs(head[3]) < 1e-9 and abs(head[1]) < 1e-9   # no roll, no sway in head seas


def test_frigate_roll_period_from_gm_and_gyradius():
    """ω_n² = C44 / (M44 + A44(ω_n)) about G with C44 = ρ g ∇ GM and M44 = m k²: the
    period from GM and the radius of gyration, lengthened by the added inertia (A44 moved
    from the reference point to G by hand: A44 + z (A24 + A42) + z² A22, z = OG); and it is
    where the six-degree-of-freedom beam-sea roll RAO peaks (viscous damping off; 2 %, the
    sway coupling)."""
    p = FRIGATE.particulars
    m = p["displacement_t"] * 1000.0
    gm = FRIGATE.stiffness[3, 3] / (m * GRAVITY)
    assert gm == pytest.approx(1.90, abs=0.01)
    dry = 2 * math.pi * p["roll_gyradius_m"] / math.sqrt(GRAVITY * gm)
    a, _ = FRIGATE._coefficients(np.array(FRIGATE.roll_natural_frequency))
    z = p["og_m"]   # G below the reference point (negative: above it)
    a44_g = a[3, 3] + z * (a[1, 3] + a[3, 1]) + z ** 2 * a[1, 1]
    assert FRIGATE.roll_period == pytest.approx(dry * math.sqrt(1 + a44_g / (m * p["roll_gyradius_m"] ** 2)),
                                                rel=1e-6)
    assert 1.05 * dry < FRIGATE.roll_period < 1.25 * dry
    bare = dataclasses.replace(FRIGATE, bilge_keel_span_m=0.0, bilge_keel_length_m=0.0,
                               particulars={}, extra_roll_damping=0.0)
    w = np.linspace(0.3, 0.8, 5001)
    peak = w[np.argmax(np.abs(bare.rao(w, math.pi / 2)[3]))]
    assert peak == pytest.approx(FRIGATE.roll_natural_frequency, rel=0.03)


def test_npz_round_trip(tmp_path):
    path = tmp_path / "f.npz"
    FRIGATE.to_npz(path)
    back = hull.HullVessel.from_npz(path, bilge_keel_span_m=0.6, bilge_keel_length_m=36.0,
                                    course_keeping=FRIGATE.course_keeping)
    w = np.linspace(0.05, 2.5, 41)
    np.testing.assert_array_equal(back.rao(w, 2.0, 5.0), FRIGATE.rao(w, 2.0, 5.0))
    assert back.provenance == FRIGATE.provenance


def test_speed_bounds_and_bad_fields():
    assert FRIGATE.check_speed(20 * KNOT) == 20 * KNOT
    for bad in (-1.0, 17.0, float("nan")):
        with pytest.raises(InputError) as err:
            FRIGATE.check_speed(bad, "track.speed")
        assert err.value.field == "track.speed"
    with pytest.raises(InputError) as err:
        dataclasses.replace(FRIGATE, extra_roll_damping=-0.1)
    assert err.value.field == "vessel.extra_roll_damping"
    with pytest.raises(InputError) as err:
        dataclasses.replace(FRIGATE, bilge_keel_span_m=0.5, bilge_keel_length_m=0.0)
    assert err.value.field == "hull.bilge_keel_span"
    with pytest.raises(InputError) as err:
        dataclasses.replace(FRIGATE, bilge_keel_length_m=200.0)
    assert err.value.field == "hull.bilge_keel_length"


def test_encounter_frequency_enters_the_radiation_not_the_excitation():
    """At speed, the RAO is the zero-speed equation of motion at ω_e with the excitation
    of the wave's own ω (the documented approximation), written out apart here."""
    v = dataclasses.replace(FRIGATE, particulars={}, bilge_keel_span_m=0.0, bilge_keel_length_m=0.0,
                            course_keeping=None)
    w, beta, u = 0.6, math.radians(150), 8.0
    we = w - w ** 2 * u * math.cos(beta) / GRAVITY
    i = np.searchsorted(v.omega, we) - 1
    f = (we - v.omega[i]) / (v.omega[i + 1] - v.omega[i])
    a = (1 - f) * v.added_mass[i] + f * v.added_mass[i + 1]
    b = (1 - f) * v.damping[i] + f * v.damping[i + 1]
    force = v._excitation(np.array([w]), np.array([beta]))[:, 0]
    want = np.linalg.solve(-we ** 2 * (v.mass + a) + 1j * we * b + v.stiffness, force)
    np.testing.assert_allclose(v.rao(w, beta, u), want, rtol=1e-12)


# ---------------------------------------------------------------------- roll damping
FORM = roll_damping.HullForm(length=142.0, beam=19.06, draught=6.15, block_coefficient=0.506,
                             midship_coefficient=0.816, og=-1.405, bilge_keel_span=0.6,
                             bilge_keel_length=36.0)


def test_friction_is_kato_with_the_amplitude_in():
    """B_F = 4/(3π) ρ S_F r_f³ φ_a ω C_f, C_f = 1.328 (3.22 r_f² φ_a² / (T ν))^−½, written
    with φ_a (which cancels) and Ikeda's speed factor 1 + 4.1 U/(ωL)."""
    h, w, u = FORM, 0.5, 7.7
    cb, bd, ogd = h.block_coefficient, h.beam / h.draught, h.og / h.draught
    rf = h.draught * ((0.887 + 0.145 * cb) * (1.7 + cb * bd) - 2.0 * ogd) / math.pi
    sf = h.length * (1.75 * h.draught + cb * h.beam)
    for phi in (0.05, 0.3):
        cf = 1.328 * (3.22 * rf ** 2 * phi ** 2 / ((2 * math.pi / w) * 1.14e-6)) ** -0.5
        bf = 4 / (3 * math.pi) * 1025.0 * sf * rf ** 3 * phi * w * cf
        got = roll_damping.components(h, w, phi, u)["friction"]
        assert got == pytest.approx(bf * (1 + 4.1 * u / (w * h.length)), rel=1e-12)


def test_lift_is_the_ittc_expanded_form():
    """ITTC 7.5-02-07-04.5: B_L = 0.15/2 ρ U L d³ k_N (1 − 2.8 OG/d + 4.667 (OG/d)²) with
    k_N = 2π d/L for C_M <= 0.92 (l_0 = 0.3 d, l_R = 0.5 d multiplied out)."""
    h = FORM
    for u in (0.0, 5.0, 10.0):
        ogd = h.og / h.draught
        want = (0.15 / 2 * 1025.0 * u * h.length * h.draught ** 3 * (2 * math.pi * h.draught / h.length)
                * (1 - 2.8 * ogd + 0.7 / 0.15 * ogd ** 2))
        assert roll_damping.lift_damping(h, u) == pytest.approx(want, rel=1e-12, abs=1e-9)
    # fuller midship sections: k_N = 2π d/L + κ (4.1 B/L − 0.045), κ = 0 up to C_M 0.92,
    # 0.1 up to 0.97 and 0.3 above (Ikeda's lift; the ITTC procedure's table)
    for cm, kappa in ((0.92, 0.0), (0.93, 0.1), (0.95, 0.1), (0.97, 0.1), (0.971, 0.3), (0.98, 0.3)):
        fuller = dataclasses.replace(h, midship_coefficient=cm)
        k_n = 2 * math.pi * h.draught / h.length + kappa * (4.1 * h.beam / h.length - 0.045)
        assert roll_damping.lift_damping(fuller, 5.0) / roll_damping.lift_damping(h, 5.0) == pytest.approx(
            k_n / (2 * math.pi * h.draught / h.length), rel=1e-12), cm


def test_eddy_and_bilge_keel_parts_grow_with_amplitude_and_eddy_fades_with_speed():
    h, w = FORM, 0.5
    e1 = roll_damping.components(h, w, 0.1)["eddy"]
    assert roll_damping.components(h, w, 0.2)["eddy"] == pytest.approx(2 * e1, rel=1e-12)
    k = 0.04 * w * h.length / 7.7
    assert roll_damping.components(h, w, 0.1, 7.7)["eddy"] == pytest.approx(e1 * k ** 2 / (1 + k ** 2))
    bk = [roll_damping.components(h, w, a)["bilge_keels"] for a in (0.05, 0.1, 0.2, 0.3)]
    assert all(b > 0 for b in bk) and np.all(np.diff(bk) > 0)
    none = dataclasses.replace(h, bilge_keel_span=0.0, bilge_keel_length=0.0)
    assert roll_damping.components(none, w, 0.1)["bilge_keels"] == 0.0
    assert roll_damping.ranges_exceeded(h, w) == ["C_M 0.816 (fitted 0.9 to 0.99)"]


def test_linearisation_reaches_its_fixed_point_from_any_start():
    """for_sea: φ_a = 1.880 σ_φ̇ / ω_n, σ_φ̇ recomputed here on a finer grid (20001 points
    over 0.05 to 3 rad/s); two starting amplitudes give the same φ_a."""
    spec, beta, u = waves.sea_state(5), math.pi / 2, 15 * KNOT
    a = dataclasses.replace(FRIGATE, roll_amplitude=0.001).for_sea(spec, beta, u)
    b = dataclasses.replace(FRIGATE, roll_amplitude=0.6).for_sea(spec, beta, u)
    assert a.roll_amplitude == pytest.approx(b.roll_amplitude, rel=1e-3)
    w = np.linspace(0.05, 3.0, 20001)
    we = w - w ** 2 * u * math.cos(beta) / GRAVITY
    rate = math.sqrt(np.trapezoid(np.abs(we * a.rao(w, beta, u)[3]) ** 2 * spec(w), w))
    assert a.roll_amplitude == pytest.approx(roll_damping.LINEARISATION * rate / a.roll_natural_frequency,
                                             rel=2e-3)
    assert roll_damping.LINEARISATION == pytest.approx(1.8800, abs=1e-4)
    calm = FRIGATE.for_sea(waves.sea_state(0), beta, u)
    assert calm is FRIGATE


def test_bilge_keels_and_speed_damp_the_beam_sea_roll():
    spec, beta = waves.sea_state(5), math.pi / 2
    bare = dataclasses.replace(FRIGATE, bilge_keel_span_m=0.0, bilge_keel_length_m=0.0)
    roll = {(bk, u): v.response_rms(spec, beta, u)["roll"]
            for bk, v in ((False, bare), (True, FRIGATE)) for u in (0.0, 15 * KNOT)}
    assert roll[True, 0.0] < roll[False, 0.0] and roll[True, 15 * KNOT] < roll[False, 15 * KNOT]
    assert roll[False, 15 * KNOT] < roll[False, 0.0]     # lift
    extra = dataclasses.replace(FRIGATE, extra_roll_damping=0.05)
    assert extra.response_rms(spec, beta, 15 * KNOT)["roll"] < roll[True, 15 * KNOT]
    # heave and pitch do not feel the roll damping
    assert extra.response_rms(spec, beta, 0.0)["heave"] == pytest.approx(
        FRIGATE.response_rms(spec, beta, 0.0)["heave"], rel=1e-6)


def test_irregular_motion_uses_the_linearised_vessel():
    m = waves.IrregularMotion(waves.sea_state(6), "frigate", math.pi / 2, 15 * KNOT, seed=2, components=60)
    lin = FRIGATE.for_sea(waves.sea_state(6), math.pi / 2, 15 * KNOT)
    assert m.vessel.roll_amplitude == pytest.approx(lin.roll_amplitude, rel=1e-12)
    np.testing.assert_allclose(m.coefficients[3], lin.rao(m.omega, m.heading, 15 * KNOT)[3] *
                               m.amplitude * np.exp(1j * m.phase), rtol=1e-12)


def test_sections_mesh_is_closed_and_matches_the_sections():
    """The half mesh's displaced volume by the divergence theorem (∫ x n_x dS over the
    mesh closed by the waterplane at z = 0 and the centre plane) equals the sections'
    volume 2 ∫∫ y dz dx by the trapezoidal rule, to the discretisation (1 %)."""
    x, yz = hull.read_sections(SECTIONS)
    verts, faces = hull.sections_mesh(x, yz, 6.15)
    # volume below z = 0 from z n_z over the wetted half (the waterplane has z = 0)
    vol = 0.0
    for f in faces:
        p = verts[f]
        if f[2] == f[3]:
            p = p[:3]
        for j in range(1, len(p) - 1):
            a, b, c = p[0], p[j], p[j + 1]
            n = 0.5 * np.cross(b - a, c - a)
            vol += (a[2] + b[2] + c[2]) / 3 * n[2]
    areas = np.array([2 * np.trapezoid(s[:, 0], s[:, 1]) for s in yz])
    assert 2 * abs(vol) == pytest.approx(np.trapezoid(areas, x), rel=0.01)
    assert verts[:, 1].min() >= 0 and verts[:, 2].max() <= 1e-12


# ---------------------------------------------------------------------- S175: the same pipeline
S175_HULL = hull.HullVessel.from_npz(ROOT / "tests" / "data" / "s175_shipx_hull.npz")
S175_TABLE = waves.vessel("s175")
SEAS = [(ss, beta) for ss in (5, 6, 7) for beta in (180.0, 150.0, 120.0, 90.0)]


@pytest.mark.parametrize("ss,beta_deg", SEAS)
def test_s175_equation_of_motion_matches_shipx_at_zero_speed(ss, beta_deg):
    """The frigate's solver on ShipX's own zero-speed S175 coefficients against ShipX's
    motion table: heave and pitch RMS within 10 % (measured: heave +2 to +6 %, pitch
    within 1 % away from beam seas). In beam seas pitch is small (0.17 to 0.31°) and the
    two differ by up to 0.11°: compared to 0.2°."""
    spec, beta = waves.sea_state(ss), math.radians(beta_deg)
    a, b = S175_HULL.response_rms(spec, beta), S175_TABLE.response_rms(spec, beta)
    assert a["heave"] == pytest.approx(b["heave"], rel=0.10)
    if beta_deg == 90.0:
        assert abs(math.degrees(a["pitch"] - b["pitch"])) < 0.2
    else:
        assert a["pitch"] == pytest.approx(b["pitch"], rel=0.10)


@pytest.mark.parametrize("speed", [2.572222, 5.144444, 7.716667, 10.28889])
def test_s175_zero_speed_coefficients_at_encounter_frequency_cost(speed):
    """Zero-speed coefficients at the encounter frequency against ShipX's forward-speed
    table (sea state 6 head, bow and bow-quartering; 5 at 60°): heave and pitch RMS
    within 15 % up to Fn 0.25 (measured: heave −12 % to +3 %, pitch −7 % to +4 %,
    docs/seas.md)."""
    for ss, beta_deg in ((6, 180.0), (6, 150.0), (6, 120.0), (5, 60.0)):
        spec, beta = waves.sea_state(ss), math.radians(beta_deg)
        a, b = S175_HULL.response_rms(spec, beta, speed), S175_TABLE.response_rms(spec, beta, speed)
        assert a["heave"] == pytest.approx(b["heave"], rel=0.15)
        assert a["pitch"] == pytest.approx(b["pitch"], rel=0.15)


def test_hull_vessel_refuses_bad_tables():
    fields = {f: getattr(FRIGATE, f) for f in ("name", "description", "omega", "headings", "mass",
                                               "stiffness", "added_mass", "damping", "excitation")}
    for name, value, reason in (
            ("omega", FRIGATE.omega[::-1], "increasing"),
            ("headings", FRIGATE.headings + 7.0, "[0, 2π)"),
            ("damping", FRIGATE.damping[:3], "expected shape"),
            ("excitation", np.full(FRIGATE.excitation.shape, np.nan + 0j), "finite")):
        with pytest.raises(InputError) as err:
            hull.HullVessel(**{**fields, name: value})
        assert err.value.field == f"vessel.{name}" and reason in err.value.reason
    capsizing = FRIGATE.stiffness.copy()
    capsizing[3, 3] = -1.0
    with pytest.raises(InputError) as err:
        hull.HullVessel(**{**fields, "stiffness": capsizing})
    assert err.value.field == "vessel.stiffness" and "GM" in err.value.reason
    with pytest.raises(InputError) as err:
        hull.HullVessel(**fields, bilge_keel_span_m=0.5, bilge_keel_length_m=30.0)
    assert err.value.field == "vessel.bilge_keel_span_m"   # no hull particulars
    with pytest.raises(InputError) as err:
        hull.hull_from_mss({"freqs": [0.5]}, "x")
    assert err.value.field == "vessel" and "hydrodynamic coefficients" in err.value.reason
    with pytest.raises(InputError) as err:
        hull.HullVessel.from_npz(ROOT / "tacan_core" / "sea" / "data" / "s175.npz")
    assert err.value.field == "vessel" and "not a hull table" in err.value.reason


def test_compute_rao_script_writes_a_vessel_with_its_provenance(tmp_path):
    """scripts/compute_rao at a tiny resolution: the .npz reads back as a HullVessel whose
    provenance names the hull, panels, solver, frequencies, headings and date."""
    _capytaine()
    out = tmp_path / "tiny.npz"
    r = subprocess.run([sys.executable, str(ROOT / "scripts" / "compute_rao"), "dtmb5415", "--out", str(out),
                        "--stations", "6", "--points", "3", "--frequencies", "3", "--headings", "2"],
                       capture_output=True, text=True, cwd=ROOT, timeout=600)
    assert r.returncode == 0, r.stderr
    v = hull.HullVessel.from_npz(out)
    p = v.provenance
    # two halves of 6 station intervals (the stem included) x 2 panels, and 2 transom triangles
    assert "DTMB 5415" in p["hull"] and p["panels"] == 2 * (6 * 2 + 2)
    assert p["frequencies"] == "3 from 0.1 to 2 rad/s" and p["headings_deg"] == "0 180"
    assert p["solver"] == "Capytaine" and p["date"].endswith("Z")
    assert v.particulars["draught_m"] == 6.15 and v.particulars["og_m"] == pytest.approx(6.15 - 7.555)
