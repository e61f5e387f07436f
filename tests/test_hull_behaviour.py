"""Behaviours of the computed hull vessel (tacan_core.sea.hull) that the other hull tests
leave open, function by function: the sections reader and mesh, the lid and the mirror,
Capytaine's dataset and its reader's branches and refusals, the vessel's validation, its
interpolation, roll about G, speeds, RAOs, sea-state linearisation, files and the MSS
reader. Each test states the behaviour and checks it against an independent reference:
a hand-computed case, a closed form, numpy's own interpolation, the dataset read
directly by label, or Capytaine's hydrostatics scaled by hand.

Capytaine runs twice (20 panels, 2 frequencies; module fixtures); the reader's branches
run on small datasets built here with xarray, their values random so that a transposed
matrix or a dropped sign shows.
"""

from __future__ import annotations

import csv
import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest

from tacan_core import waves
from tacan_core.errors import InputError
from tacan_core.sea import hull, roll_damping
from tacan_core.sea.roll_damping import DEFAULT_ROLL_AMPLITUDE, WATER_DENSITY
from tacan_core.sea.spectra import GRAVITY

ROOT = Path(__file__).resolve().parents[1]
SECTIONS = ROOT / "tacan_core" / "sea" / "data" / "dtmb5415_sections.csv"
FRIGATE = waves.vessel("frigate")
KNOT = 1852.0 / 3600.0
DOFS = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
#: The project's axes from Capytaine's: y and z flip (sway, heave, pitch, yaw change sign).
SIGN = {"Surge": 1.0, "Sway": -1.0, "Heave": -1.0, "Roll": 1.0, "Pitch": -1.0, "Yaw": -1.0}
CG = (70.0, 0.0, 1.4)        # Capytaine's axes: z up from the waterline
GYRADII = (7.6, 35.5, 35.5)


def _xarray():
    return pytest.importorskip("xarray", reason="the 'hull' extra (xarray) is not installed")


# ---------------------------------------------------------------------- read_sections
def test_sections_read_in_any_row_order_and_a_station_short_of_a_point_is_refused(tmp_path):
    """The rows of a sections file may come in any order (they are sorted by station, then
    point); a station missing one of its points is refused naming the file and the count
    every station needs (the highest point index + 1, read here with the csv module)."""
    with SECTIONS.open() as fh:
        rows = list(csv.reader(fh))
    header, body = rows[0], rows[1:]
    points = max(int(float(r[1])) for r in body) + 1
    x, yz = hull.read_sections(SECTIONS)
    assert yz.shape == (len({float(r[0]) for r in body}), points, 2)
    shuffled = tmp_path / "shuffled.csv"
    order = np.random.default_rng(1).permutation(len(body))
    shuffled.write_text("\n".join(",".join(r) for r in [header] + [body[i] for i in order]) + "\n")
    x2, yz2 = hull.read_sections(shuffled)
    np.testing.assert_array_equal(x2, x)
    np.testing.assert_array_equal(yz2, yz)
    # a station's third point (y, z) is the row with that station and point index 2
    first = [r for r in body if float(r[0]) == x[0] and int(float(r[1])) == 2][0]
    assert tuple(yz[0, 2]) == (float(first[2]), float(first[3]))
    short = tmp_path / "short.csv"
    short.write_text("\n".join(",".join(r) for r in [header] + body[:-1]) + "\n")
    with pytest.raises(InputError) as err:
        hull.read_sections(short)
    assert (err.value.field, err.value.reason) == ("sections", f"{short}: every station needs {points} points")


# ---------------------------------------------------------------------- sections_mesh
def _box(aft_half_breadth_m: float):
    """Three stations (x 0, 20, 40 m) of a 10 m wide, 4 m deep box section, three points each
    (keel centre, bilge, deck edge), the aft one of the given half-breadth."""
    x = np.array([0.0, 20.0, 40.0])
    yz = np.array([[[0.0, 0.0], [b, 0.0], [b, 4.0]] for b in (aft_half_breadth_m, 5.0, 5.0)])
    return x, yz


def _normals(verts, faces):
    """Area vectors of quadrilaterals (triangles repeat their last vertex): half the cross
    product of the diagonals."""
    p = verts[faces]
    return 0.5 * np.cross(p[:, 2] - p[:, 0], p[:, 3] - p[:, 1])


def _station(verts, x_m):
    """The (y, z) of the vertices at station x, sorted."""
    sel = verts[np.isclose(verts[:, 0], x_m, atol=1e-9)][:, 1:]
    return sel[np.lexsort((sel[:, 1], sel[:, 0]))]


@pytest.mark.parametrize("stations,points", [(2, 3), (3, 2), (None, 2)])
def test_a_mesh_of_fewer_than_three_stations_or_points_is_refused(stations, points):
    x, yz = _box(5.0)
    with pytest.raises(InputError) as err:
        hull.sections_mesh(x, yz, 4.0, stations=stations, points=points)
    assert (err.value.field, err.value.reason) == ("mesh", "needs at least 3 stations and 3 points per section")
    with pytest.raises(InputError):   # the default resolution is the given sections'
        hull.sections_mesh(x[:2], yz[:2], 4.0)


def test_the_default_resolution_is_the_given_sections():
    x, yz = hull.read_sections(SECTIONS)
    v, f = hull.sections_mesh(x, yz, 6.15)
    v2, f2 = hull.sections_mesh(x, yz, 6.15, stations=x.size, points=yz.shape[1])
    np.testing.assert_array_equal(v, v2)
    np.testing.assert_array_equal(f, f2)
    # one station of zero breadth added at the stem: x.size + 1 stations of P points,
    # and a transom centre (the frigate's stern is immersed)
    assert v.shape == ((x.size + 1) * yz.shape[1] + 1, 3)


def test_stations_are_cosine_spaced_with_a_stem_half_a_station_forward():
    """Five stations over 0 to 40 m at 20 (1 − cos(kπ/4)) m, and the stem at 40 + 20/2 m."""
    x, yz = _box(5.0)
    verts, _ = hull.sections_mesh(x, yz, 4.0, stations=5, points=3)
    want = np.r_[20.0 * (1 - np.cos(np.arange(5) * math.pi / 4)), 50.0]
    np.testing.assert_allclose(np.unique(np.round(verts[:, 0], 9)), want, rtol=0, atol=1e-9)


def test_sections_are_interpolated_along_the_hull_and_around_the_girth():
    """A box whose aft station has no breadth, resampled to 5 stations x 5 points: the
    breadth grows linearly from the aft station (5 m x 5.858/20 at x = 5.858 m), and the
    points are equally spaced in the given points' index (the keel (0, −4), half the
    bottom, the bilge, half the side, the deck edge at the waterline z = 0)."""
    x, yz = _box(0.0)
    verts, _ = hull.sections_mesh(x, yz, 4.0, stations=5, points=5)
    xs = 20.0 * (1 - math.cos(math.pi / 4))
    for at, b in ((xs, 5.0 * xs / 20.0), (20.0, 5.0), (40.0 - xs, 5.0)):
        want = np.array([[0.0, -4.0], [b / 2, -4.0], [b, -4.0], [b, -2.0], [b, 0.0]])
        np.testing.assert_allclose(_station(verts, at), want, rtol=0, atol=1e-12)
    # the stem: the last station's heights at zero breadth
    np.testing.assert_allclose(_station(verts, 50.0), [[0.0, -4.0]] * 3 + [[0.0, -2.0], [0.0, 0.0]], atol=1e-12)


def test_the_last_point_of_each_section_is_put_on_the_waterline():
    """Sections 4 m deep under a waterline 4.5 m above the baseline: the top points move to
    the waterline (z = 0), the others keep their height (z = height − draught)."""
    x, yz = _box(5.0)
    verts, _ = hull.sections_mesh(x, yz, 4.5, stations=3, points=3)
    np.testing.assert_allclose(_station(verts, 20.0), [[0.0, -4.5], [5.0, -4.5], [5.0, 0.0]], atol=1e-12)


def test_every_panel_of_a_box_hull_faces_out():
    """The half box (square stern, wedge to the stem) is convex: every panel's area vector
    points away from a point inside it on the centre plane, the side wall's to +y (port);
    the projected areas close the half hull: 225 m² of bottom facing down (40 x 5 + 10 x 5
    / 2), the 5 x 4 m² transom facing aft and the stem wedge's 5 x 4 m² facing forward."""
    x, yz = _box(5.0)
    verts, faces = hull.sections_mesh(x, yz, 4.0, stations=5, points=5)
    n = _normals(verts, faces)
    centres = np.array([verts[np.unique(f)].mean(axis=0) for f in faces])
    inside = np.array([25.0, 0.0, -2.0])
    assert np.all(np.einsum("ij,ij->i", n, centres - inside) > 0)
    side = np.all(np.isclose(verts[faces][:, :, 1], 5.0), axis=1)
    assert side.any() and np.all(n[side, 1] > 0)
    # projected areas: the bottom and the transom close the volume's outline
    assert -n[n[:, 2] < 0, 2].sum() == pytest.approx(40.0 * 5.0 + 10.0 * 5.0 / 2, rel=1e-12)
    assert -n[n[:, 0] < 0, 0].sum() == pytest.approx(5.0 * 4.0, rel=1e-12)
    assert n[n[:, 0] > 0, 0].sum() == pytest.approx(5.0 * 4.0, rel=1e-12)   # the stem wedge's front


