"""The blocks of figure 5, one ``add_*(builder, config, ...)`` part each, realised once.

Each part adds its block to a ``DiagramBuilder`` in the fastest form that keeps it a named block (a
Drake C++ primitive where Drake has one, a Python LeafSystem of ``heavyarm.systems`` where the
mathematics needs it) and returns its output ports by name.  The mathematics is in
``heavyarm.systems``; a part only wires it.  ``heavyarm.diagrams.recipe.figure5.build`` calls them in
the order of the figure.
"""

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from pydrake.systems.controllers import InverseDynamicsController
from pydrake.systems.primitives import (Adder, Demultiplexer, DiscreteTimeDelay, LinearSystem, LogVectorOutput, MatrixGain,
                                        Multiplexer, Saturation, SymbolicVectorSystem, TrajectorySource,
                                        ZeroOrderHold)
from pydrake.math import BsplineBasis
from pydrake.trajectories import BsplineTrajectory, PiecewisePolynomial

from heavyarm.diagrams.recipe import boom
from heavyarm.diagrams.recipe.boom import BoomConfig
from heavyarm.diagrams.recipe.machine import make_plant
from heavyarm.diagrams.recipe.plant import ArmBody, make_model_plant
from heavyarm.systems import compiled
from heavyarm.systems.actuators import ActuatorDynamics
from heavyarm.systems.disturbances import DisturbanceParams, DisturbanceSource, JointFriction, symbolic_disturbance
from heavyarm.systems.kinematics import JOINT_NAMES
from heavyarm.systems.force import force_law_matrix, selection_matrices
from heavyarm.systems.impedance import impedance_state_space
from heavyarm.systems.inclinometer import InclinometerParams
from heavyarm.systems.sensors import ForceSensor

G = 9.81
DISABLED = DisturbanceParams(enabled=False)     # f_dis off: symbolic_disturbance is then the friction alone
PLAN_LAYOUT = (("state_r", 12), ("a_r", 6), ("x_r", 6), ("xdot_r", 6), ("xddot_r", 6), ("F_d", 3))


def _named(builder, system, name):
    system.set_name(name)
    return builder.AddSystem(system)


@dataclass
class ActuatorConfig:
    """The actuators' force response (``plant.actuators``; systems.actuators): hydraulic drives lag
    their valve command and cannot change their force faster than the pump and valve deliver."""
    model: str = "lag"              # "ideal", "lag" (the two fields below; both 0: ideal) or "hydraulic"
    time_constant: float = 0.0      # s, first-order lag of every actuator (0: none)
    rate_limit: float = 0.0         # 1/s: |d tau / dt| at most this many effort limits per second (0: none)
    # model: hydraulic (recipe/hydraulic.py, docs/hydraulics.md): the actuator level's force gain k_F, the
    # drives' sub-steps per period, and the machine's drives against the catalogue the actuator level holds
    force_gain: float = 50.0        # 1/s
    substeps: int = 8
    area_scale: float = 1.0
    valve_scale: float = 1.0
    friction_scale: float = 1.0

    BOUNDS = {"time_constant": (0.0, 1.0, True, True, "s"), "rate_limit": (0.0, 1e4, True, True, "1/s"),
              "force_gain": (0.0, 1e4, False, True, "1/s"), "substeps": (1, 1000, True, True, ""),
              "area_scale": (0.5, 2.0, True, True, ""), "valve_scale": (0.2, 5.0, True, True, ""),
              "friction_scale": (0.0, 100.0, True, True, "")}
    CHOICES = {"model": ("ideal", "lag", "hydraulic")}

    @property
    def enabled(self) -> bool:
        """True when the actuators are not ideal."""
        return self.model == "hydraulic" or (self.model == "lag" and (self.time_constant > 0 or self.rate_limit > 0))


