"""The benchmark's whole-run pairs and its targets (issue 24): the ratio is the anchor's CPU over the
run's, pair by pair, and the report names the machine and judges each target against its bound."""
import dataclasses
import statistics

import pytest

from heavyarm.diagrams.scenario import load_scenario
from heavyarm.diagrams.studies import bench, bench_md


def test_whole_run_pairs_divide_the_anchor_by_the_run_pair_by_pair():
    s = dataclasses.replace(load_scenario("paper"), duration=0.05)
    w = bench.paired_whole_runs(s, "impedance", bench.anchor_scenario(s), repeat=3)
    cpu, anchor, ratio = w["samples"]["cpu"], w["samples"]["anchor_cpu"], w["samples"]["ratio"]
    assert len(ratio) == 3 and all(c > 0 for c in cpu + anchor)
    assert ratio == pytest.approx([a / c for a, c in zip(anchor, cpu)])       # not run / anchor
    assert w["ratio_median"] == pytest.approx(statistics.median(ratio))
    assert w["ratio_min"] == min(ratio) and w["ratio_max"] == max(ratio)


def test_the_report_names_the_machine_and_judges_each_target_by_its_own_bound():
    whole = {c: {"cpu_median": 1.0, "anchor_cpu_median": r, "ratio_median": r, "ratio_min": r, "ratio_max": r}
             for c, r in (("ipsmc", 0.89), ("power", 0.86), ("sign", 0.84), ("impedance", 0.95))}
    r = {"date": "d", "scenario": "paper", "duration_s": 10.0, "repeat": 3, "anchor": "a", "controllers": {},
         "whole": whole, "first_run": {"installed_s": 3.0, "empty_cache_s": 20.0, "warm_s": 1.5, "cached_s": 1.5},
         "machine": {"cpu": "AMD EPYC 7B13", "cores": 2, "platform": "p", "python": "3", "drake": "1",
                     "numpy": "2", "load_before": (0.5, 0.4, 0.3), "load_after": (1.5, 1.0, 0.5)}}
    text = bench_md.benchmark_md(r)
    assert "**AMD EPYC 7B13, 2 cores**" in text and "0.50 / 0.40 before, 1.50 / 1.00 after" in text
    assert "| ipsmc: whole run against the anchor's >= 0.9 | 0.890 | no |" in text       # 0.9, not 0.85
    assert "| power: whole run against the anchor's >= 0.85 | 0.860 | yes |" in text
    assert "| sign: whole run against the anchor's >= 0.85 | 0.840 | no |" in text
    assert "| first run after installing costs at most 2 s CPU more than a warm one | +1.5 s | yes |" in text


def test_the_watched_loop_in_turns_checks_the_same_instants_as_one_advance():
    """``advance_watched`` checks at the instants a periodic event of 10 ms fires, k * 0.01 <= T, each
    once, whether called once to the end or in chunks that end between instants (as the benchmark
    calls it): for T = 0.1 the eleven instants 0 ... 0.1, for T = 0.35 the 35 instants 0 ... 0.34
    (35 * 0.01 is just above 0.35 in floating point, so no event fires at 0.35; a check at the end of
    the run, or at a chunk's end, or an instant checked twice or skipped, would not match)."""
    from heavyarm.diagrams.run.simulation import _Monitor, advance_watched
    seen = {}
    for T, chunks in ((0.1, (0.1,)), (0.1, (0.03, 0.035, 0.05, 0.1)), (0.35, (0.35,)), (0.35, (0.035, 0.2, 0.35))):
        s = dataclasses.replace(load_scenario("paper"), duration=T)
        sim, station = bench._simulator(s, "impedance", True, station=True)
        m = _Monitor(station, station.plant.GetMyContextFromRoot(sim.get_context()), "impedance", T, 0.001, None)
        times, judge = [], m.judge
        m.judge = lambda t, x, tau_cmd: (times.append(t), judge(t, x, tau_cmd))[1]
        for until in chunks:
            advance_watched(sim, m, until)
        assert sim.get_context().get_time() == T
        seen[T, chunks] = times
    assert seen[0.1, (0.1,)] == [k * 0.01 for k in range(11)] == seen[0.1, (0.03, 0.035, 0.05, 0.1)]
    assert seen[0.35, (0.35,)] == [k * 0.01 for k in range(35)] == seen[0.35, (0.035, 0.2, 0.35)]


