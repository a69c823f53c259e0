"""The arm of ``urdf/heavy_long_arm.urdf`` as a MuJoCo model (the second engine; docs/mujoco.md).

Built from the very URDF text Drake parses (``plant.urdf_text``: the payload's mass from the scenario's
``plant``, the link mass scales), so both engines hold the same bodies, inertias and joints: the base
welded to the world (MuJoCo's URDF import never adds a free joint to the root), the payload its own body
on the fixed ``payload_weld`` (``fusestatic="false"``), the joint ranges of the URDF as MuJoCo joint limits.
The URDF's velocity limits are read from the same text (neither engine enforces them; the watch and the
metrics use them).  No geometry is kept (the arm has no contact), gravity is Drake's 9.81 m/s^2, the
integrator is MuJoCo's semi-implicit Euler at the scenario's period, which is what Drake's discrete
plant does on this contact-free arm (v+ = v + dt M^-1 (tau - C v + tau_g), q+ = q + dt v+).
"""
from __future__ import annotations

import re
import xml.etree.ElementTree as ET

import numpy as np

from heavyarm.diagrams.recipe.plant import PAYLOAD_BODY, G, urdf_text
from heavyarm.systems.kinematics import JOINT_NAMES

_COMPILER = ('<mujoco><compiler discardvisual="true" fusestatic="false" balanceinertia="false" '
             'inertiafromgeom="false" angle="radian"/></mujoco>')


STOP_MARGIN = 1e-12       # m or rad: a joint on its limit is on its stop (MuJoCo: dist < margin)


class EngineMissing(RuntimeError):
    """The MuJoCo engine was asked for and the ``mujoco`` package is not installed."""


def import_mujoco():
    """The ``mujoco`` module, or EngineMissing with the one line that says how to get it."""
    try:
        import mujoco
    except ImportError:
        raise EngineMissing("engine = mujoco: the mujoco package is not installed "
                            "(pip install -e '.[mujoco]')") from None
    return mujoco


def mujoco_urdf(payload_mass: float | None = None, link_scales=None) -> str:
    """The arm's URDF as ``plant.urdf_text`` gives it to Drake, with MuJoCo's compiler options added."""
    text = urdf_text(payload_mass, link_scales)
    return re.sub(r"(<robot[^>]*>)", lambda m: m.group(1) + _COMPILER, text, count=1)


def velocity_limits(text: str) -> np.ndarray:
    """The URDF's joint velocity limits [m/s, rad/s] in JOINT_NAMES order."""
    root = ET.fromstring(text)
    limits = {j.get("name"): float(j.find("limit").get("velocity")) for j in root.iter("joint")
              if j.find("limit") is not None}
    return np.array([limits[n] for n in JOINT_NAMES])


def effort_limits(text: str) -> np.ndarray:
    """The URDF's joint effort limits [N, N m] in JOINT_NAMES order (what Drake's actuators carry)."""
    root = ET.fromstring(text)
    limits = {j.get("name"): float(j.find("limit").get("effort")) for j in root.iter("joint")
              if j.find("limit") is not None}
    return np.array([limits[n] for n in JOINT_NAMES])


