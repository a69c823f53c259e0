"""Known answers for what comparing two realisations cannot see.

Each test here compares a block, as the recipe builds it, with a number derived another way: Drake's
multibody parameters set by hand, Newton for the load in the world frame, the step response of a
linear ODE in closed form, section 4's disturbance written out.  Each fails on a mutant of the block
it guards (the commit message names them, and which of them the rest of the suite lets through):

- the controllers' model: the position loops (compiled and plain, hybrid and impedance) and computed
  torque hold ``controller_model``'s masses and friction, never the plant's;
- the joint sensors' delay built by ``figure5.build``: state_measured[k] = state[k - d] exactly;
- the wrist and weld force sensors at a rotated tool: the world-frame Newton m (a - g), and a
  compensated force of (m - m^)(a - g);
- the impedance filter (the C++ LinearSystem of ``parts.add_impedance`` and the Python
  ``ImpedanceFilter``): x_d, xdot_d, xddot_d against the exact solution of eq. 12 for a force step;
- the force sensor's first-order filter, separate and hosted in the fused position loop;
- section 4's disturbance in the Python ``DisturbanceSource`` (noise, Cartesian periodic term) and
  in the ``add_disturbance`` branch that uses it.
"""
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from pydrake.common.value import AbstractValue
from pydrake.multibody.math import SpatialForce
from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant
from pydrake.multibody.tree import JacobianWrtVariable, SpatialInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import ConstantVectorSource, LogVectorOutput

from heavyarm.diagrams import load_scenario, simulate
from heavyarm.diagrams.recipe import parts, place
from heavyarm.diagrams.recipe.figure5 import build
from heavyarm.diagrams.recipe.machine import make_plant
from heavyarm.diagrams.recipe.plant import MOVING_LINKS, PAYLOAD_BODY, URDF, make_model_plant
from heavyarm.systems import compiled as cc
from heavyarm.systems import kinematics as kin
from heavyarm.systems.disturbances import DisturbanceParams, DisturbanceSource
from heavyarm.systems.impedance import ImpedanceFilter

G = 9.81
DT = 1e-3
# A tool that is not level: luff 2 degrees off, slew 5 degrees off home, wrist 2 degrees either side
# of -pi/2.  The tool's rotation is then 3 or 7 degrees about the vertical (slew + wrist) and 2 about the
# boom (luff) from the identity of the paper's poses.
Q_ROTATED = [np.array([0.3, np.radians(178.0), np.radians(-85.0), 3.0, 12.0, -np.pi / 2 + np.radians(w)])
             for w in (2.0, -2.0)]


# --- 1. what the controllers' model holds: controller_model, never the plant ---------------------------

def _urdf_masses() -> dict:
    """Each link's mass [kg] as the URDF file states it."""
    root = ET.parse(URDF).getroot()
    return {link.get("name"): float(link.find("inertial/mass").get("value"))
            for link in root.findall("link") if link.find("inertial") is not None}


def _believed_dynamics(body):
    """A plant parsed from the URDF file whose masses are set, through Drake's parameters, to those of
    ``body`` (an ArmBody): each moving link's mass and inertia scaled by its factor, the payload's mass
    made body.payload_mass.  Independent of the recipe's URDF rewriting (plant.urdf_text)."""
    plant = MultibodyPlant(0.0)
    Parser(plant).AddModels(str(URDF))
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base"))
    plant.Finalize()
    ctx = plant.CreateDefaultContext()
    scales = body.scales() if body.scales() is not None else np.ones(6)
    payload = plant.GetBodyByName(PAYLOAD_BODY)
    for b, k in [(plant.GetBodyByName(n), k) for n, k in zip(MOVING_LINKS, scales)] + \
            [(payload, body.payload_mass / payload.default_mass())]:
        M = b.default_spatial_inertia()
        b.SetSpatialInertiaInBodyFrame(ctx, SpatialInertia(k * M.get_mass(), M.get_com(), M.get_unit_inertia()))
    return plant, ctx


