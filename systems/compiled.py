"""The controllers' per-step mathematics compiled (numba), for the one Python callback per step.

The same equations as the plain functions, written once more in scalar form and compiled with
``numba.njit(cache=True)`` (the machine code is cached beside this file, so only the very first
run compiles it):

  ``task_kinematics``       = ``kinematics.task_kinematics`` (y, J_y)
  ``solve_task_jacobian``   = ``kinematics.solve_task_jacobian``
  ``task_hessian_bilinear`` = ``kinematics.task_hessian_bilinear``
  ``task_reference_parts_many`` = y, J_y and Jdot_y qd of ``trajectory.task_reference`` at every sample
  ``reaching``              = ``reaching_laws.make_reaching_law`` (ipsmc, power, sign, linear) with
                              the unit boundary of ``sliding_mode.unit_scales`` folded in
  ``inverse_dynamics``      = Drake's CalcInverseDynamics - CalcGravityGeneralizedForces on the
                              controller's model plant (``ChainModel``: Newton-Euler on the serial
                              chain read from that plant, checked against it when built)
  ``law``                   = ``sliding_mode.task_space_law`` (eqs. 14-24 and eq. 26 in task space)
                              plus the friction compensation of ``disturbances.joint_friction``
  ``weld_force``            = ``sensors.weld_force_in_world`` (F_e) and the sensor's first-order filter

tests/test_compiled.py holds each of them equal to the plain function (random states, hypothesis)
and the closed loop of the fused diagram equal to the diagram of separate blocks.
"""
from __future__ import annotations

import math

import numpy as np
from numba import njit

from heavyarm.systems.geometry import A0, A4, A6, D2, Q_HOME

LAW_IDS = {"ipsmc": 0, "power": 1, "sign": 2, "linear": 3}
_Q4H, _Q5H = float(Q_HOME[3]), float(Q_HOME[4])


@njit(cache=True)
def task_kinematics(q, tool):
    """(y, J_y) of ``kinematics.task_kinematics`` (``tool``: the tool frame, else the flange)."""
    q1, q2, q3, q4, q5, q6 = q[0], q[1], q[2], q[3], q[4], q[5]
    q45, q36 = q4 + q5, q3 + q6
    s2, c2, s3, c3 = math.sin(q2), math.cos(q2), math.sin(q3), math.cos(q3)
    s36, c36 = math.sin(q36), math.cos(q36)
    R = A4 * c3 + q45 * s3
    Q = -A4 * s3 + q45 * c3
    px, py, pz = A0 + D2 + A4 * s3 - q45 * c3, c2 * R, q1 + s2 * R
    J = np.zeros((6, 6))
    J[0, 2], J[0, 3], J[0, 4] = R, -c3, -c3
    J[1, 1], J[1, 2], J[1, 3], J[1, 4] = -s2 * R, c2 * Q, c2 * s3, c2 * s3
    J[2, 0], J[2, 1], J[2, 2], J[2, 3], J[2, 4] = 1.0, c2 * R, s2 * Q, s2 * s3, s2 * s3
    if tool:
        px, py, pz = px + A6 * s36, py + A6 * (c2 * c36), pz + A6 * (s2 * c36)
        dn2 = (0.0, -s2 * c36, c2 * c36)
        dn36 = (c36, -c2 * s36, -s2 * s36)
        for r in range(3):
            J[r, 1] += A6 * dn2[r]
            J[r, 2] += A6 * dn36[r]
            J[r, 5] = A6 * dn36[r]
    J[3, 1] = 1.0
    J[4, 2] = 1.0
    J[4, 5] = 1.0
    J[5, 3], J[5, 4] = 1.0, -1.0
    y = np.array([px, py, pz, q2, q36, (q4 - _Q4H) - (q5 - _Q5H)])
    return y, J


@njit(cache=True)
def task_kinematics_many(Q, tool):
    """``task_kinematics`` at every row of Q (n, 6, C-contiguous): (Y (n, 6), J (n, 6, 6)), the same
    numbers as n calls, without n calls from Python (the logs' post-processing: x_e, eq. 40's D_x)."""
    n = Q.shape[0]
    Y, Js = np.empty((n, 6)), np.empty((n, 6, 6))
    for k in range(n):
        y, J = task_kinematics(Q[k], tool)
        for i in range(6):      # element by element: an array's slice assignment compiles numba's string
            Y[k, i] = y[i]      # formatting for its shape error, seconds of compile on first use
            for j in range(6):
                Js[k, i, j] = J[i, j]
    return Y, Js