def test_each_part_left_out_is_a_share_of_the_step_as_built():
    """``step_parts``: each variant really changes its part (the impedance filter's and force loop's
    blocks present only in the variant that keeps them as blocks, hosted in the update otherwise; the
    position loop running the step without the reaction's conversion), every variant runs the whole
    scenario, and each share is 1 - (step of the variant) / (step as built)."""
    s = dataclasses.replace(load_scenario("paper"), duration=0.05)
    for kind in ("as_built", *bench.STEP_PARTS):
        diagram = bench.step_part_simulator(s, kind).get_system()
        names = {x.get_name() for x in diagram.GetSystems()}
        step = diagram.GetSubsystemByName("position_loop")._step[0].__qualname__
        assert ({"impedance", "force_loop"} <= names) is (kind == "filters_as_blocks"), kind
        assert ("step_without_the_reaction" in step) is kind.startswith("reaction"), (kind, step)
        assert (step.endswith("hosting") or kind != "as_built"), step
    from heavyarm.systems.sliding_mode import SlidingModeController
    assert "step_without" not in SlidingModeController._compiled_step.__qualname__     # put back
    p = bench.step_parts(s, repeat=1)
    assert set(p) == {"as_built", *bench.STEP_PARTS, "share"} and all(p[k] > 0 for k in bench.STEP_PARTS)
    for k in bench.STEP_PARTS:
        assert p["share"][k] == pytest.approx(1.0 - p[k] / p["as_built"])


def test_taking_turns_advances_each_run_to_every_chunk_end_in_alternating_order():
    """``take_turns`` (every paired figure of the benchmark): each run goes to each chunk's end in turn,
    the order reversing every chunk (A B C, C B A, ...), the last chunk ending at the duration, and each
    run's CPU time is its own turns' (a run always first, a chunk skipped or a time charged to the
    wrong run would not match)."""
    import time
    calls = []

    def advance(name, busy):
        def go(t):
            calls.append((name, round(t, 9)))
            end = time.process_time() + busy
            while time.process_time() < end:
                pass
        return go
    spent = bench.take_turns([advance("A", 0.0), advance("B", 0.004), advance("C", 0.0)], 0.6, 0.25)
    assert calls == [("A", 0.25), ("B", 0.25), ("C", 0.25), ("C", 0.5), ("B", 0.5), ("A", 0.5),
                     ("A", 0.6), ("B", 0.6), ("C", 0.6)]
    assert spent[1] >= 3 * 0.004 and spent[1] > 5 * max(spent[0], spent[2])


def test_the_bench_reports_what_a_run_leaves_behind_and_releases_its_own_diagrams():
    """``leftover_per_run`` counts the diagrams alive after the runs (none, with ``Station.release``),
    and the benchmark's own figures release what they built (``bench._release``), so its whole runs
    run in a process as clean as a user's."""
    import gc
    from pydrake.systems.framework import Diagram
    s = dataclasses.replace(load_scenario("paper"), duration=0.03)
    lo = bench.leftover_per_run(s, runs=2)
    assert lo["diagrams_left"] == 0 and lo["runs"] == 2
    gc.collect()
    alive = sum(isinstance(o, Diagram) for o in gc.get_objects())
    bench.paired_realtime_factors(s, "ipsmc", bench.anchor_scenario(s))
    bench.watch_cost(s)
    gc.collect()
    assert sum(isinstance(o, Diagram) for o in gc.get_objects()) == alive
