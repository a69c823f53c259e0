"""Simulation of one controller on one scenario: build the recipe, advance, return a RunResult."""
from __future__ import annotations

import copy
import dataclasses
import functools
import math
import time

import numpy as np
from pydrake.systems.analysis import Simulator

from heavyarm.diagrams.run.metrics import STORED_DIGITS, stable
from heavyarm.diagrams.run.result import RunResult
from heavyarm.diagrams.recipe.figure5 import (SIGNALS, SLIDING_MODE, build, plan_end, plan_key, plan_of,
                                            sample_plan_once, shift_ahead)
from heavyarm.diagrams.recipe.parts import model_plant, read_logs, set_initial_state
from heavyarm.systems.dynamics import ArmModel
from heavyarm.systems.stability import lyapunov_check
from heavyarm.systems.trajectory import check_plan, joint_limits
from heavyarm.systems.kinematics import JOINT_NAMES, Q_LOWER, Q_UPPER

LIMIT_SLACK = 1e-3          # m or rad beyond Table 1's range that counts as leaving it
ON_STOP = 1e-4              # m or rad: a joint this close to a limit rests on its stop ...
OFF_PLAN = 1e-3             # ... unless the plan is within this of the same limit there
STOP_TIME = 0.2             # s on a stop the plan does not go to that counts as a divergence: the
                            # stop, not the controller, is then carrying the arm
SATURATION_CHECK = 0.5      # s between checks of the saturation share
PROGRESS_EVERY = 0.1        # s of simulated time between progress calls
MONITOR_PERIOD = 0.01       # s between the monitor's checks of the state (a divergence is seen within it)


