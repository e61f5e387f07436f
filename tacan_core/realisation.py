"""The realisation stage: the achieved gimbal angles on the *true* ship, measured against
the *true* line of sight.

For each sample the achieved α, γ, β are put on the true attitude and heading
(``solver.realised``, the same functions ``solve`` measures its own command with),
giving the pointing error (angle between the realised boresight and the true line of
sight from the true platform centre) and the twist error: the rotation of the antenna
about its boresight away from the ideal antenna frame, defined in docs/conventions.md
("Twist error").

:func:`realise_sample` composes those functions once; :func:`realise` runs it in one
numba pass over the samples (``_kernels.realise_run``, the functions compiled with the
numba math namespace: no (N,)-sized temporaries), where ``solve`` evaluates the same
functions with numpy. The two agree to rounding (a few ulp: the kernel's ``hypot`` is a
square root where nothing can overflow); ``tests/test_realisation.py`` checks the
kernel against 3x3 matrix products and scipy's swing-twist decomposition.

What it cannot do: the antenna is a rigid frame at the platform centre (no structural
bending of the mast or the gimbal, no encoder or alignment errors between the gimbal
axes, no beam squint); the line of sight is a straight line (no refraction, flat earth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import exact
from .geometry import Mast, ShipState
from .solver import realised, true_geometry

__all__ = ["Realisation", "realise", "realise_sample", "twist_angle"]


@dataclass(frozen=True)
class Realisation:
    """What the realisation stage measures, N samples.

    Attributes
    ----------
    pointing_error : (N,) [rad]
    twist_error : (N,) [rad], in (−π, π]
    boresight, line_of_sight : (N, 3) unit vectors [NED]
    true_platform_centre : (N, 3) [m, NED]
    range : (N,) [m] from the true platform centre to the target
    """

    pointing_error: np.ndarray
    twist_error: np.ndarray
    boresight: np.ndarray
    line_of_sight: np.ndarray
    true_platform_centre: np.ndarray
    range: np.ndarray


def twist_angle(xp, boresight, cross_axis, los, rng):
    """Twist [rad] of an antenna frame about its boresight (docs/conventions.md).

    ``boresight`` and ``cross_axis`` are the antenna's unit x and y axes, ``los`` the line
    of sight of length ``rng``, all in heading axes. The antenna is first turned by the
    smallest rotation that takes its boresight b onto the line of sight l̂; that rotation
    maps v to v − ((b + l̂)·v) (b + l̂) / (1 + b·l̂) + 2 (b·v) l̂, so the cross axis y (⟂ b)
    becomes y' = y − (y·l̂) (b + l̂) / (1 + b·l̂). The twist is the angle from the ideal
    cross axis y_d = (−l̂y, l̂x, 0) / |(l̂x, l̂y)| (horizontal; (0, 1, 0) at the zenith) to y',
    positive right-handed about l̂: atan2(y'·z_d, y'·y_d), z_d = l̂ × y_d, where
    y'·w = y·w − (y·l̂)(b·w) / (1 + b·l̂) for w ⟂ l̂. Undefined where b = −l̂ (then the
    correction term is dropped).
    """
    bx, by, bz = boresight
    yx, yy, yz = cross_axis
    inv = 1.0 / rng
    lx, ly, lz = los[0] * inv, los[1] * inv, los[2] * inv
    opc = 1.0 + bx * lx + by * ly + bz * lz
    p = xp.where(opc > 1e-12, (yx * lx + yy * ly + yz * lz) / xp.where(opc > 1e-12, opc, 1.0),
                 0.0)
    horiz = xp.hypot(lx, ly)
    zen = horiz <= exact.ZENITH_TOLERANCE
    ih = 1.0 / xp.where(zen, 1.0, horiz)
    dx, dy = xp.where(zen, 0.0, -ly * ih), xp.where(zen, 1.0, lx * ih)
    zx, zy, zz = -lz * dy, lz * dx, lx * dy - ly * dx        # z_d = l̂ × y_d
    along = yx * dx + yy * dy - p * (bx * dx + by * dy)
    across = yx * zx + yy * zy + yz * zz - p * (bx * zx + by * zy + bz * zz)
    return xp.atan2(across, along)


def realise_sample(xp, mast, h, heading, att, target, alpha, gamma, beta):
    """The realisation of one sample (or of arrays, with ``xp = ARRAY``), composed of the
    solver's own functions.

    ``mast`` is anything with a ``lever_arm`` (3-tuple, ship axes [m]); ``h``, ``target``
    3-tuples [m, NED], ``heading`` K and ``att`` (φ, θ, ψ) [rad] of the true ship; α, γ, β
    the achieved gimbal angles [rad]. Returns ``(pointing_error, twist_error, range,
    boresight, line_of_sight, true_platform_centre)`` (vectors as 3-tuples, NED).
    :func:`realise` runs it per sample in the numba kernel ``_kernels.realise_run``.
    """
    t1 = exact.attitude_elements(exact.attitude_trig(xp, att[0], att[1], att[2]))
    ck, sk, r_true, los_true = true_geometry(xp, mast, h, heading, t1, target)
    rng = xp.hypot(xp.hypot(los_true[0], los_true[1]), los_true[2])
    trig = exact.gimbal_trig(xp, alpha, gamma, beta)
    error, f_true, b_head, bore, los = realised(xp, h, ck, sk, t1, r_true, los_true, rng,
                                                alpha, gamma, beta, trig)
    cross = exact.ship_to_heading(t1, exact.cross_axis_in_ship(xp, alpha, gamma, trig))
    return error, twist_angle(xp, b_head, cross, los_true, rng), rng, bore, los, f_true


def realise(mast: Mast, ship: ShipState, target: np.ndarray, angles: np.ndarray) -> Realisation:
    """Measure achieved angles on the true ship.

    One pass of a numba kernel over the samples (:func:`realise_sample` per sample: no
    (N,)-sized temporaries); ``tacan_core.servo.warm_up`` compiles it.

    Parameters
    ----------
    mast : Mast
    ship : ShipState
        The true ship, N samples (position (N, 3), angles (N,)) [m, rad].
    target : (N, 3) [m, NED]
    angles : (N, 3)
        Achieved α, γ, β [rad].

    Returns
    -------
    Realisation
    """
    from ._kernels import realise_run

    n = angles.shape[0]
    err, twist, rng = np.empty(n), np.empty(n), np.empty(n)
    # (3, N) buffers, written a component at a time; returned as (N, 3) views
    bore, los, f_true = np.empty((3, n)), np.empty((3, n)), np.empty((3, n))
    realise_run(tuple(float(v) for v in mast.lever_arm), _full(ship.position, (n, 3)),
                *(_full(getattr(ship, a), (n,)) for a in ("heading", "roll", "pitch", "yaw")),
                _full(target, (n, 3)), _full(angles, (n, 3)), err, twist, rng, bore, los, f_true)
    return Realisation(pointing_error=err, twist_error=twist, boresight=bore.T,
                       line_of_sight=los.T, true_platform_centre=f_true.T, range=rng)


def _full(x, shape) -> np.ndarray:
    """``x`` as a float array of ``shape`` (itself when it is one already, any layout)."""
    a = np.asarray(x, dtype=float)
    return a if a.shape == shape and a.flags.writeable else np.array(np.broadcast_to(a, shape))