def make_mujoco_arm(time_step: float, payload_mass: float | None = None, link_scales=None):
    """(model, data, info) of the arm: ``model`` a MuJoCo MjModel stepping at ``time_step`` with
    contact off, ``info`` a dict of the payload's body id, the qpos/qvel addresses of JOINT_NAMES and
    the URDF's effort and velocity limits.  Raises EngineMissing without the mujoco package."""
    mujoco = import_mujoco()
    text = mujoco_urdf(payload_mass, link_scales)
    model = mujoco.MjModel.from_xml_string(text)
    model.opt.timestep = float(time_step)
    model.opt.gravity[:] = (0.0, 0.0, -G)
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_EULER
    model.opt.disableflags |= int(mujoco.mjtDisableBit.mjDSBL_CONTACT)
    # The stops: Drake's discrete plant holds a joint at its limit within about one step (SAP's near-rigid
    # limit constraint, active on the limit itself); MuJoCo's softest admissible match is a critically
    # damped constraint of time constant 2 dt, active from the limit on (a margin of 1e-12 m or rad).
    model.jnt_solref[:] = (2.0 * time_step, 1.0)
    model.jnt_margin[:] = STOP_MARGIN
    joints = [model.joint(n) for n in JOINT_NAMES]
    info = dict(payload=model.body(PAYLOAD_BODY).id,
                qpos=np.array([int(j.qposadr[0]) for j in joints]),
                qvel=np.array([int(j.dofadr[0]) for j in joints]),
                effort=effort_limits(text), velocity=velocity_limits(text))
    if not (np.array_equal(info["qpos"], np.arange(6)) and np.array_equal(info["qvel"], np.arange(6))):
        raise ValueError("the MuJoCo arm's joints are not in the order of JOINT_NAMES")
    if np.any(model.dof_damping) or np.any(model.dof_armature) or np.any(model.dof_frictionloss):
        raise ValueError("the MuJoCo arm has joint damping, armature or friction the URDF does not")
    return model, mujoco.MjData(model), info


# The controllers the MuJoCo loop closes (docs/mujoco.md, "Scope"); vdc joined the project after it and
# runs with engine: drake only, refused in one line rather than run as another controller.
MUJOCO_CONTROLLERS = ("ipsmc", "power", "sign", "computed_torque", "impedance")


def mujoco_controllers(controllers, explicit: bool, where: str = "--controllers") -> list[str]:
    """``controllers`` on the MuJoCo engine: a named one it does not run is a ValueError naming it; from a
    default list (every controller) those it does not run are left out."""
    missing = [c for c in controllers if c not in MUJOCO_CONTROLLERS]
    if missing and explicit:
        raise ValueError(f"{where}: {missing[0]}: engine = mujoco runs {', '.join(MUJOCO_CONTROLLERS)}; "
                         f"run {missing[0]} with engine: drake")
    return [c for c in controllers if c in MUJOCO_CONTROLLERS]


def mujoco_scope(s):
    """None when the MuJoCo engine builds scenario ``s``, else (key, value, why) of the first part it
    does not (the rigid-arm family is built: ideal and ``lag`` actuators, f_dis in every form, the
    weld's force sensor and its filter, the task mixings of eq. 26; docs/mujoco.md, "Scope")."""
    p = s.plant
    refused = (
        ("plant.boom.model", p.boom.model, p.boom.model != "rigid",
         "engine = mujoco builds the rigid arm only: the flexible boom runs with engine: drake"),
        ("place.enabled", s.place.enabled, s.place.enabled,
         "engine = mujoco builds no contact: the place task runs with engine: drake"),
        ("plant.actuators.model", getattr(p.actuators, "model", None), getattr(p.actuators, "model", None) == "hydraulic",
         "engine = mujoco has no hydraulic drives yet: run it with engine: drake"),
        ("plant.sensors", "noise or delay", p.sensors.enabled,
         "engine = mujoco has exact sensors only: sensor noise and delay run with engine: drake"),
        ("controller_model.boom.compensation", s.controller_model.boom.compensation,
         s.controller_model.boom.compensation != "none",
         "engine = mujoco builds no sag compensation: it runs with engine: drake"),
        ("plant.inclinometer.enabled", p.inclinometer.enabled, p.inclinometer.enabled,
         "engine = mujoco builds no tip inclinometer: it runs with engine: drake"),
        ("force.mixing", s.force.mixing, s.force.mixing not in ("task", "task_additive"),
         "engine = mujoco builds the task-space mixings only: the joint mixings run with engine: drake"),
        ("reference_timing", s.reference_timing, s.reference_timing != "same_instant",
         "engine = mujoco builds the same-instant timing only: the late one runs with engine: drake"),
    )
    for key, value, bad, why in refused:
        if bad:
            return key, value, why
    return None
