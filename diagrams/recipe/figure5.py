"""The diagram of the paper's figure 5, for a controller chosen by name; read top to bottom.

Controllers: ``ipsmc``, ``power``, ``sign`` (the hybrid loop, differing only in the reaching law),
``computed_torque`` (Drake's InverseDynamicsController on the joint plan), ``impedance`` (impedance
filter and task-space computed torque, no sliding mode, no force loop).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.primitives import Adder, ConstantVectorSource, LogVectorOutput, Saturation

from heavyarm.diagrams.recipe.plant import make_model_plant, make_plant
from heavyarm.diagrams.experiment.scenario import Scenario
from heavyarm.diagrams.recipe.arm import effort_limits
from heavyarm.systems import trajectory
from heavyarm.systems.disturbances import DisturbanceSource, JointFriction
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.force import ExpectedForce, ForceController, SelectionMixer
from heavyarm.systems.impedance import ImpedanceFilter
from heavyarm.systems.sensors import EndEffectorState, ForceSensor
from heavyarm.systems.sliding_mode import SlidingModeController

HYBRID = ("ipsmc", "power", "sign")
CONTROLLERS = HYBRID + ("computed_torque", "impedance")
G = 9.81


@dataclass
class Built:
    diagram: object
    plant: object
    loggers: dict            # signal name -> VectorLogSink
    controller: str
    limits: np.ndarray = None   # actuator effort limits [N, N m]
    post: object = None         # raw logs -> the named series (the fast diagram computes some after the run)

    def series(self, raw: dict) -> dict:
        return self.post(raw) if self.post else raw


def plan_of(s: Scenario):
    q0, q1 = np.asarray(s.trajectory.q_init, float), np.asarray(s.trajectory.q_end, float)
    if s.trajectory.kind == "cubic":
        return lambda t: trajectory.paper_cubic(t, q0)
    T = s.trajectory.plan_duration
    return lambda t: trajectory.quintic(t, q0, q1, T)


def build(s: Scenario, controller: str = "ipsmc", meshcat=None, fast: bool = True,
          measure_force: bool = True) -> Built:
    """The diagram for ``controller``: the fast wiring (default) or the per-block reference wiring,
    which gives the same results to rounding.  ``measure_force=False`` (computed_torque, fast only)
    leaves out the force sensor, which that controller does not use: the all-C++ benchmark anchor."""
    if fast:
        return build_fast(s, controller, meshcat, measure_force)
    return build_reference(s, controller, meshcat)


def build_reference(s: Scenario, controller: str = "ipsmc", meshcat=None) -> Built:
    """One Python LeafSystem per block of figure 5, wired as the figure draws it."""
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    dt = s.time_step
    builder = DiagramBuilder()
    builder, plant, scene_graph = make_plant(builder, time_step=dt)
    limits = effort_limits(plant)
    m_nominal = s.nominal_payload_weight / G

    # Trajectory source and force reference (F_I of eq. 12, F_d of eq. 25).
    ref = builder.AddNamedSystem("reference", trajectory.PlanReference(plan_of(s)))
    expected = builder.AddNamedSystem("expected_force", ExpectedForce(m_nominal, G))
    builder.Connect(ref.GetOutputPort("xddot_r"), expected.get_input_port())

    # Sensors.
    state = plant.get_state_output_port()
    ee = builder.AddNamedSystem("end_effector_state", EndEffectorState())
    builder.Connect(state, ee.get_input_port())
    sensor = builder.AddNamedSystem("force_sensor", ForceSensor(plant, tau_filter=s.force.sensor_filter, period=dt))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("state"))

    loggers = {}
    if controller in HYBRID or controller == "impedance":
        # Impedance outer loop (eqs. 12-13) -> x_d, xdot_d, xddot_d.
        imp = builder.AddNamedSystem("impedance", ImpedanceFilter(s.impedance.M_d, s.impedance.B_d,
                                                                  s.impedance.K_d, period=dt))
        for name in ("x_r", "xdot_r", "xddot_r"):
            builder.Connect(ref.GetOutputPort(name), imp.GetInputPort(name))
        builder.Connect(expected.get_output_port(), imp.GetInputPort("F_I"))
        builder.Connect(sensor.get_output_port(), imp.GetInputPort("F_e"))

        # Position loop (eqs. 14-24) on the controller's own model of the arm.
        hybrid = controller in HYBRID
        smc = builder.AddNamedSystem("position_controller", _position_loop(s, controller, fast=False))
        for name in ("x_d", "xdot_d", "xddot_d"):
            builder.Connect(imp.GetOutputPort(name), smc.GetInputPort(name))
        builder.Connect(state, smc.GetInputPort("state"))

        # Force loop (eq. 25) and the selection mixer with saturation (eq. 26).
        if hybrid:
            fc = builder.AddNamedSystem("force_controller", ForceController(s.force.K_fp, period=dt))
            builder.Connect(expected.get_output_port(), fc.GetInputPort("F_d"))
            builder.Connect(sensor.get_output_port(), fc.GetInputPort("F_e"))
            builder.Connect(state, fc.GetInputPort("state"))
            tau_f = fc.GetOutputPort("tau_f")
            selection = s.force.selection
        else:
            tau_f = builder.AddSystem(ConstantVectorSource(np.zeros(6))).get_output_port()
            selection = np.ones(6)
        mixer = builder.AddNamedSystem("mixer", SelectionMixer(limits, selection,
                                                               s.force.mixing if hybrid else "additive"))
        builder.Connect(smc.GetOutputPort("tau_p"), mixer.GetInputPort("tau_p"))
        builder.Connect(tau_f, mixer.GetInputPort("tau_f"))
        tau = mixer.GetOutputPort("tau")
        loggers["s"] = LogVectorOutput(smc.GetOutputPort("s"), builder, dt)
        loggers["saturated"] = LogVectorOutput(mixer.GetOutputPort("saturated"), builder, dt)
        loggers["x_d"] = LogVectorOutput(imp.GetOutputPort("x_d"), builder, dt)
    else:
        # Joint-space computed torque (C++), the model knowing the nominal payload.
        ctrl_plant = make_model_plant(payload_mass=m_nominal)
        w = s.baselines.omega_n
        idc = builder.AddNamedSystem("computed_torque", InverseDynamicsController(
            ctrl_plant, np.full(6, w * w), np.zeros(6), np.full(6, 2 * w), True))
        builder.Connect(state, idc.get_input_port_estimated_state())
        builder.Connect(ref.GetOutputPort("state_r"), idc.get_input_port_desired_state())
        builder.Connect(ref.GetOutputPort("a_r"), idc.get_input_port_desired_acceleration())
        sat = builder.AddNamedSystem("saturation", Saturation(-limits, limits))
        builder.Connect(idc.get_output_port_control(), sat.get_input_port())
        tau = sat.get_output_port()

    builder.Connect(tau, plant.get_actuation_input_port())

    # Section 4's disturbance and friction, identical for every controller.
    add_disturbance_and_friction(builder, s, plant)

    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams(publish_period=1 / 30))

    loggers["x_r"] = LogVectorOutput(ref.GetOutputPort("x_r"), builder, dt)
    loggers["x_e"] = LogVectorOutput(ee.GetOutputPort("x_e"), builder, dt)
    loggers["state"] = LogVectorOutput(state, builder, dt)
    loggers["F_e"] = LogVectorOutput(sensor.get_output_port(), builder, dt)
    loggers["F_d"] = LogVectorOutput(expected.get_output_port(), builder, dt)
    loggers["tau"] = LogVectorOutput(tau, builder, dt)
    diagram = builder.Build()
    diagram.set_name(f"heavyarm_{controller}")
    return Built(diagram, plant, loggers, controller, limits)


def add_disturbance_and_friction(builder, s: Scenario, plant) -> None:
    """f_dis and the joint friction as the Python sources of systems.disturbances, summed into the
    plant's applied generalized force."""
    state = plant.get_state_output_port()
    dist = builder.AddNamedSystem("disturbance", DisturbanceSource(s.disturbance, s.seed, s.duration, s.time_step))
    fric = builder.AddNamedSystem("friction", JointFriction(s.friction.f_v, s.friction.f_s, s.friction.v_s))
    add = builder.AddNamedSystem("applied_forces", Adder(2, 6))
    builder.Connect(state, dist.get_input_port())
    builder.Connect(state, fric.get_input_port())
    builder.Connect(dist.get_output_port(), add.get_input_port(0))
    builder.Connect(fric.get_output_port(), add.get_input_port(1))
    builder.Connect(add.get_output_port(), plant.get_applied_generalized_force_input_port())