def _expected_command(body, q, v):
    """What a controller believing ``body`` commands when it tracks the state (q, v) exactly with a zero
    reference joint acceleration: C(q, v) v + G(q) + f_v v + f_s tanh(v / v_s)."""
    plant, ctx = _believed_dynamics(body)
    plant.SetPositions(ctx, q)
    plant.SetVelocities(ctx, v)
    return (plant.CalcBiasTerm(ctx) - plant.CalcGravityGeneralizedForces(ctx)
            + body.f_v * v + body.f_s * np.tanh(v / body.v_s))


def _command(station, q, v):
    """The command the built diagram's controller computes from the measured state (q, v), its
    references tracking that state exactly (x_d = y(q), xdot_d = J_y v, xddot_d = Jdot_y v: the
    reference joint acceleration is zero) and no force error (F_f = F_d): the position loop's update
    (or computed torque's InverseDynamicsController), plus the friction compensation block if the
    diagram has one."""
    diagram, x = station.diagram, np.concatenate([q, v])
    if station.controller == "computed_torque":
        idc = diagram.GetSubsystemByName("computed_torque")
        ctx = idc.CreateDefaultContext()
        idc.get_input_port_estimated_state().FixValue(ctx, x)
        idc.get_input_port_desired_state().FixValue(ctx, x)
        idc.get_input_port_desired_acceleration().FixValue(ctx, np.zeros(6))
        tau = idc.get_output_port_control().Eval(ctx).copy()
    elif station.controller == "vdc":     # on the joint plan: its plan sample is the state itself
        ctrl = diagram.GetSubsystemByName("vdc")
        ctx = ctrl.CreateDefaultContext()
        ctrl.GetInputPort("inputs").FixValue(ctx, np.concatenate([x, x, np.zeros(6)]))
        if ctrl.HasInputPort("reaction_forces"):        # the hosted force sensor (not read by tau)
            ctrl.GetInputPort("reaction_forces").FixValue(
                ctx, AbstractValue.Make([SpatialForce.Zero()] * station.plant.num_joints()))
        ctrl.ExecuteInitializationEvents(ctx)
        tau = ctrl.GetOutputPort("held").Eval(ctx)[:6].copy()
    else:
        loop = diagram.GetSubsystemByName("position_loop")
        ctx = loop.CreateDefaultContext()
        y, J = kin.task_kinematics(q, "tool")
        F = np.array([0.0, 0.0, 3000.0])
        values = {"state": x, "x_d": y, "xdot_d": J @ v, "xddot_d": kin.task_hessian_bilinear(q, v, v, "tool"),
                  "F_f": F, "F_d": F}
        names = [n for n in values if loop.HasInputPort(n)]
        if loop.compiled and loop.hosts_impedance:  # the plan into the hosted impedance filter (from rest: x_d
            F = loop.at_rest()      # = x_r), F_I = F_d = the sensor's reading, so no force error (F_f = F_d)
            packed = [x, values["x_d"], values["xdot_d"], values["xddot_d"], F] + ([F] if loop.HasInputPort("F_d") else [])
            loop.GetInputPort("inputs").FixValue(ctx, np.concatenate(packed))
        elif loop.compiled:     # the fused loop reads one packed port (SlidingModeController.pack_inputs)
            loop.GetInputPort("inputs").FixValue(ctx, np.concatenate([values[n] for n in names]))
        else:
            for n in names:
                loop.GetInputPort(n).FixValue(ctx, values[n])
        if loop.HasInputPort("reaction_forces"):        # the hosted force sensor (not read by tau)
            loop.GetInputPort("reaction_forces").FixValue(
                ctx, AbstractValue.Make([SpatialForce.Zero()] * station.plant.num_joints()))
        loop.ExecuteInitializationEvents(ctx)           # one update, as at t = 0
        tau = loop.GetOutputPort("held").Eval(ctx)[:6].copy()
    if diagram.HasSubsystemNamed("friction_compensation"):
        fc = diagram.GetSubsystemByName("friction_compensation")
        ctx = fc.CreateDefaultContext()
        fc.get_input_port().FixValue(ctx, x)
        tau += fc.get_output_port().Eval(ctx)
    return tau


