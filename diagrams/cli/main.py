"""The ``heavyarm`` command line: model, run, compare."""
from __future__ import annotations

import argparse
import sys
from pathlib import Path


def _model(args) -> int:
    from heavyarm.diagrams.recipe.arm import model_summary
    print(model_summary())
    return 0


def _controllers(text):
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    names = [c for c in text.replace(",", " ").split() if c]
    for c in names:
        if c not in CONTROLLERS:
            raise argparse.ArgumentTypeError(f"unknown controller {c!r} (choose from {', '.join(CONTROLLERS)})")
    return names


def _progress(controller: str, t: float, T: float) -> None:
    bar = int(30 * t / T) if T > 0 else 30
    end = "\n" if t >= T - 1e-12 else ""
    print(f"\r  {controller:<16}[{'#' * bar}{'.' * (30 - bar)}] {t:5.1f}/{T:.1f} s", end=end, file=sys.stderr,
          flush=True)


def _compare(args) -> int:
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    from heavyarm.diagrams.experiment.report import compare, summary_table
    from heavyarm.diagrams.experiment.scenario import load_scenario
    scenario = load_scenario(args.scenario)
    out = Path(args.out or f"reports/{scenario.name}")
    controllers = args.controllers or list(CONTROLLERS)
    results = compare(scenario, out, controllers, progress=_progress, duration=args.duration)
    print(summary_table(results))
    print(f"wrote {out}/report.md and report.html")
    return 0


def _run(args) -> int:
    from heavyarm.diagrams.experiment.report import summary_table, write_report
    from heavyarm.diagrams.experiment.scenario import load_scenario
    from heavyarm.diagrams.experiment.simulation import simulate
    scenario = load_scenario(args.scenario)
    r = simulate(scenario, args.controller, progress=_progress, duration=args.duration)
    print(summary_table({args.controller: r}))
    if args.out:
        write_report({args.controller: r}, scenario, Path(args.out))
        print(f"wrote {args.out}")
    return 0


def _play(args) -> int:
    import time
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    from heavyarm.diagrams.experiment.playback import record, write_static_html
    from heavyarm.diagrams.experiment.scenario import load_scenario
    from heavyarm.diagrams.experiment.simulation import simulate
    scenario = load_scenario(args.scenario)
    controllers = list(CONTROLLERS) if args.controller == "all" else [args.controller]
    results = {c: simulate(scenario, c, progress=_progress, duration=args.duration) for c in controllers}
    if args.html:
        size = write_static_html(results, Path(args.html), args.fps)
        print(f"wrote {args.html} ({size / 1e6:.2f} MB, {args.fps:g} frames per second)")
        return 0
    from pydrake.geometry import StartMeshcat
    meshcat = StartMeshcat()
    record(meshcat, results, args.fps)
    print(f"Meshcat: {meshcat.web_url()}  (the run plays in Open Controls > Animations; Ctrl-C stops)", flush=True)
    try:
        if args.serve_seconds is not None:
            time.sleep(args.serve_seconds)
        else:
            while True:
                time.sleep(3600)
    except KeyboardInterrupt:
        pass
    return 0


def _bench(args) -> int:
    from heavyarm.diagrams.experiment.bench import benchmark_md, run_benchmark, write_benchmark
    result = run_benchmark(repeat=args.repeat, compare_wall=not args.no_compare)
    write_benchmark(result, Path(args.out))
    print(benchmark_md(result))
    print(f"wrote {args.out}/benchmark.md and benchmark.json")
    return 0


def _diagram(args) -> int:
    from heavyarm.diagrams.experiment.diagram import diagram_graphviz, render
    from heavyarm.diagrams.experiment.scenario import load_scenario
    scenario = load_scenario(args.scenario)
    text = diagram_graphviz(scenario, args.controller)
    base = Path(args.out or f"{scenario.name}_{args.controller}")
    written = []
    for suffix, data in ((".dot", text.encode()), (".svg", render(text, "svg"))):
        if data is None:
            continue
        path = base.with_name(base.name + suffix)
        tmp = path.with_name(f".{path.name}.tmp")
        tmp.write_bytes(data)
        tmp.replace(path)
        written.append(str(path))
    print("wrote " + " and ".join(written) + ("" if len(written) > 1 else " (install graphviz for the SVG)"))
    return 0


def build_parser() -> argparse.ArgumentParser:
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    p = argparse.ArgumentParser(prog="heavyarm", description="Hybrid IPSMC control of a heavy long manipulator (Drake)")
    sub = p.add_subparsers(dest="command", required=True)
    m = sub.add_parser("model", help="print the arm model summary")
    m.set_defaults(func=_model)
    c = sub.add_parser("compare", help="run every controller on SCENARIO and write the report")
    c.add_argument("scenario", help="a name from diagrams/scenarios/ or a path to a YAML file")
    c.add_argument("--out", help="output folder (default reports/<scenario name>)")
    c.add_argument("--controllers", type=_controllers, help=f"subset of: {' '.join(CONTROLLERS)}")
    c.add_argument("--duration", type=float, help="simulate this long instead of the scenario's duration [s]")
    c.set_defaults(func=_compare)
    r = sub.add_parser("run", help="run one controller on SCENARIO")
    r.add_argument("scenario")
    r.add_argument("--controller", default="ipsmc", choices=CONTROLLERS)
    r.add_argument("--out")
    r.add_argument("--duration", type=float)
    r.set_defaults(func=_run)
    pl = sub.add_parser("play", help="replay SCENARIO in Meshcat (served on localhost, or --html FILE)")
    pl.add_argument("scenario")
    pl.add_argument("--controller", default="ipsmc", choices=list(CONTROLLERS) + ["all"],
                    help="one controller, or all of them side by side")
    pl.add_argument("--html", help="write a self-contained static recording to this file instead of serving")
    pl.add_argument("--fps", type=float, default=20.0, help="recording frame rate (default 20)")
    pl.add_argument("--duration", type=float)
    pl.add_argument("--serve-seconds", type=float, help="stop serving after this long (default: until Ctrl-C)")
    pl.set_defaults(func=_play)
    d = sub.add_parser("diagram", help="write the diagram of SCENARIO as Graphviz (.dot) and SVG")
    d.add_argument("scenario")
    d.add_argument("--controller", default="ipsmc", choices=CONTROLLERS)
    d.add_argument("--out", help="file name without suffix (default <scenario>_<controller>)")
    d.set_defaults(func=_diagram)
    b = sub.add_parser("bench", help="real-time factors against the all-C++ anchor; writes reports/benchmark.*")
    b.add_argument("--repeat", type=int, default=3)
    b.add_argument("--out", default="reports")
    b.add_argument("--no-compare", action="store_true", help="skip timing a whole `compare paper`")
    b.set_defaults(func=_bench)
    return p


def main(argv=None) -> int:
    from heavyarm.diagrams.experiment.scenario import ScenarioError
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except ScenarioError as exc:
        print(f"heavyarm: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
