"""The diagram of the paper's figure 5, for a controller chosen by name: one recipe, read top to bottom.

Controllers: ``ipsmc``, ``power``, ``sign`` (the hybrid loop, differing only in the reaching law),
``computed_torque`` (Drake's InverseDynamicsController on the joint plan), ``impedance`` (the
impedance filter and a task-space computed torque, no sliding mode, no force loop), ``vdc`` (the
rigid-body level of virtual decomposition control on the joint plan, ``recipe.vdc``).  Every
controller gets the same plant, plan, disturbance and seed; the blocks are the parts of
``heavyarm.diagrams.recipe.parts``, and every variant exports the same named signals (``SIGNALS``).
"""
from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from pydrake.systems.framework import DiagramBuilder

from heavyarm.diagrams.recipe import hydraulic, parts, place as contact, sag
from heavyarm.diagrams.recipe.vdc import add_vdc, vdc_controller
from heavyarm.diagrams.recipe.arm import effort_limits
from heavyarm.diagrams.recipe.bed import touch_lift
from heavyarm.systems import trajectory
from heavyarm.systems.contact import SupervisorParams
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.kinematics import JOINT_IS_PRISMATIC, JOINT_NAMES
from heavyarm.systems.sliding_mode import TASK_MIXING, SlidingModeController

SLIDING_MODE = ("ipsmc", "power", "sign")
HYBRID = SLIDING_MODE
JOINT_PLAN = ("computed_torque", "vdc")   # the baselines on the joint plan, with no position loop of eqs. 14-24
CONTROLLERS = SLIDING_MODE + ("computed_torque", "impedance", "vdc")
G = parts.G

TASK = ("x", "y", "z", "theta_x", "theta_a", "sigma")
TASK_UNITS = ("m", "m", "m", "rad", "rad", "m")
JOINT_UNITS = ("m", "rad", "rad", "m", "m", "rad")
FORCE_UNITS = ("N", "N m", "N m", "N", "N", "N m")      # joint forces: prismatic N, revolute N m
SIGNALS = {   # name -> (columns, units): what every diagram logs, every control period
    "state": (tuple(JOINT_NAMES) + tuple(f"{j}_dot" for j in JOINT_NAMES),
              JOINT_UNITS + tuple(f"{u}/s" for u in JOINT_UNITS)),
    "state_r": (tuple(f"{j}_r" for j in JOINT_NAMES) + tuple(f"{j}_dot_r" for j in JOINT_NAMES),
                JOINT_UNITS + tuple(f"{u}/s" for u in JOINT_UNITS)),
    "x_r": (TASK, TASK_UNITS),
    "x_d": (TASK, TASK_UNITS),
    "xdot_d": (TASK, tuple(f"{u}/s" for u in TASK_UNITS)),
    "s": (TASK, tuple(f"{u}/s" for u in TASK_UNITS)),
    "F_d": (("x", "y", "z"), ("N",) * 3),
    "F_e": (("x", "y", "z"), ("N",) * 3),
    "tau_cmd": (tuple(JOINT_NAMES), FORCE_UNITS),
    "tau": (tuple(JOINT_NAMES), FORCE_UNITS),
    "state_measured": (tuple(f"{j}_measured" for j in JOINT_NAMES) + tuple(f"{j}_dot_measured" for j in JOINT_NAMES),
                       JOINT_UNITS + tuple(f"{u}/s" for u in JOINT_UNITS)),
    "plant_state": (None, None),        # the flexible plant's whole state (its own order; parts.actuated_indices)
    "x_tool": (("x", "y", "z"), ("m",) * 3),   # the true tool point of a flexible boom (simulation)
    "incline": (("pitch", "roll"), ("rad", "rad")),   # the tip inclinometer's reading (recipe.sag)
    "load_estimate": (("m_hat",), ("kg",)),            # the payload the sag compensation believes (recipe.sag)
    "x_tool_estimate": (("x", "y", "z"), ("m",) * 3),  # its estimate of the bent tool point (recipe.sag, eq. i5)
    # the place task (issue 13; recipe.place.add_contact_logs): the bed's true normal force on the load, the
    # compensated wrist sensor's estimate of it, the set point, the deepest penetration, the supervisor's phase
    "contact": (("F_true", "F_est", "F_set", "penetration", "phase"), ("N", "N", "N", "m", "1")),
    "F_contact": (("x", "y", "z"), ("N",) * 3),   # the bed's whole force on the load, world frame
    # the hydraulic machine (recipe.hydraulic): per drive p_A, p_B, valve command, flows, supply and throttled power
    "hydraulics": (hydraulic.LOG_COLUMNS, hydraulic.LOG_UNITS),
}


