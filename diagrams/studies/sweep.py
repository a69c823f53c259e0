"""Robustness sweeps on Dask (issue 14): a typed spec, runs named by a content hash, a Parquet table
that survives a killed sweep.

A spec (YAML, ``load_spec``) names a base scenario, the controllers, and factors over dotted scenario
keys (the keys of ``--set``), laid out as a grid or sampled (uniform, normal, log-uniform; independent
draws or a Latin hypercube) with a seed, plus replications over the noise seed.  ``plan_runs`` expands it
into ``Run``s, each validated with ``load_scenario`` before anything starts, so a bad value is one line
and nothing runs.

What crosses the wire is plain data only: a run goes to a worker as the YAML text of its whole scenario
and the controller's name; the worker rebuilds the diagram (Drake diagrams with Python systems do not
pickle) and sends back one flat row of scalars (``run_row``).  The table is written by the client with
pyarrow, never by unpickling anything.

The results table ``results.parquet`` holds one row per finished run and is rewritten (through a
temporary sibling and ``os.replace``) after every run that completes, so killing the sweep loses only the
runs in flight; the same command again reads the table, skips every run whose id is in it and does only
the rest.  A run's id is the SHA-256 of its exact scenario text and controller: a changed base scenario
or a changed heavyarm default changes the id, so a stale row is never mistaken for the run asked for.
"""
from __future__ import annotations

import hashlib
import json
import math
import os
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from statistics import NormalDist

import numpy as np

from heavyarm.diagrams.output import MARKER, check_folder, is_report
from heavyarm.diagrams.scenario import BOUNDS, ScenarioError, Scenario, dump_scenario, load_scenario, resolve
from heavyarm.diagrams.scenario.files import read_text_file, parse_yaml
from heavyarm.diagrams.studies.cluster import (STALL_TIMEOUT, Lost, close_quietly, default_workers,  # noqa: F401
                                               gather_rows, start_client)
from heavyarm.diagrams.studies.table import (read_rows, read_table, remove_stale_tables, replace_file,  # noqa: F401
                                             table_of, write_table)

RESULTS = "results.parquet"
SPEC_COPY = "sweep.yaml"
DESIGNS = ("grid", "random", "latin_hypercube")
DISTRIBUTIONS = ("uniform", "normal", "log_uniform")
MAX_RUNS = 100_000              # runs in one sweep: more is a typo (1e5 runs of 10 s is a week on 100 cores)
MAX_FACTORS = 32
MAX_VALUES = 10_000             # values of one grid factor, and samples of a random design
MAX_REPLICATIONS = 1_000
MAX_WORKERS = 1024
SPEC_BYTES = 1_000_000
TOP_KEYS = ("name", "description", "base", "controllers", "duration", "design", "samples", "seed",
            "replications", "factors")


def _fmt(v) -> str:
    return json.dumps(v) if isinstance(v, str) else repr(v)


@dataclass(frozen=True)
class Factor:
    """One swept scenario key: grid ``values``, or a ``distribution`` with its parameters."""
    key: str                                 # dotted scenario key, as for --set
    values: tuple = ()                       # grid values (or, in a random design, values drawn uniformly)
    distribution: str = ""                   # "uniform" | "normal" | "log_uniform" (random designs)
    low: float | None = None                 # uniform, log_uniform: the range; normal: optional clip
    high: float | None = None
    mean: float | None = None                # normal
    std: float | None = None                 # normal

    def sample(self, u: np.ndarray):
        """The factor's values at the probabilities ``u`` in (0, 1) (inverse CDF, so a Latin hypercube
        keeps its strata)."""
        if self.values:
            idx = np.minimum((u * len(self.values)).astype(int), len(self.values) - 1)
            return [self.values[i] for i in idx]
        if self.distribution == "uniform":
            return [float(self.low + (self.high - self.low) * x) for x in u]
        if self.distribution == "log_uniform":
            a, b = math.log(self.low), math.log(self.high)
            return [float(math.exp(a + (b - a) * x)) for x in u]
        nd = NormalDist(self.mean, self.std)
        out = [nd.inv_cdf(min(max(float(x), 1e-12), 1 - 1e-12)) for x in u]
        lo = -math.inf if self.low is None else self.low
        hi = math.inf if self.high is None else self.high
        return [float(min(max(x, lo), hi)) for x in out]