class _Monitor:
    """The run's watch: stops a run that diverges and reports progress.  It judges the plant state at
    every instant k ``watch_period(dt)`` of simulated time (NaN, a joint out of its range, a joint
    resting on a stop the plan does not go to) and, every ``SATURATION_CHECK`` s, whether the
    actuators were saturated more than half the time since 1 s.  ``advance_watched`` advances the
    simulator ``WATCH_CHUNK`` instants at a time and the monitor judges the chunk's instants from the
    state's log (``check_logged``: the row the logger wrote at each instant), from the plant itself
    (``check``) an instant whose row is not logged yet."""

    def __init__(self, station, plant_context, controller, T, dt, progress):
        self.plant, self.ctx = station.plant, plant_context
        self.actuated = station.actuated
        self.log = station.loggers["tau_cmd"] if station.loggers else None
        self.limits, self.controller, self.T, self.progress = station.limits, controller, T, progress
        self.lo, self.hi = Q_LOWER - LIMIT_SLACK, Q_UPPER + LIMIT_SLACK
        self.next_sat, self.next_progress, self.reason = SATURATION_CHECK, 0.0, None
        self.plan_q, self.dt = station.plan_rows[:6], dt
        self.period = watch_period(dt)
        self.on_stop_checks = [0] * 6
        self.stop_limit = int(round(STOP_TIME / self.period))
        self.next_check = 0             # the index k of the next instant k period to check (advance_watched)
        self.stopped_at = None          # the instant whose check found ``reason`` [s]
        # The state's log (the actuated [q, v] the plant steps to, as ``check`` reads it), a row every
        # control period from t = 0: the instant k period is its row k rows_per_check
        self.state_log = station.loggers.get("state") if station.loggers else None
        self.rows_per_check = max(1, int(round(self.period / dt)))
        # The checks on plain floats: a 100 Hz call on six joints costs less in Python's own arithmetic
        # than in numpy's per-call overhead (about 45 us a check in numpy, 6 in floats, on this machine)
        self._bounds = list(zip(self.lo.tolist(), self.hi.tolist(), (Q_LOWER + ON_STOP).tolist(),
                                (Q_UPPER - ON_STOP).tolist(), (Q_LOWER + OFF_PLAN).tolist(),
                                (Q_UPPER - OFF_PLAN).tolist()))
        self._plan_t = np.ascontiguousarray(self.plan_q.T)       # a plan row per control instant
        actuated = self.actuated
        self._pick = None if actuated is None or np.array_equal(actuated, np.arange(12)) else list(actuated)

    def check(self, root_context) -> None:
        """Judges the plant's state at the root context's time; a reason found is kept as ``reason``
        (with the instant), which ends ``advance_watched``."""
        t = root_context.get_time()
        x = self.plant.GetPositionsAndVelocities(self.ctx).tolist()
        if self._pick is not None and all(map(math.isfinite, x)):
            x = [x[i] for i in self._pick]
        why = self.judge(t, x, lambda: self.log.FindLog(root_context).data().T)
        if why is not None:
            self.reason, self.stopped_at = f"{why} at t = {t:.3f} s", t

    def check_logged(self, root_context, until_k: int) -> None:
        """Judges the instants ``next_check`` ... ``until_k`` - 1 (each k ``period``) from the rows the
        state's and the commands' loggers wrote there (rows k ``rows_per_check`` and all before it),
        as ``check`` judges the plant at that instant; the first reason found is kept with its
        instant (``stopped_at``) and ends the checks.  Instants whose row is not logged yet (a run
        that failed inside a chunk) are left unchecked."""
        state = self.state_log.FindLog(root_context).data()
        tau = self.log.FindLog(root_context).data()
        per, rows = self.rows_per_check, state.shape[1]
        while self.next_check < until_k and self.reason is None:
            k = self.next_check
            row = k * per
            if row >= rows:
                return
            t = k * self.period
            why = self.judge(t, state[:, row].tolist(), lambda: tau[:, :row + 1].T)
            if why is not None:
                self.reason, self.stopped_at = f"{why} at t = {t:.3f} s", t
            self.next_check += 1

    def judge(self, t, x, tau_cmd):
        """None while the run is sound at ``t`` with the actuated state ``x`` (q, v: a sequence of
        floats), else why not (``tau_cmd()``: the logged commands so far, rows = samples; read only at a
        saturation check)."""
        if not isinstance(x, list):
            x = np.asarray(x, dtype=float).tolist()
        if not all(map(math.isfinite, x)):
            return "NaN in the state"
        q = x[:6]
        q_r = self._plan_t[min(int(round(t / self.dt)), len(self._plan_t) - 1)].tolist()
        counts, over = self.on_stop_checks, None
        for i, (qi, ri, (lo, hi, on_lo, on_hi, plan_lo, plan_hi)) in enumerate(zip(q, q_r, self._bounds)):
            if qi < lo or qi > hi:
                return f"joint {i + 1} left its range"
            low, high = qi < on_lo and ri > plan_lo, qi > on_hi and ri < plan_hi
            counts[i] = counts[i] + 1 if (low or high) else 0
            if counts[i] > self.stop_limit and (over is None or counts[i] > counts[over[0]]):
                over = (i, low)
        if over is not None:
            i, low = over
            return (f"{JOINT_NAMES[i]} rests on its {'lower' if low else 'upper'} stop, where the "
                    f"plan does not go, for {STOP_TIME:g} s")
        if t >= self.next_sat:
            self.next_sat += SATURATION_CHECK
            if t >= 1.0 and (np.abs(tau_cmd()) > self.limits).any(axis=1).mean() > 0.5:
                return "actuators saturated more than half of the time"
        if self.progress is not None and t >= self.next_progress:
            self.next_progress += PROGRESS_EVERY
            self.progress(self.controller, t, self.T)
        return None


def watch_period(dt: float) -> float:
    """The watch's period: the whole number of control periods ``dt`` nearest MONITOR_PERIOD (at least
    one), so that it checks at control instants (10 ms at the scenarios' 1 ms).  Where that multiple
    and Drake's own grid of the plant's steps round differently (a time step such as 0.1 ms), the
    watch's instants add steps of rounding size: a discrete diagram is unchanged, one with continuous
    states (computed_torque's PID) integrates across them, which moves its results at rounding level."""
    return max(1, int(round(MONITOR_PERIOD / dt))) * dt


