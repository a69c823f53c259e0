"""Force-based impedance filter (paper eqs. 12-13)."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import BasicVector, LeafSystem


def expm(A: np.ndarray) -> np.ndarray:
    """Matrix exponential by scaling and squaring of a Taylor series (small matrices)."""
    norm = np.abs(A).sum(axis=1).max()
    k = max(0, int(np.ceil(np.log2(norm))) + 1) if norm > 0 else 0
    X = A / 2.0 ** k
    E, term = np.eye(len(A)), np.eye(len(A))
    for n in range(1, 20):
        term = term @ X / n
        E = E + term
    for _ in range(k):
        E = E @ E
    return E


def impedance_discretization(M_d, B_d, K_d, dt: float):
    """Exact zero-order-hold step of M_d e'' + B_d e' + K_d e = E_f (diagonal, per axis).

    Returns (Ad, Bd) with shapes (n, 2, 2) and (n, 2): [e, e']_{k+1} = Ad [e, e']_k + Bd E_f,k.
    """
    M_d, B_d, K_d = (np.atleast_1d(np.asarray(x, dtype=float)) for x in (M_d, B_d, K_d))
    Ad, Bd = np.empty((len(M_d), 2, 2)), np.empty((len(M_d), 2))
    for i, (m, b, k) in enumerate(zip(M_d, B_d, K_d)):
        aug = np.zeros((3, 3))
        aug[:2, :2] = [[0.0, 1.0], [-k / m, -b / m]]
        aug[1, 2] = 1.0 / m
        E = expm(aug * dt)
        Ad[i], Bd[i] = E[:2, :2], E[:2, 2]
    return Ad, Bd


def impedance_state_space(M_d, B_d, K_d, dt: float):
    """Eqs. (12)-(13) as a discrete state-space system (A, B, C, D) at period ``dt`` (exact ZOH).

    Input u = [x_r, xdot_r, xddot_r (18), F_I (3), F_e (3)]; state z = [e (3), e_dot (3)] with
    e = x_d - x_r on the translational axes; output [x_d, xdot_d, xddot_d (18), e (3)], with
    xddot_d = xddot_r + (E_f - B_d e' - K_d e) / M_d and E_f = F_I - F_e.  The orientation and
    telescope-split axes pass through.
    """
    Ad, Bd = impedance_discretization(np.full(3, M_d), np.full(3, B_d), np.full(3, K_d), dt)
    A, Bf = np.zeros((6, 6)), np.zeros((6, 3))
    for i in range(3):
        idx = [i, 3 + i]
        A[np.ix_(idx, idx)] = Ad[i]
        Bf[idx, i] = Bd[i]
    I3 = np.eye(3)
    B = np.hstack([np.zeros((6, 18)), Bf, -Bf])
    C, D = np.zeros((21, 6)), np.zeros((21, 24))
    D[:18, :18] = np.eye(18)
    C[0:3, 0:3] = I3                      # x_d = x_r + e
    C[6:9, 3:6] = I3                      # xdot_d = xdot_r + e'
    C[12:15, 0:3] = -K_d / M_d * I3       # xddot_d = xddot_r + (E_f - B e' - K e) / M
    C[12:15, 3:6] = -B_d / M_d * I3
    D[12:15, 18:21] = I3 / M_d
    D[12:15, 21:24] = -I3 / M_d
    C[18:21, 0:3] = I3                    # e
    return A, B, C, D


def impedance_step_response(t, E_f: float, M_d: float, B_d: float, K_d: float) -> np.ndarray:
    """Analytic offset e(t) of M e'' + B e' + K e = E_f from rest, overdamped or underdamped."""
    t = np.asarray(t, dtype=float)
    disc = B_d * B_d - 4 * M_d * K_d
    e_inf = E_f / K_d
    if disc > 0:
        r1 = (-B_d + np.sqrt(disc)) / (2 * M_d)
        r2 = (-B_d - np.sqrt(disc)) / (2 * M_d)
        return e_inf * (1 + (r2 * np.exp(r1 * t) - r1 * np.exp(r2 * t)) / (r1 - r2))
    wn = np.sqrt(K_d / M_d)
    zeta = B_d / (2 * np.sqrt(M_d * K_d))
    if disc == 0:
        return e_inf * (1 - (1 + wn * t) * np.exp(-wn * t))
    wd = wn * np.sqrt(1 - zeta ** 2)
    return e_inf * (1 - np.exp(-zeta * wn * t) * (np.cos(wd * t) + zeta * wn / wd * np.sin(wd * t)))


def impedance_transfer(s, M_d: float, B_d: float, K_d: float):
    """H(s) = 1 / (M_d s^2 + B_d s + K_d), eq. (13)."""
    return 1.0 / (M_d * s * s + B_d * s + K_d)


class ImpedanceFilter(LeafSystem):
    """Eqs. (12)-(13): the compliant desired trajectory from the plan and the force error.

    The state is the compliant offset e = x_d - x_r and its rate on the three translational task
    axes, advanced exactly (zero-order hold) every ``period`` s by
        M_d e'' + B_d e' + K_d e = E_f,   E_f = F_I - F_e     (diagonal M_d, B_d, K_d).
    The orientation and telescope-split axes pass through unchanged.

    Inputs:  x_r, xdot_r, xddot_r (6: m, rad; m/s, rad/s; m/s^2, rad/s^2), F_I (3, N), F_e (3, N)
    Outputs: x_d, xdot_d, xddot_d (6), offset (3, m)
    """

    def __init__(self, M_d, B_d, K_d, period: float = 1e-3):
        super().__init__()
        self._M = np.broadcast_to(np.asarray(M_d, dtype=float), (3,)).copy()
        self._B = np.broadcast_to(np.asarray(B_d, dtype=float), (3,)).copy()
        self._K = np.broadcast_to(np.asarray(K_d, dtype=float), (3,)).copy()
        Ad, Bd = impedance_discretization(self._M, self._B, self._K, period)
        # The three axes stacked into one 6x6 step on z = [e (3), e' (3)].
        self._A = np.zeros((6, 6))
        self._Bf = np.zeros((6, 3))
        for i in range(3):
            idx = [i, 3 + i]
            self._A[np.ix_(idx, idx)] = Ad[i]
            self._Bf[idx, i] = Bd[i]
        self._z = self.DeclareDiscreteState(6)
        self._x_r = self.DeclareVectorInputPort("x_r", 6)
        self._xdot_r = self.DeclareVectorInputPort("xdot_r", 6)
        self._xddot_r = self.DeclareVectorInputPort("xddot_r", 6)
        self._F_I = self.DeclareVectorInputPort("F_I", 3)
        self._F_e = self.DeclareVectorInputPort("F_e", 3)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareVectorOutputPort("x_d", 6, self._calc_x_d)
        self.DeclareVectorOutputPort("xdot_d", 6, self._calc_xdot_d)
        self.DeclareVectorOutputPort("xddot_d", 6, self._calc_xddot_d)
        self.DeclareVectorOutputPort("offset", 3, lambda c, o: o.SetFromVector(c.get_discrete_state_vector().value()[:3]))

    def _E_f(self, context):
        return self._F_I.Eval(context) - self._F_e.Eval(context)

    def _update(self, context, discrete_state):
        z = context.get_discrete_state_vector().value()
        discrete_state.set_value(self._A @ z + self._Bf @ self._E_f(context))

    def _calc_x_d(self, context, output):
        x = self._x_r.Eval(context).copy()
        x[:3] += context.get_discrete_state_vector().value()[:3]
        output.SetFromVector(x)

    def _calc_xdot_d(self, context, output):
        x = self._xdot_r.Eval(context).copy()
        x[:3] += context.get_discrete_state_vector().value()[3:]
        output.SetFromVector(x)

    def _calc_xddot_d(self, context, output):
        z = context.get_discrete_state_vector().value()
        x = self._xddot_r.Eval(context).copy()
        x[:3] += (self._E_f(context) - self._B * z[3:] - self._K * z[:3]) / self._M
        output.SetFromVector(x)