@dataclass(frozen=True)
class SweepSpec:
    """A validated sweep spec (``load_spec``)."""
    name: str
    base: str                                # a scenario name or path (as for `heavyarm run`)
    controllers: tuple
    factors: tuple                           # of Factor
    design: str = "grid"
    samples: int = 0                         # conditions drawn (random designs)
    seed: int = 0                            # seeds the sampling (not the runs: their noise seed is `seed` below)
    replications: int = 1                    # noise seeds per condition: scenario seed 0 .. replications-1
    duration: float | None = None            # s, overrides the base scenario's duration
    description: str = ""
    where: str = "<spec>"
    engine: str | None = None                # the simulator of every run (`sweep --engine`; None: the base's)


@dataclass(frozen=True)
class Run:
    """One run: the overrides on the base, the controller, the noise seed; ``id`` hashes what runs."""
    id: str
    controller: str
    seed: int
    overrides: dict                          # dotted key -> value, the factors' values of this condition
    condition: int                           # index of the condition in the design
    scenario_yaml: str = field(repr=False)   # the whole scenario, as sent to the worker
    samples: int = 0                         # logged samples per signal (duration / time_step): memory


def _number(where, key, value, lo=-math.inf, hi=math.inf, integer=False):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (integer and not isinstance(value, int)):
        raise ScenarioError(f"{where}: {key} = {_fmt(value)}: must be {'an integer' if integer else 'a number'}")
    if not math.isfinite(value) or not lo <= value <= hi:
        raise ScenarioError(f"{where}: {key} = {_fmt(value)}: must be in [{lo:g}, {hi:g}]")
    return value


def _factor(where: str, key, raw) -> Factor:
    label = f"factors.{key}"
    if not isinstance(key, str) or not key or key in ("name", "description", "base", "seed"):
        raise ScenarioError(f"{where}: factors.{_fmt(key)}: must be a dotted scenario key "
                            "(seed is swept by `replications`)")
    if isinstance(raw, list):
        raw = {"values": raw}
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: {label} = {_fmt(raw)}: must be a list of values or a mapping "
                            "with `values` or `distribution`")
    unknown = set(raw) - {"values", "distribution", "low", "high", "mean", "std"}
    if unknown:
        raise ScenarioError(f"{where}: {label}.{sorted(unknown)[0]}: unknown key (known: values, distribution, "
                            "low, high, mean, std)")
    if "values" in raw:
        values = raw["values"]
        if not isinstance(values, list) or not values or len(values) > MAX_VALUES:
            raise ScenarioError(f"{where}: {label}.values = {_fmt(values)}: must be a list of 1 to {MAX_VALUES} values")
        if len(raw) > 1:
            raise ScenarioError(f"{where}: {label}: give `values` or a `distribution`, not both")
        return Factor(key, tuple(values))
    dist = raw.get("distribution")
    if dist not in DISTRIBUTIONS:
        raise ScenarioError(f"{where}: {label}.distribution = {_fmt(dist)}: must be one of {', '.join(DISTRIBUTIONS)}")
    p = {k: _number(where, f"{label}.{k}", v) for k, v in raw.items() if k != "distribution"}
    need = ("mean", "std") if dist == "normal" else ("low", "high")
    for k in need:
        if k not in p:
            raise ScenarioError(f"{where}: {label}.{k}: missing (a {dist} factor needs {' and '.join(need)})")
    if dist != "normal" and set(p) - {"low", "high"}:
        raise ScenarioError(f"{where}: {label}.{sorted(set(p) - {'low', 'high'})[0]}: not a parameter of {dist}")
    if dist == "normal" and p["std"] <= 0:
        raise ScenarioError(f"{where}: {label}.std = {p['std']!r}: must be > 0")
    if "low" in p and "high" in p and not p["low"] < p["high"]:
        raise ScenarioError(f"{where}: {label}.high = {p['high']!r}: must be above low = {p['low']!r}")
    if dist == "log_uniform" and p["low"] <= 0:
        raise ScenarioError(f"{where}: {label}.low = {p['low']!r}: must be > 0 for log_uniform")
    return Factor(key, (), dist, p.get("low"), p.get("high"), p.get("mean"), p.get("std"))