@dataclass
class SensorConfig:
    """What the controllers measure (``plant.sensors``): seeded white noise and a delay on the joint
    state and the force sensor, as encoders, tachometers and a wrist F/T sensor give them."""
    position_noise_m: float = 0.0       # m, std on the prismatic joints' positions
    position_noise_rad: float = 0.0     # rad, std on the revolute joints' positions
    velocity_noise_m: float = 0.0       # m/s, std on the prismatic joints' velocities
    velocity_noise_rad: float = 0.0     # rad/s, std on the revolute joints' velocities
    force_noise: float = 0.0            # N, std on each component of F_e
    delay_steps: int = 0                # control periods between a measurement and its use
    pressure_noise: float = 0.0         # Pa, std on each chamber pressure the actuator level reads (hydraulic)

    BOUNDS = {"position_noise_m": (0.0, 1.0, True, True, "m"), "position_noise_rad": (0.0, 1.0, True, True, "rad"),
              "velocity_noise_m": (0.0, 10.0, True, True, "m/s"), "velocity_noise_rad": (0.0, 10.0, True, True, "rad/s"),
              "force_noise": (0.0, 1e5, True, True, "N"), "delay_steps": (0, 1000, True, True, "periods"),
              "pressure_noise": (0.0, 1e7, True, True, "Pa")}

    @property
    def enabled(self) -> bool:
        """True when the measurements are not exact."""
        return self.delay_steps > 0 or any(getattr(self, k) > 0 for k in self.BOUNDS if k != "delay_steps")


@dataclass
class PlantConfig(ArmBody):
    """The simulated machine (scenario ``plant``): what it is made of (``ArmBody``), its boom, its
    actuators and its sensors."""
    boom: BoomConfig = field(default_factory=BoomConfig)
    actuators: ActuatorConfig = field(default_factory=ActuatorConfig)
    sensors: SensorConfig = field(default_factory=SensorConfig)
    inclinometer: InclinometerParams = field(default_factory=InclinometerParams)   # the boom tip's (recipe.sag)


def add_plant(builder, time_step: float, config: PlantConfig, bed=None):
    """The arm of Table 1 with its payload, as ``config`` says (payload, link masses, rigid or flexible boom),
    and with ``bed`` (a ``recipe.bed.BedConfig``) the truck bed and the load's feet (issue 13).

    Returns a namespace: ``plant`` (finalized), ``scene_graph``, ``state`` (the measured state [q, v]
    of the six actuated joints, what every controller, sensor and logger reads: the plant's own state
    port for the rigid arm, a C++ MatrixGain selecting it for the flexible one) and ``applied`` (the
    input taking generalized forces on the six actuated joints).
    """
    _, plant, scene_graph = make_plant(builder, time_step=time_step, payload_mass=config.payload_mass,
                                       link_scales=config.scales(), boom=config.boom, bed=bed)
    if config.boom.model == "rigid":
        state, applied = plant.get_state_output_port(), plant.get_applied_generalized_force_input_port()
    else:
        state, applied = boom.add_measured_state(builder, plant), boom.add_actuated_forces(builder, plant)
    return SimpleNamespace(plant=plant, scene_graph=scene_graph, state=state, applied=applied)


def set_initial_state(plant, context, q, delays=(), root=None) -> None:
    """The plant at rest at the actuated positions ``q``; a flexible boom at its static equilibrium there
    (from zero bending it would drop by its sag and ring before the controllers act).  Each measurement
    delay of ``delays`` (``add_measurement``) starts with its history at rest (``root``: the diagram's
    context)."""
    for delay, history in delays:
        delay.GetMyMutableContextFromRoot(root).SetDiscreteState(history)
    if plant.num_positions() == 6:
        plant.SetPositions(context, np.asarray(q, float))
        plant.SetVelocities(context, np.zeros(6))
    else:
        boom.set_static_equilibrium(plant, context, np.asarray(q, float))


def actuated_indices(plant) -> np.ndarray:
    """Indices of [q, v] of the six actuated joints in the plant's state vector."""
    q = [plant.GetJointByName(n).position_start() for n in JOINT_NAMES]
    v = [plant.num_positions() + plant.GetJointByName(n).velocity_start() for n in JOINT_NAMES]
    return np.array(q + v)


def model_plant(config: ArmBody):
    """A controller's internal model of the arm (rigid, continuous) as ``config`` believes it."""
    return make_model_plant(payload_mass=config.payload_mass, link_scales=config.scales())


