"""The simulated machine as one MultibodyPlant: the arm of ``plant.py``, rigid or with the flexible boom of
``boom.py``, and the truck bed of ``bed.py``.

It stands above the three it combines (they never call up into it), so each of them stays a part that
knows nothing of the others.
"""
from dataclasses import replace

from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from heavyarm.diagrams.recipe.bed import add_bed
from heavyarm.diagrams.recipe.boom import BoomConfig, add_flexible_arm
from heavyarm.diagrams.recipe.plant import DEFAULT_TIME_STEP, add_arm


def make_plant(builder: DiagramBuilder | None = None, time_step: float = DEFAULT_TIME_STEP,
               payload_mass: float | None = None, link_scales=None, boom=None, bed=None):
    """Adds the arm and its payload to ``builder`` (a new one when None).

    ``time_step`` > 0 gives a discrete plant (SAP solver), 0 a continuous one.  ``payload_mass`` [kg]
    is the simulated payload (None: the URDF's 407.7 kg, 4000 N); ``link_scales`` multiplies each
    moving link's mass and inertia (MOVING_LINKS order; rigid arm only).  ``boom``: a
    ``boom.BoomConfig``; None or model "rigid" is the rigid arm, "flexible" adds the bending hinges
    (the plant's state then has ``boom.num_extra_states`` more entries).  ``bed``: a
    ``bed.BedConfig``: the truck bed on the world and the load's feet, in compliant point contact.
    Returns (builder, plant, scene_graph); the plant is finalized.
    """
    builder = builder or DiagramBuilder()
    config = MultibodyPlantConfig(time_step=time_step)
    if time_step > 0:
        config.discrete_contact_approximation = "sap"
    plant, scene_graph = AddMultibodyPlant(config, builder)
    if boom is not None and boom.model != "rigid":
        if link_scales is not None and any(k != 1.0 for k in link_scales):
            raise ValueError("link mass scales are not implemented for the flexible boom")
        add_flexible_arm(plant, payload_mass, boom)
    else:
        add_arm(plant, payload_mass, link_scales)
    if bed is not None:
        add_bed(plant, bed)
    plant.Finalize()
    return builder, plant, scene_graph


def make_flexible_plant(builder=None, time_step: float | None = None, payload_mass: float | None = None,
                        boom: BoomConfig | None = None):
    """``make_plant`` with the flexible boom (``boom.model`` is taken as "flexible").

    Returns (builder, plant, scene_graph); the plant is finalized.  Its state is Drake's [positions,
    velocities] in tree order (the bending joints sit between q3 and q4 and between q4 and q5): use
    ``actuated_state_selector`` or ``add_measured_state`` for what the controllers measure.
    """
    boom = replace(boom or BoomConfig(), model="flexible")
    return make_plant(builder, DEFAULT_TIME_STEP if time_step is None else time_step, payload_mass, boom=boom)
