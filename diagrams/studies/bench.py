"""``heavyarm bench``: real-time factors of every controller against the all-C++ anchor, in one run.

Each controller's run of the `paper` scenario is paired with a run of the anchor (Drake's
InverseDynamicsController, plan source, saturation, disturbance and loggers, all C++; no Python
system in the loop), the two simulators taking turns a quarter of a simulated second at a time
(``paired_realtime_factors``), so that the ratio of each pair is measured under the same machine load.
The anchor is the fixed yardstick of issue 15 (``anchor_scenario``: the same diagram as when the
issue measured it).  The wall time of a whole ``heavyarm compare paper`` (every controller, figures,
report) is timed too, and where a step's CPU time goes (``step_profile``, beside the anchor's), and
what the first run after installing costs (``first_run``: numba compiles the position loop once).
"""
from __future__ import annotations

import datetime
import os
import statistics
import tempfile
import time
from pathlib import Path

import numpy as np
from pydrake.systems.analysis import Simulator

from heavyarm.diagrams.recipe.figure5 import CONTROLLERS, build
from heavyarm.diagrams.recipe.parts import set_initial_state
from heavyarm.diagrams.report.provenance import machine
from heavyarm.diagrams.scenario import load_scenario


def realtime_factor(scenario, controller, measure_force=True, anchor=False) -> float:
    """Simulated seconds per CPU second of AdvanceTo over the scenario's duration (build excluded;
    CPU time, so that another process on the machine moves it less than it moves wall time).
    ``anchor``: the diagram as the yardstick was measured (a logger per signal)."""
    return scenario.duration / _cpu_run(scenario, controller, measure_force, anchor)


def anchor_scenario(scenario):
    """The fixed yardstick: ``scenario`` for the all-C++ computed-torque diagram as the speed issue
    measured it (plan source, InverseDynamicsController, saturation, one symbolic disturbance,
    loggers): without the force sensor (``measure_force=False``) and without the friction
    compensation block, whose cost would otherwise move the yardstick."""
    import dataclasses
    return dataclasses.replace(scenario, controller_model=dataclasses.replace(scenario.controller_model,
                                                                             f_v=0.0, f_s=0.0))


ANCHOR_ONE_LOGGER = "anchor, one logger"
"""The row of the anchor's diagram logged as every other diagram is (one VectorLogSink): how much of a
ratio to the yardstick the logging alone makes."""