def spec_head(raw, where: str, known: tuple, what: str) -> tuple[str, list, str]:
    """The part every study spec shares (a sweep's, a tuning's): a mapping of ``known`` keys with a
    ``base`` scenario and distinct ``controllers``.  Returns (name, controllers, base), a relative base
    path resolved against the spec's folder."""
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: <top> = {_fmt(raw)}: must be a mapping ({', '.join(known[2:6])}, ...)")
    for k in raw:
        if k not in known:
            raise ScenarioError(f"{where}: {_fmt(k)}: unknown key (known: {', '.join(known)})")
    base = raw.get("base")
    if not isinstance(base, str) or not base:
        raise ScenarioError(f"{where}: base = {_fmt(base)}: must name a scenario (e.g. paper) or a path")
    name = raw.get("name", Path(where).stem if where.endswith((".yaml", ".yml")) else what)
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").replace(".", "").isalnum():
        raise ScenarioError(f"{where}: name = {_fmt(name)}: must be a file-name slug (letters, digits, _ . -)")
    controllers = raw.get("controllers", list(CONTROLLERS))
    if isinstance(controllers, str):
        controllers = [controllers]
    if not isinstance(controllers, list) or not controllers:
        raise ScenarioError(f"{where}: controllers = {_fmt(controllers)}: must be a list of controller names")
    for c in controllers:
        if c not in CONTROLLERS:
            raise ScenarioError(f"{where}: controllers = {_fmt(c)}: unknown controller (choose from {', '.join(CONTROLLERS)})")
    if len(set(controllers)) != len(controllers):
        raise ScenarioError(f"{where}: controllers = {_fmt(controllers)}: a controller is named twice")
    if "/" in base or base.endswith((".yaml", ".yml")):       # a path is relative to the spec's folder
        folder = Path(where).parent if where.endswith((".yaml", ".yml")) else Path.cwd()
        base = str((folder / base).resolve()) if not Path(base).is_absolute() else base
    return name, controllers, base


def spec_from_raw(raw, where: str) -> SweepSpec:
    """A ``SweepSpec`` from parsed YAML; raises ScenarioError (one line) on any bad value."""
    name, controllers, base = spec_head(raw, where, TOP_KEYS, "sweep")
    design = raw.get("design", "grid")
    if design not in DESIGNS:
        raise ScenarioError(f"{where}: design = {_fmt(design)}: must be one of {', '.join(DESIGNS)}")
    factors_raw = raw.get("factors", {}) or {}
    if not isinstance(factors_raw, dict) or len(factors_raw) > MAX_FACTORS:
        raise ScenarioError(f"{where}: factors = {_fmt(factors_raw)}: must map up to {MAX_FACTORS} dotted keys "
                            "to values or distributions")
    factors = tuple(_factor(where, k, v) for k, v in factors_raw.items())
    samples = raw.get("samples", 0)
    if design == "grid":
        for f in factors:
            if not f.values:
                raise ScenarioError(f"{where}: factors.{f.key}: a grid needs `values` "
                                    "(a distribution needs design: random or latin_hypercube)")
        if "samples" in raw:
            raise ScenarioError(f"{where}: samples = {_fmt(samples)}: a grid has no samples (its size is the "
                                "product of the value lists)")
    else:
        _number(where, "samples", samples, 1, MAX_VALUES, integer=True)
    seed = _number(where, "seed", raw.get("seed", 0), 0, 2**32 - 1, integer=True)
    reps = _number(where, "replications", raw.get("replications", 1), 1, MAX_REPLICATIONS, integer=True)
    duration = raw.get("duration")
    if duration is not None:
        lo, hi = BOUNDS["duration"][:2]
        _number(where, "duration", duration, 0, hi)
        if duration <= lo:
            raise ScenarioError(f"{where}: duration = {duration!r}: must be > 0 s")
        duration = float(duration)
    description = raw.get("description", "")
    if not isinstance(description, str) or len(description) > 10_000:
        raise ScenarioError(f"{where}: description: must be text of at most 10000 characters")
    return SweepSpec(name, base, tuple(controllers), factors, design, int(samples), int(seed), int(reps),
                     duration, description, where)


