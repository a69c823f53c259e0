"""``heavyarm bench``'s files: benchmark.json and benchmark.md, the benchmark of ``bench.run_benchmark``
rendered as markdown (its targets judged against the bounds ``bench`` names)."""
from __future__ import annotations

import json
from pathlib import Path

from heavyarm.diagrams.studies.bench import (ANCHOR_ONE_LOGGER, COMPARE_TARGET, FIRST_RUN_TARGET, PAIR_CHUNK,
                                             STEP_PARTS, SWEEP_TARGET, TARGETS)


def check_benchmark_folder(folder: Path) -> list[Path]:
    """The two files ``write_benchmark`` will write, checked before the benchmark runs: ``folder`` must
    exist, and each file be new or one heavyarm wrote (``output.check_file``); OutputError otherwise."""
    from heavyarm.diagrams.output import check_file
    return [check_file(Path(folder) / name) for name in ("benchmark.json", "benchmark.md")]


def write_benchmark(result: dict, folder: Path) -> None:
    """Writes benchmark.json and benchmark.md into ``folder`` by the output rules (``output.write_file``:
    through a temporary sibling, and only over files heavyarm wrote, which carry its generator mark)."""
    from heavyarm.diagrams.output import HTML_MARKER, write_file
    data = {"generator": HTML_MARKER, **result}
    write_file(Path(folder) / "benchmark.json", json.dumps(data, indent=1))
    write_file(Path(folder) / "benchmark.md", f"<!-- {HTML_MARKER} -->\n" + benchmark_md(result))


def _machine_line(r: dict) -> str:
    m = r["machine"]
    load = ""
    if "load_before" in m:
        b, a = m["load_before"], m.get("load_after", (float("nan"),) * 3)
        load = f" Load average (1 and 5 min) {b[0]:.2f} / {b[1]:.2f} before, {a[0]:.2f} / {a[1]:.2f} after."
    return (f"{r['date']}, scenario `{r['scenario']}` ({r['duration_s']:g} s simulated), {r['repeat']} repeats; "
            f"**{m['cpu']}, {m['cores']} cores**, {m['platform']}; Python {m['python']}, Drake {m['drake']}, "
            f"commit {m.get('commit', '?')}, numpy {m['numpy']}.{load}")