@dataclass
class Station:
    """A built diagram of figure 5: the Diagram, its plant, the loggers of ``SIGNALS`` by name, and
    what a result needs to stand alone (the actuator limits, the sampled plan)."""
    diagram: object
    plant: object
    loggers: dict
    controller: str
    limits: np.ndarray          # actuator effort limits [N, N m]
    velocity_limits: np.ndarray  # the URDF's joint velocity limits [m/s, rad/s] (Drake does not enforce them)
    plan_rows: np.ndarray       # the sampled plan (parts.sample_plan)
    actuated: np.ndarray        # indices of [q, v] of the actuated joints in the plant's state
    delays: list                # (measurement delay, its history at rest): parts.set_initial_state
    ahead: tuple = ()           # logged signals computed for the next instant (``shift_ahead``)
    first: dict = None          # their rows at t = 0, where a plan signal has one (``shift_ahead``)
    q_start: np.ndarray = None  # where the plant starts, when not at the plan's first joints (recipe.sag)

    def release(self) -> None:
        """Lets the diagram be freed once nothing of it is used again (``simulate`` calls it when its
        result is complete); the station is then unusable.  pydrake 1.51 keeps a diagram that holds a
        Python system alive forever: pydrake links the diagram and each system through sets of
        "ref-cycle peers", and a Python system's callbacks, held by its C++ side, refer back to it,
        a cycle with a C++ link that the garbage collector cannot see (measured: 2.7 MB and the whole
        diagram left behind by every 2 s run of ``paper``, 6.2 MB by a 10 s one; a sweep of thousands
        of runs in one worker grows by gigabytes).  This drops the peer sets and empties each Python
        system's attributes, which breaks every such cycle.  Every handle taken from the station dies
        with it: a wrapper of one of its C++ systems (the plant, a logger, a delay of ``delays``) or of
        a context kept past this call points at freed memory, so nothing may keep one."""
        for system in [*self.diagram.GetSystems(), self.diagram]:
            attributes = getattr(system, "__dict__", None)
            if attributes is None:
                continue
            attributes.pop("_pydrake_internal_ref_cycle_peers", None)
            if not type(system).__module__.startswith("pydrake."):     # a Python system of ours
                attributes.clear()
        self.diagram = self.plant = self.loggers = None


def shift_ahead(signals: dict, names, first: dict | None = None) -> dict:
    """The logs of ``names`` moved one row later, in place: a signal sampled at t_n from the plan one
    period ahead (``parts.add_plan``), or computed at a discrete loop's event t_n from it, is logged at
    t_n but belongs to the state logged at t_{n+1}.  Row 0 becomes ``first[name]`` where given (the
    plan at t = 0), else it is kept.  Then every row k of the run's log holds the state, the reference
    and the command of the same instant t_k."""
    for name in names:
        if name in signals:
            x = signals[name]
            x[1:] = x[:-1].copy()
            if first and name in first:
                x[0] = first[name]
    return signals


LOGGED_PLAN = ("state_r", "x_r", "F_d")          # the plan's logged ports
LOGGED_AHEAD = LOGGED_PLAN + ("x_d", "xdot_d")   # logged one period ahead in a discrete loop's diagram


def place_plan(s) -> trajectory.PlacePlan:
    """The place task's plan (``systems.trajectory.PlacePlan``): approach to ``trajectory.q_end`` above
    the bed, the lift's descent and creep to ``place.depth`` below the touch, hold, lift-off."""
    p = s.place
    return trajectory.PlacePlan(tuple(s.trajectory.q_init), tuple(s.trajectory.q_end), s.trajectory.plan_duration,
                                p.descend_duration, touch_lift(s.trajectory.q_end, p.bed), p.creep_height,
                                p.creep_speed, p.depth, p.lift_time, p.lift_duration)