def run_benchmark(repeat: int = 3, scenario_name: str = "paper", controllers=CONTROLLERS, progress=True,
                  compare_wall: bool = True, sweep: bool = True, engines: bool = True) -> dict:
    """Every controller's real-time factor, each run paired with an anchor run (module docstring).

    Args:
        repeat: pairs per controller; scenario_name: the scenario; controllers: which to time;
        progress: print a line per pair; compare_wall: also time a whole ``compare``; sweep: also
        time the same sweep on 1 and 2 Dask workers (``sweep_throughput``); engines: also time every
        controller's whole run on Drake and on MuJoCo (``verify.engine_throughput``; with mujoco installed).
    Returns:
        The benchmark as plain data (``benchmark_md`` renders it).
    """
    scenario = load_scenario(scenario_name)
    rows = {c: {"rtf": [], "anchor_rtf": [], "ratio": []} for c in controllers}
    anchor = anchor_scenario(scenario)
    where = machine()
    where["load_before"] = os.getloadavg()
    if progress:
        print(f"  on {where['cpu']}, {where['cores']} cores, load {where['load_before'][0]:.2f} "
              f"(1 min) {where['load_before'][1]:.2f} (5 min)", flush=True)
    realtime_factor(anchor, "computed_torque", measure_force=False, anchor=True)     # warm-up: imports, caches
    rows[ANCHOR_ONE_LOGGER] = {"rtf": [], "anchor_rtf": [], "ratio": []}
    for k in range(repeat):
        for c in (*controllers, ANCHOR_ONE_LOGGER):
            if c == ANCHOR_ONE_LOGGER:      # the yardstick's own diagram as every other diagram now logs
                r, a = paired_realtime_factors(anchor, "computed_torque", anchor, measure_force=False)
            else:
                r, a = paired_realtime_factors(scenario, c, anchor)
            rows[c]["rtf"].append(r)
            rows[c]["anchor_rtf"].append(a)
            rows[c]["ratio"].append(r / a)
            if progress:
                print(f"  repeat {k + 1}/{repeat}  {c:<16} {r:6.2f}x real time   anchor {a:6.2f}x   ratio {r / a:.3f}",
                      flush=True)
    from heavyarm.diagrams.run.simulation import simulate
    simulate(scenario, controllers[0], duration=0.05)       # warm-up of simulate's own path
    whole = {}
    for c in controllers:       # the whole run as a user calls it (issue 24 item 2), paired with the anchor's
        whole[c] = paired_whole_runs(scenario, c, anchor, repeat)
        if progress:
            print(f"  whole run      {c:<16} {whole[c]['cpu_median']:6.2f} s CPU   anchor "
                  f"{whole[c]['anchor_cpu_median']:6.2f} s   ratio {whole[c]['ratio_median']:.3f}", flush=True)
    result = {"date": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
              "scenario": scenario_name, "duration_s": scenario.duration, "repeat": repeat, "machine": where,
              "whole": whole,
              "anchor": "computed_torque without friction compensation, all C++ (InverseDynamicsController, "
                        "TrajectorySource, Saturation, "
                        "SymbolicVectorSystem disturbance, a VectorLogSink per signal), no force sensor",
              "pair_chunk_s": PAIR_CHUNK, "controllers": {}}
    for c, d in rows.items():
        result["controllers"][c] = {
            "rtf_median": statistics.median(d["rtf"]), "rtf_min": min(d["rtf"]), "rtf_max": max(d["rtf"]),
            "ratio_median": statistics.median(d["ratio"]), "ratio_min": min(d["ratio"]), "ratio_max": max(d["ratio"]),
            "anchor_rtf_median": statistics.median(d["anchor_rtf"]), "samples": d}
    result["profile_ipsmc"] = profile("ipsmc", scenario)
    result["profile_anchor"] = profile("computed_torque", anchor, measure_force=False, anchor=True)
    result["step"] = step_profile(scenario, repeat=max(1, min(repeat, 3)))
    result["step_parts"] = step_parts(scenario, repeat=max(1, min(repeat, 2)))
    result["first_run"] = first_run()
    result["leftover"] = leftover_per_run(scenario)
    if compare_wall:
        import subprocess
        import sys
        import resource
        with tempfile.TemporaryDirectory() as tmp:     # the user's command, as a user runs it
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            start = time.perf_counter()
            subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", "compare", scenario_name, "--out",
                            str(Path(tmp) / "report")], capture_output=True)    # exit 3 (a divergence) is timed too
            result["compare_wall_s"] = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            result["compare_cpu_s"] = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    import importlib.util
    if engines and importlib.util.find_spec("mujoco") is not None:     # the second engine (issue 25)
        from heavyarm.diagrams.studies.verify import engine_throughput
        if progress:
            print("  engines: every controller's whole run on Drake and on MuJoCo", flush=True)
        from heavyarm.diagrams.recipe.mujoco_arm import mujoco_controllers     # the ones both engines run
        result["engines"] = engine_throughput(scenario, mujoco_controllers(list(controllers), explicit=False),
                                              repeat=max(1, min(repeat, 3)))
    if sweep:
        if progress:
            print(f"  sweep throughput: {SWEEP_RUNS} runs of {SWEEP_DURATION:g} s, serially, then on 1 and 2 "
                  "Dask workers", flush=True)
        result["sweep"] = sweep_throughput()
    where["load_after"] = os.getloadavg()
    return result


SWEEP_RUNS, SWEEP_DURATION = 20, 2.0    # the scaling sweep: 20 noise seeds of `paper`, 2 s each (ipsmc)
SWEEP_TARGET = 1.7                      # 2 workers against 1, on this 2-core machine (issue 14)
SWEEP_ROUNDS = 3                        # rounds of serial, 1 worker, 2 workers (medians: the machine's speed drifts)


def sweep_throughput(n_runs: int = SWEEP_RUNS, duration: float = SWEEP_DURATION, rounds: int = SWEEP_ROUNDS) -> dict:
    """The same sweep serially in this process and on a LocalCluster of 1 and of 2 single-threaded
    workers (``sweep.measure_scaling``): wall times, runs per minute, the 2-against-1 speed-up and
    the cluster's overhead per run (1-worker wall minus serial wall, over the runs)."""
    from heavyarm.diagrams.studies.sweep import measure_scaling
    m = measure_scaling(n_runs=n_runs, duration=duration, workers=(1, 2), rounds=rounds)
    m["runs_per_minute"] = {n: 60.0 * n_runs / w["wall"] for n, w in m["workers"].items()}
    m["runs_per_minute"]["serial"] = 60.0 * n_runs / m["serial"]
    m["runs_per_cpu_minute"] = {"serial": 60.0 * n_runs / m["serial_cpu"]}
    for n, w in m["workers"].items():
        m["runs_per_cpu_minute"][n] = {"warm": 60.0 * n_runs / w["cpu"], "end_to_end": 60.0 * n_runs / w["cpu_end_to_end"]}
    m["load_after"] = os.getloadavg()[0]
    return m


