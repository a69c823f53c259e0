"""The boom's sag compensated (issue 26): the reference every controller follows aims the bent tool.

``controller_model.boom.compensation`` (``BoomBelief``):

- ``none``: every controller follows the plan's joints, and the sagging boom's tool is below the plan.
- ``model``: the plan's joints are replaced by the corrected joints of ``systems.deflection`` (where the
  rigid arm must be for the boom, sagging under the believed payload, to put the tool on the plan),
  sampled once like the plan (``compensated_plan``).
- ``model_and_inclinometer``: the same, with the payload the tip inclinometer's pitch explains
  (``systems.inclinometer``, eq. i4) in place of the believed one: a discrete block at the sensor's rate
  adds (m_hat - m_b) times the correction per kilogram to the reference.

``feedback_bandwidth`` > 0 also feeds back the estimated tool (eq. i5): the reference moves by the
integral of the planned tool point minus the estimated one, at that bandwidth, which takes away what the
controllers themselves leave (a payload error's steady offset), not only the sag.

It is one reference for every controller: ``compensate`` returns the plan's ports with the corrected
ones in their place (the logs keep the plan, against which the true tool is judged), and each
controller reads them where it read the plan.
"""

from dataclasses import dataclass, field
from types import SimpleNamespace

import numpy as np
from pydrake.systems.framework import LeafSystem
from pydrake.systems.primitives import Adder, TrajectorySource
from pydrake.trajectories import PiecewisePolynomial

from heavyarm.diagrams.recipe.plant import ArmBody
from heavyarm.systems import deflection, trajectory
from heavyarm.systems import inclinometer as incl
from heavyarm.systems.inclinometer import EstimatorParams, InclinometerParams
from heavyarm.systems.kinematics import dh_chain, geometric_jacobian, task_jacobian, task_kinematics_many

COMPENSATIONS = ("none", "model", "model_and_inclinometer")
KNOT_PERIOD = 0.02       # s: the correction is computed every 20 ms of the plan and splined between
ROWS = 39                # parts.PLAN_LAYOUT


@dataclass
class BoomBelief:
    """What every controller knows of the boom's sag (``controller_model.boom``)."""
    compensation: str = "none"          # none | model | model_and_inclinometer
    youngs_modulus: float = 210e9       # Pa, the believed boom's E (its sections are the URDF's)
    feedback_bandwidth: float = 0.0     # rad/s, the estimated tool fed back through an integrator (0: none)
    estimator: EstimatorParams = field(default_factory=EstimatorParams)

    BOUNDS = {"youngs_modulus": (1e11, 1e12, True, True, "Pa"), "feedback_bandwidth": (0.0, 3.0, True, True, "rad/s")}
    CHOICES = {"compensation": COMPENSATIONS}


@dataclass
class ControllerModel(ArmBody):
    """What every controller believes (``controller_model``): the arm (``ArmBody``) and the boom's sag."""
    boom: BoomBelief = field(default_factory=BoomBelief)

    def body(self) -> ArmBody:
        """The arm alone (what the controllers' rigid model plant is built from)."""
        return ArmBody(self.payload_weight, self.link_mass_scale, list(self.link_mass_scales), self.f_v, self.f_s,
                       self.v_s)


def _moves_inverse(q) -> np.ndarray:
    """The joints' change (6 x 3) that moves the rigid tool by a unit displacement, by the corrected
    joints' three moves (``deflection.corrected_joints``)."""
    moves = deflection.MOVES
    return moves @ np.linalg.inv(geometric_jacobian(q, "tool")[:3] @ moves)


def _knot_times(times):
    return np.unique(np.append(np.arange(0.0, times[-1], KNOT_PERIOD), times[-1]))


def _spline(times, knots):
    """Values, first and second derivatives at ``times`` of the cubic (continuous to its second derivative)
    through ``knots`` (n x 6) at ``_knot_times``, with zero rates at both ends (the plan starts and ends at
    rest)."""
    t_knots = _knot_times(times)
    pp = PiecewisePolynomial.CubicWithContinuousSecondDerivatives(t_knots, knots.T, np.zeros(6), np.zeros(6))
    return tuple(np.asarray(p.vector_values(times)) for p in (pp, pp.derivative(1), pp.derivative(2)))


