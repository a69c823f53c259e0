"""The truck bed the load is put down on, and the load's contact geometry (issue 13; docs/contact.md).

The bed is a box registered on the world body, its top face at ``height`` (world z, the arm's base
frame: z = 0 is the lift's zero), centred at (``center_x``, ``center_y``).  The load is a 1.0 x 1.0 x
0.8 m box on a pallet: its collision geometry is the pallet's four feet, spheres of ``foot_radius`` at
the corners of the box's underside (a face-on-face box contact would be one point contact at the
deepest point, and rock).  Compliant point contact on the discrete SAP plant: each foot pressing
into the bed with depth x and rate xdot feels f_n = k (x + tau_d xdot) (SAP's linear Kelvin-Voigt
model, ``tau_d`` its relaxation time), and Coulomb friction mu.  The rest of the arm has no
collision geometry (the URDF gives none), so nothing else touches anything.
"""

from dataclasses import dataclass, field

import numpy as np
from pydrake.geometry import AddContactMaterial, Box, ProximityProperties, Sphere
from pydrake.math import RigidTransform
from pydrake.multibody.plant import CoulombFriction

from heavyarm.systems import kinematics as kin

BED_NAME = "truck_bed"
FOOT_NAMES = tuple(f"pallet_foot_{i}" for i in range(4))
PAYLOAD_HALF = (0.5, 0.5, 0.4)      # m, half extents of the load box (urdf/generate_urdf.py)
PAYLOAD_CENTER_Z = -0.5             # m, the box centre below the tool frame, along the payload frame's z
FOOT_STIFFNESS = 1e10               # N/m, the steel/hardwood foot itself: 1000x the pad, so k_bed governs
FOOT_INSET = 0.1                    # m, the feet's centres inside the box's edges


@dataclass
class BedConfig:
    """The bed (scenario ``place.bed``): where it is and what its top is made of (docs/contact.md)."""
    center_x: float = 2.265         # m, world x of the bed's centre
    center_y: float = 17.3          # m, world y of the bed's centre
    height: float = -0.7            # m, world z of the bed's top surface
    size_x: float = 2.4             # m, a truck bed's width
    size_y: float = 6.0             # m, its length
    stiffness: float = 5.0e6        # N/m per foot: a 20 mm rubber pad (E = 5 MPa) under a 0.15 x 0.15 m foot
    relaxation_time: float = 0.004  # s, Kelvin-Voigt damping of the pad (damping ratio 0.1 of the contact mode)
    friction: float = 0.6           # rubber on a timber pallet foot (static = dynamic)
    foot_radius: float = 0.05       # m

    BOUNDS = {"center_x": (-50.0, 50.0, True, True, "m"), "center_y": (-50.0, 50.0, True, True, "m"),
              "height": (-5.0, 5.0, True, True, "m"), "size_x": (0.5, 20.0, True, True, "m"),
              "size_y": (0.5, 20.0, True, True, "m"), "stiffness": (1e4, 1e9, True, True, "N/m"),
              "relaxation_time": (0.0, 1.0, True, True, "s"), "friction": (0.0, 2.0, True, True, ""),
              "foot_radius": (0.005, 0.2, True, True, "m")}


@dataclass
class PlaceConfig:
    """The place task (scenario ``place``; issue 13): the bed, the plan's descent and the force set
    point.  ``trajectory.q_end`` is the pose with the load hovering above the bed, reached from
    ``trajectory.q_init`` over ``trajectory.plan_duration``; the lift alone then descends."""
    enabled: bool = False           # False: no bed, no contact parts (the paper's scenarios)
    bed: BedConfig = field(default_factory=BedConfig)
    force: float = 2000.0           # N, the contact force set point (the load pressed on the bed)
    ramp_time: float = 1.0          # s, the set point's ramp from contact to ``force`` (and back before lift-off)
    threshold: float = 200.0        # N, contact when the force estimate exceeds this ...
    debounce: int = 5               # ... for this many consecutive control periods
    descend_duration: float = 2.0   # s, from the hover to the creep's start
    creep_height: float = 0.01      # m, above the touch where the creep at constant speed starts
    creep_speed: float = 0.005      # m/s, the speed at which the load meets the bed
    depth: float = 0.01             # m, the plan's end below the touch (what computed torque presses to)
    lift_time: float = 14.0         # s, lift-off starts (position control again)
    lift_duration: float = 2.0      # s, back up to the hover

    BOUNDS = {"force": (0.0, 2e5, True, True, "N"), "ramp_time": (0.0, 100.0, True, True, "s"),
              "threshold": (1.0, 1e5, True, True, "N"), "debounce": (1, 1000, True, True, "periods"),
              "descend_duration": (0.01, 100.0, True, True, "s"), "creep_height": (0.0, 1.0, True, True, "m"),
              "creep_speed": (1e-4, 0.5, True, True, "m/s"), "depth": (0.0, 0.2, True, True, "m"),
              "lift_time": (0.0, 3600.0, True, True, "s"), "lift_duration": (0.1, 100.0, True, True, "s")}


