"""The place task's physics (issue 13; docs/contact.md): the bed's point contact, the compensated wrist
sensor, the supervisor, the plan, and a hybrid controller pressing on the bed.

Numbers are derived independently: Hooke's law for the pads (Drake combines the two stiffnesses in
series), Newton for the load, the filtered noise's standard deviation from the filter's pole, and
the plan's touch from Drake's own pose of the load.
"""
import dataclasses

import numpy as np
import pytest
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.multibody.tree import SpatialInertia, UnitInertia
from pydrake.systems.analysis import Simulator
from pydrake.systems.framework import DiagramBuilder

from heavyarm.diagrams import load_scenario, simulate
from heavyarm.diagrams.recipe.bed import (BedConfig, FOOT_STIFFNESS, add_bed, combined_stiffness, foot_positions,
                                          lowest_foot, touch_lift)
from heavyarm.diagrams.recipe.figure5 import place_plan, supervisor_params
from heavyarm.systems.contact import (DESCEND, HOLD, LIFT, RAMP, STATE_SIZE, SupervisorParams, compensated_wrist_force,
                                      contact_events, contact_reference, contact_summary, initial_supervisor_state,
                                      set_point, supervisor_step)

G = 9.81


# --- the bed's point contact ---------------------------------------------------------------------------

def _box_on_bed(mass: float, bed: BedConfig, push: float = 0.0, T: float = 1.5):
    """A free 1 x 1 x 0.8 m box of ``mass`` [kg] with the load's feet, dropped from 1 mm above the bed
    and pushed down with ``push`` [N] at its centre of mass, on a 1 ms SAP plant; returns (the
    deepest penetration, the contact summary, the number of point contacts) after ``T`` s."""
    builder = DiagramBuilder()
    config = MultibodyPlantConfig(time_step=1e-3, discrete_contact_approximation="sap")
    plant, _ = AddMultibodyPlant(config, builder)
    body = plant.AddRigidBody("payload", SpatialInertia.MakeFromCentralInertia(
        mass, [0, 0, -0.5], UnitInertia.SolidBox(1.0, 1.0, 0.8) * mass))
    add_bed(plant, bed)
    plant.Finalize()
    if push:
        from pydrake.multibody.plant import ExternallyAppliedSpatialForce
        from pydrake.multibody.math import SpatialForce
        from pydrake.systems.primitives import ConstantValueSource
        from pydrake.common.value import AbstractValue
        f = ExternallyAppliedSpatialForce()
        f.body_index, f.p_BoBq_B = body.index(), np.array([0.0, 0.0, -0.5])
        f.F_Bq_W = SpatialForce(np.zeros(3), np.array([0.0, 0.0, -push]))
        src = builder.AddSystem(ConstantValueSource(AbstractValue.Make([f])))
        builder.Connect(src.get_output_port(), plant.get_applied_spatial_force_input_port())
    diagram = builder.Build()
    sim = Simulator(diagram)
    ctx = plant.GetMyMutableContextFromRoot(sim.get_mutable_context())
    z0 = bed.height - lowest_foot_of_free_box(bed.foot_radius) + 1e-3
    plant.SetFreeBodyPose(ctx, body, _pose([bed.center_x, bed.center_y, z0]))
    sim.AdvanceTo(T)
    results = plant.get_contact_results_output_port().Eval(ctx)
    return contact_summary(results, body.index()), results.num_point_pair_contacts()


def _pose(p):
    from pydrake.math import RigidTransform
    return RigidTransform(np.asarray(p, float))


def lowest_foot_of_free_box(radius):
    """The feet's lowest point below the box frame's origin (the tool frame) [m], the box level."""
    return float(foot_positions(radius)[:, 2].min() - radius)


