"""Section 4's unknown disturbance f_dis and the joint friction f_v, f_s (ERRATA E6).

Both enter the dynamics on the left, D qdd + C qd + G + f_fric + f_dis = tau, so the systems output
the applied generalized force -f (for MultibodyPlant's applied_generalized_force port).
"""

from dataclasses import dataclass

import numpy as np
from pydrake.systems.framework import LeafSystem

from heavyarm.systems import kinematics as kin

WHERE = ("joints123", "cartesian")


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


def disturbance(t, q, qd, p: DisturbanceParams, noise=None) -> np.ndarray:
    """f_dis(t, q, qd) as joint forces [N or N m] (the quantity on the left of the dynamics)."""
    if not p.enabled:
        return np.zeros(6)
    f = p.sign_gain * np.sign(qd) + p.viscous_gain * qd
    w = p.periodic_frequency * t
    periodic = p.periodic_amplitude * np.array([np.sin(w), np.cos(w), np.sin(w)])
    if p.periodic_where == "joints123":
        f[:3] += periodic
    elif p.periodic_where == "cartesian":
        f += kin.geometric_jacobian(q, "tool")[:3].T @ periodic
    else:
        raise ValueError(f"periodic_where must be one of {WHERE}, got {p.periodic_where!r}")
    if noise is not None:
        f += noise
    return p.scale * f


def joint_friction(qd, f_v: float, f_s: float, v_s: float) -> np.ndarray:
    """f_v qd + f_s tanh(qd / v_s): viscous plus a smooth Coulomb term (v_s > 0 velocity scale)."""
    return f_v * qd + f_s * np.tanh(qd / v_s)


def symbolic_disturbance(p: DisturbanceParams, friction, continuous_states: bool = False):
    """-(f_dis + f_fric)(t, qdot) as pydrake.symbolic expressions: the keyword arguments of a C++
    ``SymbolicVectorSystem`` (input: the plant state x (12); output: the applied generalized force).

    The same terms as ``disturbance`` and ``joint_friction``; None when a term needs more than
    (t, qdot) (seeded noise, the Cartesian periodic term).  ``continuous_states`` adds one dummy
    state with zero derivative (for diagrams with continuous states: see recipe.parts.add_disturbance).
    """
    from pydrake.symbolic import MakeVectorVariable, Variable, cos, if_then_else, sin, tanh
    if p.enabled and (p.noise_std > 0 or p.periodic_where != "joints123"):
        return None
    x = MakeVectorVariable(12, "x")
    t = Variable("t")
    out = []
    for i in range(6):
        v = x[6 + i]
        f = friction.f_v * v + friction.f_s * tanh(v / friction.v_s)
        if p.enabled:
            sg = if_then_else(v > 0, 1.0, if_then_else(v < 0, -1.0, 0.0))
            d = p.sign_gain * sg + p.viscous_gain * v
            if i < 3:
                w = p.periodic_frequency * t
                d = d + p.periodic_amplitude * (cos(w) if i == 1 else sin(w))
            f = f + p.scale * d
        out.append(-f)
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
        if params.periodic_where not in WHERE:
            raise ValueError(f"periodic_where must be one of {WHERE}, got {params.periodic_where!r}")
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
