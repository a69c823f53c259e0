"""The compiled position loop (systems/compiled.py) equals the plain functions it restates, and the
fused diagram (one Python callback per step) equals the diagram of separate blocks.

Each compiled function is compared with the plain numpy function of the same equation on random
states; the inverse dynamics of the compiled chain with Drake's on the controllers' model plant; the
closed loop of ``build(fused=True)`` with ``build(fused=False)`` (the force sensor, its filter and the
friction compensation as their own blocks, the law on the plain functions) to 1e-9.
"""
import dataclasses

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from heavyarm.diagrams.scenario import load_scenario
from heavyarm.diagrams.recipe.parts import model_plant
from heavyarm.systems import compiled as cc
from heavyarm.systems import kinematics as kin
from heavyarm.systems.kinematics import A6
from heavyarm.systems.disturbances import joint_friction
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.force import PAPER_TASK_S
from heavyarm.systems.reaching_laws import ReachingLawParams, make_reaching_law
from heavyarm.systems.sensors import weld_force_in_world
from heavyarm.systems.sliding_mode import scaled_reaching_law, task_space_law, unit_scales

PAPER = load_scenario("paper")
SEEDS = st.integers(0, 2 ** 32 - 1)


def random_state(rng):
    q = rng.uniform(kin.Q_LOWER, kin.Q_UPPER)
    return q, rng.normal(size=6) * [0.2, 0.1, 0.1, 1.0, 1.0, 0.1]


@pytest.fixture(scope="module")
def model():
    return ArmModel(model_plant(PAPER.controller_model))


@pytest.fixture(scope="module")
def chain(model):
    return cc.ChainModel(model.plant, kin.JOINT_NAMES)


@settings(max_examples=40, deadline=None)
@given(SEEDS, st.sampled_from(kin.FRAMES))
def test_compiled_kinematics_equal_the_plain_functions(seed, frame):
    rng = np.random.default_rng(seed)
    q, v = random_state(rng)
    w, r = rng.normal(size=(2, 6))
    y, J = cc.task_kinematics(q, frame == "tool")
    assert np.allclose(y, kin.task_coordinates(q, frame), rtol=0, atol=1e-12)
    assert np.allclose(J, kin.task_jacobian(q, frame), rtol=0, atol=1e-12)
    assert np.allclose(cc.solve_task_jacobian(J, r), np.linalg.solve(J, r), rtol=1e-9, atol=1e-12)
    # the position rows: the flange's bilinear form plus a6 that of its x-axis n (the tool sits at p_6 + a6 n)
    ref = kin._position_bilinear_flange(q, v, w) + (A6 * kin._n_bilinear(q, v, w) if frame == "tool" else 0.0)
    assert np.allclose(cc.task_hessian_bilinear(q, v, w, frame == "tool"), np.r_[ref, 0.0, 0.0, 0.0],
                       rtol=1e-12, atol=1e-12)
    # kinematics' hot-path functions are the compiled ones (one implementation, called by both paths)
    assert np.array_equal(kin.task_kinematics(q, frame)[1], J)


@settings(max_examples=40, deadline=None)
@given(SEEDS, st.sampled_from(["ipsmc", "power", "sign", "linear"]), st.sampled_from(["si", "mm"]),
       st.sampled_from(["force", "inertia"]), st.booleans(), st.sampled_from(["printed", "continuous"]))
def test_compiled_reaching_laws_equal_the_plain_laws(seed, law, units, scale, literal, variant):
    p = ReachingLawParams(literal_k2=literal, nfal_variant=variant)
    rng = np.random.default_rng(seed)
    s = rng.normal(size=6) * 10.0 ** rng.uniform(-6, 0, size=6)    # inside and outside nfal's mu
    s[0] = 0.0
    rho = scaled_reaching_law(make_reaching_law(law, p, 7.0), units, scale)
    inner = p.mu ** (p.alpha1 - 1.0) if variant == "printed" else p.mu ** (p.alpha2 - 1.0) * np.tanh(p.mu / p.phi)
    par = np.array([p.eps, p.alpha2, p.mu, p.phi, inner, p.k1, p.beta1, p.k2, p.beta2, float(literal),
                    p.power_alpha, 7.0])
    U, V = unit_scales(units, scale)
    assert np.allclose(cc.reaching(s, cc.LAW_IDS[law], par, U, V), rho(s), rtol=1e-13, atol=0)


