"""Frames, units and conversions, in one place.

World frame: ENU (z up), gravity ``-GRAVITY * E3``. Base frame: FLU at the quadrotor centre of mass;
``R`` maps base to world. Generalised velocity (paper): ``nu = [pdot_B (world); omega_B (base); qdot]``.
Quaternions are stored w-first (MuJoCo order) everywhere outside Pinocchio calls.
All quantities SI (m, s, kg, N, rad).
"""

from __future__ import annotations

import functools
import math

import numpy as np
from numpy.typing import ArrayLike, NDArray

GRAVITY: float = 9.81
"""Gravitational acceleration [m/s^2] (9.81 as the paper's MATLAB sensor models)."""



def constant(array: np.ndarray) -> np.ndarray:
    """``array`` made read-only: a module constant that an in-place operation cannot change for everyone."""
    array.flags.writeable = False
    return array


E1 = constant(np.array([1.0, 0.0, 0.0]))
E2 = constant(np.array([0.0, 1.0, 0.0]))
E3 = constant(np.array([0.0, 0.0, 1.0]))
_I3 = constant(np.eye(3))
_I3.setflags(write=False)

Vector = NDArray[np.float64]
Matrix = NDArray[np.float64]

BASE_LINEAR = slice(0, 3)
"""nu[BASE_LINEAR] = pdot_B, the base's linear velocity in the world frame [m/s] (also the world force in u)."""
BASE_ANGULAR = slice(3, 6)
"""nu[BASE_ANGULAR] = omega_B, the base's angular velocity in the base frame [rad/s] (also the base torque in u)."""
BASE = slice(0, 6)
"""The six base coordinates of nu (and of u)."""
JOINTS = slice(6, None)
"""nu[JOINTS] = qdot, the joint rates [rad/s] (also the joint torques in u)."""


def selector(nv: int, block: slice) -> Matrix:
    """The rows of the identity (nv x nv) that select one block of nu or u, e.g. ``selector(nv, JOINTS)``
    (read-only, one array per nv and block)."""
    return _selector(nv, block.start, block.stop)


@functools.lru_cache(maxsize=None)
def _selector(nv: int, start: int | None, stop: int | None) -> Matrix:
    rows = np.arange(nv)[start:stop]
    s = np.zeros((rows.size, nv))
    s[np.arange(rows.size), rows] = 1.0
    s.setflags(write=False)
    return s


def skew(a: ArrayLike) -> Matrix:
    """S(a) with S(a) b = a x b."""
    x, y, z = np.asarray(a, dtype=float).tolist()
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def vee(s: ArrayLike) -> Vector:
    """Inverse of :func:`skew` (uses the skew part of ``s``)."""
    m = np.asarray(s, dtype=float)
    return 0.5 * np.array([m[2, 1] - m[1, 2], m[0, 2] - m[2, 0], m[1, 0] - m[0, 1]])


def so3_exp(w: ArrayLike) -> Matrix:
    """Rodrigues' formula Exp(w) = I + sin|w|/|w| S(w) + (1 - cos|w|)/|w|^2 S(w)^2."""
    w = np.asarray(w, dtype=float)
    theta = math.sqrt(w.dot(w))
    s = skew(w)
    if theta < 1e-8:
        return _I3 + s + 0.5 * s @ s
    return _I3 + np.sin(theta) / theta * s + (1.0 - np.cos(theta)) / theta**2 * s @ s


