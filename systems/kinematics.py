"""Kinematics of the heavy-duty long manipulator (paper section 2.1, ERRATA K, I, J).

Plain numpy, SI units (m, rad). The joint vector is the paper's q = [q1 .. q6]
(P R R P P R: lift, luff, slew, telescope stage 1, telescope stage 2, wrist) and
equals the DH variables of Table 1 read as ERRATA K1 (reading R1).

Frames
------
``flange``  DH frame {6}: equation (1) exactly.
``tool``    frame T: ``flange`` * TransX(a6) * RotZ(-90 deg) (ERRATA K2).

Task coordinates used by the controllers (ERRATA J1-J4)
-------------------------------------------------------
The arm has five pose degrees of freedom: every reachable orientation is
``RotX(q2) @ M(q3 + q6)`` (ERRATA I6), so the orientation is described exactly by
two angles, theta_x = q2 (rotation about base x) and theta_a = q3 + q6 (rotation
about the tool axis a).  The sixth coordinate is the telescope split
sigma = (q4 - q4_home) - (q5 - q5_home), which no end-effector quantity observes.
``task_coordinates(q)`` returns y = [p_x, p_y, p_z, theta_x, theta_a, sigma]; its
Jacobian ``task_jacobian(q)`` is square and invertible everywhere in the joint
ranges, so the controllers solve with it and never invert the singular J^T J of
the 6x6 geometric Jacobian (ERRATA J2).
"""
from __future__ import annotations

import math

import numpy as np

from heavyarm.systems.geometry import (A0, A4, A6, D2, JOINT_IS_PRISMATIC, JOINT_NAMES,  # noqa: F401 (Table 1,
                                      Q_HOME, Q_LOWER, Q_UPPER)                        # kinematics' names)

# Modified DH rows (Craig): alpha_{i-1}, a_{i-1}, d_i, theta_i.  None marks the joint variable.
DH_TABLE = (
    (0.0, A0, None, np.pi / 2),
    (np.pi / 2, 0.0, D2, None),
    (np.pi / 2, 0.0, 0.0, None),
    (np.pi / 2, 0.0, None, 0.0),
    (0.0, A4, None, 0.0),
    (-np.pi / 2, 0.0, 0.0, None),
)
TOOL_ROW = (0.0, A6, 0.0, -np.pi / 2)
FRAMES = ("flange", "tool")

# Equal-increment telescope split (ERRATA K5) and the reachable q45 = q4 + q5 it allows (ERRATA I3).
Q45_HOME = Q_HOME[3] + Q_HOME[4]
_STROKE4 = Q_UPPER[3] - Q_LOWER[3]
_STROKE5 = Q_UPPER[4] - Q_LOWER[4]


class UnreachablePoseError(ValueError):
    """The pose cannot be reached by the arm: the message names the failed condition."""


def _check_frame(frame: str) -> None:
    if frame not in FRAMES:
        raise ValueError(f"frame must be one of {FRAMES}, got {frame!r}")


def _rotx(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1.0]])


def _rotz(a: float) -> np.ndarray:
    c, s = np.cos(a), np.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1.0]])


def _trans(x: float, y: float, z: float) -> np.ndarray:
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def dh_link_transform(alpha: float, a: float, d: float, theta: float) -> np.ndarray:
    """Craig's modified DH link transform RotX(alpha) TransX(a) RotZ(theta) TransZ(d)."""
    return _rotx(alpha) @ _trans(a, 0, 0) @ _rotz(theta) @ _trans(0, 0, d)


def tool_offset() -> np.ndarray:
    """Pose of frame T in frame {6}: the tool row of Table 1."""
    return dh_link_transform(*TOOL_ROW)


