"""The valve machine in the recipe (issue 22): the rest state, the timing behind a discrete actuator
block, the convergence of the drives' sub-steps, and the logged hydraulic signals."""
import dataclasses

import numpy as np
import pytest

from heavyarm.diagrams import load_scenario, simulate
from heavyarm.diagrams.recipe import figure5


def _rms(r, axis):
    return float(np.sqrt(np.mean(r.tracking_error(axis) ** 2)))


def test_the_valves_hold_the_arm_at_rest_from_the_start():
    """Held at its start with no disturbance and exact transducers, the arm does not move: the drives
    start at their rest state (spools off centre by what the leakage needs) and the actuator level
    holds it.  Starting the spools centred, the lift would sink by the leakage."""
    s = load_scenario("paper_hydraulic", overrides={
        "duration": 0.5, "disturbance.enabled": False, "plant.sensors.pressure_noise": 0.0,
        "trajectory.q_end": list(load_scenario("paper").trajectory.q_init)})
    r = simulate(s, "computed_torque")
    assert np.abs(r["state"][:, :6] - np.asarray(s.trajectory.q_init)).max() < 1e-6


@pytest.fixture(scope="module")
def timing_runs():
    out = {}
    for name in ("paper_lag", "paper_hydraulic"):
        s = load_scenario(name, overrides={"duration": 4.5})
        controllers = ("computed_torque", "impedance") + (("vdc",) if name == "paper_hydraulic" else ())
        out[name] = {c: simulate(s, c) for c in controllers}
    return out


@pytest.mark.parametrize("name", ["paper_lag", "paper_hydraulic"])
def test_computed_torque_and_its_twin_track_alike_behind_discrete_actuators(timing_runs, name):
    """Behind a discrete actuator block (the lag, the valves) computed torque reads the plan ahead and
    holds its command a period, as the discrete loops do: its Y error is then within 10 % of the
    impedance baseline's.  Without (figure5's ``held``) it tracked one period late: paper_lag Y 1.68 mm
    against 0.080 mm over 5 s, paper_hydraulic 3.44 against 1.82."""
    ct, imp = _rms(timing_runs[name]["computed_torque"], "y"), _rms(timing_runs[name]["impedance"], "y")
    assert abs(ct - imp) < 0.1 * imp, (ct, imp)


def test_vdc_tracks_as_computed_torque_behind_the_valves(timing_runs):
    """vdc is computed torque plus C(q, qdot)(qdot_r - qdot) at the same omega_n (docs/vdc.md), and behind
    the valves both reach the same actuator level at the same instant: over 4.5 s of paper_hydraulic
    their tool errors agree: Y (the telescopes' seal friction over the stiffness omega_n^2 M, the same in
    both) within 1 %, X and Z (9 um and 0.3 mm, where the power-neutral C s term shows) within 3 %; measured
    over 4.5 s: Y 1.8005 mm both (2e-5 apart), X -1.2 %, Z -1.6 %.  The 13x better vdc once quoted (Y
    0.119 mm) was vdc on the lag machine, then named paper_hydraulic (docs/hydraulics.md section 11).
    Fails when vdc reads the plan a period late or skips the valves."""
    ct, vdc = timing_runs["paper_hydraulic"]["computed_torque"], timing_runs["paper_hydraulic"]["vdc"]
    for axis, tol in (("x", 0.03), ("y", 0.01), ("z", 0.03)):
        a, b = _rms(ct, axis), _rms(vdc, axis)
        assert abs(a - b) < tol * a, (axis, a, b)


def test_halving_the_drives_sub_step_changes_tracking_by_under_one_percent():
    """Convergence of the drives' integration (docs/hydraulics.md section 4): 4, 8 and 16 sub-steps a
    period on the first 4.5 s of paper_hydraulic (q4 reaches 1.4 m/s); the tracking error's RMS per
    axis moves by less than 1 % from 8 to 16."""
    base = load_scenario("paper_hydraulic", overrides={"duration": 4.5})
    rms = {}
    for n in (8, 16):
        s = dataclasses.replace(base, plant=dataclasses.replace(
            base.plant, actuators=dataclasses.replace(base.plant.actuators, substeps=n)))
        r = simulate(s, "computed_torque")
        rms[n] = np.array([_rms(r, a) for a in "xyz"])
    change = np.abs(rms[8] - rms[16]) / rms[16]
    assert change.max() < 0.01, (rms, change)


def test_a_hydraulic_run_logs_pressures_commands_and_flows():
    """The logged hydraulic signals (figure5.SIGNALS["hydraulics"]): at rest the pressures hold the
    joints' gravity (p_A A_A - p_B A_B = tau_g / J) and the valves are nearly centred."""
    s = load_scenario("paper_hydraulic", overrides={"duration": 0.05, "plant.sensors.pressure_noise": 0.0})
    r = simulate(s, "impedance")
    h = r["hydraulics"]
    cols = figure5.SIGNALS["hydraulics"][0]
    assert h.shape[1] == len(cols) == 42
    p_A, p_B, u = h[0, :6], h[0, 6:12], h[0, 12:18]
    assert np.all(np.abs(u) < 0.01) and np.all(p_A > 0) and np.all(p_B > 0)
    from heavyarm.systems import drives as dr, hydraulics as hy
    P = dr.drive_table()
    hold = figure5.holding_force(s.plant, s.trajectory.q_init)
    F = p_A * P[:, hy.A_A] - p_B * P[:, hy.A_B]
    J = np.array([hy.joint_map(P[i], s.trajectory.q_init[i])[1] for i in range(6)])
    assert np.allclose(F * J, hold, rtol=1e-3, atol=1.0)


def test_a_load_the_drives_cannot_hold_is_refused_in_one_line(capsys):
    """A payload inside plant.payload_weight's bound (1e5 N) that the valves cannot hold at q_init
    (60 kN: the luff would need 7.7e5 N at rest) is bad input: exit 2 and one line naming the key and
    the value, as every other, not a traceback from the build; the paper's 4000 N load still loads."""
    from heavyarm.diagrams.cli.main import main
    from heavyarm.diagrams.scenario import ScenarioError
    assert main(["run", "paper_hydraulic", "--set", "plant.payload_weight=60000", "--duration", "0.01"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "plant.payload_weight = 60000" in err[0] and "cannot hold" in err[0]
    with pytest.raises(ScenarioError):
        load_scenario("paper_hydraulic", overrides={"plant.payload_weight": 60000.0})
    assert load_scenario("paper_hydraulic").plant.payload_weight == pytest.approx(4000.0)
