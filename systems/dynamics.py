"""The arm's joint-space dynamics terms, evaluated on a controller's own plant model.

D(q) qdd + C(q, qd) qd + G(q) = tau    (the model behind eq. 10; friction and disturbances are
not in the model).  Drake gives C(q, v) v (the bias term); the controllers need C(q, v) w for the
reference velocity w, which is the symmetric Christoffel form Gamma(v, w):
    C(q, v) w = Gamma(v, w) = [b(v + w) - b(v - w)] / 4,   b(u) = C(q, u) u.
"""
from __future__ import annotations

import numpy as np


class ArmModel:
    """A controller's model of the arm: a finalized MultibodyPlant and its own context.

    What the controller believes the payload weighs is the plant's (diagrams.plant.make_model_plant).
    """

    def __init__(self, plant):
        self.plant = plant
        self.context = plant.CreateDefaultContext()

    def terms(self, q, v, w):
        """(D(q), C(q, v) w, G(q)) with G = -tau_gravity: the joint forces that hold the arm still."""
        p, c = self.plant, self.context
        p.SetPositions(c, q)
        p.SetVelocities(c, v + w)
        b_plus = p.CalcBiasTerm(c)
        p.SetVelocities(c, v - w)
        b_minus = p.CalcBiasTerm(c)
        D = p.CalcMassMatrix(c)
        G = -p.CalcGravityGeneralizedForces(c)
        return D, 0.25 * (b_plus - b_minus), G
