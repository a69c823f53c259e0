"""Scenarios: typed dataclasses loaded from YAML (unknown keys rejected), validated with clear errors."""

import dataclasses
import math
from dataclasses import dataclass, field
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed, yaml_load_typed

from heavyarm.systems.disturbances import DisturbanceParams
from heavyarm.systems.kinematics import JOINT_NAMES, Q_HOME, Q_LOWER, Q_UPPER
from heavyarm.systems.reaching_laws import ReachingLawParams

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"


class ScenarioError(ValueError):
    """A bad scenario: the message is one line naming the file, the key and the value."""


@dataclass
class Trajectory:
    kind: str = "quintic"           # "quintic" (q_init -> q_end over plan_duration, then hold) or "cubic"
    q_init: list[float] = field(default_factory=lambda: list(Q_HOME))   # m, rad (the plant starts here)
    q_end: list[float] = field(default_factory=lambda: [0.0, math.pi, -math.pi / 2, 7.0, 14.1, -math.pi / 2])
    plan_duration: float = 8.0      # s, quintic only (ERRATA E4)


@dataclass
class Friction:
    f_v: float = 0.1                # viscous coefficient, N s/m or N m s/rad
    f_s: float = 0.5                # static/Coulomb coefficient, N or N m
    v_s: float = 1e-3               # velocity scale of the smooth Coulomb term tanh(qd / v_s)


@dataclass
class Impedance:
    M_d: float = 1.0                # kg, per translational axis (eq. 12)
    B_d: float = 100.0              # N s/m
    K_d: float = 400.0              # N/m


@dataclass
class SlidingMode:
    Lambda: float = 1e-4            # 1/s, sliding-surface slope (eq. 15; ERRATA E5)
    reaching_scale: str = "force"   # "force" (eq. 24 as printed) or "inertia" (W = D_y)
    laws: ReachingLawParams = field(default_factory=ReachingLawParams)


@dataclass
class ForceLoop:
    K_fp: float = 0.5               # force feedback gain of eq. 25, dimensionless
    selection: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0, 1.0, 1.0, 0.0])  # 1 = position joint
    mixing: str = "additive"        # "additive" or "literal" eq. 26 (systems.force.selection_mix)
    sensor_filter: float = 0.0      # s, first-order filter of F_e (0: none)


@dataclass
class Baselines:
    omega_n: float = 10.0           # rad/s, bandwidth of computed torque and of the impedance baseline


@dataclass
class Scenario:
    """Everything a run needs; written next to its results."""
    name: str = "unnamed"
    description: str = ""
    duration: float = 10.0          # s, simulated time
    time_step: float = 1e-3         # s, plant step and controller period
    seed: int = 0                   # seeds every random term
    payload_weight: float = 4000.0  # N, the plant's payload
    nominal_payload_weight: float = 4000.0   # N, what the force reference expects
    trajectory: Trajectory = field(default_factory=Trajectory)
    disturbance: DisturbanceParams = field(default_factory=DisturbanceParams)
    friction: Friction = field(default_factory=Friction)
    impedance: Impedance = field(default_factory=Impedance)
    sliding_mode: SlidingMode = field(default_factory=SlidingMode)
    force: ForceLoop = field(default_factory=ForceLoop)
    baselines: Baselines = field(default_factory=Baselines)


def resolve(name_or_path: str) -> Path:
    """A scenario name from diagrams/scenarios/ or a path to a YAML file."""
    p = Path(name_or_path)
    if p.suffix in (".yaml", ".yml") or p.exists():
        return p
    return SCENARIO_DIR / f"{name_or_path}.yaml"


def load_scenario(name_or_path: str) -> Scenario:
    path = resolve(name_or_path)
    if not path.is_file():
        known = ", ".join(sorted(x.stem for x in SCENARIO_DIR.glob("*.yaml")))
        raise ScenarioError(f"{path}: no such scenario (known: {known})")
    import yaml
    try:
        raw = yaml.safe_load(path.read_text())
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {' '.join(str(exc).split())}") from None
    _typecheck(raw if raw is not None else {}, Scenario, "", str(path))
    try:
        scenario = yaml_load_typed(schema=Scenario, filename=str(path))
    except Exception as exc:   # the yaml loader's own messages name the key
        msg = " ".join(str(exc).split())
        raise ScenarioError(f"{path}: {msg}") from None
    validate(scenario, str(path))
    return scenario


_KINDS = {float: (int, float), int: (int,), bool: (bool,), str: (str,)}


def _typecheck(raw, schema, prefix: str, where: str) -> None:
    """Unknown keys and wrong types, named by their dotted key (before the typed loader runs)."""
    import typing
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: {prefix.rstrip('.') or '<root>'} = {raw!r}: must be a mapping")
    hints = typing.get_type_hints(schema)
    for key, value in raw.items():
        full = f"{prefix}{key}"
        if key not in hints:
            raise ScenarioError(f"{where}: {full} = {value!r}: unknown key (known: {', '.join(hints)})")
        kind = hints[key]
        if dataclasses.is_dataclass(kind):
            _typecheck(value, kind, full + ".", where)
            continue
        origin = typing.get_origin(kind)
        if origin is list:
            (item,) = typing.get_args(kind)
            if not isinstance(value, list) or not all(
                    isinstance(x, _KINDS[item]) and not isinstance(x, bool) for x in value):
                raise ScenarioError(f"{where}: {full} = {value!r}: must be a list of {item.__name__}")
            continue
        ok = isinstance(value, _KINDS.get(kind, (object,)))
        if kind in (int, float) and isinstance(value, bool):
            ok = False
        if not ok:
            raise ScenarioError(f"{where}: {full} = {value!r}: must be {kind.__name__}")


