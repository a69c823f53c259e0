"""The fast diagram: the same figure 5, with Drake's C++ primitives wherever one does the job.

Equal, to rounding, to the per-block diagram of ``diagrams.build`` (a test holds it to 1e-9):
- the plan is sampled once at the controller's instants and replayed by a C++ TrajectorySource
  (first-order hold through the samples, so exact at every update);
- the impedance filter (eqs. 12-13) and the linear force law (eq. 25) are a discrete LinearSystem
  and a MatrixGain on [plan, F_e];
- the sliding-mode update maps F_f through the Jacobian it has already computed (eq. 26's J^T F_f),
  and the mixer (eq. 26) is a MatrixGain, an Adder and a Saturation;
- f_dis and the joint friction are one C++ SymbolicVectorSystem (when no random term is asked for);
- x_e, x_d and the saturation flags are computed after the run from the logged state, impedance
  output and unsaturated command, instead of by Python systems inside the loop.
"""
from __future__ import annotations

import numpy as np
from pydrake.symbolic import MakeVectorVariable, Variable, cos, if_then_else, sin, tanh
from pydrake.systems.primitives import (Adder, Demultiplexer, LinearSystem, LogVectorOutput, MatrixGain,
                                        Multiplexer, Saturation, SymbolicVectorSystem, TrajectorySource)
from pydrake.trajectories import PiecewisePolynomial

from heavyarm.systems import kinematics as kin
from heavyarm.systems import trajectory
from heavyarm.systems.force import expected_payload_force
from heavyarm.systems.impedance import impedance_discretization


def sample_plan(plan, duration: float, dt: float, payload_mass: float, g: float = 9.81):
    """Knot times and the rows [q_r, v_r, a_r (18), x_r, xdot_r, xddot_r (18), F_d (3)] at them."""
    n = int(round(duration / dt)) + 2
    times = np.arange(n) * dt
    rows = np.empty((39, n))
    for k, t in enumerate(times):
        q, qd, qdd = plan(t)
        x, xd, xdd = trajectory.task_reference(q, qd, qdd)
        rows[:, k] = np.concatenate([q, qd, qdd, x, xd, xdd, expected_payload_force(xdd, payload_mass, g)])
    return times, rows


def plan_source(builder, times, rows):
    return builder.AddNamedSystem("plan", TrajectorySource(PiecewisePolynomial.FirstOrderHold(times, rows)))


def impedance_system(M_d, B_d, K_d, dt):
    """Eqs. (12)-(13) as a discrete LinearSystem.

    Input u = [x_r, xdot_r, xddot_r (18), F_I (3), F_e (3)]; state z = [e (3), e_dot (3)];
    output [x_d, xdot_d, xddot_d (18), e (3)], with e'' = (E_f - B_d e' - K_d e) / M_d.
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
    return LinearSystem(A, B, C, D, dt)


def force_gain(K_fp):
    """Eq. (25) on u = [plan rows x_r.. (18), F_d (3), F_e (3)]: F_f = (1 + K) F_d - K F_e."""
    G = np.zeros((3, 24))
    G[:, 18:21] = (1 + K_fp) * np.eye(3)
    G[:, 21:24] = -K_fp * np.eye(3)
    return MatrixGain(G)


def symbolic_disturbance(p, friction, continuous_states: bool = False):
    """-(f_dis + f_fric)(t, qd) as a C++ SymbolicVectorSystem; None when a term needs Python.

    Drake's stateless SymbolicVectorSystem fails when a diagram with continuous states (the PID
    inside InverseDynamicsController) asks it for derivatives, so in such a diagram it carries one
    dummy continuous state with zero derivative.
    """
    if p.enabled and (p.noise_std > 0 or p.periodic_where != "joints123"):
        return None
    x = MakeVectorVariable(12, "x")
    t = Variable("t")
    out = []
    for i in range(6):
        v = x[6 + i]
        f = friction.f_v * v + friction.f_s * tanh(v / friction.v_s)
        if p.enabled:
            sg = if_then_else(v > 0, 1.0, if_then_else(v < 0, -1.0, 0.0))
            d = p.sign_gain * sg + p.viscous_gain * v
            if i < 3:
                w = p.periodic_frequency * t
                d = d + p.periodic_amplitude * (cos(w) if i == 1 else sin(w))
            f = f + p.scale * d
        out.append(-f)
    if continuous_states:
        z = MakeVectorVariable(1, "z")
        return SymbolicVectorSystem(time=t, state=z, dynamics=[0.0 * z[0]], input=x, output=out)
    return SymbolicVectorSystem(time=t, input=x, output=out)


def post_process(raw: dict, limits, plan_rows) -> dict:
    """The series of the per-block diagram, from the fast diagram's logs and the sampled plan
    (logged sample k is the plan's knot k)."""
    series = {"state": raw["state"], "tau": raw["tau"]}
    if "F_e" in raw:
        series["F_e"] = raw["F_e"]
    plan = plan_rows[:, :len(raw["state"])].T
    series["x_r"] = plan[:, 18:24]
    series["F_d"] = plan[:, 36:39]
    series["x_e"] = np.array([kin.task_kinematics(x[:6])[0] for x in raw["state"]])
    if "impedance" in raw:
        series["x_d"] = raw["impedance"][:, :6]
    if "s" in raw:
        series["s"] = raw["s"]
    if "tau_cmd" in raw:
        series["saturated"] = (np.abs(raw["tau_cmd"]) > limits).astype(float)
    return series


def log(builder, loggers, name, port, dt):
    loggers[name] = LogVectorOutput(port, builder, dt)


__all__ = ["sample_plan", "plan_source", "impedance_system", "force_gain", "symbolic_disturbance",
           "post_process", "Adder", "Demultiplexer", "Multiplexer", "Saturation", "MatrixGain", "log"]
