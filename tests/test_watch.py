"""The run's watch (``simulation._Monitor.judge``): each reason it stops a run for, at the instant and
on the joint the rules of its docstring name, against states built by hand from Table 1's limits."""
import numpy as np
import pytest
from types import SimpleNamespace

from heavyarm.diagrams.run import simulation as sim
from heavyarm.systems.kinematics import JOINT_NAMES, Q_LOWER, Q_UPPER

DT = 0.001


MID = 0.5 * (np.asarray(Q_LOWER) + np.asarray(Q_UPPER))     # every joint mid-range (home rests on three stops)


def monitor(plan_q=None):
    plan = np.tile(MID[:, None], (1, 2001)) if plan_q is None else plan_q
    station = SimpleNamespace(plant=None, actuated=None, loggers=None, limits=np.full(6, 100.0),
                              plan_rows=np.vstack([plan, np.zeros((6, plan.shape[1]))]))
    return sim._Monitor(station, None, "ipsmc", 2.0, DT, None)


def state(q):
    return np.concatenate([q, np.zeros(6)])


def test_a_sound_state_passes_and_nan_stops():
    m = monitor()
    assert m.judge(0.0, state(MID), None) is None
    bad = state(MID)
    bad[8] = np.nan
    assert m.judge(0.01, bad, None) == "NaN in the state"
    bad[8] = np.inf
    assert monitor().judge(0.01, bad, None) == "NaN in the state"


@pytest.mark.parametrize("joint", range(6))
def test_leaving_the_range_by_more_than_the_slack_names_the_joint(joint):
    q = np.array(MID, float)
    q[joint] = Q_UPPER[joint] + 0.5 * sim.LIMIT_SLACK        # inside the slack: still sound
    assert monitor().judge(0.0, state(q), None) is None
    q[joint] = Q_LOWER[joint] - 2 * sim.LIMIT_SLACK
    assert monitor().judge(0.0, state(q), None) == f"joint {joint + 1} left its range"


def test_a_joint_on_a_stop_the_plan_does_not_go_to_stops_the_run_after_stop_time():
    """q4 rests on its lower stop while the plan holds it mid-range: the watch counts checks of 10 ms
    and stops on the first check past STOP_TIME (0.2 s: the 21st consecutive check)."""
    m, q = monitor(), np.array(MID, float)
    q[3] = Q_LOWER[3]
    limit = int(round(sim.STOP_TIME / 0.01))
    for k in range(limit):
        assert m.judge(0.01 * k, state(q), None) is None, k
    why = m.judge(0.01 * limit, state(q), None)
    assert why == f"{JOINT_NAMES[3]} rests on its lower stop, where the plan does not go, for 0.2 s"


def test_leaving_the_stop_resets_the_count_and_a_plan_on_the_stop_is_no_divergence():
    m, q = monitor(), np.array(MID, float)
    q[4] = Q_UPPER[4]
    for k in range(15):
        assert m.judge(0.01 * k, state(q), None) is None
    off = q.copy()
    off[4] = Q_UPPER[4] - 10 * sim.ON_STOP
    assert m.judge(0.15, state(off), None) is None       # off the stop: the count starts again
    for k in range(16, 36):         # 20 checks on the stop again: not yet past 0.2 s
        assert m.judge(0.01 * k, state(q), None) is None, k
    assert "upper stop" in m.judge(0.36, state(q), None)
    plan = np.tile(np.asarray(MID, float)[:, None], (1, 2001))
    plan[4] = Q_UPPER[4]                                # the plan goes to the stop: resting there is meant
    m = monitor(plan)
    assert all(m.judge(0.01 * k, state(q), None) is None for k in range(60))


def test_saturation_more_than_half_the_time_after_one_second_stops():
    m = monitor()
    tau = np.zeros((1501, 6))
    tau[:, 2] = 150.0           # above the 100 N m limit
    assert m.judge(0.5, state(MID), lambda: tau) is None      # before 1 s: not judged
    assert m.judge(1.0, state(MID), lambda: tau) == "actuators saturated more than half of the time"
    m, tau[:, 2] = monitor(), 50.0
    m.judge(0.5, state(MID), lambda: tau)
    assert m.judge(1.0, state(MID), lambda: tau) is None