@pytest.mark.parametrize("push", [0.0, 2000.0])
def test_static_penetration_is_force_over_stiffness(push):
    """A box resting on the four feet (and pressed with a known force): each foot carries a quarter of
    m g + push, so the penetration is (m g + push) / (4 k), k = k_bed k_foot / (k_bed + k_foot)."""
    bed = BedConfig()
    m = 407.747
    summary, n = _box_on_bed(m, bed, push)
    k = combined_stiffness(bed.stiffness)
    assert n == 4
    assert summary[2] == pytest.approx(m * G + push, rel=1e-3)          # the bed carries it all
    assert abs(summary[0]) < 1e-3 * m * G and abs(summary[1]) < 1e-3 * m * G
    assert summary[3] == pytest.approx((m * G + push) / (4 * k), rel=0.01)
    assert k == pytest.approx(bed.stiffness * (1 - bed.stiffness / FOOT_STIFFNESS), rel=1e-6)


def test_a_softer_pad_sinks_in_proportion():
    """Halving the pad's stiffness doubles the static penetration (Hooke, not a tuned constant)."""
    bed = BedConfig()
    soft = dataclasses.replace(bed, stiffness=bed.stiffness / 2)
    (a, _), (b, _) = _box_on_bed(407.747, bed), _box_on_bed(407.747, soft)
    assert b[3] / a[3] == pytest.approx(combined_stiffness(bed.stiffness) / combined_stiffness(soft.stiffness),
                                        rel=0.01)


# --- the compensated wrist sensor ----------------------------------------------------------------------

def test_compensation_is_newton_for_the_load():
    """Wrist eqs. 1-2: a load of mass m accelerating at a with the bed pushing F_c: the tool pulls
    m (a - g) - F_c; compensated with m^ it reads -F_c + (m - m^)(a - g)."""
    g = np.array([0.0, 0.0, -G])
    a, F_c, m = np.array([0.3, -0.2, 1.5]), np.array([10.0, -5.0, 1800.0]), 407.7
    F_tool = m * (a - g) - F_c
    assert np.allclose(compensated_wrist_force(F_tool, a - g, m), -F_c)
    assert np.allclose(compensated_wrist_force(F_tool, a - g, 0.8 * m), -F_c + 0.2 * m * (a - g))


def _approach(**over):
    s = load_scenario("place", overrides=over)
    return s, simulate(s, "ipsmc", duration=2.0)


def test_wrist_sensor_reads_no_contact_force_in_free_motion():
    """During the approach (the arm accelerating the load over metres) the compensated sensor's
    estimate is zero: exactly so without noise (< 1 N), and with the scenario's 20 N noise its
    standard deviation is the filtered noise's, sigma sqrt(a / (2 - a)), a = 1 - exp(-dt / tau)."""
    s, r = _approach(**{"plant.sensors.force_noise": 0.0})
    F = r.column("contact", "F_est")[10:]          # after the filter's first 10 ms from the at-rest start
    assert np.abs(F).max() < 1.0
    F_raw = r["F_e"][10:] - [0.0, 0.0, s.controller_model.payload_weight]
    assert np.linalg.norm(F_raw, axis=1).max() > 100.0       # while the raw wrist force moves with the load
    s, r = _approach()
    a = 1 - np.exp(-s.time_step / s.force.sensor_filter)
    sigma = s.plant.sensors.force_noise * np.sqrt(a / (2 - a))
    F = r.column("contact", "F_est")[10:]
    assert np.std(F) == pytest.approx(sigma, rel=0.1)
    assert abs(np.mean(F)) < 4 * sigma / np.sqrt(len(F) * a)           # a few standard errors of correlated noise
    assert np.all(r.column("contact", "F_true") == 0.0) and np.all(r.column("contact", "phase") == 0.0)


def test_a_payload_error_shows_as_a_bias_of_the_weight_difference():
    """Compensated with the believed 4000 N, a 6000 N load hanging still reads 2000 N of tool force
    beyond carrying it: an estimate of -2000 N, as an untared sensor on the machine."""
    s = load_scenario("place", overrides={"plant.payload_weight": 6000.0, "plant.sensors.force_noise": 0.0})
    r = simulate(s, "ipsmc", duration=0.3)
    assert r.column("contact", "F_est")[-50:] == pytest.approx(-2000.0, abs=20.0)


