"""Every value of a scenario checked against its stated range (``schema.BOUNDS``, ``CHOICES``) and the
place task's geometry, and what a run will log estimated against the free memory before it starts."""

import dataclasses
import math
from pathlib import Path

import numpy as np

from heavyarm.diagrams.scenario.schema import BOUNDS, CHOICES, MAX_TEXT, SLUG, Scenario, ScenarioError, _fmt
from heavyarm.systems.kinematics import JOINT_NAMES, Q_LOWER, Q_UPPER


# ---------------------------------------------------------------------------------------------------------
# Values: every number in its range, every choice one of its words

def _walk(obj, prefix=""):
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v):
            yield from _walk(v, key + ".")
        else:
            yield key, v


def _range_text(lo, hi, lo_in, hi_in, unit) -> str:
    def num(x):
        return str(x) if isinstance(x, int) else f"{x:g}"
    return f"must be in {'[' if lo_in else '('}{num(lo)}, {num(hi)}{']' if hi_in else ')'}{' ' + unit if unit else ''}"


def validate(s: Scenario, where="<scenario>") -> None:
    """Raises ScenarioError for the first value out of its range; ``where`` is a label or key -> label."""
    label = where if callable(where) else (lambda key: where)

    def bad(key, value, why):
        raise ScenarioError(f"{label(key)}: {key} = {_fmt(value)}: {why}")

    for key, v in _walk(s):
        for i, x in enumerate(v if isinstance(v, list) else [v]):
            if isinstance(x, float) and not math.isfinite(x):
                bad(key if not isinstance(v, list) else f"{key}[{i}]", x, "must be a finite number")
        if key in BOUNDS:
            lo, hi, lo_in, hi_in, unit = BOUNDS[key]
            if not ((lo <= v if lo_in else lo < v) and (v <= hi if hi_in else v < hi)):
                bad(key, v, _range_text(lo, hi, lo_in, hi_in, unit))
        elif key in CHOICES and v not in CHOICES[key]:
            bad(key, v, f"must be {' or '.join(CHOICES[key])}")
    if not SLUG.fullmatch(s.name) or s.name in (".", ".."):
        bad("name", s.name, "must be a file-name slug (letters, digits, _ - .; not . or ..): it names the "
            "output folder")
    if len(s.description) > MAX_TEXT:
        bad("description", s.description, f"must be at most {MAX_TEXT} characters")
    for key, block in (("plant", s.plant), ("controller_model", s.controller_model), ("plant.boom", s.plant.boom)):
        try:
            block.check(key)
        except ValueError as exc:       # the block's own message: "<key> = <value>: <why>"
            raise ScenarioError(f"{label(str(exc).split(' = ')[0])}: {exc}") from None
    if s.plant.boom.model != "rigid" and s.plant.scales() is not None:
        bad("plant.link_mass_scale", s.plant.link_mass_scale, "link mass scales are for the rigid arm only "
            "(the flexible boom's links are its own; plant.boom.model = flexible)")
    if s.controller_model.boom.compensation == "model_and_inclinometer" and not s.plant.inclinometer.enabled:
        bad("controller_model.boom.compensation", "model_and_inclinometer",
            "reads the tip inclinometer: set plant.inclinometer.enabled = true")
    for key in ("selection", "task_selection"):
        sel = getattr(s.force, key)
        if len(sel) != 6 or any(x not in (0.0, 1.0) for x in sel):
            bad(f"force.{key}", sel, "must be six entries of 0 or 1")
    L = s.sliding_mode.levers
    if len(L) != 2 or not all(1e-3 <= x <= 100.0 for x in L):
        bad("sliding_mode.levers", L, "must be two lengths in [0.001, 100] m (theta_x, theta_a)")
    if s.place.enabled:
        _check_place(s, bad)
    if s.engine == "mujoco":
        _check_mujoco(s, bad)
    for key in ("q_init", "q_end"):
        q = getattr(s.trajectory, key)
        if len(q) != 6:
            bad(f"trajectory.{key}", q, "must have 6 entries")
        for i, x in enumerate(q):
            if not Q_LOWER[i] - 1e-12 <= x <= Q_UPPER[i] + 1e-12:
                bad(f"trajectory.{key}[{i}]", x, f"{JOINT_NAMES[i]} must be in Table 1's range "
                    f"[{Q_LOWER[i]:.6g}, {Q_UPPER[i]:.6g}]")
    if s.plant.actuators.model == "hydraulic":
        _check_drives_hold(s, bad)


