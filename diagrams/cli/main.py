"""The ``heavyarm`` command line: model, run, compare, verify, play, bench, sweep, tune.

Every input is checked before any simulation starts (scenario, flags, output path, memory the logs
need); a bad one is one line ``heavyarm: error: <where>: <key> = <value>: <why>`` and exit 2.
"""
import argparse
import math
import sys
from pathlib import Path

from heavyarm.diagrams.cli.ctrl_c import CtrlC

EXIT_OK, EXIT_BAD_INPUT, EXIT_DIVERGED, EXIT_CLUSTER, EXIT_INTERRUPTED = 0, 2, 3, 4, 130

EXIT_CODES = """exit codes:
  0    every run finished
  2    bad input (scenario, flag, output path, a results table that is not ours, an unreachable
       --scheduler): one line on stderr, nothing written
  3    at least one run diverged (the report is still written and names the reason)
  4    (sweep, tune) runs lost to the cluster (a worker killed or paused, a cancelled task) or no run
       finished for --stall-timeout s: not results; the same command again runs them
  130  interrupted by Ctrl-C: one line, nothing half-written left behind"""

# Ranges of the command-line numbers that are not scenario fields (those are in scenario.BOUNDS).
FPS_RANGE = (1.0, 120.0)            # frames per second of a recording
SERVE_RANGE = (0.0, 7 * 86400.0)    # s, how long `play` serves Meshcat
REPEAT_RANGE = (1, 100)             # benchmark repetitions


class UsageError(Exception):
    """A bad command line: the message is one line."""


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (no usage block) raised to ``main``, which exits 2."""

    def error(self, message):
        raise UsageError(message if " " not in self.prog else f"{self.prog.split(' ', 1)[1]}: {message}")


def _bounded(flag: str, value, lo, hi, unit: str = ""):
    if value is None:
        return None
    if not math.isfinite(value) or not lo <= value <= hi:
        raise UsageError(f"{flag} = {value:g}: must be in [{lo:g}, {hi:g}]{' ' + unit if unit else ''}")
    return value


class Progress:
    """Progress on stderr: carriage-return updates on a terminal, otherwise one line per finished run."""

    def __init__(self, stream=None):
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.open = False

    def __call__(self, controller: str, t: float, T: float) -> None:
        if self.tty:
            bar = int(30 * t / T) if T > 0 else 30
            print(f"\r  {controller:<16}[{'#' * bar}{'.' * (30 - bar)}] {t:6.1f}/{T:.1f} s", end="",
                  file=self.stream, flush=True)
            self.open = True

    def done(self, controller: str, result) -> None:
        """The line of a finished run: simulated time, wall time, and the reason if it diverged."""
        t_end = float(result.t[-1]) if len(result.t) else 0.0
        why = failure(result)
        line = (f"  {controller:<16}{t_end:6.1f} s simulated in {result.wall_time:.1f} s"
                + (f"  DIVERGED: {why}" if why else ""))
        self.say(line)

    def say(self, text: str) -> None:
        if self.open:
            print("\r" + " " * 72 + "\r", end="", file=self.stream)
            self.open = False
        print(text, file=self.stream, flush=True)


def failure(result) -> str | None:
    """None for a run that finished, else why it diverged."""
    return None if result.success else result.message


# ---------------------------------------------------------------------------------------------------------
# Shared arguments: the scenario with its overrides, the controllers

def add_scenario_args(p: argparse.ArgumentParser) -> None:
    """SCENARIO, ``--set KEY=VALUE`` (repeatable) and ``--duration`` for any subcommand that runs one."""
    p.add_argument("scenario", help="a scenario name (paper, paper_tuned, ...) or a path (has a / or ends .yaml)")
    p.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                   help="override a scenario value, e.g. --set sliding_mode.Lambda=40 (repeatable; YAML value)")
    p.add_argument("--duration", type=float, help="simulate this long instead of the scenario's duration [s]")


def load_args_scenario(args):
    """The scenario of ``add_scenario_args``'s arguments, overrides applied and validated."""
    from heavyarm.diagrams.scenario import load_scenario, parse_set
    overrides = [(*parse_set(text), "--set") for text in args.overrides]
    if args.duration is not None:
        overrides.append(("duration", args.duration, "--duration"))
    if getattr(args, "engine", None) is not None:
        overrides.append(("engine", args.engine, "--engine"))
    return load_scenario(args.scenario, overrides=overrides)