@njit(cache=True)
def task_reference_parts_many(Q, QD, tool):
    """The parts of ``trajectory.task_reference`` at every row of Q, QD (n, 6, C-contiguous): (Y, J, H)
    with y(q), J_y(q) and Jdot_y(q, qd) qd, as ``task_kinematics`` and ``task_hessian_bilinear`` give
    them; the products J_y qd and J_y qdd are left to numpy, as the per-sample function computes them
    (``parts.sample_plan``: the same numbers, bit for bit)."""
    n = Q.shape[0]
    Y, Js, H = np.empty((n, 6)), np.empty((n, 6, 6)), np.empty((n, 6))
    for k in range(n):
        y, J = task_kinematics(Q[k], tool)
        h = task_hessian_bilinear(Q[k], QD[k], QD[k], tool)
        for i in range(6):
            Y[k, i], H[k, i] = y[i], h[i]
            for j in range(6):
                Js[k, i, j] = J[i, j]
    return Y, Js, H


@njit(cache=True)
def solve_task_jacobian(J, r):
    """u with J_y u = r by its structure (``kinematics.solve_task_jacobian``)."""
    r0, r1, r2, r3, r4, r5 = r[0], r[1], r[2], r[3], r[4], r[5]
    b0 = r0 - J[0, 1] * r3 - J[0, 5] * r4
    b1 = r1 - J[1, 1] * r3 - J[1, 5] * r4
    b2 = r2 - J[2, 1] * r3 - J[2, 5] * r4
    a01, a02 = J[0, 3], J[0, 2] - J[0, 5]
    a11, a12 = J[1, 3], J[1, 2] - J[1, 5]
    det = a01 * a12 - a02 * a11
    u45 = (b0 * a12 - a02 * b1) / det
    u2 = (a01 * b1 - b0 * a11) / det
    u0 = b2 - J[2, 3] * u45 - (J[2, 2] - J[2, 5]) * u2
    return np.array([u0, r3, u2, 0.5 * (u45 + r5), 0.5 * (u45 - r5), r4 - u2])


@njit(cache=True)
def task_hessian_bilinear(q, v, w, tool):
    """Jdot_y(q, v) w (``kinematics.task_hessian_bilinear``)."""
    q2, q3, q6 = q[1], q[2], q[5]
    v2, v3, w2, w3 = v[1], v[2], w[1], w[2]
    q36, q45 = q3 + q6, q[3] + q[4]
    v45, v36, w45, w36 = v[3] + v[4], v[2] + v[5], w[3] + w[4], w[2] + w[5]
    s2, c2, s3, c3 = math.sin(q2), math.cos(q2), math.sin(q3), math.cos(q3)
    R = A4 * c3 + q45 * s3
    Q = -A4 * s3 + q45 * c3
    b22, b33 = v2 * w2, v3 * w3
    b23, b245, b345 = v2 * w3 + v3 * w2, v2 * w45 + v45 * w2, v3 * w45 + v45 * w3
    x = Q * b33 + s3 * b345
    y = -c2 * R * (b22 + b33) - s2 * Q * b23 - s2 * s3 * b245 + c2 * c3 * b345
    z = -s2 * R * (b22 + b33) + c2 * Q * b23 + c2 * s3 * b245 + s2 * c3 * b345
    if tool:
        s, c = math.sin(q36), math.cos(q36)
        pp_tt, pt = v2 * w2 + v36 * w36, v2 * w36 + v36 * w2
        x += A6 * (-s * v36 * w36)
        y += A6 * (-c2 * c * pp_tt + s2 * s * pt)
        z += A6 * (-s2 * c * pp_tt - c2 * s * pt)
    return np.array([x, y, z, 0.0, 0.0, 0.0])


@njit(cache=True)
def _sgn(x):
    return (x > 0) - (x < 0)