def sample_plan(plan, duration: float, dt: float, payload_mass: float, g: float = G):
    """Knot times and the rows [q_r, v_r, a_r, x_r, xdot_r, xddot_r, F_d] (39) at every control instant.

    ``plan(t) -> (q, qd, qdd)``; x_r and its rates are the plan's image in the task coordinates
    (``systems.trajectory.task_reference``); F_d = F_I = m (xddot_r + g z) (eqs. 12, 25).
    """
    n = int(round(duration / dt)) + 2
    times = np.arange(n) * dt
    joint = np.empty((n, 18))
    for k, t in enumerate(times):
        joint[k, :6], joint[k, 6:12], joint[k, 12:] = plan(t)
    Q, QD, QDD = (np.ascontiguousarray(joint[:, i:i + 6]) for i in (0, 6, 12))
    # trajectory.task_reference at every sample: y, J and Jdot qd compiled for all samples at once, the
    # products in numpy as that function computes them (so the rows are its own, bit for bit)
    X, J, H = compiled.task_reference_parts_many(Q, QD, True)
    XD, XDD = np.empty_like(X), np.empty_like(X)
    for k in range(n):
        XD[k], XDD[k] = J[k] @ QD[k], J[k] @ QDD[k] + H[k]
    F_d = payload_mass * (XDD[:, :3] + np.array([0.0, 0.0, g]))    # force.expected_payload_force, every sample
    return times, np.ascontiguousarray(np.hstack([joint, X, XD, XDD, F_d]).T)


_PLANS: dict = {}        # sampled plans by the key their caller gives (add_plan), the last few kept


def sampled_plan(plan, duration: float, dt: float, payload_mass: float, key=None):
    """``sample_plan``, read-only, and kept for the next call with the same ``key`` (hashable, None:
    not kept), duration, period and payload (``add_plan``)."""
    entry = _plan_entry(plan, duration, dt, payload_mass, key)
    return entry.times, entry.rows


def _plan_entry(plan, duration, dt, payload_mass, key):
    """The cache entry of ``sampled_plan``: times, rows and the first-order hold through them
    (``trajectory``, built on first use: about 0.25 s for a 10 s plan, each TrajectorySource clones it)."""
    full = None if key is None else (key, float(duration), float(dt), float(payload_mass))
    if full is not None and full in _PLANS:
        return _PLANS[full]
    times, rows = sample_plan(plan, duration, dt, payload_mass)
    rows.setflags(write=False)
    entry = SimpleNamespace(times=times, rows=rows, trajectory=None, ahead=None)
    if full is not None:
        while len(_PLANS) >= 4:
            _PLANS.pop(next(iter(_PLANS)))
        _PLANS[full] = entry
    return entry


def plan_trajectory(plan, duration: float, dt: float, payload_mass: float, key=None, ahead: bool = False):
    """(the first-order hold through ``sampled_plan``'s samples, rows), the hold kept with the samples.

    ``ahead``: the hold through the same samples one control period ahead, t -> plan(t + dt): the plan
    sample of the state a discrete loop reads at its event t_n, which is the state the plant has just
    stepped to, x(t_{n+1}) (``add_plan``; docs/figure5.md, "Timing")."""
    entry = _plan_entry(plan, duration, dt, payload_mass, key)
    slot = "ahead" if ahead else "trajectory"
    if getattr(entry, slot, None) is None:
        setattr(entry, slot, plan_hold(entry.times, entry.rows, ahead))
    return getattr(entry, slot), entry.rows


def first_order_hold(times, rows):
    """The first-order hold through the samples ``rows`` (m x n) at ``times`` (n) as a linear B-spline:
    the same interpolant as PiecewisePolynomial.FirstOrderHold (exact at the knots, linear between), in
    one matrix of control points (1 MB for a 10 s plan at 1 ms) where the piecewise polynomial holds a
    Polynomial object per entry and segment (114 MB).  Each TrajectorySource clones its trajectory, and
    a diagram with Python LeafSystems is not freed by pydrake (Drake issue 22515), so the clone's size is
    what a run leaves behind in a long-lived process such as a sweep's worker."""
    knots = np.concatenate([times[:1], times, times[-1:]])
    return BsplineTrajectory(BsplineBasis(2, knots), [rows[:, k:k + 1] for k in range(rows.shape[1])])


def _plan_ports(builder, trajectory, name: str) -> dict:
    src = _named(builder, TrajectorySource(trajectory), name)
    return plan_ports(builder, src.get_output_port(), name)


def plan_ports(builder, rows, name: str) -> dict:
    """The plan's named ports (``PLAN_LAYOUT``) split from a port of its 39 rows (a C++ Demultiplexer)."""
    split = _named(builder, Demultiplexer([n for _, n in PLAN_LAYOUT]), f"{name}_signals")
    builder.Connect(rows, split.get_input_port())
    return {port: split.get_output_port(i) for i, (port, _) in enumerate(PLAN_LAYOUT)}