# ---------------------------------------------------------------------- the lid and the mirror
def test_the_lid_covers_the_waterplane_just_below_it():
    """The half lid of the square-stern box: 1 cm below the waterline (the default depth),
    3 panels across each of the 5 station gaps (triangles at the stem, which has no
    breadth), inside the waterline, all facing up, of the half waterplane's area
    40 x 5 + 10 x 5 / 2 = 225 m²; another depth and count are taken."""
    x, yz = _box(5.0)
    verts, _ = hull.sections_mesh(x, yz, 4.0, stations=5, points=5)
    lv, lf = hull._lid_half(verts)
    assert lf.shape == (5 * 3, 4)
    np.testing.assert_array_equal(lv[:, 2], -1e-2)
    assert lv[:, 1].min() == 0.0 and lv[:, 1].max() == 5.0
    n = _normals(lv, lf)
    assert np.all(n[:, 2] > 0)
    assert n[:, 2].sum() == pytest.approx(225.0, rel=1e-12)
    assert np.sum(lf[:, 2] == lf[:, 3]) == 3      # the stem's three triangles
    lv2, lf2 = hull._lid_half(verts, depth=0.5, across=2)
    np.testing.assert_array_equal(lv2[:, 2], -0.5)
    assert lf2.shape == (5 * 2, 4) and _normals(lv2, lf2)[:, 2].sum() == pytest.approx(225.0, rel=1e-12)


def test_a_lid_whose_aft_station_has_no_breadth_starts_with_triangles():
    """A pointed stern: the first gap's panels are triangles to the aft point, and the lid
    is the waterplane, 20 x 5 / 2 + 20 x 5 + 10 x 5 / 2 = 175 m² with 3 stations."""
    x, yz = _box(0.0)
    verts, _ = hull.sections_mesh(x, yz, 4.0, stations=3, points=3)
    lv, lf = hull._lid_half(verts)
    n = _normals(lv, lf)
    assert lf.shape == (3 * 3, 4) and np.sum(lf[:, 2] == lf[:, 3]) == 6
    assert np.all(n[:, 2] > 0) and n[:, 2].sum() == pytest.approx(175.0, rel=1e-12)


def test_the_mirror_image_of_a_half_hull_faces_out_from_the_same_first_vertex():
    """The mirrored half (y → −y): its vertices follow the originals, each face starts from
    the mirror of the same vertex, triangles stay triangles, and each area vector is the
    original's reflected (n_y negated: still out of the hull)."""
    x, yz = _box(5.0)
    verts, faces = hull.sections_mesh(x, yz, 4.0, stations=4, points=3)
    v, f = hull._mirrored(verts, faces)
    nv = verts.shape[0]
    np.testing.assert_array_equal(v[:nv], verts)
    np.testing.assert_array_equal(v[nv:], verts * [1.0, -1.0, 1.0])
    np.testing.assert_array_equal(f[:len(faces)], faces)
    back = f[len(faces):]
    np.testing.assert_array_equal(back[:, 0], faces[:, 0] + nv)
    tri = faces[:, 2] == faces[:, 3]
    assert tri.any() and np.array_equal(back[:, 2] == back[:, 3], tri)
    for a, b in zip(_normals(verts, faces), _normals(v, back)):
        np.testing.assert_allclose(b, a * [1.0, -1.0, 1.0], rtol=1e-12, atol=1e-12)
    assert [set(r) for r in back - nv] == [set(r) for r in faces]


# ---------------------------------------------------------------------- compute_capytaine
def _tiny_mesh():
    x, yz = hull.read_sections(SECTIONS)
    return hull.sections_mesh(x, yz, 6.15, stations=4, points=3)


@pytest.fixture(scope="module")
def sea_water():
    """The 20-panel DTMB 5415 at 0.4 and 0.8 rad/s, Capytaine's directions 0, π/2, π (one
    side), the defaults (sea water, g = 9.81, the displaced mass, a lid)."""
    cpt = pytest.importorskip("capytaine", reason="the 'hull' extra (capytaine) is not installed")
    cpt.set_logging("ERROR")
    verts, faces = _tiny_mesh()
    return hull.compute_capytaine(verts, faces, omega=[0.4, 0.8], wave_directions=[0.0, math.pi / 2, math.pi],
                                  center_of_mass=CG, gyradii=GYRADII)


@pytest.fixture(scope="module")
def fresh_water():
    """The same hull in fresh water under another gravity, a mass given, no lid, another
    name, head seas."""
    cpt = pytest.importorskip("capytaine", reason="the 'hull' extra (capytaine) is not installed")
    cpt.set_logging("ERROR")
    verts, faces = _tiny_mesh()
    return hull.compute_capytaine(verts, faces, omega=[0.4, 0.8], wave_directions=[math.pi],
                                  mass=5.0e6, center_of_mass=CG, gyradii=GYRADII, rho=1000.0, g=9.7,
                                  lid=False, name="other")


def _matrix(da):
    return np.array([[float(da.sel(influenced_dof=i, radiating_dof=j)) for j in DOFS] for i in DOFS])


def _whole_hull(verts, faces):
    """Capytaine's mesh of the whole hull, the mirror image written out here: y negated,
    each quadrilateral's vertices reversed from its first, a triangle's two distinct
    others swapped."""
    import capytaine as cpt

    mirrored = np.array([[a, d, c, b] if c != d else [a, c, b, b] for a, b, c, d in faces]) + len(verts)
    return cpt.Mesh(np.vstack([verts, verts * [1.0, -1.0, 1.0]]), np.vstack([faces, mirrored]), auto_clean=False)


def test_a_computed_dataset_records_its_solver_panels_centre_volume_and_body(sea_water, fresh_water):
    """The attributes: Capytaine's version, the panels of both halves, the rotation centre
    on the waterline above G, the displaced volume (Capytaine's own of the whole hull
    built here); the coordinates: the frequencies, directions, centre of mass, the body's
    name, ρ, g and an infinite depth, the defaults (sea water, 9.81, "hull") or the given."""
    import capytaine as cpt

    verts, faces = _tiny_mesh()
    ds = sea_water
    assert ds.attrs["capytaine_version"] == cpt.__version__
    assert ds.attrs["panels"] == 2 * len(faces) == 20
    assert ds.attrs["rotation_center"] == [70.0, 0.0, 0.0]
    np.testing.assert_array_equal(np.asarray(ds.coords["rotation_center"].values, float).reshape(-1), [70.0, 0.0, 0.0])
    np.testing.assert_array_equal(np.asarray(ds.coords["center_of_mass"].values, float).reshape(-1), CG)
    assert ds.attrs["displaced_volume_m3"] == pytest.approx(_whole_hull(verts, faces).disp_volume, rel=1e-12)
    assert fresh_water.attrs["displaced_volume_m3"] == ds.attrs["displaced_volume_m3"]
    np.testing.assert_array_equal(ds.omega.values, [0.4, 0.8])
    np.testing.assert_array_equal(ds.wave_direction.values, [0.0, math.pi / 2, math.pi])
    for d, rho, g, name in ((ds, WATER_DENSITY, GRAVITY, "hull"), (fresh_water, 1000.0, 9.7, "other")):
        assert float(np.atleast_1d(d.coords["rho"].values)[0]) == rho
        assert float(np.atleast_1d(d.coords["g"].values)[0]) == g
        assert str(np.atleast_1d(d.coords["body"].values)[0]) == name
        assert np.all(np.isinf(np.atleast_1d(d.coords["water_depth"].values)))


def test_the_inertia_is_a_rigid_body_of_the_displaced_or_given_mass_about_the_centre(sea_water, fresh_water):
    """M about the rotation centre R, G 1.4 m above it (Capytaine's z up): m on the
    translations, m (k² + z_G²) in roll and pitch, m k_z² in yaw, ±m z_G coupling surge
    with pitch and sway with roll; m = ρ∇ by default (∇ the dataset's volume), else the
    mass given."""
    for ds, m in ((sea_water, WATER_DENSITY * sea_water.attrs["displaced_volume_m3"]), (fresh_water, 5.0e6)):
        got = _matrix(ds.inertia_matrix)
        z, (kx, ky, kz) = CG[2], GYRADII
        want = np.zeros((6, 6))
        want[[0, 1, 2], [0, 1, 2]] = m
        want[3, 3], want[4, 4], want[5, 5] = m * (kx ** 2 + z ** 2), m * (ky ** 2 + z ** 2), m * kz ** 2
        want[0, 4] = want[4, 0] = m * z
        want[1, 3] = want[3, 1] = -m * z
        np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-6 * m)


