"""Equal-budget gain tuning with Optuna on the Dask cluster (issue 14 item 4).

Every controller gets the same number of trials over its own gains (``GAINS``: Lambda and the reaching
law for the sliding-mode laws, and the structural options that decide their outcome, ``STRUCTURE``:
where force control along z applies, W and the units of the law's numbers; omega_n for computed torque,
omega_n and the impedance for the impedance baseline), the first trial being the base scenario's gains, so the tuned gains are never worse on the
training conditions than the ones it started from.  One stated objective for every controller, per
run (lower is better):

    J = |e|_rms + w_c * chattering_index + w_s * saturation_share      (a finished run)
    J = divergence_penalty                                              (a run that fails or raises)

with |e|_rms = sqrt(rms_x^2 + rms_y^2 + rms_z^2) [m], chattering_index the mean share of actuator power
above 5 Hz after 1 s (metrics.py), saturation_share the share of samples with an actuator at its limit.
A trial's value is the mean of J over the training conditions.  The best gains are then run on held-out
conditions that tuning never saw, beside the base gains on the same conditions.

A trial is a set of runs (one per training condition), sent to the workers as scenario text like a
sweep's runs (``sweep.run_row``); Optuna's ask-and-tell interface drives the study from this process,
asking ``batch`` trials at a time (a spec field, default ``DEFAULT_BATCH``: never the worker count, so
the same spec and seed give the same trials on any cluster) and telling them in a fixed order.  Each
batch has its own TPE sampler seeded by the spec's seed and the batch's index, so what a batch asks
depends only on the trials told before it.

Every told trial is stored at once in Optuna's journal ``<out>/trials.journal`` (one study per
controller, named by the hash of what the trials mean: base scenario, conditions, search space,
objective, seed, batch).  A rerun of the same command continues from the trials stored there; a trial
asked but never told (the command was killed) is marked failed and asked again.
"""
from __future__ import annotations

import json
import math
import shutil
import time
from dataclasses import dataclass
from pathlib import Path

from heavyarm.diagrams.output import report_folder
from heavyarm.diagrams.scenario import ScenarioError, dump_scenario, load_scenario, resolve
from heavyarm.diagrams.scenario.files import read_text_file, parse_yaml
from heavyarm.diagrams.studies.sweep import (SPEC_BYTES, _number, close_quietly, run_id, run_row, spec_head, start_client,
                                             table_of)
from heavyarm.diagrams.studies.cluster import STALL_TIMEOUT, Lost, RunsLost, gather_rows
from heavyarm.diagrams.report.sweep import nested, rms_norm

DEFAULT_BATCH = 4                 # trials asked at once
JOURNAL = "trials.journal"        # Optuna's journal of every told trial, in the output folder

LAW = ("sliding_mode.Lambda", "sliding_mode.laws.eps", "force.K_fp")
# The structural options that decide the hybrid laws' outcome (issue 20): where force control along z
# applies, W, and the unit reading of the law's numbers; searched as categories beside the gains.
STRUCTURE = {"force.engage": ("contact", "always"), "sliding_mode.reaching_scale": ("force", "inertia"),
             "sliding_mode.units": ("mm", "si")}
# Search space per controller: key -> (low, high, log scale), or a tuple of words (a category).
# Wide around the paper's values.
GAINS = {
    "ipsmc": {"sliding_mode.Lambda": (1e-5, 100.0, True), "sliding_mode.laws.eps": (1.0, 1000.0, True),
              "sliding_mode.laws.k1": (0.5, 50.0, True), "sliding_mode.laws.k2": (0.5, 50.0, True),
              "sliding_mode.laws.mu": (1e-3, 0.5, True), "sliding_mode.laws.phi": (0.02, 0.45, False),
              "force.K_fp": (0.0, 2.0, False)},
    "power": {"sliding_mode.Lambda": (1e-5, 100.0, True), "sliding_mode.laws.eps": (1.0, 1000.0, True),
              "sliding_mode.laws.power_alpha": (0.1, 0.9, False), "force.K_fp": (0.0, 2.0, False)},
    "sign": {"sliding_mode.Lambda": (1e-5, 100.0, True), "sliding_mode.laws.eps": (1.0, 1000.0, True),
             "force.K_fp": (0.0, 2.0, False)},
    "computed_torque": {"baselines.omega_n": (1.0, 100.0, True)},
    "vdc": {"baselines.omega_n": (1.0, 100.0, True)},
    "impedance": {"baselines.omega_n": (1.0, 100.0, True), "impedance.M_d": (100.0, 1e4, True),
                  "impedance.B_d": (1e4, 1e6, True), "impedance.K_d": (1e4, 4e6, True)},
}
for _law in ("ipsmc", "power", "sign"):
    GAINS[_law].update(STRUCTURE)