def so3_log(r: ArrayLike) -> Vector:
    """Rotation vector w with Exp(w) = r (|w| <= pi); ``r`` of shape (3, 3), or (N, 3, 3) for N vectors."""
    r = np.asarray(r, dtype=float)
    if r.ndim == 3:
        cos_t = np.clip(0.5 * (np.trace(r, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
        theta = np.arccos(cos_t)
        skew_part = np.stack([r[:, 2, 1] - r[:, 1, 2], r[:, 0, 2] - r[:, 2, 0], r[:, 1, 0] - r[:, 0, 1]], axis=1)
        scale = np.where(theta < 1e-8, 0.5, theta / (2.0 * np.sin(np.maximum(theta, 1e-8))))
        w = scale[:, None] * skew_part
        for i in np.flatnonzero(np.pi - theta < 1e-6):  # near pi the skew part vanishes: one at a time
            w[i] = so3_log(r[i])
        return w
    cos_t = np.clip(0.5 * (np.trace(r) - 1.0), -1.0, 1.0)
    theta = float(np.arccos(cos_t))
    if theta < 1e-8:
        return vee(r)
    if np.pi - theta < 1e-6:
        # Near pi: axis from the symmetric part.
        b = 0.5 * (r + np.eye(3))
        axis = b[np.argmax(np.diag(b))]
        axis = axis / np.linalg.norm(axis)
        return theta * axis
    return theta / (2.0 * np.sin(theta)) * np.array(
        [r[2, 1] - r[1, 2], r[0, 2] - r[2, 0], r[1, 0] - r[0, 1]]
    )


def quat_wxyz_to_matrix(q: ArrayLike) -> Matrix:
    """Rotation matrix of a unit quaternion stored w-first (MuJoCo order)."""
    q = np.asarray(q, dtype=float)
    w, x, y, z = (q / math.sqrt(q.dot(q))).tolist()
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def matrix_to_quat_wxyz(r: ArrayLike) -> Vector:
    """Unit quaternion (w-first, w >= 0) of a rotation matrix (Shepperd's method)."""
    (m00, m01, m02), (m10, m11, m12), (m20, m21, m22) = np.asarray(r, dtype=float).tolist()
    tr = m00 + m11 + m22
    if tr > 0.0:
        s = 2.0 * math.sqrt(tr + 1.0)
        q = np.array([0.25 * s, (m21 - m12) / s, (m02 - m20) / s, (m10 - m01) / s])
    elif m00 > m11 and m00 > m22:
        s = 2.0 * math.sqrt(1.0 + m00 - m11 - m22)
        q = np.array([(m21 - m12) / s, 0.25 * s, (m01 + m10) / s, (m02 + m20) / s])
    elif m11 > m22:
        s = 2.0 * math.sqrt(1.0 + m11 - m00 - m22)
        q = np.array([(m02 - m20) / s, (m01 + m10) / s, 0.25 * s, (m12 + m21) / s])
    else:
        s = 2.0 * math.sqrt(1.0 + m22 - m00 - m11)
        q = np.array([(m10 - m01) / s, (m02 + m20) / s, (m12 + m21) / s, 0.25 * s])
    q /= math.sqrt(q.dot(q))
    return q if q[0] >= 0.0 else -q


def quat_wxyz_to_xyzw(q: ArrayLike) -> Vector:
    """MuJoCo (w-first) to Pinocchio (x-y-z-w) quaternion order."""
    q = np.asarray(q, dtype=float)
    return np.array([q[1], q[2], q[3], q[0]])


def rpy_to_matrix(rpy: ArrayLike) -> Matrix:
    """URDF roll-pitch-yaw (fixed axes x, y, z): R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = np.asarray(rpy, dtype=float)
    cr, sr, cp, sp, cy, sy = np.cos(r), np.sin(r), np.cos(p), np.sin(p), np.cos(y), np.sin(y)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def yaw_of(r: ArrayLike) -> float:
    """Yaw angle [rad] of a base-to-world rotation (ZYX convention), in (-pi, pi]."""
    m = np.asarray(r, dtype=float)
    return float(np.arctan2(m[1, 0], m[0, 0]))


def rot_z(angle: float) -> Matrix:
    """Rotation about world z by ``angle`` [rad]."""
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def wrap_angle(a: ArrayLike) -> NDArray[np.float64]:
    """Wrap angles [rad] to (-pi, pi]."""
    a = np.asarray(a, dtype=float)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def velocity_transform(r: ArrayLike, n_joints: int, out: Matrix | None = None) -> Matrix:
    """T = blkdiag(R, I3, I_n) with nu = T v_pin (docs/model.md#velocity-transform).

    Pinocchio's free-flyer velocity is v_pin = [R^T pdot (base); omega_B (base); qdot]; the paper's is
    nu = [pdot (world); omega_B (base); qdot]. ``out``: the array an earlier call returned, for the same
    ``n_joints``; only its R block is rewritten.
    """
    t = np.eye(6 + n_joints) if out is None else out
    t[0:3, 0:3] = r
    return t


def velocity_transform_rate(r: ArrayLike, omega_body: ArrayLike, n_joints: int, out: Matrix | None = None) -> Matrix:
    """Tdot = blkdiag(R S(omega_B), 0, 0) (docs/model.md#velocity-transform); ``out`` as in
    :func:`velocity_transform`."""
    td = np.zeros((6 + n_joints, 6 + n_joints)) if out is None else out
    td[0:3, 0:3] = np.asarray(r, dtype=float) @ skew(omega_body)
    return td