# The plant heavier than believed (paper_uncertain: 6000 N, links +20 %, seal friction 500), and a belief
# that is not the nominal arm either, so that neither the plant nor the URDF's defaults pass for it.
LEAK = load_scenario("paper_uncertain", overrides={
    "duration": 0.05, "controller_model.payload_weight": 3000.0,
    "controller_model.link_mass_scales": [1.1, 0.9, 1.05, 0.95, 1.15, 0.8],
    "controller_model.f_v": 40.0, "controller_model.f_s": 25.0, "controller_model.v_s": 0.01})
V_MOVING = np.array([0.004, -0.003, 0.002, 0.05, -0.04, 0.006])
CASES = [(c, f) for c in ("ipsmc", "power", "sign", "impedance") for f in (True, False)] + [("computed_torque", True),
                                                                                          ("vdc", True), ("vdc", False)]


@pytest.mark.parametrize("controller, fused", CASES)
def test_every_controller_holds_the_believed_load_not_the_plants(controller, fused):
    """Held still at a pose, every controller's command is the believed arm's holding force: on the
    lift, which carries everything that moves, g times the believed link masses (the URDF's, times the
    believed factors) plus the believed payload; on every joint, Drake's gravity forces of a plant
    given the believed masses.  The plant's holding force differs by more than 10 kN on the lift: a
    loop built on the true plant (or on the URDF's nominal arm) fails."""
    q = Q_ROTATED[0]
    station = build(LEAK, controller, fused=fused)
    tau = _command(station, q, np.zeros(6))
    belief, plant = LEAK.controller_model, LEAK.plant
    masses = _urdf_masses()
    lift = G * (sum(masses[n] * k for n, k in zip(MOVING_LINKS, belief.scales())) + belief.payload_mass)
    assert tau[0] == pytest.approx(lift, rel=1e-9)
    want = _expected_command(belief, q, np.zeros(6))
    assert np.allclose(tau, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    assert abs(_expected_command(plant, q, np.zeros(6))[0] - want[0]) > 1e4      # the test can tell


@pytest.mark.parametrize("controller, fused", [c for c in CASES if c[0] in ("ipsmc", "impedance", "computed_torque", "vdc")])
def test_every_controller_compensates_the_believed_dynamics_and_friction_in_motion(controller, fused):
    """Moving, and tracking its reference exactly, a controller commands the believed C(q, v) v + G(q)
    and the believed friction f_v v + f_s tanh(v / v_s) (40, 25, 0.01 here; the plant's are 500, 500,
    0.001), whether the friction is added in the loop's update (fused) or by its own block."""
    q = Q_ROTATED[1]
    tau = _command(build(LEAK, controller, fused=fused), q, V_MOVING)
    want = _expected_command(LEAK.controller_model, q, V_MOVING)
    assert np.allclose(tau, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())
    friction = [body.f_v * V_MOVING + body.f_s * np.tanh(V_MOVING / body.v_s) for body in (LEAK.controller_model,
                                                                                          LEAK.plant)]
    assert np.abs(friction[0] - friction[1]).min() > 1.0       # the test can tell, on every joint


# --- 2. the joint sensors' delay, as figure5.build builds it ---------------------------------------------

@pytest.mark.parametrize("d", [1, 3])
def test_the_measured_state_is_the_state_d_periods_ago(d):
    """plant.sensors.delay_steps = d, no noise: the controllers' state_measured[k] is the logged state
    of d periods before, bit for bit, and the history before the first measurement is the arm at rest
    at q_init.  The state changes every period, so a delay of d - 1 or d + 1 fails."""
    s = load_scenario("paper", overrides={"duration": 0.05, "plant.sensors.delay_steps": d})
    r = simulate(s, "ipsmc")
    x, xm = r["state"], r["state_measured"]
    rest = np.concatenate([s.trajectory.q_init, np.zeros(6)])
    assert np.array_equal(xm[:d], np.tile(rest, (d, 1)))
    assert np.array_equal(xm[d:], x[:-d])
    for other in (d - 1, d + 1):
        assert np.abs(xm[other:] - x[:len(x) - other]).max() > 1e-6


# --- 3. the force sensors at a rotated tool: Newton in the world frame -------------------------------------

def _held_arm(q, payload_mass, m_model, extra):
    """The plant at rest at ``q`` with constant actuation: its own holding force plus ``extra`` (which
    accelerates it), the wrist sensor compensated with ``m_model`` and the weld force sensor, both
    unfiltered.  Returns (diagram, plant, simulator) after 20 ms."""
    b, plant, _ = make_plant(time_step=DT, payload_mass=payload_mass)
    c0 = plant.CreateDefaultContext()
    plant.SetPositions(c0, q)
    hold = -plant.CalcGravityGeneralizedForces(c0) + extra
    b.Connect(b.AddSystem(ConstantVectorSource(hold)).get_output_port(), plant.get_actuation_input_port())
    wrist = place.add_wrist_sensor(b, plant, plant.get_state_output_port(), m_model, 0.0, DT)
    b.ExportOutput(wrist.F_e, "wrist_raw")
    b.ExportOutput(wrist.F_comp, "wrist_compensated")
    b.ExportOutput(parts.add_force_sensor(b, plant, plant.get_state_output_port(), 0.0, DT), "F_e")
    d = b.Build()
    sim = Simulator(d)
    plant.SetPositions(plant.GetMyMutableContextFromRoot(sim.get_mutable_context()), q)
    sim.AdvanceTo(0.02)
    return d, plant, sim


@pytest.mark.parametrize("q", Q_ROTATED, ids=["wrist+2deg", "wrist-2deg"])
@pytest.mark.parametrize("extra", [np.zeros(6), np.array([3e4, 0.0, 0.0, 0.0, 0.0, 500.0])], ids=["still", "accelerating"])
def test_force_sensors_read_newton_for_the_load_in_the_world_frame(q, extra):
    """The tool's force on a load of mass m whose centre of mass accelerates at a (Drake's body
    acceleration of the load, shifted to its centre of mass), in world coordinates: F = m (a - g),
    g = -9.81 z; held still, m g straight up.  The weld sensor (the separate block and the fused
    loop's compiled rotation) and the wrist sensor's raw reading must read it, and the wrist sensor
    compensated with the believed m^ must read (m - m^)(a - g) (zero when m^ = m).  At the identity
    rotation of the paper's poses a reading in the sensor frame, or a compensation subtracting a
    sensor-frame m^ a_p from a world-frame force, is right; here the tool is 3 to 7 degrees off and
    such a mix is off by hundreds of newtons."""
    m, m_hat = 6000.0 / G, 4000.0 / G
    d, plant, sim = _held_arm(q, m, m_hat, extra)
    ctx = sim.get_context()
    pc = plant.GetMyContextFromRoot(ctx)
    body = plant.GetBodyByName(PAYLOAD_BODY)
    A = plant.get_body_spatial_accelerations_output_port().Eval(pc)[body.index()]
    w = plant.get_body_spatial_velocities_output_port().Eval(pc)[body.index()].rotational()
    p = plant.EvalBodyPoseInWorld(pc, body).rotation() @ body.default_com()
    a = A.translational() + np.cross(A.rotational(), p) + np.cross(w, np.cross(w, p))
    newton = m * (a - np.array([0.0, 0.0, -G]))
    weld = plant.GetJointByName("payload_weld")
    R = plant.CalcRelativeTransform(pc, plant.world_frame(), weld.frame_on_child()).rotation().matrix()
    assert np.abs(R - np.eye(3)).max() > 0.05                 # the tool is really rotated (3 degrees or more)
    if extra.any():
        assert np.linalg.norm(a) > 1.0                        # and the load really accelerates
    else:
        assert np.array_equal(a, np.zeros(3))
    # Drake's reaction on the load, in the weld's frame, rotated by Drake's pose of that frame
    F_Jc = plant.get_reaction_forces_output_port().Eval(pc)[weld.index()].translational()
    tol = 0.2           # N: a discrete plant's body acceleration against its step's reaction (measured 0.05)
    assert np.allclose(R @ F_Jc, newton, atol=tol)
    assert np.allclose(d.GetOutputPort("F_e").Eval(ctx), newton, atol=tol)
    assert np.allclose(cc.weld_force(F_Jc, plant.GetPositions(pc), np.zeros(3)), newton, atol=tol)
    assert np.allclose(d.GetOutputPort("wrist_raw").Eval(ctx), newton, atol=tol)
    assert np.allclose(d.GetOutputPort("wrist_compensated").Eval(ctx), (m - m_hat) / m * newton, atol=tol)


@pytest.mark.parametrize("q", Q_ROTATED, ids=["wrist+2deg", "wrist-2deg"])
def test_the_compensated_wrist_force_is_zero_when_the_load_is_known(q):
    """Believing the load's true mass, the compensated wrist force of a load held still or accelerated
    at a rotated tool is zero: no contact, nothing left over."""
    m = 4000.0 / G
    for extra in (np.zeros(6), np.array([3e4, 0.0, 0.0, 0.0, 0.0, 500.0])):
        d, _, sim = _held_arm(q, m, m, extra)
        assert np.abs(d.GetOutputPort("wrist_compensated").Eval(sim.get_context())).max() < 0.2


# --- 4, 5. the impedance filter against the exact solution of eq. 12 ---------------------------------------

def _second_order_step(t, E, M, B, K):
    """(e, e', e'') of M e'' + B e' + K e = E from rest, closed form with the two roots r1, r2 of
    M r^2 + B r + K (complex when underdamped): e = E/K [1 + (r2 e^{r1 t} - r1 e^{r2 t}) / (r1 - r2)]."""
    r1, r2 = np.roots([M, B, K]).astype(complex)
    e1, e2 = np.exp(r1 * t), np.exp(r2 * t)
    e = E / K * (1 + (r2 * e1 - r1 * e2) / (r1 - r2))
    de = E / K * r1 * r2 * (e1 - e2) / (r1 - r2)
    dde = E / K * r1 * r2 * (r1 * e1 - r2 * e2) / (r1 - r2)
    return e.real, de.real, dde.real


def _impedance_run(realisation, M, B, K, x_r, xdot_r, xddot_r, F_I, F_e, T=0.5):
    b = DiagramBuilder()
    const = lambda v: b.AddSystem(ConstantVectorSource(np.asarray(v, float))).get_output_port()  # noqa: E731
    if realisation == "LinearSystem":          # as the recipe builds it
        from types import SimpleNamespace
        plan = SimpleNamespace(x_r=const(x_r), xdot_r=const(xdot_r), xddot_r=const(xddot_r), F_d=const(F_I))
        out = parts.add_impedance(b, SimpleNamespace(M_d=M, B_d=B, K_d=K), DT, plan, const(F_e))
        ports = [out.x_d, out.xdot_d, out.xddot_d]
    else:
        imp = b.AddSystem(ImpedanceFilter(M, B, K, DT))
        for name, v in (("x_r", x_r), ("xdot_r", xdot_r), ("xddot_r", xddot_r), ("F_I", F_I), ("F_e", F_e)):
            b.Connect(const(v), imp.GetInputPort(name))
        ports = [imp.GetOutputPort(n) for n in ("x_d", "xdot_d", "xddot_d")]
    logs = [LogVectorOutput(p, b, DT) for p in ports]
    sim = Simulator(b.Build())
    sim.AdvanceTo(T)
    data = [lg.FindLog(sim.get_context()) for lg in logs]
    return data[0].sample_times(), [d.data() for d in data]


@pytest.mark.parametrize("realisation", ["LinearSystem", "ImpedanceFilter"])
@pytest.mark.parametrize("M, B, K", [(1000.0, 1e5, 4e5),      # the paper's (N-mm-s read): overdamped, poles -4.2, -95.8
                                     (1000.0, 2e4, 4e5)],     # damping ratio 0.5
                         ids=["paper", "underdamped"])
def test_impedance_filter_outputs_the_exact_response_of_eq12(realisation, M, B, K):
    """A force step E_f = F_I - F_e (F_e nonzero, so its sign counts) from rest: on x, y, z the offset
    e = x_d - x_r, its rate xdot_d - xdot_r and xddot_d - xddot_r are the closed-form e, e', e'' of
    M e'' + B e' + K e = E_f at every sample (a zero-order hold of a constant input is exact), and
    xddot_d - xddot_r = (E_f - B e' - K e) / M from the outputs themselves; the orientation and split
    axes, and the plan's own x_r, xdot_r, xddot_r, pass through."""
    x_r = np.array([1.0, 2.0, 3.0, 0.1, 0.2, 0.3])
    xdot_r = np.array([-0.4, 0.5, -0.6, 0.01, 0.02, 0.03])
    xddot_r = np.array([0.7, -0.8, 0.9, -0.04, 0.05, -0.06])
    F_I, F_e = np.array([300.0, -200.0, 4000.0]), np.array([0.0, 100.0, 3500.0])
    E_f = F_I - F_e
    t, (x_d, xdot_d, xddot_d) = _impedance_run(realisation, M, B, K, x_r, xdot_r, xddot_r, F_I, F_e)
    e, de, dde = x_d[:3] - x_r[:3, None], xdot_d[:3] - xdot_r[:3, None], xddot_d[:3] - xddot_r[:3, None]
    for i in range(3):
        want = _second_order_step(t, E_f[i], M, B, K)
        for got, w, name in zip((e[i], de[i], dde[i]), want, ("e", "e'", "e''")):
            assert np.allclose(got, w, rtol=0, atol=1e-9 * np.abs(w).max()), (i, name)
    assert np.allclose(dde, (E_f[:, None] - B * de - K * e) / M, rtol=0, atol=1e-9 * np.abs(E_f).max() / M)
    assert np.abs(e[2]).max() > 1e-4 and np.abs(dde[2]).max() > 0.1      # the response is not trivial
    for got, ref in ((x_d, x_r), (xdot_d, xdot_r), (xddot_d, xddot_r)):
        assert np.array_equal(got[3:], np.tile(ref[3:, None], (1, got.shape[1])))


# --- the force sensor's first-order filter, as a block and hosted in the fused position loop --------------

def test_the_force_filter_is_the_sampled_first_order_step_response():
    """The sensor filter of time constant tau started at y0 with a constant input u: y(t_k) = u + (y0 - u)
    exp(-t_k / tau) exactly (the discrete pole is exp(-dt / tau)).  For the C++ LinearSystem of
    ``parts.add_sensor_filter`` and for the same filter hosted in the fused position loop, which
    rotates the weld's reaction into the world first (here at a rotated tool: R F_Jc, R from Drake)."""
    tau = 0.00318
    u, y0 = np.array([150.0, -80.0, 3900.0]), np.array([0.0, 0.0, 4000.0])
    b = DiagramBuilder()
    states = []
    y = parts.add_sensor_filter(b, b.AddSystem(ConstantVectorSource(u)).get_output_port(), tau, DT, y0, states,
                                "force_filter")
    log = LogVectorOutput(y, b, DT)
    sim = Simulator(b.Build())
    for system, value in states:
        system.GetMyMutableContextFromRoot(sim.get_mutable_context()).SetDiscreteState(value)
    sim.AdvanceTo(0.02)
    data = log.FindLog(sim.get_context())
    t = data.sample_times()
    want = u[:, None] + (y0 - u)[:, None] * np.exp(-t / tau)
    assert np.allclose(data.data(), want, rtol=0, atol=1e-9 * np.abs(u).max())

    # hosted: the paper's fused loop, run alone on a constant reaction at a rotated tool
    s = load_scenario("paper", overrides={"duration": 0.05})
    station = build(s, "ipsmc")
    loop = station.diagram.GetSubsystemByName("position_loop")
    q = Q_ROTATED[0]
    plant = make_model_plant()
    pc = plant.CreateDefaultContext()
    plant.SetPositions(pc, q)
    weld = plant.GetJointByName("payload_weld")
    R = plant.CalcRelativeTransform(pc, plant.world_frame(), weld.frame_on_child()).rotation().matrix()
    F_Jc = np.array([120.0, -340.0, 3950.0])
    reactions = [SpatialForce.Zero()] * station.plant.num_joints()
    reactions[weld.index()] = SpatialForce(np.zeros(3), F_Jc)
    ctx = loop.CreateDefaultContext()
    y_q = kin.task_kinematics(q, "tool")[0]
    loop.GetInputPort("inputs").FixValue(ctx, np.concatenate([q, np.zeros(6), y_q, np.zeros(12), np.zeros(6)]))
    loop.GetInputPort("reaction_forces").FixValue(ctx, AbstractValue.Make(reactions))
    y0 = loop.at_rest()
    assert y0 == pytest.approx([0.0, 0.0, s.plant.payload_weight], rel=1e-12)
    lsim = Simulator(loop, ctx)
    lsim.Initialize()
    F = loop.GetOutputPort("F_e")
    assert np.array_equal(F.Eval(ctx), y0)                   # not stepped at initialization
    target = R @ F_Jc
    for k in range(1, 15):
        lsim.AdvanceTo(k * DT + 0.5 * DT)                    # the updates at 0, dt, ..., k dt: k + 1 steps
        want = target + (y0 - target) * np.exp(-(k + 1) * DT / tau)
        assert np.allclose(F.Eval(ctx), want, rtol=0, atol=1e-9 * 4000.0), k


# --- section 4's disturbance in the Python DisturbanceSource ----------------------------------------------

def _tool_jacobian(q):
    """Drake's translational Jacobian of the tool point, world frame (the model plant)."""
    plant = make_model_plant()
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, q)
    return plant.CalcJacobianTranslationalVelocity(ctx, JacobianWrtVariable.kV, plant.GetFrameByName("tool"),
                                                   np.zeros(3), plant.world_frame(), plant.world_frame())


