"""Plans against the URDF's velocity and effort limits (ERRATA R6)."""
import numpy as np
import pytest

from heavyarm.diagrams.recipe.plant import make_model_plant
from heavyarm.systems import kinematics as kin
from heavyarm.systems import trajectory as tr
from heavyarm.systems.dynamics import ArmModel

Q_END = np.array([0.0, np.pi, -np.pi / 2, 7.0, 14.1, -np.pi / 2])     # section 4, q6 as ERRATA E1


@pytest.fixture(scope="module")
def model():
    return ArmModel(make_model_plant())


def test_paper_quintic_exceeds_the_telescope_velocity_limit(model):
    """15/8 * 6.58 m / 8 s = 1.542 m/s > 1.5 m/s on q4; q5 asks 15/8 * 3.93515 / 8 = 0.922 m/s."""
    vel, eff = tr.joint_limits(model.plant)
    assert vel[3] == 1.5
    r = tr.check_plan(lambda t: tr.quintic(t, kin.Q_HOME, Q_END, 8.0), 10.0, model, vel, eff)
    assert not r.feasible
    assert r.velocity_ratio[3] == pytest.approx(15 / 8 * 6.58 / 8 / 1.5, rel=1e-9)
    assert r.velocity_ratio[4] == pytest.approx(15 / 8 * 3.93515 / 8 / 1.5, rel=1e-9)
    assert r.velocity_time[3] == pytest.approx(4.0)
    assert len(r.messages) == 1 and r.messages[0].startswith("q4_telescope1: |qd| 1.542 m/s")
    # the static load: the lift carries every moving body (its column is vertical at any q)
    moving = sum(model.plant.GetBodyByName(b).default_mass() for b in
                 ("lift_carriage", "luff_head", "slew_head", "boom_stage1", "boom_stage2", "wrist", "payload"))
    assert r.effort_ratio[0] == pytest.approx(moving * 9.81 / eff[0], rel=1e-3)


def test_minimum_duration_velocity_bound(model):
    """T_min = 15/8 * 6.58 / 1.5 = 8.225 s: feasible there, not 1 % below."""
    vel, eff = tr.joint_limits(model.plant)
    T = tr.minimum_quintic_duration(kin.Q_HOME, Q_END, model, vel, eff)
    assert T == pytest.approx(8.225, rel=1e-12)
    assert tr.check_plan(lambda t: tr.quintic(t, kin.Q_HOME, Q_END, T), T, model, vel, eff).feasible
    assert not tr.check_plan(lambda t: tr.quintic(t, kin.Q_HOME, Q_END, 0.99 * T), T, model, vel, eff).feasible


def test_minimum_duration_effort_bound(model):
    """With an effort limit of 2 kN on q4 the inertial force decides: q4 pushes every body distal to
    it, tau4 = M1 qdd4 + M2 qdd5 (M1: stage 1 onwards, M2: stage 2 onwards; the telescope is
    horizontal at q2 = pi, so gravity has no part), peak qdd = 10/sqrt(3) d / T^2.  Catches the
    inertial term left out of the effort estimate, or a wrong sign of gravity on the lift."""
    vel, eff = tr.joint_limits(model.plant)
    eff = eff.copy()
    eff[3] = 2000.0
    m = {b: model.plant.GetBodyByName(b).default_mass() for b in ("boom_stage1", "boom_stage2", "wrist", "payload")}
    M1, M2 = sum(m.values()), m["boom_stage2"] + m["wrist"] + m["payload"]
    d4, d5 = Q_END[3] - kin.Q_HOME[3], Q_END[4] - kin.Q_HOME[4]
    expected = np.sqrt(10 / np.sqrt(3) * (M1 * d4 + M2 * d5) / 2000.0)
    T = tr.minimum_quintic_duration(kin.Q_HOME, Q_END, model, vel, eff, dt=0.005)
    assert T == pytest.approx(expected, rel=3e-3)