def add_engine_arg(p: argparse.ArgumentParser) -> None:
    """``--engine drake|mujoco``: the simulator (default: the scenario's ``engine``, drake)."""
    p.add_argument("--engine", choices=("drake", "mujoco"),
                   help="the simulator: drake (the reference diagram) or mujoco (the same loop, the rigid-arm "
                   "family; pip install -e '.[mujoco]'); default: the scenario's engine")


def _where(args) -> str:
    from heavyarm.diagrams.scenario import resolve
    return str(resolve(args.scenario))


def controller_list(values) -> list[str]:
    """``--controllers ipsmc power`` or ``ipsmc,power``; a name given twice runs once."""
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    names = []
    for v in values:
        for c in v.replace(",", " ").split():
            if c not in CONTROLLERS:
                raise UsageError(f"--controllers: unknown controller {c!r} (choose from {', '.join(CONTROLLERS)})")
            if c not in names:
                names.append(c)
    if values and not names:
        raise UsageError("--controllers: no controller named")
    return names


def _simulate_all(scenario, controllers, where: str) -> tuple[dict, Progress]:
    from heavyarm.diagrams.scenario import check_memory
    from heavyarm.diagrams.run.simulation import simulate_many
    check_memory(scenario, len(controllers), where)
    progress = Progress()
    try:        # on up to two processes (the runs are independent: the same results as one by one)
        results = simulate_many(scenario, controllers, progress=progress, done=progress.done)
    finally:
        if progress.open:
            progress.say("")
    return results, progress


def _report_diverged(results) -> int:
    bad = {c: failure(r) for c, r in results.items() if failure(r)}
    for c, why in bad.items():
        print(f"heavyarm: {c} diverged: {why}", file=sys.stderr)
    return EXIT_DIVERGED if bad else EXIT_OK


# ---------------------------------------------------------------------------------------------------------
# Subcommands

def _model(args) -> int:
    from heavyarm.diagrams.recipe.arm import model_summary
    print(model_summary())
    return EXIT_OK


def _engine_controllers(engine: str, controllers: list[str], explicit: bool, where: str = "--controllers") -> list[str]:
    """The controllers to run on ``engine``: on MuJoCo a named one it does not run is a usage error
    (exit 2), and a default list leaves those out (``recipe.mujoco_arm.mujoco_controllers``)."""
    if engine != "mujoco":
        return controllers
    from heavyarm.diagrams.recipe.mujoco_arm import mujoco_controllers
    try:
        return mujoco_controllers(controllers, explicit, where)
    except ValueError as error:
        raise UsageError(str(error)) from None


def _compare(args) -> int:
    from heavyarm.diagrams.output import check_folder
    from heavyarm.diagrams.report.compare import summary_table, write_report
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    scenario = load_args_scenario(args)
    controllers = _engine_controllers(scenario.engine, controller_list(args.controllers) or list(CONTROLLERS),
                                      bool(args.controllers))
    out = check_folder(args.out or Path("reports") / scenario.name, make_parent=args.out is None)
    results, progress = _simulate_all(scenario, controllers, _where(args))
    progress.say("  writing the report: metrics, figures, playback ...")
    write_report(results, scenario, out)
    print(summary_table(results))
    print(f"wrote {out}/report.md and report.html")
    return _report_diverged(results)


def _run(args) -> int:
    from heavyarm.diagrams.output import check_folder
    from heavyarm.diagrams.report.compare import summary_table, write_report
    from heavyarm.diagrams.scenario import check_memory
    from heavyarm.diagrams.run.simulation import simulate
    scenario = load_args_scenario(args)
    _engine_controllers(scenario.engine, [args.controller], True, "--controller")
    out = check_folder(args.out) if args.out else None
    check_memory(scenario, 1, _where(args))
    progress = Progress()
    r = simulate(scenario, args.controller, progress=progress)
    progress.done(args.controller, r)
    print(summary_table({args.controller: r}))
    if out:
        progress.say("  writing the report: metrics, figures, playback ...")
        write_report({args.controller: r}, scenario, out)
        print(f"wrote {out}")
    return _report_diverged({args.controller: r})


