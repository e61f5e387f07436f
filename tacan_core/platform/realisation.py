"""The realisation stage: the achieved gimbal angles on the *true* ship, measured against
the *true* line of sight.

For each sample the achieved α, γ, β are put on the true attitude and heading
(``solver.realised``, the same functions ``solve`` measures its own command with),
giving the pointing error (angle between the realised boresight and the true line of
sight from the true platform centre) and the twist error: the rotation of the antenna
about its boresight away from the ideal antenna frame, defined in docs/conventions.md
("Twist error").

:func:`realise_sample` (``kinematics/antenna.py``) composes those functions once;
:func:`realise` runs it in one numba pass over the samples (``_kernels.realise_run``, the
functions compiled with the numba math namespace: no (N,)-sized temporaries), as
``solve``'s array path does (``solver._solve_run``). The kernel agrees with numpy's
evaluation of the same functions to rounding (a few ulp: the kernel's ``hypot`` is a
square root where nothing can overflow); ``tests/test_realisation.py`` checks the
kernel against 3x3 matrix products and scipy's swing-twist decomposition.

What it cannot do: the antenna is a rigid frame at the platform centre (no structural
bending of the mast or the gimbal, no encoder or alignment errors between the gimbal
axes, no beam squint); the line of sight is a straight line (no refraction, flat earth).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..kinematics.antenna import realise_sample, twist_angle
from ..kinematics.geometry import Mast, ShipState

__all__ = ["Realisation", "realise", "realise_sample", "twist_angle"]


@dataclass(frozen=True)
class Realisation:
    """What the realisation stage measures, N samples.

    Attributes
    ----------
    pointing_error : (N,) [rad]
    twist_error : (N,) [rad], in (−π, π]
    boresight, line_of_sight : (M, 3) unit vectors [NED]
    true_platform_centre : (M, 3) [m, NED]
    range : (M,) [m] from the true platform centre to the target

    M = N, or ceil(N / k) of every k-th sample (:func:`realise`'s ``output_every``).
    """

    pointing_error: np.ndarray
    twist_error: np.ndarray
    boresight: np.ndarray
    line_of_sight: np.ndarray
    true_platform_centre: np.ndarray
    range: np.ndarray


def realise(mast: Mast, ship: ShipState, target: np.ndarray, angles: np.ndarray,
            output_every: int = 1) -> Realisation:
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
    output_every : int
        k >= 1: ``boresight``, ``line_of_sight``, ``true_platform_centre`` and ``range``
        are of the samples 0, k, 2k, .. only (M = ceil(N / k) of them: the output samples
        of a run evaluated k times an output sample), so that they are neither stored nor
        allocated for the others; the errors are of every sample. The values are the same
        as with k = 1.

    Returns
    -------
    Realisation
        ``pointing_error``, ``twist_error`` (N,); the others (M, ...).
    """
    from ._kernels import realise_run

    n = angles.shape[0]
    if isinstance(output_every, bool) or not isinstance(output_every, (int, np.integer)) \
            or output_every < 1:
        raise InputError("output_every", f"expected a whole number >= 1, got {output_every!r}")
    every = int(output_every)
    kept = -(-n // every)
    err, twist, rng = np.empty(n), np.empty(n), np.empty(kept)
    # (3, M) buffers, written a component at a time; returned as (M, 3) views
    bore, los, f_true = np.empty((3, kept)), np.empty((3, kept)), np.empty((3, kept))
    realise_run(tuple(float(v) for v in mast.lever_arm), _full(ship.position, (n, 3)),
                *(_full(getattr(ship, a), (n,)) for a in ("heading", "roll", "pitch", "yaw")),
                _full(target, (n, 3)), _full(angles, (n, 3)), err, twist, rng, bore, los, f_true,
                every)
    return Realisation(pointing_error=err, twist_error=twist, boresight=bore.T,
                       line_of_sight=los.T, true_platform_centre=f_true.T, range=rng)


def _full(x, shape) -> np.ndarray:
    """``x`` as a float array of ``shape`` (itself when it is one already, any layout)."""
    a = np.asarray(x, dtype=float)
    return a if a.shape == shape and a.flags.writeable else np.array(np.broadcast_to(a, shape))