def benchmark_md(r: dict) -> str:
    """The benchmark of ``run_benchmark`` as markdown."""
    lines = ["# heavyarm benchmark", "", _machine_line(r), "",
             "Every figure is measured on the machine named above, in one run of `heavyarm bench`; ratios are "
             "taken pair by pair (a controller's run and the anchor's, side by side), so they carry over to "
             "another machine better than the absolute times do, and the spread over the repeats is given "
             "beside each median.", "",
             f"Anchor: {r['anchor']}.", ""]
    one = r["controllers"].get(ANCHOR_ONE_LOGGER, {}).get("ratio_median")
    if r.get("whole"):
        lines += ["## Whole runs (the targets)", "",
                  "A controller's whole run is `simulate(scenario, controller)` as a user calls it: the build "
                  "(the plan already sampled in this process), the run under its watch, the logs read and the "
                  "metrics (eq. 40's check included for the sliding-mode laws). The anchor's whole run builds "
                  "its diagram, runs it and reads its logs. The two run back to back, in alternating order, "
                  "CPU time.", "",
                  "| controller | whole run CPU [s], median | anchor [s], median | ratio to the anchor, median (min-max) | target | met |",
                  "|---|---|---|---|---|---|"]
        bounds = dict(TARGETS)
        for c, w in r["whole"].items():
            b = bounds.get(c)
            lines.append(f"| {c} | {w['cpu_median']:.2f} | {w['anchor_cpu_median']:.2f} | {w['ratio_median']:.3f} "
                         f"({w['ratio_min']:.3f}-{w['ratio_max']:.3f}) | {'>= %g' % b if b else '-'} | "
                         f"{('yes' if w['ratio_median'] >= b else 'no') if b else '-'} |")
        lines.append("")
    lines += ["## The loop alone", "",
              f"Each controller's `AdvanceTo` over the scenario, no watch, build excluded, paired with an anchor "
              f"run: the two simulators take turns, {r.get('pair_chunk_s', PAIR_CHUNK):g} s simulated at a time, "
              "each turn's CPU time counted to its own run. Real-time factors are simulated seconds per CPU "
              "second.", "",
              "| controller | real-time factor, median (min-max) | ratio to the anchor, median (min-max) | anchor RTF, median |",
              "|---|---|---|---|"]
    for c, d in r["controllers"].items():
        lines.append(f"| {c} | {d['rtf_median']:.2f} ({d['rtf_min']:.2f}-{d['rtf_max']:.2f}) | "
                     f"{d['ratio_median']:.3f} ({d['ratio_min']:.3f}-{d['ratio_max']:.3f}) | {d['anchor_rtf_median']:.2f} |")
    lines.append("")
    if one:
        lines += [f"Every diagram but the anchor logs its signals through one VectorLogSink (`parts.add_loggers`); "
                  f"the anchor keeps a sink per signal, as the issue measured it. The row \"{ANCHOR_ONE_LOGGER}\" is "
                  "the anchor's own diagram logged the new way, against the yardstick: the part of every ratio "
                  "that the logging alone makes.", ""]
    rows = []
    for c, bound in TARGETS:
        if r.get("whole") and c in r["whole"]:
            rows.append((f"{c}: whole run against the anchor's >= {bound:g}", r["whole"][c]["ratio_median"], bound))
    if "compare_wall_s" in r:
        lines += [f"Whole `heavyarm compare {r['scenario']}` (every controller, figures, report, playback, in a "
                  f"fresh process): {r['compare_wall_s']:.1f} s wall (target < {COMPARE_TARGET:g} s)"
                  + (f", {r['compare_cpu_s']:.1f} s CPU over its processes" if "compare_cpu_s" in r else "")
                  + ".", ""]
    f = r.get("first_run") or {}
    if rows or "compare_wall_s" in r or f:
        lines += ["## Targets", "", "| target | measured | met |", "|---|---|---|"]
        for text, value, bound in rows:
            lines.append(f"| {text} | {value:.3f} | {'yes' if value >= bound else 'no'} |")
        if "compare_wall_s" in r:
            lines.append(f"| compare wall time < {COMPARE_TARGET:g} s | {r['compare_wall_s']:.1f} s | "
                         f"{'yes' if r['compare_wall_s'] < COMPARE_TARGET else 'no'} |")
        if "installed_s" in f:
            extra = f["installed_s"] - f["warm_s"]
            lines.append(f"| first run after installing costs at most {FIRST_RUN_TARGET:g} s CPU more than a warm one | "
                         f"{extra:+.1f} s | {'yes' if extra <= FIRST_RUN_TARGET else 'no'} |")
        lines.append("")
    if r.get("leftover"):
        lo = r["leftover"]
        lines += [f"What a run leaves behind in its process ({lo['runs']} whole runs of {lo['controller']} after one, "
                  "`leftover_per_run`): " + ("resident memory not readable here" if lo["mb_per_run"] is None
                                             else f"{lo['mb_per_run']:.2f} MB of resident memory a run") + " and "
                  f"{lo['diagrams_left']} diagrams more alive (before `Station.release`: 5.0 MB and the whole "
                  "diagram, every run).", ""]
    if r.get("sweep"):
        lines += _sweep_md(r["sweep"])
    if r.get("engines"):
        from heavyarm.diagrams.studies.verify import engines_md
        lines += engines_md(r["engines"])
    if r.get("step"):
        st = r["step"]
        lines += ["## Where a step goes (CPU time per 1 ms step, medians)", "",
                  "| | anchor | ipsmc |", "|---|---|---|",
                  f"| whole step | {st['anchor']:.1f} us | {st['ipsmc']:.1f} us |",
                  f"| the one Python callback (position loop: its inputs, the weld's reaction, the law) | - | "
                  f"{st['callback']:.1f} us |",
                  f"| of which the compiled update (eqs. 12-26, friction compensation, sensor filter) | - | "
                  f"{st['law']:.1f} us |",
                  f"| the rest: SAP step, C++ blocks, loggers, framework | {st['anchor']:.1f} us | {st['rest']:.1f} us |",
                  *([f"| `simulate`'s watch on top (a check every 10 ms, per step) | - | {st['watch']:.1f} us"
                     + (f" ({st['watch_min']:.1f}-{st['watch_max']:.1f})" if "watch_min" in st else "") + " |"]
                    if "watch" in st else []),
                  "", f"({st['note']}.)", ""]
    if r.get("step_parts"):
        sp = r["step_parts"]
        lines += ["What parts of ipsmc's step cost, each changed in turn (`step_parts`: every variant advancing "
                  "by turns with the diagram as built; for the reaction an upper bound on what reading the force "
                  "another way could save, since leaving it out changes the physics; for the filters the diagram "
                  "before they were hosted, the same run):", "",
                  "| changed | us a step | share of the step as built |", "|---|---|---|",
                  f"| nothing (as built) | {sp['as_built']:.1f} | - |"]
        for k, text in STEP_PARTS.items():
            lines.append(f"| {text} | {sp[k]:.1f} | {100 * sp['share'][k]:.1f} % |")
        lines.append("")
    if f:
        if "installed_s" in f:
            pre = f" (the precompile itself: {f['precompile_s']:.1f} s)" if "precompile_s" in f else ""
            lines += [f"First run (a fresh process simulating 10 ms of ipsmc, CPU, each in a compiled-code cache "
                      f"folder of its own): {f['installed_s']:.1f} s after the install's precompile into an empty "
                      f"folder (`systems/precompile.py`, every recorded signature){pre}, {f['warm_s']:.1f} s "
                      f"once more on that folder, {f['empty_cache_s']:.1f} s in an empty folder (numba compiles "
                      "what the run calls).", ""]
        else:
            lines += [f"First run after installing (a fresh process simulating 10 ms of ipsmc, CPU): "
                      f"{f['empty_cache_s']:.1f} s with an empty compiled-code cache, {f['cached_s']:.1f} s with it.", ""]
    for key, title in (("profile_ipsmc", "ipsmc"), ("profile_anchor", "the anchor")):
        if not r.get(key):
            continue
        lines += [f"### cProfile of {title} (3 s of the paper scenario)", "",
                  "`AdvanceTo`'s own time is Drake's C++ (the SAP step, the C++ systems, logging) plus the "
                  "pybind11 calls into Python (cProfile's own overhead inflates the Python entries).", "",
                  "| function | calls per step | own time per step [us] | cumulative per step [us] |",
                  "|---|---|---|---|"]
        for p in r[key]:
            lines.append(f"| `{p['function']}` | {p['calls_per_step']:.2f} | {p['own_us_per_step']:.1f} | "
                         f"{p['cumulative_us_per_step']:.1f} |")
        lines.append("")
    return "\n".join(lines) + "\n"


