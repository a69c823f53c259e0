"""The contact task's blocks (docs/contact.md), one ``add_*`` part each, as in ``parts``: the wrist F/T
sensor, the place supervisor and its bumpless switch back to position control, and the logged
contact signals.  ``figure5.build`` adds them when the scenario's ``place`` task is enabled; the bed
itself is part of the plant (``bed.py``, through ``machine.make_plant``).
"""
from types import SimpleNamespace

import numpy as np

from heavyarm.diagrams.recipe.parts import _named, add_measurement, add_sensor_filter
from heavyarm.systems.contact import STATE_SIZE, ContactMonitor, PlaceSupervisor, WristForceSensor


def add_wrist_sensor(builder, plant, state, m_model: float, tau_filter: float, dt: float, noise: float = 0.0,
                     delay_steps: int = 0, duration: float = 0.0, seed=0, initial_states: list | None = None):
    """The wrist F/T sensor as on the machine (``systems.contact.WristForceSensor``): the payload weld's
    reaction, compensated for the load's gravity and inertia with the controllers' model mass
    ``m_model`` [kg] and a Drake Accelerometer at the load's centre of mass; white noise of ``noise``
    [N] on the measured force (the same sample in the raw and the compensated reading), the sensor's
    first-order filter (``tau_filter`` [s], C++) and a delay of ``delay_steps`` periods.

    Returns ports ``F_e`` (3, N: the raw wrist force, world, tool on load, as today's F_e) and
    ``F_comp`` (3, N: the compensated force, -F_contact when the model is right).
    """
    from pydrake.math import RigidTransform
    from pydrake.systems.primitives import Adder, Demultiplexer, MatrixGain, TrajectorySource
    from pydrake.systems.sensors import Accelerometer
    from pydrake.trajectories import PiecewisePolynomial
    body = plant.GetBodyByName("payload")
    acc = _named(builder, Accelerometer(body, RigidTransform(body.default_com()), plant.gravity_field().gravity_vector()),
                 "payload_accelerometer")
    builder.Connect(plant.get_body_poses_output_port(), acc.get_input_port(0))
    builder.Connect(plant.get_body_spatial_velocities_output_port(), acc.get_input_port(1))
    builder.Connect(plant.get_body_spatial_accelerations_output_port(), acc.get_input_port(2))
    sensor = _named(builder, WristForceSensor(plant, m_model), "wrist_sensor")
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(acc.get_output_port(), sensor.GetInputPort("a_proper"))
    builder.Connect(state, sensor.GetInputPort("state"))
    F = sensor.get_output_port()
    at_rest = np.array([0.0, 0.0, m_model * 9.81, 0.0, 0.0, 0.0])
    if noise > 0:
        n = int(np.ceil(duration / dt)) + 2
        samples = np.random.default_rng(seed).normal(size=(3, n)) * noise
        src = _named(builder, TrajectorySource(PiecewisePolynomial.ZeroOrderHold(np.arange(n) * dt, samples)),
                     "wrist_noise")
        both = _named(builder, MatrixGain(np.vstack([np.eye(3), np.eye(3)])), "wrist_noise_both")
        add = _named(builder, Adder(2, 6), "wrist_noisy")
        builder.Connect(src.get_output_port(), both.get_input_port())
        builder.Connect(F, add.get_input_port(0))
        builder.Connect(both.get_output_port(), add.get_input_port(1))
        F = add.get_output_port()
    F = add_sensor_filter(builder, F, tau_filter, dt, at_rest, initial_states, "wrist_filter")
    F = add_measurement(builder, F, [0.0] * 6, delay_steps, dt, duration, seed, "wrist_measurement", at_rest,
                        initial_states)
    split = _named(builder, Demultiplexer([3, 3]), "wrist_signals")
    builder.Connect(F, split.get_input_port())
    return SimpleNamespace(F_e=split.get_output_port(0), F_comp=split.get_output_port(1))


