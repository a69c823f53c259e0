"""The boom's sag compensated (issue 26): the deflection model, the tip inclinometer, the estimator and
the one reference every controller follows.

The deflection model (``systems.deflection``) is plain numpy; its references here are the Drake plant's
own static equilibrium (``boom.set_static_equilibrium``, a Newton solve on Drake's gravity forces and
springs, sized at each extension) and the stepped Euler-Bernoulli cantilever of tests/test_flexible_boom.py.
"""
import math

import numpy as np
import pytest

from heavyarm.diagrams.recipe import boom as B
from heavyarm.diagrams.recipe.machine import make_flexible_plant
from heavyarm.systems import deflection as D
from heavyarm.systems import inclinometer as I
from heavyarm.systems.kinematics import dh_chain, forward_kinematics
from test_flexible_boom import sag_estimate, telescope

G = 9.81
EXTENSIONS = {"retracted": 0.0, "half": 0.5, "full": 1.0}
LOADS = (4000.0, 6000.0)       # N: the paper's payload and one 50 % heavier


@pytest.fixture(scope="module")
def plants():
    """Continuous flexible plants carrying each of LOADS."""
    return {W: make_flexible_plant(time_step=0.0, payload_mass=W / G)[1] for W in LOADS}


def drake_equilibrium(plant, q):
    """(tool's displacement from the rigid tool [m], the last stage's rotation matrix, bending angles) of the
    Drake plant at rest at q with its springs sized there."""
    ctx = plant.CreateDefaultContext()
    B.size_springs(plant, ctx, q, B.BoomConfig(model="flexible"))
    theta = B.set_static_equilibrium(plant, ctx, q)
    tool = plant.GetFrameByName("tool").CalcPoseInWorld(ctx).translation()
    R = plant.GetBodyByName(D.SENSOR_LINK).body_frame().CalcPoseInWorld(ctx).rotation().matrix()
    return tool - forward_kinematics(q, "tool")[:3, 3], R, theta


@pytest.mark.parametrize("W", LOADS)
@pytest.mark.parametrize("name", EXTENSIONS)
def test_the_model_is_drakes_static_equilibrium(plants, name, W):
    """The tool's sag (within 5 %, the issue's tolerance; measured: 0.02 %) and every hinge's angle; the
    along-boom shortening to 0.05 mm.  Catches a body left out, the payload at the wrong point, a
    hinge's stiffness for another extension or tube, or the believed payload ignored (the 6000 N case)."""
    q = telescope(EXTENSIONS[name])
    d_drake, _, theta_drake = drake_equilibrium(plants[W], q)
    theta, d, _ = D.static_deflection(q, W / G)
    assert d[2] < 0
    assert d[2] == pytest.approx(d_drake[2], rel=0.05)
    assert d[2] == pytest.approx(d_drake[2], rel=2e-3)          # it is the same model
    np.testing.assert_allclose(theta, theta_drake, atol=1e-3 * np.max(np.abs(theta_drake)))
    bent = D.tool_point(q, W / G) - forward_kinematics(q, "tool")[:3, 3]
    np.testing.assert_allclose(bent, d_drake, atol=5e-5)


@pytest.mark.parametrize("name", ("half", "full"))
def test_the_model_is_the_euler_bernoulli_beam(name):
    """Against the stepped cantilever of docs/flexible_boom.md: within 5 % at half and full extension
    (docs: 0.97 and 1.04); retracted the lumped stages ride on the wrong hinges (docs: 0.82), checked in
    the next test.  Catches a wrong second moment or E (the sag scales with 1/EI)."""
    q = telescope(EXTENSIONS[name])
    assert -D.static_deflection(q, 4000.0 / G)[1][2] == pytest.approx(sag_estimate(q), rel=0.05)


def test_the_model_retracted_is_the_lumpings_documented_shortfall():
    q = telescope(0.0)
    assert -D.static_deflection(q, 4000.0 / G)[1][2] / sag_estimate(q) == pytest.approx(0.82, abs=0.03)


def test_the_deflection_is_linear_in_the_payload():
    """d(q, m) = d_0 + m d_1 (what lets the inclinometer weigh the load); d_1 is the sag of a point load
    alone: a finite difference of the model's own sag at two loads, and positive work (down)."""
    q = telescope(0.7)
    _, _, d0, d1, _, _ = D.deflection_terms(q)
    d_a, d_b = D.static_deflection(q, 300.0)[1], D.static_deflection(q, 900.0)[1]
    np.testing.assert_allclose((d_b - d_a) / 600.0, d1, rtol=1e-12)
    assert d1[2] < 0 and d0[2] < 0