def _play(args) -> int:
    import time
    from heavyarm.diagrams.output import check_file
    from heavyarm.diagrams.report.place import bed_of
    from heavyarm.diagrams.report.playback import add_legend, loopback_meshcat, record, write_static_html
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    _bounded("--fps", args.fps, *FPS_RANGE, "frames per second")
    _bounded("--serve-seconds", args.serve_seconds, *SERVE_RANGE, "s")
    scenario = load_args_scenario(args)
    html = check_file(args.html) if args.html else None
    controllers = _engine_controllers(scenario.engine, list(CONTROLLERS) if args.controller == "all" else [args.controller],
                                      args.controller != "all", "--controller")
    results, progress = _simulate_all(scenario, controllers, _where(args))
    if html:
        progress.say("  writing the playback ...")
        size = write_static_html(results, html, args.fps, bed_of(scenario))
        print(f"wrote {html} ({size / 1e6:.2f} MB, {args.fps:g} frames per second)")
        return _report_diverged(results)
    progress.say("  recording the playback ...")
    meshcat = loopback_meshcat()         # 127.0.0.1 only: nobody else on the network can see or drive it
    record(meshcat, results, args.fps, bed_of(scenario))
    add_legend(meshcat, list(results))
    print(f"Meshcat: {meshcat.web_url()}  (the run plays in Open Controls > Animations; Ctrl-C stops)", flush=True)
    try:
        if args.serve_seconds is not None:
            time.sleep(args.serve_seconds)
        else:
            while True:
                time.sleep(3600)
    except KeyboardInterrupt:   # stopping the server is how `play` ends, not an interruption of work
        pass
    return _report_diverged(results)


def _bench(args) -> int:
    _bounded("--repeat", args.repeat, *REPEAT_RANGE)
    out = Path(args.out)
    if out.exists() and not out.is_dir():
        raise UsageError(f"--out = {out}: exists and is not a folder")
    if not out.exists() and not out.parent.is_dir():
        raise UsageError(f"--out = {out}: its parent folder does not exist")
    from heavyarm.diagrams.studies.bench import run_benchmark
    from heavyarm.diagrams.studies.bench_md import benchmark_md, check_benchmark_folder, write_benchmark
    if out.is_dir():
        check_benchmark_folder(out)      # before the work: never over a file heavyarm did not write
    else:
        out.mkdir()
    result = run_benchmark(repeat=args.repeat, compare_wall=not args.no_compare, sweep=not args.no_sweep,
                           engines=not args.no_engines)
    write_benchmark(result, out)
    print(benchmark_md(result))
    print(f"wrote {out}/benchmark.md and benchmark.json")
    return EXIT_OK


def _in_process_study(args, base: str, runs: int, run, write, done: str, report: str) -> int:
    """A study run in this process on ``base`` (``--out``, ``--duration``): the folder and the memory
    checked before the first run, ``run(duration, progress)``, then ``write(data, out)``."""
    from heavyarm.diagrams.output import check_folder
    from heavyarm.diagrams.scenario import check_memory, load_scenario
    out = check_folder(args.out, make_parent=True)
    scenario = load_scenario(base, overrides=None if args.duration is None else
                             [("duration", args.duration, "--duration")])
    check_memory(scenario, runs, "--duration" if args.duration is not None else base)
    progress = Progress()
    data = run(args.duration, progress)
    progress.say(f"  {done}; writing the report ...")
    write(data, out)
    print(f"wrote {out}/{report}")
    return EXIT_OK


def _ablation(args) -> int:
    from heavyarm.diagrams.studies.ablation import STEPS, run_ablation, write_ablation
    return _in_process_study(args, "paper_si", 1, lambda d, p: run_ablation(duration=d, progress=p), write_ablation,
                             f"{len(STEPS)} steps run", "ablation.md")


def _readings(args) -> int:
    from heavyarm.diagrams.studies.readings import MACHINES, grid, run_readings, write_readings
    return _in_process_study(args, "paper", 2, lambda d, p: run_readings(duration=d, progress=p), write_readings,
                             f"{len(grid())} readings on {len(MACHINES)} machines run", "readings.md")


