"""The arm of ``urdf/heavy_long_arm.urdf`` and its payload: what it is made of (``ArmBody``), its URDF, and
the arm in a MultibodyPlant (``add_arm``; ``make_model_plant``, a controller's model).  The simulated
machine, with its boom and the bed, is ``machine.make_plant``."""

import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from pydrake.multibody.parsing import Parser
from pydrake.multibody.plant import MultibodyPlant

from heavyarm.systems.kinematics import JOINT_NAMES, Q_HOME

URDF = Path(__file__).resolve().parents[2] / "urdf" / "heavy_long_arm.urdf"   # heavyarm.urdf (package data)
DEFAULT_TIME_STEP = 1e-3
PAYLOAD_BODY = "payload"
PAYLOAD_WELD = "payload_weld"


MOVING_LINKS = ("lift_carriage", "luff_head", "slew_head", "boom_stage1", "boom_stage2", "wrist")
G = 9.81


@dataclass
class ArmBody:
    """What an arm is made of: the simulated machine (scenario ``plant``) or what every controller
    believes (scenario ``controller_model``).  Defaults: the nominal arm of the URDF.

    The masses and inertias of a link are scaled together (the same geometry, denser or lighter).
    The friction is section 4's f_v, f_s: in ``plant`` the friction the machine has, in
    ``controller_model`` the friction every controller compensates.
    """
    payload_weight: float = 4000.0      # N, the payload (section 4: 4000 N)
    link_mass_scale: float = 1.0        # multiplies the mass and inertia of every moving link
    link_mass_scales: list[float] = field(default_factory=lambda: [1.0] * 6)   # per link, MOVING_LINKS order
    f_v: float = 0.1                    # viscous joint friction, N s/m or N m s/rad (section 4)
    f_s: float = 0.5                    # Coulomb joint friction, N or N m (section 4)
    v_s: float = 1e-3                   # m/s or rad/s, velocity scale of the smooth Coulomb term tanh(qd / v_s)

    # (low, high, low included, high included, unit) of every number: the scenario's BOUNDS take them
    BOUNDS = {
        "payload_weight": (0.0, 1e5, True, True, "N"),
        "link_mass_scale": (0.05, 20.0, True, True, ""),
        "f_v": (0.0, 1e6, True, True, "N s/m or N m s/rad"),
        "f_s": (0.0, 1e6, True, True, "N or N m"),
        "v_s": (0.0, 1.0, False, True, "m/s or rad/s"),
    }

    @property
    def payload_mass(self) -> float:
        """The payload's mass [kg]."""
        return self.payload_weight / G

    def scales(self):
        """The mass factor of each moving link (MOVING_LINKS order), or None for the nominal arm."""
        k = self.link_mass_scale * np.asarray(self.link_mass_scales, float)
        return None if np.all(k == 1.0) else k

    def check(self, where: str) -> None:
        """Raises ValueError ``"<where>.<key> = <value>: <why>"`` for what BOUNDS cannot say."""
        k = self.link_mass_scales
        if len(k) != 6 or not all(0.05 <= x <= 20.0 for x in k):
            raise ValueError(f"{where}.link_mass_scales = {k!r}: must be 6 factors in [0.05, 20] "
                             f"({', '.join(MOVING_LINKS)})")


def _scale_link(text: str, link: str, mass: float | None = None, ratio: float | None = None) -> str:
    """``text`` with the mass of ``link`` set to ``mass`` [kg] or multiplied by ``ratio``, its inertia alike."""
    start = text.index(f'<link name="{link}">')
    end = text.index("</link>", start)
    block = text[start:end]
    m0 = float(re.search(r'<mass value="([^"]+)"', block).group(1))
    ratio = float(mass) / m0 if mass is not None else float(ratio)
    block = re.sub(r'<mass value="[^"]+"', f'<mass value="{m0 * ratio if mass is None else float(mass):.17g}"',
                   block)
    block = re.sub(r'(i[xyz]{2})="([^"]+)"', lambda m: f'{m.group(1)}="{float(m.group(2)) * ratio:.17g}"', block)
    return text[:start] + block + text[end:]


def urdf_text(payload_mass: float | None = None, link_scales=None, path: Path = URDF) -> str:
    """The arm's URDF (``path``), with the payload's mass [kg] (and inertia, scaled alike) replaced when
    given, and each moving link's mass and inertia multiplied by ``link_scales`` (MOVING_LINKS order)."""
    text = Path(path).read_text()
    if payload_mass is not None:
        text = _scale_link(text, "payload", mass=payload_mass)
    if link_scales is not None:
        for link, k in zip(MOVING_LINKS, link_scales):
            if k != 1.0:
                text = _scale_link(text, link, ratio=k)
    return text


def add_arm(plant: MultibodyPlant, payload_mass: float | None = None, link_scales=None, path: Path = URDF):
    """Parses the arm into ``plant``, welds its base to the world and makes home the default position.

    Drake's zero would put q2 outside its range, so every joint's default is the paper's home
    q = [0, pi, -pi/2, 0.42, 10.16485, -pi/2].  ``payload_mass`` [kg] replaces the URDF's payload
    mass (0 leaves the load out); ``link_scales`` multiplies each moving link's mass and inertia;
    ``path``: the URDF (the flexible boom's, ``boom.add_flexible_arm``).  Returns the model instance.
    """
    if payload_mass is None and link_scales is None:
        (model,) = Parser(plant).AddModels(str(path))
    else:
        (model,) = Parser(plant).AddModelsFromString(urdf_text(payload_mass, link_scales, path), "urdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("base", model))
    for name, q0 in zip(JOINT_NAMES, Q_HOME):
        plant.GetJointByName(name, model).set_default_positions([q0])
    return model


def make_model_plant(payload_mass: float | None = None, link_scales=None) -> MultibodyPlant:
    """A continuous, finalized plant without a scene graph: a controller's internal model."""
    plant = MultibodyPlant(time_step=0.0)
    add_arm(plant, payload_mass, link_scales)
    plant.Finalize()
    return plant

