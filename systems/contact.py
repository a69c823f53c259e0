"""Placing the load (issue 13): the compensated wrist force, the bed's contact force and the place
supervisor (docs/contact.md).

Convention (eq. 25's, systems.sensors.ForceSensor): a wrist force is the force the tool applies on
the load, world frame, +z up.  Newton for the load of true mass m, proper acceleration
a_p = a - g (what an accelerometer on it reads) and the bed's force F_c on it:

    m a = F_tool + F_c + m g    =>    F_tool = m a_p - F_c                              (wrist eq. 1)

The wrist sensor compensated with the controllers' model mass m^ (``compensated_wrist_force``)

    F_e = F_tool - m^ a_p = -F_c + (m - m^) a_p                                         (wrist eq. 2)

is minus the bed's force when the model is right (a payload error shows up as a bias (m - m^) a_p,
about (m - m^) g at rest, as on a machine whose sensor is not tared), and its estimate of the
normal force the load presses on the bed with is F_est = -F_e,z.  Eq. 25 on it is unchanged:
F_f = F_d + K_fp (F_d - F_e), with the contact reference F_d = [0, 0, -F_set] (the tool presses the
load down with F_set beyond carrying it; the model of the position loop carries the load itself).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin
from heavyarm.systems.sensors import weakly

APPROACH, DESCEND, RAMP, HOLD, LIFT = range(5)
PHASES = ("approach", "descend", "ramp", "hold", "lift-off")
POSITION_S = (1.0,) * 6


def compensated_wrist_force(F_tool, a_proper, m_model: float) -> np.ndarray:
    """(wrist eq. 2): the wrist force F_tool [N] less the load's gravity and inertia m^ a_p (a_proper [m/s^2],
    the load's proper acceleration, in the same frame): -F_c when m^ is the load's mass."""
    return np.asarray(F_tool, float) - m_model * np.asarray(a_proper, float)


def contact_reference(F_set: float) -> np.ndarray:
    """Eq. 25's reference for pressing the load on the bed with F_set [N]: the tool's extra force
    [0, 0, -F_set] (world, tool-on-load convention)."""
    return np.array([0.0, 0.0, -float(F_set)])


def set_point(t: float, t_contact: float, F_hold: float, ramp_time: float, t_lift: float) -> float:
    """The force set point [N]: a linear ramp 0 -> F_hold over ``ramp_time`` from contact, F_hold,
    then a ramp back to 0 over ``ramp_time`` ending at lift-off ``t_lift`` (0 before contact and from
    lift-off on)."""
    if t < t_contact or t >= t_lift:
        return 0.0
    up = 1.0 if ramp_time <= 0 else min(1.0, (t - t_contact) / ramp_time)
    down = 1.0 if ramp_time <= 0 else min(1.0, max(0.0, (t_lift - t) / ramp_time))
    return F_hold * min(up, down)


@dataclass(frozen=True)
class SupervisorParams:
    """The place supervisor's settings (scenario ``place``)."""
    t_descend: float            # s, the approach ends and the descent starts
    t_lift: float               # s, lift-off: position control again, the plan lifts the load
    threshold: float            # N, F_est above this ...
    debounce: int               # ... for this many consecutive periods is contact
    F_hold: float               # N, the force set point
    ramp_time: float            # s, of the set point's ramps up and down
    force_S: tuple              # task selection under force control (1 = position axis)


STATE_SIZE = 4 + 6 + 3 + 1      # [phase, count, t_contact, F_set], S (6), F_d (3), z_offset


