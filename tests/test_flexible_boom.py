"""The flexible boom against Euler-Bernoulli beam estimates derived here, independently of boom.py.

The estimates take the boom as a continuous stepped cantilever clamped at the luff axis: the three
square tubes of the mass budget at their places along the boom for the given extension (700x700x12
base boom -1 .. 8 m, 600x600x10 stage 1 q4 .. q4 + 7.5 m, 500x500x8 stage 2 up to the flange at
q4 + q5), each point's bending carried by the outermost tube there (the inner tube rides on slide
pads in the overlap, it adds mass, not stiffness), the mass of every tube at its place, and the wrist,
gripper plate and payload as rigid bodies at the flange.  Second moments of area by the thin-walled
centreline formula I = 2/3 b^3 t (b the centreline width), not the model's exact outer-minus-inner one
(they agree to 0.1 %).  The model's numbers come from the Drake plant: its static equilibrium and its
linearisation (``boom.bending_modes``).  ``python tests/test_flexible_boom.py`` prints the table of
docs/flexible_boom.md.
"""
import sys

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid, trapezoid

from conftest import ROOT
from heavyarm.diagrams.recipe.machine import make_flexible_plant
from heavyarm.systems.kinematics import A6, JOINT_NAMES, Q_HOME, Q_LOWER, Q_UPPER

G = 9.81
E = 210e9
STEEL = 7850.0
PAYLOAD = 4000.0 / G
# Rigid bodies beyond the flange: mass [kg], lever along the boom and height from the flange [m], and
# box sizes across / along / up the boom [m] (the mass budget's wrist arm, gripper plate and payload).
TIP = ((200.0, A6 / 2, 0.0, (0.35, 1.6, 0.35)), (60.0, A6, -0.05, (1.2, 1.2, 0.1)),
       (PAYLOAD, A6, -0.5, (1.0, 1.0, 0.8)))
SAG_TOL = 0.15            # the lumped hinges against the continuous beam (the brief's 15 %)
FREQ_TOL = 0.15
EXTENSIONS = {"retracted": 0.0, "half": 0.5, "full": 1.0}


def telescope(e):
    q = Q_HOME.copy()
    q[3:5] = Q_LOWER[3:5] + e * (Q_UPPER[3:5] - Q_LOWER[3:5])
    return q


def tubes(q):
    """(start, end [m from the luff axis], width, wall [m]) of the three tubes at q."""
    return ((-1.0, 8.0, 0.7, 0.012), (q[3], q[3] + 7.5, 0.6, 0.010), (q[3] + q[4] - 8.0, q[3] + q[4], 0.5, 0.008))


def beam(q, tip=TIP, n=20001):
    """The cantilever under its own weight and the tip bodies: s, EI(s), mu(s), w(s), w'(s), M(s)."""
    L = q[3] + q[4]
    s = np.linspace(0.0, L, n)
    mu, EI, width = np.zeros(n), np.zeros(n), np.zeros(n)
    for a, b, w, t in tubes(q):
        inside = (s >= a) & (s <= b)
        mu[inside] += STEEL * 4 * w * t
        outer = inside & (w > width)
        EI[outer], width[outer] = E * 2 / 3 * (w - t) ** 3 * t, w
    # M(s) = g [ int_s^L mu(u) (u - s) du + sum m (L + e - s) ]
    m_out = trapezoid(mu, s) - cumulative_trapezoid(mu, s, initial=0.0)          # mass beyond s
    first = trapezoid(mu * s, s) - cumulative_trapezoid(mu * s, s, initial=0.0)  # its moment about 0
    M = G * (first - s * m_out + sum(m * (L + e - s) for m, e, _, _ in tip))
    slope = cumulative_trapezoid(M / EI, s, initial=0.0)
    w = cumulative_trapezoid(slope, s, initial=0.0)
    return s, EI, mu, w, slope, M


def sag_estimate(q, tip=TIP):
    """Static sag of the tool point [m] (down positive): flange deflection plus the slope times a6."""
    *_, w, slope, _ = beam(q, tip)
    return w[-1] + slope[-1] * A6


def rayleigh_frequency(q, plane):
    """Rayleigh's quotient with the static deflection shape [Hz]: 2U = int M^2 / EI, the kinetic
    energy of the tubes and of the tip bodies (translation of their centres and rotation)."""
    s, EI, mu, w, slope, M = beam(q)
    phi = slope[-1]
    kinetic = trapezoid(mu * w ** 2, s)
    for m, e, h, (bx, by, bz) in TIP:
        if plane == "vertical":   # about the luff axis: the centre moves up by w + e phi and along by h phi
            kinetic += m * ((w[-1] + e * phi) ** 2 + (h * phi) ** 2) + m * (by ** 2 + bz ** 2) / 12 * phi ** 2
        else:                     # about the slew axis: sideways by w + e phi
            kinetic += m * (w[-1] + e * phi) ** 2 + m * (bx ** 2 + by ** 2) / 12 * phi ** 2
    return np.sqrt(trapezoid(M ** 2 / EI, s) / kinetic) / (2 * np.pi)