def compensated_plan(times, rows, payload_mass: float, youngs_modulus: float, per_kg: bool = False):
    """The plan rows (39 x n, ``parts.sample_plan``) with the joints corrected for the sag under
    ``payload_mass`` (``deflection.corrected_joints`` every ``KNOT_PERIOD``, splined; rates and
    accelerations from the spline's), their task image, and the plan's own F_d (the payload's force of
    the planned tool motion).  ``per_kg``: also the rows' change per kilogram of payload (39 x n; the
    joints' by the linearised correction, the task rows through the task Jacobian), else None."""
    cache, corr, unit = {}, [], []
    for t in _knot_times(times):
        q = rows[:6, min(int(round(t / (times[1] - times[0]))), rows.shape[1] - 1)]
        key = tuple(q)
        if key not in cache:
            q_c = deflection.corrected_joints(q, payload_mass, youngs_modulus)
            d1 = deflection.deflection_terms(q_c, youngs_modulus)[3]
            cache[key] = (q_c - q, -_moves_inverse(q_c) @ d1)
        corr.append(cache[key][0])
        unit.append(cache[key][1])
    d, dd, ddd = _spline(times, np.array(corr))
    out = np.array(rows, dtype=float)
    out[:18] += np.concatenate([d, dd, ddd])
    for k in range(out.shape[1]):
        out[18:36, k] = np.concatenate(trajectory.task_reference(out[:6, k], out[6:12, k], out[12:18, k]))
    if not per_kg:
        return out, None
    c, cd, cdd = _spline(times, np.array(unit))
    J = task_kinematics_many(out[:6].T)[1]
    per = np.zeros_like(out)
    per[:18] = np.concatenate([c, cd, cdd])
    per[18:36] = np.concatenate([np.einsum("nij,jn->in", J, x) for x in (c, cd, cdd)])
    return out, per


class Inclinometer(LeafSystem):
    """The tip inclinometer (eqs. i1-i2): the housing on the last stage of the simulated (bent) boom, its
    specific force from the housing point's velocity differenced over each output cycle (the mean
    acceleration an averaging accelerometer reads), the filter, bias and seeded noise.

    Input ``plant_state`` (the plant's whole state); output ``tilt`` (2: pitch, roll [rad]), held."""

    def __init__(self, plant, params: InclinometerParams, seed, duration: float):
        super().__init__()
        self._plant, self._ctx, self._p = plant, plant.CreateDefaultContext(), params
        self._frame = plant.GetBodyByName(deflection.SENSOR_LINK).body_frame()
        # the noise of every cycle, drawn once from the seed (the same run gives the same readings)
        self._noise = np.random.default_rng(seed).standard_normal((int(np.ceil(duration / params.period)) + 2, 2))
        nx = plant.num_multibody_states()
        self._state = self.DeclareVectorInputPort("plant_state", nx)
        # discrete state: [filtered pitch, roll, output pitch, roll, point velocity (3), started]
        self._x = self.DeclareDiscreteState(8)
        self.DeclarePeriodicDiscreteUpdateEvent(params.period, 0.0, self._update)
        self.DeclareVectorOutputPort("tilt", 2, self._output, prerequisites_of_calc={self.xd_ticket()})

    def _sense(self, x):
        plant, ctx = self._plant, self._ctx
        plant.SetPositionsAndVelocities(ctx, x)
        X = self._frame.CalcPoseInWorld(ctx)
        V = self._frame.CalcSpatialVelocityInWorld(ctx)
        r = X.rotation().matrix() @ incl.POINT_S
        v = V.translational() + np.cross(V.rotational(), r)
        return X.rotation().matrix(), v

    def _update(self, context, state):
        x = state.get_mutable_vector(self._x).get_mutable_value()
        R, v = self._sense(self._state.Eval(context))
        if x[7] == 0.0:              # the first cycle: the arm starts at rest
            true_tilt = incl.tilt(R, -incl.G_WORLD)
            x[:2] = true_tilt
        else:
            true_tilt = incl.tilt(R, (v - x[4:7]) / self._p.period - incl.G_WORLD)
        k = min(int(round(context.get_time() / self._p.period)), len(self._noise) - 1)
        x[:2], x[2:4] = incl.sensor_sample(x[:2], true_tilt, self._p, self._noise[k])
        x[4:7], x[7] = v, 1.0

    def _output(self, context, output):
        output.SetFromVector(context.get_discrete_state(self._x).value()[2:4])


