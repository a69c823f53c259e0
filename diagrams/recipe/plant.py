"""Plant construction: the arm of ``urdf/heavy_long_arm.urdf`` and its payload in a DiagramBuilder."""
from __future__ import annotations

import re
from pathlib import Path

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder

from heavyarm.systems.kinematics import JOINT_NAMES, Q_HOME

URDF = Path(__file__).resolve().parents[2] / "urdf" / "heavy_long_arm.urdf"   # heavyarm.urdf (package data)
DEFAULT_TIME_STEP = 1e-3
PAYLOAD_BODY = "payload"
PAYLOAD_WELD = "payload_weld"


def urdf_text(payload_mass: float | None = None, path: Path = URDF) -> str:
    """The arm's URDF (``path``), with the payload's mass [kg] (and inertia, scaled alike) replaced when given."""
    text = Path(path).read_text()
    if payload_mass is None:
        return text
    start = text.index('<link name="payload">')
    end = text.index("</link>", start)
    block = text[start:end]
    m0 = float(re.search(r'<mass value="([^"]+)"', block).group(1))
    ratio = float(payload_mass) / m0
    block = re.sub(r'<mass value="[^"]+"', f'<mass value="{float(payload_mass):.17g}"', block)
    block = re.sub(r'(i[xyz]{2})="([^"]+)"', lambda m: f'{m.group(1)}="{float(m.group(2)) * ratio:.17g}"', block)
    return text[:start] + block + text[end:]


def add_arm(plant: MultibodyPlant, payload_mass: float | None = None, path: Path = URDF):
    """Parses the arm into ``plant``, welds its base to the world and makes home the default position.

    Drake's zero would put q2 outside its range, so every joint's default is the paper's home
    q = [0, pi, -pi/2, 0.42, 10.16485, -pi/2].  ``payload_mass`` [kg] replaces the URDF's payload
    mass (a controller's belief about the load; 0 leaves the load out).  ``path``: the URDF (the
    flexible boom's, ``boom.add_flexible_arm``).  Returns the model instance.
    """
    if payload_mass is None:
        (model,) = Parser(plant).AddModels(str(path))
    else:
        (model,) = Parser(plant).AddModelsFromString(urdf_text(payload_mass, path), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", model))
    for name, q0 in zip(JOINT_NAMES, Q_HOME):
        plant.GetJointByName(name, model).set_default_positions([q0])
    return model


def make_plant(builder: DiagramBuilder | None = None, time_step: float = DEFAULT_TIME_STEP,
               payload_mass: float | None = None, boom=None):
    """Adds the arm and its payload to ``builder`` (a new one when None).

    ``time_step`` > 0 gives a discrete plant (SAP solver), 0 a continuous one.  ``payload_mass`` [kg]
    is the simulated payload (None: the URDF's 407.7 kg, 4000 N).  ``boom``: a
    ``boom.BoomConfig``; None or model "rigid" is the rigid arm, "flexible" adds the bending hinges
    (the plant's state then has ``boom.num_extra_states`` more entries).
    Returns (builder, plant, scene_graph); the plant is finalized.
    """
    builder = builder or DiagramBuilder()
    config = MultibodyPlantConfig(time_step=time_step)
    if time_step > 0:
        config.discrete_contact_approximation = "sap"
    plant, scene_graph = AddMultibodyPlant(config, builder)
    if boom is not None and boom.model != "rigid":
        from heavyarm.diagrams.recipe.boom import add_flexible_arm   # boom.py builds on this module
        add_flexible_arm(plant, payload_mass, boom)
    else:
        add_arm(plant, payload_mass)
    plant.Finalize()
    return builder, plant, scene_graph


def make_model_plant(payload_mass: float | None = None) -> MultibodyPlant:
    """A continuous, finalized plant without a scene graph: a controller's internal model."""
    plant = MultibodyPlant(time_step=0.0)
    add_arm(plant, payload_mass)
    plant.Finalize()
    return plant

