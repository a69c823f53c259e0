"""``heavyarm bench``: real-time factors of every controller against the all-C++ anchor, in one run.

Each controller's run of the `paper` scenario is paired with a run of the anchor right after it
(Drake's InverseDynamicsController, plan source, saturation, disturbance and loggers, all C++; no
Python system in the loop), so that the ratio of each pair is measured under the same machine load.
The wall time of a whole ``heavyarm compare paper`` (every controller, figures, report) is timed too.
"""
from __future__ import annotations

import datetime
import json
import os
import platform
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from heavyarm.diagrams.recipe.figure5 import CONTROLLERS, build
from heavyarm.diagrams.recipe.parts import set_initial_state
from heavyarm.diagrams.experiment.scenario import load_scenario


def realtime_factor(scenario, controller, measure_force=True) -> float:
    """Simulated seconds per wall second of AdvanceTo over the scenario's duration (build excluded)."""
    built = build(scenario, controller, measure_force=measure_force)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    set_initial_state(built.plant, built.plant.GetMyMutableContextFromRoot(ctx), scenario.trajectory.q_init,
                      built.delays, ctx)
    sim.Initialize()
    start = time.perf_counter()
    sim.AdvanceTo(scenario.duration)
    return scenario.duration / (time.perf_counter() - start)


def _commit() -> str:
    """The git commit of the checkout (with "+ local changes" when dirty), or "not a git checkout"."""
    import subprocess
    here = Path(__file__).resolve().parent
    try:
        head = subprocess.run(["git", "rev-parse", "--short", "HEAD"], cwd=here, capture_output=True, text=True,
                              timeout=10, check=True).stdout.strip()
        dirty = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=here,
                               capture_output=True, text=True, timeout=10).stdout.strip()
    except (OSError, subprocess.SubprocessError):
        return "not a git checkout"
    return head + (" + local changes" if dirty else "")


def anchor_scenario(scenario):
    """The fixed yardstick: ``scenario`` for the all-C++ computed-torque diagram as the speed issue
    measured it (plan source, InverseDynamicsController, saturation, one symbolic disturbance,
    loggers): without the force sensor (``measure_force=False``) and without the friction
    compensation block, whose cost would otherwise move the yardstick."""
    import dataclasses
    return dataclasses.replace(scenario, controller_model=dataclasses.replace(scenario.controller_model,
                                                                             f_v=0.0, f_s=0.0))


def machine() -> dict:
    """The machine a benchmark ran on: CPU, cores, platform, Python, Drake and numpy versions."""
    cpu = ""
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from importlib.metadata import version
    return {"cpu": cpu or platform.processor(), "cores": os.cpu_count(), "platform": platform.platform(),
            "python": platform.python_version(), "drake": version("drake"), "commit": _commit(),
            "numpy": np.__version__}


def run_benchmark(repeat: int = 3, scenario_name: str = "paper", controllers=CONTROLLERS, progress=True,
                  compare_wall: bool = True, sweep: bool = True) -> dict:
    """Every controller's real-time factor, each run paired with an anchor run (module docstring).

    Args:
        repeat: pairs per controller; scenario_name: the scenario; controllers: which to time;
        progress: print a line per pair; compare_wall: also time a whole ``compare``; sweep: also
        time the same sweep on 1 and 2 Dask workers (``sweep_throughput``).
    Returns:
        The benchmark as plain data (``benchmark_md`` renders it).
    """
    scenario = load_scenario(scenario_name)
    rows = {c: {"rtf": [], "anchor_rtf": [], "ratio": []} for c in controllers}
    anchor = anchor_scenario(scenario)
    realtime_factor(anchor, "computed_torque", measure_force=False)     # warm-up: imports, caches
    for k in range(repeat):
        for c in controllers:
            r = realtime_factor(scenario, c)
            a = realtime_factor(anchor, "computed_torque", measure_force=False)
            rows[c]["rtf"].append(r)
            rows[c]["anchor_rtf"].append(a)
            rows[c]["ratio"].append(r / a)
            if progress:
                print(f"  repeat {k + 1}/{repeat}  {c:<16} {r:6.2f}x real time   anchor {a:6.2f}x   ratio {r / a:.3f}",
                      flush=True)
    result = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
              "scenario": scenario_name, "duration_s": scenario.duration, "repeat": repeat, "machine": machine(),
              "anchor": "computed_torque without friction compensation, all C++ (InverseDynamicsController, "
                        "TrajectorySource, Saturation, "
                        "SymbolicVectorSystem disturbance, VectorLogSink), no force sensor",
              "controllers": {}}
    for c, d in rows.items():
        result["controllers"][c] = {
            "rtf_median": statistics.median(d["rtf"]), "rtf_min": min(d["rtf"]), "rtf_max": max(d["rtf"]),
            "ratio_median": statistics.median(d["ratio"]), "ratio_min": min(d["ratio"]), "ratio_max": max(d["ratio"]),
            "anchor_rtf_median": statistics.median(d["anchor_rtf"]), "samples": d}
    result["profile_ipsmc"] = profile("ipsmc", scenario)
    if compare_wall:
        import subprocess
        import sys
        with tempfile.TemporaryDirectory() as tmp:     # the user's command, as a user runs it
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", "compare", scenario_name, "--out",
                            str(Path(tmp) / "report")], capture_output=True)    # exit 3 (a divergence) is timed too
            result["compare_wall_s"] = time.perf_counter() - start
    if sweep:
        if progress:
            print(f"  sweep throughput: {SWEEP_RUNS} runs of {SWEEP_DURATION:g} s, serially, then on 1 and 2 "
                  "Dask workers", flush=True)
        result["sweep"] = sweep_throughput()
    return result