def _verify(args) -> int:
    from heavyarm.diagrams.output import check_folder
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    from heavyarm.diagrams.scenario import check_memory
    from heavyarm.diagrams.studies.verify import run_verify, write_verify
    scenario = load_args_scenario(args)
    scenario_mj = load_args_scenario(argparse.Namespace(**{**vars(args), "engine": "mujoco"}))   # its scope, in one line
    controllers = _engine_controllers("mujoco", controller_list(args.controllers) or list(CONTROLLERS),
                                      bool(args.controllers))
    out = check_folder(args.out or Path("reports") / f"verify_{scenario.name}", make_parent=args.out is None)
    check_memory(scenario_mj, 2, _where(args))
    progress = Progress()
    data = run_verify(scenario, controllers, progress=progress.say)
    write_verify(data, out)
    for c, r in data["controllers"].items():
        print(f"  {c:<16} tool max {r['tool_max_m']:.2g} m  {r['verdict']}")
    print(f"wrote {out}/verify.md")
    return EXIT_OK


def _diagram(args) -> int:
    from heavyarm.diagrams.report.diagram import write_diagram
    scenario = load_args_scenario(args)
    base = Path(args.out or f"{scenario.name}_{args.controller}")
    written = write_diagram(scenario, args.controller, base)
    print("wrote " + " and ".join(map(str, written)) + ("" if len(written) > 1 else " (install graphviz for the SVG)"))
    return EXIT_OK


# ---------------------------------------------------------------------------------------------------------
# Studies at scale (issue 14): sweep and tune on Dask

WORKERS_RANGE = (1, 1024)           # worker processes of a local cluster
STALL_RANGE = (1.0, 7 * 86400.0)    # s without a finished run before a study reports the cluster stuck


def _cluster_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("spec", help="the spec file (YAML; docs/sweeps.md)")
    p.add_argument("--out", help="output folder: new, or an earlier heavyarm report of the same study "
                   "(resumes it; default reports/<spec name>)")
    p.add_argument("--workers", type=int, help="local worker processes, one thread each (default: one per core)")
    p.add_argument("--scheduler", metavar="ADDRESS", help="use an existing Dask cluster, e.g. tcp://HOST:8786 "
                   "(reached within 5 s or exit 2)")
    p.add_argument("--stall-timeout", type=float, default=600.0, metavar="S",
                   help="report the cluster stuck (exit 4) when no run finishes for this long (default 600 s)")
    add_engine_arg(p)


def _check_cluster_args(args) -> None:
    import re
    if args.workers is not None:
        _bounded("--workers", args.workers, *WORKERS_RANGE)
        if args.scheduler:
            raise UsageError(f"--workers = {args.workers}: not with --scheduler (the cluster has its own workers)")
    if args.scheduler is not None and not re.fullmatch(r"(tcp|tls)://[A-Za-z0-9.\-\[\]:]+:\d{1,5}", args.scheduler):
        raise UsageError(f"--scheduler = {args.scheduler!r}: must be tcp://HOST:PORT or tls://HOST:PORT")
    _bounded("--stall-timeout", args.stall_timeout, *STALL_RANGE, "s")


def _check_study_memory(scenario_yaml: str, workers, where: str) -> None:
    """Refuses a study whose longest run's logs, once per local worker, would not fit in memory."""
    from heavyarm.diagrams.scenario import check_memory, loads_scenario
    from heavyarm.diagrams.studies.sweep import default_workers
    check_memory(loads_scenario(scenario_yaml, where), workers or default_workers(), where)


def _connect(args):
    """The client of ``--scheduler`` (fails in seconds, before anything is written), or (None, None)."""
    from heavyarm.diagrams.studies.cluster import start_client
    return start_client(scheduler=args.scheduler) if args.scheduler else (None, None)