def _check_drives_hold(s: Scenario, bad) -> None:
    """The valve machine must hold the arm where its plan starts: each drive's rest state (the spool
    offset whose flow balances the leakage, ``drives.rest_states``) for the plant's gravity at q_init
    exists, else the build would fail with a traceback; one line naming the payload instead."""
    from heavyarm.diagrams.recipe.figure5 import holding_force
    from heavyarm.diagrams.recipe.hydraulic import plant_table
    from heavyarm.systems import drives
    q = np.asarray(s.trajectory.q_init, float)
    try:
        drives.rest_states(plant_table(s.plant.actuators), holding_force(s.plant, q), q)
    except ValueError as exc:
        bad("plant.payload_weight", s.plant.payload_weight, f"the hydraulic drives cannot hold the arm at "
            f"trajectory.q_init with this load and plant.actuators' areas and valves ({exc})")


APPROACH_CLEARANCE = 0.05      # m, the least height of the load's feet over the bed during the approach


def _approach_clash(s: Scenario, samples: int = 200):
    """The first time [s] at which the approach (q_init -> q_end, rigid kinematics) would drive the load
    into the bed: its feet within ``APPROACH_CLEARANCE`` of the bed's top while the load is partly over
    the bed (crossing its edge), or below the top while wholly over it; None when it never does."""
    from heavyarm.diagrams.recipe.bed import PAYLOAD_HALF, lowest_foot
    from heavyarm.systems import kinematics as kin
    from heavyarm.systems.trajectory import quintic
    bed, tr = s.place.bed, s.trajectory
    half = np.array([bed.size_x / 2, bed.size_y / 2])
    for t in np.linspace(0.0, tr.plan_duration, samples):
        q = quintic(t, tr.q_init, tr.q_end, tr.plan_duration)[0]
        d = np.abs(kin.task_coordinates(q)[:2] - [bed.center_x, bed.center_y])
        z = lowest_foot(q, bed.foot_radius)
        if np.all(d < half + PAYLOAD_HALF[:2]):             # the load's footprint overlaps the bed's
            inside = np.all(d <= half - PAYLOAD_HALF[:2])
            if z < bed.height + (0.0 if inside else APPROACH_CLEARANCE):
                return float(t)
    return None


def _check_place(s: Scenario, bad) -> None:
    """The place task's plan against the bed and the lift's range (one line naming the key)."""
    from heavyarm.diagrams.recipe.bed import touch_lift
    p, bed, q = s.place, s.place.bed, s.trajectory.q_end
    if s.trajectory.kind != "quintic":
        bad("trajectory.kind", s.trajectory.kind, "the place task approaches the bed on a quintic")
    if s.force.engage != "contact":
        bad("force.engage", s.force.engage, "the place task's supervisor engages force control at contact")
    if s.force.mixing not in ("task", "task_additive"):
        bad("force.mixing", s.force.mixing, "the place task switches the task-space selection: must be task or "
            "task_additive")
    if len(q) != 6:
        return                  # the length check below names it
    from heavyarm.systems import kinematics as kin
    x, y = kin.task_coordinates(q)[:2]
    if abs(x - bed.center_x) > bed.size_x / 2 - 0.5 or abs(y - bed.center_y) > bed.size_y / 2 - 0.5:
        bad("place.bed.center_y", bed.center_y, f"the load at trajectory.q_end hovers at x = {x:.3f} m, "
            f"y = {y:.3f} m, not over the bed (centre ({bed.center_x:g}, {bed.center_y:g}) m, size "
            f"{bed.size_x:g} x {bed.size_y:g} m)")
    q1_touch = touch_lift(q, bed)
    if q1_touch + p.creep_height >= q[0]:
        bad("place.bed.height", bed.height, f"the load at trajectory.q_end (lift {q[0]:g} m) does not hover above "
            f"the bed: it touches at lift {q1_touch:.4g} m, and the creep starts {p.creep_height:g} m above that")
    if q1_touch - p.depth < Q_LOWER[0] + 0.05:
        bad("place.bed.height", bed.height, f"the plan would press the lift to {q1_touch - p.depth:.4g} m, within "
            f"0.05 m of its lower stop {Q_LOWER[0]:g} m")
    t_clash = _approach_clash(s)
    if t_clash is not None:
        bad("trajectory.q_init", s.trajectory.q_init, f"the approach to trajectory.q_end passes the load's feet less "
            f"than {APPROACH_CLEARANCE:g} m above the bed's top over its edge (or into it) at t = {t_clash:.3g} s: "
            "start higher")
    t_press = (s.trajectory.plan_duration + p.descend_duration + p.creep_height / p.creep_speed
               + 2 * p.depth / p.creep_speed)
    if p.lift_time < t_press + p.ramp_time:
        bad("place.lift_time", p.lift_time, f"must be at least {t_press + p.ramp_time:.4g} s: the plan comes to "
            f"rest on the bed at {t_press:.4g} s, and the set point ramps down over place.ramp_time before lift-off")


