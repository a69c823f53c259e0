"""The flexible boom against an Euler-Bernoulli beam derived here, independently of boom.py.

The reference takes the boom as a stepped Euler-Bernoulli cantilever clamped at the luff axis: the three
square tubes of the mass budget at their places along the boom for the given extension (700x700x12
base boom -1 .. 8 m, 600x600x10 stage 1 q4 .. q4 + 7.5 m, 500x500x8 stage 2 up to the flange at
q4 + q5), each point's bending carried by the outermost tube there (the inner tube rides on slide
pads in the overlap, it adds mass, not stiffness), the mass of every tube at its place, and the wrist,
gripper plate and payload as rigid bodies at the flange.  Second moments of area by the thin-walled
centreline formula I = 2/3 b^3 t (b the centreline width), not the model's exact outer-minus-inner one
(they agree to 0.1 %).  Two methods for it, checked against each other and against the textbook
uniform cantilever with a tip mass: a finite-element beam (cubic Hermite elements, consistent mass:
the static sag and the bending modes) and the direct integration of M / EI (the sag, and each piece's
share of it by the unit-load method).  The model's numbers come from the Drake plant: its static
equilibrium and its linearisation (``boom.bending_modes``).  ``python tests/test_flexible_boom.py``
prints the tables of docs/flexible_boom.md.
"""
import functools
import sys

import numpy as np
import pytest
from pydrake.multibody.tree import ForceElementIndex, RevoluteSpring
from scipy.integrate import cumulative_trapezoid, trapezoid
from scipy.linalg import eigh
from scipy.optimize import brentq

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
SAG_TOL = 0.15            # the lumped hinges against the continuous beam (the 15 %)
FREQ_TOL = 0.15
SPLIT_TOL = 0.20          # a piece's share of the sag under the boom's own weight (see the test)
EXTENSIONS = {"retracted": 0.0, "half": 0.5, "full": 1.0}
PLANES = ("vertical", "horizontal")


def telescope(e):
    q = Q_HOME.copy()
    q[3:5] = Q_LOWER[3:5] + e * (Q_UPPER[3:5] - Q_LOWER[3:5])
    return q


def tubes(q):
    """(start, end [m from the luff axis], width, wall [m]) of the three tubes at q."""
    return ((-1.0, 8.0, 0.7, 0.012), (q[3], q[3] + 7.5, 0.6, 0.010), (q[3] + q[4] - 8.0, q[3] + q[4], 0.5, 0.008))


def thin_wall_EI(width, wall):
    return E * 2 / 3 * (width - wall) ** 3 * wall


def stretches(q):
    """The stepped cantilever 0 .. L: (a, b, EI, mass per length) of every stretch between tube ends."""
    L = q[3] + q[4]
    cuts = sorted({0.0, L} | {c for a, b, _, _ in tubes(q) for c in (a, b) if 0.0 < c < L})
    out = []
    for a, b in zip(cuts[:-1], cuts[1:]):
        inside = [(w, t) for a0, b0, w, t in tubes(q) if a0 <= (a + b) / 2 <= b0]
        out.append((a, b, thin_wall_EI(*max(inside)), sum(STEEL * 4 * w * t for w, t in inside)))
    return out


def split_pieces(q):
    """What each hinge stands for: (a, b, EI) of the base boom's halves, of stage 1 out of the base
    boom and of stage 2 out of both (bend1 .. bend4); retracted, stage 1 has nothing out."""
    mouth = max(8.0, q[3] + 7.5)
    EIb, EI1, EI2 = thin_wall_EI(0.7, 0.012), thin_wall_EI(0.6, 0.010), thin_wall_EI(0.5, 0.008)
    return ((0.0, 4.0, EIb), (4.0, 8.0, EIb), (8.0, mouth, EI1), (mouth, q[3] + q[4], EI2))


def tip_bodies(plane, tip=TIP):
    """(mass, lever, height, rotary inertia about the bending axis) of the tip bodies in a plane:
    vertical bending turns them about the axis across the boom, horizontal about the vertical."""
    if plane == "vertical":
        return [(m, e, h, m * (by ** 2 + bz ** 2) / 12) for m, e, h, (bx, by, bz) in tip]
    return [(m, e, 0.0, m * (bx ** 2 + by ** 2) / 12) for m, e, h, (bx, by, bz) in tip]