STEP_PARTS = {
    "reaction_not_read": "the weld's reaction not read (the load at rest instead)",
    "reaction_not_converted": "the reaction evaluated but not converted to Python (EvalAbstract)",
    "filters_as_blocks": "the impedance filter and the force loop as their five C++ blocks, not in the update "
                         "(the same run bit for bit; a negative share is what hosting them saves)",
}
"""What ``step_parts`` changes in ipsmc's paper diagram, one at a time: the reaction's variants are an
upper bound on what reading the force another way could save (the physics changes, so the result is a
cost, not a run); the filters' variant is the diagram before they were hosted (the same run)."""


def step_parts(scenario, repeat: int = 2, chunk: float | None = None) -> dict:
    """What parts of ipsmc's step cost, by leaving each out (``STEP_PARTS``): the diagram as built and
    one diagram per part left out, all advancing by turns ``chunk`` simulated seconds at a time (in
    alternating order); CPU us per step (medians over ``repeat``), and each part's share of the step
    as built.  The parts are left out by replacing, while the diagram is built, the position loop's
    step closure (the reaction read) or ``parts.add_impedance`` and ``parts.add_force_loop``
    (``step_part_simulator``)."""
    kinds = ["as_built", *STEP_PARTS]
    n = scenario.duration / scenario.time_step
    per_step = {k: [] for k in kinds}
    for _ in range(repeat):
        built = []
        sims = [step_part_simulator(scenario, k, built) for k in kinds]
        spent = take_turns([sim.AdvanceTo for sim in sims], scenario.duration, chunk)
        del sims
        _release(built)
        for k, cpu in zip(kinds, spent):
            per_step[k].append(1e6 * cpu / n)
    out = {k: statistics.median(v) for k, v in per_step.items()}
    out["share"] = {k: 1.0 - out[k] / out["as_built"] for k in STEP_PARTS}
    return out


def step_part_simulator(scenario, kind: str, built: list | None = None):
    """The initialized simulator of ipsmc on ``scenario`` with the part ``kind`` of ``STEP_PARTS``
    changed ("as_built": nothing), as ``step_parts`` times it (its station appended to ``built``)."""
    from heavyarm.systems.compiled_loop import hosted_update
    from heavyarm.systems.sliding_mode import SlidingModeController
    make_step = SlidingModeController._compiled_step
    zero3 = np.zeros(3)

    def step_without(read):
        def make(self):
            if self._imp is None:
                raise ValueError("step_parts times the diagram whose position loop hosts the filters (paper)")
            P, inputs, (A, B, C, D, K) = self._P, self._packed.Eval, self._imp
            F = np.array(self.at_rest())    # a constant force where the reaction was: its cost is what is measured
            F.setflags(write=False)         # (read-only, as the reaction's: the same compiled signature)
            evaluate = self._reaction.EvalAbstract

            def step_without_the_reaction(context, state):
                if read:
                    evaluate(context)
                hosted_update(P, A, B, C, D, K, inputs(context), F, zero3, state.get_mutable_value(0),
                              state.get_mutable_value(1), state.get_mutable_value(2), True)
            return step_without_the_reaction
        return make

    try:
        if kind == "reaction_not_read":
            SlidingModeController._compiled_step = step_without(False)
        elif kind == "reaction_not_converted":
            SlidingModeController._compiled_step = step_without(True)
        sim, station = _simulator(scenario, "ipsmc", True, station=True, host_filters=kind != "filters_as_blocks")
        if built is not None:
            built.append(station)
        return sim
    finally:     # (the initialization built the step closure)
        SlidingModeController._compiled_step = make_step