@njit(cache=True)
def reaching(s, law, p, U, V):
    """V rho_law(U s) elementwise (``reaching_laws.make_reaching_law`` and ``sliding_mode.unit_scales``).

    ``p`` = [eps, alpha2, mu, phi, inner, k1, beta1, k2, beta2, literal, power_alpha, linear_gain],
    ``inner`` the nfal slope inside mu (``ReachingLawParams.nfal_variant``)."""
    out = np.empty(6)
    eps = p[0]
    for i in range(6):
        x = U[i] * s[i]
        if law == 0:
            a = abs(x)
            sg = _sgn(x)
            nf = a ** p[1] * math.tanh(x / p[3]) if a > p[2] else x * p[4]
            last = p[7] * a ** p[8] if p[9] != 0.0 else p[7] * a ** p[8] * sg
            r = eps * nf + p[5] * a ** p[6] * sg + last
        elif law == 1:
            r = eps * abs(x) ** p[10] * _sgn(x)
        elif law == 2:
            r = eps * _sgn(x)
        else:
            r = p[11] * x
        out[i] = V[i] * r
    return out


@njit(cache=True)
def _mv(A, x):
    """A x for a small dense matrix (explicit loops: numba's @ would need SciPy's BLAS)."""
    n, m = A.shape
    out = np.zeros(n)
    for i in range(n):
        acc = 0.0
        for j in range(m):
            acc += A[i, j] * x[j]
        out[i] = acc
    return out


@njit(cache=True)
def _mtv(A, x):
    """A^T x."""
    return _mv(A.T, x)


# 3-vectors and 3x3 matrices as tuples of floats: no allocation in the chain's loop
@njit(cache=True)
def _mv3(A, x):
    return (A[0] * x[0] + A[1] * x[1] + A[2] * x[2], A[3] * x[0] + A[4] * x[1] + A[5] * x[2],
            A[6] * x[0] + A[7] * x[1] + A[8] * x[2])


@njit(cache=True)
def _mm3(A, B):
    return (A[0] * B[0] + A[1] * B[3] + A[2] * B[6], A[0] * B[1] + A[1] * B[4] + A[2] * B[7],
            A[0] * B[2] + A[1] * B[5] + A[2] * B[8],
            A[3] * B[0] + A[4] * B[3] + A[5] * B[6], A[3] * B[1] + A[4] * B[4] + A[5] * B[7],
            A[3] * B[2] + A[4] * B[5] + A[5] * B[8],
            A[6] * B[0] + A[7] * B[3] + A[8] * B[6], A[6] * B[1] + A[7] * B[4] + A[8] * B[7],
            A[6] * B[2] + A[7] * B[5] + A[8] * B[8])


@njit(cache=True)
def _t3(A):
    """A^T."""
    return (A[0], A[3], A[6], A[1], A[4], A[7], A[2], A[5], A[8])


@njit(cache=True)
def _mmt3(A, B):
    """A B^T (the same products, summed in the same order, as an explicit A B^T)."""
    return _mm3(A, _t3(B))