def plan_end(s) -> float:
    """When the scenario's plan stops moving [s]."""
    if s.place.enabled:
        return place_plan(s).t_end
    return s.trajectory.plan_duration if s.trajectory.kind == "quintic" else s.duration


def supervisor_params(s):
    """The place supervisor's settings (``systems.contact.SupervisorParams``) from the scenario."""
    p = s.place
    return SupervisorParams(s.trajectory.plan_duration, p.lift_time, p.threshold, p.debounce, p.force, p.ramp_time,
                            tuple(s.force.task_selection))


def plan_of(s):
    """The scenario's joint plan as a function t -> (q, qd, qdd) (section 4; ERRATA E2-E4; the place
    task's ``place_plan``)."""
    if s.place.enabled:
        return place_plan(s)
    q0, q1 = np.asarray(s.trajectory.q_init, float), np.asarray(s.trajectory.q_end, float)
    if s.trajectory.kind == "cubic":
        return lambda t: trajectory.paper_cubic(t, q0)
    T = s.trajectory.plan_duration
    return lambda t: trajectory.quintic(t, q0, q1, T)


def plan_key(s):
    """What the sampled plan of scenario ``s`` depends on besides its duration, period and payload
    (``parts.sampled_plan``: every controller of a comparison replays the same samples)."""
    tr = s.trajectory
    return (tr.kind, tuple(tr.q_init), tuple(tr.q_end), tr.plan_duration,
            repr(s.place) if s.place.enabled else None)        # the place plan reads s.place too


def sample_plan_once(s):
    """The plan of ``s`` sampled into the process's cache, with its first-order hold (before forking
    workers that build it)."""
    _, rows = parts.plan_trajectory(plan_of(s), s.duration, s.time_step, s.controller_model.payload_mass, plan_key(s))
    sag.sample_once(s, rows, plan_key(s))


def joint_noise(sensors) -> np.ndarray:
    """The standard deviations of the joint sensors' noise on [q (6), qdot (6)] (m or rad, and rates)."""
    pos = np.where(JOINT_IS_PRISMATIC, sensors.position_noise_m, sensors.position_noise_rad)
    vel = np.where(JOINT_IS_PRISMATIC, sensors.velocity_noise_m, sensors.velocity_noise_rad)
    return np.concatenate([pos, vel])


def holding_force(body, q) -> np.ndarray:
    """The actuator forces that hold the (rigid) arm ``body`` at rest at ``q`` [N, N m]: -tau_g(q)."""
    plant = parts.model_plant(body)
    ctx = plant.CreateDefaultContext()
    plant.SetPositions(ctx, np.asarray(q, float))
    return -plant.CalcGravityGeneralizedForces(ctx)


def free_motion_selection(s) -> tuple:
    """The task selection of eq. 26 while nothing is touched (1 = position axis): every axis under
    position control when force control engages at contact (``force.engage: contact``, the default
    reading: in free space the wrist force is m (a + g), with nothing to push on, and eq. 25 could only
    shape the vertical acceleration; docs/readings.md section 1.5), ``force.task_selection`` throughout
    with ``force.engage: always`` (the earlier reading).  The place supervisor switches to
    ``force.task_selection`` at contact."""
    return tuple(s.force.task_selection) if s.force.engage == "always" else (1.0,) * 6


def position_law(s, controller: str, compiled: bool = True, friction: bool = False):
    """The position loop of ``controller`` on the controllers' model of the arm (eqs. 14-24, and for
    the hybrid laws under a task-space mixing also eq. 26, in the same update).

    The sliding-mode laws use the scenario's reaching law, its unit reading and Lambda; the impedance
    baseline is the same task-space loop with a linear law at ``baselines.omega_n`` (critically
    damped, W = D_y).  Every model is ``controller_model`` (arm and payload), except under the joint
    "additive" mixing, whose reading takes the payload out of the position loop (docs/errata.md P4).
    ``compiled``: the update in compiled code (``systems.compiled``) rather than the plain functions;
    ``friction``: the friction compensation of ``controller_model`` added in the same update (for a
    law whose output is the whole command) instead of by ``parts.add_friction_compensation``.
    """
    dt, mixing = s.time_step, s.force.mixing
    hybrid = controller in HYBRID
    belief = s.controller_model
    if hybrid and mixing == "additive":
        belief = dataclasses.replace(belief, payload_weight=0.0)
    model = ArmModel(parts.model_plant(belief))
    c = s.controller_model
    fric = dict(compiled=compiled, friction=(c.f_v, c.f_s, c.v_s) if friction and (c.f_v or c.f_s) else None)
    if hybrid:
        sm = s.sliding_mode
        return SlidingModeController(model, controller, sm.laws, sm.Lambda, dt, sm.reaching_scale, output_F_p=False,
                                     force_input=True, units=sm.units,
                                     mixing=mixing if mixing in TASK_MIXING else None,
                                     task_selection=free_motion_selection(s),
                                     selection_input=s.place.enabled and mixing in TASK_MIXING, levers=sm.rotation_levers(),
                                     **fric)
    w = s.baselines.omega_n
    return SlidingModeController(model, "linear", None, w, dt, "inertia", output_F_p=False, linear_gain=w, **fric)