@pytest.mark.parametrize("name", EXTENSIONS)
def test_corrected_joints_put_drakes_bent_tool_on_the_plan(plants, name):
    """At the corrected joints the Drake plant's bent tool is where the rigid arm's is at the planned
    joints: within 0.5 mm (against 15-160 mm of sag uncorrected), the lift and theta_a untouched.  A
    correction with the sag's sign flipped doubles the error."""
    q = telescope(EXTENSIONS[name])
    q_c = D.corrected_joints(q, 4000.0 / G)
    plant = plants[4000.0]
    ctx = plant.CreateDefaultContext()
    B.size_springs(plant, ctx, q_c, B.BoomConfig(model="flexible"))
    B.set_static_equilibrium(plant, ctx, q_c)
    tool = plant.GetFrameByName("tool").CalcPoseInWorld(ctx).translation()
    np.testing.assert_allclose(tool, forward_kinematics(q, "tool")[:3, 3], atol=5e-4)
    assert q_c[0] == q[0] and q_c[2] + q_c[5] == pytest.approx(q[2] + q[5], abs=1e-12)
    assert (q_c[3] - q[3]) == pytest.approx(q_c[4] - q[4], abs=1e-12)


# --- the inclinometer ------------------------------------------------------------------------------

def test_the_housing_reads_its_tilt_against_gravity():
    """On the rigid arm at rest, the luff turned by delta tilts the boom by delta: the housing reads a
    pitch of magnitude delta, and none at home; an acceleration a along the boom reads atan(a / g) more
    (an accelerometer cannot tell them apart).  Catches the housing on the wrong axes or g's sign."""
    q = telescope(0.5)
    assert np.allclose(I.rigid_tilt(q), 0.0, atol=1e-12)
    for delta in (0.02, -0.05):
        q_d = q.copy()
        q_d[1] += delta
        assert abs(I.rigid_tilt(q_d)[0]) == pytest.approx(abs(delta), rel=1e-9)
        assert I.rigid_tilt(q_d)[1] == pytest.approx(0.0, abs=1e-12)
    R5 = dh_chain(q)[I.STAGE][:3, :3]
    along = R5 @ I.AXES_S[0]
    np.testing.assert_allclose(along, [0.0, 1.0, 0.0], atol=1e-12)       # the boom's axis, base y at home
    assert I.tilt(R5, 1.5 * along - I.G_WORLD)[0] == pytest.approx(math.atan2(1.5, 9.81), rel=1e-9)


def test_the_sensors_filter_bias_and_noise():
    """Eq. i2: a step through the first-order filter reaches 1 - exp(-t / tau) (0.632 at t = tau); the
    reading adds the bias and noise of the stated standard deviation (seeded)."""
    p = I.InclinometerParams(enabled=True, noise=0.0, bias=0.001, roll_bias=-0.002, time_constant=0.2, period=0.01)
    filtered = np.zeros(2)
    for _ in range(20):                                 # 0.2 s
        filtered, reading = I.sensor_sample(filtered, [1.0, 0.5], p, np.zeros(2))
    np.testing.assert_allclose(filtered, [1 - math.exp(-1), 0.5 * (1 - math.exp(-1))], rtol=1e-12)
    np.testing.assert_allclose(reading - filtered, [0.001, -0.002], rtol=1e-12)
    p = I.InclinometerParams(enabled=True, noise=math.radians(0.01), bias=0.0, roll_bias=0.0)
    rng = np.random.default_rng(0)
    out = np.array([I.sensor_sample(np.zeros(2), [0.0, 0.0], p, rng.standard_normal(2))[1] for _ in range(4000)])
    assert out.std() == pytest.approx(math.radians(0.01), rel=0.05)


@pytest.mark.parametrize("name", ("half", "full"))
def test_the_pitch_weighs_the_load(plants, name):
    """Eq. i4 on Drake's bent boom carrying 6000 N while the controllers believe 4000 N: the housing's
    exact reading on Drake's last stage gives the true payload within 2 % (the model's springs are the
    plant's, sized there).  Catches the slope's sign, a prediction without the believed load's sag, or
    the housing on another stage."""
    q = telescope(EXTENSIONS[name])
    _, R, _ = drake_equilibrium(plants[6000.0], q)
    pitch = I.tilt(R, -I.G_WORLD)[0]
    predicted, slope = I.predicted_pitch(q, np.zeros(6), np.zeros(6), 4000.0 / G)
    assert I.load_from_pitch(pitch, predicted, slope, 4000.0 / G) == pytest.approx(6000.0 / G, rel=0.02)
    assert I.model_tilt(q, 6000.0 / G)[0] == pytest.approx(pitch, abs=1e-5)     # of 1.1e-2 rad


# --- one reference for every controller ------------------------------------------------------------

def _runs(name, controllers, duration, **overrides):
    from heavyarm.diagrams.run.simulation import simulate
    from heavyarm.diagrams.scenario.loading import load_scenario
    s = load_scenario(name, overrides={"controller_model.boom.compensation": "model", "duration": duration,
                                       **overrides})
    return s, {c: simulate(s, c) for c in controllers}