def load_spec(path) -> SweepSpec:
    """Reads and validates a sweep spec file (ScenarioError, one line, on anything wrong)."""
    where = str(path)
    text = read_text_file(path, "sweep spec", SPEC_BYTES)
    return spec_from_raw(parse_yaml(text, where), where)


def conditions(spec: SweepSpec) -> list[dict]:
    """The design's conditions: dotted key -> value, in a fixed order (the same spec gives the same list)."""
    if not spec.factors:
        return [{}]
    if spec.design == "grid":
        out = [{}]
        for f in spec.factors:
            out = [{**c, f.key: v} for c in out for v in f.values]
        return out
    rng = np.random.default_rng(spec.seed)
    n = spec.samples
    columns = {}
    for f in spec.factors:
        if spec.design == "latin_hypercube":   # one draw in each of n equal strata, strata shuffled per factor
            u = (rng.permutation(n) + rng.random(n)) / n
        else:
            u = rng.random(n)
        columns[f.key] = f.sample(u)
    return [{k: columns[k][i] for k in columns} for i in range(n)]


def run_id(scenario_yaml: str, controller: str) -> str:
    """The content hash of a run: SHA-256 of the whole scenario text and the controller (16 hex digits)."""
    return hashlib.sha256(f"{controller}\n{scenario_yaml}".encode()).hexdigest()[:16]


def plan_runs(spec: SweepSpec) -> list[Run]:
    """Every run of the spec, each scenario validated (ScenarioError names the condition on a bad value)."""
    conds = conditions(spec)
    total = len(conds) * spec.replications * len(spec.controllers)
    if total > MAX_RUNS:
        raise ScenarioError(f"{spec.where}: {len(conds)} conditions x {spec.replications} replications x "
                            f"{len(spec.controllers)} controllers = {total} runs: more than {MAX_RUNS}")
    base_path = resolve(spec.base)
    runs = []
    for i, cond in enumerate(conds):
        for rep in range(spec.replications):
            overrides = dict(cond)
            if spec.duration is not None:
                overrides["duration"] = spec.duration
            overrides["seed"] = rep
            labelled = [(k, v, f"{spec.where}: condition {i}") for k, v in overrides.items()]
            if spec.engine is not None:
                labelled.append(("engine", spec.engine, "--engine"))
            scenario = load_scenario(base_path, overrides=labelled)
            text = dump_scenario(scenario)
            samples = int(scenario.duration / scenario.time_step) + 2
            for c in spec.controllers:
                runs.append(Run(run_id(text, c), c, rep, dict(cond), i, text, samples))
    return runs


# ---------------------------------------------------------------------------------------------------------
# One run on a worker: scenario text in, one flat row of plain scalars out

def flatten(d: dict, prefix: str = "") -> dict:
    """Nested metrics as dotted scalar columns (lists and None-valued sections are left out)."""
    out = {}
    for k, v in d.items():
        key = f"{prefix}{k}"
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        elif isinstance(v, bool):
            out[key] = v
        elif isinstance(v, (int, float)):
            out[key] = float(v)
        elif isinstance(v, str) and key not in ("message",):
            out[key] = v
    return out


