"""The sliding-mode controller and the force sensor on the arm (discrete plant, 1 ms SAP)."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from heavyarm.diagrams.recipe.machine import make_plant
from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems import trajectory
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.kinematics import Q_HOME
from heavyarm.systems.reaching_laws import ReachingLawParams
from heavyarm.systems.sensors import ForceSensor
from heavyarm.systems.sliding_mode import SlidingModeController

DT = 1e-3
# Start clear of the joint limits (q1, q4 and q5 sit on their lower limits at home, where SAP's
# limit constraints act).
Q_START = Q_HOME + np.array([0.2, 0.0, 0.0, 1.0, 1.0, 0.0])
Q_GOAL = Q_START + np.array([0.1, np.radians(1.0), np.radians(2.0), 0.5, 0.5, np.radians(0.5)])


def smc_run(law, params, Lambda, T, q0_offset):
    builder, plant, _ = make_plant(time_step=DT)
    ref = builder.AddSystem(trajectory.PlanReference(lambda t: trajectory.quintic(t, Q_START, Q_GOAL, 3.0)))
    smc = builder.AddSystem(SlidingModeController(ArmModel(make_model_plant()), law, params, Lambda, DT, "inertia"))
    for a, b in (("x_r", "x_d"), ("xdot_r", "xdot_d"), ("xddot_r", "xddot_d")):
        builder.Connect(ref.GetOutputPort(a), smc.GetInputPort(b))
    builder.Connect(plant.get_state_output_port(), smc.GetInputPort("state"))
    builder.Connect(smc.GetOutputPort("tau_p"), plant.get_actuation_input_port())
    log_s = LogVectorOutput(smc.GetOutputPort("s"), builder, DT)
    log_x = LogVectorOutput(ref.GetOutputPort("x_r"), builder, DT)
    from heavyarm.systems.sensors import EndEffectorState
    ee = builder.AddSystem(EndEffectorState())
    builder.Connect(plant.get_state_output_port(), ee.get_input_port())
    log_e = LogVectorOutput(ee.GetOutputPort("x_e"), builder, DT)
    d = builder.Build()
    sim = Simulator(d)
    ctx = sim.get_mutable_context()
    plant.SetPositions(plant.GetMyMutableContextFromRoot(ctx), Q_START + q0_offset)
    sim.AdvanceTo(T)
    get = lambda lg: (lg.FindLog(ctx).sample_times(), lg.FindLog(ctx).data().T)  # noqa: E731
    t, s = get(log_s)
    _, xr = get(log_x)
    _, xe = get(log_e)
    return t, s, xr - xe


def test_smc_tracks_cartesian_trajectory_below_1mm_and_s_decays():
    offset = np.array([0.005, 0, 0, 0, 0, 0])
    t, s, err = smc_run("ipsmc", ReachingLawParams(), 10.0, 4.0, offset)
    late = t > 1.0
    assert np.abs(err[late, :3]).max() < 1e-3
    early_s = np.abs(s[(t > 0) & (t < 0.05)]).max()
    assert early_s > 1e-3                                  # the initial offset shows in s ...
    assert np.abs(s[t > 3.0]).max() < 1e-3 * early_s       # ... and decays


def one_step_delay_band(a, n=4000):
    """max |s| in the limit cycle of s_{k+1} = s_k - a sign(s_{k-1}): the sign law under the
    controller's one-period hold, on an ideal double integrator per axis."""
    s = [0.3 * a, 0.3 * a]
    for _ in range(n):
        s.append(s[-1] - a * np.sign(s[-2]))
    return np.abs(s[-1000:]).max()


def test_sign_law_chatters_in_the_predicted_band():
    eps = 0.05
    t, s, err = smc_run("sign", ReachingLawParams(eps=eps), 10.0, 3.0, np.zeros(6))
    band = one_step_delay_band(eps * DT)
    late = np.abs(s[t > 2.0, :3]).max(axis=0)
    assert np.all(late > 0.5 * band) and np.all(late < 2.0 * band)


def test_force_sensor_reads_payload_weight_when_held_still():
    builder, plant, _ = make_plant(time_step=DT)
    hold = make_model_plant()
    c = hold.CreateDefaultContext()
    tau = -hold.CalcGravityGeneralizedForces(c)
    builder.Connect(builder.AddSystem(ConstantVectorSource(tau)).get_output_port(), plant.get_actuation_input_port())
    sensor = builder.AddSystem(ForceSensor(plant))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("state"))
    d = builder.Build()
    sim = Simulator(d)
    sim.AdvanceTo(0.5)
    ctx = sim.get_context()
    F = sensor.get_output_port().Eval(sensor.GetMyContextFromRoot(ctx))
    q = plant.GetPositions(plant.GetMyContextFromRoot(ctx))
    assert np.abs(q - Q_HOME).max() < 1e-6
    assert F[2] == pytest.approx(4000.0, rel=1e-3)
    assert np.abs(F[:2]).max() < 1e-3 * 4000.0
