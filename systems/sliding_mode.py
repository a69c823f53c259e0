"""Sliding-mode position controller in task space (paper eqs. 14-24; ERRATA J1-J4, S1-S4).

Task space (the closing note of the control-systems issue writes this out)
-------------------------------------------------------------------------
y = [p (tool point, 3), theta_x = q2, theta_a = q3 + q6, sigma = dq4 - dq5]  (``task_coordinates``).
The first five are the arm's five pose coordinates; sigma is the telescope split, which no pose
observes.  J_y = dy/dq is square and invertible in the joint ranges, so eq. (10) is well posed with
J+ = J_y^-1 and nothing singular is inverted; D_y = J_y^-T D J_y^-1 is positive definite.

    e = y_d - y                               (14)
    delta_dot = ydot_d + Lambda e             (15)
    s = delta_dot - ydot = e_dot + Lambda e   (17)
    delta_ddot = yddot_d + Lambda e_dot
    F_p = D_y delta_ddot + C_y delta_dot + G_y + W rho(s)           (24)

with D_y, C_y, G_y of eq. (10).  Evaluated in joint space, exactly:
    qdot_r = J_y^-1 delta_dot,   qddot_r = J_y^-1 (delta_ddot - Jdot_y(q, qdot) qdot_r)
    tau_p = J_y^T F_p = D qddot_r + C(q, qdot) qdot_r + G + J_y^T W rho(s)
(systems.dynamics.ArmModel.joint_forces evaluates D a + C(q, v) w + G with two Drake calls).
``reaching_scale``: "force" uses W = I (eq. 24 as printed: rho is a force, the paper's eps = 35 N);
"inertia" uses W = D_y, so that the closed loop is ds/dt = -rho(s) on every axis, unit-consistent
with the scalar reaching study of ERRATA section S.  Everything else is identical between laws.
"""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.reaching_laws import ReachingLawParams, make_reaching_law

SCALES = ("force", "inertia")


def sliding_surface(y_d, ydot_d, y, ydot, Lambda):
    """(e, e_dot, s) of eqs. (14), (17)."""
    e = y_d - y
    e_dot = ydot_d - ydot
    return e, e_dot, e_dot + Lambda * e


def task_space_law(model: ArmModel, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale: str = "force",
                   frame: str = "tool"):
    """Eq. (24) for state (q, v).  Returns (tau_p, s, J_y); F_p = J_y^-T tau_p.

    Two structured solves with J_y and one inverse-dynamics evaluation per call.
    """
    y, J = kin.task_kinematics(q, frame)
    e, e_dot, s = sliding_surface(y_d, ydot_d, y, J @ v, Lambda)
    delta_dot = ydot_d + Lambda * e
    delta_ddot = yddot_d + Lambda * e_dot
    qdot_r = kin.solve_task_jacobian(J, delta_dot)
    r = rho(s)
    acc = delta_ddot - kin.task_hessian_bilinear(q, v, qdot_r, frame)
    if scale == "inertia":       # W = D_y: D J^-1 (acc + rho)
        tau_p = model.joint_forces(q, v, qdot_r, kin.solve_task_jacobian(J, acc + r))
    else:                        # W = I: J^T rho
        tau_p = model.joint_forces(q, v, qdot_r, kin.solve_task_jacobian(J, acc)) + J.T @ r
    return tau_p, s, J


class SlidingModeController(LeafSystem):
    """Eqs. (14)-(24) as a periodic discrete controller (zero-order hold, default 1 ms).

    Inputs:  x_d, xdot_d, xddot_d (6: task coordinates, see the module docstring; m, rad and rates),
             state (12: plant q [m, rad] and v [m/s, rad/s]),
             F_f (3, N, only with ``force_input``: the force loop's end-effector force, eq. 25)
    Outputs: tau_p (6: joint forces J_y^T F_p [N, N m]), s (6: [m/s, rad/s]),
             F_p (6: task force [N, N m], unless ``output_F_p`` is False),
             tau_f (6: J_v^T F_f [N, N m], only with ``force_input``: eq. 26's map of the force loop,
             sharing this update's Jacobian)
    held (all of the above, concatenated in that order, read by Drake without a Python call)
    The outputs are held from the last update, so they lag the state by one period; an
    initialization event makes them valid at t = 0.
    """

    def __init__(self, model: ArmModel, law: str = "ipsmc", params: ReachingLawParams | None = None,
                 Lambda=1e-4, period: float = 1e-3, scale: str = "force", frame: str = "tool",
                 output_F_p: bool = True, force_input: bool = False, linear_gain: float = 10.0):
        super().__init__()
        if scale not in SCALES:
            raise ValueError(f"reaching scale must be one of {SCALES}, got {scale!r}")
        self.law = law
        self._model = model
        self._rho = make_reaching_law(law, params or ReachingLawParams(), linear_gain)
        self._Lambda = np.broadcast_to(np.asarray(Lambda, dtype=float), (6,)).copy()
        self._scale, self._frame = scale, frame
        self._x_d = self.DeclareVectorInputPort("x_d", 6)
        self._xdot_d = self.DeclareVectorInputPort("xdot_d", 6)
        self._xddot_d = self.DeclareVectorInputPort("xddot_d", 6)
        self._state = self.DeclareVectorInputPort("state", 12)
        self._F_f = self.DeclareVectorInputPort("F_f", 3) if force_input else None
        self._with_F_p = output_F_p
        names = ["tau_p", "s"] + (["F_p"] if output_F_p else []) + (["tau_f"] if force_input else [])
        self._held = np.zeros(6 * len(names))
        self.held_names = tuple(names)
        index = self.DeclareDiscreteState(6 * len(names))
        # The same held values as one port computed by Drake itself (no Python call when read).
        self.DeclareStateOutputPort("held", index)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        for i, name in enumerate(names):
            self.DeclareVectorOutputPort(
                name, 6, lambda c, o, i=i: o.SetFromVector(c.get_discrete_state_vector().value()[6 * i:6 * i + 6]),
                prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        x = self._state.Eval(context)
        q, v = x[:6], x[6:]
        tau_p, s, J = task_space_law(self._model, q, v, self._x_d.Eval(context), self._xdot_d.Eval(context),
                                     self._xddot_d.Eval(context), self._Lambda, self._rho, self._scale, self._frame)
        h = self._held
        h[:6], h[6:12] = tau_p, s
        k = 12
        if self._with_F_p:
            h[k:k + 6] = np.linalg.solve(J.T, tau_p)
            k += 6
        if self._F_f is not None:
            h[k:k + 6] = J[:3].T @ self._F_f.Eval(context)
        discrete_state.set_value(h)
