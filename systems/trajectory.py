"""The planned motion: joint plans (section 4) and their task-space reference x_r."""
from __future__ import annotations

from dataclasses import dataclass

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


# --- Plan feasibility (ERRATA R6) -------------------------------------------------------------------

QUINTIC_PEAK_VELOCITY = 15.0 / 8.0          # max ds/dtau of 10 tau^3 - 15 tau^4 + 6 tau^5 (at tau = 1/2)
QUINTIC_PEAK_ACCELERATION = 10.0 / np.sqrt(3.0)   # max |d2s/dtau2| (at tau = 1/2 -+ sqrt(3)/6)


def joint_limits(plant):
    """(velocity, effort) limits of the URDF as the plant holds them [m/s, rad/s; N, N m].  Drake
    clamps actuation at the effort limit but does not enforce the velocity limit."""
    vel = np.asarray(plant.GetVelocityUpperLimits(), dtype=float)
    eff = np.array([plant.get_joint_actuator(i).effort_limit() for i in plant.GetJointActuatorIndices()])
    return vel, eff


@dataclass
class PlanCheck:
    """A joint plan against the joint limits, over its samples."""
    feasible: bool
    velocity_ratio: np.ndarray      # max |qd| / velocity limit, per joint
    effort_ratio: np.ndarray        # max |D qdd + C qd + G| / effort limit, per joint
    velocity_time: np.ndarray       # s, where each maximum is reached
    effort_time: np.ndarray
    messages: list                  # one line per violated limit

    def __str__(self) -> str:
        return "plan within the joint limits" if self.feasible else "; ".join(self.messages)


def check_plan(plan, duration: float, model, velocity_limits, effort_limits, dt: float = 0.01) -> PlanCheck:
    """The plan ``plan(t) -> (q, qd, qdd)`` sampled every ``dt`` over [0, duration] against the
    velocity limits and the effort needed to follow it: the inverse dynamics of the model (arm and
    nominal payload), D(q) qdd + C(q, qd) qd + G(q), i.e. the static load plus the inertial estimate
    (friction and disturbance are below 100 N or N m and left out)."""
    times = np.append(np.arange(0.0, duration, dt), duration)
    qd_max, tau_max = np.zeros(6), np.zeros(6)
    qd_t, tau_t = np.zeros(6), np.zeros(6)
    for t in times:
        q, qd, qdd = plan(t)
        tau = np.abs(model.joint_forces(q, qd, qd, qdd))
        a = np.abs(qd)
        qd_t, tau_t = np.where(a > qd_max, t, qd_t), np.where(tau > tau_max, t, tau_t)
        qd_max, tau_max = np.maximum(qd_max, a), np.maximum(tau_max, tau)
    vr = qd_max / np.asarray(velocity_limits, dtype=float)
    er = tau_max / np.asarray(effort_limits, dtype=float)
    msgs = []
    for i, name in enumerate(kin.JOINT_NAMES):
        unit = "m/s" if kin.JOINT_IS_PRISMATIC[i] else "rad/s"
        if vr[i] > 1.0:
            msgs.append(f"{name}: |qd| {qd_max[i]:.4g} {unit} > limit {velocity_limits[i]:.4g} at t = {qd_t[i]:.3g} s")
        if er[i] > 1.0:
            unit = "N" if kin.JOINT_IS_PRISMATIC[i] else "N m"
            msgs.append(f"{name}: |tau| {tau_max[i]:.4g} {unit} > limit {effort_limits[i]:.4g} at t = {tau_t[i]:.3g} s")
    return PlanCheck(not msgs, vr, er, qd_t, tau_t, msgs)


def minimum_quintic_duration(q0, q1, model, velocity_limits, effort_limits, dt: float = 0.01,
                             tol: float = 1e-3) -> float:
    """The shortest rest-to-rest quintic q0 -> q1 that keeps every joint within its limits [s].

    The velocity limit has a closed form, T >= 15/8 max_i |q1_i - q0_i| / v_i; the effort limit is
    found by bisection on ``check_plan`` above it (the inertial part falls as 1 / T^2)."""
    d = np.abs(np.asarray(q1, dtype=float) - np.asarray(q0, dtype=float))
    T_v = QUINTIC_PEAK_VELOCITY * float(np.max(d / np.asarray(velocity_limits, dtype=float)))

    def ok(T):
        r = check_plan(lambda t: quintic(t, q0, q1, T), T, model, np.full(6, np.inf), effort_limits, dt)
        return r.feasible

    if ok(T_v):
        return T_v
    lo, hi = T_v, 2.0 * T_v
    while not ok(hi):
        lo, hi = hi, 2.0 * hi
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if ok(mid) else (mid, hi)
    return hi


