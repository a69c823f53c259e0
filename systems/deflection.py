"""The flexible boom's static deflection (issue 26): where the tool sags to, from the joints and the load.

The same lumped boom the simulated plant has (``diagrams/recipe/boom.py``, docs/flexible_boom.md): four
hinges in the boom (bend1, bend2 in the base boom at s = 2, 6 m; bend3 at its mouth; bend4 at stage 1's
mouth, moving with q4), each a vertical joint (about the luff axis) and a horizontal one (about the slew
axis), with the stiffness of the tube it stands for; the bodies' masses and centres are the URDF's
(``urdf/generate_urdf.py``, the flexible arm's ``flexible_bodies``), and the payload is the *believed*
one.  Plain numpy, SI units; ``boom.py`` sizes the plant's springs with ``hinge_stiffness`` below.

The statics, for small bending (gravity's own stiffness on the hinges is under 6e-5 of the springs':
docs/flexible_boom.md), each hinge i at the point p_i with the axis a_i of the rigid arm at q:

    tau_i = sum_{j outboard of i} a_i . ((c_j - p_i) x m_j g)          the weight's moment about the hinge
    theta_i = tau_i / k_i(q4, q5)                                       the spring's angle, k theta = tau
    d_tool = sum_i theta_i  a_i x (p_tool - p_i)                        the tool's displacement
    phi = sum_i theta_i a_i                                             the last stage's rotation

and tau is linear in the payload m: d(q, m) = d_0(q) + m d_1(q) (``deflection_terms``), which is what
lets an inclinometer's pitch give the load (``systems.inclinometer``).  Under gravity alone the
horizontal hinges carry nothing (their axis is vertical).
"""
from __future__ import annotations

import numpy as np

from heavyarm.systems.geometry import A6, Q_HOME
from heavyarm.systems.kinematics import dh_chain, forward_kinematics, geometric_jacobian
from heavyarm.urdf.generate_urdf import (BASE_BOOM_SPAN, BEND_AXES, BEND_HINGES, BOOM_X, LINKS, PAYLOAD, SECTIONS,
                                         STAGE1_LENGTH, flexible_bodies)

G = 9.81
YOUNGS_MODULUS = 210e9      # Pa, structural steel (plant.boom.youngs_modulus's default)
BASE_HALVES = ((0.0, 4.0), (4.0, BASE_BOOM_SPAN[1]))  # m: what bend1 and bend2 stand for (hinges at the middles)
MIN_EXPOSED = 0.1       # m: a stage hinge is never stiffer than a 0.1 m stub (docs/flexible_boom.md)
HINGES = tuple(h[0] for h in BEND_HINGES)
# the body each link of the flexible arm is rigid with (its DH frame: LINKS order), and what each hinge carries
_FRAME_OF = {**{name: i for i, name in enumerate(LINKS)}, "base_boom_mid": 2, "base_boom_tip": 2}
_OUTBOARD = {"bend1": ("base_boom_mid", "base_boom_tip", "boom_stage1", "boom_stage2", "wrist", "payload"),
             "bend2": ("base_boom_tip", "boom_stage1", "boom_stage2", "wrist", "payload"),
             "bend3": ("boom_stage1", "boom_stage2", "wrist", "payload"),
             "bend4": ("boom_stage2", "wrist", "payload")}
SENSOR_LINK = "boom_stage2"     # the inclinometer's stage (systems.inclinometer): the boom's last


def second_moment(width: float, wall: float) -> float:
    """Second moment of area [m^4] of a square tube of outer ``width`` and ``wall`` [m] (either axis)."""
    return (width ** 4 - (width - 2 * wall) ** 4) / 12.0