def _sweep(args) -> int:
    from heavyarm.diagrams.studies.sweep import (RESULTS, SPEC_COPY, SweepProgress, load_spec, plan_runs, prepare_folder,
                                                 read_rows, run_sweep, write_spec_copy)
    from heavyarm.diagrams.studies.cluster import close_quietly
    from heavyarm.diagrams.output import check_folder
    from heavyarm.diagrams.report.sweep import ranking, rms_norm, write_sweep_report
    _check_cluster_args(args)
    spec = load_spec(args.spec)
    if args.engine is not None:
        import dataclasses
        spec = dataclasses.replace(spec, engine=args.engine)
    _engine_controllers(getattr(spec, "engine", "drake"), list(spec.controllers), True,
                        f"{spec.where}: controllers")
    runs = plan_runs(spec)
    _check_study_memory(max(runs, key=lambda r: r.samples).scenario_yaml, args.workers, spec.where)
    out = check_folder(args.out or Path("reports") / spec.name, make_parent=args.out is None)
    finished = {r["id"] for r in read_rows(out / RESULTS)}      # a table that is not ours: exit 2, untouched
    client, _ = _connect(args)
    try:
        out = prepare_folder(out)
        write_spec_copy(Path(args.spec), out / SPEC_COPY)
        print(f"sweep {spec.name}: {len(runs)} runs ({len(spec.controllers)} controllers) into {out}", file=sys.stderr)
        progress = SweepProgress(len(runs), sum(r.id in finished for r in runs))
        done = run_sweep(runs, out, args.workers, progress=progress, client=client, stall_timeout=args.stall_timeout)
    finally:
        if client is not None:
            close_quietly(client, None)
    print(f"  {done.ran} runs done, {done.skipped} found finished; {done.wall_time:.1f} s "
          f"({done.cluster_start:.1f} s to start the cluster, {done.workers} workers)", file=sys.stderr)
    report = write_sweep_report(spec, done.rows, out, lost=len(done.lost))
    rows = [dict(r, rms_norm=rms_norm(r)) for r in done.rows]
    present = [c for c in spec.controllers if any(r["controller"] == c for r in rows)]
    print(f"{'rank':>4}  {'controller':<16}{'runs':>6}{'raised':>8}{'failed':>9}{'median |e| m':>14}{'p90 |e| m':>12}")
    for t in ranking(rows, present):
        print(f"{t['rank']:>4}  {t['controller']:<16}{t['runs']:>6}{t['raised']:>8}{100 * t['failure_rate']:>8.1f}%"
              f"{t['median']:>14.4g}{t['p90']:>12.4g}")
    print(f"wrote {out}/{RESULTS} and {report}/report.md")
    if done.lost:
        run, why = done.lost[0]
        print(f"heavyarm: {len(done.lost)} runs lost to the cluster, not results (first: {run.controller} {run.id}, "
              f"{why}); run the same command again to do them", file=sys.stderr)
        return EXIT_CLUSTER
    return EXIT_DIVERGED if any(not r["success"] for r in done.rows) else EXIT_OK


def _tune(args) -> int:
    from heavyarm.diagrams.output import check_folder
    from heavyarm.diagrams.studies.tune import load_tune_spec, tune, write_tune_report
    _check_cluster_args(args)
    from heavyarm.diagrams.scenario import dump_scenario
    from heavyarm.diagrams.studies.tune import scenario_of
    spec = load_tune_spec(args.spec)
    import dataclasses
    if args.engine is not None:
        spec = dataclasses.replace(spec, engine=args.engine)
    if args.seed is not None:          # another search path on the same budget (its own study in the journal)
        if not 0 <= args.seed < 2**32:
            raise UsageError(f"--seed = {args.seed}: must be in [0, 4294967295]")
        spec = dataclasses.replace(spec, seed=args.seed)
    _engine_controllers(getattr(spec, "engine", "drake"), list(spec.controllers), True,
                        f"{spec.where}: controllers")
    scenarios = [scenario_of(spec, c, {}) for c in spec.training + spec.held_out]
    longest = max(scenarios, key=lambda s: s.duration / s.time_step)
    _check_study_memory(dump_scenario(longest), args.workers, spec.where)
    out = check_folder(args.out or Path("reports") / spec.name, make_parent=args.out is None)
    n_runs = len(spec.controllers) * (spec.trials * len(spec.training) + 2 * len(spec.held_out))
    from heavyarm.diagrams.studies.cluster import close_quietly
    from heavyarm.diagrams.studies.sweep import prepare_folder
    from heavyarm.diagrams.studies.tune import JOURNAL
    client, _ = _connect(args)
    try:
        out = prepare_folder(out)          # the journal goes in at once: a stopped tuning keeps its trials
        print(f"tune {spec.name}: {len(spec.controllers)} controllers x {spec.trials} trials x {len(spec.training)} "
              f"training conditions (batches of {spec.batch}), then {len(spec.held_out)} held out: {n_runs} runs; "
              f"trials kept in {out / JOURNAL}", file=sys.stderr)

        def progress(c, done, total, best, elapsed):
            print(f"  {c:<16}{done:>5}/{total} trials  best J {best:.4g}  elapsed {elapsed:.0f} s", file=sys.stderr,
                  flush=True)
        result = tune(spec, args.workers, progress=progress, client=client, journal=out / JOURNAL,
                      stall_timeout=args.stall_timeout)
    finally:
        if client is not None:
            close_quietly(client, None)
    if result["resumed"]:
        print(f"  {result['resumed']} trials were found in {out / JOURNAL} and not run again", file=sys.stderr)
    write_tune_report(spec, result, out)
    print(f"{'controller':<16}{'J train base':>14}{'J train tuned':>15}{'J held base':>13}{'J held tuned':>14}")
    for c, r in sorted(result["controllers"].items(), key=lambda kv: kv[1]["held_tuned"]):
        print(f"{c:<16}{r['train_base']:>14.4g}{r['train_tuned']:>15.4g}{r['held_base']:>13.4g}{r['held_tuned']:>14.4g}")
    print(f"wrote {out}/report.md and {out}/tuned/")
    return EXIT_OK