@settings(max_examples=30, deadline=None)
@given(SEEDS)
def test_the_compiled_chain_equals_drakes_inverse_dynamics(model, chain, seed):
    """D a + C(q, v) w + G on the compiled chain = ArmModel.joint_forces (three Drake calls)."""
    rng = np.random.default_rng(seed)
    q, v = random_state(rng)
    w, a = rng.normal(size=(2, 6))
    ref = model.joint_forces(q, v, w, a)
    assert np.allclose(chain.joint_forces(q, v, w, a), ref, rtol=1e-10, atol=1e-9 * np.abs(ref).max())


def test_the_chain_reads_the_models_payload_and_link_masses_and_refuses_a_wrong_one():
    """Another payload and other link masses reach the compiled chain (it is read from the plant),
    and a chain that differs from its plant is refused when checked."""
    from heavyarm.diagrams.recipe.plant import ArmBody
    for body in (ArmBody(payload_weight=0.0), ArmBody(payload_weight=9000.0, link_mass_scales=[1, 2, 0.5, 1, 3, 1])):
        plant = model_plant(body)
        chain = cc.ChainModel(plant, kin.JOINT_NAMES)       # checks itself against Drake
        q, v = random_state(np.random.default_rng(3))
        assert np.allclose(chain.joint_forces(q, v, v, v), ArmModel(plant).joint_forces(q, v, v, v), rtol=1e-10)
    wrong = cc.ChainModel(model_plant(ArmBody(payload_weight=4000.0)), kin.JOINT_NAMES)
    with pytest.raises(ValueError, match="differs from Drake"):
        wrong.check_against(model_plant(ArmBody(payload_weight=4100.0)))


@settings(max_examples=30, deadline=None)
@given(SEEDS, st.sampled_from(["ipsmc", "power", "sign"]), st.sampled_from(["force", "inertia"]),
       st.sampled_from([None, "task", "task_additive"]), st.sampled_from(["si", "mm"]))
def test_the_compiled_update_equals_task_space_law_with_friction_and_the_sensor(model, chain, seed, law, scale,
                                                                               mixing, units):
    """``compiled.update`` = eq. 24/26 of ``task_space_law`` + the friction compensation, its tau_f =
    J_v^T F_f, and the sensor's filter step = (1 - a) z + a (weld_force_in_world + noise)."""
    rng = np.random.default_rng(seed)
    q, v = random_state(rng)
    y_d = kin.task_coordinates(q) + rng.normal(size=6) * 1e-2
    ydot_d, yddot_d = rng.normal(size=(2, 6)) * 0.1
    dF, F_Jc, noise, z = rng.normal(size=(4, 3)) * [10.0, 10.0, 4000.0]
    if not mixing:
        dF = np.zeros(3)
    Lambda = rng.uniform(1e-4, 40.0, size=6)
    friction = (0.1, 0.5, 1e-3)
    S = np.array(PAPER_TASK_S) if mixing else np.ones(6)
    p = ReachingLawParams()
    rho = scaled_reaching_law(make_reaching_law(law, p), units, scale)
    tau, s, J = task_space_law(model, q, v, y_d, ydot_d, yddot_d, Lambda, rho, scale, "tool",
                               S if mixing else None, dF if mixing else None, mixing or "task")
    tau = tau + joint_friction(v, *friction)
    U, V = unit_scales(units, scale)
    par = [p.eps, p.alpha2, p.mu, p.phi, p.mu ** (p.alpha1 - 1.0), p.k1, p.beta1, p.k2, p.beta2, 0.0, p.power_alpha, 0.0]
    alpha, at_rest = 0.27, np.array([0.0, 0.0, 4000.0])
    force = 2 if mixing else 1                 # task mixing: F_f and F_d; else F_f for tau_f = J_v^T F_f
    P = cc.law_constants(chain, Lambda, law, par, U, V, scale, "tool", S, mixing == "task", friction, alpha, at_rest,
                         force, -1 if mixing else 12)
    F_f = rng.normal(size=3) * 100.0
    u = np.concatenate([q, v, y_d, ydot_d, yddot_d, F_f] + ([F_f - dF] if mixing else []))
    held = np.zeros(18)
    z1 = z.copy()
    cc.update(P, u, F_Jc, noise, held, z1, True)
    assert np.allclose(held[:6], tau, rtol=1e-10, atol=1e-9 * np.abs(tau).max())
    assert np.allclose(held[6:12], s, rtol=1e-12, atol=1e-15)
    assert np.allclose(z1, (1 - alpha) * z + alpha * (weld_force_in_world(F_Jc, q, at_rest) + noise),
                       rtol=1e-12, atol=1e-9)
    if not mixing:
        assert np.allclose(held[12:18], J[:3].T @ F_f, rtol=1e-12, atol=1e-9)
    z2 = z.copy()
    cc.update(P, u, np.zeros(3), noise, held, z2, True)    # before the plant's first step: the load at rest
    assert np.allclose(z2, (1 - alpha) * z + alpha * (at_rest + noise), rtol=1e-12)
    z3 = z.copy()
    cc.update(P, u, F_Jc, noise, held, z3, False)          # at initialization the filter is not stepped
    assert np.array_equal(z3, z)