def plan_hold(times, rows, ahead: bool):
    """The first-order hold through ``rows`` sampled at ``times``, one period ahead when ``ahead`` (as
    ``plan_trajectory`` replays the plan): for another reference sampled like the plan (recipe.sag)."""
    return first_order_hold(times[:-1], rows[:, 1:]) if ahead else first_order_hold(times, rows)


def add_plan(builder, plan, duration: float, dt: float, payload_mass: float, key=None, ahead: bool = False):
    """The trajectory source and the force reference of figure 5.

    The plan is sampled once at the controller's instants and replayed by a C++ TrajectorySource
    (first-order hold through the samples, so exact at every update).  ``payload_mass`` [kg] is what
    the controllers believe the payload weighs (F_d = F_I of eqs. 12 and 25).
    ``key``: a hashable description of ``plan`` (None: none); the samples of a plan with the same key,
    duration, period and payload are sampled once per process (every controller of a comparison
    replays the same plan) and shared read-only.
    ``ahead``: the source (``plan``) replays the same samples one period ahead, for the discrete
    loops.  Drake orders a discrete plant and a discrete controller at the same period so that the
    controller's event at t_n reads the state the plant has just stepped to, x(t_{n+1}), and its command
    drives the step from there (tests/test_recipe.py, the timing tests): the plan sample of that state
    is plan(t_{n+1}).  One source serves the loops and the logs: what is logged at t_n from it belongs
    to row n + 1 of the log (``figure5.shift_ahead``).  Continuous controllers (computed torque, which
    reads x(t_n) at t_n) get the plan of their own instant (``ahead=False``).
    Returns ports state_r (12: q_r, v_r), a_r (6), x_r, xdot_r, xddot_r (6, task coordinates), F_d (3, N),
    ``rows`` (the samples, 39 x n), their ``times`` and ``ahead`` (True when the ports are one period ahead).
    """
    trajectory, rows = plan_trajectory(plan, duration, dt, payload_mass, key, ahead=ahead)
    ports = _plan_ports(builder, trajectory, "plan")
    return SimpleNamespace(rows=rows, times=np.arange(rows.shape[1]) * dt, ahead=ahead,
                           **ports)


def plan_row(rows, name: str, k: int = 0) -> np.ndarray:
    """The samples of the plan port ``name`` (``PLAN_LAYOUT``) at knot ``k`` of ``rows``."""
    start = 0
    for port, size in PLAN_LAYOUT:
        if port == name:
            return np.array(rows[start:start + size, k])
        start += size
    raise KeyError(name)


def add_force_sensor(builder, plant, state, tau_filter: float, dt: float, noise: float = 0.0, delay_steps: int = 0,
                     duration: float = 0.0, seed=0, initial_states: list | None = None, host=None):
    """F_e (3, N, world frame) as a wrist force sensor gives it: the payload weld's reaction
    (``systems.sensors.ForceSensor``, rotated into the world with the joint state ``state``), its
    white noise (``noise`` [N]), the sensor's first-order filter (time constant ``tau_filter`` [s], a C++
    discrete LinearSystem, so the noise is filtered as on the machine) and a delay of ``delay_steps``.
    The filter and the delay start at the load at rest (appended to ``initial_states``).

    ``host``: the position loop (a compiled SlidingModeController, or the vdc controller, reading the
    same ``state``), which
    then computes the reading and its filter in its own update (``host_force_sensor``: the same
    equations, one Python callback per step instead of two); only for a filtered sensor, None otherwise.
    """
    if host is not None and tau_filter > 0:
        host.host_force_sensor(plant, tau_filter, noise=noise > 0)
        _named(builder, host, host.get_name() or "position_loop")
        builder.Connect(plant.get_reaction_forces_output_port(), host.GetInputPort("reaction_forces"))
        if noise > 0:
            builder.Connect(_noise_source(builder, [noise] * 3, dt, duration, seed, "force_measurement"),
                            host.GetInputPort("force_noise"))
        return add_measurement(builder, host.GetOutputPort("F_e"), [0.0] * 3, delay_steps, dt, duration, seed,
                               "force_measurement", host.at_rest(), initial_states)
    sensor = _named(builder, ForceSensor(plant, period=dt), "force_sensor")
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(state, sensor.GetInputPort("state"))
    at_rest = sensor.at_rest()
    F_e = add_measurement(builder, sensor.get_output_port(), [noise] * 3, 0, dt, duration, seed, "force_measurement")
    F_e = add_sensor_filter(builder, F_e, tau_filter, dt, at_rest, initial_states, "force_filter")
    return add_measurement(builder, F_e, [0.0] * 3, delay_steps, dt, duration, seed, "force_measurement",
                           at_rest, initial_states)