SWEEP_RUNS, SWEEP_DURATION = 20, 2.0    # the scaling sweep: 20 noise seeds of `paper`, 2 s each (ipsmc)
SWEEP_TARGET = 1.7                      # 2 workers against 1, on this 2-core machine (issue 14)


def sweep_throughput(n_runs: int = SWEEP_RUNS, duration: float = SWEEP_DURATION) -> dict:
    """The same sweep serially in this process and on a LocalCluster of 1 and of 2 single-threaded
    workers (``sweep.measure_scaling``): wall times, runs per minute, the 2-against-1 speed-up and
    the cluster's overhead per run (1-worker wall minus serial wall, over the runs)."""
    from heavyarm.diagrams.experiment.sweep import measure_scaling
    m = measure_scaling(n_runs=n_runs, duration=duration, workers=(1, 2))
    m["runs_per_minute"] = {n: 60.0 * n_runs / w["wall"] for n, w in m["workers"].items()}
    m["runs_per_minute"]["serial"] = 60.0 * n_runs / m["serial"]
    m["load_after"] = os.getloadavg()[0]
    return m


def profile(controller: str, scenario, seconds: float = 3.0, top: int = 12) -> list[dict]:
    """cProfile of ``seconds`` of one run (the fast diagram): the top entries by own time."""
    import cProfile
    import dataclasses
    import pstats
    s = dataclasses.replace(scenario, duration=seconds)
    built = build(s, controller)
    sim = Simulator(built.diagram)
    sim.Initialize()
    prof = cProfile.Profile()
    prof.enable()
    sim.AdvanceTo(seconds)
    prof.disable()
    stats = pstats.Stats(prof)
    steps = seconds / s.time_step
    rows = []
    for (file, line, func), (cc, nc, tt, ct, _) in stats.stats.items():
        rows.append({"function": f"{Path(file).name}:{line}({func})" if line else func,
                     "calls_per_step": nc / steps, "own_us_per_step": 1e6 * tt / steps,
                     "cumulative_us_per_step": 1e6 * ct / steps})
    return sorted(rows, key=lambda r: -r["own_us_per_step"])[:top]


TARGETS = (("ipsmc ratio to the anchor (median of pairs)", "ratio_median", 0.5),
           ("ipsmc real-time factor (median)", "rtf_median", 10.0))


def check_benchmark_folder(folder: Path) -> list[Path]:
    """The two files ``write_benchmark`` will write, checked before the benchmark runs: ``folder`` must
    exist, and each file be new or one heavyarm wrote (``output.check_file``); OutputError otherwise."""
    from heavyarm.diagrams.experiment.output import check_file
    return [check_file(Path(folder) / name) for name in ("benchmark.json", "benchmark.md")]


def write_benchmark(result: dict, folder: Path) -> None:
    """Writes benchmark.json and benchmark.md into ``folder`` by the output rules (``output.write_file``:
    through a temporary sibling, and only over files heavyarm wrote, which carry its generator mark)."""
    from heavyarm.diagrams.experiment.output import HTML_MARKER, write_file
    data = {"generator": HTML_MARKER, **result}
    write_file(Path(folder) / "benchmark.json", json.dumps(data, indent=1))
    write_file(Path(folder) / "benchmark.md", f"<!-- {HTML_MARKER} -->\n" + benchmark_md(result))