@njit(cache=True)
def _cr(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


@njit(cache=True)
def _add(a, b):
    return (a[0] + b[0], a[1] + b[1], a[2] + b[2])


@njit(cache=True)
def _scale(a, k):
    return (a[0] * k, a[1] * k, a[2] * k)


@njit(cache=True)
def _axis_rotation(k, angle):
    """Rotation by ``angle`` about the unit axis ``k`` (Rodrigues)."""
    c, s = math.cos(angle), math.sin(angle)
    C = 1.0 - c
    x, y, z = k[0], k[1], k[2]
    return (c + x * x * C, x * y * C - z * s, x * z * C + y * s,
            y * x * C + z * s, c + y * y * C, y * z * C - x * s,
            z * x * C - y * s, z * y * C + x * s, c + z * z * C)


CHAIN_STRIDE = 41   # per body: R_PF (9), p_PF (3), R_MB (9), p_MB (3), axis (3), revolute, mass, com (3), I_cm (9)


@njit(cache=True)
def _v3(c, k):
    return (c[k], c[k + 1], c[k + 2])


@njit(cache=True)
def _m9(c, k):
    return (c[k], c[k + 1], c[k + 2], c[k + 3], c[k + 4], c[k + 5], c[k + 6], c[k + 7], c[k + 8])


@njit(cache=True)
def _joint_step(chain, b, R, p, qi):
    """One body outward along the chain (its parameters at ``chain[b:]``): from the parent body's pose
    (R, p) in the world and the joint's position ``qi``, the body's pose and the joint's motion in the
    world, (R, p, S_w, S_v) at the world origin."""
    RF = _mm3(R, _m9(chain, b))
    pF = _add(p, _mv3(R, _v3(chain, b + 9)))
    ax = _v3(chain, b + 24)
    k = _mv3(RF, ax)
    if chain[b + 27] != 0.0:
        RM = _mm3(RF, _axis_rotation(ax, qi))
        pM = pF
        sw, sv = k, _cr(pF, k)
    else:
        RM = RF
        pM = _add(pF, _scale(k, qi))
        sw, sv = (0.0, 0.0, 0.0), k
    return _mm3(RM, _m9(chain, b + 12)), _add(pM, _mv3(RM, _v3(chain, b + 21))), sw, sv


@njit(cache=True)
def _rnea(chain, n, q, v, a, gravity, tau):
    """Newton-Euler on a serial chain in world coordinates (spatial vectors at the world origin),
    added into ``tau``.

    ``chain`` (``ChainModel.flat``): per body i (CHAIN_STRIDE numbers) the pose of its inboard joint
    frame F_i in the parent body, the pose of the body frame in the joint's child frame M_i, the
    axis (in F, = in M), revolute (1) or prismatic (0), the mass, the centre of mass (body frame)
    and the inertia about it (body frame); then the pose of the chain's fixed root in the world
    and the acceleration of gravity.  ``gravity``: 0.0 leaves gravity out, 1.0 takes it in (a float,
    not a bool: numba would compile a bool literal's True and False as two functions).
    Adds M(q) a + C(q, v) v (- tau_g with gravity) to ``tau``."""
    S = np.empty((n, 6))
    f = np.empty((n, 6))
    root = n * CHAIN_STRIDE
    R, p = _m9(chain, root), _v3(chain, root + 9)
    w = (0.0, 0.0, 0.0)
    vo = (0.0, 0.0, 0.0)
    dw = (0.0, 0.0, 0.0)
    ao = (0.0, 0.0, 0.0)
    if gravity != 0.0:
        ao = _scale(_v3(chain, root + 12), -1.0)
    for i in range(n):
        b = i * CHAIN_STRIDE
        R, p, sw, sv = _joint_step(chain, b, R, p, q[i])
        # V_i = V_p + S v_i; A_i = A_p + S a_i + V_i x (S v_i)
        jw, jv = _scale(sw, v[i]), _scale(sv, v[i])
        w, vo = _add(w, jw), _add(vo, jv)
        dw = _add(_add(dw, _scale(sw, a[i])), _cr(w, jw))
        ao = _add(_add(ao, _scale(sv, a[i])), _add(_cr(w, jv), _cr(vo, jw)))
        # f_i = I_i A_i + V_i x* (I_i V_i), I_i about the world origin
        m = chain[b + 28]
        c = _add(p, _mv3(R, _v3(chain, b + 29)))
        Ic = _mmt3(_mm3(R, _m9(chain, b + 32)), R)
        l = _scale(_add(vo, _cr(w, c)), m)
        h = _add(_mv3(Ic, w), _cr(c, l))
        la = _scale(_add(ao, _cr(dw, c)), m)
        fa = _add(_mv3(Ic, dw), _cr(c, la))
        n1 = _add(fa, _add(_cr(w, h), _cr(vo, l)))
        f1 = _add(la, _cr(w, l))
        f[i, 0], f[i, 1], f[i, 2], f[i, 3], f[i, 4], f[i, 5] = n1[0], n1[1], n1[2], f1[0], f1[1], f1[2]
        S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4], S[i, 5] = sw[0], sw[1], sw[2], sv[0], sv[1], sv[2]
    a0 = a1 = a2 = a3 = a4 = a5 = 0.0
    for i in range(n - 1, -1, -1):
        a0 += f[i, 0]
        a1 += f[i, 1]
        a2 += f[i, 2]
        a3 += f[i, 3]
        a4 += f[i, 4]
        a5 += f[i, 5]
        tau[i] += S[i, 0] * a0 + S[i, 1] * a1 + S[i, 2] * a2 + S[i, 3] * a3 + S[i, 4] * a4 + S[i, 5] * a5


