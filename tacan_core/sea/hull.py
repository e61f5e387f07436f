"""Hulls computed by a panel method: the frigate's hydrodynamic tables, a reader for anyone's
Capytaine results, and the vessel that solves the six-degree-of-freedom equation of motion.

- :func:`sections_mesh`: a panel mesh of the underwater hull from its measured sections
  (``tacan_core/sea/data/dtmb5415_sections.csv``: DTMB 5415).
- :func:`compute_capytaine`: Capytaine's boundary-element solution (linear potential flow,
  zero speed, deep water) for such a mesh; needs the ``hull`` extra (capytaine, xarray).
- :func:`vessel_from_capytaine`: a :class:`HullVessel` from a dataset Capytaine filled
  (added mass, radiation damping, excitation force, inertia matrix, hydrostatic
  stiffness), or its NetCDF file.
- :class:`HullVessel`: the frequency-domain equation of motion

      [−ω_e² (M + A(ω_e)) + i ω_e (B(ω_e) + B_v) + C] x = F(ω, β),

  solved for each wave: the radiation coefficients A, B at the encounter frequency ω_e,
  the excitation F (Froude–Krylov and diffraction) of the wave's own frequency ω, both
  zero-speed; B_v the viscous roll damping of :mod:`tacan_core.roll_damping`,
  linearised for the sea state (:meth:`HullVessel.for_sea`), with forward speed through
  its lift and speed terms; optionally a course-keeping autopilot's yaw stiffness and
  damping (:attr:`HullVessel.course_keeping`), added to C66 and B66.

Axes and phases are the project's (docs/conventions.md): x forward, y starboard, z down;
a response Re(X e^{iωt}) to the wave Re(e^{iωt}) at the reference point; headings 0 a
following sea, π/2 waves running toward starboard. Capytaine's are x forward, y to port,
z up and Re(X e^{−iωt}); :func:`from_capytaine_axes` converts (a rotation by π about x
and a complex conjugate).

What it cannot do: forward speed does not enter the potential flow (no speed-dependent
added mass, damping or excitation: the usual zero-speed-at-encounter-frequency practice
for slender hulls, whose cost docs/seas.md states against the S175 table); linear
responses only, the roll's viscous damping linearised; no appendages but bilge keels;
deep water; a hull symmetric about its centre plane when a dataset gives headings on one
side only (they are mirrored). The course keeping is a linear PD yaw spring and damper:
no rudder-induced sway or roll, no rudder saturation or rate limit, no helmsman's lag;
surge and sway keep no spring (they drift as the encounter frequency goes to zero).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from functools import cached_property
from pathlib import Path

import numpy as np

from ..errors import InputError
from ..kinematics.geometry import check_scalar
from .rao import Vessel
from .roll_damping import DEFAULT_ROLL_AMPLITUDE, WATER_DENSITY
from .spectra import GRAVITY

__all__ = ["HullVessel", "sections_mesh", "read_sections", "compute_capytaine",
           "vessel_from_capytaine", "hull_from_mss", "from_capytaine_axes", "HULL_EXTRA", "WATER_DENSITY"]

#: How to get the optional dependencies of this module's solver and NetCDF reader.
HULL_EXTRA = "the 'hull' extra (`scripts/setup hull`, or pip install 'tacan-platform[hull]')"
#: Capytaine's degrees of freedom, in :data:`DOF` order.
CAPYTAINE_DOF = ("Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw")
#: Sign of each degree of freedom between Capytaine's axes (y port, z up) and the
#: project's (y starboard, z down): a rotation by π about x.
AXIS_SIGN = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])


# ---------------------------------------------------------------------- geometry
def read_sections(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """Stations and section points of a ``*_sections.csv`` file (``scripts/hull_sections``):
    a header line, then the four columns ``station_x_m, point, y_m, z_m`` (another count is
    refused, naming ``sections``).

    Returns
    -------
    x : (S,) array
        Station positions [m] forward of the aft end.
    yz : (S, P, 2) array
        Half-breadth y [m] and height z [m] above the baseline of P points per station,
        from the keel (y = 0) to the waterline, equally spaced in arc length.
    """
    data = np.loadtxt(path, delimiter=",", skiprows=1, ndmin=2)
    if data.shape[1] != 4:
        raise InputError("sections", f"{path}: expected 4 columns (station_x_m, point, y_m, z_m), "
                                     f"got {data.shape[1]}")
    x = np.unique(data[:, 0])
    points = int(data[:, 1].max()) + 1
    if data.shape[0] != x.size * points:
        raise InputError("sections", f"{path}: every station needs {points} points")
    order = np.lexsort((data[:, 1], data[:, 0]))
    return x, data[order, 2:4].reshape(x.size, points, 2)


def sections_mesh(x, yz, draught: float, stations: int | None = None,
                  points: int | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Quadrilateral panels of one half (y ≥ 0) of the underwater hull, Capytaine's axes
    (x forward, y to port, z up from the waterline).

    The sections are resampled to ``stations`` stations (cosine-spaced: denser at the
    ends) and ``points`` points per section (equally spaced in arc length), each linearly
    between the given ones; a closing station of zero breadth at the stem and a transom
    (triangles from the waterline's centre) at the aft end close the surface.

    Parameters
    ----------
    x, yz : arrays
        As :func:`read_sections` returns them.
    draught : float
        Waterline height above the baseline [m].
    stations, points : int, optional
        Resolution; default the given sections.

    Returns
    -------
    vertices : (V, 3) array, faces : (F, 4) int array
        Triangles repeat their last vertex.
    """
    x = np.asarray(x, float)
    yz = np.asarray(yz, float)
    ns = x.size if stations is None else int(stations)
    npt = yz.shape[1] if points is None else int(points)
    if ns < 3 or npt < 3:
        raise InputError("mesh", "needs at least 3 stations and 3 points per section")
    xs = x[0] + (x[-1] - x[0]) * 0.5 * (1 - np.cos(np.linspace(0, math.pi, ns)))
    frac_in = np.linspace(0.0, 1.0, yz.shape[1])
    frac = np.linspace(0.0, 1.0, npt)
    grid = np.empty((ns, npt, 2))
    for c in range(2):
        along = np.array([np.interp(xs, x, yz[:, j, c]) for j in range(yz.shape[1])]).T
        grid[:, :, c] = np.array([np.interp(frac, frac_in, row) for row in along])
    grid[:, -1, 1] = draught  # the last point of a section is on the waterline
    # the stem: a station of zero breadth just forward of the last one
    stem = grid[-1].copy()
    stem[:, 0] = 0.0
    xs = np.append(xs, x[-1] + 0.5 * (x[-1] - x[-2]))
    grid = np.concatenate([grid, stem[None]], axis=0)
    ns += 1
    verts = np.column_stack([np.repeat(xs, npt), grid[:, :, 0].ravel(),
                             grid[:, :, 1].ravel() - draught])
    idx = np.arange(ns * npt).reshape(ns, npt)
    faces = [[idx[i, j], idx[i, j + 1], idx[i + 1, j + 1], idx[i + 1, j]]
             for i in range(ns - 1) for j in range(npt - 1)]
    # the transom: a fan from the waterline's centre, if the aft section is immersed
    if grid[0, -1, 0] > 1e-6:
        centre = len(verts)
        verts = np.vstack([verts, [xs[0], 0.0, 0.0]])
        faces += [[idx[0, j + 1], idx[0, j], centre, centre] for j in range(npt - 1)]
    verts = np.asarray(verts, float)
    faces = np.asarray(faces, int)
    # orientation: the normals point out of the hull (the first quad amidships, to port)
    mid = faces[(ns // 2) * (npt - 1) + npt // 2]
    p = verts[mid]
    normal = np.cross(p[2] - p[0], p[3] - p[1])
    if normal[1] < 0:
        faces = faces[:, ::-1]
    return verts, faces


# ---------------------------------------------------------------------- the solver
def _require_capytaine():
    """The capytaine module (which needs xarray), or :class:`InputError` naming the extra."""
    try:
        import capytaine
        import xarray  # noqa: F401
    except ImportError:
        raise InputError("hull", f"Capytaine is not installed: install {HULL_EXTRA}") from None
    return capytaine


def compute_capytaine(vertices, faces, *, omega, wave_directions, mass: float | None = None,
                      center_of_mass, gyradii, rho: float = WATER_DENSITY, g: float = GRAVITY,
                      lid: bool = True, name: str = "hull"):
    """Solve the radiation and diffraction problems of a half hull with Capytaine.

    The half mesh (y ≥ 0, Capytaine's axes) is joined to its mirror image; the
    rotation centre is the point of the waterline above the centre of mass; the mass
    matrix is that of a rigid body of ``mass`` (default the displaced mass ρ∇) with the
    given radii of gyration about the centre of mass; a lid on the waterplane removes
    the irregular frequencies.

    Parameters
    ----------
    vertices, faces : arrays
        From :func:`sections_mesh`.
    omega : (W,) array
        Wave frequencies [rad/s].
    wave_directions : (H,) array
        Capytaine's wave directions [rad] (0 waves running toward +x, π/2 toward +y,
        which is port).
    mass : float, optional
        [kg].
    center_of_mass : (3,) array
        [m], Capytaine's axes (z up from the waterline).
    gyradii : (3,) array
        Radii of gyration about x, y, z through the centre of mass [m].

    Returns
    -------
    xarray.Dataset
        Capytaine's dataset, with ``inertia_matrix`` and ``hydrostatic_stiffness`` about
        the rotation centre, attributes ``capytaine_version``, ``panels`` and
        ``rotation_center``.
    """
    cpt = _require_capytaine()
    # Capytaine 3.0's ReflectionSymmetricMesh fails on these meshes, and its mesh cleaning
    # (merging the vertices of the centre plane) breaks the symmetry of the solution by up
    # to 6 % of a force: the full mesh and the lid are mirrored here, each mirrored face
    # from the same first vertex, and not cleaned (the sections mesh has no degenerate face)
    hull_v, hull_f = _mirrored(vertices, faces)
    mesh = cpt.Mesh(hull_v, hull_f, name=name, auto_clean=False)
    lid_v, lid_f = _mirrored(*_lid_half(np.asarray(vertices, float)))
    lid_mesh = (cpt.Mesh(lid_v, lid_f[:, ::-1], name=f"{name}_lid", auto_clean=False)
                if lid else None)
    cg = np.asarray(center_of_mass, float)
    centre = np.array([cg[0], 0.0, 0.0])
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh,
                            dofs=cpt.rigid_body_dofs(rotation_center=centre),
                            center_of_mass=cg, name=name)
    volume = float(body.disp_volume)
    m = rho * volume if mass is None else float(mass)
    body = cpt.FloatingBody(mesh=mesh, lid_mesh=lid_mesh,
                            dofs=cpt.rigid_body_dofs(rotation_center=centre),
                            center_of_mass=cg, mass=m, name=name)
    if lid:  # FloatingBody joins hull and lid with the cleaning: joined here without it
        body.mesh_including_lid = cpt.Mesh(np.vstack([hull_v, lid_v]),
                                           np.vstack([hull_f, lid_f[:, ::-1] + hull_v.shape[0]]),
                                           auto_clean=False)
        body.hull_mask = np.arange(hull_f.shape[0] + lid_f.shape[0]) < hull_f.shape[0]
    stiffness = body.compute_hydrostatic_stiffness(rho=rho, g=g)
    inertia = rigid_body_inertia(m, cg - centre, gyradii)
    body.inertia_matrix = body.add_dofs_labels_to_matrix(inertia)
    body.hydrostatic_stiffness = stiffness
    import xarray as xr
    test = xr.Dataset(coords={"omega": np.asarray(omega, float),
                              "wave_direction": np.asarray(wave_directions, float),
                              "radiating_dof": list(body.dofs), "water_depth": [np.inf],
                              "rho": [rho], "g": [g]})
    ds = cpt.BEMSolver().fill_dataset(test, body, progress_bar=False, _check_wavelength=False)
    ds.attrs.update(capytaine_version=cpt.__version__, panels=int(mesh.nb_faces),
                    rotation_center=centre.tolist(), displaced_volume_m3=volume)
    return ds


def _mirrored(vertices, faces) -> tuple[np.ndarray, np.ndarray]:
    """A half mesh (y ≥ 0) and its mirror image in y = 0, the mirrored faces in the
    reverse order from the same first vertex (outward normals, the same split of a
    non-planar quadrilateral)."""
    v = np.asarray(vertices, float)
    f = np.asarray(faces, int)
    mirror = f[:, [0, 3, 2, 1]]
    tri = f[:, 2] == f[:, 3]
    mirror[tri] = f[tri][:, [0, 2, 1, 1]]
    return np.vstack([v, v * [1.0, -1.0, 1.0]]), np.vstack([f, mirror + v.shape[0]])


def _lid_half(vertices: np.ndarray, depth: float = 1e-2, across: int = 3):
    """Panels of the half waterplane (y ≥ 0) inside the hull's waterline, ``depth`` [m]
    below it: at each waterline vertex's station, ``across`` panels from the centre
    plane to the waterline."""
    wl = vertices[np.abs(vertices[:, 2]) < 1e-9]
    xs = np.unique(np.round(wl[:, 0], 9))
    ys = np.array([wl[np.isclose(wl[:, 0], x), 1].max() for x in xs])
    s = np.linspace(0.0, 1.0, across + 1)
    verts = np.column_stack([np.repeat(xs, s.size), np.outer(ys, s).ravel(),
                             np.full(xs.size * s.size, -depth)])
    idx = np.arange(verts.shape[0]).reshape(xs.size, s.size)
    faces = []
    for i in range(xs.size - 1):
        for j in range(across):
            p00, p10, p11, p01 = idx[i, j], idx[i + 1, j], idx[i + 1, j + 1], idx[i, j + 1]
            if ys[i] > 0 and ys[i + 1] > 0:
                faces.append([p00, p10, p11, p01])
            elif ys[i] > 0:                       # the next station has no breadth
                faces.append([p00, p10, p01, p01])
            elif ys[i + 1] > 0:
                faces.append([p00, p10, p11, p11])
    return verts, np.asarray(faces, int)


def rigid_body_inertia(mass: float, offset, gyradii) -> np.ndarray:
    """The 6×6 mass matrix about a point from which the centre of mass lies at ``offset``
    [m]: [[m I, −m [r]×], [m [r]×, I_G − m [r]×²]], I_G = m diag(k²) (radii of gyration
    ``gyradii`` [m] about the centre of mass)."""
    r = np.asarray(offset, float)
    cross = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
    out = np.zeros((6, 6))
    out[:3, :3] = mass * np.eye(3)
    out[:3, 3:] = -mass * cross
    out[3:, :3] = mass * cross
    out[3:, 3:] = mass * np.diag(np.asarray(gyradii, float) ** 2) - mass * cross @ cross
    return out


# ---------------------------------------------------------------------- axes
def _complex(da) -> np.ndarray:
    """A Capytaine variable as a complex array: merged from its ``complex`` (re, im)
    dimension where a NetCDF file split it."""
    if "complex" in da.dims:
        re = da.sel(complex="re").values
        im = da.sel(complex="im").values
        return np.asarray(re, float) + 1j * np.asarray(im, float)
    return np.asarray(da.values)


def from_capytaine_axes(ds) -> dict[str, np.ndarray]:
    """The arrays of a Capytaine dataset in the project's axes and phases.

    Each 6×6 matrix becomes S M S and each force S conj(F e^{−ik(r_x cos β_c + r_y sin
    β_c)}) (S = diag(:data:`AXIS_SIGN`): y and z flip, so sway, heave, pitch and yaw
    change sign; the conjugate turns Capytaine's e^{−iωt} into the project's e^{iωt}; the
    exponential moves the wave's phase reference from Capytaine's origin to the rotation
    centre r, the reference point of the motions); a Capytaine wave direction β_c (to
    port for π/2) is the project's heading (−β_c) mod 2π. Headings given on one side
    only (all in [0, π] or all in [π, 2π]) are mirrored, which assumes a hull symmetric
    about its centre plane: F(−β) is F(β) with sway, roll and yaw negated.

    Raises :class:`InputError` (field ``vessel``) naming a missing variable or degree of
    freedom.

    Returns
    -------
    dict
        ``omega`` (W,), ``headings`` (H,), ``mass`` (6, 6), ``stiffness`` (6, 6),
        ``added_mass`` (W, 6, 6), ``damping`` (W, 6, 6), ``excitation`` (6, W, H) complex.
    """
    def fail(reason):
        return InputError("vessel", reason)

    needed = ("added_mass", "radiation_damping", "inertia_matrix", "hydrostatic_stiffness")
    missing = [v for v in needed if v not in ds.variables]
    if "excitation_force" not in ds.variables and not (
            "diffraction_force" in ds.variables and "Froude_Krylov_force" in ds.variables):
        missing.append("excitation_force")
    if missing:
        raise fail(f"not a Capytaine dataset with an equation of motion (missing "
                   f"{', '.join(missing)}; a dataset needs its inertia_matrix and "
                   f"hydrostatic_stiffness, see docs/seas.md)")
    for coord in ("omega", "wave_direction", "radiating_dof", "influenced_dof"):
        if coord not in ds.coords:
            raise fail(f"the dataset has no coordinate {coord!r}")
    dofs = [str(d) for d in ds.coords["radiating_dof"].values]
    lacking = [d for d in CAPYTAINE_DOF if d not in dofs]
    if lacking:
        raise fail(f"a vessel needs the six rigid-body degrees of freedom; the dataset lacks "
                   f"{', '.join(lacking)}")
    sel = {"radiating_dof": list(CAPYTAINE_DOF), "influenced_dof": list(CAPYTAINE_DOF)}

    def reduce(da):  # drop length-1 extra dimensions (rho, g, water_depth, ...)
        for dim in list(da.dims):
            if dim not in ("omega", "wave_direction", "radiating_dof", "influenced_dof",
                           "complex"):
                if da.sizes[dim] != 1:
                    raise fail(f"the dataset varies along {dim!r}: give one {dim}")
                da = da.isel({dim: 0})
        return da

    if "water_depth" in ds.coords and np.any(np.isfinite(np.atleast_1d(ds.coords["water_depth"].values))):
        raise fail("only deep water (water_depth = inf) is supported")
    omega = np.asarray(ds.coords["omega"].values, float).reshape(-1)
    order = np.argsort(omega)
    omega = omega[order]
    a = reduce(ds["added_mass"].sel(**sel)).transpose("omega", "influenced_dof", "radiating_dof")
    b = reduce(ds["radiation_damping"].sel(**sel)).transpose("omega", "influenced_dof",
                                                             "radiating_dof")
    m = reduce(ds["inertia_matrix"].sel(**sel)).transpose("influenced_dof", "radiating_dof")
    c = reduce(ds["hydrostatic_stiffness"].sel(**sel)).transpose("influenced_dof",
                                                                 "radiating_dof")
    if "excitation_force" in ds.variables:
        f = _complex(reduce(ds["excitation_force"].sel(influenced_dof=list(CAPYTAINE_DOF)))
                     .transpose(..., "omega", "wave_direction", "influenced_dof"))
    else:
        f = sum(_complex(reduce(ds[v].sel(influenced_dof=list(CAPYTAINE_DOF)))
                         .transpose(..., "omega", "wave_direction", "influenced_dof"))
                for v in ("diffraction_force", "Froude_Krylov_force"))
    beta_c = np.asarray(ds.coords["wave_direction"].values, float).reshape(-1)
    # the wave's phase is Capytaine's at its origin; the project's at the reference point
    # (the rotation centre r): F e^{−ik(r_x cos β + r_y sin β)}, k = ω²/g
    centre = _rotation_center(ds)
    g = float(np.atleast_1d(ds.coords["g"].values)[0]) if "g" in ds.coords else GRAVITY
    k = omega ** 2 / g
    shift = np.exp(-1j * k[:, None] * (centre[0] * np.cos(beta_c) + centre[1] * np.sin(beta_c)))
    f = np.asarray(f)[order] * shift[:, :, None]
    s = AXIS_SIGN
    ss = np.outer(s, s)
    added = np.real(a.values)[order] * ss
    damping = np.real(b.values)[order] * ss
    mass = np.real(m.values) * ss
    stiffness = np.real(c.values) * ss
    exc = np.conj(f) * s                              # (W, H, 6)
    heading = np.mod(-beta_c, 2 * math.pi)
    wrapped = np.mod(beta_c, 2 * math.pi)
    one_side = np.all(wrapped <= math.pi + 1e-9) or np.all(wrapped >= math.pi - 1e-9)
    if one_side:
        mirror = np.array([1.0, -1.0, 1.0, -1.0, 1.0, -1.0])
        heading = np.concatenate([heading, np.mod(-heading, 2 * math.pi)])
        exc = np.concatenate([exc, exc * mirror], axis=1)
    heading = np.where(np.isclose(heading, 2 * math.pi), 0.0, heading)
    heading, first = np.unique(np.round(heading, 12), return_index=True)
    exc = exc[:, first]
    arrays = dict(omega=omega, headings=heading, mass=mass, stiffness=stiffness,
                  added_mass=added, damping=damping, excitation=np.moveaxis(exc, -1, 0))
    for k, v in arrays.items():
        if not np.all(np.isfinite(v)):
            raise fail(f"the dataset's {k} holds non-finite values")
    return arrays


def _rotation_center(ds) -> np.ndarray:
    """The dataset's rotation centre [m] (its ``rotation_center`` coordinate or attribute;
    the origin when it has neither)."""
    if "rotation_center" in ds.coords:
        r = np.asarray(ds.coords["rotation_center"].values, float).reshape(-1)
    else:
        r = np.asarray(getattr(ds, "attrs", {}).get("rotation_center", (0.0, 0.0, 0.0)),
                       float).reshape(-1)
    if r.size != 3 or not np.all(np.isfinite(r)):
        raise InputError("vessel", "the dataset's rotation_center must be one point (x, y, z)")
    return r


def _open_dataset(path):
    try:
        import xarray as xr
    except ImportError:
        raise InputError("vessel", f"reading a NetCDF file needs xarray: install {HULL_EXTRA}") from None
    p = Path(path)
    if not p.is_file():
        raise InputError("vessel", f"{path}: no such file")
    try:
        with xr.open_dataset(p) as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise InputError("vessel", f"{p.name} is not a readable NetCDF file: {exc}") from None


# ---------------------------------------------------------------------- the vessel
#: The hull particulars :class:`HullVessel` needs for the viscous roll damping.
FORM_KEYS = ("length_m", "beam_m", "draught_m", "block_coefficient", "midship_coefficient",
             "og_m")
#: Highest Froude number U/√(gL) a zero-speed table is used at.
MAX_FROUDE = 0.45


@dataclass(frozen=True, eq=False)
class HullVessel(Vessel):
    """A ship from its hydrodynamic coefficients: the equation of motion of the module
    docstring, solved for every wave.

    Parameters
    ----------
    name, description : str
    omega : (W,) array
        Frequencies of the tables [rad/s], increasing, > 0.
    headings : (H,) array
        Relative wave headings of the excitation [rad] in [0, 2π), increasing (0
        following sea; interpolated periodically).
    mass, stiffness : (6, 6) arrays
        Mass matrix [kg, kg·m, kg·m²] and hydrostatic restoring [N/m, N, N·m/rad] about
        the reference point, project axes.
    added_mass, damping : (W, 6, 6) arrays
        A(ω), B(ω) (radiation), same units and axes.
    excitation : (6, W, H) complex array
        F(ω, β) per metre of wave amplitude [N/m, N·m/m], project phases.
    particulars : dict
        ``length_m``, ``beam_m``, ``draught_m``, ``block_coefficient``,
        ``midship_coefficient``, ``og_m`` (depth of G below the waterline) switch on the
        viscous roll damping of :mod:`tacan_core.roll_damping`; others are for information.
    provenance : dict
        Where the tables come from (hull, panels, solver and version, frequencies,
        headings, date).
    bilge_keel_span_m, bilge_keel_length_m : float
        Each of two bilge keels [m], >= 0 (0: none).
    extra_roll_damping : float
        An extra linear roll damping, as a fraction of the critical roll damping
        2√(C44 (M44 + A44(ω_n))), >= 0 (fins, a skeg, or a measured correction).
    roll_amplitude : float
        φ_a [rad] at which the viscous damping is linearised (:meth:`for_sea` sets it).
    course_keeping : (2,) tuple or None
        ``(period_s, damping_ratio)`` of a PD course autopilot acting through the rudder:
        the closed-loop yaw natural period T_ψ [s], > 0, and damping ratio ζ_ψ, >= 0.
        It adds the yaw stiffness K_p and damping K_d of :attr:`course_keeping_gains` to
        C66 and B66 (the PD pole placement of a heading autopilot, Fossen 2011, *Handbook
        of Marine Craft Hydrodynamics and Motion Control*: the closed yaw loop a
        mass-spring-damper), under way only (U > 0: at rest a rudder has no force).
        None (the default): no course keeping, the yaw free as the potential
        flow leaves it (no restoring: unbounded as the encounter frequency goes to zero).
    """

    name: str
    description: str
    omega: np.ndarray
    headings: np.ndarray
    mass: np.ndarray
    stiffness: np.ndarray
    added_mass: np.ndarray
    damping: np.ndarray
    excitation: np.ndarray
    particulars: dict = field(default_factory=dict)
    provenance: dict = field(default_factory=dict)
    bilge_keel_span_m: float = 0.0
    bilge_keel_length_m: float = 0.0
    extra_roll_damping: float = 0.0
    roll_amplitude: float = DEFAULT_ROLL_AMPLITUDE
    course_keeping: tuple | None = None

    def __post_init__(self) -> None:
        # copies: the vessel's tables are its own (read-only), not views of the caller's
        w = np.array(self.omega, float).reshape(-1)
        h = np.array(self.headings, float).reshape(-1)
        if w.size < 2 or not np.all(np.isfinite(w)) or w[0] <= 0 or np.any(np.diff(w) <= 0):
            raise InputError("vessel.omega", "must be >= 2 increasing frequencies > 0")
        if h.size < 1 or not np.all(np.isfinite(h)) or np.any(np.diff(h) <= 0) \
                or h[0] < 0 or h[-1] >= 2 * math.pi:
            raise InputError("vessel.headings", "must be increasing headings in [0, 2π)")
        shapes = {"mass": (6, 6), "stiffness": (6, 6), "added_mass": (w.size, 6, 6),
                  "damping": (w.size, 6, 6), "excitation": (6, w.size, h.size)}
        for fname, shape in shapes.items():
            a = np.array(getattr(self, fname), complex if fname == "excitation" else float)
            if a.shape != shape:
                raise InputError(f"vessel.{fname}", f"expected shape {shape}, got {a.shape}")
            if not np.all(np.isfinite(a)):
                raise InputError(f"vessel.{fname}", "must be finite")
            a.setflags(write=False)
            object.__setattr__(self, fname, a)
        for fname, a in (("omega", w), ("headings", h)):
            a.setflags(write=False)
            object.__setattr__(self, fname, a)
        for fname in ("bilge_keel_span_m", "bilge_keel_length_m", "extra_roll_damping",
                      "roll_amplitude"):
            v = check_scalar(f"vessel.{fname}", getattr(self, fname))
            if v < 0:
                raise InputError(f"vessel.{fname}", f"must be >= 0, got {v:g}")
            object.__setattr__(self, fname, v)
        if self.course_keeping is not None:
            try:
                period, ratio = self.course_keeping
            except (TypeError, ValueError):
                raise InputError("vessel.course_keeping", "must be (period_s, damping_ratio) "
                                                          "or None") from None
            period = check_scalar("vessel.course_keeping", period)
            ratio = check_scalar("vessel.course_keeping", ratio)
            if period <= 0 or ratio < 0:
                raise InputError("vessel.course_keeping",
                                 f"the closed-loop yaw period must be > 0 s and the damping "
                                 f"ratio >= 0, got ({period:g} s, {ratio:g})")
            object.__setattr__(self, "course_keeping", (period, ratio))
        if self.stiffness[3, 3] <= 0:
            raise InputError("vessel.stiffness", "the roll restoring C44 must be > 0 "
                                                 "(a negative GM capsizes)")
        object.__setattr__(self, "particulars", dict(self.particulars))
        object.__setattr__(self, "provenance", dict(self.provenance))
        form = None
        if all(k in self.particulars for k in FORM_KEYS):
            from .roll_damping import HullForm
            p = self.particulars
            form = HullForm(length=p["length_m"], beam=p["beam_m"], draught=p["draught_m"],
                            block_coefficient=p["block_coefficient"],
                            midship_coefficient=p["midship_coefficient"], og=p["og_m"],
                            bilge_keel_span=self.bilge_keel_span_m,
                            bilge_keel_length=self.bilge_keel_length_m,
                            density=self.provenance.get("rho", WATER_DENSITY))
        elif self.bilge_keel_span_m > 0:
            raise InputError("vessel.bilge_keel_span_m",
                             f"bilge keels need the hull particulars {', '.join(FORM_KEYS)}")
        object.__setattr__(self, "_form", form)

    # ------------------------------------------------------------------ roll
    def _coefficients(self, w) -> tuple[np.ndarray, np.ndarray]:
        """A(|ω|), B(|ω|), shapes (..., 6, 6): linear in ω, A held below the first
        frequency and B falling linearly to 0 at ω = 0; both held above the last."""
        grid = np.concatenate([[0.0], self.omega])
        a = np.concatenate([self.added_mass[:1], self.added_mass])
        b = np.concatenate([np.zeros((1, 6, 6)), self.damping])
        x = np.clip(np.abs(w), 0.0, grid[-1])
        i = np.clip(np.searchsorted(grid, x) - 1, 0, grid.size - 2)
        f = ((x - grid[i]) / (grid[i + 1] - grid[i]))[..., None, None]
        return (1 - f) * a[i] + f * a[i + 1], (1 - f) * b[i] + f * b[i + 1]

    @cached_property
    def _to_gravity(self) -> np.ndarray:
        """T with x_R = T x_G: the motions of the reference point R from those of the
        centre of gravity G (translations x_R = x_G + r × θ, r = G − R read from the mass
        matrix's coupling block −m [r]×)."""
        m = self.mass[0, 0]
        r = np.array([-self.mass[2, 4], -self.mass[0, 5], -self.mass[1, 3]]) / m
        t = np.eye(6)
        t[:3, 3:] = np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])
        return t

    def _roll_about_g(self, w: float) -> tuple[float, float]:
        """(inertia M44 + A44(ω), restoring C44) of a roll about G [kg·m², N·m/rad]."""
        t = self._to_gravity
        a, _ = self._coefficients(np.array(w))
        return (float((t.T @ (self.mass + a) @ t)[3, 3]),
                float((t.T @ self.stiffness @ t)[3, 3]))

    @cached_property
    def roll_natural_frequency(self) -> float:
        """ω_n [rad/s]: the fixed point of ω² = C44 / (M44 + A44(ω)) for a roll about the
        centre of gravity (the axis a free ship rolls about, sway following), uncoupled
        otherwise."""
        inertia, c44 = self._roll_about_g(math.sqrt(self.stiffness[3, 3] / self.mass[3, 3]))
        w = math.sqrt(c44 / inertia)
        for _ in range(200):
            inertia, c44 = self._roll_about_g(w)
            new = math.sqrt(c44 / inertia)
            if abs(new - w) < 1e-12 * w:
                break
            w = new
        return new

    @property
    def roll_period(self) -> float:
        """2π / ω_n [s]."""
        return 2 * math.pi / self.roll_natural_frequency

    def critical_roll_damping(self) -> float:
        """2√(C44 (M44 + A44(ω_n))) about the centre of gravity [N·m·s/rad]."""
        inertia, c44 = self._roll_about_g(self.roll_natural_frequency)
        return 2.0 * math.sqrt(c44 * inertia)

    def roll_damping_parts(self, speed: float = 0.0, amplitude: float | None = None) -> dict:
        """The viscous roll damping added to the potential flow's [N·m·s/rad]: Ikeda's
        components at ω_n (:func:`tacan_core.roll_damping.components`; none without the
        hull particulars) and ``extra``."""
        from . import roll_damping

        amp = self.roll_amplitude if amplitude is None else amplitude
        parts = {} if self._form is None else roll_damping.components(
            self._form, self.roll_natural_frequency, amp, speed)
        parts["extra"] = self.extra_roll_damping * self.critical_roll_damping()
        return parts

    def viscous_roll_damping(self, speed: float = 0.0) -> float:
        """Sum of :meth:`roll_damping_parts` [N·m·s/rad]."""
        return float(sum(self.roll_damping_parts(speed).values()))

    def roll_damping_ratio(self, speed: float = 0.0) -> dict[str, float]:
        """Fractions of critical at ω_n: ``potential`` (B44(ω_n)), ``viscous``, ``total``."""
        crit = self.critical_roll_damping()
        _, b = self._coefficients(np.array(self.roll_natural_frequency))
        t = self._to_gravity
        pot = float((t.T @ b @ t)[3, 3]) / crit
        visc = self.viscous_roll_damping(speed) / crit
        return {"potential": pot, "viscous": visc, "total": pot + visc}

    # ------------------------------------------------------------------ yaw
    @cached_property
    def course_keeping_gains(self) -> tuple[float, float]:
        """(K_p [N·m/rad], K_d [N·m·s/rad]) of :attr:`course_keeping`, (0, 0) without it.

        With ω_ψ = 2π / T_ψ and the yaw inertia I = M66 + A66(ω_ψ) about the reference
        point: K_p = I ω_ψ², K_d = max(0, 2 ζ_ψ √(K_p I) − B66(ω_ψ)), so that the yaw alone
        (sway, roll and pitch held) is an oscillator of period T_ψ and damping ratio ζ_ψ,
        the radiation damping B66 counted in it.
        """
        if self.course_keeping is None:
            return 0.0, 0.0
        period, ratio = self.course_keeping
        w = 2 * math.pi / period
        a, b = self._coefficients(np.array(w))
        inertia = float(self.mass[5, 5] + a[5, 5])
        kp = inertia * w ** 2
        kd = max(0.0, 2 * ratio * math.sqrt(kp * inertia) - float(b[5, 5]))
        return kp, kd

    # ------------------------------------------------------------------ response
    @property
    def max_speed(self) -> float:
        """The highest speed taken [m/s]: Froude number :data:`MAX_FROUDE` (20 m/s without
        a ``length_m`` particular)."""
        length = self.particulars.get("length_m")
        return MAX_FROUDE * math.sqrt(GRAVITY * length) if length else 20.0

    def check_speed(self, speed: float, field: str = "speed") -> float:
        speed = check_scalar(field, speed)
        top = self.max_speed
        if not 0.0 <= speed <= top:
            raise InputError(field, f"{speed:g} m/s is outside 0 to {top:.3g} m/s, the speeds "
                                    f"at which the zero-speed tables of {self.name!r} are used "
                                    f"(Froude number <= {MAX_FROUDE:g})")
        return speed

    def _excitation(self, omega, heading) -> np.ndarray:
        """F(ω, β), shape (6,) + shape: linear over frequency (the first row held below,
        zero above the last) and heading (periodic)."""
        w = self.omega
        wc = np.clip(omega, w[0], w[-1])
        i = np.clip(np.searchsorted(w, wc) - 1, 0, w.size - 2)
        fw = (wc - w[i]) / (w[i + 1] - w[i])
        h = np.append(self.headings, self.headings[0] + 2 * math.pi)
        table = np.concatenate([self.excitation, self.excitation[:, :, :1]], axis=2)
        hw = np.mod(heading - h[0], 2 * math.pi) + h[0]
        k = np.clip(np.searchsorted(h, hw, side="right") - 1, 0, h.size - 2)
        fh = (hw - h[k]) / (h[k + 1] - h[k])
        out = ((1 - fw) * (1 - fh) * table[:, i, k] + fw * (1 - fh) * table[:, i + 1, k]
               + (1 - fw) * fh * table[:, i, k + 1] + fw * fh * table[:, i + 1, k + 1])
        return np.where(omega > w[-1] * (1 + 1e-12), 0.0, out)

    def rao(self, omega, wave_heading, speed: float = 0.0) -> np.ndarray:
        """Complex RAOs, shape ``(6,) + broadcast(omega, wave_heading).shape``: the
        equation of motion at ω_e = ω − ω² U cos β / g, with the viscous roll damping at
        :attr:`roll_amplitude` and speed U, and under way (U > 0) the course keeping's K_p,
        K_d in C66, B66 (at rest a rudder has no force: none)."""
        speed = self.check_speed(speed)
        omega, heading = self._frequencies_and_headings(omega, wave_heading)
        shape = omega.shape
        w = omega.reshape(-1)
        b = heading.reshape(-1)
        we = w - w ** 2 * speed * np.cos(b) / GRAVITY
        force = self._excitation(w, b)                                 # (6, N)
        extra = np.zeros((6, 6))
        extra[3, 3] = self.viscous_roll_damping(speed)
        stiffness = np.array(self.stiffness)
        if speed > 0:  # a rudder steers only under way
            stiffness[5, 5] += self.course_keeping_gains[0]
            extra[5, 5] = self.course_keeping_gains[1]
        out = np.empty((6, w.size), complex)
        step = 65536
        for s0 in range(0, w.size, step):
            sl = slice(s0, s0 + step)
            wes = we[sl][:, None, None]
            a, bb = self._coefficients(we[sl])
            z = -wes ** 2 * (self.mass + a) + 1j * wes * (bb + extra) + stiffness
            out[:, sl] = np.linalg.solve(z, force[:, sl].T[..., None])[..., 0].T
        return out.reshape((6,) + shape)

    # ------------------------------------------------------------------ the sea state
    def for_sea(self, spectrum, wave_heading: float, speed: float = 0.0,
                spreading: float | None = None, tol: float = 1e-4,
                max_iterations: int = 100) -> "HullVessel":
        """This vessel with its viscous roll damping linearised for a sea state.

        The fixed point φ_a = 1.880 σ_φ̇(φ_a) / ω_n
        (:func:`tacan_core.roll_damping.equivalent_amplitude`), σ_φ̇² = ∫∫ ω_e² |H_roll|²
        S D dθ dω on 801 frequencies over 99.99 % of the spectrum's energy (91
        directions when short-crested), found from :attr:`roll_amplitude` by the secant
        method to |g(φ) − φ| <= ``tol`` g(φ). Returns ``self`` when there is nothing to
        linearise (no hull particulars, or a calm sea).
        """
        if self._form is None or spectrum.hs == 0:
            return self
        from .roll_damping import linearise_for_sea

        speed = self.check_speed(speed)
        return linearise_for_sea(self, spectrum, wave_heading, speed, spreading,
                                 self.roll_natural_frequency, tol, max_iterations)

    # ------------------------------------------------------------------ files
    def to_npz(self, path: str | Path) -> None:
        """Write the tables (no bilge keels, extra damping, amplitude or course keeping:
        those are the user's) as a ``.npz`` that :meth:`from_npz` reads without the ``hull`` extra."""
        np.savez_compressed(
            path, kind="hull", name=self.name, description=self.description, omega=self.omega,
            headings=self.headings, mass=self.mass, stiffness=self.stiffness,
            added_mass=self.added_mass, damping=self.damping, excitation=self.excitation,
            particulars_keys=np.array(list(self.particulars), dtype=str),
            particulars_values=np.array(list(self.particulars.values()), float),
            provenance_keys=np.array(list(self.provenance), dtype=str),
            provenance_values=np.array([str(v) for v in self.provenance.values()], dtype=str))

    @classmethod
    def from_npz(cls, path, **options) -> "HullVessel":
        """A vessel written by :meth:`to_npz`; ``options`` are the other fields
        (``bilge_keel_span_m``, ``extra_roll_damping``, ...)."""
        with np.load(path, allow_pickle=False) as z:
            if "kind" not in z or str(z["kind"]) != "hull":
                raise InputError("vessel", f"{Path(path).name} is not a hull table")
            prov = {}
            numbers = {"panels": int, "rho": float, "g": float}
            for k, v in zip(z["provenance_keys"], z["provenance_values"]):
                k, v = str(k), str(v)
                try:
                    prov[k] = numbers[k](float(v)) if k in numbers else v
                except ValueError:
                    prov[k] = v
            fields = dict(name=str(z["name"]), description=str(z["description"]),
                          omega=z["omega"], headings=z["headings"], mass=z["mass"],
                          stiffness=z["stiffness"], added_mass=z["added_mass"],
                          damping=z["damping"], excitation=z["excitation"],
                          particulars={str(k): float(v) for k, v in
                                       zip(z["particulars_keys"], z["particulars_values"])},
                          provenance=prov)
        fields.update(options)
        return cls(**fields)