def dh_chain(q, frame: str = "flange") -> list[np.ndarray]:
    """Poses of DH frames {1}..{6} (and T when frame="tool") in the base frame, from Table 1."""
    _check_frame(frame)
    q = np.asarray(q, dtype=float)
    T = np.eye(4)
    out = []
    for i, (alpha, a, d, theta) in enumerate(DH_TABLE):
        d = q[i] if d is None else d
        theta = q[i] if theta is None else theta
        T = T @ dh_link_transform(alpha, a, d, theta)
        out.append(T)
    if frame == "tool":
        out.append(T @ tool_offset())
    return out


def forward_kinematics_dh(q, frame: str = "flange") -> np.ndarray:
    """The pose by composing Table 1's modified-DH rows (4x4 homogeneous transform)."""
    return dh_chain(q, frame)[-1]


def forward_kinematics(q, frame: str = "flange") -> np.ndarray:
    """Closed form of equation (1) (flange) and ERRATA K2 (tool): 4x4 transform in the base frame."""
    _check_frame(frame)
    q1, q2, q3, q4, q5, q6 = np.asarray(q, dtype=float)
    q45, q36 = q4 + q5, q3 + q6
    s2, c2, s3, c3 = np.sin(q2), np.cos(q2), np.sin(q3), np.cos(q3)
    s36, c36 = np.sin(q36), np.cos(q36)
    R = A4 * c3 + q45 * s3
    T = np.empty((4, 4))
    T[0] = (s36, c36, 0.0, A0 + D2 + A4 * s3 - q45 * c3)
    T[1] = (c2 * c36, -c2 * s36, s2, c2 * R)
    T[2] = (s2 * c36, -s2 * s36, -c2, q1 + s2 * R)
    T[3] = (0.0, 0.0, 0.0, 1.0)
    if frame == "tool":
        n, o = T[:3, 0].copy(), T[:3, 1].copy()
        T[:3, 3] += A6 * n
        T[:3, 0], T[:3, 1] = -o, n
    return T


def _wrap(angle: float, upper: float) -> float:
    """Wrap an angle into (upper - 2 pi, upper]."""
    return upper - np.mod(upper - angle, 2 * np.pi)


def split_telescope(q45: float, split: str = "equal") -> tuple[float, float]:
    """Split the observable telescope length q45 = q4 + q5 into the two stages (ERRATA K5).

    ``equal``: equal increments from home (the paper's "both stages change equally").
    ``proportional``: increments proportional to the two strokes.
    """
    u = q45 - Q45_HOME
    if split == "equal":
        return Q_HOME[3] + u / 2, Q_HOME[4] + u / 2
    if split == "proportional":
        f = u / (_STROKE4 + _STROKE5)
        return Q_HOME[3] + f * _STROKE4, Q_HOME[4] + f * _STROKE5
    raise ValueError(f"split must be 'equal' or 'proportional', got {split!r}")