def test_the_hydrostatics_scale_with_rho_g_and_the_mass(sea_water, fresh_water):
    """C33 = ρ g A_wp (A_wp Capytaine's of the whole hull built here) and C44 = ρ g (I_wp +
    ∇ z_B) − m g z_G about the rotation centre: the fresh-water run's (ρ 1000, g 9.7, 5000 t)
    C33 and C44 follow from the sea-water run's (the displaced mass) by scaling ρ g and
    replacing the mass; neither holds the lid's panels (the fresh-water run has none)."""
    verts, faces = _tiny_mesh()
    c1, c2 = _matrix(sea_water.hydrostatic_stiffness), _matrix(fresh_water.hydrostatic_stiffness)
    assert c1[2, 2] == pytest.approx(WATER_DENSITY * GRAVITY * _whole_hull(verts, faces).waterplane_area, rel=1e-12)
    scale = 1000.0 * 9.7 / (WATER_DENSITY * GRAVITY)
    assert c2[2, 2] == pytest.approx(scale * c1[2, 2], rel=1e-12)
    m1 = WATER_DENSITY * sea_water.attrs["displaced_volume_m3"]
    assert c2[3, 3] == pytest.approx(scale * (c1[3, 3] + m1 * GRAVITY * CG[2]) - 5.0e6 * 9.7 * CG[2], rel=1e-9)
    assert c2[4, 4] == pytest.approx(scale * (c1[4, 4] + m1 * GRAVITY * CG[2]) - 5.0e6 * 9.7 * CG[2], rel=1e-9)


# ---------------------------------------------------------------------- from_capytaine_axes
def _dataset(omega=(0.3, 0.6, 1.0), directions=(-math.pi / 2, 0.0, 0.75 * math.pi), *, seed=0,
             g=9.7, centre=(3.0, -0.4, 0.5)):
    """A dataset laid out as Capytaine's (dimensions omega, wave_direction, influenced_dof,
    radiating_dof; scalar coordinates g, rho, water_depth; the rotation centre a coordinate
    over space_coordinate) holding random tables (roll restoring positive, surge mass
    positive: a vessel can be built)."""
    xr = _xarray()
    rng = np.random.default_rng(seed)
    w, h = len(omega), len(directions)
    c = rng.normal(size=(6, 6))
    c[3, 3] = 50.0
    m = rng.normal(size=(6, 6))
    m[0, 0] = 10.0
    coords = {"omega": list(omega), "wave_direction": list(directions), "influenced_dof": list(DOFS),
              "radiating_dof": list(DOFS), "rho": 1000.0, "water_depth": np.inf}
    if g is not None:
        coords["g"] = g
    if centre is not None:
        coords["rotation_center"] = ("space_coordinate", list(centre))
    mat = ("influenced_dof", "radiating_dof")
    return xr.Dataset(
        {"added_mass": (("omega",) + mat, rng.normal(size=(w, 6, 6))),
         "radiation_damping": (("omega",) + mat, rng.normal(size=(w, 6, 6))),
         "inertia_matrix": (mat, m), "hydrostatic_stiffness": (mat, c),
         "excitation_force": (("omega", "wave_direction", "influenced_dof"),
                              rng.normal(size=(w, h, 6)) + 1j * rng.normal(size=(w, h, 6)))},
        coords=coords)


def _by_label(ds, g=9.7, centre=(3.0, -0.4, 0.5)):
    """The conversion written out by label: each matrix entry (i, j) is the dataset's
    (influenced i, radiating j) times s_i s_j; the force at the project's heading (−β) mod
    2π is s_i conj(F e^{−i ω²/g (r_x cos β + r_y sin β)}); frequencies increasing."""
    omega = np.sort(np.asarray(ds.omega.values, float))
    s = np.array([SIGN[d] for d in DOFS])
    out = {"omega": omega, "mass": _matrix(ds.inertia_matrix) * np.outer(s, s),
           "stiffness": _matrix(ds.hydrostatic_stiffness) * np.outer(s, s),
           "added_mass": np.array([_matrix(ds.added_mass.sel(omega=w)) for w in omega]) * np.outer(s, s),
           "damping": np.array([_matrix(ds.radiation_damping.sel(omega=w)) for w in omega]) * np.outer(s, s)}
    forces = {}
    for beta in np.asarray(ds.wave_direction.values, float):
        f = np.empty((6, omega.size), complex)
        for n, w in enumerate(omega):
            phase = np.exp(-1j * w ** 2 / g * (centre[0] * math.cos(beta) + centre[1] * math.sin(beta)))
            f[:, n] = [SIGN[d] * np.conj(complex(ds.excitation_force.sel(omega=w, wave_direction=beta,
                                                                           influenced_dof=d)) * phase)
                       for d in DOFS]
        forces[(-beta) % (2 * math.pi)] = f
    out["headings"] = np.array(sorted(forces))
    out["excitation"] = np.stack([forces[h] for h in out["headings"]], axis=-1)
    return out


def _same(a: dict, b: dict, rtol=1e-12) -> None:
    assert set(a) == set(b)
    for k in a:
        np.testing.assert_allclose(np.asarray(a[k]), np.asarray(b[k]), rtol=rtol, atol=1e-13, err_msg=k)


def test_the_reader_converts_each_entry_by_its_labels():
    """Headings on both sides (Capytaine's −π/2, 0, 3π/4: the project's 90°, 0, 225°, not
    mirrored), a rotation centre off the centre plane, the dataset's own g (9.7)."""
    ds = _dataset()
    got = hull.from_capytaine_axes(ds)
    _same(got, _by_label(ds))
    np.testing.assert_allclose(np.degrees(got["headings"]), [0.0, 90.0, 225.0])


def test_without_a_g_coordinate_the_phase_reference_moves_with_standard_gravity():
    ds = _dataset(g=None)
    assert "g" not in ds.coords
    _same(hull.from_capytaine_axes(ds), _by_label(ds, g=GRAVITY))


@pytest.mark.parametrize("where", ["attribute", "neither"])
def test_a_rotation_centre_as_an_attribute_or_none_at_all(where):
    """An attribute rotation_center is the centre; without one the origin is."""
    ds = _dataset(centre=None)
    if where == "attribute":
        ds = ds.assign_attrs(rotation_center=[3.0, -0.4, 0.5])
        _same(hull.from_capytaine_axes(ds), _by_label(ds))
    else:
        _same(hull.from_capytaine_axes(ds), _by_label(ds, centre=(0.0, 0.0, 0.0)))


@pytest.mark.parametrize("centre", [[1.0, 2.0], [1.0, math.nan, 0.0]])
def test_a_rotation_centre_that_is_not_one_finite_point_is_refused(centre):
    ds = _dataset(centre=None).assign_attrs(rotation_center=centre)
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(ds)
    assert (err.value.field, err.value.reason) == ("vessel", "the dataset's rotation_center must be one point (x, y, z)")


def test_dimensions_in_any_order_unsorted_frequencies_and_shuffled_dofs_read_the_same():
    """Every variable with its dimensions reversed, the frequencies given decreasing and
    the degrees of freedom listed in another order, with a seventh (a flexible mode,
    left out): the same arrays."""
    xr = _xarray()
    ds = _dataset()
    want = hull.from_capytaine_axes(ds)
    other = ds.copy()
    for v in list(other.data_vars):
        other[v] = other[v].transpose(*reversed(other[v].dims))
    _same(hull.from_capytaine_axes(other), want)
    _same(hull.from_capytaine_axes(ds.isel(omega=[2, 0, 1])), want)
    shuffled = ds.isel(influenced_dof=[3, 5, 0, 4, 1, 2], radiating_dof=[2, 4, 1, 0, 5, 3])
    _same(hull.from_capytaine_axes(shuffled), want)
    flex = ds.reindex(influenced_dof=list(DOFS) + ["Flex"], radiating_dof=list(DOFS) + ["Flex"], fill_value=7.0)
    assert isinstance(flex, xr.Dataset) and flex.sizes["radiating_dof"] == 7
    _same(hull.from_capytaine_axes(flex), want)


def test_extra_dimensions_of_length_one_are_dropped_and_longer_ones_refused():
    ds = _dataset()
    want = hull.from_capytaine_axes(ds)
    one = ds.copy()
    for v in list(one.data_vars):
        one[v] = one[v].expand_dims(body=["hull"])
    _same(hull.from_capytaine_axes(one), want)
    two = ds.copy()
    two["added_mass"] = two["added_mass"].expand_dims(body=["hull", "other"])
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(two)
    assert (err.value.field, err.value.reason) == ("vessel", "the dataset varies along 'body': give one body")