@njit(cache=True)
def joint_forces(chain, q, v, w, a):
    """D(q) a + C(q, v) w + G(q) (``dynamics.ArmModel.joint_forces``: the same identity,
    ID(q, (v + w)/2, a) - b((v - w)/2) - tau_g, on ``_rnea``)."""
    n = len(q)
    plus, minus, zero = np.empty(n), np.empty(n), np.zeros(n)
    for i in range(n):
        plus[i], minus[i] = 0.5 * (v[i] + w[i]), 0.5 * (v[i] - w[i])
    tau, tau_b = np.zeros(n), np.zeros(n)
    _rnea(chain, n, q, plus, a, 1.0, tau)
    _rnea(chain, n, q, minus, zero, 0.0, tau_b)
    return tau - tau_b


@njit(cache=True)
def mass_matrices(chain, Q):
    """D(q) at every row of Q (n, 6, C-contiguous): column j is the inverse dynamics of the unit
    acceleration e_j at rest without gravity, Drake's CalcMassMatrix to rounding (the Lyapunov check of
    a whole log: one call instead of a Drake call per row).  It is ``_rnea`` of that acceleration, bit
    for bit, with what is zero at rest left out: each row's poses, centres and inertias are computed
    once for the six columns, and in column j the bodies inboard of joint j, whose acceleration is
    zero, add nothing (tests/test_compiled_loop.py holds it equal to six ``_rnea`` calls a row)."""
    rows, n = Q.shape
    out = np.empty((rows, n, n))
    S, c, Ic = np.empty((n, 6)), np.empty((n, 3)), np.empty((n, 9))
    mass = np.empty(n)
    root = n * CHAIN_STRIDE
    for k in range(rows):
        q = Q[k]
        R, p = _m9(chain, root), _v3(chain, root + 9)
        for i in range(n):      # the forward pass of _rnea: the poses, the joint's motion S_i
            b = i * CHAIN_STRIDE
            R, p, sw, sv = _joint_step(chain, b, R, p, q[i])
            mass[i] = chain[b + 28]
            ci = _add(p, _mv3(R, _v3(chain, b + 29)))
            Ii = _mmt3(_mm3(R, _m9(chain, b + 32)), R)
            c[i, 0], c[i, 1], c[i, 2] = ci
            for t in range(9):
                Ic[i, t] = Ii[t]
            S[i, 0], S[i, 1], S[i, 2], S[i, 3], S[i, 4], S[i, 5] = sw[0], sw[1], sw[2], sv[0], sv[1], sv[2]
        for j in range(n):      # e_j at rest: every body from j out accelerates with A = S_j
            dw, ao = (S[j, 0], S[j, 1], S[j, 2]), (S[j, 3], S[j, 4], S[j, 5])
            a0 = a1 = a2 = a3 = a4 = a5 = 0.0
            for i in range(n - 1, -1, -1):
                if i >= j:
                    ci = (c[i, 0], c[i, 1], c[i, 2])
                    Ii = (Ic[i, 0], Ic[i, 1], Ic[i, 2], Ic[i, 3], Ic[i, 4], Ic[i, 5], Ic[i, 6], Ic[i, 7], Ic[i, 8])
                    la = _scale(_add(ao, _cr(dw, ci)), mass[i])
                    fa = _add(_mv3(Ii, dw), _cr(ci, la))
                    a0 += fa[0]
                    a1 += fa[1]
                    a2 += fa[2]
                    a3 += la[0]
                    a4 += la[1]
                    a5 += la[2]
                out[k, i, j] = S[i, 0] * a0 + S[i, 1] * a1 + S[i, 2] * a2 + S[i, 3] * a3 + S[i, 4] * a4 + S[i, 5] * a5
    return out