def versions() -> dict:
    """The versions of heavyarm and Drake in this process."""
    from importlib.metadata import PackageNotFoundError, version
    out = {}
    for dist in ("heavyarm", "drake"):
        try:
            out[f"{dist}_version"] = version(dist)
        except PackageNotFoundError:
            out[f"{dist}_version"] = "unknown"
    return out


def run_row(task: dict) -> dict:
    """Runs one task (``{"id", "controller", "scenario_yaml"}``) and returns its row: plain scalars only.

    A run that raises is a row too (success false, the exception in ``message``), so one bad run never
    stops a sweep.  Runs on a Dask worker, or in this process for a serial check.
    """
    from heavyarm.diagrams.scenario import loads_scenario
    from heavyarm.diagrams.run.simulation import simulate
    row = {"id": task["id"], "controller": task["controller"], "worker_pid": os.getpid(), **versions()}
    start = time.perf_counter()
    try:
        scenario = loads_scenario(task["scenario_yaml"], where=f"run {task['id']}")
        result = simulate(scenario, task["controller"])
        row.update(success=bool(result.success), message=str(result.message), raised=False,
                   sim_wall_time=float(result.wall_time))
        row.update({f"m.{k}": v for k, v in flatten(result.metrics.to_dict()).items()
                    if k not in ("success", "message")})
    except Exception as exc:   # noqa: BLE001 (recorded in the table; the sweep goes on)
        text = " ".join(str(exc).split())[:300]
        row.update(success=False, message=f"raised {type(exc).__name__}: {text}", raised=True)
    row["wall_time"] = time.perf_counter() - start
    return row


# ---------------------------------------------------------------------------------------------------------
# The table

def row_of(run: Run, result_row: dict) -> dict:
    """The table row of a finished run: who it was (overrides, controller, seed) and what it gave."""
    r = dict(result_row)
    head = {"id": run.id, "controller": run.controller, "seed": run.seed, "condition": run.condition,
            "overrides": json.dumps(run.overrides, sort_keys=True)}
    head.update({f"set.{k}": (float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v)
                 for k, v in run.overrides.items()})
    head.update({k: r.pop(k) for k in ("success", "message", "raised") if k in r})
    r.pop("id", None)
    r.pop("controller", None)
    return {**head, **r}


# ---------------------------------------------------------------------------------------------------------
# The output folder and the cluster

def prepare_folder(out) -> Path:
    """The sweep folder: new (created, with the report marker) or an earlier heavyarm report.

    Unlike a report, a sweep's folder is written in place while it runs (that is what makes it resumable),
    so it is made ours first: the marker is written before any result.
    """
    out = check_folder(out, make_parent=True)
    out.mkdir(parents=True, exist_ok=True)
    if not is_report(out):
        from heavyarm.diagrams.output import _version
        (out / MARKER).write_text(f"heavyarm report\nversion: {_version()}\n")
    return out


class SweepProgress:
    """Counts and an estimated time left on stderr (carriage returns only on a terminal)."""

    def __init__(self, total: int, done: int, stream=None):
        self.total, self.done, self.new, self.failed, self.lost = total, done, 0, 0, 0
        self.stream = stream or sys.stderr
        self.tty = hasattr(self.stream, "isatty") and self.stream.isatty()
        self.start = time.perf_counter()

    def __call__(self, row: dict) -> None:
        self.done += 1
        self.new += 1
        lost = bool(row.get("lost"))
        self.lost += lost
        self.failed += not lost and not row.get("success", False)
        elapsed = time.perf_counter() - self.start
        left = (self.total - self.done) * elapsed / self.new
        line = (f"  {self.done}/{self.total} runs ({self.failed} failed, {self.lost} lost to the cluster this time)  "
                f"elapsed {elapsed:5.0f} s  left ~{left:5.0f} s  [{row['controller']} {row['id']}: "
                f"{'ok' if row.get('success') else row.get('message', '')[:60]}]")
        if self.tty:
            print("\r" + line[:110].ljust(110), end="" if self.done < self.total else "\n", file=self.stream,
                  flush=True)
        else:
            print(line, file=self.stream, flush=True)