def _walk(obj, prefix=""):
    for f in dataclasses.fields(obj):
        v = getattr(obj, f.name)
        key = f"{prefix}{f.name}"
        if dataclasses.is_dataclass(v):
            yield from _walk(v, key + ".")
        else:
            yield key, v


def validate(s: Scenario, where: str = "<scenario>") -> None:
    def bad(key, value, why):
        raise ScenarioError(f"{where}: {key} = {value!r}: {why}")

    for key, v in _walk(s):
        vals = v if isinstance(v, list) else [v]
        for x in vals:
            if isinstance(x, float) and not math.isfinite(x):
                bad(key, v, "must be a finite number")
    p = s.sliding_mode.laws
    checks = [
        ("duration", s.duration, s.duration > 0, "must be > 0"),
        ("time_step", s.time_step, 0 < s.time_step <= 1.8e-3,
         "must be in (0, 1.8e-3] s (the IPSMC inner branch is unstable above 1.807 ms, ERRATA S4)"),
        ("payload_weight", s.payload_weight, s.payload_weight > 0, "must be > 0 N"),
        ("nominal_payload_weight", s.nominal_payload_weight, s.nominal_payload_weight >= 0, "must be >= 0 N"),
        ("trajectory.kind", s.trajectory.kind, s.trajectory.kind in ("quintic", "cubic"), "must be quintic or cubic"),
        ("trajectory.plan_duration", s.trajectory.plan_duration, s.trajectory.plan_duration > 0, "must be > 0"),
        ("sliding_mode.Lambda", s.sliding_mode.Lambda, s.sliding_mode.Lambda > 0, "must be > 0"),
        ("sliding_mode.reaching_scale", s.sliding_mode.reaching_scale,
         s.sliding_mode.reaching_scale in ("force", "inertia"), "must be force or inertia"),
        ("sliding_mode.laws.mu", p.mu, 0 < p.mu < 1, "must be in (0, 1)"),
        ("sliding_mode.laws.phi", p.phi, 0 < p.phi < 0.5, "must be in (0, 0.5)"),
        ("sliding_mode.laws.eps", p.eps, p.eps > 0, "must be > 0"),
        ("sliding_mode.laws.alpha1", p.alpha1, p.alpha1 > 0, "must be > 0"),
        ("sliding_mode.laws.alpha2", p.alpha2, 0 < p.alpha2 < 1, "must be in (0, 1) (eq. 36)"),
        ("sliding_mode.laws.k1", p.k1, p.k1 > 0, "must be > 0"),
        ("sliding_mode.laws.k2", p.k2, p.k2 > 0, "must be > 0"),
        ("sliding_mode.laws.beta1", p.beta1, p.beta1 > 0, "must be > 0"),
        ("sliding_mode.laws.beta2", p.beta2, p.beta2 > 0, "must be > 0"),
        ("sliding_mode.laws.power_alpha", p.power_alpha, 0 < p.power_alpha < 1, "must be in (0, 1)"),
        ("sliding_mode.laws.nfal_variant", p.nfal_variant, p.nfal_variant in ("printed", "continuous"),
         "must be printed or continuous"),
        ("impedance.M_d", s.impedance.M_d, s.impedance.M_d > 0, "must be > 0"),
        ("impedance.B_d", s.impedance.B_d, s.impedance.B_d >= 0, "must be >= 0"),
        ("impedance.K_d", s.impedance.K_d, s.impedance.K_d > 0, "must be > 0"),
        ("force.mixing", s.force.mixing, s.force.mixing in ("additive", "literal"), "must be additive or literal"),
        ("force.selection", s.force.selection, len(s.force.selection) == 6 and all(x in (0.0, 1.0) for x in s.force.selection),
         "must be six entries of 0 or 1"),
        ("force.sensor_filter", s.force.sensor_filter, s.force.sensor_filter >= 0, "must be >= 0 s"),
        ("disturbance.periodic_where", s.disturbance.periodic_where,
         s.disturbance.periodic_where in ("joints123", "cartesian"), "must be joints123 or cartesian"),
        ("disturbance.noise_std", s.disturbance.noise_std, s.disturbance.noise_std >= 0, "must be >= 0"),
        ("friction.v_s", s.friction.v_s, s.friction.v_s > 0, "must be > 0"),
        ("baselines.omega_n", s.baselines.omega_n, s.baselines.omega_n > 0, "must be > 0"),
    ]
    for key, value, ok, why in checks:
        if not ok:
            bad(key, value, why)
    for key in ("q_init", "q_end"):
        q = getattr(s.trajectory, key)
        if len(q) != 6:
            bad(f"trajectory.{key}", q, "must have 6 entries")
        for i, x in enumerate(q):
            if not Q_LOWER[i] - 1e-12 <= x <= Q_UPPER[i] + 1e-12:
                bad(f"trajectory.{key}[{i}]", x, f"{JOINT_NAMES[i]} must be in Table 1's range "
                    f"[{Q_LOWER[i]:.6g}, {Q_UPPER[i]:.6g}]")


def dump_scenario(s: Scenario) -> str:
    return yaml_dump_typed(s)