def _add_force_sensing(builder, s, controller, arm, state, plan, law, delays, signals, measure_force, fused):
    """The measured force the force loop compares with eq. 25's reference: on the place task the wrist F/T
    sensor compensated with the believed load, the supervisor and the contact logs (``recipe.place``),
    else the force sensor at the payload weld.  Adds the logged signals to ``signals``.

    Returns (F_ref, F_e, supervisor): eq. 25's reference and measured force, and the place supervisor
    (None off the place task); F_ref and F_e are None when nothing is measured.
    """
    dt, sensors, plant = s.time_step, s.plant.sensors, arm.plant
    F_ref = F_e = supervisor = None     # eq. 25's reference and measured force, as the force loop sees them
    if s.place.enabled:                 # the wrist F/T sensor compensated with the believed load; the supervisor
        wrist = contact.add_wrist_sensor(builder, plant, arm.state, s.controller_model.payload_mass,
                                         s.force.sensor_filter, dt, sensors.force_noise, sensors.delay_steps,
                                         s.duration, [s.seed, 2], delays)
        supervisor = contact.add_supervisor(builder, supervisor_params(s), dt, wrist.F_comp)
        logs = contact.add_contact_logs(builder, plant, arm.state, wrist.F_comp, supervisor)
        signals.update(F_e=wrist.F_e, contact=logs.contact, F_contact=logs.F_contact)
        F_ref, F_e = supervisor.F_d, wrist.F_comp      # eq. 25 on the contact force: F_d = [0, 0, -F_set]
    elif measure_force or controller != "computed_torque":
        F_e = signals["F_e"] = parts.add_force_sensor(builder, plant, arm.state, s.force.sensor_filter, dt,
                                                      sensors.force_noise, sensors.delay_steps, s.duration,
                                                      [s.seed, 2], delays,
                                                      host=law if fused and state is arm.state else None)
        F_ref = plan.F_d
    return F_ref, F_e, supervisor