# --- the supervisor ------------------------------------------------------------------------------------

P = SupervisorParams(t_descend=1.0, t_lift=5.0, threshold=200.0, debounce=3, F_hold=2000.0, ramp_time=1.0,
                     force_S=(1.0, 1.0, 0.0, 1.0, 1.0, 1.0))


def _run_supervisor(F_of_t, T=6.0, dt=1e-3):
    x, rows = initial_supervisor_state(), []
    for k in range(int(T / dt)):
        x = supervisor_step(x, k * dt, F_of_t(k * dt), P)
        rows.append(x.copy())
    return np.arange(int(T / dt)) * dt, np.array(rows)


def test_supervisor_detects_contact_after_the_debounce_and_ramps():
    t, X = _run_supervisor(lambda t: 500.0 if t >= 2.0 else (300.0 if 1.5 <= t < 1.501 else 0.0))
    assert X.shape[1] == STATE_SIZE
    k = np.flatnonzero(X[:, 0] == RAMP)[0]
    assert t[k] == pytest.approx(2.0 + 2e-3)          # the third period above 200 N (a 2-period blip is ignored)
    assert np.all(X[(t > 1.0) & (t < t[k]), 0] == DESCEND)
    i = np.searchsorted(t, t[k] + 0.5)
    assert X[i, 3] == pytest.approx(1000.0, rel=1e-3)          # half way up the 1 s ramp
    assert X[i, 4:10].tolist() == list(P.force_S)
    assert X[i, 10:13].tolist() == [0.0, 0.0, -X[i, 3]]        # eq. 25's reference: the tool presses down
    assert np.all(X[(t > t[k] + 1.0) & (t < 4.0), 0] == HOLD)
    assert np.all(X[(t > t[k] + 1.0) & (t < 4.0), 3] == 2000.0)
    assert X[np.searchsorted(t, 4.5), 3] == pytest.approx(1000.0, rel=1e-3)   # ramping down before lift-off
    assert np.all(X[t >= 5.0, 0] == LIFT) and np.all(X[t >= 5.0, 4:10] == 1.0) and np.all(X[t >= 5.0, 3] == 0.0)
    events = contact_events(t, X[:, 0], np.full(len(t), 500.0), 200.0, 3, 1e-3)
    assert [e[1] for e in events] == ["descend", "contact", "selection", "hold", "selection", "lift-off"]
    assert events[1][0] == pytest.approx(t[k])


def test_supervisor_switches_back_bumplessly():
    """At the switch back to position control the supervisor keeps the measured gap z - z_d as the
    z reference's offset (read once, at that switch only), and no offset without a force phase."""
    calls = []

    def gap():
        calls.append(1)
        return 0.0123
    x = initial_supervisor_state()
    for k in range(6000):
        x = supervisor_step(x, k * 1e-3, 500.0 if k * 1e-3 > 2.0 else 0.0, P, gap)
    assert x[0] == LIFT and x[13] == 0.0123 and len(calls) == 1
    x = initial_supervisor_state()
    for k in range(6000):
        x = supervisor_step(x, k * 1e-3, 0.0, P, gap)
    assert x[0] == LIFT and x[13] == 0.0 and len(calls) == 1


def test_supervisor_without_contact_lifts_off_on_time():
    t, X = _run_supervisor(lambda t: 0.0)
    assert not np.any(X[:, 0] == RAMP) and np.all(X[t >= 5.0, 0] == LIFT) and np.all(X[:, 3] == 0.0)
    assert set_point(3.0, 0.0, 2000.0, 1.0, 5.0) == 2000.0 and contact_reference(2000.0)[2] == -2000.0


# --- the plan ------------------------------------------------------------------------------------------