def _split(da):
    """A complex variable as a NetCDF file keeps it: a ``complex`` dimension (re, im)."""
    xr = _xarray()
    return xr.concat([da.real, da.imag], dim=xr.DataArray(["re", "im"], dims="complex", name="complex"))


def test_complex_values_split_over_a_complex_dimension_are_merged():
    """The excitation (or its diffraction and Froude-Krylov parts) split into re and im, the
    complex dimension placed first or last: the same arrays."""
    ds = _dataset()
    want = hull.from_capytaine_axes(ds)
    split = ds.copy()
    split["excitation_force"] = _split(ds["excitation_force"])
    _same(hull.from_capytaine_axes(split), want)
    split["excitation_force"] = split["excitation_force"].transpose(..., "complex")
    _same(hull.from_capytaine_axes(split), want)
    parts = ds.drop_vars("excitation_force")
    parts["diffraction_force"] = _split(0.25 * ds["excitation_force"])
    parts["Froude_Krylov_force"] = _split(0.75 * ds["excitation_force"])
    _same(hull.from_capytaine_axes(parts), want)


def test_headings_on_one_side_are_mirrored_and_the_solved_ones_kept():
    """Capytaine's 0, π/2, π (to port): the project's 0, 270°, 180° and their mirrors 90°
    (F(270°) with sway, roll and yaw negated); 0 and 180° mirror onto themselves, and the
    solved force is kept there (random tables: the mirror would differ)."""
    ds = _dataset(directions=(0.0, math.pi / 2, math.pi))
    got = hull.from_capytaine_axes(ds)
    ref = _by_label(ds)
    np.testing.assert_allclose(np.degrees(got["headings"]), [0.0, 90.0, 180.0, 270.0])
    mirror = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])[:, None]
    for k, deg in enumerate((0.0, 180.0, 270.0)):
        np.testing.assert_allclose(got["excitation"][:, :, [0, 2, 3][k]], ref["excitation"][:, :, k], rtol=1e-12)
    np.testing.assert_allclose(got["excitation"][:, :, 1], ref["excitation"][:, :, 2] * mirror, rtol=1e-12)


def test_headings_on_the_other_side_only_are_mirrored_too():
    """Capytaine's π and 3π/2 (all in [π, 2π]): the project's 180° and 90°, mirrored to 270°."""
    ds = _dataset(directions=(math.pi, 1.5 * math.pi))
    got = hull.from_capytaine_axes(ds)
    ref = _by_label(ds)
    np.testing.assert_allclose(np.degrees(got["headings"]), [90.0, 180.0, 270.0])
    mirror = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])[:, None]
    np.testing.assert_allclose(got["excitation"][:, :, :2], ref["excitation"], rtol=1e-12)
    np.testing.assert_allclose(got["excitation"][:, :, 2], ref["excitation"][:, :, 0] * mirror, rtol=1e-12)


def test_directions_given_past_a_full_turn_are_their_angle_within_it():
    """Capytaine's 2π + π/4 is its π/4: with π/2 all on one side (port), so mirrored, the
    same tables as the directions π/4 and π/2 (the project's 45°, 90°, 270°, 315°)."""
    beyond = hull.from_capytaine_axes(_dataset(directions=(2 * math.pi + math.pi / 4, math.pi / 2)))
    within = hull.from_capytaine_axes(_dataset(directions=(math.pi / 4, math.pi / 2)))
    np.testing.assert_allclose(np.degrees(within["headings"]), [45.0, 90.0, 270.0, 315.0])
    _same(beyond, within, rtol=1e-9)


def test_a_direction_a_hair_above_zero_is_the_heading_zero():
    """Capytaine's 1e-13 rad is the project's 2π − 1e-13: taken as 0 (a heading table must
    lie in [0, 2π)), so the vessel builds with the headings 0 and 180°."""
    ds = _dataset(directions=(1e-13, math.pi))
    v = hull.vessel_from_capytaine(ds)
    assert v.headings[0] == 0.0
    np.testing.assert_allclose(v.headings, [0.0, math.pi], rtol=0, atol=1e-11)   # rounded to 1e-12


def test_a_dataset_missing_parts_names_each_of_them():
    ds = _dataset()
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(ds.drop_vars(["added_mass", "inertia_matrix", "excitation_force"]))
    assert (err.value.field, err.value.reason) == (
        "vessel", "not a Capytaine dataset with an equation of motion (missing added_mass, inertia_matrix, "
                  "excitation_force; a dataset needs its inertia_matrix and hydrostatic_stiffness, see docs/seas.md)")
    only_diffraction = ds.drop_vars("excitation_force").assign(diffraction_force=ds["excitation_force"])
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(only_diffraction)
    assert "(missing excitation_force;" in err.value.reason
    only_fk = ds.drop_vars("excitation_force").assign(Froude_Krylov_force=ds["excitation_force"])
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(only_fk)
    assert "(missing excitation_force;" in err.value.reason
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(ds.drop_vars("radiation_damping"))
    assert "(missing radiation_damping;" in err.value.reason


@pytest.mark.parametrize("coord", ["omega", "wave_direction", "radiating_dof", "influenced_dof"])
def test_a_dataset_without_a_coordinate_is_refused_naming_it(coord):
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(_dataset().drop_vars(coord))
    assert (err.value.field, err.value.reason) == ("vessel", f"the dataset has no coordinate {coord!r}")


def test_a_dataset_lacking_degrees_of_freedom_names_them_in_order():
    ds = _dataset().sel(radiating_dof=["Heave", "Pitch"])
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(ds)
    assert (err.value.field, err.value.reason) == (
        "vessel", "a vessel needs the six rigid-body degrees of freedom; the dataset lacks Surge, Sway, Roll, Yaw")


def test_only_deep_water_is_read():
    ds = _dataset()
    for depth in (100.0, [np.inf, 50.0]):
        with pytest.raises(InputError) as err:
            hull.from_capytaine_axes(ds.assign_coords(water_depth=depth))
        assert (err.value.field, err.value.reason) == ("vessel", "only deep water (water_depth = inf) is supported")
    want = hull.from_capytaine_axes(ds)
    _same(hull.from_capytaine_axes(ds.drop_vars("water_depth")), want)
    _same(hull.from_capytaine_axes(ds.assign_coords(water_depth=[np.inf])), want)


@pytest.mark.parametrize("variable,key", [("added_mass", "added_mass"), ("radiation_damping", "damping"),
                                          ("inertia_matrix", "mass"), ("hydrostatic_stiffness", "stiffness"),
                                          ("excitation_force", "excitation")])
def test_a_non_finite_value_is_refused_naming_the_table(variable, key):
    ds = _dataset()
    bad = ds[variable].copy()
    bad.values[(0,) * bad.ndim] = np.nan
    with pytest.raises(InputError) as err:
        hull.from_capytaine_axes(ds.assign({variable: bad}))
    assert (err.value.field, err.value.reason) == ("vessel", f"the dataset's {key} holds non-finite values")


# ---------------------------------------------------------------------- vessel_from_capytaine
def test_a_dataset_vessel_records_where_it_comes_from():
    """Without attributes: the solver's version and date "unknown", no panels, hull or
    density when the dataset has none; frequencies and headings as the tables hold them;
    the default description names the source; particulars and options are the vessel's."""
    ds = _dataset().drop_vars("rho")
    v = hull.vessel_from_capytaine(ds, particulars={"length_m": 100.0}, extra_roll_damping=0.25,
                                   roll_amplitude=0.1)
    assert v.provenance == {"source": "a Capytaine dataset", "solver": "Capytaine", "solver_version": "unknown",
                            "frequencies": "3 from 0.3 to 1 rad/s", "headings_deg": "0 90 225",
                            "date": "unknown"}
    assert v.description == "Capytaine results (a Capytaine dataset)"
    assert v.particulars == {"length_m": 100.0}
    assert (v.extra_roll_damping, v.roll_amplitude, v.bilge_keel_span_m) == (0.25, 0.1, 0.0)
    assert v.max_speed == pytest.approx(0.45 * math.sqrt(GRAVITY * 100.0), rel=1e-15)
    _same({k: getattr(v, k) for k in ("omega", "headings", "mass", "stiffness", "added_mass", "damping",
                                      "excitation")}, hull.from_capytaine_axes(ds))
    described = hull.vessel_from_capytaine(ds.assign_attrs(capytaine_version="9.9", panels=62, hull="box",
                                                           creation_of_dataset="2024-05-01T10:00"),
                                           "mine", description="a box")
    assert described.name == "mine" and described.description == "a box" and described.particulars == {}
    assert described.provenance["solver_version"] == "9.9" and described.provenance["date"] == "2024-05-01T10:00"
    assert described.provenance["panels"] == 62 and described.provenance["hull"] == "box"
    rho = hull.vessel_from_capytaine(_dataset()).provenance["rho"]
    assert rho == 1000.0 and isinstance(rho, float)