def hinge_stiffness(q, youngs_modulus: float = YOUNGS_MODULUS) -> dict:
    """{hinge: k [N m / rad]} of every bending hinge with the telescope at ``q`` (the same in both planes:
    the tubes are square).  bend1, bend2: E I / l of their base-boom half (Hencky's bar chain); bend3,
    bend4: k = 3 E I r^2 / (d^3 - (d - l)^3), the exposed piece's Euler-Bernoulli share of the deflection
    at the tool under a load there (d the lever from its root to the tool, r the hinge's, l its length)."""
    EI = {name: youngs_modulus * second_moment(*section) for name, section in SECTIONS.items()}
    k = {name: EI["base"] / (b - a) for name, (a, b) in zip(HINGES[:2], BASE_HALVES)}
    mouth0, mouth1, tool = BASE_BOOM_SPAN[1], q[3] + STAGE1_LENGTH, q[3] + q[4] + A6
    # retracted, stage 1's mouth (bend4) is inside the base boom and stage 2 comes out at the base boom's
    # mouth: the hinge is 0.08 m behind its piece
    for name, section, at, a, b in (("bend3", "stage1", mouth0, mouth0, max(mouth0, mouth1)),
                                    ("bend4", "stage2", mouth1, max(mouth0, mouth1), q[3] + q[4])):
        d, l = tool - a, max(b - a, MIN_EXPOSED)
        k[name] = 3 * EI[section] * (tool - at) ** 2 / (d ** 3 - (d - l) ** 3)
    return k


def _local(frames_home, i, point):
    """A point given in base coordinates at home, in DH frame {i+1}."""
    T = np.linalg.inv(frames_home[i])
    return T[:3, :3] @ np.asarray(point, float) + T[:3, 3]


def _build_layout():
    """The arm's masses and the hinges in their links' frames (from the URDF's numbers, once)."""
    home = dh_chain(Q_HOME, "tool")
    bodies = flexible_bodies()
    masses = {}
    for name in _FRAME_OF:
        parts = bodies[name]
        m = sum(p[3] for p in parts)
        c = sum(p[3] * np.asarray(p[2], float) for p in parts) / m
        masses[name] = (_FRAME_OF[name], m, _local(home, _FRAME_OF[name], c))
    payload_com = np.asarray(PAYLOAD[2], float)       # in the tool frame (the payload weld)
    hinges = {}
    for name, host, _, y, _ in BEND_HINGES:
        i = _FRAME_OF[host]
        axes = [home[i][:3, :3].T @ np.asarray(axis, float) for _, axis in BEND_AXES]
        hinges[name] = (i, _local(home, i, (BOOM_X, y, 0.0)), axes)
    return masses, payload_com, hinges


_MASSES, _PAYLOAD_COM, _HINGE_AT = _build_layout()
_BODIES = tuple(_MASSES) + ("payload",)
_BODY_FRAME = tuple(_MASSES[b][0] for b in _MASSES) + (6,)
_BODY_COM = tuple(_MASSES[b][2] for b in _MASSES) + (_PAYLOAD_COM,)
_MASS_ROWS = np.array([_MASSES[b][1] for b in _MASSES] + [1.0])
_CARRIED = np.array([[b in _OUTBOARD[h] for b in _BODIES] for h in HINGES], float)   # hinge x body


def hinge_frames(q, frames=None) -> dict:
    """{hinge: (point [m], (vertical axis, horizontal axis))} of the rigid arm at ``q``, base frame
    (``frames``: its ``dh_chain(q, "tool")`` when at hand)."""
    frames = dh_chain(q, "tool") if frames is None else frames
    return {h: (frames[i][:3, :3] @ p + frames[i][:3, 3], tuple(frames[i][:3, :3] @ a for a in axes))
            for h, (i, p, axes) in _HINGE_AT.items()}


def _centres(frames):
    """The bodies' centres of mass [m] (n, 3) at the rigid arm's DH ``frames``, in _BODIES order (the payload
    last)."""
    return np.array([frames[i][:3, :3] @ p + frames[i][:3, 3] for i, p in zip(_BODY_FRAME, _BODY_COM)])


def deflection_terms(q, youngs_modulus: float = YOUNGS_MODULUS, g: float = G, frames=None):
    """The static deflection at ``q`` in its two parts, the arm's own weight and a unit payload mass.

    Returns (theta_0, theta_1, d_0, d_1, phi_0, phi_1): hinge angles [rad] (8: bend1..bend4 x (vertical,
    horizontal), the plant's ``bending_joints`` order) and their part per kg of payload [rad/kg], the
    tool's displacement to first order in the angles [m] (3, base frame) and per kg, the last stage's
    rotation vector [rad] and per kg.  With the payload m: theta = theta_0 + m theta_1, and so on.
    ``frames``: the rigid arm's ``dh_chain(q, "tool")`` when at hand.
    """
    q = np.asarray(q, float)
    frames = dh_chain(q, "tool") if frames is None else frames
    centres = _centres(frames)
    k = hinge_stiffness(q, youngs_modulus)
    p_tool = frames[6][:3, 3]
    theta = np.zeros((2, 8))
    axes = np.zeros((8, 3))
    levers = np.zeros((8, 3))
    for n, (h, (p, pair)) in enumerate(hinge_frames(q, frames).items()):
        r = centres - p                                  # (n, 3): each body's centre from the hinge
        for j, a in enumerate(pair):
            # a . (r x m g) with g = (0, 0, -g): -m g (a x r)_z
            moment = -g * _MASS_ROWS * _CARRIED[n] * (a[0] * r[:, 1] - a[1] * r[:, 0])
            theta[0, 2 * n + j] = moment[:-1].sum() / k[h]
            theta[1, 2 * n + j] = moment[-1] / k[h]
            axes[2 * n + j], levers[2 * n + j] = a, _cross(a, p_tool - p)
    return theta[0], theta[1], theta[0] @ levers, theta[1] @ levers, theta[0] @ axes, theta[1] @ axes