def hermite_cantilever(beam, tip, h=0.5):
    """Finite-element cantilever clamped at s = 0: ``beam`` a list of (a, b, EI, mass per length)
    from 0 to L, cubic Hermite elements of at most ``h``, consistent mass, the ``tip`` bodies (mass,
    lever, height, rotary inertia) rigid on the last node (a body at lever e and height z moves by
    w + e phi across the beam and z phi along it).  Returns (deflection and slope of the end under
    gravity [m, rad], natural frequencies [Hz] ascending)."""
    x = [0.0]
    for a, b, _, _ in beam:
        x += list(np.linspace(a, b, max(1, int(np.ceil((b - a) / h))) + 1)[1:])
    x = np.array(x)
    n = 2 * len(x)
    K, M, F = np.zeros((n, n)), np.zeros((n, n)), np.zeros(n)
    for i in range(len(x) - 1):
        l, mid = x[i + 1] - x[i], (x[i] + x[i + 1]) / 2
        EI, mu = next((EI, mu) for a, b, EI, mu in beam if a <= mid <= b)
        dofs = slice(2 * i, 2 * i + 4)
        K[dofs, dofs] += EI / l ** 3 * np.array([[12, 6 * l, -12, 6 * l], [6 * l, 4 * l * l, -6 * l, 2 * l * l],
                                                 [-12, -6 * l, 12, -6 * l], [6 * l, 2 * l * l, -6 * l, 4 * l * l]])
        M[dofs, dofs] += mu * l / 420 * np.array([[156, 22 * l, 54, -13 * l], [22 * l, 4 * l * l, 13 * l, -3 * l * l],
                                                  [54, 13 * l, 156, -22 * l], [-13 * l, -3 * l * l, -22 * l, 4 * l * l]])
        F[dofs] += mu * G * l * np.array([0.5, l / 12, 0.5, -l / 12])
    for m, e, z, J in tip:
        M[-2:, -2:] += m * np.array([[1.0, e], [e, e * e + z * z]]) + np.diag([0.0, J])
        F[-2:] += m * G * np.array([1.0, e])
    K, M, F = K[2:, 2:], M[2:, 2:], F[2:]                     # clamped
    return np.linalg.solve(K, F)[-2:], np.sqrt(eigh(K, M, eigvals_only=True, subset_by_index=[0, 3])) / (2 * np.pi)


@functools.lru_cache(maxsize=None)
def beam_modes(e, plane):
    """The first two bending frequencies [Hz] of the stepped cantilever at extension e."""
    return hermite_cantilever(stretches(telescope(e)), tip_bodies(plane))[1][:2]


def beam(q, tip=TIP, n=20001):
    """The cantilever under its own weight and the tip bodies by direct integration: s, EI(s), w(s),
    w'(s), M(s)."""
    L = q[3] + q[4]
    s = np.linspace(0.0, L, n)
    mu, EI = np.zeros(n), np.zeros(n)
    for a, b, EI_ab, mu_ab in stretches(q):
        inside = (s >= a) & (s <= b)
        mu[inside], EI[inside] = mu_ab, EI_ab
    # M(s) = g [ int_s^L mu(u) (u - s) du + sum m (L + e - s) ]
    m_out = trapezoid(mu, s) - cumulative_trapezoid(mu, s, initial=0.0)          # mass beyond s
    first = trapezoid(mu * s, s) - cumulative_trapezoid(mu * s, s, initial=0.0)  # its moment about 0
    M = G * (first - s * m_out + sum(m * (L + e - s) for m, e, _, _ in tip))
    slope = cumulative_trapezoid(M / EI, s, initial=0.0)
    w = cumulative_trapezoid(slope, s, initial=0.0)
    return s, EI, w, slope, M


def sag_estimate(q, tip=TIP):
    """Static sag of the tool point [m] (down positive): flange deflection plus the slope times a6."""
    _, _, w, slope, _ = beam(q, tip)
    return w[-1] + slope[-1] * A6


