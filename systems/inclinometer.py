"""A tip inclinometer on the boom's last stage, and the load and tool estimate it gives (issue 26).

The sensor is a MEMS dual-axis inclinometer as crane makers mount on boom sections for load-moment
and boom-angle systems: a micromachined accelerometer that reads the specific force f = a - g in its
housing and returns two angles against gravity.  What it measures (eq. i1), with the housing's axes
e_boom (along the boom), e_up (up at home) and e_side (across):

    f_S   = R_WS^T (a_W - g_W)                                    (i1) the specific force, sensor axes
    pitch = atan2(f_S . e_boom, sqrt((f_S . e_up)^2 + (f_S . e_side)^2))    the boom axis above horizontal
    roll  = atan2(f_S . e_side, f_S . e_up)                       about the boom axis

At rest f = -g and the angles are the housing's tilt; while the arm accelerates they are not (an
accelerometer cannot tell a tilt from an acceleration), which the estimator handles by predicting the
rigid arm's acceleration (eq. i3).  What a real unit adds (``InclinometerParams``): a first-order
low-pass (the configurable filter of such units), a constant zero offset (the bias left after the
installation's zeroing) and white output noise, sampled at its output rate (eq. i2).

The estimator (eqs. i3-i5), from the joints, the deflection model (``systems.deflection``) and the
measured pitch:

    pitch_rigid(q, v, a) = (i1) at the rigid last stage R_W5(q), a_W = J(q) a + Jdot(q, v) v   (i3)
    pitch_model(q, m)    = (i1) at rest, the last stage turned by the model's phi(q, m)
    pitch_pred = LP[pitch_model(q, m_b) + pitch_rigid(q, v, a) - pitch_rigid(q, 0, 0)]
    m_hat = m_b + (pitch_meas - pitch_pred) / (d pitch_model / d m)                        (i4)
    p_tool_hat = the rigid tool at q bent by the model's hinge angles at m_hat                (i5)

(i4): the payload is the load whose sag explains the measured pitch (the deflection is linear in it,
``deflection.deflection_terms``), the rigid arm's acceleration predicted from the measured joints (the
accelerations from their rates differenced over the cycle) and passed, like the model's pitch, through
the sensor's own filter LP (its datasheet's, ``sensor_filter``: a 0.2 s filter lags a 3 deg/s reading by
0.6 deg, which would read as a load); it is then low-passed (``EstimatorParams.time_constant``) and kept in [0, ``max_payload``].
"""

import math
from dataclasses import dataclass

import numpy as np

from heavyarm.systems import deflection
from heavyarm.systems.geometry import Q_HOME
from heavyarm.systems.kinematics import dh_chain, forward_kinematics, geometric_jacobian, jacobian_dot_times_v

G_WORLD = np.array([0.0, 0.0, -9.81])
STAGE = 4       # the last stage's DH frame, {5} (boom_stage2): dh_chain index
_HOME = dh_chain(Q_HOME)
# the housing's axes in the stage's frame: along the boom (base y at home), up (base z), across (base x)
AXES_S = tuple(_HOME[STAGE][:3, :3].T @ np.array(e) for e in ((0.0, 1.0, 0.0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)))
# the housing sits at the stage's end, the flange (frame {6}'s origin, fixed in the stage), in stage coordinates
POINT_S = (np.linalg.inv(_HOME[STAGE]) @ _HOME[5])[:3, 3]


@dataclass
class InclinometerParams:
    """The sensor (``plant.inclinometer``).  Defaults: a MEMS dual-axis crane inclinometer of the class sold
    for boom-angle and load-moment systems (CANopen, +-90 deg): resolution 0.01 deg, absolute accuracy
    +-0.1 deg at 25 degC, a configurable first-order filter, 10 ms cycle (docs/sag.md, "The sensor")."""
    enabled: bool = False
    noise: float = math.radians(0.01)        # rad, std of the output noise per sample (the resolution class)
    bias: float = math.radians(0.02)         # rad, zero offset on the pitch left after the installation's zeroing
                                             # (the repeatability class; +-0.1 deg unzeroed)
    roll_bias: float = math.radians(0.02)    # rad, the same on the roll
    time_constant: float = 0.2               # s, the first-order output filter (0.8 Hz)
    period: float = 0.01                     # s, the output cycle (100 Hz)

    BOUNDS = {"noise": (0.0, 0.1, True, True, "rad"), "bias": (-0.1, 0.1, True, True, "rad"),
              "roll_bias": (-0.1, 0.1, True, True, "rad"), "time_constant": (0.0, 10.0, True, True, "s"),
              "period": (1e-3, 1.0, True, True, "s")}


def tilt(R_WS, f_W) -> np.ndarray:
    """Eq. i1: (pitch, roll) [rad] that a housing with rotation ``R_WS`` reads from the specific force
    ``f_W`` = a - g [m/s^2] (world frame)."""
    f = R_WS.T @ f_W
    along, up, side = (f @ e for e in AXES_S)
    return np.array([math.atan2(along, math.hypot(up, side)), math.atan2(side, up)])