class ChainModel:
    """The serial chain of a controller's model plant (``dynamics.ArmModel``) as arrays for
    ``joint_forces``: the six actuated joints in order, every welded body merged into its parent.
    Built from the plant's default context and checked against Drake's inverse dynamics at random
    states (raises ValueError if they differ by more than 1e-9 relative)."""

    def __init__(self, plant, joint_names, check: bool = True):
        from pydrake.multibody.tree import PrismaticJoint, RevoluteJoint
        ctx = plant.CreateDefaultContext()
        joints = [plant.GetJointByName(n) for n in joint_names]
        bodies = [j.child_body() for j in joints]
        n = len(joints)
        self.chain_R, self.chain_p = np.zeros((n, 2, 3, 3)), np.zeros((n, 2, 3))
        self.revolute, self.axis = np.zeros(n, dtype=np.bool_), np.zeros((n, 3))
        self.mass, self.com, self.inertia = np.zeros(n), np.zeros((n, 3)), np.zeros((n, 3, 3))
        for i, j in enumerate(joints):
            if j.parent_body().index() != (bodies[i - 1].index() if i else joints[0].parent_body().index()):
                raise ValueError(f"{j.name()} is not the next joint of a serial chain")
            X_PF = j.frame_on_parent().GetFixedPoseInBodyFrame()
            X_BM = j.frame_on_child().GetFixedPoseInBodyFrame()
            X_MB = X_BM.inverse()
            self.chain_R[i, 0], self.chain_p[i, 0] = X_PF.rotation().matrix(), X_PF.translation()
            self.chain_R[i, 1], self.chain_p[i, 1] = X_MB.rotation().matrix(), X_MB.translation()
            if isinstance(j, RevoluteJoint):
                self.revolute[i], self.axis[i] = True, j.revolute_axis()
            elif isinstance(j, PrismaticJoint):
                self.axis[i] = j.translation_axis()
            else:
                raise ValueError(f"{j.name()}: only revolute and prismatic joints")
        # each body's spatial inertia about its origin, with every body welded to it merged in
        M = [b.CalcSpatialInertiaInBodyFrame(ctx) for b in bodies]
        index = {int(b.index()): i for i, b in enumerate(bodies)}
        for k in plant.GetJointIndices():
            j = plant.get_joint(k)
            if j.type_name() != "weld" or int(j.parent_body().index()) not in index:
                continue
            X_PC = (j.frame_on_parent().GetFixedPoseInBodyFrame()
                    @ j.frame_on_child().GetFixedPoseInBodyFrame().inverse())
            M_C = j.child_body().CalcSpatialInertiaInBodyFrame(ctx).ReExpress(X_PC.rotation()).Shift(
                -X_PC.translation())
            i = index[int(j.parent_body().index())]
            M[i] = _merged(M[i], M_C)
        for i, Mi in enumerate(M):
            m, c = Mi.get_mass(), Mi.get_com()
            I_o = Mi.CalcRotationalInertia().CopyToFullMatrix3()
            self.mass[i], self.com[i] = m, c
            self.inertia[i] = I_o - m * (np.dot(c, c) * np.eye(3) - np.outer(c, c))   # about the centre of mass
        X_WP = joints[0].parent_body().EvalPoseInWorld(ctx)
        self.R0, self.p0 = X_WP.rotation().matrix(), X_WP.translation()
        self.g = np.asarray(plant.gravity_field().gravity_vector(), float)
        rows = [np.concatenate([self.chain_R[i, 0].ravel(), self.chain_p[i, 0], self.chain_R[i, 1].ravel(),
                                self.chain_p[i, 1], self.axis[i], [float(self.revolute[i]), self.mass[i]],
                                self.com[i], self.inertia[i].ravel()]) for i in range(n)]
        self.flat = np.ascontiguousarray(np.concatenate(rows + [self.R0.ravel(), self.p0, self.g]))
        if plant.num_velocities() != n:
            raise ValueError("the model plant must have exactly the chain's joints")
        if check:
            self.check_against(plant)

    def joint_forces(self, q, v, w, a) -> np.ndarray:
        """D(q) a + C(q, v) w + G(q) [N, N m]."""
        return joint_forces(self.flat, np.asarray(q, float), np.asarray(v, float), np.asarray(w, float),
                            np.asarray(a, float))

    def mass_matrices(self, Q) -> np.ndarray:
        """D(q) [kg, kg m, kg m^2] at every row of Q (n, 6): ``mass_matrices``."""
        return mass_matrices(self.flat, np.ascontiguousarray(np.asarray(Q, float).reshape(-1, 6)))

    def check_against(self, plant, samples: int = 3, rtol: float = 1e-9) -> None:
        """Raises ValueError unless ``joint_forces`` equals Drake's on ``plant`` at random states."""
        from heavyarm.systems.dynamics import ArmModel
        model = ArmModel(plant)
        rng = np.random.default_rng(0)
        lo = np.array([j.position_lower_limits()[0] for j in map(plant.get_joint, plant.GetJointIndices())
                       if j.num_velocities() == 1])
        hi = np.array([j.position_upper_limits()[0] for j in map(plant.get_joint, plant.GetJointIndices())
                       if j.num_velocities() == 1])
        for _ in range(samples):
            q = rng.uniform(lo, hi)
            v, w, a = rng.normal(size=(3, len(q)))
            ref = model.joint_forces(q, v, w, a)
            got = self.joint_forces(q, v, w, a)
            if not np.allclose(got, ref, rtol=rtol, atol=rtol * np.abs(ref).max()):
                raise ValueError(f"the compiled chain differs from Drake's inverse dynamics by "
                                 f"{np.abs(got - ref).max():.3g} (of {np.abs(ref).max():.3g})")