def test_a_frequency_label_keeps_four_significant_digits():
    ds = _dataset(omega=(0.123456, 2.0 / 3.0, 1.5))
    assert hull.vessel_from_capytaine(ds).provenance["frequencies"] == "3 from 0.1235 to 1.5 rad/s"


@pytest.mark.parametrize("thing,kind", [(42, "int"), ({"added_mass": 1}, "dict")])
def test_something_neither_a_dataset_nor_a_path_is_refused_naming_its_type(thing, kind):
    with pytest.raises(InputError) as err:
        hull.vessel_from_capytaine(thing)
    assert (err.value.field, err.value.reason) == ("vessel", f"expected an xarray Dataset or a NetCDF path, got {kind}")


def test_a_path_that_is_not_a_file_is_refused_naming_it(tmp_path):
    _xarray()
    for p in (tmp_path / "absent.nc", str(tmp_path)):
        with pytest.raises(InputError) as err:
            hull.vessel_from_capytaine(p)
        assert (err.value.field, err.value.reason) == ("vessel", f"{p}: no such file")


def test_a_netcdf_file_names_itself_as_the_source(sea_water, tmp_path):
    """Read from a file given as a string: the source and the default description name
    the file, the name is its stem; the tables are the dataset's."""
    pytest.importorskip("h5netcdf", reason="the 'hull' extra (xarray's NetCDF engine) is not installed")
    import capytaine as cpt

    path = tmp_path / "tiny_5415.nc"
    cpt.export_dataset(str(path), sea_water)
    v = hull.vessel_from_capytaine(str(path))
    assert v.name == "tiny_5415" and v.provenance["source"] == "tiny_5415.nc"
    assert v.description == "Capytaine results (tiny_5415.nc)"
    assert v.provenance["panels"] == 20 and v.provenance["rho"] == WATER_DENSITY
    want = hull.vessel_from_capytaine(sea_water)
    for k in ("omega", "headings", "mass", "stiffness", "added_mass", "damping", "excitation"):
        np.testing.assert_allclose(getattr(v, k), getattr(want, k), rtol=1e-12, atol=0, err_msg=k)
    assert want.provenance["headings_deg"] == "0 90 180 270"
    assert want.provenance["frequencies"] == "2 from 0.4 to 0.8 rad/s"


# ---------------------------------------------------------------------- a vessel built here
M_KG = 4.0e6
R_G = np.array([2.0, 0.3, 1.5])           # G − R [m], project axes (z down)
K_G = np.array([6.0, 30.0, 31.0])
W_TABLE = np.array([0.3, 0.6, 1.0, 1.5])
H_TABLE = np.array([0.0, 0.5 * math.pi, math.pi, 1.5 * math.pi])


def _tables(seed=0):
    """Tables of a made-up ship: a rigid body of 4000 t with G off the reference point in
    all three axes, added mass and damping of the diagonal's scale with random couplings,
    hydrostatic restoring in heave, roll and pitch, random excitation."""
    rng = np.random.default_rng(seed)
    mass = hull.rigid_body_inertia(M_KG, R_G, K_G)
    scale = M_KG * np.array([1.0, 1.0, 1.0, K_G[0] ** 2, K_G[1] ** 2, K_G[2] ** 2])
    root = np.sqrt(np.outer(scale, scale))
    added, damping = [], []
    for w in W_TABLE:
        r = rng.normal(size=(6, 6)) * 0.02
        added.append(root * (np.diag([0.05, 0.6, 1.0, 0.2, 1.0, 0.3]) * (1 + 0.3 * w) + r + r.T))
        r = rng.normal(size=(6, 6)) * 0.01
        damping.append(root * w * (np.diag([0.02, 0.3, 0.5, 0.01, 0.4, 0.1]) + r + r.T))
    stiffness = np.zeros((6, 6))
    stiffness[2, 2] = WATER_DENSITY * GRAVITY * 2000.0
    stiffness[3, 3] = M_KG * GRAVITY * 1.5
    stiffness[4, 4] = M_KG * GRAVITY * 150.0
    stiffness[2, 4] = stiffness[4, 2] = 1.0e8
    stiffness[2, 3] = stiffness[3, 2] = 2.0e6
    exc = (rng.normal(size=(6, W_TABLE.size, H_TABLE.size))
           + 1j * rng.normal(size=(6, W_TABLE.size, H_TABLE.size))) * np.sqrt(scale)[:, None, None] * 10.0
    return dict(name="toy", description="a made-up ship", omega=W_TABLE, headings=H_TABLE, mass=mass,
                stiffness=stiffness, added_mass=np.array(added), damping=np.array(damping), excitation=exc)


PARTICULARS = dict(length_m=120.0, beam_m=15.0, draught_m=5.0, block_coefficient=0.55,
                   midship_coefficient=0.9, og_m=-1.5)


def _vessel(**over) -> hull.HullVessel:
    return hull.HullVessel(**{**_tables(), **over})


def _coefficients_by_hand(v, w):
    """A(|ω|) by numpy's interpolation (held outside the table), B(|ω|) through (0, 0)."""
    x = abs(w)
    a = np.array([[np.interp(x, v.omega, v.added_mass[:, i, j]) for j in range(6)] for i in range(6)])
    b = np.array([[np.interp(x, np.r_[0.0, v.omega], np.r_[0.0, v.damping[:, i, j]]) for j in range(6)]
                  for i in range(6)])
    return a, b


def _roll_vector():
    """The motion of the reference point R for a unit roll about G: x_R = r × (1, 0, 0)
    with r = G − R, i.e. (0, r_z, −r_y)."""
    return np.array([0.0, R_G[2], -R_G[1], 1.0, 0.0, 0.0])


@pytest.mark.parametrize("omega", [[0.5], [0.0, 1.0], [-1.0, 1.0], [1.0, 1.0], [2.0, 1.0], [0.5, math.nan]])
def test_frequencies_must_be_two_or_more_increasing_and_positive(omega):
    t = _tables()
    with pytest.raises(InputError) as err:
        hull.HullVessel(**{**t, "omega": omega})
    assert (err.value.field, err.value.reason) == ("vessel.omega", "must be >= 2 increasing frequencies > 0")


@pytest.mark.parametrize("headings", [[], [-0.1, 1.0], [0.0, 2 * math.pi], [1.0, 1.0], [math.nan]])
def test_headings_must_be_increasing_within_a_turn(headings):
    t = _tables()
    n = len(headings)
    exc = t["excitation"][:, :, :1].repeat(max(n, 1), axis=2)[:, :, :n]
    with pytest.raises(InputError) as err:
        hull.HullVessel(**{**t, "headings": headings, "excitation": exc})
    assert (err.value.field, err.value.reason) == ("vessel.headings", "must be increasing headings in [0, 2π)")


def test_one_heading_is_a_table_the_same_from_every_side_and_the_last_may_be_just_short_of_a_turn():
    """A single heading's excitation is taken from every side (at table frequencies the
    table's row, between them the linear mix); a last heading 1e-9 short of 2π is taken."""
    t = _tables()
    one = hull.HullVessel(**{**t, "headings": [1.0], "excitation": t["excitation"][:, :, :1]})
    e = t["excitation"][:, :, 0]
    w = np.array([0.3, 0.6, 0.8])
    want = np.stack([e[:, 0], e[:, 1], 0.5 * (e[:, 1] + e[:, 2])], axis=1)
    for beta in (0.0, 1.0, 3.0, -2.0, 7.0):
        np.testing.assert_allclose(one._excitation(w, np.full(3, beta)), want, rtol=1e-14)
    last = hull.HullVessel(**{**t, "headings": [0.0, 1.0, 2.0, 2 * math.pi - 1e-9]})
    assert last.headings[-1] == 2 * math.pi - 1e-9


@pytest.mark.parametrize("name,shape", [("mass", (6, 5)), ("stiffness", (5, 6)), ("added_mass", (3, 6, 6)),
                                        ("damping", (4, 6)), ("excitation", (6, 4, 3))])
def test_a_table_of_the_wrong_shape_is_refused_with_both_shapes(name, shape):
    t = _tables()
    want = {"mass": (6, 6), "stiffness": (6, 6), "added_mass": (4, 6, 6), "damping": (4, 6, 6),
            "excitation": (6, 4, 4)}[name]
    with pytest.raises(InputError) as err:
        hull.HullVessel(**{**t, name: np.zeros(shape)})
    assert (err.value.field, err.value.reason) == (f"vessel.{name}", f"expected shape {want}, got {shape}")


