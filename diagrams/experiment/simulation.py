"""Simulation of one controller on one scenario, and its result object."""
from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field

import numpy as np
from pydrake.systems.analysis import Simulator

from heavyarm.diagrams.recipe.figure5 import build
from heavyarm.diagrams.experiment.scenario import Scenario
from heavyarm.systems.kinematics import Q_LOWER, Q_UPPER

AXES = ("x", "y", "z")
LIMIT_SLACK = 1e-3      # m or rad beyond Table 1's range that counts as leaving it


@dataclass
class RunResult:
    """One run: named time series (rows = samples), metrics, timing and status."""
    scenario: str
    controller: str
    t: np.ndarray
    series: dict
    wall_time: float
    realtime_factor: float
    status: str = "ok"          # "ok" or "diverged: <reason>"
    metrics: dict = field(default_factory=dict)

    def tracking_error(self, axis: str) -> np.ndarray:
        """x_r - x_e of the tool point on axis "x", "y" or "z" [m]."""
        i = AXES.index(axis)
        return self.series["x_r"][:, i] - self.series["x_e"][:, i]

    @property
    def diverged(self) -> bool:
        return self.status != "ok"


def _check(state, sat, t) -> str | None:
    if not np.all(np.isfinite(state)):
        return "NaN in the state"
    q = state[:, :6]
    lo, hi = q.min(axis=0), q.max(axis=0)
    bad = np.flatnonzero((lo < Q_LOWER - LIMIT_SLACK) | (hi > Q_UPPER + LIMIT_SLACK))
    if bad.size:
        return f"joint {bad[0] + 1} left its range"
    if sat is not None and t >= 1.0 and sat.any(axis=1).mean() > 0.5:
        return "actuators saturated more than half of the time"
    return None


def _saturation_log(built, ctx):
    log = built.loggers
    if "saturated" in log:
        return log["saturated"].FindLog(ctx).data().T
    if "tau_cmd" in log:
        return (np.abs(log["tau_cmd"].FindLog(ctx).data().T) > built.limits).astype(float)
    return None


def simulate(scenario: Scenario, controller: str = "ipsmc", progress=None,
             chunk: float = 0.5, duration: float | None = None, fast: bool = True) -> RunResult:
    """Runs ``controller`` on ``scenario`` (its full duration unless ``duration`` is given).

    ``fast`` picks the fast diagram (default) or the per-block reference one; they agree to rounding.
    ``progress`` is None or a callable ``progress(controller, t, T)`` called as the run advances.
    """
    from heavyarm.diagrams.experiment.metrics import compute_metrics
    T = scenario.duration if duration is None else duration
    if T > scenario.duration:
        scenario = dataclasses.replace(scenario, duration=T)
    built = build(scenario, controller, fast=fast)
    sim = Simulator(built.diagram)
    ctx = sim.get_mutable_context()
    plant_ctx = built.plant.GetMyMutableContextFromRoot(ctx)
    built.plant.SetPositions(plant_ctx, np.asarray(scenario.trajectory.q_init, float))
    sim.Initialize()
    status = "ok"
    start = time.perf_counter()
    t = 0.0
    while t < T - 1e-12:
        t = min(t + chunk, T)
        sim.AdvanceTo(t)
        log = built.loggers
        reason = _check(log["state"].FindLog(ctx).data().T[-int(chunk / scenario.time_step) - 1:],
                        _saturation_log(built, ctx), t)
        if progress:
            progress(controller, t, T)
        if reason:
            status = f"diverged: {reason} at t = {t:.1f} s"
            break
    wall = time.perf_counter() - start
    series = built.series({name: lg.FindLog(ctx).data().T.copy() for name, lg in built.loggers.items()})
    times = built.loggers["state"].FindLog(ctx).sample_times().copy()
    result = RunResult(scenario.name, controller, times, series, wall, t / wall if wall > 0 else float("inf"), status)
    result.metrics = compute_metrics(result)
    return result