def test_the_plan_touches_the_bed_at_its_touch_time():
    """The place plan's lowest foot, posed by Drake's plant at the planned joints, meets the bed's
    surface at t_touch, and x, y and the tool yaw do not move during the descent."""
    from heavyarm.diagrams.recipe.machine import make_plant
    s = load_scenario("place")
    plan = place_plan(s)
    _, plant, _ = make_plant(bed=s.place.bed)
    ctx = plant.CreateDefaultContext()
    body = plant.GetBodyByName("payload")

    def lowest(t):
        plant.SetPositions(ctx, plan(t)[0])
        X = body.EvalPoseInWorld(ctx)
        return min((X.rotation().matrix() @ p + X.translation())[2] for p in foot_positions(s.place.bed.foot_radius)) \
            - s.place.bed.foot_radius
    assert lowest(plan.t_touch) == pytest.approx(s.place.bed.height, abs=1e-9)
    assert lowest(plan.t_press) == pytest.approx(s.place.bed.height - s.place.depth, abs=1e-9)
    assert lowest(plan.t_creep) == pytest.approx(s.place.bed.height + s.place.creep_height, abs=1e-9)
    assert plan(0.5 * (plan.t_creep + plan.t_touch))[1][0] == pytest.approx(-s.place.creep_speed)
    assert touch_lift(s.trajectory.q_end, s.place.bed) == pytest.approx(plan.q1_touch)
    assert lowest_foot(plan(plan.t_touch)[0], s.place.bed.foot_radius) == pytest.approx(s.place.bed.height)
    from heavyarm.systems import kinematics as kin
    y = np.array([kin.task_coordinates(plan(t)[0]) for t in np.linspace(plan.T_approach, plan.t_end, 50)])
    assert np.ptp(y[:, [0, 1, 3, 4, 5]], axis=0).max() < 1e-12


# --- a hybrid controller on the bed --------------------------------------------------------------------

def _short_place(**over):
    """`place` started hovering over the bed (no approach): contact at about 3.5 s, the set point reached
    at 4.5 s."""
    s = load_scenario("place")
    over = {"trajectory.q_init": list(s.trajectory.q_end), "trajectory.plan_duration": 0.5,
            "place.descend_duration": 1.0, "place.lift_time": 9.0, **over}
    return load_scenario("place", overrides=over)


def test_a_hybrid_controller_settles_at_the_set_point():
    """ipsmc with eq. 25 on the contact force presses the load on the bed: the true normal force
    settles within 5 % of the 2000 N set point (the issue's settling band) a second after the ramp,
    and the compensated sensor reads the bed's reaction (to the filtered noise's few newtons)."""
    s = _short_place()
    r = simulate(s, "ipsmc", duration=6.5)
    assert r.success, r.message
    names = [e[1] for e in r.events]
    assert names[:3] == ["descend", "contact", "selection"]
    t_contact = r.events[1][0]
    assert 3.0 < t_contact < 3.8
    hold = r.t > t_contact + s.place.ramp_time + 1.0
    F_true, F_est = r.column("contact", "F_true")[hold], r.column("contact", "F_est")[hold]
    assert np.abs(F_true - s.place.force).max() < 0.05 * s.place.force
    assert abs(np.mean(F_est - F_true)) < 5.0
    assert np.all(r.column("contact", "phase")[hold] == HOLD)
    assert np.allclose(r["F_contact"][:, 2], r.column("contact", "F_true"))
    k = combined_stiffness(s.place.bed.stiffness)
    pen = r.column("contact", "penetration")[hold]
    assert pen.min() >= np.mean(F_true) / (4 * k) * 0.999       # the deepest foot sinks at least the mean