# --------------------------------------------------------------------------------------------------------
# What a run will log, before it starts

LOGGED_SIGNALS = 128    # scalar signals logged per run, an upper bound (tests hold it above the recipe's;
                        # a flexible boom with noisy sensors logs 100)
PLAN_BYTES_PER_SAMPLE = 12_000   # the sampled plan's PiecewisePolynomial (39 rows, one cubic piece per
                                 # sample: measured 11.8 kB per sample) and the sensor-noise replay
BYTES_PER_SAMPLE = 8


def log_estimate(s: Scenario, runs: int = 1) -> tuple[int, int]:
    """(samples per run, bytes a run set needs): the logs of every run (samples x signals x 8 bytes x
    runs) and the one run in memory at a time's sampled plan (samples x PLAN_BYTES_PER_SAMPLE)."""
    samples = int(s.duration / s.time_step) + 2
    return samples, samples * (LOGGED_SIGNALS * BYTES_PER_SAMPLE * runs + PLAN_BYTES_PER_SAMPLE)


def available_memory() -> int | None:
    """Bytes of memory available to a new allocation (MemAvailable on Linux), or None if unknown."""
    try:
        for line in Path("/proc/meminfo").read_text().splitlines():
            if line.startswith("MemAvailable:"):
                return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        import os
        return os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE")
    except (ValueError, OSError, AttributeError):
        return None


def check_memory(s: Scenario, runs: int, where: str, available: int | None = None) -> None:
    """Refuses a run whose logs would take more than half of the available memory (copies need the rest)."""
    samples, need = log_estimate(s, runs)
    avail = available_memory() if available is None else available
    if avail is not None and need > avail / 2:
        raise ScenarioError(
            f"{where}: duration = {s.duration:g} s at time_step = {s.time_step:g} s: the logs would take about "
            f"{need / 1e9:.3g} GB ({samples:.3g} samples x ({LOGGED_SIGNALS} signals x {BYTES_PER_SAMPLE} bytes x "
            f"{runs} run{'s' if runs != 1 else ''} + {PLAN_BYTES_PER_SAMPLE} bytes of plan)), more than half of the "
            f"{avail / 1e9:.3g} GB available")


def _check_mujoco(s, bad) -> None:
    """The MuJoCo engine's scope (``recipe.mujoco_arm.mujoco_scope``) and its package, in one line."""
    import importlib.util
    from heavyarm.diagrams.recipe.mujoco_arm import mujoco_scope
    scope = mujoco_scope(s)
    if scope is not None:
        bad(*scope)
    if importlib.util.find_spec("mujoco") is None:
        bad("engine", s.engine, "the mujoco package is not installed (pip install -e '.[mujoco]')")