@dataclass
class SweepOutcome:
    """What a sweep did: its finished rows in plan order, the runs the cluster lost, and the counts."""
    rows: list
    ran: int                      # runs finished by this call
    skipped: int                  # runs found finished in the table
    wall_time: float              # s, this call, cluster start included
    cluster_start: float          # s to start the cluster (or connect)
    workers: int
    lost: list = field(default_factory=list)   # (Run, reason): lost to the cluster, not stored, rerun next time


def run_sweep(runs: list[Run], out: Path, workers: int | None = None, scheduler: str | None = None,
              progress=None, client=None, stall_timeout: float = STALL_TIMEOUT) -> SweepOutcome:
    """Runs every run not yet in ``out/results.parquet`` on Dask, writing the table after each one.

    Args:
        runs: from ``plan_runs`` (ids unique).
        out: the sweep folder (``prepare_folder``).
        workers, scheduler: see ``start_client``; ignored when ``client`` is given.
        progress: None, or a callable taking each finished row (and each lost run as a row with
            ``lost = True``).
        stall_timeout: s without a finished run before ``ClusterStalled`` (the table keeps what finished).
    Returns:
        A ``SweepOutcome`` whose rows are the table's rows of ``runs`` that finished, in the order of
        ``runs``; a run lost to the cluster is in ``lost``, not in the table.
    """
    t0 = time.perf_counter()
    path = Path(out) / RESULTS
    remove_stale_tables(path)
    stored = read_table(path)                        # OutputError (exit 2) on a table that is not ours
    existing = [r for r in stored if r.get("worker_pid") is not None]
    by_id = {r["id"]: r for r in existing}
    todo = [r for r in runs if r.id not in by_id]
    skipped = len(runs) - len(todo)
    own, cluster, n_workers, lost = client is None, None, 0, []
    t_cluster = 0.0
    if todo:
        if own:
            client, cluster = start_client(workers, scheduler)
        t_cluster = time.perf_counter() - t0
        try:
            n_workers = len(client.scheduler_info().get("workers", {}))
            index = {f"heavyarm-run-{r.id}": r for r in todo}
            futures = [client.submit(run_row, {"id": r.id, "controller": r.controller, "scenario_yaml": r.scenario_yaml},
                                     key=key, pure=False) for key, r in index.items()]
            rows = list(existing)
            for fut, result in gather_rows(client, futures, stall_timeout):
                run = index[fut.key]
                if isinstance(result, Lost):
                    lost.append((run, result.reason))
                    if progress is not None:
                        progress({"id": run.id, "controller": run.controller, "success": False, "lost": True,
                                  "message": f"lost to the cluster: {result.reason}"})
                    continue
                row = row_of(run, result)
                rows.append(row)
                by_id[row["id"]] = row
                write_table(path, rows)
                if progress is not None:
                    progress(row)
        finally:
            if own:
                close_quietly(client, cluster)
    ordered = [by_id[r.id] for r in runs if r.id in by_id]
    if todo or len(existing) < len(stored):   # the table in plan order (then rows of other plans, kept)
        planned = {r.id for r in runs}
        write_table(path, ordered + [r for r in existing if r["id"] not in planned])
        ordered = read_rows(path)[:len(ordered)]      # as stored: every row has every column of the table
    return SweepOutcome(ordered, len(todo) - len(lost), skipped, time.perf_counter() - t0, t_cluster, n_workers, lost)


def write_spec_copy(spec_path: Path, dest: Path) -> None:
    """Keeps the spec as run beside its results (atomically)."""
    replace_file(dest, Path(spec_path).read_bytes())