def step_profile(scenario, repeat: int = 3) -> dict:
    """Where a 1 ms step goes, CPU time per step [us] (medians over ``repeat`` interleaved runs of the
    whole scenario): the anchor's whole step, ipsmc's whole step, and within it the one Python
    callback (the position loop's update: reading its inputs and the weld's reaction, and the
    compiled update ``compiled_loop.hosted_update``: the impedance filter, the force loop and the law),
    the compiled update alone, and the rest (the SAP step, the C++ blocks, the loggers and the
    framework)."""
    from heavyarm.systems import sliding_mode as sm
    from heavyarm.systems.sliding_mode import SlidingModeController
    n = scenario.duration / scenario.time_step
    anchor = anchor_scenario(scenario)
    rows = {"anchor": [], "ipsmc": [], "callback": [], "law": []}
    make_step, kernel, plain = SlidingModeController._compiled_step, sm.hosted_update, sm.cc.update
    spent = {"callback": 0.0, "law": 0.0}

    def timed_step(self):
        step = make_step(self)

        def timed(context, state):
            start = time.process_time()
            step(context, state)
            spent["callback"] += time.process_time() - start
        return timed

    def timed(update):
        def timed_update(*args):
            start = time.process_time()
            update(*args)
            spent["law"] += time.process_time() - start
        return timed_update
    timed_kernel, timed_plain = timed(kernel), timed(plain)

    for _ in range(repeat):
        spent.update(callback=0.0, law=0.0)
        SlidingModeController._compiled_step, sm.hosted_update = timed_step, timed_kernel
        sm.cc.update = timed_plain      # (a position loop that does not host the filters)
        try:        # the anchor has no Python system: the timers time only ipsmc's
            r, a = paired_realtime_factors(scenario, "ipsmc", anchor)
        finally:
            SlidingModeController._compiled_step, sm.hosted_update = make_step, kernel
            sm.cc.update = plain
        rows["ipsmc"].append(1e6 * scenario.duration / r / n)
        rows["anchor"].append(1e6 * scenario.duration / a / n)
        rows["callback"].append(1e6 * spent["callback"] / n)
        rows["law"].append(1e6 * spent["law"] / n)
    out = {k: statistics.median(v) for k, v in rows.items()}
    out["rest"] = out["ipsmc"] - out["callback"]
    watch = [watch_cost(scenario) for _ in range(repeat)]
    out["watch"], out["watch_min"], out["watch_max"] = statistics.median(watch), min(watch), max(watch)
    out["note"] = ("the timers add about 1 us to each timed call; the anchor has no Python system in its loop")
    return out


def watch_cost(scenario, controller: str = "ipsmc", chunk: float | None = None) -> float:
    """CPU microseconds per step that ``simulate``'s watch adds to the loop: the same diagram advanced
    bare and under the watch (``simulation.advance_watched``: 0.1 s at a time, each 10 ms instant judged),
    the two taking turns ``chunk`` simulated seconds at a time."""
    from heavyarm.diagrams.run.simulation import _Monitor, advance_watched
    sims = [_simulator(scenario, controller, True, station=True) for _ in range(2)]
    (bare, _), (watched, station) = sims
    ctx = watched.get_context()
    monitor = _Monitor(station, station.plant.GetMyContextFromRoot(ctx), controller, scenario.duration,
                       scenario.time_step, None)
    spent = take_turns([bare.AdvanceTo, lambda t: advance_watched(watched, monitor, t)], scenario.duration, chunk)
    stations = [st for _, st in sims]
    del sims, bare, watched, station, monitor, ctx
    _release(stations)
    return 1e6 * (spent[1] - spent[0]) / (scenario.duration / scenario.time_step)


def _simulator(scenario, controller, measure_force, anchor=False, station=False, host_filters=True):
    """The initialized simulator of ``controller`` on ``scenario`` (the fast diagram; ``anchor``: with
    the yardstick's logger per signal; ``host_filters``: ``figure5.build``'s); with ``station``,
    (simulator, the built station)."""
    built = build(scenario, controller, measure_force=measure_force, separate_loggers=anchor,
                  host_filters=host_filters)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    set_initial_state(built.plant, built.plant.GetMyMutableContextFromRoot(ctx),
                      scenario.trajectory.q_init if built.q_start is None else built.q_start,
                      built.delays, ctx)
    sim.Initialize()
    return (sim, built) if station else sim


def _release(stations) -> None:
    """Releases the stations a figure built (``figure5.Station.release``), once its simulators are used
    no more: left alive, as pydrake keeps them, the loop pairs' 42 diagrams slowed the benchmark's later
    whole runs by 4-7 % against the same runs in a fresh process."""
    for station in stations:
        station.release()


def _cpu_run(scenario, controller, measure_force, anchor=False) -> float:
    """CPU seconds of AdvanceTo over the scenario (build excluded)."""
    sim, station = _simulator(scenario, controller, measure_force, anchor, station=True)
    start = time.process_time()
    sim.AdvanceTo(scenario.duration)
    spent = time.process_time() - start
    del sim
    _release([station])
    return spent


