"""Sweeps on the real engine (issue 14 item 7): a real dask.distributed LocalCluster with 2 worker
processes, short runs (0.05-0.2 s simulated), no mock of Dask or of the simulation."""
import asyncio
import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from heavyarm.diagrams.scenario import ScenarioError, dump_scenario, load_scenario
from heavyarm.diagrams.run.simulation import simulate
from heavyarm.diagrams.studies.sweep import (RESULTS, Run, conditions, flatten, load_spec, plan_runs, prepare_folder, read_rows, run_id, run_row, run_sweep, spec_from_raw, start_client)
from heavyarm.diagrams.report.sweep import reproduce_yaml, write_sweep_report

VOLATILE = ("wall_time", "sim_wall_time", "worker_pid")     # columns that differ between identical runs


def spec_text(duration=0.05, samples=2, controllers=("ipsmc", "computed_torque"), replications=1):
    return (f"name: tiny\nbase: paper\ncontrollers: [{', '.join(controllers)}]\nduration: {duration}\n"
            f"design: latin_hypercube\nsamples: {samples}\nseed: 7\nreplications: {replications}\n"
            "factors:\n  plant.payload_weight: {distribution: uniform, low: 3000, high: 6000}\n"
            "  disturbance.scale: {distribution: log_uniform, low: 0.5, high: 2.0}\n")


def same(a, b) -> bool:
    """Bit-for-bit equality of two values (nan equal to nan, nothing else approximate)."""
    if isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b):
        return True
    return type(a) is type(b) and a == b


def stable(row: dict) -> dict:
    return {k: v for k, v in row.items() if k not in VOLATILE}


def same_row(a: dict, b: dict) -> bool:
    a, b = stable(a), stable(b)
    return a.keys() == b.keys() and all(same(a[k], b[k]) for k in a)


@pytest.fixture(scope="module")
def client():
    client, cluster = start_client(workers=2)
    yield client
    client.close()
    cluster.close()


def _worker_log_filter() -> tuple[bool, bool, bool]:
    """In a worker: whether its distributed.worker logger passes the lost heartbeat, another error, and
    whether SIGINT is ignored."""
    import logging
    import signal
    log = logging.getLogger("distributed.worker")

    def passes(msg):
        return log.filter(logging.LogRecord("distributed.worker", logging.ERROR, __file__, 1, msg, None, None))
    return (bool(passes("Failed to communicate with scheduler during heartbeat.")),
            bool(passes("Worker stream died during communication: tcp://127.0.0.1:1")),
            signal.getsignal(signal.SIGINT) is signal.SIG_IGN)


def test_local_workers_ignore_ctrl_c_and_drop_only_the_lost_heartbeat(client):
    """Every worker of the local cluster (preloaded with worker_setup) ignores SIGINT and drops the
    traceback of a heartbeat that meets a closed scheduler (printed into the terminal after a Ctrl-C
    of a sweep: CI, 1 full run in 4), and only that record."""
    answers = client.run(_worker_log_filter)
    assert len(answers) == 2 and set(answers.values()) == {(False, True, True)}


def _ctrl_c_before_a_sync_call_starts(client) -> list:
    """A Ctrl-C in the main thread while ``client.sync``'s call has not started on the event loop (the
    loop held until the Ctrl-C has landed): the NameError records of tornado.application afterwards."""
    import logging
    import threading
    from distributed.utils import sync
    seen = []

    class Keep(logging.Handler):
        def emit(self, record):
            seen.append(record)
    log, keep = logging.getLogger("tornado.application"), Keep()
    log.addHandler(keep)
    hold = threading.Event()
    try:
        client.loop.add_callback(hold.wait, 60)             # the loop held: the call cannot start
        threading.Timer(0.1, os.kill, (os.getpid(), signal.SIGINT)).start()
        with pytest.raises(KeyboardInterrupt):
            sync(client.loop, asyncio.sleep, 0)
        hold.set()
        time.sleep(1.0)                                     # the loop runs the call's start, then cancel
    finally:
        hold.set()
        log.removeHandler(keep)
    return [r for r in seen if r.exc_info and isinstance(r.exc_info[1], NameError)]