def _cross(a, b) -> np.ndarray:
    """a x b of two 3-vectors (numpy's cross costs 40 us a call)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]])


def _rotate(axis, angle, v):
    """v turned by ``angle`` about the unit ``axis`` (Rodrigues)."""
    c, s = np.cos(angle), np.sin(angle)
    return v * c + _cross(axis, v) * s + axis * (axis @ v) * (1 - c)


def bent_point(q, theta, point, frames=None) -> np.ndarray:
    """Where ``point`` (base frame, carried by the last stage or beyond) goes when the hinges of the rigid arm
    at ``q`` turn by ``theta`` (8), the rotations composed exactly (outermost first); ``frames``: the rigid
    arm's ``dh_chain(q, "tool")`` when at hand."""
    frames = list(hinge_frames(q, frames).values())
    p = np.asarray(point, float)
    for n in range(len(frames) - 1, -1, -1):
        hinge, (vertical, horizontal) = frames[n]
        p = hinge + _rotate(vertical, theta[2 * n], _rotate(horizontal, theta[2 * n + 1], p - hinge))
    return p


def static_deflection(q, payload_mass: float, youngs_modulus: float = YOUNGS_MODULUS, g: float = G):
    """(hinge angles [rad] (8), the tool's displacement [m] (3), the last stage's rotation vector [rad] (3))
    of the boom at rest at ``q`` under its own weight and ``payload_mass`` [kg] at the tool."""
    t0, t1, d0, d1, f0, f1 = deflection_terms(q, youngs_modulus, g)
    return t0 + payload_mass * t1, d0 + payload_mass * d1, f0 + payload_mass * f1


def tool_point(q, payload_mass: float, youngs_modulus: float = YOUNGS_MODULUS) -> np.ndarray:
    """The tool point of the sagging boom at rest at ``q`` [m]: the rigid arm's (eq. 1 and the tool row) turned
    by the static hinge angles (``bent_point``; the first-order displacement of ``static_deflection`` misses
    the boom's shortening, 0.7 mm along it at full extension)."""
    theta = static_deflection(q, payload_mass, youngs_modulus)[0]
    return bent_point(q, theta, forward_kinematics(q, "tool")[:3, 3])


# the three moves of a correction (columns, joint space): the luff; the slew with the wrist turned back (theta_a =
# q3 + q6 kept); both telescope stages alike (the split sigma kept).  The lift is not moved.
MOVES = np.array([[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0],
                  [0.0, 0.0, 0.5], [0.0, 0.0, 0.5], [0.0, -1.0, 0.0]])


def corrected_joints(q, payload_mass: float, youngs_modulus: float = YOUNGS_MODULUS, iterations: int = 3):
    """The joints at which the sagging boom's tool is where the rigid arm's is at ``q``: solves
    p(q_c) + d(q_c, m) = p(q) (Newton on the rigid Jacobian; d varies slowly with q) for the luff, the
    slew and the telescope (both stages alike, so the split sigma stays), with the lift kept and the wrist
    turned back by the slew's change (theta_a = q3 + q6 kept).  Returns q_c (6)."""
    q = np.asarray(q, float)
    target = forward_kinematics(q, "tool")[:3, 3]
    q_c = q.copy()
    for _ in range(iterations):
        miss = target - tool_point(q_c, payload_mass, youngs_modulus)
        q_c = q_c + MOVES @ np.linalg.solve(geometric_jacobian(q_c, "tool")[:3] @ MOVES, miss)
    return q_c
