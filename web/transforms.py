"""Pure functions: a tacan_core state and solution -> the scene's node poses.

No kinematics of its own lives here. Every angle and position comes from
``tacan_core`` (``ship_state``, ``solve``, ``Target.at``); this module only turns
the core's *passive* rotation angles into viser node orientations.

Conventions
-----------
tacan_core's matrices are passive (coordinate transforms)::

    Rx(a) = [[1,0,0],[0,c,s],[0,-s,c]]
    Ry(a) = [[c,0,-s],[0,1,0],[s,0,c]]
    Rz(a) = [[c,s,0],[-s,c,0],[0,0,1]]

    heading <- geographic : C  = Rz(K)
    ship    <- heading    : T1 = Rx(phi) Ry(theta) Rz(psi)
    antenna <- ship       : T  = Ry(beta) Rx(gamma) Rz(alpha)

A viser node's ``wxyz`` is the *active* rotation that maps the node's own
(child) coordinates into its parent's coordinates, ``v_parent = R v_child``.
For a passive matrix M with ``v_child = M v_parent`` that is ``R = M^T``.
So the node chain and its orientations are::

    /heading   position h,  R = Rz(K)^T              (NED world <- heading frame)
    /ship      position 0,  R = (Rx Ry Rz)^T = T1^T  (heading <- ship)
    /platform  position r,  R = I                    (ship <- platform; r = mast vector)
    /azimuth   position 0,  R = Rz(alpha)^T          (outer ring, about the deck normal)
    /cross     position 0,  R = Rx(gamma)^T          (cross-level ring)
    /elevation position 0,  R = Ry(beta)^T           (elevation yoke)
    /antenna   position 0,  R = I                    (boresight = the node's +x)

The world transform of the antenna node is then
``Rz(K)^T T1^T Rz(alpha)^T Rx(gamma)^T Ry(beta)^T = C^T T1^T T^T``, which maps the
antenna's x axis onto the boresight in NED, and the platform node's world
position is ``h + C^T T1^T r``: the true platform centre.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

IDENTITY_WXYZ = np.array([1.0, 0.0, 0.0, 0.0])


# --- quaternions (scalar first, as viser wants) ------------------------------------

def axis_angle_wxyz(axis: int, angle: float) -> np.ndarray:
    """Active rotation by ``angle`` about coordinate axis ``axis`` (0=x, 1=y, 2=z)."""
    q = np.zeros(4)
    q[0] = math.cos(angle / 2.0)
    q[1 + axis] = math.sin(angle / 2.0)
    return q


def passive_wxyz(axis: int, angle: float) -> np.ndarray:
    """The viser orientation (child -> parent) of a frame turned passively by
    ``angle`` about ``axis``: the transpose of the passive matrix, i.e. the
    active rotation by ``+angle``."""
    # R_passive(a)^T == R_active(a): e.g. Rz(a)^T = [[c,-s,0],[s,c,0],[0,0,1]].
    return axis_angle_wxyz(axis, angle)


def quat_multiply(q1: np.ndarray, q2: np.ndarray) -> np.ndarray:
    w1, x1, y1, z1 = q1
    w2, x2, y2, z2 = q2
    return np.array([
        w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2,
        w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2,
        w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
        w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2,
    ])


def wxyz_to_matrix(q: np.ndarray) -> np.ndarray:
    """Active rotation matrix of a unit quaternion (w, x, y, z)."""
    w, x, y, z = np.asarray(q, dtype=float) / np.linalg.norm(q)
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
        [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
        [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_wxyz(m: np.ndarray) -> np.ndarray:
    """Unit quaternion (w >= 0) of an active rotation matrix (Shepperd's method)."""
    m = np.asarray(m, dtype=float)
    tr = m[0, 0] + m[1, 1] + m[2, 2]
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = np.array([0.25 * s, (m[2, 1] - m[1, 2]) / s, (m[0, 2] - m[2, 0]) / s, (m[1, 0] - m[0, 1]) / s])
    elif m[0, 0] > m[1, 1] and m[0, 0] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[0, 0] - m[1, 1] - m[2, 2])
        q = np.array([(m[2, 1] - m[1, 2]) / s, 0.25 * s, (m[0, 1] + m[1, 0]) / s, (m[0, 2] + m[2, 0]) / s])
    elif m[1, 1] > m[2, 2]:
        s = 2.0 * math.sqrt(1.0 + m[1, 1] - m[0, 0] - m[2, 2])
        q = np.array([(m[0, 2] - m[2, 0]) / s, (m[0, 1] + m[1, 0]) / s, 0.25 * s, (m[1, 2] + m[2, 1]) / s])
    else:
        s = 2.0 * math.sqrt(1.0 + m[2, 2] - m[0, 0] - m[1, 1])
        q = np.array([(m[1, 0] - m[0, 1]) / s, (m[0, 2] + m[2, 0]) / s, (m[1, 2] + m[2, 1]) / s, 0.25 * s])
    q /= np.linalg.norm(q)
    return -q if q[0] < 0 else q


def rotation_to_wxyz(passive: np.ndarray) -> np.ndarray:
    """viser orientation of a frame given the passive matrix (child <- parent)."""
    return matrix_to_wxyz(np.asarray(passive).T)