@pytest.mark.parametrize("name", ["mass", "stiffness", "added_mass", "damping", "excitation"])
def test_a_table_with_an_infinite_entry_is_refused(name):
    t = _tables()
    bad = np.array(t[name], complex if name == "excitation" else float)
    bad.flat[1] = np.inf
    with pytest.raises(InputError) as err:
        hull.HullVessel(**{**t, name: bad})
    assert (err.value.field, err.value.reason) == (f"vessel.{name}", "must be finite")


def test_tables_are_stored_as_read_only_arrays_of_their_kind():
    """Lists are taken (frequencies given as a row), stored as float arrays (the excitation
    complex, a real one too), none of them writable."""
    t = _tables()
    v = hull.HullVessel(**{**t, "omega": [list(W_TABLE)], "headings": list(H_TABLE),
                           "mass": t["mass"].tolist(), "excitation": t["excitation"].real})
    assert v.omega.shape == (4,) and v.omega.dtype == float and v.headings.dtype == float
    assert v.excitation.dtype == complex and v.mass.dtype == float
    np.testing.assert_array_equal(v.excitation, t["excitation"].real)
    for k in ("omega", "headings", "mass", "stiffness", "added_mass", "damping", "excitation"):
        arr = getattr(v, k)
        assert isinstance(arr, np.ndarray) and not arr.flags.writeable, k
        with pytest.raises(ValueError):
            arr[(0,) * arr.ndim] = 1.0


def test_a_vessel_keeps_copies_of_the_callers_arrays_and_leaves_them_writable():
    """The caller's float64 arrays (which a view or ``np.asarray`` would share) stay
    theirs: still writable after the vessel is built, and writing to them afterwards does
    not change the vessel."""
    t = {k: (np.array(v) if isinstance(v, np.ndarray) else v) for k, v in _tables().items()}
    v = hull.HullVessel(**t)
    for k in ("omega", "headings", "mass", "stiffness", "added_mass", "damping", "excitation"):
        mine = t[k]
        assert mine.flags.writeable, k
        before = getattr(v, k).copy()
        mine.flat[0] = mine.flat[0] * 2 + 1
        np.testing.assert_array_equal(getattr(v, k), before, err_msg=k)


@pytest.mark.parametrize("name", ["bilge_keel_span_m", "bilge_keel_length_m", "extra_roll_damping",
                                  "roll_amplitude"])
def test_a_negative_or_non_numeric_scalar_field_is_refused_naming_it(name):
    with pytest.raises(InputError) as err:
        _vessel(particulars=PARTICULARS, **{name: -0.1})
    assert (err.value.field, err.value.reason) == (f"vessel.{name}", "must be >= 0, got -0.1")
    with pytest.raises(InputError) as err:
        _vessel(particulars=PARTICULARS, **{name: "1"})
    assert (err.value.field, err.value.reason) == (f"vessel.{name}", "expected a real number, got str")
    v = _vessel(particulars=PARTICULARS, **{name: 0})
    assert getattr(v, name) == 0.0 and type(getattr(v, name)) is float


def test_the_defaults_of_a_vessel():
    v = hull.HullVessel(**_tables())
    assert (v.particulars, v.provenance) == ({}, {})
    assert (v.bilge_keel_span_m, v.bilge_keel_length_m, v.extra_roll_damping) == (0.0, 0.0, 0.0)
    assert v.roll_amplitude == DEFAULT_ROLL_AMPLITUDE == math.radians(5.0)
    assert v.course_keeping is None and v.course_keeping_gains == (0.0, 0.0)
    assert v.roll_damping_parts() == {"extra": 0.0} and v.viscous_roll_damping() == 0.0


def test_course_keeping_is_stored_as_a_pair_of_floats_and_a_bad_one_named_in_words():
    v = _vessel(course_keeping=[25, 0])
    assert v.course_keeping == (25.0, 0.0) and type(v.course_keeping) is tuple
    assert all(type(x) is float for x in v.course_keeping)
    for bad, reason in (((0.0, 0.8), "the closed-loop yaw period must be > 0 s and the damping ratio >= 0, "
                                     "got (0 s, 0.8)"),
                        ((25.0, -0.5), "the closed-loop yaw period must be > 0 s and the damping ratio >= 0, "
                                       "got (25 s, -0.5)"),
                        (3.0, "must be (period_s, damping_ratio) or None"),
                        ((1.0, 2.0, 3.0), "must be (period_s, damping_ratio) or None"),
                        ((math.nan, 0.8), "must be finite, got nan"),
                        ((25.0, math.inf), "must be finite, got inf")):
        with pytest.raises(InputError) as err:
            _vessel(course_keeping=bad)
        assert (err.value.field, err.value.reason) == ("vessel.course_keeping", reason), bad


@pytest.mark.parametrize("c44", [0.0, -1.0])
def test_no_roll_restoring_is_refused(c44):
    t = _tables()
    c = t["stiffness"].copy()
    c[3, 3] = c44
    with pytest.raises(InputError) as err:
        hull.HullVessel(**{**t, "stiffness": c})
    assert (err.value.field, err.value.reason) == (
        "vessel.stiffness", "the roll restoring C44 must be > 0 (a negative GM capsizes)")


def test_particulars_and_provenance_are_the_vessels_own_copies():
    p, prov = dict(PARTICULARS), {"solver": "by hand"}
    v = _vessel(particulars=p, provenance=prov)
    p["length_m"] = 1.0
    prov["solver"] = "changed"
    assert v.particulars["length_m"] == 120.0 and v.provenance == {"solver": "by hand"}


def test_bilge_keels_need_every_particular():
    """Without one of the six particulars there is no viscous damping model: bilge keels are
    refused naming all six; a keel length alone (no span) is no keel and is taken."""
    short = {k: x for k, x in PARTICULARS.items() if k != "og_m"}
    with pytest.raises(InputError) as err:
        _vessel(particulars=short, bilge_keel_span_m=0.4, bilge_keel_length_m=30.0)
    assert (err.value.field, err.value.reason) == (
        "vessel.bilge_keel_span_m",
        "bilge keels need the hull particulars length_m, beam_m, draught_m, block_coefficient, "
        "midship_coefficient, og_m")
    v = _vessel(particulars=short, bilge_keel_length_m=30.0)
    assert v.roll_damping_parts() == {"extra": 0.0}
    assert v.for_sea(waves.sea_state(5), math.pi / 2) is v


def test_the_viscous_damping_is_ikedas_for_the_particulars_and_keels_plus_the_extra():
    """The components of the hull form of the particulars, its bilge keels and sea water (no
    density in the provenance), at ω_n and the vessel's amplitude, and the extra fraction of
    the critical damping; another amplitude and speed are passed on."""
    v = _vessel(particulars=PARTICULARS, bilge_keel_span_m=0.4, bilge_keel_length_m=30.0,
                extra_roll_damping=0.03, roll_amplitude=0.12)
    p = PARTICULARS
    form = roll_damping.HullForm(p["length_m"], p["beam_m"], p["draught_m"], p["block_coefficient"],
                                 p["midship_coefficient"], p["og_m"], bilge_keel_span=0.4,
                                 bilge_keel_length=30.0, density=WATER_DENSITY)
    for speed, amp in ((0.0, None), (5.0, 0.2)):
        want = roll_damping.components(form, v.roll_natural_frequency, 0.12 if amp is None else amp, speed)
        got = v.roll_damping_parts(speed, amp)
        extra = got.pop("extra")
        assert got == pytest.approx(want, rel=1e-12)
        assert extra == pytest.approx(0.03 * v.critical_roll_damping(), rel=1e-12)
    want = roll_damping.components(form, v.roll_natural_frequency, 0.12, 5.0)
    assert v.viscous_roll_damping(5.0) == pytest.approx(sum(want.values()) + 0.03 * v.critical_roll_damping(),
                                                        rel=1e-12)
    fresh = _vessel(particulars=PARTICULARS, provenance={"rho": 1000.0})
    assert fresh._form.density == 1000.0 and _vessel(particulars=PARTICULARS)._form.density == WATER_DENSITY


# ---------------------------------------------------------------------- coefficients, roll about G
def test_coefficients_interpolate_linearly_hold_outside_and_damping_vanishes_at_zero():
    v = _vessel()
    w = np.array([[0.0, 0.1, 0.3, 0.45], [-0.45, 1.2, 1.5, 4.0]])
    a, b = v._coefficients(w)
    assert a.shape == b.shape == (2, 4, 6, 6)
    for idx in np.ndindex(w.shape):
        ah, bh = _coefficients_by_hand(v, w[idx])
        np.testing.assert_allclose(a[idx], ah, rtol=1e-12, atol=1e-6)
        np.testing.assert_allclose(b[idx], bh, rtol=1e-12, atol=1e-6)
    np.testing.assert_array_equal(a[0, 0], v.added_mass[0])
    np.testing.assert_array_equal(b[0, 0], 0.0)
    np.testing.assert_array_equal(a[1, 3], v.added_mass[-1])


