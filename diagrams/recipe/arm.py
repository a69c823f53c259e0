"""The model summary printed by ``heavyarm model``."""
from __future__ import annotations

import numpy as np

from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems.kinematics import (JOINT_IS_PRISMATIC, JOINT_NAMES, Q_HOME, Q_LOWER, Q_UPPER,
                                forward_kinematics)


def full_extension(q2: float = np.pi) -> np.ndarray:
    """Both telescope stages at the end of their stroke, the rest at home (q2 as given)."""
    q = Q_HOME.copy()
    q[1] = q2
    q[3], q[4] = Q_UPPER[3], Q_UPPER[4]
    return q


def holding_forces(plant, context, q) -> np.ndarray:
    """Static joint forces [N, N m] that hold the arm and payload still at q: -tau_g(q)."""
    plant.SetPositions(context, q)
    plant.SetVelocities(context, np.zeros(6))
    return -plant.CalcGravityGeneralizedForces(context)


def worst_holding_forces(plant, context) -> np.ndarray:
    """Largest |static holding force| per joint over the corners of the joint ranges (telescopes out)."""
    worst = np.zeros(6)
    for q1 in (Q_LOWER[0], Q_UPPER[0]):
        for q2 in (Q_LOWER[1], np.pi, Q_UPPER[1]):
            for q3 in (Q_LOWER[2], Q_HOME[2], Q_UPPER[2]):
                for q6 in (Q_LOWER[5], Q_UPPER[5]):
                    q = np.array([q1, q2, q3, Q_UPPER[3], Q_UPPER[4], q6])
                    worst = np.maximum(worst, np.abs(holding_forces(plant, context, q)))
    return worst


def effort_limits(plant) -> np.ndarray:
    """The actuators' effort limits [N, N m] in joint order (the URDF's, which Drake enforces)."""
    return np.array([plant.get_joint_actuator(i).effort_limit() for i in plant.GetJointActuatorIndices()])


def model_summary() -> str:
    """The text of ``heavyarm model``: joints, masses, effort limits, reach and holding forces."""
    plant = make_model_plant()
    ctx = plant.CreateDefaultContext()
    lines = ["heavy_long_arm: PRRPPR telescopic manipulator (Table 1), SI units", "",
             f"{'joint':<15}{'type':<11}{'home':>11}{'lower':>11}{'upper':>11}  unit"]
    for i, name in enumerate(JOINT_NAMES):
        k = 1.0 if JOINT_IS_PRISMATIC[i] else 180 / np.pi
        unit = "m" if JOINT_IS_PRISMATIC[i] else "deg"
        lines.append(f"{name:<15}{'prismatic' if JOINT_IS_PRISMATIC[i] else 'revolute':<11}"
                     f"{Q_HOME[i] * k:>11.5g}{Q_LOWER[i] * k:>11.5g}{Q_UPPER[i] * k:>11.5g}  {unit}")
    lines += ["", f"{'body':<15}{'mass [kg]':>11}"]
    moving = 0.0
    for name in ("lift_carriage", "luff_head", "slew_head", "boom_stage1", "boom_stage2", "wrist", "payload"):
        m = plant.GetBodyByName(name).default_mass()
        moving += m
        lines.append(f"{name:<15}{m:>11.1f}")
    lines.append(f"{'moving total':<15}{moving:>11.1f}   (payload weight {plant.GetBodyByName('payload').default_mass() * 9.81:.0f} N)")
    home = holding_forces(plant, ctx, Q_HOME)
    full = holding_forces(plant, ctx, full_extension())
    worst = worst_holding_forces(plant, ctx)
    limits = effort_limits(plant)
    lines += ["", "static holding force [N or N m]: at home, at full extension (q2 = 180 deg), worst in range",
              f"{'joint':<15}{'home':>12}{'full ext.':>12}{'worst':>12}{'limit':>12}{'worst/limit':>13}"]
    for i, name in enumerate(JOINT_NAMES):
        lines.append(f"{name:<15}{home[i]:>12.4g}{full[i]:>12.4g}{worst[i]:>12.4g}{limits[i]:>12.4g}"
                     f"{worst[i] / limits[i]:>12.1%}")
    tool_home = forward_kinematics(Q_HOME, "tool")[:3, 3]
    tool_full = forward_kinematics(full_extension(), "tool")[:3, 3]
    lines += ["", "reach envelope (tool point)",
              f"  home:            p = ({tool_home[0]:.3f}, {tool_home[1]:.3f}, {tool_home[2]:.3f}) m",
              f"  full extension:  p = ({tool_full[0]:.3f}, {tool_full[1]:.3f}, {tool_full[2]:.3f}) m",
              f"  q4 + q5 from {Q_HOME[3] + Q_HOME[4]:.5f} to {Q_UPPER[3] + Q_UPPER[4]:.5f} m"
              " (equal-increment split reaches 18.64715 m, ERRATA I3)",
              f"  height of the tool: {_height_range():s}"]
    return "\n".join(lines)


def _height_range() -> str:
    zs = []
    for q1 in (Q_LOWER[0], Q_UPPER[0]):
        for q2 in (Q_LOWER[1], Q_UPPER[1]):
            for q45 in ((Q_LOWER[3], Q_LOWER[4]), (Q_UPPER[3], Q_UPPER[4])):
                q = np.array([q1, q2, Q_HOME[2], q45[0], q45[1], Q_HOME[5]])
                zs.append(forward_kinematics(q, "tool")[2, 3])
    return f"{min(zs):.3f} m to {max(zs):.3f} m (lift stroke and +-5 deg of luff)"