def simulate(scenario, controller: str = "ipsmc", progress=None, duration: float | None = None,
             meshcat=None) -> RunResult:
    """Runs ``controller`` on ``scenario``.

    Args:
        scenario: a ``Scenario`` (``load_scenario``).
        controller: one of ``recipe.figure5.CONTROLLERS``.
        progress: None, or a callable ``progress(controller, t, T)`` called every 0.1 s of simulated time.
        duration: simulate this long instead of ``scenario.duration`` [s] (the scenario is replaced by
            one with that duration, so the result says what ran).
        meshcat: a Meshcat instance to visualise in, or None.
    Returns:
        A ``RunResult`` with every signal of ``SIGNALS``, ``success``/``message`` and its metrics.
    """
    from heavyarm.diagrams.run.metrics import compute_metrics
    if duration is not None and duration != scenario.duration:
        scenario = dataclasses.replace(scenario, duration=float(duration))
    if scenario.engine == "mujoco":
        times, signals, reason, wall, limits, vmax = _run_mujoco(scenario, controller, progress)
        station = None
    else:
        times, signals, reason, wall, station = _run_drake(scenario, controller, progress, meshcat)
        limits, vmax = station.limits, station.velocity_limits
    t_end = float(times[-1]) if len(times) else 0.0
    columns, units = {n: SIGNALS[n][0] for n in signals}, {n: SIGNALS[n][1] for n in signals}
    if "plant_state" in signals:        # a flexible boom: its whole state, and the true tool point
        columns["plant_state"] = tuple(station.plant.GetStateNames(False))
        units["plant_state"] = ("",) * len(columns["plant_state"])
        signals["x_tool"] = tool_positions(station.plant, signals["plant_state"])
        columns["x_tool"], units["x_tool"] = SIGNALS["x_tool"]
    result = RunResult(
        scenario.name, controller, times, signals, columns=columns, units=units,
        limits=limits, velocity_limits=vmax, success=reason is None, message=reason or "finished",
        wall_time=wall, realtime_factor=t_end / wall if wall > 0 else float("inf"))
    result.plan_check = plan_check(scenario)
    result.plan_end = float(plan_end(scenario))
    if "hydraulics" in signals:
        from heavyarm.diagrams.run.hydraulic_metrics import plan_scale
        result.plan_scale = plan_scale(station.plan_rows)
    if "contact" in signals and len(times):     # the place supervisor's switches (issue 13)
        from heavyarm.systems.contact import contact_events
        p = scenario.place
        axes = [a for a, sel in zip(("x", "y", "z", "theta_x", "theta_a", "sigma"), scenario.force.task_selection)
                if sel == 0.0]
        result.events = contact_events(times, result.column("contact", "phase"), result.column("contact", "F_est"),
                                       p.threshold, p.debounce, scenario.time_step, axes,
                                       selection=controller in SLIDING_MODE)
    if controller in SLIDING_MODE and len(times):
        result.lyapunov = lyapunov_summary(scenario, result)
    result.metrics = compute_metrics(result)
    if station is not None:
        station.release()       # nothing of the diagram is used again: let it be freed (Station.release)
    return result