def add_sensor_filter(builder, signal, tau_filter: float, dt: float, at_rest, initial_states: list | None, name: str):
    """A force sensor's first-order low-pass filter of time constant ``tau_filter`` [s] (exact at ``dt``)
    on ``signal`` as a C++ discrete LinearSystem, starting at ``at_rest`` (appended to
    ``initial_states``).  Returns the filtered port (``signal`` itself when ``tau_filter`` is 0)."""
    if tau_filter <= 0:
        return signal
    n = len(at_rest)
    a = 1.0 - np.exp(-dt / tau_filter)
    filt = _named(builder, LinearSystem((1 - a) * np.eye(n), a * np.eye(n), np.eye(n), np.zeros((n, n)), dt), name)
    builder.Connect(signal, filt.get_input_port())
    if initial_states is not None:
        initial_states.append((filt, np.asarray(at_rest, float)))
    return filt.get_output_port()


def add_impedance(builder, config, dt: float, plan, F_e, F_I=None, host=None):
    """Eqs. (12)-(13): the impedance filter as a discrete C++ LinearSystem (exact zero-order hold).

    Inputs from the plan (x_r, xdot_r, xddot_r, F_I = F_d, or the port ``F_I``: the place task's
    contact reference) and the sensor (F_e).
    Returns ports x_d, xdot_d, xddot_d (6) and offset (3, m: x_d - x_r).

    ``host``: the fused position loop that hosts the force sensor (``SlidingModeController.
    can_host_impedance``), which then computes the same filter in its own update
    (``host_impedance``: bit for bit these blocks, without their five evaluations a step); the ports
    returned are then x_d and xdot_d of its state (what the logs read), and ``inputs``, the ports
    ``add_position_loop`` packs for it in place of x_d, xdot_d and xddot_d.
    """
    F_I = plan.F_d if F_I is None else F_I
    A, B, C, D = impedance_state_space(config.M_d, config.B_d, config.K_d, dt)
    if host is not None:
        host.host_impedance(A, B, C, D)
        out = _named(builder, Demultiplexer([6, 6, 6]), "impedance_outputs")
        builder.Connect(host.GetOutputPort("impedance"), out.get_input_port())
        return SimpleNamespace(x_d=out.get_output_port(1), xdot_d=out.get_output_port(2), xddot_d=None, offset=None,
                               inputs=(plan.x_r, plan.xdot_r, plan.xddot_r, F_I))
    u = _named(builder, Multiplexer([6, 6, 6, 3, 3]), "impedance_inputs")
    for i, port in enumerate((plan.x_r, plan.xdot_r, plan.xddot_r, F_I, F_e)):
        builder.Connect(port, u.get_input_port(i))
    imp = _named(builder, LinearSystem(A, B, C, D, dt), "impedance")
    builder.Connect(u.get_output_port(), imp.get_input_port())
    out = _named(builder, Demultiplexer([6, 6, 6, 3]), "impedance_outputs")
    builder.Connect(imp.get_output_port(), out.get_input_port())
    return SimpleNamespace(**{name: out.get_output_port(i)
                              for i, name in enumerate(("x_d", "xdot_d", "xddot_d", "offset"))})


def add_zero(builder, size: int, name: str):
    """A C++ ConstantVectorSource of ``size`` zeros.  Returns its port."""
    from pydrake.systems.primitives import ConstantVectorSource
    return _named(builder, ConstantVectorSource(np.zeros(size)), name).get_output_port()


def add_force_loop(builder, K_fp: float, F_d, F_e, host=None):
    """Eq. (25), F_f = F_d + K_fp (F_d - F_e), as a C++ MatrixGain.  Returns the F_f port (3, N).

    ``host``: the position loop hosting the impedance filter (``add_impedance``), which then computes
    this gain in its update too (``host_force_loop``); returns None (no port of its own)."""
    if host is not None:
        host.host_force_loop(force_law_matrix(K_fp))
        return None
    u = _named(builder, Multiplexer([3, 3]), "force_loop_inputs")
    builder.Connect(F_d, u.get_input_port(0))
    builder.Connect(F_e, u.get_input_port(1))
    gain = _named(builder, MatrixGain(force_law_matrix(K_fp)), "force_loop")
    builder.Connect(u.get_output_port(), gain.get_input_port())
    return gain.get_output_port()