TOP_KEYS = ("name", "description", "base", "controllers", "trials", "training", "held_out", "duration", "batch",
            "seed", "objective", "gains")
OBJECTIVE = {"chattering_weight": 0.01, "saturation_weight": 0.1, "divergence_penalty": 10.0}
# The penalty must exceed every finite J a controller can reach, or the search prefers a gain that
# diverges to one that tracks badly: the laws at the paper's gains reach |e|_rms of about 2 m here.
MAX_TRIALS = 10_000
MAX_CONDITIONS = 1_000


@dataclass(frozen=True)
class TuneSpec:
    """A validated tuning spec (``load_tune_spec``)."""
    name: str
    base: str
    controllers: tuple
    trials: int                       # per controller, the same for every one
    training: tuple                   # of override mappings
    held_out: tuple
    gains: dict                       # controller -> {key: (low, high, log)}
    objective: dict                   # OBJECTIVE's keys
    duration: float | None = None
    batch: int = 4                    # trials asked at once (fixed: the trials do not depend on the workers)
    seed: int = 0
    description: str = ""
    where: str = "<tune spec>"
    engine: str | None = None           # the simulator of every run (`tune --engine`; None: the base's)


def _conditions(where, key, raw) -> tuple:
    if not isinstance(raw, list) or not raw or len(raw) > MAX_CONDITIONS:
        raise ScenarioError(f"{where}: {key}: must be a list of 1 to {MAX_CONDITIONS} mappings of dotted keys to values")
    for i, c in enumerate(raw):
        if not isinstance(c, dict):
            raise ScenarioError(f"{where}: {key}[{i}] = {c!r}: must map dotted scenario keys to values")
    return tuple(dict(c) for c in raw)


def tune_spec_from_raw(raw, where: str) -> TuneSpec:
    """A ``TuneSpec`` from parsed YAML; ScenarioError (one line) on a bad value."""
    name, controllers, base = spec_head(raw, where, TOP_KEYS, "tuned")
    trials = _number(where, "trials", raw.get("trials", 20), 1, MAX_TRIALS, integer=True)
    batch = _number(where, "batch", raw.get("batch", DEFAULT_BATCH), 1, 1024, integer=True)
    seed = _number(where, "seed", raw.get("seed", 0), 0, 2**32 - 1, integer=True)
    objective = dict(OBJECTIVE)
    obj = raw.get("objective", {}) or {}
    if not isinstance(obj, dict):
        raise ScenarioError(f"{where}: objective = {obj!r}: must map {', '.join(OBJECTIVE)} to numbers")
    for k, v in obj.items():
        if k not in OBJECTIVE:
            raise ScenarioError(f"{where}: objective.{k}: unknown key (known: {', '.join(OBJECTIVE)})")
        objective[k] = float(_number(where, f"objective.{k}", v, 0.0, 1e6))
    gains = {c: dict(GAINS[c]) for c in controllers}
    for c, space in (raw.get("gains") or {}).items():
        if c not in gains or not isinstance(space, dict):
            raise ScenarioError(f"{where}: gains.{c}: must be one of the controllers, mapping keys to "
                                "{low, high, log}")
        for key, r in space.items():
            if isinstance(r, dict) and set(r) == {"choices"}:
                ch = r["choices"]
                if not isinstance(ch, list) or not ch or not all(isinstance(x, str) for x in ch):
                    raise ScenarioError(f"{where}: gains.{c}.{key} = {r!r}: choices must be a list of words")
                gains[c][key] = tuple(ch)
                continue
            if not isinstance(r, dict) or set(r) - {"low", "high", "log"} or not {"low", "high"} <= set(r):
                raise ScenarioError(f"{where}: gains.{c}.{key} = {r!r}: must be {{low: L, high: H, log: true|false}} "
                                    "or {choices: [word, ...]}")
            lo = _number(where, f"gains.{c}.{key}.low", r["low"])
            hi = _number(where, f"gains.{c}.{key}.high", r["high"])
            log = r.get("log", False)
            if not lo < hi or (log and lo <= 0) or not isinstance(log, bool):
                raise ScenarioError(f"{where}: gains.{c}.{key} = {r!r}: needs low < high (and low > 0 with log: true)")
            gains[c][key] = (float(lo), float(hi), log)
    duration = raw.get("duration")
    if duration is not None:
        _number(where, "duration", duration, 1e-6, 3600.0)
        duration = float(duration)
    spec = TuneSpec(name, base, tuple(controllers), int(trials), _conditions(where, "training", raw.get("training")),
                    _conditions(where, "held_out", raw.get("held_out")), gains, objective, duration, int(batch),
                    int(seed), str(raw.get("description", "")), where)
    # Every corner of every search space on every condition is a valid scenario (checked before any run).
    for c in controllers:
        n = max(len(corners(v)) for v in gains[c].values())
        for cond in spec.training + spec.held_out:
            for corner in range(n):
                scenario_of(spec, cond, {k: corners(v)[min(corner, len(corners(v)) - 1)] for k, v in gains[c].items()},
                            f"{where}: gains.{c} at {('low ends', 'high ends')[corner] if corner < 2 else f'choice {corner + 1}'}"
                            f" on condition {cond}")
    return spec