def vessel_from_capytaine(dataset_or_path, name: str | None = None, *,
                          particulars: dict | None = None, description: str | None = None,
                          **options) -> HullVessel:
    """A :class:`HullVessel` from a dataset that Capytaine's solver filled, or its NetCDF
    file (``capytaine.export_dataset``; reading a file needs xarray, the ``hull`` extra).

    The dataset must hold ``added_mass``, ``radiation_damping``, ``excitation_force``
    (or ``diffraction_force`` and ``Froude_Krylov_force``), ``inertia_matrix`` and
    ``hydrostatic_stiffness`` for the six rigid-body degrees of freedom, one water
    density, deep water; axes and phases are converted by :func:`from_capytaine_axes`.
    ``particulars`` (see :data:`FORM_KEYS`) switch on the viscous roll damping;
    ``options`` are the other :class:`HullVessel` fields (bilge keels, extra damping).

    Raises :class:`InputError` (field ``vessel``) for a file that cannot be read or a
    dataset that lacks a part of the equation of motion.
    """
    if isinstance(dataset_or_path, (str, Path)):
        ds = _open_dataset(dataset_or_path)
        label = Path(dataset_or_path).name
        name = Path(dataset_or_path).stem if name is None else name
    else:
        ds = dataset_or_path
        label = "a Capytaine dataset"
        name = "capytaine" if name is None else name
    if not hasattr(ds, "variables") or not hasattr(ds, "coords"):
        raise InputError("vessel", f"expected an xarray Dataset or a NetCDF path, got "
                                   f"{type(dataset_or_path).__name__}")
    arrays = from_capytaine_axes(ds)
    attrs = dict(getattr(ds, "attrs", {}))
    provenance = {"source": label, "solver": "Capytaine",
                  "solver_version": str(attrs.get("capytaine_version", "unknown")),
                  "frequencies": f"{arrays['omega'].size} from {arrays['omega'][0]:.4g} to "
                                 f"{arrays['omega'][-1]:.4g} rad/s",
                  "headings_deg": " ".join(f"{math.degrees(h):g}" for h in arrays["headings"]),
                  "date": str(attrs.get("creation_of_dataset", "unknown"))}
    for key in ("panels", "hull"):
        if key in attrs:
            provenance[key] = attrs[key]
    if "rho" in ds.coords:
        provenance["rho"] = float(np.atleast_1d(ds.coords["rho"].values)[0])
    return HullVessel(name=name, description=description or f"Capytaine results ({label})",
                      particulars=dict(particulars or {}), provenance=provenance,
                      **arrays, **options)