def _run(s, controller, fused, host_filters=True):
    """Every logged signal of a run, each row at its own instant (``figure5.shift_ahead``: a hosted
    impedance filter's x_d is logged a row later than the filter block's, already in place)."""
    from pydrake.systems.analysis import Simulator
    from heavyarm.diagrams.recipe.figure5 import build, shift_ahead
    from heavyarm.diagrams.recipe.parts import read_logs, set_initial_state
    b = build(s, controller, fused=fused, host_filters=host_filters)
    sim = Simulator(b.diagram)
    ctx = sim.get_mutable_context()
    set_initial_state(b.plant, b.plant.GetMyMutableContextFromRoot(ctx), s.trajectory.q_init, b.delays, ctx)
    sim.Initialize()
    sim.AdvanceTo(s.duration)
    return shift_ahead(read_logs(b.loggers, ctx)[1], b.ahead, b.first)


@pytest.mark.parametrize("controller, over", [("ipsmc", {}), ("power", {}), ("sign", {}), ("impedance", {}),
                                              ("ipsmc", {"force.mixing": "additive"}),
                                              ("sign", {"plant.sensors.force_noise": 30.0})])
def test_the_hosted_filters_are_their_blocks_bit_for_bit(controller, over):
    """The impedance filter and the force loop computed in the fused update (``host_impedance``) give
    the run of their C++ blocks exactly: every logged signal equal, bit for bit, over the paper's first
    2 s (the telescopes leave their stops, the plan accelerates, the chattering laws amplify any
    difference of rounding), also under the joint-space mixing (tau_f from the update) and with force
    noise; and the blocks are gone from the hosted diagram.  A sum taken in another order than Drake's
    (C w + D u accumulated in one sum), F_e read after the sensor's filter stepped, or x_d logged a
    row off, each fails it."""
    from heavyarm.diagrams.recipe.figure5 import build
    s = load_scenario("paper", overrides={"duration": 2.0, **over})
    hosted, blocks = _run(s, controller, True), _run(s, controller, True, host_filters=False)
    assert set(hosted) == set(blocks)
    for name in blocks:
        assert np.array_equal(hosted[name], blocks[name]), name
    names = {x.get_name() for x in build(s, controller).diagram.GetSystems()}
    assert not names & {"impedance", "impedance_inputs", "force_loop", "force_loop_inputs"}


@pytest.mark.parametrize("controller", ["ipsmc", "power", "sign", "impedance"])
def test_the_fused_diagram_equals_the_diagram_of_separate_blocks(controller):
    """The paper's first 1.5 s (the telescopes leave their stops, the plan accelerates): state, command
    and every logged signal equal to 1e-9 (relative to each signal's size).  Over the whole 10 s the
    power law's loop amplifies rounding (its gain |s|^-1/2 grows without bound as s -> 0): see
    reports/benchmark.md."""
    s = dataclasses.replace(PAPER, duration=1.5)
    a, b = _run(s, controller, True), _run(s, controller, False)
    assert set(a) == set(b)
    for name in a:
        assert np.allclose(a[name], b[name], rtol=0, atol=1e-9 * max(1.0, np.abs(b[name]).max())), name


def test_the_fused_sensor_keeps_noise_and_the_joint_mixing():
    """Force noise (filtered inside the update), joint noise (the sensor then stays a block, as it
    reads the true state), and the joint-space additive mixing (tau_f from the same update, the
    friction compensation then a block): equal to the separate blocks.  (A measurement delay also
    keeps the sensor a block, since the law then reads a delayed state; the delayed loop amplifies
    rounding about twofold per period at the start, so it is not compared in closed loop.)"""
    for over in ({"plant.sensors.force_noise": 30.0},
                 {"plant.sensors.position_noise_m": 1e-4, "plant.sensors.force_noise": 30.0},
                 {"force.mixing": "additive"}):
        s = load_scenario("paper", overrides={"duration": 0.6, **over})
        a, b = _run(s, "ipsmc", True), _run(s, "ipsmc", False)
        for name in a:
            assert np.allclose(a[name], b[name], rtol=0, atol=1e-9 * max(1.0, np.abs(b[name]).max())), (over, name)