def split_estimate(q):
    """Each piece's share of the tool's sag [m] (split_pieces order), by the unit-load method: the
    curvature M / EI there times the lever to the tool."""
    s, EI, _, _, M = beam(q)
    tool = q[3] + q[4] + A6
    shares = []
    for a, b, _ in split_pieces(q):
        inside = (s >= a) & (s <= b)
        shares.append(trapezoid((M / EI * (tool - s))[inside], s[inside]) if inside.sum() > 1 else 0.0)
    return np.array(shares)


# --- the reference itself ---------------------------------------------------------------------

def test_the_beam_reference_is_the_textbook_cantilever_with_a_tip_mass():
    """A uniform cantilever (the base boom's tube, 12 m) with a point mass at its end: the frequencies
    are the roots of 1 + cos x cosh x + r x (cos x sinh x - sin x cosh x) = 0, x = beta L, r the tip
    mass over the beam's, omega = x^2 / L^2 sqrt(EI / mu); the end deflects by P L^3 / 3 EI + q L^4 / 8 EI
    and turns by P L^2 / 2 EI + q L^3 / 6 EI under gravity."""
    L, EI, mu, m = 12.0, thin_wall_EI(0.7, 0.012), STEEL * 4 * 0.7 * 0.012, 600.0
    (w, phi), f = hermite_cantilever([(0.0, L, EI, mu)], [(m, 0.0, 0.0, 0.0)])
    r = m / (mu * L)
    char = lambda x: 1 + np.cos(x) * np.cosh(x) + r * x * (np.cos(x) * np.sinh(x) - np.sin(x) * np.cosh(x))
    grid = np.linspace(0.1, 8.0, 800)
    roots = [brentq(char, a, b) for a, b in zip(grid[:-1], grid[1:]) if char(a) * char(b) < 0][:2]
    exact = [x ** 2 / L ** 2 * np.sqrt(EI / mu) / (2 * np.pi) for x in roots]
    assert np.allclose(f[:2], exact, rtol=1e-4), (f[:2], exact)
    P, q = m * G, mu * G
    assert abs(w - (P * L ** 3 / (3 * EI) + q * L ** 4 / (8 * EI))) < 1e-9
    assert abs(phi - (P * L ** 2 / (2 * EI) + q * L ** 3 / (6 * EI))) < 1e-10
    # the integration agrees with the same closed form (a cantilever whose tubes all start at 0)
    s = np.linspace(0.0, L, 20001)
    M = q * (L - s) ** 2 / 2 + P * (L - s)
    assert abs(trapezoid(M / EI * (L - s), s) - w) < 1e-6 * w


@pytest.mark.parametrize("name", EXTENSIONS)
def test_the_two_beam_methods_agree(name):
    """The finite elements and the integration of M / EI give the same sag at the tool."""
    q = telescope(EXTENSIONS[name])
    (w, phi), _ = hermite_cantilever(stretches(q), tip_bodies("vertical"))
    assert abs(w + A6 * phi - sag_estimate(q)) < 1e-3 * sag_estimate(q)
    assert abs(split_estimate(q).sum() - sag_estimate(q)) < 1e-3 * sag_estimate(q)


# --- the model --------------------------------------------------------------------------------

@pytest.fixture(scope="module")
def flexible():
    from heavyarm.diagrams.recipe.boom import BoomConfig
    _, plant, _ = make_flexible_plant(time_step=0.0, boom=BoomConfig())
    return plant


def sized(plant, q):
    """A context with the springs sized at q (``boom.size_springs``)."""
    from heavyarm.diagrams.recipe import boom as B
    ctx = plant.CreateDefaultContext()
    B.size_springs(plant, ctx, q, B.BoomConfig())
    return ctx


def straight(plant, q, ctx=None):
    """A context (``ctx``'s, else a default one) with the actuated joints at q and zero bending."""
    from heavyarm.diagrams.recipe import boom as B
    ctx = ctx.Clone() if ctx is not None else plant.CreateDefaultContext()
    plant.SetPositions(ctx, B.actuated_state_selector(plant)[:6, :plant.num_positions()].T @ q)
    return ctx