def load_tune_spec(path) -> TuneSpec:
    """Reads and validates a tuning spec file."""
    text = read_text_file(path, "tuning spec", SPEC_BYTES)
    return tune_spec_from_raw(parse_yaml(text, str(path)), str(path))


def scenario_of(spec: TuneSpec, condition: dict, gains: dict, label: str = "tune"):
    """The scenario of one condition with ``gains`` (and the spec's duration)."""
    over = {**condition, **gains}
    if spec.duration is not None:
        over["duration"] = spec.duration
    labelled = [(k, v, label) for k, v in over.items()]
    if spec.engine is not None:
        labelled.append(("engine", spec.engine, "--engine"))
    return load_scenario(resolve(spec.base), overrides=labelled)


def run_cost(row: dict, objective: dict) -> float:
    """J of one run (the module docstring)."""
    if not row.get("success"):
        return objective["divergence_penalty"]
    return (rms_norm(row) + objective["chattering_weight"] * (row.get("m.chattering_index") or 0.0)
            + objective["saturation_weight"] * (row.get("m.saturation_share") or 0.0))


def is_choice(space) -> bool:
    """True for a categorical entry of a search space (a tuple of words), False for (low, high, log)."""
    return all(isinstance(x, str) for x in space)


def suggest(trial, key: str, space):
    """One value of ``key`` from an Optuna trial: a category or a float in [low, high]."""
    if is_choice(space):
        return trial.suggest_categorical(key, list(space))
    lo, hi, log = space
    return trial.suggest_float(key, lo, hi, log=log)


def corners(space) -> tuple:
    """The values that bound ``space``: every category, or low and high."""
    return tuple(space) if is_choice(space) else space[:2]


def base_gains(spec: TuneSpec, controller: str) -> dict:
    """The base scenario's values of the controller's gains (and structural options)."""
    s = scenario_of(spec, {}, {})
    out = {}
    for key, space in spec.gains[controller].items():
        node = s
        for p in key.split("."):
            node = getattr(node, p)
        out[key] = str(node) if is_choice(space) else float(node)
    return out