def _corrected(s):
    from heavyarm.diagrams.recipe import sag
    from heavyarm.diagrams.recipe.figure5 import plan_key, plan_of
    from heavyarm.diagrams.recipe.parts import sampled_plan
    times, rows = sampled_plan(plan_of(s), s.duration, s.time_step, s.controller_model.payload_mass, plan_key(s))
    return rows, sag.cached_plan(None, times, rows, s.controller_model.payload_mass, 210e9, False)[0]


def test_every_controller_receives_the_same_correction():
    """Every controller of the registry starts at and follows the corrected joints, not the plan's (on the
    rigid arm, where every controller tracks: the correction raises its tool by the sag it believes): the
    plant starts at the corrected first row, and after 0.3 s the luff is nearer the corrected joint than
    the plan's by a factor 5.  A controller wired to the plan instead, or a start at the plan, fails."""
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    s, runs = _runs("paper", CONTROLLERS, 0.3)
    rows, corrected = _corrected(s)
    for c, r in runs.items():
        assert r.success, (c, r.message)
        np.testing.assert_allclose(r.signals["state"][0, :6], corrected[:6, 0], atol=1e-12, err_msg=c)
        k = len(r.t) - 1
        luff, planned, aimed = r.signals["state"][k, 1], rows[1, k], corrected[1, k]
        assert abs(aimed - planned) > 1e-3                      # the luff raised 1.2 mrad near retracted
        assert abs(luff - aimed) < 0.2 * abs(aimed - planned), (c, luff, planned, aimed)


def test_the_compensated_flexible_boom_starts_with_its_tool_on_the_plan():
    """The plant at the corrected joints' static equilibrium: the bent tool within 2.5 mm of the plan (the
    plant's springs are sized at full extension, the model's at the run's: docs/sag.md), where the
    uncompensated start is 13 mm below it."""
    s, runs = _runs("paper_flexible", ("computed_torque",), 0.01)
    r = runs["computed_torque"]
    assert np.abs(r.signals["x_tool"][0] - r.signals["x_r"][0, :3]).max() < 2.5e-3


def test_the_estimator_in_the_loop_weighs_the_unknown_load():
    """The diagram's estimator (recipe.sag.BoomCompensation reading recipe.sag.Inclinometer on the bent
    Drake plant) holding at full extension with 6000 N believed 4000 N, the sensor exact (no noise or
    bias): within 3 s its load is the true 611.6 kg within 3 %, where it started at the believed 407.7
    kg, and its estimated tool is the bent tool within 2 mm.  Catches the housing on another body than the one the estimator models, or the load's slope
    wrong."""
    from heavyarm.diagrams.run.simulation import simulate
    from heavyarm.diagrams.scenario.loading import load_scenario
    q = [0.3, math.pi, -math.pi / 2, 7.0, 14.1, -math.pi / 2]
    s = load_scenario("paper_flexible_inclinometer", overrides={
        "duration": 3.0, "trajectory.q_init": q, "trajectory.q_end": q, "plant.inclinometer.noise": 0.0,
        "plant.inclinometer.bias": 0.0, "controller_model.boom.feedback_bandwidth": 0.0})
    r = simulate(s, "computed_torque")
    assert r.success, r.message
    m_hat = r.signals["load_estimate"][:, 0]
    assert m_hat[0] == pytest.approx(4000.0 / G, rel=1e-9)
    assert m_hat[-1] == pytest.approx(6000.0 / G, rel=0.03)
    # eq. i5, the estimated tool, on the bent tool (3 % of the payload's 41 mm of sag here)
    assert np.abs(r.signals["x_tool_estimate"][-1] - r.signals["x_tool"][-1]).max() < 2e-3


def test_the_frames_handed_in_give_what_each_function_computes_alone():
    """The sag block computes the rigid arm's frames once per update and hands them to eq. i4's
    prediction, eq. i5's tool estimate and the deflection terms: each gives exactly (bit for bit) what
    it computes from q alone, at random poses in Table 1's range (a flange chain passed where the
    tool's is meant, or the frames of another pose, would not)."""
    from heavyarm.systems.kinematics import Q_LOWER, Q_UPPER, dh_chain
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = rng.uniform(Q_LOWER, Q_UPPER)
        v, a = rng.normal(size=6) * 0.05, rng.normal(size=6) * 0.05
        frames = dh_chain(q, "tool")
        terms = D.deflection_terms(q)
        for x, y in zip(D.deflection_terms(q, frames=frames), terms):
            assert np.array_equal(x, y)
        assert np.array_equal(I.predicted_pitch(q, v, a, 400.0, terms=terms, frames=frames),
                              I.predicted_pitch(q, v, a, 400.0, terms=terms))
        assert np.array_equal(I.tool_estimate(q, 350.0, terms=terms, frames=frames), I.tool_estimate(q, 350.0, terms=terms))