# --- the model --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def flexible():
    from heavyarm.diagrams.recipe.boom import BoomConfig
    _, plant, _ = make_flexible_plant(time_step=0.0, boom=BoomConfig())
    return plant


def model_sag(plant, q, boom=None):
    """The tool's drop [m] from zero bending to the static equilibrium, actuated joints at q."""
    from heavyarm.diagrams.recipe import boom as B
    ctx = plant.CreateDefaultContext()
    if boom is not None:
        B.size_springs(plant, ctx, q, boom)
    B.set_static_equilibrium(plant, ctx, q)
    tool = plant.GetFrameByName("tool")
    bent = tool.CalcPoseInWorld(ctx).translation()
    plant.SetPositions(ctx, B.actuated_state_selector(plant)[:6, :plant.num_positions()].T @ q)
    straight = tool.CalcPoseInWorld(ctx).translation()
    return straight - bent


def model_modes(plant, q):
    from heavyarm.diagrams.recipe import boom as B
    ctx = plant.CreateDefaultContext()
    B.size_springs(plant, ctx, q, B.BoomConfig())
    modes = B.bending_modes(plant, q, ctx)
    return {plane: next(m for m in modes if m.plane == plane) for plane in ("vertical", "horizontal")}


@pytest.mark.parametrize("name", ["half", "full"])
def test_sag_matches_the_cantilever(flexible, name):
    """Retracted, the model sags 18 % less than the beam (docs/flexible_boom.md: the inner stages,
    rigid bodies clamped at the mouth hinges, hang back into the base boom); from half stroke on the
    overlaps are short and it agrees."""
    from heavyarm.diagrams.recipe.boom import BoomConfig
    q = telescope(EXTENSIONS[name])
    drop = model_sag(flexible, q, BoomConfig())
    estimate = sag_estimate(q)
    assert abs(drop[2] - estimate) < SAG_TOL * estimate
    assert abs(drop[0]) < 1e-3 * drop[2]       # gravity bends it in the vertical plane only
    # the payload is in it: without it the estimate is 24 % (full) lower, outside the tolerance
    assert abs(drop[2] - sag_estimate(q, TIP[:2])) > SAG_TOL * sag_estimate(q, TIP[:2])


@pytest.mark.parametrize("name", EXTENSIONS)
def test_first_bending_frequencies_match_rayleigh(flexible, name):
    q = telescope(EXTENSIONS[name])
    modes = model_modes(flexible, q)
    for plane, mode in modes.items():
        estimate = rayleigh_frequency(q, plane)
        assert abs(mode.frequency - estimate) < FREQ_TOL * estimate, (plane, mode.frequency, estimate)
        assert abs(mode.damping_ratio - 0.02) < 1e-3                  # the configured 2 %


def test_second_moments_are_the_thin_walled_tubes():
    from heavyarm.diagrams.recipe.boom import second_moment
    for b, t, by_hand in ((0.7, 0.012, 2.6061e-3), (0.6, 0.010, 1.3696e-3), (0.5, 0.008, 6.3533e-4)):
        assert abs(second_moment(b, t) - by_hand) < 1e-3 * by_hand                # (b^4 - (b - 2t)^4) / 12
        assert abs(second_moment(b, t) - 2 / 3 * (b - t) ** 3 * t) < 1e-3 * by_hand  # centreline formula


def test_hinge_axes_are_the_luff_and_slew_axes_anywhere(flexible):
    """Horizontal bending turns about the slew axis, vertical bending about the axis across the boom
    normal to it (the luff axis at zero slew), however the arm is luffed and slewed: a spring on the
    boom's torsion axis, or one fixed before the slew joint, would fail here."""
    from heavyarm.diagrams.recipe import boom as B
    from heavyarm.systems.kinematics import dh_chain
    ctx = flexible.CreateDefaultContext()
    q = np.array([0.3, np.radians(182.0), np.radians(-85.0), 3.0, 12.0, np.radians(-90.0)])
    flexible.SetPositions(ctx, B.actuated_state_selector(flexible)[:6, :flexible.num_positions()].T @ q)
    frames = dh_chain(q)
    slew = frames[2][:3, 2]                            # z of DH frame {3} is the q3 axis
    boom = frames[3][:3, 2]                            # z of {4}: the telescope's axis
    across = np.cross(slew, boom)
    for joint in B.bending_joints(flexible):
        X = joint.frame_on_child().CalcPoseInWorld(ctx).rotation().matrix()
        axis = X @ joint.revolute_axis()
        expected = across if joint.name().endswith("vertical") else slew
        assert abs(abs(axis @ expected) - 1.0) < 1e-12, joint.name()
        assert abs(axis @ boom) < 1e-12