def _run_drake(scenario, controller, progress, meshcat):
    """Figure 5's Drake diagram under the watch: (times, signals, reason or None, wall [s], station).

    The watch is the loop itself: the simulator advances ``watch_period`` at a time and the monitor
    checks the state between advances, at t = 0, 0.01, 0.02, ... (AdvanceTo ends on the step that
    reaches the instant, after its publishes and before the next instant's updates: the state a
    periodic publish event would see there, and the logs end at the instant that stopped the run).
    No Python system is added to the diagram, so no event of the diagram calls Python for it."""
    T = scenario.duration
    station = build(scenario, controller, meshcat=meshcat)
    sim = Simulator(station.diagram)
    ctx = sim.get_mutable_context()
    plant_ctx = station.plant.GetMyMutableContextFromRoot(ctx)
    q_start = scenario.trajectory.q_init if station.q_start is None else station.q_start
    set_initial_state(station.plant, plant_ctx, q_start, station.delays, ctx)
    monitor = _Monitor(station, plant_ctx, controller, T, scenario.time_step, progress)
    sim.Initialize()
    start = time.perf_counter()
    try:
        advance_watched(sim, monitor, T)
    except RuntimeError as exc:         # a non-finite state reached a Drake call before the monitor saw it
        monitor.check_logged(ctx, monitor.next_check + WATCH_CHUNK)     # unless an instant before it shows it
        if monitor.reason is None:
            first = str(exc).strip().splitlines()[0] if str(exc).strip() else type(exc).__name__
            monitor.reason = f"the simulation failed ({first[:160]}) at t = {ctx.get_time():.3f} s"
    wall = time.perf_counter() - start
    end = ctx.get_time() if monitor.stopped_at is None else monitor.stopped_at
    if progress is not None:
        progress(controller, end, T)
    times, signals = read_logs(station.loggers, ctx)
    if monitor.stopped_at is not None:  # the logs end at the instant that stopped the run
        keep = times <= monitor.stopped_at
        times, signals = times[keep], {name: x[keep] for name, x in signals.items()}
    shift_ahead(signals, station.ahead, station.first)
    return times, signals, monitor.reason, wall, station


def advance_watched(sim, monitor, until: float) -> None:
    """Advances ``sim`` to ``until`` under ``monitor`` (``_run_drake``): every instant k
    ``monitor.period`` of the watch's grid up to ``until`` is judged (k = 0, 1, ...: the instants a
    periodic event of that period has, each product k * period as Drake computes it), once, in order,
    and the run stops at the first that finds a reason (``monitor.reason``, ``monitor.stopped_at``).
    The simulator advances ``WATCH_CHUNK`` instants at a time, to an instant, and the chunk's instants
    are judged from the logs (``_Monitor.check_logged``: instant k on the row of control instant k
    ``rows_per_check``), the last from the plant itself (``_Monitor.check``) only when its row is not
    logged yet (a time step at which k period rounds below Drake's step time, such as 0.1 ms); then on
    to ``until`` itself when it lies between instants (no check there, as no event fires there).  At
    the scenarios' 1 ms every instant is a step time and the judged states are those of advancing to
    each instant; where k period and the step times round apart (1.5 ms), an instant is judged on the
    state of its own step, where advancing to it would have stopped one step later.  A run that stops inside a chunk has run on to the chunk's end; the logs are
    cut at the instant that stopped it (``_run_drake``).  The next instant is kept on the monitor, so a
    later call goes on from where this one stopped (the benchmark times it in turns)."""
    ctx = sim.get_context()
    period, advance = monitor.period, sim.AdvanceTo
    last = math.floor(until / period) + 1       # the first k beyond until (k period, as computed, decides)
    while last > 0 and (last - 1) * period > until:
        last -= 1
    while (last) * period <= until:
        last += 1
    while monitor.reason is None:
        k = monitor.next_check
        if k >= last:
            if ctx.get_time() < until:
                advance(until)
            return
        k_end = min(k + WATCH_CHUNK, last) - 1      # the chunk's last instant
        t_end = k_end * period
        if ctx.get_time() < t_end:
            advance(t_end)
        monitor.check_logged(ctx, k_end + 1)
        if monitor.reason is None and monitor.next_check == k_end:   # its row not yet logged: the plant
            monitor.check(ctx)
            monitor.next_check += 1


WATCH_CHUNK = 10    # instants of the watch per advance of the simulator (0.1 s at the scenarios' 1 ms)


def _run_mujoco(scenario, controller, progress):
    """The same loop on MuJoCo (``mujoco_engine.run_loop``) under the same watch, checked at the same
    instants: (times, signals, reason or None, wall [s], effort limits, velocity limits)."""
    from types import SimpleNamespace
    from heavyarm.diagrams.run.mujoco_engine import run_loop

    def make_watch(limits, plan_rows):
        station = SimpleNamespace(plant=None, actuated=None, loggers=None, limits=limits, plan_rows=plan_rows)
        judge = _Monitor(station, None, controller, scenario.duration, scenario.time_step, progress).judge

        def check(t, x, tau_cmd):
            why = judge(t, x, lambda: tau_cmd)
            return None if why is None else f"{why} at t = {t:.3f} s"     # as the Drake watch's check says it
        return check
    times, signals, reason, wall, limits, vmax = run_loop(scenario, controller, make_watch,
                                                          watch_period(scenario.time_step))
    if progress is not None:
        progress(controller, float(times[-1]) if len(times) else 0.0, scenario.duration)
    return times, signals, reason, wall, limits, vmax