def test_runs_on_two_processes_equal_the_runs_one_by_one():
    """``simulate_many`` on a forked worker gives every controller's result exactly as ``simulate``."""
    from heavyarm.diagrams.run.simulation import simulate, simulate_many
    s = dataclasses.replace(PAPER, duration=0.3)
    names = ["ipsmc", "computed_torque", "impedance"]
    seen = []
    many = simulate_many(s, names, done=lambda c, r: seen.append(c), workers=2)
    assert list(many) == names and sorted(seen) == sorted(names)
    for c in names:
        one = simulate(s, c)
        for k in one.signals:
            assert np.array_equal(many[c].signals[k], one.signals[k]), (c, k)
        assert many[c].metrics.tracking["y"].rms == one.metrics.tracking["y"].rms


def test_the_benchmark_rewrites_its_own_files_and_keeps_foreign_ones(tmp_path):
    """benchmark.json carries the generator mark as a JSON string: a second benchmark into the same
    folder replaces both files; a foreign benchmark.json is refused and left alone."""
    from heavyarm.diagrams.studies.bench_md import check_benchmark_folder, write_benchmark
    from heavyarm.diagrams.output import OutputError
    r = {"date": "d", "scenario": "paper", "duration_s": 1.0, "repeat": 1, "anchor": "a", "controllers": {},
         "machine": {"cpu": "c", "cores": 2, "platform": "p", "python": "3", "drake": "1", "numpy": "2"}}
    write_benchmark(r, tmp_path)
    check_benchmark_folder(tmp_path)                    # its own files: accepted
    write_benchmark({**r, "date": "e"}, tmp_path)
    assert '"date": "e"' in (tmp_path / "benchmark.json").read_text()
    (tmp_path / "benchmark.json").write_text('{"mine": 1}')
    with pytest.raises(OutputError, match="not written by heavyarm"):
        check_benchmark_folder(tmp_path)
    assert (tmp_path / "benchmark.json").read_text() == '{"mine": 1}'


def test_the_fused_place_diagram_equals_the_separate_blocks_through_the_contact_switch():
    """On the bed (issue 13) the supervisor switches the selection at contact; the compiled update takes
    one set of constants per selection it reads.  `place` started hovering over the bed: through the
    touch, the switch of z to force control and the first 0.5 s of the ramp, every logged signal of
    ipsmc equals the diagram of separate plain blocks to 1e-9 (a compiled update that kept the
    position selection, or switched a step late, would differ by the contact force's hundreds of N).
    The forces measured on the bed are the penetration times the bed's stiffness: a state equal to
    1e-9 m moves them by 4 k x 1e-9 m = 0.02 N, their tolerance."""
    from heavyarm.diagrams.scenario import load_scenario
    base = load_scenario("place")
    s = load_scenario("place", overrides={"trajectory.q_init": list(base.trajectory.q_end),
                                          "trajectory.plan_duration": 0.5, "place.descend_duration": 1.0,
                                          "place.lift_time": 9.0, "duration": 4.0})
    a, b = _run(s, "ipsmc", True), _run(s, "ipsmc", False)
    assert b["contact"][4].max() >= 2, "the run must reach the force ramp (phase 2) for the test to mean anything"
    from heavyarm.diagrams.recipe.bed import combined_stiffness
    stiff = 4 * combined_stiffness(s.place.bed.stiffness) * 1e-9
    for name in a:
        tol = stiff if name in ("F_e", "F_contact", "contact") else 1e-9 * max(1.0, np.abs(b[name]).max())
        assert np.allclose(a[name], b[name], rtol=0, atol=tol), name