def _section4(t, q, qd, p):
    """f_dis of section 4, written out: a_s sign(qd) + a_v qd + A [sin wt, cos wt, sin wt] on joints 1-3
    or as a force on the tool point (J^T), all times ``scale``; sign as ``sign_form`` reads it."""
    v0 = p.sign_velocity
    sgn = {"sign": np.sign(qd), "tanh": np.tanh(qd / v0),
           "threshold": np.where(np.abs(qd) > v0, np.sign(qd), 0.0)}[p.sign_form]
    f = p.sign_gain * sgn + p.viscous_gain * qd
    w = p.periodic_frequency * t
    per = p.periodic_amplitude * np.array([np.sin(w), np.cos(w), np.sin(w)])
    if p.periodic_where == "joints123":
        f[:3] += per
    else:
        f += _tool_jacobian(q).T @ per
    return p.scale * f


@pytest.mark.parametrize("where", ["joints123", "cartesian"])
@pytest.mark.parametrize("form", ["sign", "tanh", "threshold"])
def test_disturbance_source_outputs_minus_section_4s_disturbance(where, form):
    """DisturbanceSource's output is the applied force -f_dis at the context's time and state, for
    every sign form and both placements of the periodic term (the Cartesian one through Drake's
    Jacobian of the tool point)."""
    p = DisturbanceParams(sign_gain=7.0, viscous_gain=3.0, periodic_amplitude=25.0, periodic_frequency=2.0,
                          periodic_where=where, scale=1.5, sign_form=form, sign_velocity=2e-3)
    src = DisturbanceSource(p)
    ctx = src.CreateDefaultContext()
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(kin.Q_LOWER, kin.Q_UPPER)
        qd = rng.choice([0.0, 1e-3, -3e-3, 0.2, -1.1], 6)
        t = rng.uniform(0.0, 10.0)
        ctx.SetTime(t)
        src.get_input_port().FixValue(ctx, np.concatenate([q, qd]))
        want = -_section4(t, q, qd, p)
        assert np.allclose(src.get_output_port().Eval(ctx), want, rtol=1e-12, atol=1e-9)


