"""Fair in time (issue 20): every controller compares the state and the reference of the same instant.

Drake orders a discrete plant and a discrete controller at the same period so that the controller's
event at t_n reads the state the plant has just stepped to, x(t_{n+1})
(tests/test_recipe.py::test_control_timing_the_command_from_a_state_drives_the_next_plant_step).
Fed the plan sample of t_n, every discrete loop tracked the plan one period late, a bias of v dt
(1.4 mm RMS in Y on the paper plan) that computed torque, a continuous controller reading x(t_n)
at t_n, does not have.  These tests would catch the loops (or the logs) falling back to that."""
import dataclasses

import numpy as np
import pytest

from heavyarm.diagrams import load_scenario, simulate
from heavyarm.systems import kinematics as kin

PAPER = load_scenario("paper")


@pytest.fixture(scope="module")
def paper_runs():
    s = dataclasses.replace(PAPER, duration=5.0)      # the fastest part of the motion (q4 at 1.5 m/s at 4.1 s)
    return {c: simulate(s, c) for c in ("computed_torque", "impedance", "ipsmc", "power", "sign")}


def _rms(r, axis):
    return float(np.sqrt(np.mean(r.tracking_error(axis) ** 2)))


def test_the_impedance_baseline_tracks_as_computed_torque_does(paper_runs):
    """The impedance baseline is the task-space twin of computed torque (the same model, the same
    critically damped bandwidth omega_n): with both reading the plan of the instant of their state,
    they track Y alike.  One period late, the impedance baseline's Y error was 15 times larger."""
    ct, imp = _rms(paper_runs["computed_torque"], "y"), _rms(paper_runs["impedance"], "y")
    assert abs(imp - ct) < 0.1 * ct, (imp, ct)


@pytest.mark.parametrize("controller", ["ipsmc", "power", "sign", "impedance"])
def test_the_logged_s_is_the_surface_of_the_same_instant(paper_runs, controller):
    """Row k of the log holds the state x(t_k), the reference x_d(t_k), xdot_d(t_k) and the surface s
    of eq. 17 that the loop computed from them: s = (xdot_d - J_y v) + Lambda (x_d - y(q)), both at
    t_k.  With the reference of t_{k-1} (the lag) the definition misses by about v dt Lambda + a dt."""
    r = paper_runs[controller]
    s = load_scenario("paper")
    Lam = s.baselines.omega_n if controller == "impedance" else s.sliding_mode.Lambda
    x = r["state"]
    y, J = kin.task_kinematics_many(x[:, :6])
    ydot = np.einsum("kij,kj->ki", J, x[:, 6:])
    x_d, xdot_d = r["x_d"], r["xdot_d"]
    same = (xdot_d - ydot) + Lam * (x_d - y)
    late = (xdot_d[:-1] - ydot[1:]) + Lam * (x_d[:-1] - y[1:])
    k = slice(2, None)
    err_same = np.abs(r["s"][k] - same[k]).max()
    err_late = np.abs(r["s"][k] - late[1:]).max()
    assert err_same < 1e-7, err_same
    assert err_late > 1e3 * max(err_same, 1e-12)
    # and the reference of row k is the plan of t_k (x_r, logged from the plan of each instant) up to the
    # impedance filter's compliant offset, far below the plan's step of one period (v dt, 1.5 mm)
    step = np.abs(np.diff(r["x_r"][:, 1])).max()
    assert step > 1e-3 and np.abs(x_d[:, 1] - r["x_r"][:, 1]).max() < 0.05 * step