def test_zero_bending_is_the_rigid_arm(flexible):
    """The actuated positions are the paper's q: at zero bending flange and tool are equation (1)'s."""
    from conftest import random_joint_vectors

    from heavyarm.diagrams.recipe import boom as B
    from heavyarm.systems.kinematics import dh_chain
    S = B.actuated_state_selector(flexible)[:6, :flexible.num_positions()]
    ctx = flexible.CreateDefaultContext()
    assert np.allclose(S @ flexible.GetPositions(ctx), Q_HOME) and not flexible.GetPositions(ctx) @ (1 - S.sum(0))
    for q in random_joint_vectors(20, seed=3):
        flexible.SetPositions(ctx, S.T @ q)
        for name, X in (("flange", dh_chain(q)[-1]), ("tool", dh_chain(q, "tool")[-1])):
            assert np.allclose(flexible.GetFrameByName(name).CalcPoseInWorld(ctx).GetAsMatrix4(), X, atol=1e-9)


def test_the_plant_keeps_the_actuators_weld_and_sensor(flexible):
    from heavyarm.diagrams.recipe import boom as B
    from heavyarm.systems.sensors import ForceSensor
    assert [flexible.get_joint_actuator(i).joint().name() for i in flexible.GetJointActuatorIndices()] == list(JOINT_NAMES)
    ForceSensor(flexible)                       # checks the payload weld is at the tool frame
    for body in ("slew_head", "base_boom_mid", "base_boom_tip", "boom_stage1", "boom_stage2", "wrist"):
        assert flexible.GetVisualGeometriesForBody(flexible.GetBodyByName(body))   # each segment drawn
    assert B.num_extra_states(flexible) == 16 and flexible.num_multibody_states() == 28
    S = B.actuated_state_selector(flexible)
    x = np.arange(28.0)
    ctx = flexible.CreateDefaultContext()
    flexible.SetPositionsAndVelocities(ctx, x)
    for i, name in enumerate(JOINT_NAMES):
        joint = flexible.GetJointByName(name)
        assert (S @ x)[i] == joint.GetOnePosition(ctx) and (S @ x)[6 + i] == joint.GetOneVelocity(ctx)
    assert np.array_equal(B.actuated_force_scatter(flexible).T @ np.arange(14.0), (S @ x)[6:] - 14)


def test_measured_state_and_actuated_forces_in_a_diagram():
    """The two MatrixGains the recipe wires: the controllers' [q, v], and the joint forces that
    reach the actuated joints (a friction torque on q2 must not bend the boom)."""
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.primitives import ConstantVectorSource

    from heavyarm.diagrams.recipe import boom as B
    builder, plant, _ = make_flexible_plant(DiagramBuilder(), time_step=0.0)
    measured = B.add_measured_state(builder, plant)
    builder.ExportOutput(measured, "measured_state")
    tau = np.array([0.0, 1e4, 0.0, 0.0, 0.0, 0.0])
    builder.Connect(builder.AddSystem(ConstantVectorSource(tau)).get_output_port(), B.add_actuated_forces(builder, plant))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    q = telescope(0.5)
    B.set_static_equilibrium(plant, pc, q)
    plant.get_actuation_input_port().FixValue(pc, B.holding_actuation(plant, pc))
    assert np.allclose(diagram.GetOutputPort("measured_state").Eval(ctx), np.concatenate([q, np.zeros(6)]))
    generalized = plant.get_applied_generalized_force_input_port().Eval(pc)
    assert generalized[plant.GetJointByName("q2_luff").velocity_start()] == 1e4 and generalized.sum() == 1e4


def test_rigid_default_is_unchanged():
    from heavyarm.diagrams.recipe import boom as B
    from heavyarm.diagrams.recipe.machine import make_plant
    sys.path.insert(0, str(ROOT / "urdf"))
    import generate_urdf as gen
    assert (ROOT / "urdf" / "heavy_long_arm.urdf").read_text() == gen.main(path=None)
    assert (ROOT / "urdf" / "heavy_long_arm_flexible.urdf").read_text() == gen.main(path=None, flexible=True)
    for boom in (None, B.BoomConfig()):                                    # the default model is rigid
        plant = make_plant(time_step=0.0, boom=boom)[1]
        assert plant.num_positions() == 6 and plant.num_force_elements() == 1   # gravity only
        assert np.array_equal(B.actuated_state_selector(plant), np.eye(12))


