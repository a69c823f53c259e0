"""Reaching laws of the sliding-mode controllers (paper eqs. 18-19; ERRATA S1-S4).

Every law returns the reaching term rho(s), vectorised over the task axes, such that the ideal
sliding dynamics are ds/dt = -rho(s) and the controller adds +rho(s) to its force (eq. 24).
All satisfy s * rho(s) > 0 for s != 0.
"""

import math
from dataclasses import dataclass

import numpy as np

LAWS = ("ipsmc", "power", "sign", "linear")


def nfal(s, alpha1: float, alpha2: float, mu: float, phi: float, variant: str = "printed"):
    """Eq. (18).  |s| > mu: |s|^alpha2 tanh(s / phi).  |s| <= mu (ERRATA S2: the printed equation
    leaves |s| = mu undefined; the linear branch takes it): s mu^(alpha1 - 1) ("printed") or the
    continuous inner branch s mu^(alpha2 - 1) tanh(mu / phi) ("continuous")."""
    s = np.asarray(s, dtype=float)
    a = np.abs(s)
    if variant == "printed":
        inner = s * mu ** (alpha1 - 1.0)
    elif variant == "continuous":
        inner = s * mu ** (alpha2 - 1.0) * np.tanh(mu / phi)
    else:
        raise ValueError(f"nfal variant must be 'printed' or 'continuous', got {variant!r}")
    return np.where(a > mu, a ** alpha2 * np.tanh(s / phi), inner)


def ipsmc(s, eps: float, alpha1: float, alpha2: float, mu: float, phi: float, k1: float, beta1: float,
          k2: float, beta2: float, literal: bool = False, nfal_variant: str = "printed"):
    """Eq. (19): eps nfal(s) + k1 |s|^beta1 sign(s) + k2 |s|^beta2 sign(s).

    ERRATA S1: beta2 = 2 is even, so the printed k2 |s|^beta2 (``literal=True``) pushes s < 0
    further negative; the default multiplies it by sign(s).
    """
    s = np.asarray(s, dtype=float)
    a, sg = np.abs(s), np.sign(s)
    last = k2 * a ** beta2 if literal else k2 * a ** beta2 * sg
    return eps * nfal(s, alpha1, alpha2, mu, phi, nfal_variant) + k1 * a ** beta1 * sg + last


def power(s, eps: float, alpha: float):
    """The common power law eps |s|^alpha sign(s)."""
    s = np.asarray(s, dtype=float)
    return eps * np.abs(s) ** alpha * np.sign(s)


def sign(s, eps: float):
    """The step (switching) law eps sign(s)."""
    return eps * np.sign(np.asarray(s, dtype=float))


@dataclass
class ReachingLawParams:
    """The section-4 parameters (ERRATA E5 for Lambda, which is not a reaching-law parameter)."""
    eps: float = 35.0          # convergence rate (the linear term) of every law
    alpha1: float = 0.25       # nfal inner exponent
    alpha2: float = 0.5        # nfal outer exponent
    mu: float = 0.01           # nfal linear-segment half width, 0 < mu < 1
    phi: float = 0.1           # tanh steepness, 0 < phi < 0.5
    k1: float = 5.0
    beta1: float = 3.0
    k2: float = 5.0
    beta2: float = 2.0
    power_alpha: float = 0.5   # exponent of the common power law (the paper's alpha2)
    literal_k2: bool = False   # ERRATA S1: True keeps the printed k2 |s|^beta2 without sign(s)
    nfal_variant: str = "printed"   # or "continuous" (ERRATA S2)


def linear(s, k: float):
    """k s: proportional reaching with no switching term (the impedance/computed-torque baseline)."""
    return k * np.asarray(s, dtype=float)


def make_reaching_law(name: str, p: ReachingLawParams, linear_gain: float = 10.0):
    """The law ``name`` ("ipsmc" | "power" | "sign" | "linear") with p bound (``linear_gain`` [1/s]
    for "linear", the baselines' law), as a function of the task-axis vector s.  The returned functions evaluate the same formulas as ``ipsmc``, ``power``
    and ``sign`` element by element with scalar arithmetic (cheaper than numpy for six axes; the
    tests hold them equal to the vectorised forms)."""
    if name == "ipsmc":
        if p.nfal_variant not in ("printed", "continuous"):
            raise ValueError(f"nfal variant must be 'printed' or 'continuous', got {p.nfal_variant!r}")
        eps, a2, mu, phi = p.eps, p.alpha2, p.mu, p.phi
        inner = mu ** (p.alpha1 - 1.0) if p.nfal_variant == "printed" else mu ** (a2 - 1.0) * math.tanh(mu / phi)
        k1, b1, k2, b2, literal = p.k1, p.beta1, p.k2, p.beta2, p.literal_k2

        def law(s):
            out = []
            for x in s.tolist():
                a = abs(x)
                sg = (x > 0) - (x < 0)
                nf = a ** a2 * math.tanh(x / phi) if a > mu else x * inner
                out.append(eps * nf + k1 * a ** b1 * sg + (k2 * a ** b2 if literal else k2 * a ** b2 * sg))
            return np.array(out)
        return law
    if name == "power":
        eps, alpha = p.eps, p.power_alpha
        return lambda s: np.array([eps * abs(x) ** alpha * ((x > 0) - (x < 0)) for x in s.tolist()])
    if name == "sign":
        eps = p.eps
        return lambda s: np.array([eps * ((x > 0) - (x < 0)) for x in s.tolist()])
    if name == "linear":
        return lambda s: linear(s, linear_gain)
    raise ValueError(f"reaching law must be one of {LAWS}, got {name!r}")


def reaching_study(law, s0: float, dt: float = 1e-3, horizon: float = 3.0, threshold: float = 1e-3):
    """ERRATA section S: ds/dt = -law(s) by forward Euler.

    Returns (t_r, chatter): t_r the first time with |s| <= threshold or a sign change of s,
    chatter the max |s| over the last second.
    """
    n = int(round(horizon / dt))
    s = np.empty(n + 1)
    s[0] = s0
    for k in range(n):
        s[k + 1] = s[k] - dt * float(law(s[k:k + 1])[0])
    hit = np.flatnonzero((np.abs(s) <= threshold) | (np.sign(s) != np.sign(s0)))
    t_r = hit[0] * dt if hit.size else np.inf
    chatter = np.abs(s[-int(round(1.0 / dt)):]).max()
    return t_r, chatter