def supervisor_step(state: np.ndarray, t: float, F_est: float, p: SupervisorParams, z_gap=None) -> np.ndarray:
    """One period of the supervisor: the phase machine approach -> descend -> ramp -> hold -> lift-off.

    ``state`` = [phase, count, t_contact, F_set, S (6), F_d (3), z_offset] (``STATE_SIZE``).  Contact
    is F_est > threshold for ``debounce`` consecutive periods of the descent; it switches the
    selection to ``force_S`` and starts the set point's ramp.  From ``t_lift`` on the selection is
    position again whatever happened (a descent that never touched lifts off too).

    The switch back to position control is bumpless: under force control z went where the bed let
    it, not where the plan (``depth`` below the touch) is, and a position loop handed the plan's z
    would drive the load into the bed.  ``z_gap()`` (called only at that switch) returns the measured
    tool z minus the reference z_d [m]; it is kept as ``z_offset``, added to z_d from then on, so
    position control resumes from where the load is and follows the plan's lift from there.
    """
    phase, count, t_c = int(state[0]), int(state[1]), float(state[2])
    was_force = phase in (RAMP, HOLD)
    z_offset = float(state[13])
    if phase == APPROACH and t >= p.t_descend:
        phase = DESCEND
    if phase == DESCEND:
        count = count + 1 if F_est > p.threshold else 0
        if count >= p.debounce:
            phase, t_c = RAMP, t
    if phase == RAMP and t - t_c >= p.ramp_time:
        phase = HOLD
    if t >= p.t_lift:
        phase = LIFT
        if was_force and z_gap is not None:
            z_offset = float(z_gap())
    F_set = set_point(t, t_c, p.F_hold, p.ramp_time, p.t_lift) if phase in (RAMP, HOLD) else 0.0
    S = p.force_S if phase in (RAMP, HOLD) else POSITION_S
    return np.concatenate([[phase, count, t_c, F_set], S, contact_reference(F_set), [z_offset]])


def initial_supervisor_state() -> np.ndarray:
    """At rest in the approach: no contact yet (t_contact is read only once contact is detected), no set
    point, position control.  Every entry finite: the logs read the state through gains."""
    return np.concatenate([[APPROACH, 0, 0.0, 0.0], POSITION_S, np.zeros(3), [0.0]])


def contact_events(t, phase, F_est, threshold: float, debounce: int, dt: float, force_axes=("z",),
                   selection: bool = True) -> list:
    """The supervisor's switches, from its logged phase: [(t, name, detail)] for contact detection,
    the selection's switches (``selection``: for a controller that has one, the hybrid ones), the
    hold and the lift-off."""
    events = []
    phase = np.rint(np.asarray(phase)).astype(int)
    axes = ", ".join(force_axes)
    for k in np.flatnonzero(np.diff(phase)) + 1:
        a, b, tk = phase[k - 1], phase[k], float(t[k])
        if b == DESCEND:
            events.append((tk, "descend", "approach done, descending under position control"))
        elif b == RAMP:
            events.append((tk, "contact", f"F_est {F_est[k]:.0f} N > threshold {threshold:g} N for "
                                          f"{debounce} periods ({debounce * dt * 1e3:g} ms)"))
            if selection:
                events.append((tk, "selection", f"{axes} -> force"))
        elif b == HOLD:
            events.append((tk, "hold", "set point reached its hold value"))
        elif b == LIFT:
            if a in (RAMP, HOLD) and selection:
                events.append((tk, "selection", f"{axes} -> position"))
            events.append((tk, "lift-off", "position control, the plan lifts the load"
                                           + ("" if a in (RAMP, HOLD) else " (no contact was detected)")))
    return events


class PlaceSupervisor(LeafSystem):
    """The place task's supervisor (issue 13 item 3): a periodic discrete phase machine
    (``supervisor_step``) on the contact force estimate.

    Inputs: F_est (1, N: the compensated wrist sensor's estimate of the normal force on the bed),
            state (12: the measured joint state), x_d (6: the position loop's reference), the two
            read only at the switch back to position control (``supervisor_step``'s z_gap)
    Output: state (``STATE_SIZE``: [phase, count, t_contact, F_set], the task selection S (6) of
            eq. 26, the contact reference F_d (3, N) of eq. 25, the z reference's offset [m]), held
            between updates
    """

    def __init__(self, params: SupervisorParams, period: float):
        super().__init__()
        self._p = params
        self._F = self.DeclareVectorInputPort("F_est", 1)
        self._state = self.DeclareVectorInputPort("state", 12)
        self._x_d = self.DeclareVectorInputPort("x_d", 6)
        index = self.DeclareDiscreteState(initial_supervisor_state())
        self.DeclareStateOutputPort("state", index)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, discrete_state):
        def z_gap():
            return kin.task_coordinates(self._state.Eval(context)[:6])[2] - self._x_d.Eval(context)[2]
        discrete_state.set_value(supervisor_step(context.get_discrete_state_vector().value(), context.get_time(),
                                                 float(self._F.Eval(context)[0]), self._p, z_gap))