def test_a_run_from_the_static_equilibrium_does_not_drop():
    """Discrete 1 ms SAP plant, held by the holding actuation: still to 0.1 mm over 1 s (from zero
    bending it drops by its sag, 16 cm here)."""
    from pydrake.systems.analysis import Simulator

    from heavyarm.diagrams.recipe import boom as B
    builder, plant, _ = make_flexible_plant(time_step=1e-3, boom=B.BoomConfig())
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    theta = B.set_static_equilibrium(plant, pc, telescope(1.0))
    assert np.all(theta[0::2] < 0) and np.all(np.abs(theta[1::2]) < 1e-4 * np.abs(theta[0::2]).max())
    plant.get_actuation_input_port().FixValue(pc, B.holding_actuation(plant, pc))
    tool = plant.GetFrameByName("tool")
    start = tool.CalcPoseInWorld(pc).translation()
    Simulator(diagram, ctx).AdvanceTo(1.0)
    assert np.linalg.norm(tool.CalcPoseInWorld(pc).translation() - start) < 1e-4


@pytest.mark.parametrize("sizing", [0.0, 1.0])
def test_the_discrete_plant_settles_back_to_the_equilibrium(sizing):
    """Released from half its static bending, retracted, the 1 ms SAP plant swings back towards the
    equilibrium and stays bounded, with the stiffest springs (sized retracted: the 0.1 m stub's
    220 Hz local mode) and the default ones."""
    from pydrake.systems.analysis import Simulator

    from heavyarm.diagrams.recipe import boom as B
    builder, plant, _ = make_flexible_plant(time_step=1e-3, boom=B.BoomConfig(sizing_extension=sizing))
    diagram = builder.Build()
    ctx = diagram.CreateDefaultContext()
    pc = plant.GetMyMutableContextFromRoot(ctx)
    theta = B.set_static_equilibrium(plant, pc, telescope(0.0))
    plant.get_actuation_input_port().FixValue(pc, B.holding_actuation(plant, pc))
    dofs = [j.position_start() for j in B.bending_joints(plant)][0::2]
    x = plant.GetPositions(pc)
    x[dofs] = 0.5 * theta[0::2]
    plant.SetPositions(pc, x)
    Simulator(diagram, ctx).AdvanceTo(1.0)     # 4 to 5 periods of the first mode, zeta = 2 to 6 %
    assert np.all(np.abs(plant.GetPositions(pc)[dofs] / theta[0::2] - 1) < 0.1)


def test_boom_config_loads_from_yaml():
    """The scenario's plant.boom section: typed YAML, unknown keys rejected."""
    from pydrake.common.yaml import yaml_load_typed

    from heavyarm.diagrams.recipe.boom import BoomConfig
    boom = yaml_load_typed(schema=BoomConfig, data="model: flexible\ndamping_ratio: 0.03\n")
    assert boom == BoomConfig(model="flexible", damping_ratio=0.03)
    with pytest.raises(RuntimeError, match="stiffness"):
        yaml_load_typed(schema=BoomConfig, data="stiffness: 1.0\n")


@pytest.mark.parametrize("key, value", [("model", "elastic"), ("damping_ratio", -0.01),
                                        ("damping_ratio", float("nan")), ("youngs_modulus", 0.0),
                                        ("sizing_extension", 1.5)])
def test_boom_config_rejects_bad_values(key, value):
    from dataclasses import replace

    from heavyarm.diagrams.recipe.boom import BoomConfig
    with pytest.raises(ValueError, match=rf"^plant\.boom\.{key} = .+: "):
        replace(BoomConfig(), **{key: value}).check("plant.boom")


def table():
    """The rows of docs/flexible_boom.md: the model with its springs sized at each extension, and with
    the default ones (sized at full extension), against the estimates."""
    from heavyarm.diagrams.recipe.boom import BoomConfig, bending_modes
    plant = make_flexible_plant(time_step=0.0, boom=BoomConfig())[1]
    lines = ["| extension (q4, q5 [m]) | quantity | estimate | model, sized there | ratio | model, default springs | ratio |",
             "|---|---|---|---|---|---|---|"]
    for name, e in EXTENSIONS.items():
        q = telescope(e)
        rows = [("tool sag [mm]", 1e3 * sag_estimate(q), 1e3 * model_sag(plant, q, BoomConfig())[2],
                 1e3 * model_sag(plant, q)[2])]
        default = bending_modes(plant, q)
        for plane, mode in model_modes(plant, q).items():
            rows.append((f"first {plane} bending [Hz]", rayleigh_frequency(q, plane), mode.frequency,
                         next(m for m in default if m.plane == plane).frequency))
        for i, (what, est, sized, dflt) in enumerate(rows):
            where = f"{name} ({q[3]:.2f}, {q[4]:.2f})" if i == 0 else ""
            fmt = ".1f" if "sag" in what else ".3f"
            lines.append(f"| {where} | {what} | {est:{fmt}} | {sized:{fmt}} | {sized / est:.3f} | {dflt:{fmt}} | "
                         f"{dflt / est:.3f} |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(table())