def _evaluate(client, spec, controller, gain_sets, conditions, stall_timeout=STALL_TIMEOUT):
    """Runs every gain set on every condition on the cluster; per gain set the rows, in condition order.
    A run lost to the cluster raises ``RunsLost`` (its trials are not told: a rerun asks them again)."""
    tasks = []
    for gi, gains in enumerate(gain_sets):
        for ci, cond in enumerate(conditions):
            text = dump_scenario(scenario_of(spec, cond, gains))
            tasks.append((gi, ci, {"id": run_id(text, controller), "controller": controller, "scenario_yaml": text}))
    futures = [client.submit(run_row, t, pure=False) for _, _, t in tasks]
    got = {}
    for fut, row in gather_rows(client, futures, stall_timeout):
        if isinstance(row, Lost):
            raise RunsLost(f"a {controller} run was lost to the cluster ({row.reason}); the trials told so far are "
                           "in the journal: run the same command again to go on")
        got[fut.key] = row
    results = [got[f.key] for f in futures]
    out = [[None] * len(conditions) for _ in gain_sets]
    for (gi, ci, _), r in zip(tasks, results):
        out[gi][ci] = r
    return out


def study_name(spec: TuneSpec, controller: str) -> str:
    """The journal's study of ``controller``: a hash of everything that gives its trials their meaning
    (not ``trials``: a rerun with more trials continues the same study)."""
    import hashlib
    what = {"base": [dump_scenario(scenario_of(spec, c, {})) for c in spec.training], "space": spec.gains[controller],
            "objective": spec.objective, "seed": spec.seed, "batch": spec.batch}
    return f"{controller}-{hashlib.sha256(json.dumps(what, sort_keys=True, default=str).encode()).hexdigest()[:12]}"


def open_study(spec: TuneSpec, controller: str, journal: Path | None):
    """The controller's study in ``journal`` (created, or loaded to continue), trials asked but never
    told marked failed; in memory without a journal."""
    import optuna
    from optuna.trial import TrialState
    storage = None
    if journal is not None:
        from optuna.storages import JournalStorage
        from optuna.storages.journal import JournalFileBackend
        storage = JournalStorage(JournalFileBackend(str(journal)))
    study = optuna.create_study(direction="minimize", storage=storage, study_name=study_name(spec, controller),
                                load_if_exists=True)
    for t in study.get_trials(deepcopy=False, states=(TrialState.RUNNING,)):
        study.tell(t.number, state=TrialState.FAIL)        # asked by a command that was stopped
    return study


def _told(study) -> list:
    from optuna.trial import TrialState
    return study.get_trials(deepcopy=False, states=(TrialState.COMPLETE,))


def tune(spec: TuneSpec, workers: int | None = None, scheduler: str | None = None, progress=None,
         client=None, journal: Path | None = None, stall_timeout: float = STALL_TIMEOUT) -> dict:
    """Tunes every controller with the same budget, then runs the best and the base gains held out.

    ``journal``: Optuna's journal file (created, or continued: its told trials are not run again).
    Returns plain data: per controller the base and tuned gains, their training and held-out objective,
    the held-out rows, and every trial (``trials``: a list of dicts).
    """
    import optuna
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    own = client is None
    client, cluster = start_client(workers, scheduler) if own else (client, None)
    t0 = time.perf_counter()
    try:
        n_workers = max(1, len(client.scheduler_info().get("workers", {})))
        batch = spec.batch
        out = {"controllers": {}, "trials": [], "workers": n_workers, "batch": batch, "resumed": 0}
        for c in spec.controllers:
            space = spec.gains[c]
            base = base_gains(spec, c)
            study = open_study(spec, c, journal)
            out["resumed"] += min(spec.trials, len(_told(study)))
            while len(_told(study)) < spec.trials:
                done = len(_told(study))
                study.sampler = optuna.samplers.TPESampler(seed=(spec.seed * 1_000_003 + done // batch) % 2**32,
                                                           constant_liar=True)
                first = not any(t.user_attrs.get("base") for t in _told(study))
                if first:
                    study.enqueue_trial(base, user_attrs={"base": True}, skip_if_exists=True)
                asked = [study.ask() for _ in range(min(batch, spec.trials - done))]
                sets = [{k: suggest(t, k, v) for k, v in space.items()} for t in asked]
                rows = _evaluate(client, spec, c, sets, spec.training, stall_timeout)
                for trial, rs in zip(asked, rows):
                    trial.set_user_attr("failed_runs", sum(not r.get("success") for r in rs))
                    study.tell(trial, sum(run_cost(r, spec.objective) for r in rs) / len(rs))
                if progress is not None:
                    progress(c, len(_told(study)), spec.trials, study.best_value, time.perf_counter() - t0)
            told = sorted(_told(study), key=lambda t: (not t.user_attrs.get("base"), t.number))[:spec.trials]
            for i, t in enumerate(told):
                out["trials"].append({"controller": c, "trial": i, "value": float(t.value),
                                      "failed_runs": int(t.user_attrs.get("failed_runs", 0)),
                                      "gains": json.dumps(t.params, sort_keys=True)})
            best_trial = min(told, key=lambda t: (t.value, t.number))
            best = {k: best_trial.params[k] for k in space}
            held = _evaluate(client, spec, c, [base, best], spec.held_out, stall_timeout)
            cost = [sum(run_cost(r, spec.objective) for r in rs) / len(rs) for rs in held]
            out["controllers"][c] = {
                "base_gains": base, "tuned_gains": best, "train_base": float(told[0].value),
                "train_tuned": float(best_trial.value),
                "held_base": cost[0], "held_tuned": cost[1],
                "held_failures_base": sum(not r.get("success") for r in held[0]),
                "held_failures_tuned": sum(not r.get("success") for r in held[1]),
                "held_rms_tuned": [rms_norm(r) for r in held[1]], "held_rms_base": [rms_norm(r) for r in held[0]],
                "held_status_tuned": [run_status(r) for r in held[1]],
                "held_status_base": [run_status(r) for r in held[0]]}
        out["wall_time"] = time.perf_counter() - t0
        return out
    finally:
        if own:
            close_quietly(client, cluster)


def tuned_scenario_yaml(spec: TuneSpec, controller: str, gains: dict) -> str:
    """The tuned gains as a scenario file layered on the base (``heavyarm run FILE --controller NAME``)."""
    import yaml
    head = (f"# {controller} tuned by `heavyarm tune` ({spec.trials} trials, objective in report.md)\n"
            f"# heavyarm run <this file> --controller {controller}\n")
    return head + yaml.safe_dump({"base": spec.base, **nested(gains)}, sort_keys=False)


def _g(x) -> str:
    return "n/a" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.4g}"