# --- the mast ----------------------------------------------------------------------

def mast_vector(mast) -> np.ndarray:
    """Platform centre f in ship coordinates, r = (S cos P, -S sin P, -H): the core's
    ``Mast.lever_arm`` as an array."""
    return np.array(mast.lever_arm, dtype=float)


# --- poses -------------------------------------------------------------------------

@dataclass(frozen=True)
class Pose:
    """A node's pose relative to its parent: ``v_parent = R(wxyz) v_child + position``."""

    position: np.ndarray
    wxyz: np.ndarray

    def matrix(self) -> np.ndarray:
        """4x4 homogeneous transform child -> parent."""
        out = np.eye(4)
        out[:3, :3] = wxyz_to_matrix(self.wxyz)
        out[:3, 3] = self.position
        return out


#: The node chain from the world down to the antenna, in order.
CHAIN = ("heading", "ship", "platform", "azimuth", "cross_level", "elevation", "antenna")


@dataclass(frozen=True)
class ScenePoses:
    """Everything the scene sets for one state, in the viser conventions."""

    heading: Pose      # world <- heading frame (at h, turned by K)
    ship: Pose         # heading <- ship (roll, pitch, yaw)
    platform: Pose     # ship <- platform (at the mast top r, parallel to the ship)
    azimuth: Pose      # platform <- azimuth ring (alpha about z)
    cross_level: Pose  # azimuth <- cross-level ring (gamma about x)
    elevation: Pose    # cross-level <- elevation yoke (beta about y)
    antenna: Pose      # elevation <- antenna (identity: boresight is +x)
    platform_centre: np.ndarray  # true f in NED (from the solution)
    target: np.ndarray           # target position in NED
    boresight: np.ndarray        # unit, NED (from the solution)
    line_of_sight: np.ndarray    # unit, NED (from the solution)
    range: float
    alpha: float
    gamma: float
    beta: float
    azimuth_command: float       # Psi_k
    elevation_command: float     # beta_k
    pointing_error: float
    zenith: bool
    gimbal_lock: bool

    def chain(self) -> tuple[Pose, ...]:
        return tuple(getattr(self, name) for name in CHAIN)


def _scalar(x) -> float:
    return float(np.asarray(x, dtype=float).reshape(()))


def scene_poses(mast, ship, solution, target) -> ScenePoses:
    """Node poses for a scalar ``ShipState`` ``ship`` and its ``Solution``.

    ``target`` is the target's NED position at the same instant (``Target.at(t)``).
    """
    h = np.asarray(ship.position, dtype=float).reshape(3)
    heading = _scalar(ship.heading)
    roll, pitch, yaw = _scalar(ship.roll), _scalar(ship.pitch), _scalar(ship.yaw)

    # heading frame: C = Rz(K)  ->  R = Rz(K)^T (active +K about z)
    q_heading = passive_wxyz(2, heading)
    # ship frame: T1 = Rx(phi) Ry(theta) Rz(psi)  ->  R = T1^T = Rz(psi)^T Ry(theta)^T Rx(phi)^T
    q_ship = quat_multiply(quat_multiply(passive_wxyz(2, yaw), passive_wxyz(1, pitch)), passive_wxyz(0, roll))
    alpha, gamma, beta = _scalar(solution.alpha), _scalar(solution.gamma), _scalar(solution.beta)

    flags = solution.flags
    return ScenePoses(
        heading=Pose(h, q_heading),
        ship=Pose(np.zeros(3), q_ship),
        platform=Pose(mast_vector(mast), IDENTITY_WXYZ.copy()),
        azimuth=Pose(np.zeros(3), passive_wxyz(2, alpha)),
        cross_level=Pose(np.zeros(3), passive_wxyz(0, gamma)),
        elevation=Pose(np.zeros(3), passive_wxyz(1, beta)),
        antenna=Pose(np.zeros(3), IDENTITY_WXYZ.copy()),
        platform_centre=np.asarray(solution.true_platform_centre, dtype=float).reshape(3),
        target=np.asarray(target, dtype=float).reshape(3),
        boresight=np.asarray(solution.boresight, dtype=float).reshape(3),
        line_of_sight=np.asarray(solution.line_of_sight, dtype=float).reshape(3),
        range=_scalar(solution.range),
        alpha=alpha,
        gamma=gamma,
        beta=beta,
        azimuth_command=_scalar(solution.azimuth),
        elevation_command=_scalar(solution.elevation),
        pointing_error=_scalar(solution.pointing_error),
        zenith=bool(np.asarray(flags.zenith).reshape(())),
        gimbal_lock=bool(np.asarray(flags.gimbal_lock).reshape(())),
    )


def compose(poses) -> np.ndarray:
    """World transform (4x4) of the last node of a chain of poses."""
    out = np.eye(4)
    for pose in poses:
        out = out @ pose.matrix()
    return out


def world_transform(poses: ScenePoses, node: str) -> np.ndarray:
    """World transform (4x4, child -> NED world) of one node of the chain."""
    idx = CHAIN.index(node)
    return compose(poses.chain()[: idx + 1])