def test_disturbance_source_noise_is_white_seeded_and_held_for_each_period():
    """The seeded noise of std sigma is held over each period [k dt, (k+1) dt), the instant t = k dt
    included, changes from one period to the next, and has the asked standard deviation and zero mean.
    The instants are the simulator's, k * dt (measured for Drake 1.51), whose quotient by dt falls just
    below k for some k past 2 s (k = 2001, 2005, ...): an index int(t / dt) would hold the previous
    period's sample there."""
    sigma, n = 3.0, 4000
    p = DisturbanceParams(sign_gain=0.0, viscous_gain=0.0, periodic_amplitude=0.0, noise_std=sigma)
    src = DisturbanceSource(p, seed=11, horizon=n * DT, period=DT)
    ctx = src.CreateDefaultContext()
    src.get_input_port().FixValue(ctx, np.zeros(12))

    def at(t):
        ctx.SetTime(t)
        return src.get_output_port().Eval(ctx).copy()
    samples = []
    for k in range(n):
        start = at(k * DT)
        assert np.array_equal(start, at(k * DT + 0.5 * DT)) and np.array_equal(start, at((k + 0.999) * DT)), k
        samples.append(start)
    samples = np.array(samples)
    assert np.all(np.any(np.diff(samples, axis=0) != 0, axis=1))
    assert samples.std() == pytest.approx(sigma, rel=0.03)
    assert abs(samples.mean()) < 4 * sigma / np.sqrt(samples.size)
    again = DisturbanceSource(p, seed=11, horizon=n * DT, period=DT)
    c2 = again.CreateDefaultContext()
    again.get_input_port().FixValue(c2, np.zeros(12))
    c2.SetTime(0.3)
    assert np.array_equal(again.get_output_port().Eval(c2), at(0.3))