def anchor_whole_run(anchor) -> float:
    """CPU seconds of the anchor's whole run as a user would make it: build the diagram, set the
    initial state, advance over the scenario, read its logs (``anchor``: its scenario)."""
    from heavyarm.diagrams.recipe.parts import read_logs
    start = time.process_time()
    sim, built = _simulator(anchor, "computed_torque", False, anchor=True, station=True)
    sim.AdvanceTo(anchor.duration)
    read_logs(built.loggers, sim.get_context())
    del sim
    _release([built])       # as simulate releases its station
    return time.process_time() - start


def whole_run(scenario, controller) -> float:
    """CPU seconds of ``simulate(scenario, controller)`` as a user calls it: the build, the run under
    its watch, the logs read, the metrics."""
    from heavyarm.diagrams.run.simulation import simulate
    start = time.process_time()
    simulate(scenario, controller)
    return time.process_time() - start


def paired_whole_runs(scenario, controller, anchor, repeat: int = 3) -> dict:
    """Whole-run CPU times of ``controller`` (``whole_run``) and of the anchor (``anchor_whole_run``),
    ``repeat`` pairs run back to back in alternating order (A B, B A, ...): the ratio anchor / run of
    each pair, and their median, min and max.  Both read the plan this process has already sampled
    (the benchmark's warm-up samples it), so neither pays for it."""
    ratios, runs, anchors = [], [], []
    for k in range(repeat):
        pair = [None, None]
        for i in ((0, 1) if k % 2 == 0 else (1, 0)):
            pair[i] = whole_run(scenario, controller) if i == 0 else anchor_whole_run(anchor)
        runs.append(pair[0])
        anchors.append(pair[1])
        ratios.append(pair[1] / pair[0])
    return {"ratio_median": statistics.median(ratios), "ratio_min": min(ratios), "ratio_max": max(ratios),
            "cpu_median": statistics.median(runs), "anchor_cpu_median": statistics.median(anchors),
            "samples": {"ratio": ratios, "cpu": runs, "anchor_cpu": anchors}}


PAIR_CHUNK = 0.25       # s simulated: the grain at which a pair's two runs take turns


def paired_realtime_factors(scenario, controller, anchor, chunk: float = PAIR_CHUNK,
                            measure_force: bool = True) -> tuple[float, float]:
    """The real-time factors of ``controller`` on ``scenario`` and of the anchor (``anchor``: its
    scenario), measured as one interleaved pair: both simulators are built and initialized, then
    advanced by turns, ``chunk`` simulated seconds at a time (in the order A B B A A B ..., so that
    neither always runs first), each turn's CPU time added to its own run.  A change of the machine's
    speed (another process, a neighbour on the host, the CPU's clock) then falls on both runs of the
    pair nearly equally, where runs one after the other each see a different 1-2 s of the machine."""
    pairs = [_simulator(scenario, controller, measure_force, station=True),
             _simulator(anchor, "computed_torque", False, anchor=True, station=True)]
    spent = take_turns([sim.AdvanceTo for sim, _ in pairs], scenario.duration, chunk)
    stations = [st for _, st in pairs]
    del pairs
    _release(stations)
    return scenario.duration / spent[0], scenario.duration / spent[1]


def take_turns(advances, duration: float, chunk: float | None = None) -> list[float]:
    """CPU seconds each of ``advances`` (callables advancing their own simulation to a time) spends
    going to ``duration``, ``chunk`` simulated seconds at a time (PAIR_CHUNK if None), taking turns in
    alternating order (A B C, C B A, A B C, ...), so that the machine's drifting speed falls on all alike."""
    chunk = chunk or PAIR_CHUNK
    spent, t, turn = [0.0] * len(advances), 0.0, 0
    order = list(range(len(advances)))
    while t < duration - 1e-12:
        t = min(t + chunk, duration)
        for i in (order if turn % 2 == 0 else order[::-1]):
            start = time.process_time()
            advances[i](t)
            spent[i] += time.process_time() - start
        turn += 1
    return spent