def add_position_loop(builder, controller, x_d, state, F_f=None, F_d=None, S=None):
    """Eqs. (14)-(24): the sliding-mode position loop ``controller`` (a SlidingModeController).

    Its periodic update also does eq. 26 with the Jacobian it has just computed: in task space when
    the controller has a task mixing (it then reads F_f and F_d and returns the whole command tau), or
    on joints by mapping F_f (tau_f = J_v^T F_f, mixed by ``add_mixer``).  Its held outputs are one
    state port that Drake reads without a Python call.
    ``S``: the task selection's port (6), for a controller that reads it (the place supervisor's).
    Returns ports s (6) and either tau (6, task mixing) or tau_p (6) and, with F_f, tau_f (6).
    """
    smc = controller
    if not builder.HasSubsystemNamed("position_loop"):     # not yet added as the force sensor's host
        _named(builder, controller, "position_loop")
    if S is not None:
        builder.Connect(S, smc.GetInputPort("task_selection"))
    if smc.compiled and smc.hosts_impedance:    # the filter's inputs (add_impedance with host)
        ports = [("state", state)] + [(f"impedance input {i}", p) for i, p in enumerate(x_d.inputs)]
        ports += [("F_d", F_d)] if F_d is not None else []
    else:
        ports = [("state", state)] + [(name, getattr(x_d, name)) for name in ("x_d", "xdot_d", "xddot_d")]
        ports += [(name, p) for name, p in (("F_f", F_f), ("F_d", F_d)) if p is not None]
    if smc.compiled:        # one C++ Multiplexer into one port: the update reads its inputs with one Eval
        sizes = smc.pack_inputs()
        if len(sizes) != len(ports):
            raise ValueError("the position loop's force inputs do not match its ports")
        mux = _named(builder, Multiplexer(sizes), "position_loop_inputs")
        for i, (_, port) in enumerate(ports):
            builder.Connect(port, mux.get_input_port(i))
        builder.Connect(mux.get_output_port(), smc.GetInputPort("inputs"))
    else:
        for name, port in ports:
            builder.Connect(port, smc.GetInputPort(name))
    held = _named(builder, Demultiplexer(6 * len(smc.held_names), 6), "position_loop_outputs")
    builder.Connect(smc.GetOutputPort("held"), held.get_input_port())
    return SimpleNamespace(**{name: held.get_output_port(i) for i, name in enumerate(smc.held_names)})


def add_mixer(builder, selection, mixing: str, tau_p, tau_f):
    """Eq. (26) on joint forces: tau = S_p tau_p + S_f tau_f (``systems.force.selection_matrices``),
    as two C++ MatrixGains and an Adder.  Returns the unsaturated command port (6)."""
    S_p, S_f = selection_matrices(selection, mixing)
    mix = _named(builder, Adder(2, 6), "mixer")
    for i, (S, port) in enumerate(((S_p, tau_p), (S_f, tau_f))):
        gain = _named(builder, MatrixGain(S), f"mixer_{('position', 'force')[i]}")
        builder.Connect(port, gain.get_input_port())
        builder.Connect(gain.get_output_port(), mix.get_input_port(i))
    return mix.get_output_port()


def add_computed_torque(builder, model_plant, omega_n: float, state, plan):
    """The joint-space computed-torque baseline: Drake's InverseDynamicsController (C++) on the plan,
    with critically damped gains at ``omega_n`` [rad/s].  Returns the command port (6)."""
    idc = _named(builder, InverseDynamicsController(model_plant, np.full(6, omega_n ** 2), np.zeros(6),
                                                    np.full(6, 2 * omega_n), True), "computed_torque")
    builder.Connect(state, idc.get_input_port_estimated_state())
    builder.Connect(plan.state_r, idc.get_input_port_desired_state())
    builder.Connect(plan.a_r, idc.get_input_port_desired_acceleration())
    return idc.get_output_port_control()


