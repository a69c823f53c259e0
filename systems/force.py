"""Force loop (paper eq. 25) and the selection mixer (eq. 26)."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin


def force_law(F_d, F_e, K_fp):
    """Eq. (25): F_f = F_d + K_fp (F_d - F_e)."""
    return F_d + K_fp * (F_d - F_e)


PAPER_TASK_S = (1.0, 1.0, 0.0, 0.0, 0.0, 1.0)
"""Eq. (26)'s selection in task space (ERRATA R3; docs/readings.md section 1.4), on
y = [p_x, p_y, p_z, theta_x, theta_a, sigma], 1 = position axis: the task image of the paper's force
joints, the lift (1), the luff (2) and the wrist (6).  J_y's lift column is exactly e_z for every q,
the luff's is l e_z + e_theta_x (l = q45 + a6), so the two span {z, theta_x}; the wrist's is
e_theta_a - a6 e_x, and a unit theta_a with the tool point held is 1.12 wrist and -0.12 slew.  The
position joints (slew, telescope 1 and 2) span {x, y, sigma}.  Force control along z, theta_x and
theta_a; position control along x, y and sigma."""

R3_TASK_S = (1.0, 1.0, 0.0, 1.0, 0.0, 1.0)
"""ERRATA R3's reading: force control along z and theta_a only, the boom's pitch theta_x kept under
position control.  Equal to PAPER_TASK_S at the paper's Lambda = 1e-4; with Lambda = 40 and the lift
starting on its lower stop (the paper's home) it lets z run away (docs/readings.md sections 1.4, 8)."""

# The reading `paper` takes (docs/readings.md): force control along z only, the one task direction of
# the force joints {1, 2, 6} that the force reference of eq. 25 covers (F_d is a force, with no moment;
# under force control theta_x and theta_a would get no feedback at all).
Z_FORCE_S = (1.0, 1.0, 0.0, 1.0, 1.0, 1.0)

MIXING = ("literal", "additive", "task", "task_additive")


def hybrid_task_force(F_model, F_reach, F_f, F_d, S, mode: str = "task") -> np.ndarray:
    """Eq. (26) in task space (Raibert-Craig; ERRATA R3).  Task forces on y [N, N m].

    F_model = D_y delta_ddot + C_y delta_dot + G_y of the full nominal model (arm + payload, R2);
    F_reach the reaching term W rho(s) of eq. (24); F_f, F_d (3, N) the force loop's output and
    reference at the tool point, whose task image is [F; 0, 0, 0]; S (6) the task selection.
    ``task``:          F = F_model + S F_reach + (I - S) [F_f - F_d; 0]
    ``task_additive``: F = F_model + F_reach + (I - S) [F_f - F_d; 0]
    F_d is subtracted because the model already carries the payload (G_y holds its weight and D_y
    its inertia, the same m (xddot_r + g) that F_d stands for): on a force axis only the force
    loop's feedback K_fp (F_d - F_e) is added (docs/readings.md section 1).  In ``task`` the
    Lambda terms of delta belong to the position feedback too: systems.sliding_mode.task_space_law
    evaluates F_model with S Lambda.
    """
    S = np.asarray(S, dtype=float)
    dF = np.zeros(6)
    dF[:3] = np.asarray(F_f, dtype=float) - np.asarray(F_d, dtype=float)
    if mode == "task":
        return F_model + S * F_reach + (1.0 - S) * dF
    if mode == "task_additive":
        return F_model + F_reach + (1.0 - S) * dF
    raise ValueError(f"task mixing must be 'task' or 'task_additive', got {mode!r}")


def selection_mix(tau_p, tau_f, S, mode: str = "additive"):
    """Eq. (26) on joint forces (the joint-space readings).  S is the diagonal (1 = position-controlled
    joint).  The task-space readings are ``hybrid_task_force``, computed inside
    systems.sliding_mode.SlidingModeController.

    ``literal``:  tau = S tau_p + (I - S) tau_f, with tau_p = J^T F_p and tau_f = J^T F_f.
    ``additive``: tau = tau_p + (I - S) tau_f: the force-controlled joints get the force loop on top
    of the position law.  The position law's model leaves the payload out, and the force loop carries
    it; the literal form would leave the arm's own weight (92 kN on the lift) unsupported on the
    force-controlled joints, since F_f is only the end-effector force.
    """
    S = np.asarray(S, dtype=float)
    if mode == "literal":
        return S * tau_p + (1.0 - S) * tau_f
    if mode == "additive":
        return tau_p + (1.0 - S) * tau_f
    raise ValueError(f"mixing mode must be 'literal' or 'additive', got {mode!r}")


def selection_matrices(S, mode: str = "additive"):
    """Eq. (26) as two gains: tau = S_p tau_p + S_f tau_f (``selection_mix`` as matrices)."""
    S = np.asarray(S, dtype=float)
    if mode not in ("literal", "additive"):
        raise ValueError(f"mixing mode must be 'literal' or 'additive', got {mode!r}")
    return np.diag(S if mode == "literal" else np.ones_like(S)), np.diag(1.0 - S)


def force_law_matrix(K_fp) -> np.ndarray:
    """Eq. (25) as a gain on [F_d, F_e] (6): F_f = (1 + K_fp) F_d - K_fp F_e (3x6)."""
    return np.hstack([(1.0 + K_fp) * np.eye(3), -K_fp * np.eye(3)])


def saturate(tau, limits):
    """Clip at the actuator limits; returns (tau, saturated flags as 0/1)."""
    clipped = np.clip(tau, -limits, limits)
    return clipped, (np.abs(tau) > limits).astype(float)


class ForceController(LeafSystem):
    """Eq. (25) on the end-effector force, and its joint forces tau_f = J_v^T F_f, as a periodic
    discrete controller (zero-order hold, like the position loop; an initialization event makes the
    outputs valid at t = 0).

    Inputs:  F_d (3, N, desired force of the tool on the payload, world frame), F_e (3, N, measured),
             state (12)
    Outputs: F_f (3, N), tau_f (6, N or N m: the translational tool Jacobian's transpose times F_f)
    """

    def __init__(self, K_fp=0.5, frame: str = "tool", period: float = 1e-3):
        super().__init__()
        self._K = np.broadcast_to(np.asarray(K_fp, dtype=float), (3,)).copy()
        self._frame = frame
        self._F_d = self.DeclareVectorInputPort("F_d", 3)
        self._F_e = self.DeclareVectorInputPort("F_e", 3)
        self._state = self.DeclareVectorInputPort("state", 12)
        self.DeclareDiscreteState(9)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        self.DeclareInitializationDiscreteUpdateEvent(self._update)
        self.DeclareVectorOutputPort("F_f", 3, lambda c, o: o.SetFromVector(c.get_discrete_state_vector().value()[:3]),
                                     prerequisites_of_calc={self.xd_ticket()})
        self.DeclareVectorOutputPort("tau_f", 6, lambda c, o: o.SetFromVector(
            c.get_discrete_state_vector().value()[3:]), prerequisites_of_calc={self.xd_ticket()})

    def _update(self, context, discrete_state):
        q = self._state.Eval(context)[:6]
        F_f = force_law(self._F_d.Eval(context), self._F_e.Eval(context), self._K)
        discrete_state.set_value(np.concatenate([F_f, kin.geometric_jacobian(q, self._frame)[:3].T @ F_f]))


class SelectionMixer(LeafSystem):
    """Eq. (26) with saturation at the actuator limits.

    Inputs:  tau_p (6), tau_f (6)   [N or N m per joint]
    Outputs: tau (6, saturated), saturated (6: 1 where the actuator hit its limit this step)
    S defaults to the paper's: joints 1, 2, 6 force-controlled, 3, 4, 5 position-controlled.
    """

    PAPER_S = (0.0, 0.0, 1.0, 1.0, 1.0, 0.0)

    def __init__(self, effort_limits, S=PAPER_S, mode: str = "additive"):
        super().__init__()
        selection_mix(np.zeros(6), np.zeros(6), S, mode)      # validates mode
        self._S = np.asarray(S, dtype=float)
        self._limits = np.asarray(effort_limits, dtype=float)
        self._mode = mode
        self._tau_p = self.DeclareVectorInputPort("tau_p", 6)
        self._tau_f = self.DeclareVectorInputPort("tau_f", 6)
        self.DeclareVectorOutputPort("tau", 6, lambda c, o: o.SetFromVector(self._mix(c)[0]))
        self.DeclareVectorOutputPort("saturated", 6, lambda c, o: o.SetFromVector(self._mix(c)[1]))

    def _mix(self, context):
        return saturate(selection_mix(self._tau_p.Eval(context), self._tau_f.Eval(context), self._S, self._mode),
                        self._limits)


def expected_payload_force(xddot_r, mass: float, g: float = 9.81) -> np.ndarray:
    """F_I = F_d = m (xddot_r + g z): the force the tool must apply to carry a payload of ``mass``
    along the plan (the tool point's acceleration; the payload's small lever arm is neglected)."""
    return mass * (np.asarray(xddot_r)[:3] + np.array([0.0, 0.0, g]))


class ExpectedForce(LeafSystem):
    """The force reference of figure 5: F_I (eq. 12) and F_d (eq. 25) for the nominal payload.

    Input: xddot_r (6).  Output: F_d (3, N, world frame).
    """

    def __init__(self, payload_mass: float, g: float = 9.81):
        super().__init__()
        self._m, self._g = float(payload_mass), g
        self._a = self.DeclareVectorInputPort("xddot_r", 6)
        self.DeclareVectorOutputPort("F_d", 3, lambda c, o: o.SetFromVector(
            expected_payload_force(self._a.Eval(c), self._m, self._g)))