def leftover_per_run(scenario, controller: str = "ipsmc", runs: int = 4) -> dict:
    """What a whole run leaves behind in its process: the growth of the resident memory (Linux's
    /proc/self/statm) over ``runs`` runs of ``simulate``, after one to fill the process's caches, per
    run [MB], and the diagrams alive after them (``figure5.Station.release``: a sweep's worker runs
    thousands)."""
    import gc
    from pydrake.systems.framework import Diagram
    from heavyarm.diagrams.run.simulation import simulate

    def resident_mb():
        try:            # Linux; elsewhere only the diagrams are counted
            with open("/proc/self/statm") as f:
                return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2 ** 20
        except (OSError, ValueError):
            return None
    simulate(scenario, controller)
    gc.collect()
    before, diagrams = resident_mb(), sum(isinstance(o, Diagram) for o in gc.get_objects())
    for _ in range(runs):
        simulate(scenario, controller)
    gc.collect()
    after = resident_mb()
    return {"controller": controller, "runs": runs,
            "mb_per_run": None if before is None or after is None else (after - before) / runs,
            "diagrams_left": sum(isinstance(o, Diagram) for o in gc.get_objects()) - diagrams}


def first_run() -> dict:
    """CPU seconds of a fresh process simulating 10 ms of ipsmc, each in a compiled-code cache of its
    own (``NUMBA_CACHE_DIR``, so that nothing this process or earlier runs compiled is in it): after the
    install's precompile (``python -m heavyarm.systems.precompile`` into an empty folder, as ``pip
    install`` runs it; what the first run after installing costs), once more on that folder (warm), and
    in an empty folder (what the first run would cost without the precompile: numba compiles every
    function the run calls).  ``installed_s - warm_s`` is what the first run after installing costs more
    than a later one (issue 24 item 4: at most 2 s); ``precompile_s`` is the install step's CPU."""
    import resource
    import subprocess
    import sys
    code = ("import time; t = time.process_time(); from heavyarm.diagrams import load_scenario, simulate; "
            "simulate(load_scenario('paper', overrides={'duration': 0.01}), 'ipsmc'); "
            "print(time.process_time() - t)")

    def once(env) -> float:
        p = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, timeout=900)
        try:
            return float(p.stdout.strip().splitlines()[-1])
        except (ValueError, IndexError):
            return float("nan")
    clean = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = {}
    with tempfile.TemporaryDirectory() as installed, tempfile.TemporaryDirectory() as empty:
        env = {**clean, "NUMBA_CACHE_DIR": installed}
        before = resource.getrusage(resource.RUSAGE_CHILDREN)
        subprocess.run([sys.executable, "-m", "heavyarm.systems.precompile"], env=env, capture_output=True,
                       timeout=1800)
        after = resource.getrusage(resource.RUSAGE_CHILDREN)
        out["precompile_s"] = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
        out["installed_s"] = once(env)
        out["warm_s"] = once(env)
        out["empty_cache_s"] = once({**clean, "NUMBA_CACHE_DIR": empty})
    out["cached_s"] = out["warm_s"]         # the name earlier benchmarks used
    return out


def profile(controller: str, scenario, seconds: float = 3.0, top: int = 12, measure_force: bool = True,
            anchor: bool = False) -> list[dict]:
    """cProfile of ``seconds`` of one run (the fast diagram; ``anchor``: the yardstick's): the top
    entries by own time."""
    import cProfile
    import dataclasses
    import pstats
    s = dataclasses.replace(scenario, duration=seconds)
    built = build(s, controller, measure_force=measure_force, separate_loggers=anchor)
    sim = Simulator(built.diagram)
    sim.Initialize()
    prof = cProfile.Profile()
    prof.enable()
    sim.AdvanceTo(seconds)
    prof.disable()
    del sim
    built.release()
    stats = pstats.Stats(prof)
    steps = seconds / s.time_step
    rows = []
    for (file, line, func), (cc, nc, tt, ct, _) in stats.stats.items():
        rows.append({"function": f"{Path(file).name}:{line}({func})" if line else func,
                     "calls_per_step": nc / steps, "own_us_per_step": 1e6 * tt / steps,
                     "cumulative_us_per_step": 1e6 * ct / steps})
    return sorted(rows, key=lambda r: -r["own_us_per_step"])[:top]


TARGETS = (("ipsmc", 0.9), ("power", 0.85), ("sign", 0.85), ("impedance", 0.85))
"""Issue 24's targets: the median ratio to the anchor of each controller's whole run (``simulate`` under
its watch, against the anchor's whole run) at least this, every hybrid law and the impedance baseline;
and the whole ``heavyarm compare paper`` under COMPARE_TARGET seconds of wall time."""
COMPARE_TARGET = 20.0
FIRST_RUN_TARGET = 2.0      # s of CPU the first run after installing may cost more than a warm one