def model_sag(plant, q, ctx=None):
    """The tool's drop [m] from zero bending to the static equilibrium, actuated joints at q, and
    each hinge's share of it (its vertical angle times its lever to the tool: bend1 .. bend4)."""
    from heavyarm.diagrams.recipe import boom as B
    bent = straight(plant, q, ctx)
    theta = B.set_static_equilibrium(plant, bent, q)[0::2]
    tool = plant.GetFrameByName("tool")
    drop = tool.CalcPoseInWorld(straight(plant, q, ctx)).translation() - tool.CalcPoseInWorld(bent).translation()
    return drop, -theta * levers(plant, q)


def levers(plant, q):
    """From each hinge (bend1 .. bend4, read from the plant) to the tool along the boom [m]."""
    from heavyarm.diagrams.recipe import boom as B
    ctx = straight(plant, q)
    return np.array([q[3] + q[4] + A6 - j.frame_on_parent().CalcPoseInWorld(ctx).translation()[1]
                     for j in B.bending_joints(plant)[0::2]])


def model_modes(plant, q, ctx=None):
    """{plane: the model's bending modes in that plane, lowest first}."""
    from heavyarm.diagrams.recipe import boom as B
    modes = B.bending_modes(plant, q, ctx)
    return {plane: [m for m in modes if m.plane == plane] for plane in PLANES}


def hinge_chain_frequencies(plant, q, ctx, inner_on_outer=False):
    """The lumped boom's vertical bending frequencies [Hz] by hand, a second method for Drake's
    linearisation: rigid pieces turning by small angles theta_i about the hinges at p_i (read from
    the plant, with their springs), a point at s of a piece moving by theta_i (s - p_i) for each
    hinge behind the piece.  The pieces are the URDF's bodies: the base boom cut at bend1 and bend2,
    stage 1 whole behind bend1 .. bend3, stage 2 whole behind all four, the tip bodies behind all four;
    tubes are solid boxes of their width for their own rotary inertia.  ``inner_on_outer``: every
    tube's mass moves instead with the outermost tube at its place (the beam's kinematics: an inner
    tube rides on the outer one)."""
    from heavyarm.diagrams.recipe import boom as B
    L = q[3] + q[4]
    p = q[3] + q[4] + A6 - levers(plant, q)
    joints = B.bending_joints(plant)[0::2]
    springs = {}
    for i in range(plant.num_force_elements()):
        force = plant.get_force_element(ForceElementIndex(i))
        if isinstance(force, RevoluteSpring):
            springs[force.joint().name()] = force
    k = np.array([springs[j.name()].GetStiffness(ctx) for j in joints])
    mouth = max(8.0, q[3] + 7.5)
    M = np.zeros((4, 4))
    for i, (a, b, w, t) in enumerate(tubes(q)):
        s = np.linspace(max(a, 0.0), b, 2001)
        dm = np.full(s.size, STEEL * 4 * w * t * (s[-1] - s[0]) / (s.size - 1))
        dm[[0, -1]] /= 2
        if inner_on_outer:
            on = np.array([s > p[0], s > p[1], s > 8.0, s > mouth])
        else:         # the base boom's pieces behind bend1, bend2; stage 1 behind bend1 .. bend3; stage 2 all
            behind = [[p[0], p[1], np.inf, np.inf], [-np.inf] * 3 + [np.inf], [-np.inf] * 4][i]
            on = s > np.array(behind)[:, None]
        on = on.astype(float)
        lever = (s - p[:, None]) * on
        M += (lever * dm) @ lever.T + w ** 2 / 12 * (on * dm) @ on.T
    for m, e, z, J in tip_bodies("vertical"):
        lever = L + e - p
        M += m * np.outer(lever, lever) + (m * z * z + J) * np.ones((4, 4))
    return np.sqrt(eigh(np.diag(k), M, eigvals_only=True)) / (2 * np.pi)