def combined_stiffness(k_bed: float, k_foot: float = FOOT_STIFFNESS) -> float:
    """Drake's point-contact stiffness of two compliant bodies in series: k = k1 k2 / (k1 + k2) [N/m]."""
    return k_bed * k_foot / (k_bed + k_foot)


def foot_positions(radius: float) -> np.ndarray:
    """The four feet's centres in the payload frame [m] (4 x 3): at the corners of the box's underside,
    ``FOOT_INSET`` inside its edges, centred on the underside's plane (their lowest point ``radius``
    below it: the load rests on the feet, as on a pallet's blocks)."""
    a, b = PAYLOAD_HALF[0] - FOOT_INSET, PAYLOAD_HALF[1] - FOOT_INSET
    z = PAYLOAD_CENTER_Z - PAYLOAD_HALF[2]
    return np.array([[sx * a, sy * b, z] for sx in (-1, 1) for sy in (-1, 1)])


def lowest_foot(q, radius: float) -> float:
    """World z of the lowest point of the load's feet at the joint positions ``q`` [m] (the payload
    frame is the tool frame)."""
    T = kin.forward_kinematics(np.asarray(q, float), "tool")
    return float(min((T[:3, :3] @ p + T[:3, 3])[2] for p in foot_positions(radius)) - radius)


def touch_lift(q_above, bed: BedConfig) -> float:
    """The lift's position [m] at which the lowest foot touches the bed, the other joints at ``q_above``
    (the lift moves the tool along world z only)."""
    return float(q_above[0]) + bed.height - lowest_foot(q_above, bed.foot_radius)


def _proximity(stiffness: float, relaxation_time: float, friction: float) -> ProximityProperties:
    props = ProximityProperties()
    AddContactMaterial(dissipation=None, point_stiffness=stiffness, friction=CoulombFriction(friction, friction),
                       properties=props)
    props.AddProperty("material", "relaxation_time", relaxation_time)
    return props


def add_bed(plant, config: BedConfig, payload_body: str = "payload") -> None:
    """Registers the bed (on the world) and the load's feet (on ``payload_body``) in an unfinalized
    ``plant`` registered with a SceneGraph.  Visual geometry too, so Meshcat shows them."""
    size = np.array([config.size_x, config.size_y, 0.2])
    X_WB = RigidTransform([config.center_x, config.center_y, config.height - size[2] / 2])
    plant.RegisterCollisionGeometry(plant.world_body(), X_WB, Box(*size), BED_NAME,
                                    _proximity(config.stiffness, config.relaxation_time, config.friction))
    plant.RegisterVisualGeometry(plant.world_body(), X_WB, Box(*size), BED_NAME, [0.45, 0.33, 0.2, 1.0])
    body = plant.GetBodyByName(payload_body)
    for name, p in zip(FOOT_NAMES, foot_positions(config.foot_radius)):
        X = RigidTransform(p)
        plant.RegisterCollisionGeometry(body, X, Sphere(config.foot_radius), name,
                                        _proximity(FOOT_STIFFNESS, 0.0, config.friction))
        plant.RegisterVisualGeometry(body, X, Sphere(config.foot_radius), name, [0.3, 0.3, 0.3, 1.0])