def _merged(M_A, M_B):
    """The spatial inertia of two bodies rigidly joined, both about the same point in the same frame."""
    from pydrake.multibody.tree import SpatialInertia, UnitInertia
    mA, mB = M_A.get_mass(), M_B.get_mass()
    m = mA + mB
    com = (mA * M_A.get_com() + mB * M_B.get_com()) / m
    G = (M_A.CalcRotationalInertia().CopyToFullMatrix3() + M_B.CalcRotationalInertia().CopyToFullMatrix3()) / m
    return SpatialInertia(m, com, UnitInertia(G[0, 0], G[1, 1], G[2, 2], G[0, 1], G[0, 2], G[1, 2]))


# The constants of one controller (``law_constants``), as a flat array:
P_LAMBDA, P_LAW, P_PARAMS, P_U, P_V, P_INERTIA, P_TOOL, P_S, P_TASK, P_FRICTION, P_ALPHA, P_AT_REST, P_FORCE, \
    P_TAU_F, P_CHAIN = 0, 6, 7, 19, 25, 31, 32, 33, 39, 40, 43, 44, 47, 48, 49
# ... and its packed inputs u: [q, v (12), y_d, ydot_d, yddot_d (18), F_f (3, with a force loop), F_d (3, task mixing)]
U_Y, U_F_F, U_F_D = 12, 30, 33


def law_constants(chain: ChainModel, Lambda, law: str, params, U, V, scale: str, frame: str, S, task: bool,
                  friction=(0.0, 0.0, 1.0), alpha: float = 0.0, at_rest=(0.0, 0.0, 0.0), force: int = 0,
                  tau_f_at: int = -1) -> np.ndarray:
    """The flat constants of ``update``: Lambda (6), the law (``LAW_IDS``) and its parameters
    (``reaching``), the unit scales U, V (6 each), W = D_y (``scale == "inertia"``), the frame, the task
    selection S (6; ones for none), ``task`` (S on Lambda and rho), the believed friction [f_v, f_s,
    v_s], the force sensor's filter coefficient ``alpha`` (0: no sensor in the update) and its reading
    at rest, which force inputs u holds (``force``: 0 none, 1 F_f, 2 F_f and F_d), where tau_f goes in
    the held vector (``tau_f_at``, -1: nowhere), then the chain (``ChainModel.flat``)."""
    head = np.concatenate([np.broadcast_to(np.asarray(Lambda, float), (6,)), [float(LAW_IDS[law])],
                           np.asarray(params, float), U, V, [float(scale == "inertia"), float(frame == "tool")],
                           np.asarray(S, float), [float(task)], np.asarray(friction, float), [float(alpha)],
                           np.asarray(at_rest, float), [float(force), float(tau_f_at)]])
    assert len(head) == P_CHAIN
    return np.ascontiguousarray(np.concatenate([head, chain.flat]))