def sensor_sample(filtered, true_tilt, params: InclinometerParams, noise) -> tuple:
    """Eq. i2, one output cycle: the filter's state after the cycle (exact first-order hold of
    ``true_tilt``) and the reading it outputs: filtered + bias + ``noise`` (2: standard normal draws)."""
    a = 1.0 - math.exp(-params.period / params.time_constant) if params.time_constant > 0 else 1.0
    filtered = filtered + a * (np.asarray(true_tilt, float) - filtered)
    return filtered, filtered + np.array([params.bias, params.roll_bias]) + params.noise * np.asarray(noise)


def rigid_tilt(q, v=None, a=None, frames=None) -> np.ndarray:
    """Eq. i3: what the housing reads on the rigid arm at q, moving with joint rates ``v`` and
    accelerations ``a`` (None: at rest); ``frames``: ``dh_chain(q)`` when at hand."""
    frames = dh_chain(q) if frames is None else frames
    acc = np.zeros(3)
    if v is not None:
        acc = geometric_jacobian(q)[:3] @ np.asarray(a, float) + jacobian_dot_times_v(q, v)[:3]
    return tilt(frames[STAGE][:3, :3], acc - G_WORLD)


def _rotation(phi) -> np.ndarray:
    """The rotation matrix of the rotation vector ``phi`` (Rodrigues)."""
    angle = float(np.linalg.norm(phi))
    if angle == 0.0:
        return np.eye(3)
    k = np.asarray(phi, float) / angle
    K = np.array([[0.0, -k[2], k[1]], [k[2], 0.0, -k[0]], [-k[1], k[0], 0.0]])
    return np.eye(3) + math.sin(angle) * K + (1 - math.cos(angle)) * K @ K


def model_tilt(q, payload_mass: float, youngs_modulus: float = deflection.YOUNGS_MODULUS, terms=None,
               frames=None) -> np.ndarray:
    """What the housing reads at rest on the sagging boom of ``systems.deflection`` at q with the payload
    (``terms``: ``deflection.deflection_terms(q)``, ``frames``: ``dh_chain(q)``, when at hand)."""
    terms = deflection.deflection_terms(q, youngs_modulus) if terms is None else terms
    frames = dh_chain(q) if frames is None else frames
    phi = terms[4] + payload_mass * terms[5]
    return tilt(_rotation(phi) @ frames[STAGE][:3, :3], -G_WORLD)


@dataclass
class EstimatorParams:
    """The load estimate's settings (eq. i4)."""
    time_constant: float = 0.5      # s, low-pass of the load estimate
    max_payload: float = 2000.0     # kg, the estimate is kept in [0, max_payload]

    BOUNDS = {"time_constant": (0.0, 100.0, True, True, "s"), "max_payload": (0.0, 1e4, False, True, "kg")}


def predicted_pitch(q, v, a, believed: float, youngs_modulus: float = deflection.YOUNGS_MODULUS,
                    step: float = 100.0, terms=None, frames=None) -> tuple:
    """Eq. i4's prediction at the measured joints q, v and their accelerations a: (the pitch the
    housing would read with the ``believed`` payload [rad], its change per kilogram of payload [rad/kg]).
    ``terms``: ``deflection.deflection_terms(q)``, ``frames``: ``dh_chain(q, "tool")``, when at hand."""
    terms = deflection.deflection_terms(q, youngs_modulus, frames=frames) if terms is None else terms
    frames = dh_chain(q) if frames is None else frames[:6]      # the flange's chain: the tool's without T
    base = model_tilt(q, believed, youngs_modulus, terms, frames)[0]
    slope = (model_tilt(q, believed + step, youngs_modulus, terms, frames)[0] - base) / step
    moving = rigid_tilt(q, v, a, frames)[0] - rigid_tilt(q, frames=frames)[0]
    return base + moving, slope


def sensor_filter(filtered: float, value: float, params: InclinometerParams) -> float:
    """The sensor's own first-order filter over one output cycle (eq. i2 without bias and noise): what the
    estimator passes its prediction through, so that it compares like with like."""
    a = 1.0 - math.exp(-params.period / params.time_constant) if params.time_constant > 0 else 1.0
    return filtered + a * (value - filtered)


def load_from_pitch(pitch: float, predicted: float, slope: float, believed: float) -> float:
    """Eq. i4 before its low-pass: the payload [kg] whose sag explains the measured ``pitch`` against the
    (filtered) prediction with the ``believed`` payload and its ``slope`` per kilogram."""
    return believed + (pitch - predicted) / slope


def filter_load(m_hat: float, m_raw: float, dt: float, params: EstimatorParams) -> float:
    """Eq. i4's low-pass (exact first-order hold over ``dt``), kept in [0, max_payload]."""
    a = 1.0 - math.exp(-dt / params.time_constant) if params.time_constant > 0 else 1.0
    return float(np.clip(m_hat + a * (m_raw - m_hat), 0.0, params.max_payload))


def tool_estimate(q, m_hat: float, youngs_modulus: float = deflection.YOUNGS_MODULUS, terms=None,
                  frames=None) -> np.ndarray:
    """Eq. i5: the compensated tool point [m] from the measured joints and the estimated payload (``terms``:
    ``deflection.deflection_terms(q)``, ``frames``: ``dh_chain(q, "tool")``, when at hand)."""
    terms = deflection.deflection_terms(q, youngs_modulus, frames=frames) if terms is None else terms
    return deflection.bent_point(q, terms[0] + m_hat * terms[1], forward_kinematics(q, "tool")[:3, 3], frames)