def build_parser() -> argparse.ArgumentParser:
    """The ``heavyarm`` argument parser (its --help lists the exit codes)."""
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    p = _Parser(prog="heavyarm", description="Hybrid IPSMC control of a heavy long manipulator (Drake)",
                epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("model", help="print the arm model summary")
    m.set_defaults(func=_model)
    c = sub.add_parser("compare", help="run every controller on SCENARIO and write the report",
                       epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scenario_args(c)
    c.add_argument("--out", help="output folder: new, or an earlier heavyarm report (default reports/<name>)")
    c.add_argument("--controllers", nargs="+", default=[], metavar="NAME",
                   help=f"subset of: {' '.join(CONTROLLERS)} (space or comma separated)")
    add_engine_arg(c)
    c.set_defaults(func=_compare)
    r = sub.add_parser("run", help="run one controller on SCENARIO", epilog=EXIT_CODES,
                       formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scenario_args(r)
    r.add_argument("--controller", default="ipsmc", choices=CONTROLLERS)
    r.add_argument("--out", help="also write a report here (new, or an earlier heavyarm report)")
    add_engine_arg(r)
    r.set_defaults(func=_run)
    pl = sub.add_parser("play", help="replay SCENARIO in Meshcat (served on 127.0.0.1 only, or --html FILE)",
                        epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scenario_args(pl)
    pl.add_argument("--controller", default="ipsmc", choices=list(CONTROLLERS) + ["all"],
                    help="one controller, or all of them side by side")
    pl.add_argument("--html", help="write a self-contained recording to this file (new, or one heavyarm wrote)")
    pl.add_argument("--fps", type=float, default=20.0,
                    help=f"recording frame rate, {FPS_RANGE[0]:g} to {FPS_RANGE[1]:g} (default 20)")
    pl.add_argument("--serve-seconds", type=float, help="stop serving after this long (default: until Ctrl-C)")
    pl.set_defaults(func=_play)
    v = sub.add_parser("verify", help="run SCENARIO on both engines (Drake, MuJoCo) and write how far they agree",
                       epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scenario_args(v)
    v.add_argument("--controllers", nargs="+", default=[], metavar="NAME",
                   help=f"subset of: {' '.join(CONTROLLERS)} (space or comma separated)")
    v.add_argument("--out", help="output folder: new, or an earlier heavyarm report (default reports/verify_<name>)")
    v.set_defaults(func=_verify)
    d = sub.add_parser("diagram", help="write the diagram of SCENARIO as Graphviz (.dot) and SVG",
                       epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    add_scenario_args(d)
    d.add_argument("--controller", default="ipsmc", choices=CONTROLLERS)
    d.add_argument("--out", help="file name without suffix (default <scenario>_<controller>)")
    d.set_defaults(func=_diagram)
    a = sub.add_parser("ablation", help="every reading of the paper one at a time, every controller; "
                       "writes reports/ablation/", epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    a.add_argument("--out", default="reports/ablation", help="output folder: new, or an earlier heavyarm report")
    a.add_argument("--duration", type=float, help="simulate this long instead of 10 s [s]")
    a.set_defaults(func=_ablation)
    rd = sub.add_parser("readings", help="every claim of the paper under every reading of Lambda, the selection and "
                        "the law's units, nominal and with a payload error; writes reports/readings/",
                        epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    rd.add_argument("--out", default="reports/readings", help="output folder: new, or an earlier heavyarm report")
    rd.add_argument("--duration", type=float, help="simulate this long instead of 10 s [s]")
    rd.set_defaults(func=_readings)
    b = sub.add_parser("bench", help="real-time factors against the all-C++ anchor; writes reports/benchmark.*")
    b.add_argument("--repeat", type=int, default=3, help=f"{REPEAT_RANGE[0]} to {REPEAT_RANGE[1]} (default 3)")
    b.add_argument("--out", default="reports")
    b.add_argument("--no-compare", action="store_true", help="skip timing a whole `compare paper`")
    b.add_argument("--no-sweep", action="store_true", help="skip the sweep throughput on 1 and 2 Dask workers")
    b.add_argument("--no-engines", action="store_true", help="skip timing the MuJoCo engine beside Drake")
    b.set_defaults(func=_bench)
    sw = sub.add_parser("sweep", help="a robustness sweep on Dask: runs, a Parquet table, a report (resumable)",
                        epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    _cluster_args(sw)
    sw.set_defaults(func=_sweep)
    tu = sub.add_parser("tune", help="equal-budget gain tuning of every controller with Optuna on Dask; "
                        "held-out comparison", epilog=EXIT_CODES, formatter_class=argparse.RawDescriptionHelpFormatter)
    _cluster_args(tu)
    tu.add_argument("--seed", type=int, default=None, metavar="N",
                    help="the samplers' seed instead of the spec's: another search path with the same budget")
    tu.set_defaults(func=_tune)
    return p


def main(argv=None) -> int:
    """Runs the command line.

    Args:
        argv: the arguments (default: ``sys.argv[1:]``).
    Returns:
        The exit code: 0 ok, 2 bad input, 3 a run diverged, 4 runs lost to the cluster, 130 Ctrl-C.
    """
    from heavyarm.diagrams.output import OutputError
    from heavyarm.diagrams.scenario import ScenarioError
    from heavyarm.diagrams.studies.cluster import ClusterError
    ctrl_c = CtrlC()
    try:
        args = build_parser().parse_args(argv)
        with ctrl_c:
            code = args.func(args)
        if ctrl_c.pressed and args.func is not _play:     # a Ctrl-C that Python dropped (see _CtrlC)
            raise KeyboardInterrupt
        sys.stdout.flush()        # here, not at exit: a reader that has gone is handled below
        return code
    except KeyboardInterrupt:
        print(("\n" if sys.stderr.isatty() else "") + "heavyarm: interrupted (Ctrl-C); nothing half-written was left",
              file=sys.stderr)
        return EXIT_INTERRUPTED
    except (UsageError, ScenarioError, OutputError) as exc:
        print(f"heavyarm: error: {exc}", file=sys.stderr)
        return EXIT_BAD_INPUT
    except ClusterError as exc:   # unreachable at the start: nothing written; stalled later: the table kept
        print(f"heavyarm: {'cluster' if exc.code == EXIT_CLUSTER else 'error'}: {exc}", file=sys.stderr)
        return exc.code
    except BrokenPipeError:       # `heavyarm model | head`: the reader has gone; say nothing more
        import os
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except OSError as exc:        # a full disk, a read-only folder: every write went through a temporary
        print(f"heavyarm: error: {exc.filename or ''}{': ' if exc.filename else ''}{exc.strerror or exc}; "
              "nothing half-written was left (the earlier output, if any, is whole)", file=sys.stderr)
        return 1
    finally:
        ctrl_c.close()            # put back even if a Ctrl-C cut its ``__exit__`` short


if __name__ == "__main__":
    sys.exit(main())
