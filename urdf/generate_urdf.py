"""Writes heavy_long_arm.urdf from Table 1 and the mass budget below.

Run ``python urdf/generate_urdf.py`` after changing anything here; a test checks that
the committed URDF equals this script's output.  Every body is described as boxes at
the home configuration in base coordinates (easy to read against the machine), then
converted into its DH link frame, so the link frames are exactly Table 1's frames.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from heavyarm.systems.kinematics import (  # noqa: E402
    A6, DH_TABLE, JOINT_NAMES, Q_HOME, Q_LOWER, Q_UPPER, dh_chain, dh_link_transform, tool_offset)

G = 9.81
PAYLOAD_WEIGHT = 4000.0                     # N, section 4
STEEL = 7850.0                              # kg/m^3

# Box-section booms: mass = steel density * wall area * length (walls in m).
def tube_mass(width, wall, length):
    return STEEL * 4 * width * wall * length


# The three square tubes of the boom, (outer width, wall) [m]; the flexible boom's springs are sized
# from their second moments of area (diagrams/recipe/boom.py).
SECTIONS = {"base": (0.7, 0.012), "stage1": (0.6, 0.010), "stage2": (0.5, 0.008)}
BASE_BOOM_SPAN = (-1.0, 8.0)        # m, along the boom from the luff axis (base y at home); 8 m is its mouth
STAGE1_LENGTH = 7.5                 # m, from the stage-1 origin (q4) to its mouth
STAGE2_LENGTH = 8.0                 # m, ending at the flange (q4 + q5)
BOOM_X = 2.296                      # m, base x of the boom's centreline at home (slew axis offset)

# name: (list of (comment, size xyz [m], centre at home in base coords [m], mass [kg]), joint row)
BODIES = {
    "lift_carriage": [
        ("lift carriage on the column guides, with its hydraulic cylinder head", (0.7, 1.4, 1.2), (1.75, 0.0, 0.0), 2500.0)],
    "luff_head": [
        ("luffing yoke turning about base x at the luff axis", (0.5, 1.0, 1.0), (2.296, 0.0, 0.0), 800.0)],
    "slew_head": [
        ("slewing turntable", (0.9, 0.9, 0.6), (2.296, 0.0, 0.0), 600.0),
        ("base boom 700x700 mm, 12 mm walls, 9 m (y = -1 .. 8 m at home)", (0.7, 9.0, 0.7), (2.296, 3.5, 0.0),
         tube_mass(*SECTIONS["base"], BASE_BOOM_SPAN[1] - BASE_BOOM_SPAN[0]))],
    "boom_stage1": [
        ("telescope stage 1, 600x600 mm, 10 mm walls, 7.5 m, starts at the stage origin", (0.6, 7.5, 0.6),
         (2.296, 0.42 + 3.75, 0.0), tube_mass(*SECTIONS["stage1"], STAGE1_LENGTH))],
    "boom_stage2": [
        ("telescope stage 2, 500x500 mm, 8 mm walls, 8 m, ends at the flange", (0.5, 8.0, 0.5),
         (2.265, Q_HOME[3] + Q_HOME[4] - 4.0, 0.0), tube_mass(*SECTIONS["stage2"], STAGE2_LENGTH))],
    "wrist": [
        ("wrist arm from the flange to the tool (a6 = 1.308 m)", (0.35, 1.6, 0.35),
         (2.265, Q_HOME[3] + Q_HOME[4] + A6 / 2, 0.0), 200.0),
        ("gripper plate under the tool frame", (1.2, 1.2, 0.1), (2.265, Q_HOME[3] + Q_HOME[4] + A6, -0.05), 60.0)],
}
LINKS = list(BODIES)
PAYLOAD = ("payload: 4000 N of goods, a 1.0 x 1.0 x 0.8 m box hanging under the gripper plate",
           (1.0, 1.0, 0.8), (0.0, 0.0, -0.5), PAYLOAD_WEIGHT / G)

# Effort limits [N or N m]: worst static holding force in range with the payload, plus margin
# for acceleration (the test checks the static loads against these with the plant).
EFFORT = (150e3, 900e3, 120e3, 30e3, 20e3, 5e3)
VELOCITY = (0.3, 0.1, 0.2, 1.5, 1.5, 0.3)
COLORS = {"base": "0.35 0.35 0.38 1", "lift_carriage": "0.95 0.65 0.1 1", "luff_head": "0.95 0.65 0.1 1",
          "slew_head": "0.95 0.65 0.1 1", "boom_stage1": "0.85 0.85 0.85 1", "boom_stage2": "0.7 0.7 0.72 1",
          "wrist": "0.2 0.2 0.25 1", "payload": "0.6 0.45 0.25 1"}


def rpy(R):
    from pydrake.math import RollPitchYaw, RotationMatrix
    return RollPitchYaw(RotationMatrix(R)).vector()


def box_inertia(m, size):
    x, y, z = size
    return np.diag([m * (y * y + z * z), m * (x * x + z * z), m * (x * x + y * y)]) / 12.0


def f(v):
    return " ".join(f"{float(x):.17g}" if abs(x) > 1e-12 else "0" for x in v)


def combine(parts, X_BL):
    """Mass, COM and inertia about the COM (link axes) of boxes given in base coordinates at home."""
    R, p = X_BL[:3, :3], X_BL[:3, 3]
    m_tot = sum(m for *_, m in parts)
    coms = [R.T @ (np.asarray(c) - p) for _, _, c, _ in parts]
    com = sum(m * c for (*_, m), c in zip(parts, coms)) / m_tot
    I = np.zeros((3, 3))
    for (_, size, _, m), c in zip(parts, coms):
        r = c - com
        I += R.T @ box_inertia(m, size) @ R + m * (r @ r * np.eye(3) - np.outer(r, r))
    return m_tot, com, I, coms


def link_xml(name, parts, X_BL, comments=()):
    m, com, I, coms = combine(parts, X_BL)
    I = np.where(np.abs(I) < 1e-9 * np.abs(I).max(), 0.0, I)
    R = X_BL[:3, :3]
    lines = [f'  <link name="{name}">']
    for (text, size, _, mm), c in zip(parts, coms):
        lines.append(f"    <!-- {text}: {mm:.1f} kg -->")
    lines += [
        "    <inertial>",
        f'      <origin xyz="{f(com)}" rpy="0 0 0"/>',
        f'      <mass value="{m:.6g}"/>',
        f'      <inertia ixx="{I[0,0]:.6g}" ixy="{I[0,1]:.6g}" ixz="{I[0,2]:.6g}" '
        f'iyy="{I[1,1]:.6g}" iyz="{I[1,2]:.6g}" izz="{I[2,2]:.6g}"/>',
        "    </inertial>"]
    for (_, size, _, _), c in zip(parts, coms):
        lines += [
            "    <visual>",
            f'      <origin xyz="{f(c)}" rpy="{f(rpy(R.T))}"/>',
            f'      <geometry><box size="{f(size)}"/></geometry>',
            f'      <material name="{name}_paint"><color rgba="{COLORS[name]}"/></material>',
            "    </visual>"]
    lines.append("  </link>")
    return lines


# The flexible variant (heavy_long_arm_flexible.urdf): the same arm with the boom's bending lumped
# into four passive hinges, each a pair of joints turning about the luff axis (vertical bending) and
# the slew axis (horizontal bending), so each bends in the plane its actuator moves the boom in.  The
# springs and dampers are Drake force elements added at build time (diagrams/recipe/boom.py sizes
# them from SECTIONS); at zero bending every frame is where the rigid arm has it.
# name: (link the hinge is fixed in, child link, hinge position along the boom at home [m], what bends)
BEND_HINGES = (
    ("bend1", "slew_head", "base_boom_mid", 2.0, "base boom 0 .. 4 m, hinge at its middle"),
    ("bend2", "base_boom_mid", "base_boom_tip", 6.0, "base boom 4 .. 8 m, hinge at its middle"),
    ("bend3", "base_boom_tip", "stage1_carrier", BASE_BOOM_SPAN[1],
     "stage 1 beyond the base boom's mouth, hinge at the mouth"),
    ("bend4", "boom_stage1", "stage2_carrier", Q_HOME[3] + STAGE1_LENGTH,
     "stage 2 beyond stage 1's mouth, hinge at the mouth (moves with q4)"),
)
BEND_AXES = (("vertical", (1.0, 0.0, 0.0)), ("horizontal", (0.0, 0.0, 1.0)))   # base axes at home
BASE_BOOM_SPLIT = (2.0, 6.0)        # m: base boom pieces -1 .. 2 (slew_head), 2 .. 6, 6 .. 8
COLORS.update(base_boom_mid=COLORS["slew_head"], base_boom_tip=COLORS["slew_head"])


def base_boom_piece(y0, y1):
    return (f"base boom 700x700 mm, 12 mm walls, y = {y0:g} .. {y1:g} m at home", (0.7, y1 - y0, 0.7),
            (BOOM_X, (y0 + y1) / 2, 0.0), tube_mass(*SECTIONS["base"], y1 - y0))


def flexible_bodies():
    """BODIES with the base boom cut at the two base hinges (the same total mass and centre)."""
    (y0, y3), (y1, y2) = BASE_BOOM_SPAN, BASE_BOOM_SPLIT
    bodies = dict(BODIES)
    bodies["slew_head"] = [BODIES["slew_head"][0], base_boom_piece(y0, y1)]
    bodies["base_boom_mid"] = [base_boom_piece(y1, y2)]
    bodies["base_boom_tip"] = [base_boom_piece(y2, y3)]
    return bodies


def joint_xml(name, kind, parent, child, X, comment, axis=(0, 0, 1)):
    return [f'  <joint name="{name}" type="{kind}">', f"    <!-- {comment} -->",
            f'    <parent link="{parent}"/>', f'    <child link="{child}"/>',
            f'    <origin xyz="{f(X[:3, 3])}" rpy="{f(rpy(X[:3, :3]))}"/>',
            f'    <axis xyz="{f(axis)}"/>']


def hinge_xml(hinge, X_parent, X_host, bodies):
    """A bending hinge after its host link: two passive joints and the links they carry.

    ``X_parent``: the parent link's pose at home; ``X_host``: the DH frame the hinge is fixed in (its
    orientation is the hinge frames').  Returns (lines, child pose at home).
    """
    name, parent, child, y, what = hinge
    X_h = X_host.copy()
    X_h[:3, 3] = (BOOM_X, y, 0.0)
    out = []
    for k, (plane, axis) in enumerate(BEND_AXES):
        link = f"{name}_link" if k == 0 else child
        X = np.linalg.inv(X_parent) @ X_h
        out += joint_xml(f"{name}_{plane}", "continuous", parent, link, X,
                         f"passive {plane} bending: {what}", X_h[:3, :3].T @ np.asarray(axis))
        out.append("  </joint>")
        out += link_xml(link, bodies[link], X_h) if link in bodies else [f'  <link name="{link}"/>']
        parent, X_parent = link, X_h
    return out, X_h


def main(path=Path(__file__).with_name("heavy_long_arm.urdf"), flexible: bool = False):
    frames = dh_chain(Q_HOME)
    out = ['<?xml version="1.0"?>',
           "<!-- Generated by urdf/generate_urdf.py from Table 1 of the paper; edit the script, not this file.",
           "     Link frames are the modified-DH frames {1}..{6} (ERRATA K1), so the plant's joint positions",
           "     are the paper's q.  SI units.  Masses: the paper gives none; steel box-section booms",
           "     (7850 kg/m^3, walls 8-12 mm) sized for a 4000 N payload at 21 m reach, a 2.5 t lift",
           "     carriage and a 0.8 t luffing yoke, about 9.3 t moving in all. -->",
           '<robot name="heavy_long_arm">']
    if flexible:
        out += ["  <!-- The flexible boom: four passive bending hinges (bend1..bend4, a vertical and a horizontal",
                "       joint each); their springs and dampers are added by heavyarm.diagrams.recipe.boom.",
                "       At zero bending every frame is the rigid arm's. -->"]
    out += ['  <link name="base">',
            "    <!-- the column and its foot, welded to the world at the DH base frame -->",
            "    <inertial><origin xyz=\"0.6 0 -1.5\"/><mass value=\"8000\"/>"
            "<inertia ixx=\"1e4\" ixy=\"0\" ixz=\"0\" iyy=\"1e4\" iyz=\"0\" izz=\"1e4\"/></inertial>"]
    for size, c in (((1.2, 1.4, 4.4), (0.6, 0.0, -1.2)), ((4.0, 4.0, 0.2), (1.2, 0.0, -3.5))):
        out += ["    <visual>", f'      <origin xyz="{f(c)}" rpy="0 0 0"/>',
                f'      <geometry><box size="{f(size)}"/></geometry>',
                f'      <material name="base_paint"><color rgba="{COLORS["base"]}"/></material>', "    </visual>"]
    out.append("  </link>")
    bodies = flexible_bodies() if flexible else BODIES
    parent, X_parent = "base", np.eye(4)
    for i, name in enumerate(LINKS):
        alpha, a, d, theta = DH_TABLE[i]
        prismatic = d is None
        # RotX(alpha) TransX(a) RotZ(theta) TransZ(d): the constant part is the joint origin,
        # the variable part is the motion along/about the joint's z axis.
        X = dh_link_transform(alpha, a, 0.0 if prismatic else d, theta if prismatic else 0.0)
        # from the link the joint hangs on (a hinge's carrier in the flexible arm: the same frame at home)
        X = np.linalg.inv(X_parent) @ (frames[i - 1] if i else np.eye(4)) @ X if flexible else X
        out += link_xml(name, bodies[name], frames[i])
        kind = "prismatic" if prismatic else "revolute"
        lo, hi = Q_LOWER[i], Q_UPPER[i]
        out += joint_xml(JOINT_NAMES[i], kind, parent, name, X,
                         f"Table 1 row {i + 1}: alpha = {np.degrees(alpha):g} deg, a = {a:g} m, "
                         + (f"d = q{i + 1}, theta = {np.degrees(theta):g} deg" if prismatic
                            else f"d = {d:g} m, theta = q{i + 1}"))
        out += [f'    <limit lower="{lo:.17g}" upper="{hi:.17g}" effort="{EFFORT[i]:g}" velocity="{VELOCITY[i]:g}"/>',
                "  </joint>",
                f'  <transmission name="{JOINT_NAMES[i]}_drive"><type>transmission_interface/SimpleTransmission</type>'
                f'<joint name="{JOINT_NAMES[i]}"><hardwareInterface>EffortJointInterface</hardwareInterface></joint>'
                f'<actuator name="{JOINT_NAMES[i]}_actuator"/></transmission>']
        parent, X_parent = name, frames[i]
        for hinge in BEND_HINGES if flexible else ():
            if hinge[1] == parent:
                lines, X_parent = hinge_xml(hinge, X_parent, frames[i], bodies)
                out += lines
                parent = hinge[2]
    T6T = tool_offset()
    out += ['  <frame name="flange" link="wrist" xyz="0 0 0" rpy="0 0 0"/>',
            f'  <frame name="tool" link="wrist" xyz="{f(T6T[:3, 3])}" rpy="{f(rpy(T6T[:3, :3]))}"/>']
    text, size, com, m = PAYLOAD
    I = box_inertia(m, size)
    out += ['  <link name="payload">', f"    <!-- {text}: {m:.3f} kg -->",
            f'    <inertial><origin xyz="{f(com)}" rpy="0 0 0"/><mass value="{m:.9g}"/>'
            f'<inertia ixx="{I[0,0]:.6g}" ixy="0" ixz="0" iyy="{I[1,1]:.6g}" iyz="0" izz="{I[2,2]:.6g}"/></inertial>',
            "    <visual>", f'      <origin xyz="{f(com)}" rpy="0 0 0"/>',
            f'      <geometry><box size="{f(size)}"/></geometry>',
            f'      <material name="payload_paint"><color rgba="{COLORS["payload"]}"/></material>', "    </visual>",
            "  </link>",
            '  <joint name="payload_weld" type="fixed">',
            "    <!-- its reaction force is the measured end-effector force F_e -->",
            '    <parent link="wrist"/>', '    <child link="payload"/>',
            f'    <origin xyz="{f(T6T[:3, 3])}" rpy="{f(rpy(T6T[:3, :3]))}"/>', "  </joint>",
            "</robot>", ""]
    text = "\n".join(out)
    if path is not None:
        Path(path).write_text(text)
    return text


FLEXIBLE_URDF = Path(__file__).with_name("heavy_long_arm_flexible.urdf")

if __name__ == "__main__":
    main()
    main(FLEXIBLE_URDF, flexible=True)