def test_lift_off_does_not_drive_the_load_into_the_bed():
    """With a stiff position loop (Lambda = 40 1/s) the plan's z, 10 mm below the touch, would press
    the load into the bed at the switch back to position control (54.7 kN measured without the
    offset); the bumpless switch resumes from where the load is, so the force only falls after it."""
    s = _short_place(**{"sliding_mode.Lambda": 40.0})
    r = simulate(s, "ipsmc", duration=9.5)
    assert r.success, r.message
    after = r.t >= s.place.lift_time
    assert r.column("contact", "F_true")[after].max() < 0.1 * s.place.force
    hold = (r.t > 6.0) & (r.t < s.place.lift_time - s.place.ramp_time)
    assert np.abs(r.column("contact", "F_true")[hold] - s.place.force).max() < 0.05 * s.place.force


def test_position_control_alone_presses_what_its_stiffness_gives():
    """Computed torque has no force loop: it tracks the plan to 10 mm below the touch and the bed's
    force is what its position gains make of the missing 10 mm, not the set point."""
    s = _short_place()
    r = simulate(s, "computed_torque", duration=8.5)
    hold = r.t > 8.0
    F = r.column("contact", "F_true")[hold]
    assert r.success and np.ptp(F) < 0.01 * np.mean(F)
    assert abs(np.mean(F) - s.place.force) > 0.1 * s.place.force
    assert [e[1] for e in r.events][:2] == ["descend", "contact"]
    assert "selection" not in [e[1] for e in r.events]


# --- bad place scenarios: one line naming the key --------------------------------------------------------

@pytest.mark.parametrize("over, key", [
    ({"place.bed.center_y": 10.0}, "place.bed.center_y"),                 # the load does not hover over the bed
    ({"place.bed.height": -0.3}, "place.bed.height"),                     # the bed's top above the hovering feet
    ({"place.bed.height": -0.95}, "place.bed.height"),                    # pressing it would put the lift on its stop
    ({"place.lift_time": 12.0}, "place.lift_time"),                       # lift-off before the plan is at rest
    ({"trajectory.q_init": [0.2, np.pi, -np.pi / 2, 0.42, 10.16485, -np.pi / 2]}, "trajectory.q_init"),  # into its side
    ({"force.mixing": "additive"}, "force.mixing"),                       # no task-space selection to switch
    ({"place.creep_speed": 0.0}, "place.creep_speed"),                    # out of its range
])
def test_a_bad_place_scenario_is_one_line_naming_the_key(over, key):
    from heavyarm.diagrams.scenario import ScenarioError
    with pytest.raises(ScenarioError) as err:
        load_scenario("place", overrides=over)
    message = str(err.value)
    assert "\n" not in message and f"{key} = " in message


def test_the_paper_scenarios_have_no_bed():
    """Without a place task the recipe is figure 5 as before: no bed, no contact blocks, no contact
    signals, and F_e the raw weld reaction."""
    from heavyarm.diagrams.recipe.figure5 import build
    station = build(load_scenario("paper"), "ipsmc", fused=False)    # separate blocks (the fused loop hosts the sensor)
    names = {sys.get_name() for sys in station.diagram.GetSystems()}
    assert not names & {"place_supervisor", "wrist_sensor", "contact_monitor", "model_carried_force"}
    assert "force_sensor" in names and "contact" not in station.loggers
    assert station.plant.num_collision_geometries() == 0
    place = build(load_scenario("place"), "ipsmc")
    assert place.plant.num_collision_geometries() == 5 and "contact" in place.loggers


def test_a_place_plan_is_not_replayed_for_another_bed():
    """The sampled plan is cached per process by ``plan_key``; two place scenarios that differ only
    in the bed's height have different plans (the touch moves with the bed), so a key without the
    place task would replay the first plan for the second: its lift would end 10 mm below the wrong
    touch.  The second build's plan must go 50 mm lower in the lift (q1, the plan's first row)."""
    from heavyarm.diagrams.recipe.figure5 import build
    a = build(load_scenario("place"), "computed_torque", measure_force=False)
    b = build(load_scenario("place", overrides={"place.bed.height": -0.75}), "computed_torque", measure_force=False)
    assert a.plan_rows[0].min() - b.plan_rows[0].min() == pytest.approx(0.05, abs=1e-9)