def _sweep_md(s: dict) -> list[str]:
    """The sweep-throughput section of the benchmark (``sweep_throughput``)."""
    w = {int(k): v for k, v in s["workers"].items()}     # JSON turns the worker counts into strings
    rpm = {str(k): v for k, v in s["runs_per_minute"].items()}
    speedup = s["speedup"][2] if "2" not in s["speedup"] else s["speedup"]["2"]
    lines = ["## Sweep throughput (Dask, issue 14)", "",
             f"The same sweep, {s['n_runs']} noise seeds of `paper` with ipsmc, {s['duration']:g} s each, in "
             f"{len(s.get('rounds', [])) or 1} rounds of: serially in the benchmark's process, then through "
             "`heavyarm sweep`'s machinery on a new `LocalCluster` of 1 and of 2 single-threaded worker processes. "
             "Every process is warm before it is timed: this one and each worker after one run of its own "
             "(the worker's import of Drake and of the compiled law's cache, timed apart: a cost a sweep pays "
             "once per worker, not per run); cluster start excluded. Medians over the rounds; the speed-up is "
             "the median of each round's ratio. Load average before and after: "
             f"{s['load_before']:.2f} / {s.get('load_after', float('nan')):.2f}.", "",
             "| | wall [s] | runs per minute | mean run wall [s] | cluster start [s] | worker warm-up [s] |",
             "|---|---|---|---|---|---|",
             f"| serial | {s['serial']:.1f} | {rpm['serial']:.1f} | {s['serial'] / s['n_runs']:.2f} | - | - |"]
    for n in sorted(w):
        lines.append(f"| {n} worker{'s' if n > 1 else ''} | {w[n]['wall']:.1f} | {rpm[str(n)]:.1f} | "
                     f"{w[n]['mean_run_wall']:.2f} | {w[n]['start']:.1f} | {w[n].get('warm', float('nan')):.1f} |")
    lines += ["", f"2 workers against 1, warm: **{speedup:.2f}x** (target >= {SWEEP_TARGET:g}: "
              f"{'met' if speedup >= SWEEP_TARGET else 'not met'}); the cluster's overhead per run "
              f"(1-worker wall minus serial, over the runs): {1e3 * s['overhead_per_run']:.0f} ms."]
    if "speedup_with_warmup" in s:
        e = s["speedup_with_warmup"]
        e2 = e["2"] if "2" in e else e[2]
        lines += [f"End to end, each worker's warm-up counted in (what this {s['n_runs']}-run sweep of "
                  f"{s['duration']:g} s runs costs from a started cluster): {e2:.2f}x "
                  f"({'meets' if e2 >= SWEEP_TARGET else 'below'} the {SWEEP_TARGET:g} target; the warm-up is "
                  "paid once per worker, so a longer sweep tends to the warm figure)."]
    cpm = s.get("runs_per_cpu_minute")
    if cpm:
        c = {str(k): v for k, v in cpm.items()}
        lines += ["", "Runs per CPU-minute (CPU seconds of the processes that ran them: this one serially; the "
                  "workers' `time.process_time()` read before and after the sweep, and since each started):", "",
                  "| | warm | end to end (import, warm-up and sweep) |", "|---|---|---|",
                  f"| serial | {c['serial']:.1f} | - |"]
        for n in sorted(w):
            v = c[str(n)]
            lines.append(f"| {n} worker{'s' if n > 1 else ''} | {v['warm']:.1f} | {v['end_to_end']:.1f} |")
    lines.append("")
    return lines