def simulate_many(scenario, controllers, progress=None, done=None, workers: int | None = None) -> dict:
    """``simulate(scenario, c)`` for every controller of ``controllers``, on up to ``workers`` processes
    (default: up to 2 cores).  The runs are independent and deterministic: a forked worker runs every
    ``workers``-th controller and sends its results back whole, so they are the same as from one process.

    Args:
        progress: as ``simulate``'s, for the runs of this process; done: None or ``done(controller,
            result)``, called as each result is in hand.
    Returns:
        {controller: RunResult} in the order of ``controllers``.
    """
    import os
    import pickle
    import signal
    controllers = list(controllers)
    workers = min(workers or min(2, os.cpu_count() or 1), len(controllers))
    if workers < 2 or not hasattr(os, "fork"):
        workers = 1
    else:
        sample_plan_once(scenario)      # once, for every process
    children = []               # (pid, read end of its pipe, its controllers)
    results, finished = {}, False
    try:
        for k in range(1, workers):
            mine = controllers[k::workers]
            r, w = os.pipe()
            pid = os.fork()
            if pid == 0:        # the worker: its runs, pickled into the pipe, then leave at once
                code = 1
                try:            # Ctrl-C (SIGINT to the process group) is the parent's: it stops this one
                    signal.signal(signal.SIGINT, signal.SIG_IGN)
                    os.close(r)
                    with os.fdopen(w, "wb") as f:
                        for c in mine:
                            pickle.dump((c, simulate(scenario, c)), f, protocol=pickle.HIGHEST_PROTOCOL)
                    code = 0
                except BrokenPipeError:     # the parent stopped reading (Ctrl-C, an error): nothing to report
                    pass
                except BaseException:       # noqa: BLE001 (the parent reports the worker as failed)
                    import traceback
                    traceback.print_exc()
                finally:
                    os._exit(code)
            os.close(w)
            children.append((pid, r, mine))
        for c in controllers[0::workers]:
            results[c] = simulate(scenario, c, progress=progress)
            if done is not None:
                done(c, results[c])
        for pid, r, mine in children:
            with os.fdopen(r, "rb") as f:       # (closed on Ctrl-C: a worker still writing gets EPIPE)
                for _ in mine:
                    try:
                        c, res = pickle.load(f)
                    except EOFError:
                        raise RuntimeError(f"the worker process running {', '.join(mine)} failed") from None
                    results[c] = res
                    if done is not None:
                        done(c, res)
        finished = True
    finally:
        for pid, *_ in children:
            try:
                if not finished:            # an error or Ctrl-C here: the worker's runs are not wanted
                    os.kill(pid, 15)
                os.waitpid(pid, 0)
            except (ChildProcessError, ProcessLookupError):
                pass
    return {c: results[c] for c in controllers}


def tool_positions(plant, states) -> np.ndarray:
    """The tool point in the world [m] at each row of a plant's logged state (a flexible boom bends it
    away from the forward kinematics of the actuated joints)."""
    ctx = plant.CreateDefaultContext()
    tool = plant.GetFrameByName("tool")
    out = np.empty((len(states), 3))
    nq = plant.num_positions()
    for k, x in enumerate(states):
        plant.SetPositions(ctx, x[:nq])
        out[k] = tool.CalcPoseInWorld(ctx).translation()
    return out


@functools.lru_cache(maxsize=8)
def _model(belief_yaml: str):
    from heavyarm.diagrams.recipe.plant import ArmBody
    from pydrake.common.yaml import yaml_load_typed
    from heavyarm.systems.compiled import ChainModel
    from heavyarm.systems.kinematics import JOINT_NAMES as names
    model = ArmModel(model_plant(yaml_load_typed(schema=ArmBody, data=belief_yaml)))
    model.chain = ChainModel(model.plant, names)     # the compiled chain: the log's mass matrices at once
    return model


