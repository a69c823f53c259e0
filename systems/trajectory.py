"""The planned motion: joint plans (section 4) and their task-space reference x_r."""
from __future__ import annotations

import numpy as np
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin


def quintic(t, q0, q1, duration):
    """Rest-to-rest quintic from q0 to q1 over ``duration``, then hold: (q, qd, qdd)."""
    q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
    tau = min(max(t / duration, 0.0), 1.0)
    d = q1 - q0
    s = 10 * tau ** 3 - 15 * tau ** 4 + 6 * tau ** 5
    if 0.0 < t < duration:
        sd = (30 * tau ** 2 - 60 * tau ** 3 + 30 * tau ** 4) / duration
        sdd = (60 * tau - 180 * tau ** 2 + 120 * tau ** 3) / duration ** 2
    else:
        sd = sdd = 0.0
    return q0 + s * d, sd * d, sdd * d


# Section 4's explicit desired trajectory as offsets from home (ERRATA E2): mm and degrees in the paper.
_CUBIC = np.array([0.2e-3, 0.0, 0.0, 7e-3, 7e-3, np.radians(0.005)])
_TRIG = np.radians(0.1)


def paper_cubic(t, q_home=kin.Q_HOME):
    """q_d = q_home + [0.2 t^3 mm, 0.1 deg sin t, 0.1 deg cos t, 7 t^3 mm, 7 t^3 mm, 0.005 deg t^3]."""
    q = q_home + _CUBIC * t ** 3
    qd = 3 * _CUBIC * t ** 2
    qdd = 6 * _CUBIC * t
    q[1] += _TRIG * np.sin(t)
    qd[1] += _TRIG * np.cos(t)
    qdd[1] -= _TRIG * np.sin(t)
    q[2] += _TRIG * np.cos(t)
    qd[2] -= _TRIG * np.sin(t)
    qdd[2] -= _TRIG * np.cos(t)
    return q, qd, qdd


def task_reference(q, qd, qdd, frame: str = "tool"):
    """x_r, xdot_r = J qd, xddot_r = J qdd + Jdot qd for a joint plan point."""
    J = kin.task_jacobian(q, frame)
    return kin.task_coordinates(q, frame), J @ qd, J @ qdd + kin.task_hessian_bilinear(q, qd, qd, frame)


class PlanReference(LeafSystem):
    """The trajectory source of figure 5: a joint plan and its task-space image.

    ``plan(t) -> (q, qd, qdd)``.
    Outputs: q_r, v_r, a_r (6, joint), x_r, xdot_r, xddot_r (6, task coordinates), state_r (12: q_r, v_r)
    """

    def __init__(self, plan, frame: str = "tool"):
        super().__init__()
        self._plan, self._frame = plan, frame
        self._memo_t, self._memo = None, None
        names = ("q_r", "v_r", "a_r", "x_r", "xdot_r", "xddot_r")
        for i, name in enumerate(names):
            self.DeclareVectorOutputPort(name, 6, lambda c, o, i=i: o.SetFromVector(self.at(c.get_time())[i]),
                                         prerequisites_of_calc={self.time_ticket()})
        self.DeclareVectorOutputPort("state_r", 12, lambda c, o: o.SetFromVector(
            np.concatenate(self.at(c.get_time())[:2])), prerequisites_of_calc={self.time_ticket()})

    def at(self, t: float):
        """(q, qd, qdd, x, xd, xdd) at time t, computed once per distinct t."""
        if t != self._memo_t:
            q, qd, qdd = self._plan(t)
            self._memo = (q, qd, qdd, *task_reference(q, qd, qdd, self._frame))
            self._memo_t = t
        return self._memo
