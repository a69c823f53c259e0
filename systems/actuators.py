"""Actuators as the machine has them: a first-order lag and a force-rate limit (issue 12 item 3).

A heavy arm of this kind is driven by hydraulic cylinders and motors: the force follows the valve
command with a lag (oil compressibility and valve dynamics, tens of milliseconds) and cannot change
faster than the pump and valve can deliver.  Per actuator, at the control period dt,

    y_{k+1} = y_k + clip((1 - a)(u_k - y_k), -r_max dt, r_max dt),   a = exp(-dt / T_a),

the exact zero-order-hold step of T_a y' + y = u, with its increment limited to r_max dt.  With
T_a = 0 the lag is off (a = 0); with r_max = inf the rate is unlimited.
"""
import numpy as np
from pydrake.systems.framework import LeafSystem


def actuator_step(y, u, alpha, max_step):
    """One step of the lag and rate limit: y + clip((1 - alpha)(u - y), -max_step, max_step)."""
    return y + np.clip((1.0 - alpha) * (u - y), -max_step, max_step)


class ActuatorDynamics(LeafSystem):
    """The actuators' force response to their command, as a periodic discrete system.

    Input: tau_cmd (6, N or N m).  Output: tau (6, the force the actuators apply, held for the period).
    ``time_constant`` [s] (0: no lag), ``rate_limit`` (6, N/s or N m/s; inf: none).  ``initial`` (6):
    the force at t = 0, e.g. what holds the arm at rest where the run starts (a machine is held by its
    valves before it moves; starting at zero would drop the arm for the length of the lag).
    """

    def __init__(self, period: float, time_constant: float, rate_limit, initial):
        super().__init__()
        self._alpha = float(np.exp(-period / time_constant)) if time_constant > 0 else 0.0
        self._max_step = np.broadcast_to(np.asarray(rate_limit, float) * period, (6,)).copy()
        self._u = self.DeclareVectorInputPort("tau_cmd", 6)
        index = self.DeclareDiscreteState(np.asarray(initial, float))
        self.DeclareStateOutputPort("tau", index)
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)

    def _update(self, context, state):
        y = context.get_discrete_state_vector().value()
        state.set_value(actuator_step(y, self._u.Eval(context), self._alpha, self._max_step))
