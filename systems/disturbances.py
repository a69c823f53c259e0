"""Section 4's unknown disturbance f_dis and the joint friction f_v, f_s (ERRATA E6, R4).

Both enter the dynamics on the left, D qdd + C qd + G + f_fric + f_dis = tau, so the systems output
the applied generalized force -f (for MultibodyPlant's applied_generalized_force port).

The sign term (ERRATA R4; docs/readings.md section 3).  10 sign(qd) read literally flips every step
on a joint at rest, where qd is rounding noise (about 1e-23): a 500 Hz, 20 N peak-to-peak input that
no physical disturbance has.  ``sign_form`` chooses how sign(qd) is evaluated:
  "sign"       the literal sign, sign(0) = 0 (the first reproduction; kept for comparison);
  "tanh"       tanh(qd / v0), the smooth form, the same shape as the joint friction's Coulomb term;
  "threshold"  sign(qd) where |qd| > v0, else 0 (a dead band).
v0 = ``sign_velocity`` (default 1e-3 m/s or rad/s, the friction's velocity scale).  A joint is "at
rest" when the term itself could reverse its velocity within one 1 ms step: |qd| < a dt with
a = 10 N / m_eff, which is below 1e-4 (m/s, rad/s) for every joint of this arm (the lightest, the
wrist with the payload, has D_66 = 1013 kg m^2: 1e-5 rad/s per step).  v0 = 1e-3 sits a decade
above that and two decades below the plan's velocities (q4 peaks at 1.5 m/s), and it keeps the
explicit term's stiffness 10 / v0 far inside the step's stability limit 2 m_eff / dt.

One definition, two evaluators: ``disturbance_terms`` and ``joint_friction`` write the expressions
once over a set of math functions; ``disturbance`` evaluates them in numpy and
``applied_force_expressions`` returns -(f_dis + f_fric) as pydrake.symbolic Expressions (for a C++
SymbolicVectorSystem: diagrams/recipe/fast.py::symbolic_disturbance can wrap it instead of its copy).
"""

from dataclasses import dataclass
from types import SimpleNamespace

import numpy as np
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin

WHERE = ("joints123", "cartesian")
SIGN_FORMS = ("sign", "tanh", "threshold")


@dataclass
class DisturbanceParams:
    """f_dis = a_sign sign(qd) + a_visc qd + a_per [sin(pi t), cos(pi t), sin(pi t)] + noise."""
    enabled: bool = True
    sign_gain: float = 10.0          # N or N m per joint
    viscous_gain: float = 8.0        # N s/m or N m s/rad per joint
    periodic_amplitude: float = 20.0  # N (cartesian) or N, N m (joints 1-3)
    periodic_frequency: float = np.pi   # rad/s
    periodic_where: str = "joints123"   # or "cartesian": a force on the tool point, world frame (ERRATA E6)
    noise_std: float = 0.0           # std of a seeded white joint-force noise, held for each 1 ms step
    scale: float = 1.0               # multiplies every term
    sign_form: str = "sign"          # "sign" (literal), "tanh" or "threshold" (ERRATA R4; module docstring)
    sign_velocity: float = 1e-3      # m/s or rad/s: v0 of the tanh and threshold forms


def _check(p: DisturbanceParams) -> None:
    if p.periodic_where not in WHERE:
        raise ValueError(f"periodic_where must be one of {WHERE}, got {p.periodic_where!r}")
    if p.sign_form not in SIGN_FORMS:
        raise ValueError(f"sign_form must be one of {SIGN_FORMS}, got {p.sign_form!r}")
    if p.sign_form != "sign" and not p.sign_velocity > 0:
        raise ValueError(f"sign_velocity must be > 0, got {p.sign_velocity!r}")


NUMPY_OPS = SimpleNamespace(
    sin=np.sin, cos=np.cos, tanh=np.tanh, sign=np.sign,
    dead_sign=lambda v, v0: np.where(np.abs(v) > v0, np.sign(v), 0.0))


def _symbolic_ops():
    """The same functions on numpy object arrays of pydrake.symbolic Expressions."""
    from pydrake.symbolic import cos, if_then_else, sin, tanh
    vec = lambda f: np.vectorize(f, otypes=[object])    # noqa: E731
    return SimpleNamespace(
        sin=sin, cos=cos, tanh=vec(tanh),
        sign=vec(lambda v: if_then_else(v > 0, 1.0, if_then_else(v < 0, -1.0, 0.0))),
        dead_sign=vec(lambda v, v0: if_then_else(v > v0, 1.0, if_then_else(v < -v0, -1.0, 0.0))))


def sign_term(v, p: DisturbanceParams, ops=NUMPY_OPS):
    """sign(qd) as ``p.sign_form`` reads it (module docstring), elementwise."""
    if p.sign_form == "tanh":
        return ops.tanh(v / p.sign_velocity)
    if p.sign_form == "threshold":
        return ops.dead_sign(v, p.sign_velocity)
    return ops.sign(v)