def add_saturation(builder, limits, tau_cmd):
    """The actuators' effort limits [N, N m] as a C++ Saturation.  Returns the applied tau port."""
    sat = _named(builder, Saturation(-limits, limits), "saturation")
    builder.Connect(tau_cmd, sat.get_input_port())
    return sat.get_output_port()


def add_disturbance(builder, disturbance, friction, seed: int, duration: float, dt: float, state, applied,
                    continuous_states: bool = False):
    """Section 4's f_dis and the plant's joint friction (``friction``: f_v, f_s, v_s), from the measured
    state ``state`` into the generalized-force input ``applied`` of the actuated joints.

    One C++ SymbolicVectorSystem of ``systems.disturbances.symbolic_disturbance`` when every term is
    a function of (t, qdot); the Python sources of ``systems.disturbances`` when a term needs more
    (seeded noise, the Cartesian periodic term).  Drake's stateless SymbolicVectorSystem fails when a
    diagram with continuous states (the PID of InverseDynamicsController) asks it for derivatives, so
    there (``continuous_states``) it carries one dummy state with zero derivative.
    """
    expr = symbolic_disturbance(disturbance, friction, continuous_states)
    if expr is not None:
        dist = _named(builder, SymbolicVectorSystem(**expr), "disturbance_and_friction")
        builder.Connect(state, dist.get_input_port())
        builder.Connect(dist.get_output_port(), applied)
        return
    dist = _named(builder, DisturbanceSource(disturbance, seed, duration, dt), "disturbance")
    fric = _named(builder, JointFriction(friction.f_v, friction.f_s, friction.v_s), "friction")
    add = _named(builder, Adder(2, 6), "applied_forces")
    for i, system in enumerate((dist, fric)):
        builder.Connect(state, system.get_input_port())
        builder.Connect(system.get_output_port(), add.get_input_port(i))
    builder.Connect(add.get_output_port(), applied)


def add_friction_compensation(builder, model: ArmBody, state, tau_cmd, continuous_states: bool = False):
    """The friction every controller believes in (``controller_model``: f_v qdot + f_s tanh(qdot / v_s)
    at the measured qdot), added to the command as a C++ SymbolicVectorSystem and an Adder; the same
    block for every controller, so all get the same model information.  Returns the command port
    (``tau_cmd`` itself when the model has no friction)."""
    if model.f_v == 0.0 and model.f_s == 0.0:
        return tau_cmd
    expr = symbolic_disturbance(DISABLED, model, continuous_states)
    comp = _named(builder, SymbolicVectorSystem(**{**expr, "output": [-e for e in expr["output"]]}),
                  "friction_compensation")
    builder.Connect(state, comp.get_input_port())
    add = _named(builder, Adder(2, 6), "command")
    builder.Connect(tau_cmd, add.get_input_port(0))
    builder.Connect(comp.get_output_port(), add.get_input_port(1))
    return add.get_output_port()


def add_actuators(builder, config: ActuatorConfig, limits, dt: float, tau, initial):
    """The actuators' lag and force-rate limit (``systems.actuators.ActuatorDynamics``) between the
    saturated command and the plant; ``initial`` [N, N m] holds the arm at rest at t = 0.  Returns the
    applied-force port (``tau`` itself for ideal actuators)."""
    if not config.enabled or config.model != "lag":
        return tau
    rate = np.inf if config.rate_limit == 0 else config.rate_limit * np.asarray(limits, float)
    act = _named(builder, ActuatorDynamics(dt, config.time_constant, rate, np.clip(initial, -limits, limits)),
                 "actuators")
    builder.Connect(tau, act.get_input_port())
    return act.get_output_port()


def add_hold(builder, tau, dt: float, initial, delays: list):
    """A C++ ZeroOrderHold of ``tau`` for one period, starting at ``initial`` (appended to ``delays`` for
    ``set_initial_state``): a continuous controller's command held as a discrete loop holds its own."""
    hold = _named(builder, ZeroOrderHold(dt, tau.size()), "command_hold")
    builder.Connect(tau, hold.get_input_port())
    delays.append((hold, np.asarray(initial, float)))
    return hold.get_output_port()