def run_status(row: dict) -> str:
    """"ok", "diverged" (the run failed: the watch stopped it) or "raised" (it never ran through)."""
    return "raised" if row.get("raised") else "ok" if row.get("success") else "diverged"


def _mm(rms: float, status: str) -> str:
    if status != "ok":
        return status
    return "n/a" if not math.isfinite(rms) else f"{rms * 1e3:.3g} mm" if rms < 1.0 else f"{rms * 1e3:.0f} mm"


def held_out_table(spec: TuneSpec, result: dict) -> list[str]:
    """The report's lines on each held-out machine: RMS |e| of the tuned gains, the base gains' after
    it in brackets, or what stopped the run ("diverged", "raised"); controllers in the order of
    ``result``."""
    lines = ["## Each held-out machine", "", "RMS |e| = sqrt(rms_x^2 + rms_y^2 + rms_z^2) over the run, tuned gains "
             "(base gains).", "", "| controller | " + " | ".join(f"`{json.dumps(c)[1:-1]}`" for c in spec.held_out)
             + " |", "|---|" + "---:|" * len(spec.held_out)]
    for c, r in result["controllers"].items():
        cells = [f"{_mm(t, ts)} ({_mm(b, bs)})" for t, ts, b, bs in
                 zip(r["held_rms_tuned"], r["held_status_tuned"], r["held_rms_base"], r["held_status_base"])]
        lines.append(f"| {c} | " + " | ".join(cells) + " |")
    return lines + [""]


def failure_summary(trials: list[dict], n_training: int) -> list[str]:
    """The report's lines on failed training runs: per controller, how many trials had one. A
    controller whose every trial failed has no "tuned best" in the searched box: its tuned gains
    are only the least bad failing ones, and the report says so rather than rank them."""
    by = {}
    for t in trials:
        n, k = by.get(t["controller"], (0, 0))
        by[t["controller"]] = (n + 1, k + (t["failed_runs"] > 0))
    lines = ["## Failed training runs", "", "| controller | trials with a failed training run | failed runs, "
             "fewest in a trial |", "|---|---:|---:|"]
    for c, (n, k) in by.items():
        fewest = min(t["failed_runs"] for t in trials if t["controller"] == c)
        lines.append(f"| {c} | {k} of {n} | {fewest} of {n_training} |")
    never = [c for c, (n, k) in by.items() if k == n]
    if never:
        lines += ["", f"No trial of {', '.join(never)} kept every training run: no gain in the searched box "
                  "survives the training conditions, so these controllers have no tuned best here, and "
                  "their \"tuned\" gains are the least bad failing trial's."]
    return lines + [""]