def test_the_roll_about_g_and_its_natural_frequency():
    """The roll about G seen at R is v = (0, r_z, −r_y, 1, 0, 0): I44 = vᵀ(M + A(ω))v,
    C44 = vᵀCv; ω_n is the fixed point ω² = C44 / I44(ω) (A by numpy's interpolation),
    T = 2π/ω_n, the critical damping 2√(C44 I44), and the damping ratios: the potential
    vᵀB(ω_n)v and the viscous (here only the extra fraction) over it."""
    v = _vessel(extra_roll_damping=0.07)
    u = _roll_vector()
    wn = v.roll_natural_frequency
    a, b = _coefficients_by_hand(v, wn)
    inertia, c44 = u @ (v.mass + a) @ u, u @ v.stiffness @ u
    assert c44 != v.stiffness[3, 3]       # the premise: G is off the reference point
    assert wn ** 2 == pytest.approx(c44 / inertia, rel=1e-10)
    assert v.roll_period == pytest.approx(2 * math.pi / wn, rel=1e-15)
    crit = 2 * math.sqrt(c44 * inertia)
    assert v.critical_roll_damping() == pytest.approx(crit, rel=1e-10)
    ratio = v.roll_damping_ratio()
    assert ratio["potential"] == pytest.approx(u @ b @ u / crit, rel=1e-10)
    assert ratio["viscous"] == pytest.approx(0.07, rel=1e-12)
    assert ratio["total"] == pytest.approx(ratio["potential"] + 0.07, rel=1e-12)


def test_the_damping_ratio_at_speed_takes_the_speeds_viscous_damping():
    v = _vessel(particulars=PARTICULARS, bilge_keel_span_m=0.4, bilge_keel_length_m=30.0)
    crit = v.critical_roll_damping()
    for speed in (0.0, 6.0):
        assert v.roll_damping_ratio(speed)["viscous"] == pytest.approx(v.viscous_roll_damping(speed) / crit,
                                                                       rel=1e-12)
    assert v.roll_damping_ratio(6.0)["viscous"] > v.roll_damping_ratio(0.0)["viscous"]   # the lift


# ---------------------------------------------------------------------- speeds
def test_the_top_speed_is_froude_0_45_or_20_m_s_without_a_length():
    assert _vessel(particulars={"length_m": 120.0}).max_speed == pytest.approx(0.45 * math.sqrt(9.81 * 120.0),
                                                                             rel=1e-15)
    assert _vessel().max_speed == 20.0
    assert _vessel(particulars={"length_m": 0.0}).max_speed == 20.0


def test_speeds_from_zero_to_the_top_are_taken_and_others_refused_in_words():
    v = _vessel(particulars={"length_m": 120.0})
    top = v.max_speed
    assert v.check_speed(0) == 0.0 and type(v.check_speed(0)) is float
    assert v.check_speed(top) == top
    above = float(np.nextafter(top, 30.0))
    with pytest.raises(InputError) as err:
        v.check_speed(above)
    assert (err.value.field, err.value.reason) == (
        "speed", f"{above:g} m/s is outside 0 to 15.4 m/s, the speeds at which the zero-speed tables of "
                 f"'toy' are used (Froude number <= 0.45)")
    with pytest.raises(InputError) as err:
        _vessel().check_speed(-0.5, "track.speed")
    assert (err.value.field, err.value.reason) == (
        "track.speed", "-0.5 m/s is outside 0 to 20 m/s, the speeds at which the zero-speed tables of "
                       "'toy' are used (Froude number <= 0.45)")
    with pytest.raises(InputError) as err:
        v.rao(0.5, 0.0, 16.0)
    assert err.value.field == "speed"
    with pytest.raises(InputError) as err:
        v.check_speed(math.inf)
    assert (err.value.field, err.value.reason) == ("speed", "must be finite, got inf")


# ---------------------------------------------------------------------- excitation and RAOs
def _excitation_by_hand(v, w, beta):
    """Periodic linear interpolation over heading at each table frequency (numpy's
    ``period``), then linear over frequency, the first row held below, zero above."""
    out = np.empty(6, complex)
    for d in range(6):
        at = [np.interp(beta, v.headings, v.excitation[d, n].real, period=2 * math.pi)
              + 1j * np.interp(beta, v.headings, v.excitation[d, n].imag, period=2 * math.pi)
              for n in range(v.omega.size)]
        out[d] = (np.interp(w, v.omega, np.real(at), right=0.0)
                  + 1j * np.interp(w, v.omega, np.imag(at), right=0.0))
    return out


def test_the_excitation_interpolates_over_frequency_and_periodically_over_heading():
    """Frequencies below, inside, on and above the table, headings between nodes, across the
    turn (between 270° and 360°), negative and beyond 2π; and a table starting past 0."""
    t = _tables()
    shifted = _vessel(headings=H_TABLE + 0.4)
    for v in (_vessel(), shifted):
        w = np.array([0.1, 0.3, 0.45, 0.6, 1.2, 1.5, 1.5 * (1 + 1e-9), 3.0])
        for beta in (0.0, 0.3, 2.0, 5.5, 6.2, -0.7, 8.0, 0.4):
            got = v._excitation(w, np.full(w.size, beta))
            want = np.array([_excitation_by_hand(v, x, beta) for x in w]).T
            np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-9 * np.abs(t["excitation"]).max())
    np.testing.assert_array_equal(_vessel()._excitation(np.array([1.5, 1.6]), np.zeros(2))[:, 1], 0.0)
    np.testing.assert_allclose(_vessel()._excitation(np.array([1.5]), np.zeros(1))[:, 0], t["excitation"][:, -1, 0],
                               rtol=1e-15)


def _rao_by_hand(v, w, beta, speed):
    """The 6×6 equation of motion at ω_e = ω − ω² U cos β / g: A, B at |ω_e|, the viscous
    roll damping in B44, under way the autopilot's K_p = I ω_ψ², K_d = 2ζ√(K_p I) − B66(ω_ψ)
    (I = M66 + A66(ω_ψ)) in C66, B66; the excitation at ω."""
    we = w - w ** 2 * speed * math.cos(beta) / GRAVITY
    a, b = _coefficients_by_hand(v, we)
    b = b.copy()
    b[3, 3] += v.viscous_roll_damping(speed)
    c = np.array(v.stiffness)
    if speed > 0 and v.course_keeping is not None:
        period, ratio = v.course_keeping
        wp = 2 * math.pi / period
        ap, bp = _coefficients_by_hand(v, wp)
        inertia = v.mass[5, 5] + ap[5, 5]
        kp = inertia * wp ** 2
        c[5, 5] += kp
        b[5, 5] += max(0.0, 2 * ratio * math.sqrt(kp * inertia) - bp[5, 5])
    return np.linalg.solve(-we ** 2 * (v.mass + a) + 1j * we * b + c, _excitation_by_hand(v, w, beta))


def test_the_rao_solves_the_equation_of_motion_written_out_here():
    v = _vessel(extra_roll_damping=0.05, course_keeping=(20.0, 0.7), particulars={"length_m": 120.0})
    for w, beta, speed in ((0.5, 0.4, 0.0), (0.5, 0.4, 6.0), (0.9, 2.8, 10.0), (1.2, 4.0, 3.0), (0.2, 1.0, 15.0)):
        np.testing.assert_allclose(v.rao(w, beta, speed), _rao_by_hand(v, w, beta, speed), rtol=1e-9)


def test_rao_shapes_follow_the_broadcast_of_frequency_and_heading():
    v = _vessel()
    assert v.rao(0.5, 1.0).shape == (6,)
    w = np.array([0.4, 0.7, 1.1])
    beta = np.array([[0.2], [3.0]])
    got = v.rao(w, beta, 2.0)
    assert got.shape == (6, 2, 3)
    for i in range(2):
        for j in range(3):
            np.testing.assert_allclose(got[:, i, j], v.rao(w[j], beta[i, 0], 2.0), rtol=1e-12)
    assert v.rao([0.5, 0.6], 1.0).shape == (6, 2)
    with pytest.raises(InputError) as err:
        v.rao([0.5, math.nan], 1.0)
    assert err.value.field == "omega"


def test_a_long_frequency_array_is_solved_in_chunks_without_a_seam():
    """More than 65536 waves: the points on both sides of each chunk's edge are the ones
    solved alone."""
    v = _vessel()
    w = np.linspace(0.2, 1.4, 65536 + 40)
    got = v.rao(w, 1.0, 4.0)
    for i in (0, 65535, 65536, 65537, w.size - 1):
        np.testing.assert_allclose(got[:, i], v.rao(w[i], 1.0, 4.0), rtol=1e-12, err_msg=str(i))