def add_measurement(builder, signal, std, delay_steps: int, dt: float, duration: float, seed, name: str,
                    initial=None, delays: list | None = None):
    """A measured copy of ``signal``: seeded white noise of standard deviations ``std`` (held for each
    period, replayed by a C++ TrajectorySource) and a delay of ``delay_steps`` periods (C++
    DiscreteTimeDelay, whose history starts at ``initial``: the delay and the value are appended to
    ``delays`` for ``set_initial_state``).  Returns the measured port (``signal`` itself when exact)."""
    std = np.asarray(std, float)
    if std.any():
        add = _named(builder, Adder(2, len(std)), f"{name}_noisy")
        builder.Connect(signal, add.get_input_port(0))
        builder.Connect(_noise_source(builder, std, dt, duration, seed, name), add.get_input_port(1))
        signal = add.get_output_port()
    if delay_steps > 0:
        delay = _named(builder, DiscreteTimeDelay(dt, delay_steps, len(std)), f"{name}_delay")
        builder.Connect(signal, delay.get_input_port())
        signal = delay.get_output_port()
        if delays is not None:
            delays.append((delay, np.tile(np.asarray(initial, float), delay_steps + 1)))   # Drake keeps steps + 1
    return signal


def _noise_source(builder, std, dt: float, duration: float, seed, name: str):
    """Seeded white noise of standard deviations ``std``, held for each period (a C++ TrajectorySource)."""
    std = np.asarray(std, float)
    n = int(np.ceil(duration / dt)) + 2
    noise = np.random.default_rng(seed).normal(size=(len(std), n)) * std[:, None]
    src = _named(builder, TrajectorySource(PiecewisePolynomial.ZeroOrderHold(np.arange(n) * dt, noise)),
                 f"{name}_noise")
    return src.get_output_port()


def add_visualizer(builder, scene_graph, meshcat, rate: float = 30.0):
    """A MeshcatVisualizer of the scene at ``rate`` [Hz]."""
    from pydrake.geometry import MeshcatVisualizer, MeshcatVisualizerParams
    MeshcatVisualizer.AddToBuilder(builder, scene_graph, meshcat, MeshcatVisualizerParams(publish_period=1 / rate))


class SignalLog:
    """One named signal of a shared C++ VectorLogSink: rows ``rows`` of its log.  Reads like the
    sink itself (``FindLog(context)`` gives an object with ``data()`` and ``sample_times()``)."""

    def __init__(self, sink, rows: slice):
        self.sink, self.rows = sink, rows

    def FindLog(self, context):  # noqa: N802 (Drake's name)
        return _Rows(self.sink.FindLog(context), self.rows)


class _Rows:
    def __init__(self, log, rows):
        self._log, self._rows = log, rows

    def data(self):
        return self._log.data()[self._rows]

    def sample_times(self):
        return self._log.sample_times()


def add_loggers(builder, signals: dict, dt: float, separate: bool = False) -> dict:
    """The named ports, logged every ``dt``: through one C++ Multiplexer into one VectorLogSink (one
    publish event a step, where a sink per signal costs each step about 0.75 us per sink on this
    machine), or with ``separate`` a VectorLogSink on each (the benchmark's fixed anchor, as it was
    measured).  Returns {name: logger}, each read by ``FindLog(context).data()`` (``read_logs``)."""
    if separate:
        loggers = {}
        for name, port in signals.items():
            loggers[name] = LogVectorOutput(port, builder, dt)
            loggers[name].set_name(f"log_{name}")
        return loggers
    sizes = [port.size() for port in signals.values()]
    mux = _named(builder, Multiplexer(sizes), "logged_signals")
    for i, port in enumerate(signals.values()):
        builder.Connect(port, mux.get_input_port(i))
    sink = LogVectorOutput(mux.get_output_port(), builder, dt)
    sink.set_name("log")
    ends = np.cumsum([0] + sizes)
    return {name: SignalLog(sink, slice(int(ends[i]), int(ends[i + 1]))) for i, name in enumerate(signals)}


def read_logs(loggers: dict, context) -> tuple[np.ndarray, dict]:
    """(sample times, {name: samples x columns}) of ``add_loggers``' loggers in ``context``, each
    sink's log copied once."""
    logs, out, times = {}, {}, None
    for name, lg in loggers.items():
        sink, rows = (lg.sink, lg.rows) if isinstance(lg, SignalLog) else (lg, slice(None))
        if id(sink) not in logs:
            log = sink.FindLog(context)
            logs[id(sink)] = log.data()
            if times is None:
                times = log.sample_times().copy()
        out[name] = logs[id(sink)][rows].T.copy()
    return times, out