def write_tune_report(spec: TuneSpec, result: dict, out) -> Path:
    """Writes report.md, trials.parquet and tuned/<controller>.yaml into ``out`` (atomically)."""
    import io
    import pyarrow.parquet as pq
    o = spec.objective
    with report_folder(out, make_parent=True) as tmp:
        if (Path(out) / JOURNAL).is_file():            # the trials, kept for a rerun with more of them
            shutil.copy2(Path(out) / JOURNAL, tmp / JOURNAL)
        (tmp / "tuned").mkdir()
        buf = io.BytesIO()
        pq.write_table(table_of(result["trials"]), buf)
        (tmp / "trials.parquet").write_bytes(buf.getvalue())
        lines = [f"# Equal-budget tuning `{spec.name}`", "", spec.description.strip(), "",
                 f"Base scenario `{Path(spec.base).name}`; {spec.trials} trials per controller (the first is the "
                 f"base gains), TPE sampler seeded {spec.seed}, batches of {result['batch']} trials on "
                 f"{result['workers']} Dask workers; {len(spec.training)} training and {len(spec.held_out)} "
                 f"held-out conditions; {result['wall_time']:.0f} s in all.", "",
                 "Objective per run (lower is better), the same for every controller: "
                 f"J = |e|_rms + {o['chattering_weight']:g} x chattering index + {o['saturation_weight']:g} x "
                 f"saturated share; a run that diverges or raises counts J = {o['divergence_penalty']:g}. "
                 "|e|_rms = sqrt(rms_x^2 + rms_y^2 + rms_z^2) [m]. A trial's value is the mean J over the "
                 "training conditions.", "",
                 "Training conditions: " + "; ".join(json.dumps(c) for c in spec.training), "",
                 "Held-out conditions: " + "; ".join(json.dumps(c) for c in spec.held_out), "",
                 "## Every controller at its tuned best", "",
                 "| controller | J train, base | J train, tuned | J held-out, base | J held-out, tuned | "
                 "held-out failures base / tuned | tuned gains (file) |", "|---|---:|---:|---:|---:|---:|---|"]
        ranked = sorted(result["controllers"].items(), key=lambda kv: kv[1]["held_tuned"])
        for c, r in ranked:
            (tmp / "tuned" / f"{c}.yaml").write_text(tuned_scenario_yaml(spec, c, r["tuned_gains"]))
            lines.append(f"| {c} | {_g(r['train_base'])} | {_g(r['train_tuned'])} | {_g(r['held_base'])} | "
                         f"{_g(r['held_tuned'])} | {r['held_failures_base']} / {r['held_failures_tuned']} | "
                         f"[tuned/{c}.yaml](tuned/{c}.yaml) |")
        lines += ["", *held_out_table(spec, dict(result, controllers=dict(ranked))),
                  *failure_summary(result["trials"], len(spec.training)), "## Base against tuned gains", ""]
        for c, r in ranked:
            lines += [f"### {c}", "", "| gain | base | tuned | searched |", "|---|---:|---:|---|"]
            for k, v in r["tuned_gains"].items():
                space = spec.gains[c][k]
                if is_choice(space):
                    lines.append(f"| `{k}` | {r['base_gains'][k]} | {v} | {' or '.join(space)} |")
                    continue
                lo, hi, log = space
                lines.append(f"| `{k}` | {_g(r['base_gains'][k])} | {_g(v)} | [{lo:g}, {hi:g}]"
                             f"{' log' if log else ''} |")
            lines.append("")
        lines += ["Every trial: `trials.parquet` (controller, trial, value, failed runs, gains as JSON); Optuna's "
                  f"journal `{JOURNAL}` (a rerun of the same command with more `trials` continues it).", ""]
        (tmp / "report.md").write_text("\n".join(lines))
    return Path(out)