class BoomCompensation(LeafSystem):
    """The estimator and the reference's correction at the inclinometer's rate: the load from the
    measured pitch (eq. i4, filtered), and the rows to add to the model-compensated plan, (m_hat - m_b)
    times the correction per kilogram, plus (``feedback_bandwidth`` > 0) the integral of the planned tool
    minus the estimated one (eq. i5) mapped to the joints by the correction's moves.

    Inputs ``tilt`` (2, or none without the sensor), ``state`` (12, measured), ``x_r`` (6, the plan); outputs
    ``delta`` (39) and ``load`` (1, m_hat [kg]), held."""

    def __init__(self, belief: BoomBelief, believed: float, q_c, per_kg, dt: float, period: float, ahead: bool,
                 sensor: InclinometerParams | None):
        super().__init__()
        self._b, self._m_b, self._q_c, self._per, self._dt, self._T = belief, believed, q_c, per_kg, dt, period
        self._ahead, self._sensor = int(ahead), sensor
        self._tilt = self.DeclareVectorInputPort("tilt", 2) if sensor is not None else None
        self._state = self.DeclareVectorInputPort("state", 12)
        self._x_r = self.DeclareVectorInputPort("x_r", 6)
        # [m_hat, the feedback's integral (3), the rows to add (39), the estimated tool (3), the last measured
        # rates (6), the filtered pitch prediction, started]
        self._x = self.DeclareDiscreteState(np.concatenate([[believed], np.zeros(3), np.zeros(ROWS), np.zeros(3),
                                                            np.zeros(6), [0.0, 0.0]]))
        self.DeclarePeriodicDiscreteUpdateEvent(period, 0.0, self._update)
        held = {self.xd_ticket()}
        self.DeclareVectorOutputPort("delta", ROWS, lambda c, o: o.SetFromVector(self._held(c)[4:4 + ROWS]),
                                     prerequisites_of_calc=held)
        self.DeclareVectorOutputPort("load", 1, lambda c, o: o.SetFromVector(self._held(c)[:1]),
                                     prerequisites_of_calc=held)
        self.DeclareVectorOutputPort("tool", 3, lambda c, o: o.SetFromVector(self._held(c)[4 + ROWS:7 + ROWS]),
                                     prerequisites_of_calc=held)

    def _held(self, context):
        return context.get_discrete_state(self._x).value()

    def _update(self, context, state):
        x = state.get_mutable_vector(self._x).get_mutable_value()
        y = self._state.Eval(context)
        q, v = y[:6], y[6:]
        E = self._b.youngs_modulus
        frames = dh_chain(q, "tool")        # the rigid arm's frames, once for the three uses below
        terms = deflection.deflection_terms(q, E, frames=frames)
        if self._sensor is not None:         # eq. i4: against the prediction filtered up to the reading's cycle
            # the rigid arm's acceleration: the measured rates differenced over the cycle (the arm's own motion,
            # the controllers' corrections included, not only the plan's)
            a = (v - x[-8:-2]) / self._T if x[-1] else np.zeros(6)
            x[-8:-2] = v
            predicted, slope = incl.predicted_pitch(q, v, a, self._m_b, E, terms=terms, frames=frames)
            if x[-1]:                       # (the first cycle: the sensor has not read yet)
                raw = incl.load_from_pitch(self._tilt.Eval(context)[0], x[-2], slope, self._m_b)
                x[0] = incl.filter_load(x[0], raw, self._T, self._b.estimator)
            x[-2] = incl.sensor_filter(x[-2], predicted, self._sensor) if x[-1] else predicted
            x[-1] = 1.0
        k = min(int(round(context.get_time() / self._dt)) + self._ahead, self._per.shape[1] - 1)
        delta = (x[0] - self._m_b) * self._per[:, k]
        x[4 + ROWS:7 + ROWS] = incl.tool_estimate(q, x[0], E, terms, frames)        # eq. i5
        if self._b.feedback_bandwidth > 0:
            miss = self._x_r.Eval(context)[:3] - x[4 + ROWS:7 + ROWS]
            x[1:4] = np.clip(x[1:4] + self._b.feedback_bandwidth * self._T * miss, -0.5, 0.5)
            q_r = self._q_c[:, k]
            dq = _moves_inverse(q_r) @ x[1:4]
            delta[:6] += dq
            delta[18:24] += task_jacobian(q_r) @ dq
        x[4:4 + ROWS] = delta


def needs_block(belief: BoomBelief) -> bool:
    """True when the compensation runs online (the inclinometer's load, or the estimate fed back)."""
    return belief.compensation == "model_and_inclinometer" or (belief.compensation != "none"
                                                               and belief.feedback_bandwidth > 0)


_CACHE: dict = {}       # compensated plans by (plan key, samples, period, payload, E, per_kg): every controller of a
                        # comparison replays the same


