"""The second engine (issue 25; docs/mujoco.md): the MuJoCo model of the same URDF against Drake's plant,
the closed loop on MuJoCo against the Drake diagram's logs, the refusals, `verify` and `--engine`."""
import dataclasses
import importlib.util

import numpy as np
import pytest

mujoco = pytest.importorskip("mujoco")

from heavyarm.diagrams.cli.main import main  # noqa: E402
from heavyarm.diagrams.recipe.mujoco_arm import make_mujoco_arm  # noqa: E402
from heavyarm.diagrams.recipe.plant import make_model_plant  # noqa: E402
from heavyarm.diagrams.run.simulation import simulate  # noqa: E402
from heavyarm.diagrams.scenario import ScenarioError, load_scenario  # noqa: E402
from heavyarm.systems.kinematics import Q_LOWER, Q_UPPER  # noqa: E402


@pytest.mark.parametrize("payload_mass, scales", [(None, None), (611.6, [1.2, 0.9, 1.1, 1.0, 0.8, 1.3])])
def test_mass_matrix_bias_and_gravity_agree_with_drake(payload_mass, scales):
    """M(q), the bias C(q, v) v and the gravity forces of the two engines at random states, to 1e-10
    relative: the same bodies, inertias and joints from the same URDF (a payload or link scale not
    passed to MuJoCo, a merged or lost payload body, a gravity of the wrong sign all fail)."""
    m, d, _ = make_mujoco_arm(1e-3, payload_mass, scales)
    plant = make_model_plant(payload_mass, scales)
    ctx = plant.CreateDefaultContext()
    rng = np.random.default_rng(25)
    for _ in range(25):
        q = rng.uniform(Q_LOWER, Q_UPPER)
        v = rng.normal(size=6) * [0.3, 0.1, 0.2, 1.5, 1.5, 0.3]
        plant.SetPositions(ctx, q)
        plant.SetVelocities(ctx, v)
        M, Cv, tau_g = plant.CalcMassMatrix(ctx), plant.CalcBiasTerm(ctx), plant.CalcGravityGeneralizedForces(ctx)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        M_mj = np.zeros((6, 6))
        mujoco.mj_fullM(m, d, M_mj)
        bias = d.qfrc_bias.copy()                   # MuJoCo: C v - tau_g
        d.qvel[:] = 0.0
        mujoco.mj_forward(m, d)
        gravity = -d.qfrc_bias.copy()
        assert np.abs(M_mj - M).max() <= 1e-10 * np.abs(M).max()
        assert np.abs(gravity - tau_g).max() <= 1e-10 * np.abs(tau_g).max()
        assert np.abs((bias + gravity) - Cv).max() <= 1e-10 * max(np.abs(Cv).max(), 1.0)


def _both(name, controller, overrides=()):
    s = load_scenario(name, overrides=[(k, v, "test") for k, v in overrides])
    return (simulate(dataclasses.replace(s, engine="drake"), controller),
            simulate(dataclasses.replace(s, engine="mujoco"), controller))


def _tool_gap(a, b):
    assert len(a.t) == len(b.t) and a.success and b.success
    return np.abs(a.tool_position() - b.tool_position()).max()


def test_closed_loop_agrees_with_drake_to_1e_9_m_without_f_dis():
    """ipsmc on `paper` with f_dis off, the whole 10 s: the tool point and every logged signal of the
    loop (x_d, s, F_e, the command) equal to Drake's to rounding (a period's offset of the plan, of the
    impedance filter's or the sensor's first step, the weld reaction taken at the wrong pose, the plant's
    friction left out: each parts them by more)."""
    drake, mj = _both("paper", "ipsmc", [("disturbance.enabled", False)])
    assert _tool_gap(drake, mj) < 1e-9
    assert np.abs(drake["state"] - mj["state"]).max() < 1e-9
    for name, tol in (("x_d", 1e-9), ("s", 1e-9), ("F_e", 1e-6), ("tau_cmd", 1e-4)):   # N: 1e-10 relative
        assert np.abs(drake[name] - mj[name]).max() < tol, name
    assert abs(drake.metrics.tracking["y"].rms - mj.metrics.tracking["y"].rms) < 1e-12


@pytest.mark.parametrize("controller", ["ipsmc", "computed_torque", "impedance"])
def test_closed_loop_agrees_with_drake_to_1e_6_m_on_paper(controller):
    """`paper` as it is (f_dis on, the telescopes starting on their stops), the whole 10 s: within 1e-6 m
    (measured: 1e-14 m; `power` and `sign` part by rounding growth and at the stops, docs/mujoco.md)."""
    drake, mj = _both("paper", controller)
    assert _tool_gap(drake, mj) < 1e-6