def inverse_kinematics(T, frame: str = "flange", split: str = "equal", tol: float = 1e-8) -> np.ndarray:
    """Analytic inverse kinematics, equations (2)-(6) as corrected by ERRATA I1-I6.

    Raises UnreachablePoseError naming the failed condition when the pose has no
    solution (a_x != 0, inconsistent orientation, telescope outside its stroke) or
    a joint would leave Table 1's range.
    """
    _check_frame(frame)
    T = np.asarray(T, dtype=float)
    if frame == "tool":
        T = T @ np.linalg.inv(tool_offset())
    n, o, a, p = T[:3, 0], T[:3, 1], T[:3, 2], T[:3, 3]
    if abs(a[0]) > tol:
        raise UnreachablePoseError(f"a_x = {a[0]:.3g} must be 0: the arm has only 5 pose DOF (ERRATA I6)")
    q2 = _wrap(np.arctan2(a[1], -a[2]), 2 * np.pi)          # I1
    c2 = np.cos(q2)
    q1 = p[2] - p[1] * np.tan(q2)                              # I2
    x = p[0] - A0 - D2
    R = p[1] / c2                                              # R = -y of eq. (4)
    r2 = x * x + R * R - A4 * A4
    if r2 < 0:
        raise UnreachablePoseError(f"x^2 + y^2 - a4^2 = {r2:.3g} < 0: no telescope length reaches p")
    q45 = np.sqrt(r2)                                          # I3
    q3 = _wrap(np.arctan2(A4 * x + q45 * R, A4 * R - q45 * x), np.pi / 2)   # I4
    q6 = _wrap(np.arctan2(n[0], o[0]) - q3, np.pi / 2)         # I5
    q4, q5 = split_telescope(q45, split)
    q = np.array([q1, q2, q3, q4, q5, q6])
    err = np.max(np.abs(forward_kinematics(q) - T))
    if err > 1e3 * tol:
        raise UnreachablePoseError(f"orientation is not RotX(q2)*M(q3+q6): fk(ik(T)) differs by {err:.3g} (ERRATA I6)")
    lo, hi = Q_LOWER - 1e-9, Q_UPPER + 1e-9
    for i in range(6):
        if not lo[i] <= q[i] <= hi[i]:
            raise UnreachablePoseError(
                f"{JOINT_NAMES[i]} = {q[i]:.6g} is outside [{Q_LOWER[i]:.6g}, {Q_UPPER[i]:.6g}]"
                + (f" (q45 = {q45:.6g} with the {split!r} split)" if i in (3, 4) else ""))
    return q


def _skew(r: np.ndarray) -> np.ndarray:
    return np.array([[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]])


def _position_jacobian_flange(q) -> np.ndarray:
    _, q2, q3, q4, q5, _ = q
    q45 = q4 + q5
    s2, c2, s3, c3 = np.sin(q2), np.cos(q2), np.sin(q3), np.cos(q3)
    R = A4 * c3 + q45 * s3
    Q = -A4 * s3 + q45 * c3
    return np.array([
        [0.0, 0.0, R, -c3, -c3, 0.0],
        [0.0, -s2 * R, c2 * Q, c2 * s3, c2 * s3, 0.0],
        [1.0, c2 * R, s2 * Q, s2 * s3, s2 * s3, 0.0],
    ])


def geometric_jacobian(q, frame: str = "flange") -> np.ndarray:
    """6x6 geometric Jacobian of the frame origin in the base frame, rows [v; omega].

    Columns 4 and 5 are identical (ERRATA J1): its numeric rank is 5.
    """
    _check_frame(frame)
    q = np.asarray(q, dtype=float)
    s2, c2 = np.sin(q[1]), np.cos(q[1])
    J = np.zeros((6, 6))
    J[:3] = _position_jacobian_flange(q)
    J[3, 1] = 1.0                       # z2 = base x
    J[4:, 2] = J[4:, 5] = (s2, -c2)     # z3 = z6 = a
    if frame == "tool":
        r = A6 * forward_kinematics(q)[:3, 0]
        J[:3] -= _skew(r) @ J[3:]
    return J


def _position_bilinear_flange(q, v, w) -> np.ndarray:
    """Symmetric bilinear form sum_jk d2p/dq_j dq_k v_j w_k of the flange position."""
    q2, q3, q45 = float(q[1]), float(q[2]), float(q[3]) + float(q[4])
    s2, c2, s3, c3 = math.sin(q2), math.cos(q2), math.sin(q3), math.cos(q3)
    R = A4 * c3 + q45 * s3
    Q = -A4 * s3 + q45 * c3
    v2, v3, v45 = float(v[1]), float(v[2]), float(v[3]) + float(v[4])
    w2, w3, w45 = float(w[1]), float(w[2]), float(w[3]) + float(w[4])
    b22, b33 = v2 * w2, v3 * w3
    b23, b245, b345 = v2 * w3 + v3 * w2, v2 * w45 + v45 * w2, v3 * w45 + v45 * w3
    return np.array([
        Q * b33 + s3 * b345,
        -c2 * R * (b22 + b33) - s2 * Q * b23 - s2 * s3 * b245 + c2 * c3 * b345,
        -s2 * R * (b22 + b33) + c2 * Q * b23 + c2 * s3 * b245 + s2 * c3 * b345,
    ])


