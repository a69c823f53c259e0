"""Closed loop on the arm (issue 11, item 7b): with the exact model and no disturbance, the logged
sliding variable s follows the reaching-law dynamics that the chosen scaling predicts, per axis.

Discrete plant (1 ms, SAP) and the controller at 1 ms, on a moving plan (a 3 s quintic, so the
Jdot and Coriolis terms of eq. 24 are exercised), starting with a velocity error so that s0 != 0.
Predictions: W = D_y ("inertia"): ds/dt = -V rho(U s) on every axis, decoupled; W = I ("force"):
D_y ds/dt = -V rho(U s), coupled through D_y(q) (evaluated on the logged q).  U, V are the unit
boundary (systems.sliding_mode.unit_scales).
"""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import LogVectorOutput

from heavyarm.diagrams.recipe.machine import make_plant
from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems import kinematics as kin
from heavyarm.systems import trajectory
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.reaching_laws import ReachingLawParams, make_reaching_law
from heavyarm.systems.sliding_mode import SlidingModeController, scaled_reaching_law
from heavyarm.systems.stability import task_inertia

DT = 1e-3
Q_START = kin.Q_HOME + np.array([0.2, 0.0, 0.0, 1.0, 1.0, 0.0])      # clear of the joint limits
Q_GOAL = Q_START + np.array([0.1, np.radians(1.0), np.radians(2.0), 0.5, 0.5, np.radians(0.5)])
S0 = np.array([0.05, -0.03, 0.04, 0.004, -0.006, 0.02])                # m/s, rad/s


def closed_loop(law, params, scale, units, s0, T):
    builder, plant, _ = make_plant(time_step=DT)
    ref = builder.AddSystem(trajectory.PlanReference(lambda t: trajectory.quintic(t, Q_START, Q_GOAL, 3.0)))
    model = ArmModel(make_model_plant())
    smc = builder.AddSystem(SlidingModeController(model, law, params, 1e-4, DT, scale, units=units))
    for a, b in (("x_r", "x_d"), ("xdot_r", "xdot_d"), ("xddot_r", "xddot_d")):
        builder.Connect(ref.GetOutputPort(a), smc.GetInputPort(b))
    builder.Connect(plant.get_state_output_port(), smc.GetInputPort("state"))
    builder.Connect(smc.GetOutputPort("tau_p"), plant.get_actuation_input_port())
    log_s = LogVectorOutput(smc.GetOutputPort("s"), builder, DT)
    log_x = LogVectorOutput(plant.get_state_output_port(), builder, DT)
    sim = Simulator(builder.Build())
    ctx = sim.get_mutable_context()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    plant.SetPositions(pc, Q_START)
    plant.SetVelocities(pc, np.linalg.solve(kin.task_jacobian(Q_START), -s0))   # the plan starts at rest
    sim.AdvanceTo(T)
    t = log_s.FindLog(ctx).sample_times()
    return t, log_s.FindLog(ctx).data().T, log_x.FindLog(ctx).data().T, model


def test_power_law_inertia_scale_follows_the_analytic_solution_per_axis():
    """W = D_y, SI: ds/dt = -eps |s|^1/2 sign(s) on each axis, whose solution is
    s(t) = sign(s0) (sqrt|s0| - eps t / 2)^2 until t = 2 sqrt|s0| / eps (0.25 to 0.89 s here).
    Tolerance 1.5 % of |s0| per axis (measured at most 0.65 %: the one-period hold).  Catches the
    reaching term with the wrong sign (s grows), the wrong weight W (the axes' rates would differ by
    their inertias, 350 kg to 8.6e5 kg m^2), and dropped Jdot or Coriolis terms (an unmodelled
    acceleration of about 1e-2 m/s^2 on this plan, 20 % of s0 in a second)."""
    eps = 0.5
    t, s, _, _ = closed_loop("power", ReachingLawParams(eps=eps), "inertia", "si", S0, 1.2)
    analytic = np.sign(S0) * np.clip(np.sqrt(np.abs(S0)) - eps * t[:, None] / 2, 0.0, None) ** 2
    assert np.allclose(s[0], S0, rtol=1e-9)
    err = np.abs(s - analytic).max(axis=0) / np.abs(S0)
    assert np.all(err < 0.015), err
    assert np.abs(s[-1]).max() < 1e-3 * np.abs(S0).max()


@pytest.mark.parametrize("scale", ["force", "inertia"])
def test_ipsmc_in_paper_units_follows_the_predicted_recursion(scale):
    """The paper's IPSMC numbers read in N-mm-s (s0 = 2 mm/s on p_x).  The prediction
    s_{k+1} = s_k - dt a(s_k, q_k), a = V rho(U s) (inertia) or D_y(q)^-1 V rho(U s) (force), started
    from the logged s_0 and driven by the logged q only.  Tolerance 4 % of max|s0| per axis (measured
    at most 2.9 %: the one-period hold of the model terms on a moving plan; the rotational axes
    are driven mostly through D_y's coupling).  Catches the unit boundary left out or applied twice
    (a factor 1e3 in the rate), and V's N mm -> N m on the rotational axes dropped."""
    p = ReachingLawParams()
    params = p if scale == "force" else ReachingLawParams(eps=5.0)
    s0 = S0 / 25 if scale == "force" else S0 / 5
    t, s, x, model = closed_loop("ipsmc", params, scale, "mm", s0, 0.2 if scale == "force" else 0.3)
    rho = scaled_reaching_law(make_reaching_law("ipsmc", params), "mm", scale)
    pred = np.empty_like(s)
    pred[0] = s[0]
    for k in range(len(t) - 1):
        r = rho(pred[k])
        a = r if scale == "inertia" else np.linalg.solve(task_inertia(model, x[k, :6]), r)
        pred[k + 1] = pred[k] - DT * a
    err = np.abs(s - pred).max(axis=0) / np.abs(s0).max()
    assert np.all(err < 0.04), err
    # the translational axes really reached (else a law that does nothing would pass)
    assert np.all(np.abs(s[-1, [0, 1, 2, 5]]) < 0.1 * np.abs(s0[[0, 1, 2, 5]]))
