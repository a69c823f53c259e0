"""Sensors: end-effector state in task coordinates, and the end-effector force from the payload weld."""
from __future__ import annotations

import weakref

import numpy as np
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin


def weakly(method):
    """A system's bound ``method`` as a callback (an output port's calc, an event's handler) that
    refers to the system weakly.  pydrake 1.51 keeps a Python system alive for good when a callback
    its C++ side holds refers back to it (a cycle through C++ that Python's garbage collector cannot
    see; ``figure5.Station.release``)."""
    ref = weakref.WeakMethod(method)
    return lambda *args: ref()(*args)


class EndEffectorState(LeafSystem):
    """q, v -> x_e, xdot_e in the controllers' task coordinates (systems.kinematics.task_coordinates).

    Inputs:  state (12: q [m, rad], v [m/s, rad/s])
    Outputs: x_e (6: tool point [m], theta_x, theta_a [rad], sigma [m]), xdot_e (6: their rates)
    """

    def __init__(self, frame: str = "tool"):
        super().__init__()
        self._frame = frame
        self._state = self.DeclareVectorInputPort("state", 12)
        self.DeclareVectorOutputPort("x_e", 6, lambda c, o: o.SetFromVector(
            kin.task_coordinates(self._state.Eval(c)[:6], self._frame)))
        self.DeclareVectorOutputPort("xdot_e", 6, self._calc_xdot)

    def _calc_xdot(self, context, output):
        x = self._state.Eval(context)
        output.SetFromVector(kin.task_jacobian(x[:6], self._frame) @ x[6:])


def weld_joint(plant, weld_name: str = "payload_weld"):
    """(index, at_rest) of the payload weld of ``plant``: the index of its joint in the plant's
    reaction forces and the reading of the payload hanging still, -m_payload g (world frame) [N].
    The weld must hold the payload's own frame at the tool frame (ValueError otherwise)."""
    joint = plant.GetJointByName(weld_name)
    X_PJp = joint.frame_on_parent().GetFixedPoseInBodyFrame()
    if not (np.allclose(joint.frame_on_child().GetFixedPoseInBodyFrame().GetAsMatrix4(), np.eye(4))
            and np.allclose(X_PJp.GetAsMatrix4(), kin.tool_offset(), atol=1e-12)):
        raise ValueError(f"{weld_name} must weld the payload's own frame at the tool frame")
    return int(joint.index()), -joint.child_body().default_mass() * plant.gravity_field().gravity_vector()


def weld_force_in_world(F_Jc, q, at_rest) -> np.ndarray:
    """F_e [N, world frame] from the weld's reaction force ``F_Jc`` (on the payload, in the tool frame)
    at the joint positions ``q``: rotated into the world; ``at_rest`` before the plant's first step
    (a discrete plant reads exactly zero then, and a weld carrying the payload never does)."""
    if not np.any(F_Jc):
        return np.array(at_rest, dtype=float)
    return kin.tool_rotate(q, F_Jc)


class ForceSensor(LeafSystem):
    """The measured end-effector force F_e: the payload weld's reaction, rotated into the world frame.

    Sign convention: F_e is the force the arm (tool) applies on the payload, so a payload hanging
    still reads +m g along world z (4000 N up for the paper's load).
    A discrete plant's reaction forces are those of its last step; before the first step there is
    none (the port reads exactly zero), and the sensor reports the load at rest, -m_payload g (from
    the plant's payload and gravity).  Meant for a discrete plant (sampled output ports).

    Inputs:  reaction_forces (MultibodyPlant's, one SpatialForce per joint, on the child at Jc, in Jc),
             state (12: the plant's; Jc is the tool frame, whose rotation is kinematics.tool_rotation(q))
    Outputs: F_e (3, N, world frame), optionally low-pass filtered with time constant ``tau_filter``
             [s] (a first-order discrete filter at ``period``; 0 for none)
    """

    def __init__(self, plant, weld_name: str = "payload_weld", tau_filter: float = 0.0, period: float = 1e-3):
        super().__init__()
        self._joint, self._at_rest = weld_joint(plant, weld_name)
        self._reaction = self.DeclareAbstractInputPort("reaction_forces", AbstractValue.Make([SpatialForce()]))
        self._state = self.DeclareVectorInputPort("state", 12)
        self._tau = float(tau_filter)
        if self._tau > 0:
            self._alpha = 1.0 - np.exp(-period / self._tau)
            self.DeclareDiscreteState(self._at_rest)
            self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, weakly(self._update))
            self.DeclareVectorOutputPort("F_e", 3, lambda c, o: o.SetFromVector(
                c.get_discrete_state_vector().value()), prerequisites_of_calc={self.xd_ticket()})
        else:
            # A discrete plant's reaction forces are sampled: they change only with its state.  So
            # the output depends on the state input alone, and is not recomputed when other
            # systems' states or the time change within a step (its reaction_forces port is read
            # but is not a prerequisite).
            self.DeclareVectorOutputPort("F_e", 3, weakly(self._output_raw), prerequisites_of_calc={self._state.ticket()})

    def at_rest(self) -> np.ndarray:
        """The reading of the payload hanging still: -m_payload g (world frame) [N]."""
        return self._at_rest.copy()

    def raw(self, context) -> np.ndarray:
        """The unfiltered force in the world frame [N]."""
        return weld_force_in_world(self._reaction.Eval(context)[self._joint].translational(),
                                   self._state.Eval(context), self._at_rest)

    def _output_raw(self, context, output):
        output.SetFromVector(self.raw(context))

    def _update(self, context, discrete_state):
        y = context.get_discrete_state_vector().value()
        discrete_state.set_value(y + self._alpha * (self.raw(context) - y))