def benchmark_md(r: dict) -> str:
    """The benchmark of ``run_benchmark`` as markdown."""
    m = r["machine"]
    lines = ["# heavyarm benchmark", "",
             f"{r['date']}, scenario `{r['scenario']}` ({r['duration_s']:g} s simulated), {r['repeat']} repeats; "
             f"{m['cpu']}, {m['cores']} cores, {m['platform']}; Python {m['python']}, Drake {m['drake']}, commit {m.get('commit', '?')}, "
             f"numpy {m['numpy']}.", "",
             f"Anchor: {r['anchor']}. Each controller's run is followed by an anchor run, and the ratio is "
             "taken pair by pair.", "",
             "| controller | real-time factor, median (min-max) | ratio to the anchor, median (min-max) | anchor RTF, median |",
             "|---|---|---|---|"]
    for c, d in r["controllers"].items():
        lines.append(f"| {c} | {d['rtf_median']:.2f} ({d['rtf_min']:.2f}-{d['rtf_max']:.2f}) | "
                     f"{d['ratio_median']:.3f} ({d['ratio_min']:.3f}-{d['ratio_max']:.3f}) | {d['anchor_rtf_median']:.2f} |")
    lines.append("")
    if "compare_wall_s" in r:
        lines += [f"Whole `heavyarm compare {r['scenario']}` (every controller, figures, report): "
                  f"{r['compare_wall_s']:.1f} s wall (target < 60 s).", ""]
    if "ipsmc" in r["controllers"]:
        d = r["controllers"]["ipsmc"]
        lines += ["## Targets", "", "| target | measured | met |", "|---|---|---|"]
        for text, key, bound in TARGETS:
            lines.append(f"| {text} >= {bound:g} | {d[key]:.3f} | {'yes' if d[key] >= bound else 'no'} |")
        if "compare_wall_s" in r:
            lines.append(f"| compare wall time < 60 s | {r['compare_wall_s']:.1f} s | "
                         f"{'yes' if r['compare_wall_s'] < 60 else 'no'} |")
        lines.append("")
    if r.get("sweep"):
        lines += _sweep_md(r["sweep"])
    if r.get("profile_ipsmc"):
        lines += ["## Where ipsmc's step goes (cProfile, 3 s of the fast diagram)", "",
                  "`AdvanceTo`'s own time is Drake's C++ (the SAP step, the C++ systems, logging) plus the "
                  "pybind11 calls into Python; the rest is the Python update of eqs. 14-24 and the force "
                  "sensor. What bounds the ratio: that update (inverse dynamics on the model, fused "
                  "kinematics, two structured solves, the reaching law) costs about as much as the "
                  "anchor's whole step, so the hybrid diagram cannot reach the anchor's speed in Python, "
                  "and 10x real time needs the update moved to C++.", "",
                  "| function | calls per step | own time per step [us] | cumulative per step [us] |",
                  "|---|---|---|---|"]
        for p in r["profile_ipsmc"]:
            lines.append(f"| `{p['function']}` | {p['calls_per_step']:.2f} | {p['own_us_per_step']:.1f} | "
                         f"{p['cumulative_us_per_step']:.1f} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def _sweep_md(s: dict) -> list[str]:
    """The sweep-throughput section of the benchmark (``sweep_throughput``)."""
    w = {int(k): v for k, v in s["workers"].items()}     # JSON turns the worker counts into strings
    rpm = {str(k): v for k, v in s["runs_per_minute"].items()}
    speedup = w[1]["wall"] / w[2]["wall"]
    lines = ["## Sweep throughput (Dask, issue 14)", "",
             f"The same sweep, {s['n_runs']} noise seeds of `paper` with ipsmc, {s['duration']:g} s each: serially "
             "in the benchmark's process (after one warm-up run), then through `heavyarm sweep`'s machinery on a "
             "`LocalCluster` of 1 and of 2 single-threaded worker processes (cluster start excluded; each "
             "worker's first run pays its import of Drake). Load average before and after: "
             f"{s['load_before']:.2f} / {s.get('load_after', float('nan')):.2f}.", "",
             "| | wall [s] | runs per minute | mean run wall [s] | cluster start [s] |", "|---|---|---|---|---|",
             f"| serial | {s['serial']:.1f} | {rpm['serial']:.1f} | {s['serial'] / s['n_runs']:.2f} | - |"]
    for n in sorted(w):
        lines.append(f"| {n} worker{'s' if n > 1 else ''} | {w[n]['wall']:.1f} | {rpm[str(n)]:.1f} | "
                     f"{w[n]['mean_run_wall']:.2f} | {w[n]['start']:.1f} |")
    lines += ["", f"2 workers against 1: **{speedup:.2f}x** (target >= {SWEEP_TARGET:g}: "
              f"{'met' if speedup >= SWEEP_TARGET else 'not met'}); the cluster's overhead per run "
              f"(1-worker wall minus serial, over the runs): {1e3 * s['overhead_per_run']:.0f} ms.", ""]
    return lines
