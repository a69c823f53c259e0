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