def _advance_to_each_instant(simulator, m, until):
    """The reference watch: the simulator advanced to each instant k period <= until in turn and the
    plant's own state judged there (``_Monitor.check``), as the watch ran before it read its logs."""
    ctx = simulator.get_context()
    while m.reason is None and m.next_check * m.period <= until:
        if ctx.get_time() < m.next_check * m.period:
            simulator.AdvanceTo(m.next_check * m.period)
        m.check(ctx)
        m.next_check += 1
    if m.reason is None and ctx.get_time() < until:
        simulator.AdvanceTo(until)


@pytest.mark.parametrize("name, controller, T", [("paper", "computed_torque", 0.35), ("paper", "ipsmc", 0.35),
                                                 ("paper_flexible", "ipsmc", 0.25), ("paper_si_literal", "ipsmc", 0.6)])
def test_the_logged_instants_are_judged_as_the_plant_at_each_instant(monkeypatch, name, controller, T):
    """``advance_watched`` advances 0.1 s at a time and judges the instants inside a chunk from the
    state's and the commands' logs: every instant gets the same state, bit for bit, and the same
    commands as when the simulator stops at each instant and the plant is read there (computed
    torque's continuous PID, a flexible boom whose actuated state is picked from the plant's, and
    ``paper_si_literal``, which the watch stops at 0.46 s, inside a chunk: the same message, and the
    logs end at that instant as they did).  A row read one period off, or the wrong rows of the
    shared logger, would hand the judge another state."""
    import dataclasses
    from heavyarm.diagrams.scenario import load_scenario
    s = dataclasses.replace(load_scenario(name), duration=T)
    judge = sim._Monitor.judge
    runs = []
    for advance in (_advance_to_each_instant, sim.advance_watched):
        seen = []

        def recording(self, t, x, tau_cmd):
            seen.append((t, list(x), None if tau_cmd is None else np.array(tau_cmd()).tolist()))
            return judge(self, t, x, tau_cmd)
        monkeypatch.setattr(sim._Monitor, "judge", recording)
        monkeypatch.setattr(sim, "advance_watched", advance)
        runs.append((sim.simulate(s, controller), seen))
    (ref, ref_seen), (got, got_seen) = runs
    assert [t for t, *_ in got_seen] == [t for t, *_ in ref_seen]
    assert got_seen == ref_seen
    assert got.message == ref.message and np.array_equal(got.t, ref.t)
    assert all(np.array_equal(got[n], ref[n]) for n in ref.signals)
    if name == "paper_si_literal":
        assert not got.success and got.t[-1] == pytest.approx(0.46) and "at t = 0.460 s" in got.message


@pytest.mark.parametrize("dt", [0.0015, 0.0001])
def test_every_instant_is_judged_on_its_own_logged_row_at_any_time_step(monkeypatch, dt):
    """At a time step where k * period and Drake's step times round apart (1.5 ms: just past a step, so
    advancing to an instant stops a step later; 0.1 ms: just before one, so its row is not logged when
    the simulator stops there), each instant k is judged on the state logged at control instant
    k * rows_per_check, chunk ends too (from the plant, where the row is not logged yet, whose state is
    then that row's): one run judges its instants alike."""
    import dataclasses
    from heavyarm.diagrams.scenario import load_scenario
    s = dataclasses.replace(load_scenario("paper"), duration=0.25, time_step=dt)
    judge, seen = sim._Monitor.judge, []

    def recording(self, t, x, tau_cmd):
        seen.append((t, list(x)))
        return judge(self, t, x, tau_cmd)
    monkeypatch.setattr(sim._Monitor, "judge", recording)
    r = sim.simulate(s, "ipsmc")
    per = max(1, int(round(sim.MONITOR_PERIOD / dt)))
    period = per * dt
    assert len(seen) == sum(1 for k in range(1000) if k * period <= 0.25)
    for k, (t, x) in enumerate(seen):
        assert t == k * period
        assert x == r["state"][k * per].tolist(), k