def _belief_model(scenario):
    from pydrake.common.yaml import yaml_dump_typed
    belief = scenario.controller_model
    return _model(yaml_dump_typed(belief.body() if hasattr(belief, "body") else belief))


def plan_check(scenario) -> dict:
    """The scenario's plan against the joint velocity and effort limits (ERRATA R6), with the effort the
    simulated machine needs (``plant``: its payload and link masses, rigid):
    {"feasible": bool, "messages": [...], "velocity_ratio": [...], "effort_ratio": [...]}."""
    from pydrake.common.yaml import yaml_dump_typed
    from heavyarm.diagrams.recipe.plant import ArmBody
    p = scenario.plant
    body = yaml_dump_typed(ArmBody(p.payload_weight, p.link_mass_scale, list(p.link_mass_scales), p.f_v, p.f_s, p.v_s))
    key = (plan_key(scenario), float(plan_end(scenario)), body)
    if key not in _PLAN_CHECKS:     # once per process for every run of a sweep or comparison with this plan
        model = _model(body)        # and machine
        vel, eff = joint_limits(model.plant)
        c = check_plan(plan_of(scenario), key[1], model, vel, eff)
        while len(_PLAN_CHECKS) >= 8:
            _PLAN_CHECKS.pop(next(iter(_PLAN_CHECKS)))
        _PLAN_CHECKS[key] = {"feasible": c.feasible, "messages": list(c.messages),
                             "velocity_ratio": [float(x) for x in c.velocity_ratio],
                             "effort_ratio": [float(x) for x in c.effort_ratio]}
    return copy.deepcopy(_PLAN_CHECKS[key])


_PLAN_CHECKS: dict = {}     # plan_check's results by (figure5.plan_key, plan end, the machine's ArmBody YAML)


def lyapunov_summary(scenario, result, after: float = 1.0) -> dict:
    """Bound (40) on the run's log (issue 11 item 5): V(t) = 1/2 s^T D_x s in the law's units on the
    controllers' model, against eps sigma phi / (2 lambda) with lambda = lambda_min(K) / lambda_max(D_x),
    K = k1 + k2 (systems.stability).  Adds the signal ``V`` to ``result`` and returns the summary."""
    p, sm = scenario.sliding_mode.laws, scenario.sliding_mode
    model = _belief_model(scenario)
    check = lyapunov_check(model, result.t, result["state"][:, :6], result["s"], p.eps, p.phi,
                           p.k1 + p.k2, sm.units, sm.reaching_scale, after=after, levers=sm.rotation_levers(),
                           mass_matrices=model.chain.mass_matrices)
    result.signals["V"] = _round_sig(check.V[:, None], STORED_DIGITS)   # the same series on every CPU
    result.columns["V"], result.units["V"] = ("V",), ("J" if sm.units == "si" else "N mm",)
    return stable({"bound": float(check.bound), "bound_n_axes": float(check.bound_n), "lambda": float(check.lam),
                   "V_max_after_1s": float(check.V_max_after), "holds": bool(check.holds),
                   "holds_n_axes": bool(check.holds_n), "s_bound": float(check.s_bound),
                   "tightness": float(check.tightness)}, LYAPUNOV_DIGITS)


LYAPUNOV_DIGITS = 6     # the summary of bound (40): eigenvalues of D_x, whose last digits differ between CPUs


def _round_sig(a: np.ndarray, digits: int) -> np.ndarray:
    """``a`` rounded to ``digits`` significant digits, element by element (0, inf and nan kept)."""
    a = np.asarray(a, dtype=float)
    with np.errstate(divide="ignore", invalid="ignore"):
        scale = np.where(np.isfinite(a) & (a != 0), 10.0 ** (digits - 1 - np.floor(np.log10(np.abs(a)))), 1.0)
    return np.where(np.isfinite(a) & (a != 0), np.round(a * scale) / scale, a)