def _add_control(builder, s, controller, law, state, plan, F_ref, F_e, supervisor, signals, hosted=True):
    """The controller's command tau_cmd (before the friction compensation): computed torque or VDC on
    the joint plan, or the impedance filter (eqs. 12-13), the force loop (eq. 25) and the position loop (eqs.
    14-24) mixed by eq. 26; with the place supervisor wired to the reference it switches.  Adds the
    logged x_d, xdot_d and s to ``signals``.  ``hosted``: the filter and the force loop in the fused
    position loop's update where it hosts the force sensor (``parts.add_impedance``)."""
    dt, belief, place = s.time_step, s.controller_model, s.place if s.place.enabled else None
    if controller in JOINT_PLAN:
        if controller == "computed_torque":
            tau_cmd = parts.add_computed_torque(builder, parts.model_plant(belief), s.baselines.omega_n, state, plan)
        else:                           # discrete, on the plan of the instant of the state it reads
            tau_cmd = add_vdc(builder, law, state, plan).tau
        if supervisor is not None:      # (the supervisor never switches this controller)
            contact.connect_supervisor(builder, supervisor, state, plan.x_r)
    else:
        # the fused position loop computes eqs. 12-13 and 25 in its own update where it hosts the sensor
        host = law if hosted and supervisor is None and law.can_host_impedance else None
        x_d = parts.add_impedance(builder, s.impedance, dt, plan, F_e, F_I=F_ref, host=host)
        if supervisor is not None:
            contact.connect_supervisor(builder, supervisor, state, x_d.x_d)
            if controller in HYBRID:    # the selection switches back: z resumes position control from where it is
                x_d = SimpleNamespace(**{**vars(x_d),
                                         "x_d": contact.add_reference_offset(builder, supervisor, x_d.x_d)})
        F_f = parts.add_force_loop(builder, s.force.K_fp, F_ref, F_e, host=host) if controller in HYBRID else None
        task_mixing = controller in HYBRID and s.force.mixing in TASK_MIXING
        # the part of F_d the position loop's model already carries: the payload's m (xddot_r + g) of the plan,
        # and none of the contact reference (the model has no bed), which eq. 25 then adds whole
        carried = None if not task_mixing else plan.F_d if place is None else parts.add_zero(builder, 3, "model_carried_force")
        position = parts.add_position_loop(builder, law, x_d, state, F_f, carried,
                                           S=supervisor.S if (supervisor is not None and task_mixing) else None)
        if task_mixing:                 # eq. 26 in task space, inside the position loop's update
            tau_cmd = position.tau
        elif controller in HYBRID:      # eq. 26 on joints (the earlier readings)
            tau_cmd = parts.add_mixer(builder, s.force.selection, s.force.mixing, position.tau_p, position.tau_f)
        else:
            tau_cmd = position.tau_p
        signals.update(x_d=x_d.x_d, xdot_d=x_d.xdot_d, s=position.s)
    return tau_cmd