@settings(max_examples=10, deadline=None)
@given(SEEDS)
def test_task_kinematics_of_many_rows_is_each_rows_own(seed):
    """``kinematics.task_kinematics_many`` (the logs' x_e and eq. 40's D_x) returns, bit for bit, what
    ``task_kinematics`` returns row by row, for a log's non-contiguous state columns too (a loop that
    mixed up rows, or a copy that reordered a strided input, would not)."""
    rng = np.random.default_rng(seed)
    states = np.concatenate([np.array([random_state(rng)[0] for _ in range(7)]), rng.normal(size=(7, 6))], axis=1)
    for frame in ("tool", "flange"):
        Y, J = kin.task_kinematics_many(states[:, :6], frame)
        assert Y.shape == (7, 6) and J.shape == (7, 6, 6)
        for k in range(7):
            y, Jk = kin.task_kinematics(states[k, :6], frame)
            assert np.array_equal(Y[k], y) and np.array_equal(J[k], Jk)
    assert kin.task_kinematics_many(np.zeros((0, 6)))[0].shape == (0, 6)


def test_the_paper_diagram_runs_the_specialised_update():
    """The fused paper diagram's position loop runs ``_compiled_step``'s closure hosting the filters
    once initialized (a condition that sent it back to the general ``_update_compiled`` would cost only
    speed, and no equivalence test would see it), and the place diagram, which reads the supervisor's
    selection, the general one."""
    from pydrake.systems.analysis import Simulator
    from heavyarm.diagrams.recipe.figure5 import build
    for name, special in (("paper", True), ("place", False)):
        st = build(load_scenario(name), "ipsmc")
        sim = Simulator(st.diagram)
        sim.Initialize()
        loop = st.diagram.GetSubsystemByName("position_loop")
        assert ("_compiled_step.<locals>.hosting" in loop._step[0].__qualname__) is special, name


@settings(max_examples=10, deadline=None)
@given(SEEDS)
def test_the_plan_image_of_many_samples_is_each_samples_own(seed):
    """``compiled.task_reference_parts_many`` and ``parts.sample_plan`` (the plan's x_r, xdot_r, xddot_r
    and F_d = m (xddot_r + g z) at every control instant) against ``trajectory.task_reference`` sample
    by sample, at random joint points, rates and accelerations: equal to 1e-13 (the compiled Jacobian's
    sin and cos and numpy's differ in the last bit); a swapped qd/qdd, a missing Jdot qd term or a row
    mix-up would not be."""
    from heavyarm.systems import trajectory
    from heavyarm.systems.force import expected_payload_force
    from heavyarm.diagrams.recipe import parts
    rng = np.random.default_rng(seed)
    Q = np.array([random_state(rng)[0] for _ in range(5)])
    QD, QDD = rng.normal(size=(5, 6)), rng.normal(size=(5, 6))
    Y, J, H = cc.task_reference_parts_many(Q, QD, True)
    for k in range(5):
        assert np.allclose(Y[k], kin.task_coordinates(Q[k], "tool"), rtol=1e-13, atol=1e-13)
        assert np.allclose(J[k], kin.task_jacobian(Q[k], "tool"), rtol=1e-13, atol=1e-13)
        assert np.allclose(H[k], kin.task_hessian_bilinear(Q[k], QD[k], QD[k], "tool"), rtol=1e-13, atol=1e-12)
    plan = lambda t: (Q[int(round(t / 0.5))], QD[int(round(t / 0.5))], QDD[int(round(t / 0.5))])
    times, rows = parts.sample_plan(plan, 1.5, 0.5, 300.0)
    assert rows.shape == (39, 5) and np.allclose(times, 0.5 * np.arange(5))
    for k in range(5):
        x = trajectory.task_reference(*plan(times[k]))
        expect = np.concatenate([*plan(times[k]), *x, expected_payload_force(x[2], 300.0)])
        assert np.allclose(rows[:, k], expect, rtol=1e-13, atol=1e-12)


def test_the_paper_plans_samples_are_the_per_sample_functions_bit_for_bit():
    """On the plans of every committed report (the telescopes move, the luff, slew and wrist hold
    still) ``parts.sample_plan`` gives exactly the rows of the per-sample ``trajectory.task_reference``
    loop it replaced, so no committed result moved when it came in."""
    from heavyarm.systems import trajectory
    from heavyarm.systems.force import expected_payload_force
    from heavyarm.diagrams.recipe import figure5, parts
    for name in ("paper", "place"):
        s = load_scenario(name)
        plan = figure5.plan_of(s)
        times, rows = parts.sample_plan(plan, 3.0, s.time_step, 400.0)
        ref = np.empty_like(rows)
        for k, t in enumerate(times):
            q, qd, qdd = plan(t)
            x, xd, xdd = trajectory.task_reference(q, qd, qdd)
            ref[:, k] = np.concatenate([q, qd, qdd, x, xd, xdd, expected_payload_force(xdd, 400.0)])
        assert np.array_equal(rows, ref), name