def test_lag_actuators_agree_with_drake():
    """The `lag` drives (paper_lag: 20 ms, 5 limits/s) behind computed torque, whose block reads the
    plan of its event's stamp (one period behind the state): the MuJoCo stage steps as Drake's block."""
    drake, mj = _both("paper_lag", "computed_torque", [("duration", 2.0)])
    assert _tool_gap(drake, mj) < 1e-9
    assert np.abs(drake["tau"] - mj["tau"]).max() < 1e-6


@pytest.mark.parametrize("name, overrides, key", [
    ("paper_flexible", [], "plant.boom.model"),
    ("place", [], "place.enabled"),
    ("paper", ["--set", "plant.sensors.force_noise=5"], "plant.sensors"),
    ("paper_si", [], "force.mixing"),
    ("paper", ["--set", "controller_model.boom.compensation=model"], "controller_model.boom.compensation"),
    ("paper", ["--set", "plant.inclinometer.enabled=true"], "plant.inclinometer.enabled"),
])
def test_unsupported_scenarios_are_refused_in_one_line(name, overrides, key, capsys):
    """What the MuJoCo engine does not build: exit 2, one line naming the file, the key and the value."""
    assert main(["run", name, "--engine", "mujoco", *overrides]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and key in err[0] and "engine: drake" in err[0] and "Traceback" not in err[0]


def test_without_the_package_one_line(monkeypatch, capsys):
    """engine = mujoco without the mujoco package: exit 2, the line says how to install it."""
    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec", lambda n, *a: None if n == "mujoco" else real(n, *a))
    assert main(["run", "paper", "--engine", "mujoco", "--duration", "0.01"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install -e '.[mujoco]'" in err[0]
    with pytest.raises(ScenarioError):
        load_scenario("paper", overrides={"engine": "mujoco"})


def test_verify_writes_its_report(tmp_path, capsys):
    """`heavyarm verify`: both engines, a report with the agreement per controller and a verdict; a folder
    that is not heavyarm's is left alone."""
    out = tmp_path / "verify"
    assert main(["verify", "paper", "--duration", "0.3", "--controllers", "ipsmc", "sign", "--out", str(out)]) == 0
    text = (out / "verify.md").read_text()
    assert "| ipsmc |" in text and "| agree |" in text
    import json
    data = json.loads((out / "verify.json").read_text())
    assert data["controllers"]["ipsmc"]["tool_max_m"] < 1e-12
    mine = tmp_path / "mine"
    mine.mkdir()
    (mine / "notes.txt").write_text("keep")
    assert main(["verify", "paper", "--duration", "0.1", "--controllers", "ipsmc", "--out", str(mine)]) == 2
    assert (mine / "notes.txt").read_text() == "keep" and not (mine / "verify.md").exists()


def test_sweep_engine_reaches_every_run():
    """`sweep --engine mujoco`: every run's scenario carries the engine (and so its own run id)."""
    from heavyarm.diagrams.studies.sweep import load_spec, plan_runs
    spec = dataclasses.replace(load_spec("docs/studies/robustness.yaml"), samples=3,
                               controllers=("ipsmc", "computed_torque"))
    drake = plan_runs(spec)
    mj = plan_runs(dataclasses.replace(spec, engine="mujoco"))
    assert all("engine: mujoco" in r.scenario_yaml for r in mj)
    assert not {r.id for r in drake} & {r.id for r in mj}


def test_vdc_is_refused_on_mujoco_in_one_line_and_left_out_of_a_default_list(tmp_path):
    """vdc is not built on the MuJoCo loop: named, it is one line and exit 2 (before, the loop ran the
    impedance law under vdc's name); from every controller it is left out, not run as another law."""
    import subprocess, sys
    from pathlib import Path
    out = subprocess.run([str(Path(sys.executable).with_name("heavyarm")), "run", "paper", "--controller", "vdc",
                          "--engine", "mujoco", "--duration", "0.01"], capture_output=True, text=True, timeout=300)
    assert out.returncode == 2 and len(out.stderr.strip().splitlines()) == 1 and "vdc" in out.stderr, out.stderr
    from heavyarm.diagrams.recipe.mujoco_arm import mujoco_controllers
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    assert "vdc" in CONTROLLERS and mujoco_controllers(list(CONTROLLERS), explicit=False) == \
        [c for c in CONTROLLERS if c != "vdc"]
    from heavyarm.diagrams.run.simulation import simulate
    with pytest.raises(ValueError, match="vdc"):
        simulate(dataclasses.replace(load_scenario("paper"), engine="mujoco", duration=0.01), "vdc")