@njit(cache=True)
def update(P, u, F_Jc, noise, held, z, step_filter):
    """One period of the position loop: ``sliding_mode.task_space_law`` (eq. 24; with the task
    selection, eq. 26 in task space) plus the believed friction f_v qdot + f_s tanh(qdot / v_s)
    (``parts.add_friction_compensation``), and, with a sensor (alpha > 0) and ``step_filter``, the
    force sensor's next filtered reading (``sensors.weld_force_in_world`` of the weld's reaction
    ``F_Jc`` plus the ``noise``, through z+ = (1 - alpha) z + alpha F, as ``parts.add_force_sensor``'s
    LinearSystem), in place in ``z``.

    ``P``: ``law_constants``; ``u``: the packed inputs (U_*).  Writes tau (6) and s (6) into
    ``held[0:12]`` and, where P says, tau_f = J_v^T F_f (the joint-space mixings)."""
    n = 6
    chain = P[P_CHAIN:]
    q, v = u[0:6], u[6:12]
    tool = P[P_TOOL] != 0.0
    force = int(P[P_FORCE])
    dF = np.zeros(3)
    if force == 2:
        for i in range(3):
            dF[i] = u[U_F_F + i] - u[U_F_D + i]
    y, J = task_kinematics(q, tool)
    ydot = _mv(J, v)
    task = P[P_TASK] != 0.0
    e, e_dot, s = np.empty(n), np.empty(n), np.empty(n)
    for i in range(n):
        e[i] = u[U_Y + i] - y[i]
        e_dot[i] = u[U_Y + 6 + i] - ydot[i]
        s[i] = e_dot[i] + P[P_LAMBDA + i] * e[i]
    r = reaching(s, int(P[P_LAW]), P[P_PARAMS:P_U], P[P_U:P_V], P[P_V:P_INERTIA])
    delta_dot, delta_ddot = np.empty(n), np.empty(n)
    for i in range(n):
        Lm = P[P_LAMBDA + i] * P[P_S + i] if task else P[P_LAMBDA + i]
        if task:
            r[i] = P[P_S + i] * r[i]
        delta_dot[i] = u[U_Y + 6 + i] + Lm * e[i]
        delta_ddot[i] = u[U_Y + 12 + i] + Lm * e_dot[i]
    qdot_r = solve_task_jacobian(J, delta_dot)
    acc = delta_ddot - task_hessian_bilinear(q, v, qdot_r, tool)
    if P[P_INERTIA] != 0.0:
        tau = joint_forces(chain, q, v, qdot_r, solve_task_jacobian(J, acc + r))
    else:
        tau = joint_forces(chain, q, v, qdot_r, solve_task_jacobian(J, acc)) + _mtv(J, r)
    for i in range(3):
        w = (1.0 - P[P_S + i]) * dF[i]
        for j in range(n):
            tau[j] += J[i, j] * w
    f_v, f_s, v_s = P[P_FRICTION], P[P_FRICTION + 1], P[P_FRICTION + 2]
    if f_v != 0.0 or f_s != 0.0:
        for j in range(n):
            tau[j] += f_v * v[j] + f_s * math.tanh(v[j] / v_s)
    for j in range(n):
        held[j] = tau[j]
        held[6 + j] = s[j]
    k = int(P[P_TAU_F])
    if k >= 0:                  # tau_f = J_v^T F_f of the joint-space mixings
        for j in range(n):
            held[k + j] = J[0, j] * u[U_F_F] + J[1, j] * u[U_F_F + 1] + J[2, j] * u[U_F_F + 2]
    alpha = P[P_ALPHA]
    if alpha > 0.0 and step_filter:
        F = weld_force(F_Jc, q, P[P_AT_REST:P_AT_REST + 3])
        for i in range(3):
            z[i] = (1.0 - alpha) * z[i] + alpha * (F[i] + noise[i])


@njit(cache=True)
def weld_force(F_Jc, q, at_rest):
    """``sensors.weld_force_in_world``: the weld's reaction (tool frame) rotated into the world, or
    the load at rest before the plant's first step (a reaction of exactly zero)."""
    if F_Jc[0] == 0.0 and F_Jc[1] == 0.0 and F_Jc[2] == 0.0:
        return at_rest.copy()
    s2, c2, s, c = math.sin(q[1]), math.cos(q[1]), math.sin(q[2] + q[5]), math.cos(q[2] + q[5])
    f0, f1, f2 = F_Jc[0], F_Jc[1], F_Jc[2]
    return np.array([-c * f0 + s * f1, c2 * (s * f0 + c * f1) + s2 * f2, s2 * (s * f0 + c * f1) - c2 * f2])