class WristForceSensor(LeafSystem):
    """The wrist F/T sensor with its gravity and inertia compensation (wrist eqs. 1-2 of the module docstring).

    Inputs:  reaction_forces (MultibodyPlant's; the payload weld's is the tool's force on the load, in
             the load's frame), a_proper (3, m/s^2: a Drake Accelerometer at the load's centre of mass,
             in the load's frame), state (12: the actuated joints; the load's frame is the tool frame)
    Output:  F (6, N, world frame): the raw wrist force F_tool and the compensated F_e = F_tool - m^ a_p
    Before the plant's first step the weld's reaction reads exactly zero: the output is then the load
    hanging still (raw m^ g up, compensated 0).
    """

    def __init__(self, plant, m_model: float, weld_name: str = "payload_weld", g: float = 9.81):
        super().__init__()
        self._joint = int(plant.GetJointByName(weld_name).index())
        self._m = float(m_model)
        self._rest = np.array([0.0, 0.0, m_model * g, 0.0, 0.0, 0.0])
        self._reaction = self.DeclareAbstractInputPort("reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._a = self.DeclareVectorInputPort("a_proper", 3)
        self._state = self.DeclareVectorInputPort("state", 12)
        self.DeclareVectorOutputPort("F", 6, weakly(self._calc), prerequisites_of_calc={self._state.ticket()})

    def _calc(self, context, output):
        F = self._reaction.Eval(context)[self._joint].translational()
        if not F.any():
            output.SetFromVector(self._rest)
            return
        R = kin.tool_rotation(self._state.Eval(context)[:6])
        output.SetFromVector(np.concatenate([R @ F, R @ compensated_wrist_force(F, self._a.Eval(context), self._m)]))


def contact_summary(results, body_index) -> np.ndarray:
    """[F_x, F_y, F_z (N, world: the whole contact force on ``body_index``), penetration (m, the deepest)]
    from a MultibodyPlant's ContactResults (point contact)."""
    out = np.zeros(4)
    for i in range(results.num_point_pair_contacts()):
        info = results.point_pair_contact_info(i)
        f = info.contact_force()            # on body B, world frame
        if info.bodyB_index() == body_index:
            out[:3] += f
        elif info.bodyA_index() == body_index:
            out[:3] -= f
        else:
            continue
        out[3] = max(out[3], info.point_pair().depth)
    return out


class ContactMonitor(LeafSystem):
    """The bed's true force on the load, from the plant's contact results (for the logs only).

    Input:  contact_results (MultibodyPlant's), state (12: as a prerequisite only, so the output is
            computed once per plant step)
    Output: contact (4: F_x, F_y, F_z [N, world, on the load], penetration [m, the deepest foot])
    """

    def __init__(self, plant, body_name: str = "payload"):
        super().__init__()
        self._body = plant.GetBodyByName(body_name).index()
        self._results = self.DeclareAbstractInputPort("contact_results",
                                                      plant.get_contact_results_output_port().Allocate())
        self._state = self.DeclareVectorInputPort("state", 12)
        self.DeclareVectorOutputPort("contact", 4, weakly(self._calc), prerequisites_of_calc={self._state.ticket()})

    def _calc(self, context, output):
        output.SetFromVector(contact_summary(self._results.Eval(context), self._body))