def _position_loop(s: Scenario, controller: str, fast: bool):
    """The position controller of ``controller`` and its model (identical in both wirings)."""
    dt = s.time_step
    m_nominal = s.nominal_payload_weight / G
    hybrid = controller in HYBRID
    model = ArmModel(make_model_plant(payload_mass=0.0 if hybrid and s.force.mixing == "additive" else m_nominal))
    kw = dict(output_F_p=False, force_input=hybrid) if fast else {}
    if hybrid:
        return SlidingModeController(model, controller, s.sliding_mode.laws, s.sliding_mode.Lambda, dt,
                                     s.sliding_mode.reaching_scale, **kw)
    w = s.baselines.omega_n
    return SlidingModeController(model, "linear", type(s.sliding_mode.laws)(linear_gain=w), w, dt, "inertia", **kw)


def build_fast(s: Scenario, controller: str = "ipsmc", meshcat=None, measure_force: bool = True) -> Built:
    """Figure 5 with C++ primitives wherever Drake has one (diagrams.fast says which)."""
    from heavyarm.diagrams.recipe import fast as F
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    dt = s.time_step
    builder, plant, scene_graph = make_plant(DiagramBuilder(), time_step=dt)
    limits = effort_limits(plant)
    m_nominal = s.nominal_payload_weight / G
    loggers = {}

    # The plan and the force reference, sampled at the controller's instants: [q_r, v_r | a_r | x_r.., F_d].
    times, rows = F.sample_plan(plan_of(s), s.duration, dt, m_nominal, G)
    plan = F.plan_source(builder, times, rows)
    split = builder.AddSystem(F.Demultiplexer([12, 6, 21]))
    builder.Connect(plan.get_output_port(), split.get_input_port())
    state = plant.get_state_output_port()
    if measure_force or controller != "computed_torque":
        sensor = builder.AddNamedSystem("force_sensor", ForceSensor(plant, tau_filter=s.force.sensor_filter,
                                                                    period=dt))
        builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
        builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("state"))
        F.log(builder, loggers, "F_e", sensor.get_output_port(), dt)

    if controller in HYBRID or controller == "impedance":
        hybrid = controller in HYBRID
        u = builder.AddSystem(F.Multiplexer([21, 3]))          # [x_r, xdot_r, xddot_r, F_I | F_e]
        builder.Connect(split.get_output_port(2), u.get_input_port(0))
        builder.Connect(sensor.get_output_port(), u.get_input_port(1))
        imp = builder.AddNamedSystem("impedance", F.impedance_system(s.impedance.M_d, s.impedance.B_d,
                                                                     s.impedance.K_d, dt))
        builder.Connect(u.get_output_port(), imp.get_input_port())
        x_d = builder.AddSystem(F.Demultiplexer([6, 6, 6, 3]))
        builder.Connect(imp.get_output_port(), x_d.get_input_port())
        smc = builder.AddNamedSystem("position_controller", _position_loop(s, controller, fast=True))
        for i, name in enumerate(("x_d", "xdot_d", "xddot_d")):
            builder.Connect(x_d.get_output_port(i), smc.GetInputPort(name))
        builder.Connect(state, smc.GetInputPort("state"))
        held = builder.AddSystem(F.Demultiplexer(6 * len(smc.held_names), 6))
        builder.Connect(smc.GetOutputPort("held"), held.get_input_port())
        out = {name: held.get_output_port(i) for i, name in enumerate(smc.held_names)}
        cmd = out["tau_p"]
        if hybrid:
            fg = builder.AddNamedSystem("force_controller", F.force_gain(s.force.K_fp))
            builder.Connect(u.get_output_port(), fg.get_input_port())
            builder.Connect(fg.get_output_port(), smc.GetInputPort("F_f"))
            S = np.asarray(s.force.selection, float)
            mix = builder.AddNamedSystem("mixer", F.Adder(2, 6))
            tau_f = builder.AddSystem(F.MatrixGain(np.diag(1.0 - S)))
            builder.Connect(out["tau_f"], tau_f.get_input_port())
            if s.force.mixing == "literal":
                tau_p = builder.AddSystem(F.MatrixGain(np.diag(S)))
                builder.Connect(cmd, tau_p.get_input_port())
                cmd = tau_p.get_output_port()
            builder.Connect(cmd, mix.get_input_port(0))
            builder.Connect(tau_f.get_output_port(), mix.get_input_port(1))
            cmd = mix.get_output_port()
        F.log(builder, loggers, "s", out["s"], dt)
        F.log(builder, loggers, "tau_cmd", cmd, dt)
        F.log(builder, loggers, "impedance", imp.get_output_port(), dt)
    else:
        idc = builder.AddNamedSystem("computed_torque", InverseDynamicsController(
            make_model_plant(payload_mass=m_nominal), np.full(6, s.baselines.omega_n ** 2), np.zeros(6),
            np.full(6, 2 * s.baselines.omega_n), True))
        builder.Connect(state, idc.get_input_port_estimated_state())
        builder.Connect(split.get_output_port(0), idc.get_input_port_desired_state())
        builder.Connect(split.get_output_port(1), idc.get_input_port_desired_acceleration())
        cmd = idc.get_output_port_control()
    sat = builder.AddNamedSystem("saturation", F.Saturation(-limits, limits))
    builder.Connect(cmd, sat.get_input_port())
    builder.Connect(sat.get_output_port(), plant.get_actuation_input_port())

    dist = F.symbolic_disturbance(s.disturbance, s.friction, continuous_states=controller == "computed_torque")
    if dist is not None:
        dist = builder.AddNamedSystem("disturbance_and_friction", dist)
        builder.Connect(state, dist.get_input_port())
        builder.Connect(dist.get_output_port(), plant.get_applied_generalized_force_input_port())
    else:
        add_disturbance_and_friction(builder, s, plant)

    if meshcat is not None:
        from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams
        MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams(publish_period=1 / 30))
    F.log(builder, loggers, "state", state, dt)
    F.log(builder, loggers, "tau", sat.get_output_port(), dt)
    diagram = builder.Build()
    diagram.set_name(f"heavyarm_{controller}_fast")
    return Built(diagram, plant, loggers, controller, limits, lambda raw: F.post_process(raw, limits, rows))