@pytest.mark.parametrize("name", ["half", "full"])
def test_sag_and_its_split_match_the_cantilever(flexible, name):
    """The tool's sag within 15 % and each piece's share within 20 % (base boom halves, stage 1,
    stage 2: -7 % .. +17 %).  The stage hinges are sized to give their piece's share exactly under a
    load at the tool (the next test); under the boom's own weight stage 1's moment falls off along its
    piece faster than a tip load's, and its share is 17 % over the beam's at full extension.
    Retracted, the model sags 18 % less than the beam (docs/flexible_boom.md: the inner stages, rigid
    bodies clamped at the mouth hinges, hang back into the base boom); from half stroke on the
    overlaps are short and it agrees."""
    q = telescope(EXTENSIONS[name])
    drop, shares = model_sag(flexible, q, sized(flexible, q))
    estimate = sag_estimate(q)
    assert abs(drop[2] - estimate) < SAG_TOL * estimate
    assert abs(shares.sum() - drop[2]) < 2e-3 * drop[2]   # the hinges' shares add up to the sag
    assert np.all(np.abs(shares / split_estimate(q) - 1) < SPLIT_TOL), (shares, split_estimate(q))
    assert abs(drop[0]) < 1e-3 * drop[2]       # gravity bends it in the vertical plane only
    # the payload is in it: without it the estimate is 24 % (full) lower, outside the tolerance
    assert abs(drop[2] - sag_estimate(q, TIP[:2])) > SAG_TOL * sag_estimate(q, TIP[:2])


@pytest.mark.parametrize("name", EXTENSIONS)
def test_each_hinge_gives_its_piece_of_the_cantilever_under_a_tip_load(flexible, name):
    """A load P at the tool (100 kg more payload): a piece a .. b of the stepped cantilever with the
    tool at d from a adds P / (3 EI) (d^3 - (d - l)^3) to the tool's deflection, l = b - a, EI of the
    tube that carries it.  The stage hinges give exactly that; the base boom's, each in the middle of
    its half with k = E I / l, give P r^2 l / E I, r = d - l / 2: the beam's share times
    r^2 / (r^2 + l^2 / 12) (Hencky's chain, 0.96 .. 0.99).  To 0.5 % (the model's E I is the exact
    section's, the beam's the centreline one).  A hinge sized with another tube's section is off by
    the ratio of their E I, 2.1 or more."""
    q = telescope(EXTENSIONS[name])
    ctx = sized(flexible, q)
    payload = flexible.GetBodyByName("payload")
    load = 100.0
    _, before = model_sag(flexible, q, ctx)
    payload.SetMass(ctx, payload.get_mass(ctx) + load)
    _, after = model_sag(flexible, q, ctx)
    tool = q[3] + q[4] + A6
    for i, (a, b, EI) in enumerate(split_pieces(q)):
        d, l = tool - a, b - a
        beam_share = load * G / (3 * EI) * (d ** 3 - (d - l) ** 3)
        model_share = after[i] - before[i]
        if l == 0.0:     # retracted, stage 1 has nothing out: its 0.1 m stub takes under 1 %
            assert 0.0 < model_share < 0.01 * (after - before).sum()
        else:
            r = d - l / 2
            hencky = r ** 2 / (r ** 2 + l ** 2 / 12) if i < 2 else 1.0
            assert abs(model_share / (beam_share * hencky) - 1) < 0.005, (i, model_share, beam_share * hencky)


@pytest.mark.parametrize("name", EXTENSIONS)
def test_first_bending_modes_match_the_beam(flexible, name):
    """The first bending mode in each plane, springs sized at the extension, within 15 % of the
    beam's (-3 % .. +2 %), with the configured 2 % damping; at full extension the default springs
    are these (sized there)."""
    q = telescope(EXTENSIONS[name])
    ctx = sized(flexible, q)
    for plane, modes in model_modes(flexible, q, ctx).items():
        estimate = beam_modes(EXTENSIONS[name], plane)[0]
        assert abs(modes[0].frequency - estimate) < FREQ_TOL * estimate, (plane, modes[0].frequency, estimate)
        assert abs(modes[0].damping_ratio - 0.02) < 1e-3                  # the configured 2 %
    if name == "full":
        default = model_modes(flexible, q)
        there = model_modes(flexible, q, ctx)
        for plane, modes in default.items():
            assert abs(modes[0].frequency / there[plane][0].frequency - 1) < 1e-9
            assert abs(modes[0].damping_ratio - 0.02) < 1e-3


