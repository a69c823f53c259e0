"""A run's saved series (``series_<controller>.npz``: every logged signal with its labels) and the
metrics recomputed from them."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from heavyarm.diagrams.run.metrics import compute_metrics
from heavyarm.diagrams.run.result import RunResult

def save_series(result: RunResult, path: Path) -> None:
    """Every logged signal of ``result``, its sample times and actuator limits, as a compressed npz
    (plain arrays only: it loads without pickle)."""
    extra = {k: json.dumps(getattr(result, k)) for k in ("lyapunov", "plan_check", "plan_end")
             if getattr(result, k) is not None}
    if getattr(result, "events", None):     # the place supervisor's switches (issue 13)
        extra["events"] = json.dumps([list(e) for e in result.events])
    labels = json.dumps({"columns": result.columns, "units": result.units})
    if result.velocity_limits is not None:
        extra["velocity_limits"] = result.velocity_limits
    np.savez_compressed(path, t=result.t, limits=result.limits, labels=labels, **extra, **result.signals)


def load_series(path: Path) -> RunResult:
    """A RunResult (signals, limits; no metrics) from a file of ``save_series``."""
    data = np.load(path, allow_pickle=False)
    meta = ("t", "limits", "labels", "lyapunov", "plan_check", "plan_end", "velocity_limits", "events")
    extra = {k: json.loads(str(data[k])) for k in meta[3:6] if k in data.files}
    if "events" in data.files:
        extra["events"] = [tuple(e) for e in json.loads(str(data["events"]))]
    if "velocity_limits" in data.files:
        extra["velocity_limits"] = data["velocity_limits"]
    labels = json.loads(str(data["labels"]))
    signals = {k: data[k] for k in data.files if k not in meta}
    columns = {n: tuple(c) for n, c in labels["columns"].items()}
    units = {n: tuple(u) for n, u in labels["units"].items()}
    return RunResult("", Path(path).stem.replace("series_", ""), data["t"], signals, columns, units, data["limits"],
                     **extra)


def recompute_metrics(folder: Path) -> dict:
    """Metrics recomputed from the saved series of a report folder (for checking metrics.json)."""
    stored = json.loads((Path(folder) / "metrics.json").read_text())
    out = {}
    for name, m in stored.items():
        r = load_series(Path(folder) / f"series_{name}.npz")
        r.success, r.message = m["success"], m["message"]
        out[name] = compute_metrics(r).to_dict()
    return out
