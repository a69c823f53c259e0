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

from diagrams.plant import make_model_plant, make_plant
from diagrams.scenario import Scenario
from diagrams.summary import effort_limits
from systems import trajectory
from systems.disturbances import DisturbanceSource, JointFriction
from systems.dynamics import ArmModel
from systems.force import ExpectedForce, ForceController, SelectionMixer
from systems.impedance import ImpedanceFilter
from systems.sensors import EndEffectorState, ForceSensor
from systems.sliding_mode import SlidingModeController

HYBRID = ("ipsmc", "power", "sign")
CONTROLLERS = HYBRID + ("computed_torque", "impedance")
G = 9.81


@dataclass
class Built:
    diagram: object
    plant: object
    loggers: dict            # signal name -> VectorLogSink
    controller: str


def plan_of(s: Scenario):
    q0, q1 = np.asarray(s.trajectory.q_init, float), np.asarray(s.trajectory.q_end, float)
    if s.trajectory.kind == "cubic":
        return lambda t: trajectory.paper_cubic(t, q0)
    T = s.trajectory.plan_duration
    return lambda t: trajectory.quintic(t, q0, q1, T)


def build(s: Scenario, controller: str = "ipsmc", meshcat=None) -> Built:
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
    builder.Connect(plant.get_body_poses_output_port(), sensor.GetInputPort("body_poses"))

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
        model = ArmModel(make_model_plant(
            payload_mass=0.0 if hybrid and s.force.mixing == "additive" else m_nominal))
        if hybrid:
            smc = SlidingModeController(model, controller, s.sliding_mode.laws, s.sliding_mode.Lambda, dt,
                                        s.sliding_mode.reaching_scale)
        else:
            w = s.baselines.omega_n
            laws = type(s.sliding_mode.laws)(linear_gain=w)
            smc = SlidingModeController(model, "linear", laws, w, dt, "inertia")
        smc = builder.AddNamedSystem("position_controller", smc)
        for name in ("x_d", "xdot_d", "xddot_d"):
            builder.Connect(imp.GetOutputPort(name), smc.GetInputPort(name))
        builder.Connect(state, smc.GetInputPort("state"))

        # Force loop (eq. 25) and the selection mixer with saturation (eq. 26).
        if hybrid:
            fc = builder.AddNamedSystem("force_controller", ForceController(s.force.K_fp))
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
    dist = builder.AddNamedSystem("disturbance", DisturbanceSource(s.disturbance, s.seed, s.duration, dt))
    fric = builder.AddNamedSystem("friction", JointFriction(s.friction.f_v, s.friction.f_s, s.friction.v_s))
    add = builder.AddNamedSystem("applied_forces", Adder(2, 6))
    builder.Connect(state, dist.get_input_port())
    builder.Connect(state, fric.get_input_port())
    builder.Connect(dist.get_output_port(), add.get_input_port(0))
    builder.Connect(fric.get_output_port(), add.get_input_port(1))
    builder.Connect(add.get_output_port(), plant.get_applied_generalized_force_input_port())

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
    return Built(diagram, plant, loggers, controller)