def hull_from_mss(data: dict, name: str, description: str = "") -> HullVessel:
    """A :class:`HullVessel` from the zero-speed hydrodynamic coefficients of an MSS/ShipX
    ``vessel`` struct (as :func:`tacan_core.matfile.read_mat` reads it): ``MRB``, ``A``,
    ``B``, ``C`` [6, 6, frequency, speed] at the first speed, and ``forceRAO`` (amplitude
    and phase, ``amp · cos(ωt + phase)`` to the wave ``cos(ωt)``: the project's
    ``Re(F e^{iωt})``) at the first speed. MSS's axes are the project's
    (:func:`tacan_core.vessels.rao_from_mss`). The viscous roll damping is left out
    (``B`` is the potential part); heave and pitch need none.

    Raises :class:`InputError` (field ``vessel``) when a part is missing.
    """
    try:
        w = np.asarray(data["freqs"], float).reshape(-1)
        headings = np.asarray(data["headings"], float).reshape(-1)
        a, b, c = (np.asarray(data[k], float) for k in ("A", "B", "C"))
        mass = np.asarray(data["MRB"], float)
        fr = data["forceRAO"]
        force = np.array([np.asarray(fr["amp"][k], float).reshape(w.size, headings.size, -1)[..., 0]
                          * np.exp(1j * np.asarray(fr["phase"][k], float)
                                   .reshape(w.size, headings.size, -1)[..., 0]) for k in range(6)])
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise InputError("vessel", f"not an MSS vessel structure with hydrodynamic coefficients "
                                   f"({exc})") from None
    if a.ndim == 3:
        a, b, c = a[..., None], b[..., None], c[..., None]
    main = data.get("main", {})
    keys = {"length_m": "Lpp", "beam_m": "B", "draught_m": "T", "gm_m": "GM_T",
            "block_coefficient": "C_B"}
    particulars = {k: float(np.asarray(main[v]).reshape(-1)[0]) for k, v in keys.items()
                   if v in main}
    return HullVessel(name=name, description=description, omega=w, headings=headings,
                      mass=mass, stiffness=c[:, :, 0, 0], added_mass=np.moveaxis(a[..., 0], -1, 0),
                      damping=np.moveaxis(b[..., 0], -1, 0), excitation=force,
                      particulars=particulars,
                      provenance={"source": "MSS/ShipX vessel file (zero-speed coefficients)",
                                  "solver": "ShipX (strip theory)",
                                  "frequencies": f"{w.size} from {w[0]:.4g} to {w[-1]:.4g} rad/s",
                                  "headings_deg": f"{headings.size} from 0 to "
                                                  f"{math.degrees(headings[-1]):g}"})