def disturbance_terms(t, qd, p: DisturbanceParams, ops=NUMPY_OPS, periodic_on_joints: bool = True):
    """a_sign sign(qd) + a_visc qd (+ the periodic 3-vector on joints 1-3), unscaled: the one
    expression of section 4's f_dis, for numpy arrays or object arrays of symbolic Expressions."""
    f = p.sign_gain * sign_term(qd, p, ops) + p.viscous_gain * qd
    if periodic_on_joints:
        w = p.periodic_frequency * t
        f[:3] = f[:3] + p.periodic_amplitude * np.array([ops.sin(w), ops.cos(w), ops.sin(w)])
    return f


def joint_friction(qd, f_v: float, f_s: float, v_s: float, ops=NUMPY_OPS):
    """f_v qd + f_s tanh(qd / v_s): viscous plus a smooth Coulomb term (v_s > 0 velocity scale)."""
    return f_v * qd + f_s * ops.tanh(qd / v_s)


def applied_force_expressions(t, qd, p: DisturbanceParams, f_v: float, f_s: float, v_s: float):
    """-(f_dis + f_fric) as six pydrake.symbolic Expressions of the time Variable ``t`` and the six
    joint-velocity Variables ``qd``: the plant's applied generalized force, for a C++
    SymbolicVectorSystem.  The same expression as ``disturbance`` + ``joint_friction`` (tested).
    None when a term needs Python (noise, or the periodic term placed through the Jacobian)."""
    _check(p)
    if p.enabled and (p.noise_std > 0 or p.periodic_where != "joints123"):
        return None
    ops = _symbolic_ops()
    v = np.array(list(qd), dtype=object)
    # numpy reports floating-point flags raised inside Drake's symbolic arithmetic on object arrays;
    # the expressions themselves are exact (tests/test_disturbance_forms.py compares them with numpy)
    with np.errstate(all="ignore"):
        f = joint_friction(v, f_v, f_s, v_s, ops)
        if p.enabled:
            f = f + p.scale * disturbance_terms(t, v, p, ops)
    return [-x for x in f]


def disturbance(t, q, qd, p: DisturbanceParams, noise=None) -> np.ndarray:
    """f_dis(t, q, qd) as joint forces [N or N m] (the quantity on the left of the dynamics)."""
    if not p.enabled:
        return np.zeros(6)
    _check(p)
    cartesian = p.periodic_where == "cartesian"
    f = disturbance_terms(t, np.asarray(qd, dtype=float), p, periodic_on_joints=not cartesian)
    if cartesian:
        w = p.periodic_frequency * t
        periodic = p.periodic_amplitude * np.array([np.sin(w), np.cos(w), np.sin(w)])
        f += kin.geometric_jacobian(q, "tool")[:3].T @ periodic
    if noise is not None:
        f += noise
    return p.scale * f


def symbolic_disturbance(p: DisturbanceParams, friction, continuous_states: bool = False):
    """``applied_force_expressions`` as the keyword arguments of a C++ ``SymbolicVectorSystem`` whose
    input is the measured state x = [q, qdot] (12) and whose output is -(f_dis + f_fric) (6).

    ``friction`` has f_v, f_s, v_s.  None when a term needs Python.  ``continuous_states`` adds one
    dummy state with zero derivative (for diagrams with continuous states: recipe.parts.add_disturbance).
    """
    from pydrake.symbolic import MakeVectorVariable, Variable
    x = MakeVectorVariable(12, "x")
    t = Variable("t")
    out = applied_force_expressions(t, x[6:], p, friction.f_v, friction.f_s, friction.v_s)
    if out is None:
        return None
    kw = dict(time=t, input=x, output=out)
    if continuous_states:
        z = MakeVectorVariable(1, "z")
        kw.update(state=z, dynamics=[0.0 * z[0]])
    return kw


class DisturbanceSource(LeafSystem):
    """Section 4's f_dis, every term switchable and scalable, with an optional seeded noise.

    Inputs: state (12).  Output: tau_dis (6: the applied generalized force -f_dis [N, N m]).
    """

    def __init__(self, params: DisturbanceParams, seed: int = 0, horizon: float = 0.0, period: float = 1e-3):
        super().__init__()
        _check(params)
        self._p = params
        self._period = period
        n = int(np.ceil(horizon / period)) + 2
        self._noise = (np.random.default_rng(seed).normal(0.0, params.noise_std, size=(n, 6))
                       if params.noise_std > 0 else None)
        self._state = self.DeclareVectorInputPort("state", 12)
        self.DeclareVectorOutputPort("tau_dis", 6, self._calc)

    def _calc(self, context, output):
        x = self._state.Eval(context)
        t = context.get_time()
        noise = None
        if self._noise is not None:
            noise = self._noise[min(int(t / self._period + 1e-9), len(self._noise) - 1)]
        output.SetFromVector(-disturbance(t, x[:6], x[6:], self._p, noise))


class JointFriction(LeafSystem):
    """Joint friction of section 4 (f_v = 0.1, f_s = 0.5 in the paper).

    Inputs: state (12).  Output: tau_fric (6: the applied generalized force -(f_v qd + f_s tanh(qd / v_s))).
    """

    def __init__(self, f_v: float = 0.1, f_s: float = 0.5, v_s: float = 1e-3):
        super().__init__()
        self._f = (f_v, f_s, v_s)
        self._state = self.DeclareVectorInputPort("state", 12)
        self.DeclareVectorOutputPort("tau_fric", 6, lambda c, o: o.SetFromVector(
            -joint_friction(self._state.Eval(c)[6:], *self._f)))