def build(s, controller: str = "ipsmc", meshcat=None, measure_force: bool = True, fused: bool = True,
          separate_loggers: bool = False, host_filters: bool = True) -> Station:
    """Figure 5 for ``controller`` on scenario ``s``.

    Args:
        s: the scenario (``heavyarm.diagrams.scenario.Scenario``): ``s.plant`` is what is
            simulated, ``s.controller_model`` what every controller believes.
        controller: one of ``CONTROLLERS``.
        meshcat: a Meshcat instance to visualise in, or None.
        measure_force: False leaves the force sensor out of the computed-torque diagram, which does
            not use it (the all-C++ benchmark anchor); F_e is then not logged.
        fused: True (the default) computes the position loop in compiled code, with the force
            sensor's reading and filter and the friction compensation in the same update where it
            can (one Python callback per step); False builds every block separately on the plain
            numpy functions (the oracle the fused diagram is tested against, to 1e-9).
        separate_loggers: a VectorLogSink per signal instead of one for all (``parts.add_loggers``;
            the benchmark's anchor, kept as the speed issue measured it).
        host_filters: with ``fused``, the impedance filter and the force loop computed in the position
            loop's update where it hosts the force sensor (the default: bit for bit their C++ blocks,
            which False keeps beside it, as the test of that and the benchmark's ``step_parts`` build it).
    Returns:
        A ``Station``: the diagram, its plant and the loggers of every signal in ``SIGNALS``.
    """
    if controller not in CONTROLLERS:
        raise ValueError(f"controller must be one of {CONTROLLERS}, got {controller!r}")
    dt, belief = s.time_step, s.controller_model
    continuous = controller == "computed_torque"        # the PID of InverseDynamicsController
    # A discrete actuator block (the lag, the valves) reads at its event t_n what the controller holds: a
    # discrete loop's command of the period before, a continuous controller's of the state x(t_{n+1}) it
    # reads there.  So behind one, computed torque too reads the plan ahead and holds its command a period
    # (parts.add_hold): every controller then reaches the actuators alike (docs/hydraulics.md, Timing).
    held = continuous and s.plant.actuators.enabled
    builder = DiagramBuilder()
    place = s.place if s.place.enabled else None       # the bed and the place task (issue 13)
    arm = parts.add_plant(builder, dt, s.plant, bed=place.bed if place else None)
    plant, sensors = arm.plant, s.plant.sensors
    limits = effort_limits(plant)
    delays = []                 # measurement delays, whose history starts at rest (parts.set_initial_state)
    plan = parts.add_plan(builder, plan_of(s), s.duration, dt, payload_mass=belief.payload_mass, key=plan_key(s),
                          ahead=(not continuous or held) and s.reference_timing == "same_instant")
    q_start = sag.start_joints(s, plan, plan_key(s))        # the plan's first joints, or the sag-corrected ones
    state = parts.add_measurement(builder, arm.state, joint_noise(sensors), sensors.delay_steps, dt, s.duration,
                                  [s.seed, 1], "joint_sensors", np.concatenate([q_start, np.zeros(6)]), delays)
    tilt = sag.add_inclinometer(builder, s, plant)          # the boom tip's inclinometer, when it has one
    # what the controllers follow: the plan, or the plan with the boom's sag compensated (the same for all)
    reference = sag.compensate(builder, s, plan, state, tilt, plan_key(s))
    # The discrete loops read, at their event t_n, the state the plant has just stepped to, x(t_{n+1}):
    # they get the plan sample of that instant (parts.add_plan), which the logs then shift by a row; the
    # continuous computed torque gets the plan of its own instant.
    signals = {"state": arm.state, "state_r": plan.state_r, "x_r": plan.x_r, "F_d": plan.F_d}
    if sensors.enabled:
        signals["state_measured"] = state
    if s.plant.boom.model != "rigid":
        signals["plant_state"] = plant.get_state_output_port()
    signals.update(getattr(reference, "logs", {}), **({"incline": tilt} if tilt is not None else {}))
    law = None
    if controller == "vdc":               # the whole command in one compiled update (fused=True)
        law = vdc_controller(belief, s.baselines.omega_n, dt, friction=fused)
    elif controller != "computed_torque":   # eqs. 14-24, with what a fused update takes in (fused=True)
        F_f_joint = controller in HYBRID and s.force.mixing not in TASK_MIXING
        law = position_law(s, controller, compiled=fused, friction=fused and not F_f_joint)
    F_ref, F_e, supervisor = _add_force_sensing(builder, s, controller, arm, state, reference, law, delays, signals,
                                                measure_force, fused)
    tau_cmd = _add_control(builder, s, controller, law, state, reference, F_ref, F_e, supervisor, signals,
                           hosted=fused and host_filters and plan.ahead)   # (x_d logged a row later)
    ahead = () if not plan.ahead else LOGGED_PLAN if getattr(law, "hosts_impedance", False) else LOGGED_AHEAD
    if law is None or law.friction is None:     # else the law's update has added it
        tau_cmd = parts.add_friction_compensation(builder, belief, state, tau_cmd, continuous)
    hold = holding_force(s.plant, s.trajectory.q_init)
    if held:
        tau_cmd = parts.add_hold(builder, tau_cmd, dt, np.clip(hold, -limits, limits), delays)
    tau = parts.add_saturation(builder, limits, tau_cmd)
    rest = holding_force(s.plant, q_start)          # what the actuators hold where the plant starts
    if s.plant.actuators.model == "hydraulic":
        drives = hydraulic.add_hydraulic_drives(builder, s.plant.actuators, sensors.pressure_noise, dt, s.duration,
                                                [s.seed, 3], tau, arm.state, state, q_start, rest)
        tau = drives.GetOutputPort("tau")
        signals["hydraulics"] = drives.GetOutputPort("hydraulics")
    else:
        tau = parts.add_actuators(builder, s.plant.actuators, limits, dt, tau, rest)
    builder.Connect(tau, plant.get_actuation_input_port())

    parts.add_disturbance(builder, s.disturbance, s.plant, s.seed, s.duration, dt, arm.state, arm.applied,
                          continuous_states=continuous)
    if meshcat is not None:
        parts.add_visualizer(builder, arm.scene_graph, meshcat)
    loggers = parts.add_loggers(builder, {**signals, "tau_cmd": tau_cmd, "tau": tau}, dt, separate_loggers)
    diagram = builder.Build()
    diagram.set_name(f"heavyarm_{controller}")
    vmax = np.array([plant.GetJointByName(n).velocity_upper_limits()[0] for n in JOINT_NAMES])
    return Station(diagram, plant, loggers, controller, limits, vmax, plan.rows, parts.actuated_indices(plant),
                   delays, ahead,
                   {n: parts.plan_row(plan.rows, n) for n in LOGGED_PLAN} if plan.ahead else None,
                   None if s.controller_model.boom.compensation == "none" else q_start)
