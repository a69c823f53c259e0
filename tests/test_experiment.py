"""The paper's experiment end to end: scenarios, diagram, metrics, report, CLI errors."""
import dataclasses
import json
import subprocess
import sys

import numpy as np
import pytest

from conftest import ROOT
from heavyarm.diagrams import load_scenario, simulate
from heavyarm.diagrams.report.compare import compare
from heavyarm.diagrams.report.series import recompute_metrics
from heavyarm.diagrams.scenario import SCENARIO_DIR

PAPER = load_scenario("paper")


def test_scenarios_load_and_paper_values():
    s = PAPER
    assert s.duration == 10.0 and s.plant.payload_weight == s.controller_model.payload_weight == 4000.0
    p = s.sliding_mode.laws
    assert (p.eps, p.alpha1, p.alpha2, p.mu, p.phi, p.k1, p.k2, p.beta1, p.beta2) == (35, .25, .5, .01, .1, 5, 5, 3, 2)
    assert s.sliding_mode.Lambda == 1e-4 and (s.plant.f_v, s.plant.f_s) == (0.1, 0.5)
    for name in ("paper_tuned", "paper_cubic", "paper_si_literal"):
        load_scenario(name)
    assert load_scenario(str(SCENARIO_DIR / "paper.yaml")) == s


def test_compare_writes_every_file_and_metrics_recompute(tmp_path):
    out = tmp_path / "rep"
    compare(PAPER, out, ["ipsmc", "computed_torque"], duration=0.3)
    for f in ("report.md", "report.html", "metrics.json", "metrics.csv", "scenario.yaml",
              "series_ipsmc.npz", "series_computed_torque.npz", "figures/fig07_joint_plan.png",
              "figures/fig08_cartesian_path.png", "figures/fig09_x_tracking.png", "figures/fig10_y_tracking.png",
              "figures/fig11_z_tracking.png", "figures/fig12_control_forces.png", "figures/fig13_sliding_variable.png"):
        assert (out / f).is_file(), f
    stored = json.loads((out / "metrics.json").read_text())
    assert recompute_metrics(out) == stored
    assert "The paper's claims" in (out / "report.md").read_text()
    assert [p.name for p in tmp_path.iterdir()] == ["rep"]      # no temporary folder left behind


def test_same_seed_same_result():
    s = dataclasses.replace(PAPER, disturbance=dataclasses.replace(PAPER.disturbance, noise_std=5.0))
    a = simulate(s, "ipsmc", duration=0.3)
    b = simulate(s, "ipsmc", duration=0.3)
    assert set(a.signals) == set(b.signals)
    for k in a.signals:
        assert np.array_equal(a.signals[k], b.signals[k])
    c = simulate(dataclasses.replace(s, seed=1), "ipsmc", duration=0.3)
    assert not np.array_equal(a["tau"], c["tau"])


def test_computed_torque_tracks_plan_without_disturbance():
    s = dataclasses.replace(PAPER, disturbance=dataclasses.replace(PAPER.disturbance, enabled=False),
                            plant=dataclasses.replace(PAPER.plant, f_v=0.0, f_s=0.0))
    r = simulate(s, "computed_torque", duration=3.0)
    assert r.success and r.message == "finished"
    for ax in "xyz":
        assert np.abs(r.tracking_error(ax)).max() < 1e-3


def test_sign_law_chatters_more_than_ipsmc_on_paper():
    m = {c: simulate(PAPER, c, duration=3.0).metrics for c in ("ipsmc", "sign")}
    tv = {c: sum(x.tv_per_s for x in m[c].chattering.values()) for c in m}
    assert m["sign"].success and m["ipsmc"].success
    assert tv["sign"] > 2 * tv["ipsmc"]
    assert m["sign"].chattering_index > m["ipsmc"].chattering_index


BAD = [
    ("unknown_key: 1\n", "unknown_key"),
    ("duration: ten\n", "duration"),
    ("sliding_mode:\n  laws:\n    mu: 1.5\n", "sliding_mode.laws.mu = 1.5"),
    ("sliding_mode:\n  laws:\n    phi: 0.7\n", "sliding_mode.laws.phi = 0.7"),
    ("trajectory:\n  q_end: [0.0, 3.14159, -1.5708, 7.5, 14.1, -1.5708]\n", "trajectory.q_end[3] = 7.5"),
    ("impedance:\n  K_d: .nan\n", "impedance.K_d"),
]


@pytest.mark.parametrize("text,needle", BAD)
def test_bad_scenario_exits_2_with_one_line(tmp_path, text, needle):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    out = tmp_path / "out"
    out.mkdir()
    (out / "keep.txt").write_text("old")
    p = subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", "compare", str(f), "--out", str(out)], cwd=ROOT,
                       capture_output=True, text=True)
    assert p.returncode == 2
    lines = p.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in p.stderr
    assert str(f) in lines[0] and needle in lines[0]
    assert [x.name for x in out.iterdir()] == ["keep.txt"]


def test_divergence_is_reported():
    r = simulate(load_scenario("paper_si_literal"), "ipsmc", duration=2.0)
    assert not r.success and " at t = " in r.message and r.metrics.message == r.message
    assert r.t[-1] < 2.0        # the monitor stopped the run


def test_the_run_is_watched_every_10_ms_of_simulated_time(monkeypatch):
    """The watch (simulation._Monitor.judge, from the log or the plant) judges t = 0, 0.01, 0.02, ...
    exactly, each once and in order, also in the computed-torque diagram, whose PID's continuous state
    makes the simulator take about 3 more steps a second than there are 1 ms periods (a check counted
    in steps, as a Simulator monitor would count them, drifts off the 10 ms grid: 6.008 s instead of
    6.000 s at 6 s); a diverging run stops at the check that sees it, on that grid, with its logs
    ending there (the simulator itself has run on to the end of its chunk of 0.1 s)."""
    from heavyarm.diagrams.run import simulation
    seen = []
    judge = simulation._Monitor.judge

    def recording(self, t, x, tau_cmd):
        seen.append(t)
        return judge(self, t, x, tau_cmd)
    monkeypatch.setattr(simulation._Monitor, "judge", recording)
    simulate(PAPER, "computed_torque", duration=0.5)
    assert np.allclose(seen, 0.01 * np.arange(51), rtol=0, atol=1e-12)
    seen.clear()
    r = simulate(load_scenario("paper_si_literal"), "ipsmc", duration=2.0)
    stop = float(r.message.rsplit("t = ", 1)[1].split()[0])
    assert not r.success and seen[-1] == pytest.approx(stop, abs=1e-9) == pytest.approx(r.t[-1], abs=1e-9)
    assert abs(stop / 0.01 - round(stop / 0.01)) < 1e-6


def test_committed_report_reproduces():
    folder = ROOT / "reports" / "paper"
    stored = json.loads((folder / "metrics.json").read_text())
    # as stored now (10 significant digits, run.metrics.stable): a report written before the rounding
    # reproduces too, to its 10th digit
    from heavyarm.diagrams.run.metrics import stable
    assert recompute_metrics(folder) == stable(stored)
    r = simulate(PAPER, "ipsmc")
    ours = r.metrics.tracking
    for ax in "xyz":
        assert ours[ax].rms == pytest.approx(stored["ipsmc"]["tracking"][ax]["rms"], rel=1e-9, abs=1e-12)