def test_a_ctrl_c_before_a_cluster_call_starts_prints_nothing_more(client):
    """distributed 2026.11's ``sync`` cancels an interrupted call with a callback that reads a
    ``future`` not yet assigned when the Ctrl-C came before the call started: a NameError traceback
    printed after the one line (1 Ctrl-C of a sweep in 20).  start_client's filter drops it, and only
    it; without the filter the same Ctrl-C logs it (so the test sees the real race, not a stand-in)."""
    import logging
    from heavyarm.diagrams.studies.cluster import quiet_sync_cancel
    assert _ctrl_c_before_a_sync_call_starts(client) == []
    log = logging.getLogger("tornado.application")
    log.removeFilter(quiet_sync_cancel)
    try:
        unfiltered = _ctrl_c_before_a_sync_call_starts(client)
    finally:
        log.addFilter(quiet_sync_cancel)
    import distributed
    if not unfiltered and distributed.__version__ != "2026.11.0":
        pytest.skip(f"distributed {distributed.__version__} no longer logs the NameError: the filter can go")
    assert unfiltered and "'future'" in str(unfiltered[0].exc_info[1])
    try:                                                    # a NameError of ours passes, even one of 'future'
        future  # noqa: F821
    except NameError as exc:
        ours = logging.LogRecord("tornado.application", logging.ERROR, __file__, 1, "x", None,
                                 (NameError, exc, exc.__traceback__))
    assert quiet_sync_cancel(ours)


# ---------------------------------------------------------------------------------------------------------
# The spec

def test_spec_errors_are_one_line_naming_key_and_value(tmp_path):
    cases = [
        ({"base": "paper", "design": "sobol"}, "design = \"sobol\""),
        ({"base": "paper", "controllers": ["ipsmc", "pid"]}, "unknown controller"),
        ({"base": "paper", "factors": {"plant.f_v": [1.0]}, "samples": 3}, "a grid has no samples"),
        ({"base": "paper", "design": "random", "samples": 4,
          "factors": {"plant.f_v": {"distribution": "log_uniform", "low": 0.0, "high": 1.0}}}, "must be > 0"),
        ({"base": "paper", "design": "random", "samples": 10**9, "factors": {}}, "samples = 1000000000"),
        ({"base": "paper", "replications": 0}, "replications = 0"),
        ({"base": "paper", "bogus": 1}, "unknown key"),
    ]
    for raw, needle in cases:
        with pytest.raises(ScenarioError) as e:
            spec_from_raw(raw, "s.yaml")
        assert needle in str(e.value) and "\n" not in str(e.value), str(e.value)
    # A factor value the scenario refuses is caught while planning, before anything runs, with its key.
    spec = spec_from_raw({"base": "paper", "factors": {"plant.payload_weight": [4000.0, -1.0]}}, "s.yaml")
    with pytest.raises(ScenarioError, match=r"plant.payload_weight = -1"):
        plan_runs(spec)
    spec = spec_from_raw({"base": "paper", "factors": {"plant.no_such_key": [1.0]}}, "s.yaml")
    with pytest.raises(ScenarioError, match="unknown key"):
        plan_runs(spec)