def _n_bilinear(q, v, w) -> np.ndarray:
    """Bilinear second derivative of the flange x-axis n = [s36, c2 c36, s2 c36]."""
    q2, q36 = float(q[1]), float(q[2]) + float(q[5])
    s2, c2, s, c = math.sin(q2), math.cos(q2), math.sin(q36), math.cos(q36)
    vp, vt, wp, wt = float(v[1]), float(v[2]) + float(v[5]), float(w[1]), float(w[2]) + float(w[5])
    pp_tt = vp * wp + vt * wt
    pt = vp * wt + vt * wp
    return np.array([-s * vt * wt, -c2 * c * pp_tt + s2 * s * pt, -s2 * c * pp_tt - c2 * s * pt])


def jacobian_dot_times_v(q, v, frame: str = "flange") -> np.ndarray:
    """Jdot(q, v) v of the geometric Jacobian: the spatial acceleration at qddot = 0, [a; alpha]."""
    _check_frame(frame)
    q, v = np.asarray(q, dtype=float), np.asarray(v, dtype=float)
    s2, c2 = np.sin(q[1]), np.cos(q[1])
    out = np.empty(6)
    out[:3] = _position_bilinear_flange(q, v, v)
    out[3] = 0.0
    out[4:] = (v[2] + v[5]) * v[1] * np.array([c2, s2])
    if frame == "tool":
        out[:3] += A6 * _n_bilinear(q, v, v)
    return out


# --- Task coordinates y = [p, theta_x, theta_a, sigma] (see the module docstring) -----------------

def task_coordinates(q, frame: str = "tool") -> np.ndarray:
    """y = [p_x, p_y, p_z, theta_x = q2, theta_a = q3 + q6, sigma = (q4 - q4h) - (q5 - q5h)]."""
    q = np.asarray(q, dtype=float)
    y = np.empty(6)
    y[:3] = forward_kinematics(q, frame)[:3, 3]
    y[3] = q[1]
    y[4] = q[2] + q[5]
    y[5] = (q[3] - Q_HOME[3]) - (q[4] - Q_HOME[4])
    return y


def task_jacobian(q, frame: str = "tool") -> np.ndarray:
    """dy/dq (6x6): square and invertible everywhere in the joint ranges (checked in the tests)."""
    q = np.asarray(q, dtype=float)
    J = np.zeros((6, 6))
    J[:3] = geometric_jacobian(q, frame)[:3]
    J[3, 1] = 1.0
    J[4, 2] = J[4, 5] = 1.0
    J[5, 3], J[5, 4] = 1.0, -1.0
    return J


def task_hessian_bilinear(q, v, w, frame: str = "tool") -> np.ndarray:
    """Jdot_y(q, v) w = sum_jk d2y/dq_j dq_k v_j w_k (symmetric in v and w).

    Only the position rows are nonlinear in q; the angle and split rows are linear: the sum of
    ``_position_bilinear_flange`` and a6 ``_n_bilinear``, in scalar arithmetic, compiled
    (``systems.compiled.task_hessian_bilinear``, which the position loop's update calls too)."""
    _check_frame(frame)
    from heavyarm.systems import compiled
    return compiled.task_hessian_bilinear(_vec(q), _vec(v), _vec(w), frame == "tool")


def tool_rotate(q, f) -> np.ndarray:
    """tool_rotation(q) @ f in scalar arithmetic (the force sensor's per-step rotation)."""
    q2, q36 = float(q[1]), float(q[2]) + float(q[5])
    s2, c2, s, c = math.sin(q2), math.cos(q2), math.sin(q36), math.cos(q36)
    f0, f1, f2 = f.tolist() if isinstance(f, np.ndarray) else f
    return np.array([-c * f0 + s * f1, c2 * (s * f0 + c * f1) + s2 * f2, s2 * (s * f0 + c * f1) - c2 * f2])