def test_the_python_disturbance_branch_applies_section_4_and_the_friction_to_the_plant():
    """With the Cartesian periodic term (no C++ expression for it) ``parts.add_disturbance`` wires
    DisturbanceSource + JointFriction: the plant's applied generalized force is -(f_dis + f_v qd +
    f_s tanh(qd / v_s))."""
    p = DisturbanceParams(periodic_where="cartesian", sign_form="tanh")
    friction = parts.PlantConfig(f_v=30.0, f_s=12.0, v_s=0.02)
    b = DiagramBuilder()
    arm = parts.add_plant(b, DT, parts.PlantConfig())
    parts.add_disturbance(b, p, friction, 0, 1.0, DT, arm.state, arm.applied)
    d = b.Build()
    assert d.HasSubsystemNamed("disturbance") and not d.HasSubsystemNamed("disturbance_and_friction")
    plant = arm.plant
    port = plant.get_applied_generalized_force_input_port()
    rng = np.random.default_rng(2)
    for _ in range(4):
        q = rng.uniform(kin.Q_LOWER, kin.Q_UPPER)
        qd = rng.normal(size=6) * 0.05
        t = rng.uniform(0.0, 5.0)
        ctx = d.CreateDefaultContext()
        ctx.SetTime(t)
        plant.SetPositionsAndVelocities(plant.GetMyMutableContextFromRoot(ctx), np.concatenate([q, qd]))
        want = -(_section4(t, q, qd, p) + 30.0 * qd + 12.0 * np.tanh(qd / 0.02))
        assert np.allclose(port.Eval(plant.GetMyContextFromRoot(ctx)), want, rtol=1e-12, atol=1e-9)