def test_designs():
    grid = spec_from_raw({"base": "paper", "factors": {"plant.f_v": [0.1, 1.0, 10.0], "disturbance.scale": [0, 1]}}, "g")
    assert conditions(grid) == [{"plant.f_v": a, "disturbance.scale": b} for a in (0.1, 1.0, 10.0) for b in (0, 1)]
    lhs = spec_from_raw({"base": "paper", "design": "latin_hypercube", "samples": 20, "seed": 3, "factors": {
        "plant.f_v": {"distribution": "uniform", "low": 0.0, "high": 20.0},
        "plant.f_s": {"distribution": "log_uniform", "low": 0.01, "high": 100.0}}}, "l")
    c = conditions(lhs)
    assert c == conditions(lhs)                     # the sampling seed fixes the design
    # A Latin hypercube puts exactly one sample in each of the 20 strata of every factor.
    assert sorted(int(x["plant.f_v"] // 1.0) for x in c) == list(range(20))
    assert sorted(int((math.log10(x["plant.f_s"]) + 2) // 0.2) for x in c) == list(range(20))
    rnd = spec_from_raw({"base": "paper", "design": "random", "samples": 4000, "seed": 1, "factors": {
        "plant.f_v": {"distribution": "normal", "mean": 5.0, "std": 2.0, "low": 0.0}}}, "r")
    v = np.array([x["plant.f_v"] for x in conditions(rnd)])
    assert v.min() == 0.0 and abs(np.median(v) - 5.0) < 0.15 and abs(np.percentile(v, 84.13) - 7.0) < 0.25


def test_run_id_is_the_content_hash_of_what_runs():
    spec = spec_from_raw({"base": "paper", "duration": 0.05, "controllers": ["ipsmc", "sign"], "replications": 2,
                          "factors": {"plant.f_v": [0.1, 0.2]}}, "h")
    runs = plan_runs(spec)
    assert len(runs) == 2 * 2 * 2 and len({r.id for r in runs}) == len(runs)
    assert [r.id for r in runs] == [r.id for r in plan_runs(spec)]
    r = runs[3]
    s = load_scenario("paper", overrides={**r.overrides, "duration": 0.05, "seed": r.seed})
    assert run_id(dump_scenario(s), r.controller) == r.id
    # The reproduction file of a row names the same scenario, so `heavyarm run FILE` is the same run.
    row = {"id": r.id, "controller": r.controller, "seed": r.seed, "overrides": json.dumps(r.overrides),
           "message": "finished"}
    from heavyarm.diagrams.scenario import loads_scenario
    assert run_id(dump_scenario(loads_scenario(reproduce_yaml("paper", row, 0.05))), r.controller) == r.id


# ---------------------------------------------------------------------------------------------------------
# The real cluster

def test_cluster_equals_serial_simulate_bit_for_bit_and_a_raising_run_is_recorded(client, tmp_path):
    spec = spec_from_raw({"name": "eq", "base": "paper", "duration": 0.1, "controllers": ["ipsmc", "computed_torque"],
                          "design": "random", "samples": 2, "seed": 5, "factors": {
                              "plant.payload_weight": {"distribution": "uniform", "low": 3000.0, "high": 6000.0},
                              "plant.f_v": {"distribution": "log_uniform", "low": 0.1, "high": 100.0}}}, "eq.yaml")
    runs = plan_runs(spec)
    # One run whose scenario a worker cannot load (as if the text were damaged on the way): it must raise
    # on the worker, be recorded, and not stop the others.
    broken = Run("broken0000000000", "ipsmc", 0, {"plant.f_v": 1.0}, 99,
                 runs[0].scenario_yaml.replace("time_step: 0.001", "time_step: 0.5"))
    assert broken.scenario_yaml != runs[0].scenario_yaml
    out = prepare_folder(tmp_path / "eq")
    done = run_sweep(runs[:2] + [broken] + runs[2:], out, client=client)
    assert done.ran == 5 and done.workers == 2
    # The local cluster listens on localhost only: the scheduler, every worker (and the dashboard).
    info = client.scheduler_info()
    assert client.scheduler.address.startswith("tcp://127.0.0.1:")
    assert all(a.startswith("tcp://127.0.0.1:") for a in info["workers"]), list(info["workers"])
    assert info["workers"] and all(w["nthreads"] == 1 for w in info["workers"].values())
    rows = {r["id"]: r for r in read_rows(out / RESULTS)}
    assert len(rows) == 5
    bad = rows["broken0000000000"]
    assert bad["success"] is False and bad["raised"] is True
    assert bad["message"].startswith("raised ScenarioError: ") and "time_step = 0.5" in bad["message"]
    assert len({r["worker_pid"] for r in rows.values()}) == 2 and os.getpid() not in {r["worker_pid"] for r in rows.values()}
    for run in runs:
        row = rows[run.id]
        assert row["success"] is True and row["raised"] is False
        scenario = load_scenario("paper", overrides={**run.overrides, "duration": 0.1, "seed": run.seed})
        serial = flatten(simulate(scenario, run.controller).metrics.to_dict())
        metrics = {k[2:]: v for k, v in row.items() if k.startswith("m.") and v is not None}
        serial = {k: v for k, v in serial.items() if k not in ("success",)}
        assert set(metrics) == set(serial)
        diff = [k for k in serial if not same(metrics[k], serial[k])]
        assert not diff, (run.controller, diff[:5])
        assert row["m.tracking.y.rms"] > 0      # a real run, not an empty row
        assert row[f"set.plant.payload_weight"] == run.overrides["plant.payload_weight"]
    # The report of these rows: figures, ranking, and a reproduction file for the failed run.
    report = write_sweep_report(spec, [rows[r.id] for r in runs] + [bad], out)
    text = (report / "report.md").read_text()
    assert "| 1 |" in text and "raised ScenarioError" in text
    assert (report / "figures" / "distributions.png").stat().st_size > 10_000
    assert (report / "figures" / "sensitivity_plant_f_v.png").is_file()
    assert (report / "worst" / "ipsmc_broken0000000000.yaml").is_file()


def _sweep_cmd(spec, out, workers):
    return [sys.executable, "-m", "heavyarm.diagrams.cli", "sweep", str(spec), "--out", str(out),
            "--workers", str(workers)]


def test_resume_after_the_sweep_is_killed(client, tmp_path):
    spec = tmp_path / "tiny.yaml"
    spec.write_text(spec_text(duration=0.2, samples=5))          # 10 runs
    runs = plan_runs(load_spec(spec))
    proc = subprocess.Popen(_sweep_cmd(spec, tmp_path / "killed", 1), cwd=tmp_path, start_new_session=True,
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    table = tmp_path / "killed" / RESULTS
    deadline = time.time() + 120
    while time.time() < deadline and len(read_rows(table)) < 2:
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGKILL)         # the sweep and its cluster, at once, mid-sweep
    proc.wait()
    before = read_rows(table)                   # the table is whole: it was replaced atomically
    assert 2 <= len(before) < len(runs), len(before)
    p = subprocess.run(_sweep_cmd(spec, tmp_path / "killed", 2), cwd=tmp_path, capture_output=True, text=True,
                       timeout=300)
    assert p.returncode == 0, p.stderr
    assert f"{len(runs) - len(before)} runs done, {len(before)} found finished" in p.stderr
    resumed = read_rows(table)
    # The rows from before the kill are kept as they were (not redone).
    assert all(same_row(r, next(x for x in resumed if x["id"] == r["id"])) for r in before)
    # An uninterrupted sweep of the same spec gives the same table, in the same order.
    whole = run_sweep(runs, prepare_folder(tmp_path / "whole"), client=client).rows
    assert [r["id"] for r in resumed] == [r.id for r in runs] == [r["id"] for r in whole]
    for a, b in zip(resumed, whole):
        assert same_row(a, b), (a["id"], [(k, a.get(k), b.get(k)) for k in set(a) | set(b)
                                          if k not in VOLATILE and not same(a.get(k), b.get(k))])
    assert (tmp_path / "killed" / "report" / "report.md").is_file()


def test_cli_refuses_bad_input_in_one_line_and_writes_nothing(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text(spec_text().replace("high: 6000", "high: -5"))
    cases = [([str(spec)], "must be above low"),
             ([str(tmp_path / "none.yaml")], "no such file"),
             ([str(spec), "--workers", "0"], "--workers = 0"),
             ([str(spec), "--scheduler", "http://x"], "--scheduler")]
    user = tmp_path / "mine"
    user.mkdir()
    (user / "thesis.txt").write_text("mine")
    good = tmp_path / "g.yaml"
    good.write_text(spec_text())
    cases.append(([str(good), "--out", str(user)], "is not a heavyarm report"))
    huge = tmp_path / "huge.yaml"
    huge.write_text("base: paper\nduration: 3600\ncontrollers: [ipsmc]\nfactors:\n  time_step: [1.0e-5]\n")
    cases.append(([str(huge), "--workers", "2"], "the logs would take about"))
    for args, needle in cases:
        p = subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", "sweep", *args], cwd=tmp_path,
                           capture_output=True, text=True, timeout=120)
        lines = p.stderr.strip().splitlines()
        assert p.returncode == 2 and len(lines) == 1 and lines[0].startswith("heavyarm: error: "), p.stderr
        assert needle in lines[0], lines[0]
    assert sorted(os.listdir(tmp_path)) == ["g.yaml", "huge.yaml", "mine", "s.yaml"]
    assert os.listdir(user) == ["thesis.txt"]


# ---------------------------------------------------------------------------------------------------------
# Tuning

def test_tune_gives_every_controller_the_same_budget_and_writes_loadable_gains(client, tmp_path):
    from heavyarm.diagrams.studies.tune import base_gains, run_cost, tune, tune_spec_from_raw, write_tune_report
    spec = tune_spec_from_raw({"name": "t", "base": "paper", "controllers": ["sign", "computed_torque"],
                               "duration": 0.1, "trials": 3, "seed": 2,
                               "training": [{"plant.payload_weight": 4000.0}, {"plant.payload_weight": 6000.0}],
                               "held_out": [{"plant.payload_weight": 5000.0, "plant.f_v": 100.0}]}, "t.yaml")
    result = tune(spec, client=client)
    for c in spec.controllers:
        trials = [t for t in result["trials"] if t["controller"] == c]
        assert len(trials) == spec.trials
        assert json.loads(trials[0]["gains"]) == base_gains(spec, c)     # the base gains are trial 0
        r = result["controllers"][c]
        assert r["train_tuned"] == min(t["value"] for t in trials) <= r["train_base"]
        # The held-out objective is the mean J of the tuned gains' runs, recomputed here serially.
        rows = [run_row({"id": "x", "controller": c, "scenario_yaml": dump_scenario(
            load_scenario("paper", overrides={**cond, **r["tuned_gains"], "duration": 0.1}))}) for cond in spec.held_out]
        assert r["held_tuned"] == sum(run_cost(x, spec.objective) for x in rows) / len(rows)
        assert r["held_rms_tuned"] == pytest.approx([math.hypot(*(x[f"m.tracking.{a}.rms"] for a in "xyz")) for x in rows],
                                                    rel=1e-12)
        assert r["held_status_tuned"] == ["ok" if x["success"] else "diverged" for x in rows]
    out = write_tune_report(spec, result, tmp_path / "tuned")
    text = (out / "report.md").read_text()
    assert "J train, tuned" in text
    # each held-out machine's cell: the tuned gains' RMS |e| in mm, the base gains' in brackets
    held = result["controllers"]["computed_torque"]
    cell = f"{held['held_rms_tuned'][0] * 1e3:.3g} mm ({held['held_rms_base'][0] * 1e3:.3g} mm)"
    assert f"| computed_torque | {cell} |" in text, text
    from heavyarm.diagrams.studies.tune import _mm
    assert [_mm(0.0123, "ok"), _mm(2.5, "ok"), _mm(0.1, "diverged"), _mm(float("nan"), "raised"),
            _mm(float("nan"), "ok")] == ["12.3 mm", "2500 mm", "diverged", "raised", "n/a"]
    s = load_scenario(str(out / "tuned" / "sign.yaml"))
    assert s.sliding_mode.laws.eps == result["controllers"]["sign"]["tuned_gains"]["sliding_mode.laws.eps"]
    with pytest.raises(ScenarioError, match="gains.sign at high ends"):
        tune_spec_from_raw({"base": "paper", "controllers": ["sign"], "training": [{}], "held_out": [{}],
                            "gains": {"sign": {"sliding_mode.laws.eps": {"low": 1.0, "high": 1e9, "log": True}}}}, "t")


def test_sweep_on_an_existing_cluster_started_with_the_dask_cli(tmp_path):
    """`--scheduler` with a scheduler and a worker started as docs/sweeps.md says (`dask scheduler`,
    `dask worker`), here on 127.0.0.1."""
    import socket
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        port = sock.getsockname()[1]
    dask = Path(sys.executable).with_name("dask")
    started = []
    try:
        started.append(subprocess.Popen([str(dask), "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                         "--no-dashboard"], stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                                        start_new_session=True))
        started.append(subprocess.Popen([str(dask), "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1",
                                         "--no-dashboard", "--host", "127.0.0.1"], stdout=subprocess.DEVNULL,
                                        stderr=subprocess.DEVNULL, start_new_session=True))
        from dask.distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout="60s") as c:
            c.wait_for_workers(1, timeout=60)
        spec = tmp_path / "tiny.yaml"
        spec.write_text(spec_text(duration=0.05, samples=1))
        p = subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", "sweep", str(spec), "--out",
                            str(tmp_path / "out"), "--scheduler", f"tcp://127.0.0.1:{port}"], cwd=tmp_path,
                           capture_output=True, text=True, timeout=180)
        assert p.returncode == 0, p.stderr
        rows = read_rows(tmp_path / "out" / RESULTS)
        assert len(rows) == 2 and all(r["success"] for r in rows)
        assert "2 runs done, 0 found finished" in p.stderr and "1 workers" in p.stderr
    finally:
        for proc in reversed(started):
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=30)


def test_bench_sweep_throughput_on_real_clusters_of_one_and_two_workers():
    """``heavyarm bench``'s sweep section (issue 14 item 6) runs the same runs serially and on real
    LocalClusters of 1 and 2 warmed workers, in rounds; its walls are the rounds' medians and its
    speed-up the median of each round's ratio (a speed-up inverted, taken from the wrong pair, or from
    one round only, would not match), and each worker's warm-up is timed apart from the sweep."""
    import statistics
    from heavyarm.diagrams.studies.bench import sweep_throughput
    from heavyarm.diagrams.studies.bench_md import _sweep_md
    s = sweep_throughput(n_runs=2, duration=0.05, rounds=2)
    w, rounds = s["workers"], s["rounds"]
    assert set(w) == {1, 2} and len(rounds) == 2 and all(w[n]["wall"] > 0 and w[n]["warm"] > 0 for n in w)
    for n in (1, 2):
        assert w[n]["wall"] == pytest.approx(statistics.median([r[n]["wall"] for r in rounds]))
    assert s["speedup"][2] == pytest.approx(statistics.median([r[1]["wall"] / r[2]["wall"] for r in rounds]))
    assert s["speedup_with_warmup"][2] == pytest.approx(statistics.median(
        [(r[1]["wall"] + r[1]["warm"]) / (r[2]["wall"] + r[2]["warm"]) for r in rounds]))
    assert s["runs_per_minute"][2] == pytest.approx(60 * 2 / w[2]["wall"])
    # runs per CPU-minute: serially this process's CPU; on a cluster the workers' own, warm and since
    # they started (their import of Drake and their warm-up run come on top of the sweep's runs)
    assert s["runs_per_cpu_minute"]["serial"] == pytest.approx(60 * 2 / s["serial_cpu"])
    for n in (1, 2):
        assert 0 < w[n]["cpu"] < w[n]["cpu_end_to_end"]
        assert s["runs_per_cpu_minute"][n]["warm"] == pytest.approx(60 * 2 / w[n]["cpu"])
        assert s["runs_per_cpu_minute"][n]["end_to_end"] < s["runs_per_cpu_minute"][n]["warm"]
    assert s["overhead_per_run"] == pytest.approx((w[1]["wall"] - s["serial"]) / 2)
    text = "\n".join(_sweep_md(json.loads(json.dumps(s))))       # as read back from benchmark.json
    assert f"**{s['speedup'][2]:.2f}x**" in text and "worker warm-up" in text
    assert f"| 2 workers | {s['runs_per_cpu_minute'][2]['warm']:.1f} | {s['runs_per_cpu_minute'][2]['end_to_end']:.1f} |" in text
    assert f"counted in (what this 2-run sweep of 0.05 s runs costs from a started cluster): " \
           f"{s['speedup_with_warmup'][2]:.2f}x" in text


def test_tune_report_says_when_no_trial_of_a_controller_kept_its_training_runs():
    """A controller whose every trial failed a training run is named as having no tuned best; one
    with a single clean trial is not (a count of failures instead of trials, or "any" for "every",
    would name the wrong one)."""
    from heavyarm.diagrams.studies.tune import failure_summary
    trials = [{"controller": "ipsmc", "failed_runs": 1}, {"controller": "ipsmc", "failed_runs": 2},
              {"controller": "impedance", "failed_runs": 1}, {"controller": "impedance", "failed_runs": 0}]
    text = "\n".join(failure_summary(trials, 2))
    assert "| ipsmc | 2 of 2 | 1 of 2 |" in text and "| impedance | 1 of 2 | 0 of 2 |" in text
    assert "No trial of ipsmc kept" in text and "impedance kept" not in text
