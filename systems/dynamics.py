"""The arm's joint-space dynamics terms, evaluated on a controller's own plant model.

D(q) qdd + C(q, qd) qd + G(q) = tau    (the model behind eq. 10; friction and disturbances are
not in the model).  The controllers need D(q) a + C(q, v) w + G(q) for a reference velocity w and
acceleration a.  C(q, v) w is the symmetric Christoffel form Gamma(v, w), and Drake's bias term
b(u) = C(q, u) u is quadratic in u, so with ID(q, u, a) = D a + b(u) (Drake's inverse dynamics
with no applied forces, which leaves gravity out) and tau_g = -G:
    D a + C(q, v) w + G = ID(q, (v + w)/2, a) - b((v - w)/2) - tau_g(q),
since b((v+w)/2) - b((v-w)/2) = [b(v+w) - b(v-w)]/4 = Gamma(v, w).  Three Drake calls, no matrix.
"""
from __future__ import annotations

import numpy as np
from pydrake.multibody.tree import MultibodyForces


class ArmModel:
    """A controller's model of the arm: a finalized MultibodyPlant and its own context.

    What the controller believes the payload weighs is the plant's (heavyarm.diagrams.recipe.plant.make_model_plant).
    """

    def __init__(self, plant):
        self.plant = plant
        self.context = plant.CreateDefaultContext()
        self._forces = MultibodyForces(plant)       # stays zero: no external forces in the model

    def joint_forces(self, q, v, w, a) -> np.ndarray:
        """D(q) a + C(q, v) w + G(q) [N, N m] (module docstring)."""
        p, c = self.plant, self.context
        p.SetPositionsAndVelocities(c, np.concatenate((q, 0.5 * (v + w))))
        tau = p.CalcInverseDynamics(c, a, self._forces) - p.CalcGravityGeneralizedForces(c)
        p.SetVelocities(c, 0.5 * (v - w))
        return tau - p.CalcBiasTerm(c)

    def terms(self, q, v, w):
        """(D(q), C(q, v) w, G(q)) separately, with G = -tau_gravity (for tests and analysis)."""
        p, c = self.plant, self.context
        p.SetPositions(c, q)
        p.SetVelocities(c, v + w)
        b_plus = p.CalcBiasTerm(c)
        p.SetVelocities(c, v - w)
        b_minus = p.CalcBiasTerm(c)
        return p.CalcMassMatrix(c), 0.25 * (b_plus - b_minus), -p.CalcGravityGeneralizedForces(c)

    def mass_matrix(self, q) -> np.ndarray:
        """D(q) [kg, kg m, kg m^2]."""
        self.plant.SetPositions(self.context, q)
        return self.plant.CalcMassMatrix(self.context)
