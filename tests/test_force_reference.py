"""The force reference F_d = F_I of eqs. (12) and (25) against the force the plant really measures."""
import numpy as np
import pytest
from pydrake.systems.analysis import Simulator
from pydrake.systems.primitives import ConstantVectorSource

from heavyarm.diagrams.recipe.machine import make_plant
from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems.force import expected_payload_force, force_law
from heavyarm.systems.kinematics import Q_HOME
from heavyarm.systems.sensors import ForceSensor


def test_force_reference_equals_the_weld_reaction_of_a_held_arm():
    """Held still at home, the weld reads +4000 N along world z (the tool carries the payload), and
    F_d = m (xddot_r + g z) at xddot_r = 0 must read the same, so that the force feedback
    K_fp (F_d - F_e) of eq. (25) vanishes at rest.  Catches gravity with the wrong sign in F_d
    (the feedback would then ask for 8 kN), or a payload mass read in newtons."""
    builder, plant, _ = make_plant(time_step=1e-3)
    hold = make_model_plant()
    tau = -hold.CalcGravityGeneralizedForces(hold.CreateDefaultContext())
    builder.Connect(builder.AddSystem(ConstantVectorSource(tau)).get_output_port(), plant.get_actuation_input_port())
    sensor = builder.AddSystem(ForceSensor(plant))
    builder.Connect(plant.get_reaction_forces_output_port(), sensor.GetInputPort("reaction_forces"))
    builder.Connect(plant.get_state_output_port(), sensor.GetInputPort("state"))
    sim = Simulator(builder.Build())
    sim.AdvanceTo(0.05)
    F_e = sensor.get_output_port().Eval(sensor.GetMyContextFromRoot(sim.get_context()))
    m = plant.GetBodyByName("payload").default_mass()
    F_d = expected_payload_force(np.zeros(6), m, 9.81)
    assert np.allclose(plant.GetPositions(plant.GetMyContextFromRoot(sim.get_context())), Q_HOME, atol=1e-6)
    assert F_d == pytest.approx([0.0, 0.0, 4000.0], abs=0.1)
    assert np.abs(F_e - F_d).max() < 1e-3 * 4000.0
    assert np.abs(force_law(F_d, F_e, 0.5) - F_d).max() < 1e-3 * 4000.0