# ---------------------------------------------------------------------- for_sea
def test_nothing_to_linearise_gives_the_vessel_itself():
    """No hull particulars (whatever the sea or speed, the speed is not even looked at), or
    a calm sea."""
    plain = _vessel(extra_roll_damping=0.1)
    assert plain.for_sea(waves.sea_state(6), 1.0, speed=99.0) is plain
    formed = _vessel(particulars=PARTICULARS)
    assert formed.for_sea(waves.sea_state(0), 1.0) is formed
    with pytest.raises(InputError) as err:
        formed.for_sea(waves.sea_state(5), 1.0, speed=99.0)
    assert err.value.field == "speed"


def test_for_sea_hands_its_spreading_tolerance_and_natural_frequency_to_the_linearisation():
    """The linearisation called directly with the same arguments gives the same amplitude;
    spreading and a loose tolerance each change it (the premise)."""
    spec, beta, u = waves.sea_state(5), math.pi / 2, 10 * KNOT
    wn = FRIGATE.roll_natural_frequency
    got = FRIGATE.for_sea(spec, beta, u, spreading=2.0, tol=0.05)
    want = roll_damping.linearise_for_sea(FRIGATE, spec, beta, u, 2.0, wn, 0.05, 100)
    assert got.roll_amplitude == want.roll_amplitude
    assert FRIGATE.for_sea(spec, beta, u, spreading=2.0).roll_amplitude != got.roll_amplitude
    assert FRIGATE.for_sea(spec, beta, u, tol=0.05).roll_amplitude != got.roll_amplitude


# ---------------------------------------------------------------------- files
def test_every_table_and_record_survives_a_file(tmp_path):
    """to_npz / from_npz: names, tables (dtype and values exactly), particulars, and the
    provenance with panels back as an int, rho and g as floats, other values as strings
    (a non-number panels too); the user's choices (keels, extra damping, amplitude, course
    keeping) are not written: the defaults come back, or the options given."""
    prov = {"source": "by hand", "panels": 62, "rho": 1000.0, "g": 9.7, "date": "2024-05-01",
            "headings_deg": "0 90 180 270"}
    v = _vessel(name="toy ship", description="made up — ω", particulars=PARTICULARS, provenance=prov,
                bilge_keel_span_m=0.4, bilge_keel_length_m=30.0, extra_roll_damping=0.1, roll_amplitude=0.2,
                course_keeping=(20.0, 0.7))
    path = tmp_path / "toy.npz"
    v.to_npz(path)
    back = hull.HullVessel.from_npz(path)
    assert (back.name, back.description) == ("toy ship", "made up — ω")
    for k in ("omega", "headings", "mass", "stiffness", "added_mass", "damping", "excitation"):
        np.testing.assert_array_equal(getattr(back, k), getattr(v, k), err_msg=k)
        assert getattr(back, k).dtype == getattr(v, k).dtype, k
    assert back.particulars == PARTICULARS and all(type(x) is float for x in back.particulars.values())
    assert back.provenance == prov
    assert type(back.provenance["panels"]) is int and type(back.provenance["rho"]) is float
    assert type(back.provenance["g"]) is float
    assert (back.bilge_keel_span_m, back.bilge_keel_length_m, back.extra_roll_damping) == (0.0, 0.0, 0.0)
    assert back.roll_amplitude == DEFAULT_ROLL_AMPLITUDE and back.course_keeping is None
    chosen = hull.HullVessel.from_npz(path, name="renamed", extra_roll_damping=0.1, course_keeping=(20.0, 0.7))
    assert chosen.name == "renamed" and chosen.extra_roll_damping == 0.1 and chosen.course_keeping == (20.0, 0.7)
    odd = _vessel(provenance={"panels": "many", "rho": "sea"})
    odd.to_npz(tmp_path / "odd.npz")
    assert hull.HullVessel.from_npz(tmp_path / "odd.npz").provenance == {"panels": "many", "rho": "sea"}
    bare = _vessel()
    bare.to_npz(tmp_path / "bare.npz")
    again = hull.HullVessel.from_npz(tmp_path / "bare.npz")
    assert (again.particulars, again.provenance, again.name) == ({}, {}, "toy")


def test_a_file_that_is_not_a_hull_table_is_refused_naming_it(tmp_path):
    np.savez(tmp_path / "plain.npz", omega=W_TABLE)
    np.savez(tmp_path / "other.npz", kind="rao", omega=W_TABLE)
    for name in ("plain.npz", "other.npz"):
        with pytest.raises(InputError) as err:
            hull.HullVessel.from_npz(tmp_path / name)
        assert (err.value.field, err.value.reason) == ("vessel", f"{name} is not a hull table")


# ---------------------------------------------------------------------- hull_from_mss
def _mss(speeds=2, three_d=False, seed=4):
    """An MSS vessel struct: [6, 6, frequency, speed] tables, force RAOs as amplitude and
    phase [frequency, heading, speed] per degree of freedom, ``main`` particulars."""
    rng = np.random.default_rng(seed)
    w, h = np.array([0.2, 0.5, 0.9]), np.radians([0.0, 90.0, 180.0, 350.0])
    shape = (6, 6, w.size) if three_d else (6, 6, w.size, speeds)
    tables = {k: rng.normal(size=shape) for k in ("A", "B", "C")}
    tables["C"][3, 3] = 5.0
    fshape = (w.size, h.size) if three_d else (w.size, h.size, speeds)
    amp = [rng.uniform(0.5, 2.0, fshape) for _ in range(6)]
    phase = [rng.uniform(-3, 3, fshape) for _ in range(6)]
    return {"freqs": w, "headings": h, "MRB": np.eye(6) * 3.0 + 0.1, **tables,
            "forceRAO": {"amp": amp, "phase": phase},
            "main": {"Lpp": np.array([[82.8]]), "B": 19.2, "T": 6.0, "GM_T": 2.1, "C_B": 0.7, "m": 6e6}}


@pytest.mark.parametrize("three_d", [False, True])
def test_an_mss_struct_gives_its_first_speeds_tables(three_d):
    data = _mss(three_d=three_d)
    v = hull.hull_from_mss(data, "supply")
    first = (lambda a: a) if three_d else (lambda a: a[..., 0])
    assert v.name == "supply" and v.description == ""
    np.testing.assert_array_equal(v.omega, data["freqs"])
    np.testing.assert_array_equal(v.headings, data["headings"])
    np.testing.assert_array_equal(v.mass, data["MRB"])
    np.testing.assert_array_equal(v.stiffness, first(data["C"])[:, :, 0])
    for n in range(3):
        np.testing.assert_array_equal(v.added_mass[n], first(data["A"])[:, :, n])
        np.testing.assert_array_equal(v.damping[n], first(data["B"])[:, :, n])
    for d in range(6):
        amp, ph = first(data["forceRAO"]["amp"][d]), first(data["forceRAO"]["phase"][d])
        np.testing.assert_allclose(v.excitation[d], amp * (np.cos(ph) + 1j * np.sin(ph)), rtol=1e-14)
    assert v.particulars == {"length_m": 82.8, "beam_m": 19.2, "draught_m": 6.0, "gm_m": 2.1,
                             "block_coefficient": 0.7}
    assert v.provenance == {"source": "MSS/ShipX vessel file (zero-speed coefficients)",
                            "solver": "ShipX (strip theory)", "frequencies": "3 from 0.2 to 0.9 rad/s",
                            "headings_deg": "4 from 0 to 350"}


def test_an_mss_struct_without_main_has_no_particulars_and_a_missing_part_is_named():
    data = _mss()
    del data["main"]
    v = hull.hull_from_mss(data, "x", "described")
    assert v.particulars == {} and v.description == "described"
    assert hull.hull_from_mss({**_mss(), "main": {"Lpp": 50.0}}, "x").particulars == {"length_m": 50.0}
    for missing in ("forceRAO", "MRB", "C"):
        data = _mss()
        del data[missing]
        with pytest.raises(InputError) as err:
            hull.hull_from_mss(data, "x")
        assert (err.value.field, err.value.reason) == (
            "vessel", f"not an MSS vessel structure with hydrodynamic coefficients ('{missing}')")


@pytest.mark.parametrize("part", ["freqs", "headings", "A", "B", "C", "MRB"])
def test_an_mss_struct_whose_table_is_not_numbers_is_refused_as_not_an_mss_vessel(part):
    """A table of text where numbers belong (a struct read from another kind of file) is
    refused as not an MSS vessel, with numpy's reason, and not passed on to fail later."""
    data = _mss()
    data[part] = np.full(np.shape(data[part]), "n/a")
    with pytest.raises(InputError) as err:
        hull.hull_from_mss(data, "x")
    with pytest.raises(ValueError) as numpy_says:
        np.asarray(data[part], float)
    assert err.value.field == "vessel"
    assert err.value.reason == f"not an MSS vessel structure with hydrodynamic coefficients ({numpy_says.value})"