def cached_plan(key, times, rows, payload_mass: float, youngs_modulus: float, per_kg: bool):
    """``compensated_plan``, kept for the next call with the same ``key`` (hashable; None: not kept), samples
    and settings (the last few), read-only."""
    full = None if key is None else (key, len(times), float(times[1] - times[0]), float(payload_mass),
                                     float(youngs_modulus), bool(per_kg))
    if full is not None and full in _CACHE:
        return _CACHE[full]
    out = compensated_plan(times, rows, payload_mass, youngs_modulus, per_kg)
    for a in out:
        if a is not None:
            a.setflags(write=False)
    if full is not None:
        while len(_CACHE) >= 4:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[full] = out
    return out


def _cached(s, times, rows, key):
    belief = s.controller_model.boom
    return cached_plan(key, times, rows, s.controller_model.payload_mass, belief.youngs_modulus, needs_block(belief))


def sample_once(s, rows, key) -> None:
    """The compensated plan of scenario ``s`` into the process's cache (before forking workers)."""
    if s.controller_model.boom.compensation != "none":
        _cached(s, np.arange(rows.shape[1]) * s.time_step, rows, key)


def start_joints(s, plan, key=None) -> np.ndarray:
    """Where the plant starts: the plan's first joints, or under a compensation the corrected ones (the
    tool then starts on the plan, not a sag below it)."""
    if s.controller_model.boom.compensation == "none":
        return np.asarray(s.trajectory.q_init, float)
    return np.array(_cached(s, plan.times, plan.rows, key)[0][:6, 0])


def add_inclinometer(builder, s, plant):
    """The tip inclinometer on the simulated plant when ``plant.inclinometer.enabled`` (an ``Inclinometer``
    reading the plant's whole state), for any controller or estimator to read.  Returns its ``tilt`` port
    (pitch, roll [rad]) or None."""
    from heavyarm.diagrams.recipe.parts import _named
    p = s.plant.inclinometer
    if not p.enabled:
        return None
    meter = _named(builder, Inclinometer(plant, p, [s.seed, 3], s.duration), "inclinometer")
    builder.Connect(plant.get_state_output_port(), meter.get_input_port())
    return meter.GetOutputPort("tilt")


def compensate(builder, s, plan, state, tilt=None, key=None):
    """The plan's ports for the controllers, with the sag compensated as ``s.controller_model.boom`` says.

    ``plan``: ``parts.add_plan``'s namespace; ``state``: the measured state port; ``tilt``: the
    inclinometer's port (``add_inclinometer``; ``model_and_inclinometer`` needs it); ``key``: the plan's
    key (``cached_plan``).  Returns the namespace the controllers read (``plan`` itself under ``none``);
    its ``logs`` holds the load estimate's port to log."""
    from heavyarm.diagrams.recipe.parts import _named, plan_hold, plan_ports
    belief = s.controller_model.boom
    if belief.compensation == "none":
        return plan
    m_b = s.controller_model.payload_mass
    online = needs_block(belief)
    rows, per = _cached(s, plan.times, plan.rows, key)
    source = _named(builder, TrajectorySource(plan_hold(plan.times, rows, plan.ahead)), "compensated_plan")
    signal, logs = source.get_output_port(), {}
    if online:
        sensor = belief.compensation == "model_and_inclinometer"
        if sensor and tilt is None:
            raise ValueError("controller_model.boom.compensation = model_and_inclinometer needs plant.inclinometer")
        p = s.plant.inclinometer
        block = _named(builder, BoomCompensation(belief, m_b, rows[:6], per, s.time_step, p.period if sensor else 0.01,
                                                 plan.ahead, p if sensor else None), "boom_compensation")
        if sensor:
            builder.Connect(tilt, block.GetInputPort("tilt"))
        builder.Connect(state, block.GetInputPort("state"))
        builder.Connect(plan.x_r, block.GetInputPort("x_r"))
        add = _named(builder, Adder(2, ROWS), "compensated_reference")
        builder.Connect(signal, add.get_input_port(0))
        builder.Connect(block.GetOutputPort("delta"), add.get_input_port(1))
        signal = add.get_output_port()
        logs["load_estimate"] = block.GetOutputPort("load")
        logs["x_tool_estimate"] = block.GetOutputPort("tool")
    ports = plan_ports(builder, signal, "compensated_plan")
    ports["F_d"] = plan.F_d                 # the payload's force of the planned tool motion
    return SimpleNamespace(**{**vars(plan), **ports, "logs": logs})