def measure_scaling(n_runs: int = 20, duration: float = 0.5, workers=(1, 2), controller: str = "ipsmc",
                    rounds: int = 1) -> dict:
    """Sweep throughput on 1 and 2 workers (issue 14 item 6), against the same runs done serially here.

    The runs are ``paper`` with ``n_runs`` noise seeds, ``duration`` s each.  Each of ``rounds`` rounds
    times the runs serially in this process, then through ``run_sweep`` on a new LocalCluster of each
    worker count, every process warm: this one after one run, each worker after one run of its own
    (``client.run``: the import of Drake, the compiled law's cache, the plan; timed apart as ``warm``,
    a cost a sweep pays once per worker, not per run).  Returns seconds of wall time, medians over the
    rounds: ``serial``, per worker count the sweep's ``wall`` (cluster start and warm-up excluded),
    ``start`` and ``warm``; the speed-up of n workers over 1 (the median of each round's ratio; and
    ``speedup_with_warmup``, each worker's warm-up added to its sweep's wall) and
    the per-run overhead of the cluster (1-worker wall - serial) / n_runs; ``rounds`` lists each
    round's walls.  CPU seconds too: ``serial_cpu`` (this process over the serial runs) and per worker
    count ``cpu`` (the workers' CPU over the sweep, warm) and ``cpu_end_to_end`` (the workers' CPU since
    they started: Python's and Drake's import, the warm-up run, the sweep), read on each worker with
    ``client.run(time.process_time)``; the scheduler's and this process's share are not counted.
    """
    import statistics
    import tempfile
    spec = spec_from_raw({"name": "scaling", "base": "paper", "duration": duration, "controllers": [controller],
                          "replications": n_runs}, "<scaling>")
    runs = plan_runs(spec)
    warm_task = {"id": "warm", "controller": controller, "scenario_yaml": runs[0].scenario_yaml}
    run_row(warm_task)
    out = {"n_runs": n_runs, "duration": duration, "workers": {}, "load_before": os.getloadavg()[0], "rounds": []}
    for _ in range(max(1, int(rounds))):
        t, cpu = time.perf_counter(), time.process_time()
        for r in runs:
            run_row({"id": r.id, "controller": r.controller, "scenario_yaml": r.scenario_yaml})
        walls = {"serial": time.perf_counter() - t, "serial_cpu": time.process_time() - cpu}
        for n in workers:
            t = time.perf_counter()
            client, cluster = start_client(n)
            try:
                start = time.perf_counter() - t
                t = time.perf_counter()
                client.run(run_row, warm_task)          # on every worker, before the timed sweep
                warm = time.perf_counter() - t
                cpu_before = sum(client.run(time.process_time).values())    # each worker's CPU since it started
                with tempfile.TemporaryDirectory() as tmp:
                    done = run_sweep(runs, prepare_folder(Path(tmp) / "s"), client=client)
                cpu_after = sum(client.run(time.process_time).values())
            finally:
                client.close()
                cluster.close()
            walls[n] = {"wall": done.wall_time, "start": start, "warm": warm,
                        "mean_run_wall": float(np.mean([r["wall_time"] for r in done.rows])),
                        # the workers' CPU over the sweep, and since they started (import, warm-up, sweep)
                        "cpu": cpu_after - cpu_before, "cpu_end_to_end": cpu_after}
        out["rounds"].append(walls)
    med = statistics.median
    out["serial"] = med([r["serial"] for r in out["rounds"]])
    out["serial_cpu"] = med([r["serial_cpu"] for r in out["rounds"]])
    for n in workers:
        out["workers"][n] = {k: med([r[n][k] for r in out["rounds"]])
                             for k in ("wall", "start", "warm", "mean_run_wall", "cpu", "cpu_end_to_end")}
    if 1 in out["workers"]:
        out["overhead_per_run"] = (out["workers"][1]["wall"] - out["serial"]) / n_runs
        out["speedup"] = {n: med([r[1]["wall"] / r[n]["wall"] for r in out["rounds"]]) for n in workers}
        # end to end: the workers' warm-up counted in, as a sweep of these n_runs pays it once per worker
        out["speedup_with_warmup"] = {n: med([(r[1]["wall"] + r[1]["warm"]) / (r[n]["wall"] + r[n]["warm"])
                                              for r in out["rounds"]]) for n in workers}
    return out