def add_supervisor(builder, params, dt: float, F_comp):
    """The place supervisor (``systems.contact.PlaceSupervisor``) on the compensated wrist force: its
    estimate of the normal force on the bed is F_est = -F_comp,z (a C++ MatrixGain).  Its ``state``
    and ``x_d`` inputs (for the bumpless switch back to position control) are connected by
    ``add_reference_offset``.

    Returns ports ``state`` (``contact.STATE_SIZE``), ``S`` (6: eq. 26's task selection), ``F_d``
    (3, N: eq. 25's contact reference [0, 0, -F_set]), ``z_offset`` (1, m) and ``F_est`` (1, N), and
    the ``system``.
    """
    from pydrake.systems.primitives import Demultiplexer, MatrixGain
    est = _named(builder, MatrixGain(np.array([[0.0, 0.0, -1.0]])), "contact_force_estimate")
    builder.Connect(F_comp, est.get_input_port())
    sup = _named(builder, PlaceSupervisor(params, dt), "place_supervisor")
    builder.Connect(est.get_output_port(), sup.GetInputPort("F_est"))
    split = _named(builder, Demultiplexer([4, 6, 3, 1]), "supervisor_signals")
    builder.Connect(sup.get_output_port(), split.get_input_port())
    return SimpleNamespace(state=sup.get_output_port(), S=split.get_output_port(1), F_d=split.get_output_port(2),
                           z_offset=split.get_output_port(3), F_est=est.get_output_port(), system=sup)


def connect_supervisor(builder, supervisor, state, x_d) -> None:
    """The supervisor's reading of the measured joint state and of the position loop's reference x_d
    (6), for its bumpless switch back to position control."""
    builder.Connect(state, supervisor.system.GetInputPort("state"))
    builder.Connect(x_d, supervisor.system.GetInputPort("x_d"))


def add_reference_offset(builder, supervisor, x_d):
    """The supervisor's bumpless switch back to position control: x_d + [0, 0, z_offset, 0, 0, 0]
    (C++ MatrixGain and Adder).  Returns the offset x_d port (6)."""
    from pydrake.systems.primitives import Adder, MatrixGain
    E = np.zeros((6, 1))
    E[2, 0] = 1.0
    lift = _named(builder, MatrixGain(E), "z_offset")
    builder.Connect(supervisor.z_offset, lift.get_input_port())
    add = _named(builder, Adder(2, 6), "x_d_offset")
    builder.Connect(x_d, add.get_input_port(0))
    builder.Connect(lift.get_output_port(), add.get_input_port(1))
    return add.get_output_port()


def add_contact_logs(builder, plant, state, F_comp, supervisor):
    """The logged contact signals (``recipe.figure5.SIGNALS``): the bed's true force on the load from
    the plant's contact results (``systems.contact.ContactMonitor``) beside the sensor's estimate and
    the supervisor's set point and phase, as C++ gains.

    Returns ports ``contact`` (5: F_true [N], F_est [N], F_set [N], penetration [m], phase) and
    ``F_contact`` (3, N, world: the bed's whole force on the load).
    """
    from pydrake.systems.primitives import Demultiplexer, MatrixGain, Multiplexer
    mon = _named(builder, ContactMonitor(plant), "contact_monitor")
    builder.Connect(plant.get_contact_results_output_port(), mon.GetInputPort("contact_results"))
    builder.Connect(state, mon.GetInputPort("state"))
    u = _named(builder, Multiplexer([4, 3, STATE_SIZE]), "contact_log_inputs")
    for i, port in enumerate((mon.get_output_port(), F_comp, supervisor.state)):
        builder.Connect(port, u.get_input_port(i))
    G = np.zeros((5, 7 + STATE_SIZE))
    G[0, 2] = 1.0           # F_true: the normal (world z, the bed's top normal) force on the load
    G[1, 6] = -1.0          # F_est = -F_comp,z
    G[2, 7 + 3] = 1.0       # F_set
    G[3, 3] = 1.0           # penetration
    G[4, 7 + 0] = 1.0       # phase
    gain = _named(builder, MatrixGain(G), "contact_log")
    builder.Connect(u.get_output_port(), gain.get_input_port())
    split = _named(builder, Demultiplexer([3, 1]), "contact_force_log")
    builder.Connect(mon.get_output_port(), split.get_input_port())
    return SimpleNamespace(contact=gain.get_output_port(), F_contact=split.get_output_port(0))