def tool_rotation(q) -> np.ndarray:
    """R of frame T in the base frame (ERRATA K2): columns n = [-c36, c2 s36, s2 s36],
    o = [s36, c2 c36, s2 c36], a = [0, s2, -c2]."""
    q2, q36 = float(q[1]), float(q[2]) + float(q[5])
    s2, c2, s, c = math.sin(q2), math.cos(q2), math.sin(q36), math.cos(q36)
    return np.array([[-c, s, 0.0], [c2 * s, c2 * c, s2], [s2 * s, s2 * c, -c2]])


# --- The coupled 6x5 Jacobian of ERRATA J2 ---------------------------------------------------------

COUPLING = np.zeros((6, 5))
"""C in qdot = C u, u = [q1d, q2d, q3d, q45d, q6d], with q4d = q5d = q45d / 2 (ERRATA J2)."""
COUPLING[0, 0] = COUPLING[1, 1] = COUPLING[2, 2] = COUPLING[5, 4] = 1.0
COUPLING[3, 3] = COUPLING[4, 3] = 0.5


def coupled_jacobian(q, frame: str = "flange") -> np.ndarray:
    """Jr = J C (6x5): full column rank in the joint ranges (ERRATA J2)."""
    return geometric_jacobian(q, frame) @ COUPLING


def coupled_jacobian_pinv(q, frame: str = "flange") -> np.ndarray:
    """Jr+ = (Jr^T Jr)^-1 Jr^T (eq. 7 applied to Jr), evaluated by SVD in SI units."""
    U, S, Vt = np.linalg.svd(coupled_jacobian(q, frame), full_matrices=False)
    return (Vt.T / S) @ U.T


def joint_velocity_from_twist(q, twist, frame: str = "flange") -> np.ndarray:
    """qdot = C Jr+ xdot: the least-squares joint velocity with equal stage rates."""
    return COUPLING @ (coupled_jacobian_pinv(q, frame) @ np.asarray(twist, dtype=float))


# --- The controllers' per-step kinematics, fused (one set of sines, scalar arithmetic) -------------

def task_kinematics(q, frame: str = "tool"):
    """(y, J_y) in one pass (one set of sines, scalar arithmetic): equal to ``task_coordinates`` and
    ``task_jacobian``, compiled (``systems.compiled.task_kinematics``, which the position loop's
    update calls too)."""
    _check_frame(frame)
    from heavyarm.systems import compiled
    return compiled.task_kinematics(_vec(q), frame == "tool")


def task_kinematics_many(Q, frame: str = "tool"):
    """``task_kinematics`` of every row of Q (n, 6): (Y (n, 6), J (n, 6, 6)), in one compiled loop."""
    _check_frame(frame)
    from heavyarm.systems import compiled
    return compiled.task_kinematics_many(np.ascontiguousarray(np.asarray(Q, dtype=float).reshape(-1, 6)), frame == "tool")


def solve_task_jacobian(J, r) -> np.ndarray:
    """u with J_y u = r, by the structure of ``task_jacobian``: rows 4-6 give u2 = r4,
    u3 + u6 = r5, u4 - u5 = r6, and the position rows leave a 2x2 system in (u4 + u5, u3).
    Equal to np.linalg.solve to rounding (tested), at a fraction of its cost; compiled
    (``systems.compiled.solve_task_jacobian``, which the position loop's update calls too)."""
    from heavyarm.systems import compiled
    return compiled.solve_task_jacobian(np.ascontiguousarray(J, dtype=float), _vec(r))


def _vec(x) -> np.ndarray:
    return np.ascontiguousarray(x, dtype=float)