# --- The place task's plan (issue 13; docs/contact.md) ------------------------------------------------

def quintic_hermite(t: float, T: float, p0: float, v0: float, p1: float, v1: float):
    """The quintic from (p0, v0, 0) at t = 0 to (p1, v1, 0) at t = T (zero accelerations at both
    ends): (p, pd, pdd) at t in [0, T]."""
    tau = min(max(t / T, 0.0), 1.0)
    d = p1 - p0
    # p(tau) = p0 + v0 T tau + c3 tau^3 + c4 tau^4 + c5 tau^5 with p, pd, pdd matched at tau = 1
    c3 = 10 * d - (6 * v0 + 4 * v1) * T
    c4 = -15 * d + (8 * v0 + 7 * v1) * T
    c5 = 6 * d - (3 * v0 + 3 * v1) * T
    p = p0 + v0 * T * tau + c3 * tau ** 3 + c4 * tau ** 4 + c5 * tau ** 5
    pd = v0 + (3 * c3 * tau ** 2 + 4 * c4 * tau ** 3 + 5 * c5 * tau ** 4) / T
    pdd = (6 * c3 * tau + 12 * c4 * tau ** 2 + 20 * c5 * tau ** 3) / T ** 2
    return p, pd, pdd


@dataclass(frozen=True)
class PlacePlan:
    """The place task's joint plan: a rest-to-rest quintic from ``q_init`` to ``q_above`` (the load
    hovering above the bed) over ``T_approach``; then the lift alone (J_y's lift column is e_z, so x,
    y and the tool yaw stay exactly as planned) descends: a quintic to ``creep_height`` above the
    touching height ``q1_touch`` ending at the creep speed (``T_descend``), the creep at constant
    ``creep_speed`` to the touch, and a deceleration to rest ``depth`` below it (over 2 depth /
    creep_speed, the average speed of the stop being half the creep's); it holds there until
    ``t_lift`` and lifts back to ``q_above`` over ``T_lift``.  Call it: t -> (q, qd, qdd)."""
    q_init: tuple
    q_above: tuple
    T_approach: float           # s
    T_descend: float            # s, hover -> creep start
    q1_touch: float             # m, the lift's position when the feet touch the bed
    creep_height: float         # m, above the touch, where the creep starts
    creep_speed: float          # m/s
    depth: float                # m, the plan's end below the touch
    t_lift: float               # s
    T_lift: float               # s

    @property
    def t_creep(self) -> float:
        """s, the creep starts."""
        return self.T_approach + self.T_descend

    @property
    def t_touch(self) -> float:
        """s, the plan's feet reach the bed's surface."""
        return self.t_creep + self.creep_height / self.creep_speed

    @property
    def t_press(self) -> float:
        """s, the plan comes to rest ``depth`` below the surface."""
        return self.t_touch + 2 * self.depth / self.creep_speed

    @property
    def t_end(self) -> float:
        """s, the lift-off ends and the plan holds."""
        return self.t_lift + self.T_lift

    def __call__(self, t: float):
        q0, qa = np.asarray(self.q_init, float), np.asarray(self.q_above, float)
        if t < self.T_approach:
            return quintic(t, q0, qa, self.T_approach)
        q, qd, qdd = qa.copy(), np.zeros(6), np.zeros(6)
        top, v = qa[0], -self.creep_speed
        start = self.q1_touch + self.creep_height
        press = self.q1_touch - self.depth
        if t < self.t_creep:
            q[0], qd[0], qdd[0] = quintic_hermite(t - self.T_approach, self.T_descend, top, 0.0, start, v)
        elif t < self.t_touch:
            q[0], qd[0] = start + v * (t - self.t_creep), v
        elif t < self.t_press:
            q[0], qd[0], qdd[0] = quintic_hermite(t - self.t_touch, self.t_press - self.t_touch,
                                                  self.q1_touch, v, press, 0.0)
        elif t < self.t_lift:
            q[0] = press
        elif t < self.t_end:
            q[0], qd[0], qdd[0] = quintic_hermite(t - self.t_lift, self.T_lift, press, 0.0, top, 0.0)
        return q, qd, qdd