@pytest.mark.parametrize("name", EXTENSIONS)
def test_the_linearised_modes_are_the_hinge_chain(flexible, name):
    """Drake's first two vertical bending modes (springs sized at the extension) against the hinge
    chain worked by hand from the tubes' masses (0.1 %): the linearisation, the bodies' masses and
    the springs on the joints are what the lumping says."""
    q = telescope(EXTENSIONS[name])
    ctx = sized(flexible, q)
    drake = [m.frequency for m in model_modes(flexible, q, ctx)["vertical"][:2]]
    assert np.allclose(drake, hinge_chain_frequencies(flexible, q, ctx)[:2], rtol=1e-3)


def test_the_retracted_second_mode_is_the_rigid_stages(flexible):
    """Retracted, the model's second vertical mode is 38 % under the beam's (12.0 against 19.5 Hz)
    however the stage hinges are sized: the inner stages are rigid bodies behind their mouth hinges
    and the base boom's hinges, so their 2.4 t inside the base boom swing about those hinges instead
    of riding on the base boom (docs/flexible_boom.md).  The springs are right: with every tube's
    mass riding on the outermost tube, the same hinges and springs give the beam's first two modes
    within 15 %; with the model's rigid stages they give the model's (the test above)."""
    q = telescope(0.0)
    ctx = sized(flexible, q)
    estimate = beam_modes(0.0, "vertical")
    riding = hinge_chain_frequencies(flexible, q, ctx, inner_on_outer=True)[:2]
    assert np.all(np.abs(riding / estimate - 1) < FREQ_TOL), (riding, estimate)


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
    """The tables of docs/flexible_boom.md: the model with its springs sized at each extension, and
    with the default ones (sized at full extension), against the beam."""
    from heavyarm.diagrams.recipe.boom import BoomConfig
    from heavyarm.diagrams.recipe.machine import make_flexible_plant
    plant = make_flexible_plant(time_step=0.0, boom=BoomConfig())[1]
    modes = ["| extension (q4, q5 [m]) | quantity | beam | model, sized there | ratio | model, default springs | ratio |",
             "|---|---|---|---|---|---|---|"]
    split = ["| extension | | base boom 0-4 m | base boom 4-8 m | stage 1 | stage 2 | tool sag |",
             "|---|---|---|---|---|---|---|"]
    for name, e in EXTENSIONS.items():
        q = telescope(e)
        ctx = sized(plant, q)
        there, default = model_modes(plant, q, ctx), model_modes(plant, q)
        rows = [("tool sag [mm]", 1e3 * sag_estimate(q), 1e3 * model_sag(plant, q, ctx)[0][2],
                 1e3 * model_sag(plant, q)[0][2])]
        for plane in PLANES:
            for i, which in enumerate(("first", "second")):
                rows.append((f"{which} {plane} bending [Hz]", beam_modes(e, plane)[i], there[plane][i].frequency,
                             default[plane][i].frequency))
        for i, (what, est, at, dflt) in enumerate(rows):
            where = f"{name} ({q[3]:.2f}, {q[4]:.2f})" if i == 0 else ""
            fmt = ".1f" if "sag" in what else ".2f"
            modes.append(f"| {where} | {what} | {est:{fmt}} | {at:{fmt}} | {at / est:.2f} | {dflt:{fmt}} | "
                         f"{dflt / est:.2f} |")
        beam_split, (drop, shares) = 1e3 * split_estimate(q), model_sag(plant, q, ctx)
        split.append(f"| {name} | beam [mm] | " + " | ".join(f"{x:.1f}" for x in beam_split)
                     + f" | {1e3 * sag_estimate(q):.1f} |")
        split.append("| | model, sized there [mm] | " + " | ".join(f"{1e3 * x:.1f}" for x in shares)
                     + f" | {1e3 * drop[2]:.1f} |")
    return "\n".join(modes) + "\n\n" + "\n".join(split)


if __name__ == "__main__":
    print(table())
