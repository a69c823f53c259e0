"""Scenarios: typed dataclasses loaded from layered YAML, every value checked, errors one line long.

A scenario file may name a ``base`` scenario and hold only the keys it changes (``paper_tuned.yaml`` is
``base: paper`` plus ``sliding_mode.Lambda``).  Dotted-key overrides (``heavyarm ... --set
sliding_mode.Lambda=40``, ``load_scenario("paper", overrides={"sliding_mode.Lambda": 40})``) are applied last.
Every number a user can give has a stated range (``BOUNDS``); a bad value raises ``ScenarioError`` whose
message is ``<where>: <key> = <value>: <why>``, ``<where>`` being the file, ``--set`` or ``overrides`` that
gave the value.
"""

import dataclasses
import math
import re
import reprlib
import typing
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from pydrake.common.yaml import yaml_dump_typed

from heavyarm.diagrams.recipe.bed import BedConfig, PlaceConfig
from heavyarm.diagrams.recipe.boom import BoomConfig
from heavyarm.diagrams.recipe.parts import ActuatorConfig, PlantConfig, SensorConfig
from heavyarm.diagrams.recipe.plant import ArmBody
from heavyarm.systems.disturbances import DisturbanceParams
from heavyarm.systems.force import Z_FORCE_S
from heavyarm.systems.kinematics import JOINT_NAMES, Q_HOME, Q_LOWER, Q_UPPER
from heavyarm.systems.reaching_laws import ReachingLawParams

SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
MAX_FILE_BYTES = 1_000_000      # a scenario is a few kB; anything this large is not one
MAX_BASE_DEPTH = 8              # base: chains longer than this are refused (and catch cycles early)
MAX_NODES = 100_000             # values in one YAML document once its aliases are expanded (a scenario has ~60)
SLUG = re.compile(r"[A-Za-z0-9_.-]+")


class ScenarioError(ValueError):
    """A bad scenario: the message is one line naming the file, the key and the value."""


@dataclass
class Trajectory:
    """The joint plan of section 4 (ERRATA E2-E4)."""
    kind: str = "quintic"           # "quintic" (q_init -> q_end over plan_duration, then hold) or "cubic"
    q_init: list[float] = field(default_factory=lambda: list(Q_HOME))   # m, rad (the plant starts here)
    q_end: list[float] = field(default_factory=lambda: [0.0, math.pi, -math.pi / 2, 7.0, 14.1, -math.pi / 2])
    plan_duration: float = 8.0      # s, quintic only (ERRATA E4)


@dataclass
class Impedance:
    """The impedance filter of eqs. 12-13 (its parameters, per translational axis)."""
    M_d: float = 1.0                # kg, per translational axis (eq. 12)
    B_d: float = 100.0              # N s/m
    K_d: float = 400.0              # N/m


@dataclass
class SlidingMode:
    """The sliding-mode position loop of eqs. 14-24: surface, scaling, unit reading and reaching law."""
    Lambda: float = 1e-4            # 1/s, sliding-surface slope (eq. 15; ERRATA E5)
    reaching_scale: str = "force"   # "force" (eq. 24 as printed) or "inertia" (W = D_y)
    units: str = "mm"               # the paper's numbers read in its N-mm-s ("mm") or in SI ("si") (ERRATA R1)
    laws: ReachingLawParams = field(default_factory=ReachingLawParams)
    rotation: str = "lever"         # the reaching law on theta_x, theta_a: "lever" (acting at ``levers``) or
                                    # "unit_length" (at one unit length, 1 mm or 1 m: the earlier reading)
    levers: list[float] = field(default_factory=lambda: [11.9, 0.1])   # m: the tool from the luff's axis at
                                    # home (q4 + q5 + a6); the yaw's, bounded by the 1 ms loop (unit_scales)

    def rotation_levers(self):
        """The levers that ``systems.sliding_mode.unit_scales`` takes (None: the unit-length reading)."""
        return list(self.levers) if self.rotation == "lever" else None


@dataclass
class ForceLoop:
    """The force loop of eq. 25 and the selection of eq. 26."""
    K_fp: float = 0.5               # force feedback gain of eq. 25, dimensionless
    selection: list[float] = field(default_factory=lambda: [0.0, 0.0, 1.0, 1.0, 1.0, 0.0])  # joint S (1 = position)
    task_selection: list[float] = field(default_factory=lambda: list(Z_FORCE_S))  # task S on [x y z th_x th_a sigma]
    mixing: str = "task"            # eq. 26: "task" or "task_additive" (task_selection; ERRATA R3), or the joint
                                    # readings "additive" and "literal" (selection; docs/errata.md P4)
    sensor_filter: float = 0.0      # s, first-order filter of F_e (0: none)
    engage: str = "contact"         # when task_selection's force axes are force-controlled: "contact" (only in
                                    # contact, the place supervisor's switch; free motion is position-controlled
                                    # on every axis) or "always" (the earlier reading: also in free space)


@dataclass
class Baselines:
    """The baseline controllers' bandwidth."""
    omega_n: float = 10.0           # rad/s, bandwidth of computed torque and of the impedance baseline


@dataclass
class Scenario:
    """Everything a run needs; written next to its results."""
    name: str = "unnamed"           # a file-name slug: the default output folder is reports/<name>
    description: str = ""
    duration: float = 10.0          # s, simulated time
    time_step: float = 1e-3         # s, plant step and controller period
    seed: int = 0                   # seeds every random term
    reference_timing: str = "same_instant"   # the discrete loops' plan sample: of the state they read (t_{n+1},
                                    # "same_instant") or of their event's time stamp ("one_period_late": the
                                    # timing of the earlier reports, kept for the ablation; docs/figure5.md)
    plant: PlantConfig = field(default_factory=PlantConfig)        # what is simulated (truth)
    controller_model: ArmBody = field(default_factory=ArmBody)      # what every controller believes
    trajectory: Trajectory = field(default_factory=Trajectory)
    disturbance: DisturbanceParams = field(default_factory=DisturbanceParams)
    impedance: Impedance = field(default_factory=Impedance)
    sliding_mode: SlidingMode = field(default_factory=SlidingMode)
    force: ForceLoop = field(default_factory=ForceLoop)
    baselines: Baselines = field(default_factory=Baselines)
    place: PlaceConfig = field(default_factory=PlaceConfig)    # the bed and the place task (issue 13)


# Every number in a scenario: (low, high, low included, high included, unit).  The ranges are wide
# (they admit any study that makes physical sense) but finite, so a typo cannot ask for 1e300 of anything.
BOUNDS = {
    "duration": (0.0, 3600.0, False, True, "s"),
    "time_step": (1e-5, 1.8e-3, True, True, "s (the IPSMC inner branch is unstable above 1.807 ms, ERRATA S4)"),
    "seed": (0, 2**32 - 1, True, True, ""),
    "trajectory.plan_duration": (0.0, 3600.0, False, True, "s"),
    "disturbance.sign_gain": (0.0, 1e6, True, True, "N or N m"),
    "disturbance.viscous_gain": (0.0, 1e6, True, True, "N s/m or N m s/rad"),
    "disturbance.periodic_amplitude": (0.0, 1e6, True, True, "N or N m"),
    "disturbance.periodic_frequency": (0.0, 1e4, True, True, "rad/s"),
    "disturbance.noise_std": (0.0, 1e6, True, True, "N or N m"),
    "disturbance.scale": (0.0, 100.0, True, True, ""),
    "disturbance.sign_velocity": (0.0, 1.0, False, True, "m/s or rad/s"),
    "impedance.M_d": (0.0, 1e7, False, True, "kg"),
    "impedance.B_d": (0.0, 1e9, True, True, "N s/m"),
    "impedance.K_d": (0.0, 1e10, False, True, "N/m"),
    "sliding_mode.Lambda": (0.0, 1e4, False, True, "1/s"),
    "sliding_mode.laws.eps": (0.0, 1e7, False, True, "N"),
    "sliding_mode.laws.alpha1": (0.0, 10.0, False, True, ""),
    "sliding_mode.laws.alpha2": (0.0, 1.0, False, False, "(eq. 36)"),
    "sliding_mode.laws.mu": (0.0, 1.0, False, False, ""),
    "sliding_mode.laws.phi": (0.0, 0.5, False, False, ""),
    "sliding_mode.laws.k1": (0.0, 1e7, False, True, ""),
    "sliding_mode.laws.beta1": (0.0, 10.0, False, True, ""),
    "sliding_mode.laws.k2": (0.0, 1e7, False, True, ""),
    "sliding_mode.laws.beta2": (0.0, 10.0, False, True, ""),
    "sliding_mode.laws.power_alpha": (0.0, 1.0, False, False, ""),
    "force.K_fp": (0.0, 1e3, True, True, ""),
    "force.sensor_filter": (0.0, 10.0, True, True, "s"),
    "baselines.omega_n": (0.0, 1e3, False, True, "rad/s"),
}
# The blocks' own ranges (their configuration lives beside the block), under their scenario keys.
for _prefix, _config in (("plant.", ArmBody), ("controller_model.", ArmBody), ("plant.boom.", BoomConfig),
                         ("plant.actuators.", ActuatorConfig), ("plant.sensors.", SensorConfig),
                         ("place.", PlaceConfig), ("place.bed.", BedConfig)):
    BOUNDS.update({_prefix + k: v for k, v in _config.BOUNDS.items()})
BOUNDS["plant.payload_weight"] = (0.0, 1e5, False, True, "N")     # a weld carrying nothing reads no force
CHOICES = {
    "plant.boom.model": BoomConfig.CHOICES["model"],
    "trajectory.kind": ("quintic", "cubic"),
    "sliding_mode.reaching_scale": ("force", "inertia"),
    "sliding_mode.units": ("mm", "si"),
    "disturbance.sign_form": ("sign", "tanh", "threshold"),
    "sliding_mode.laws.nfal_variant": ("printed", "continuous"),
    "force.mixing": ("task", "task_additive", "additive", "literal"),
    "force.engage": ("contact", "always"),
    "reference_timing": ("same_instant", "one_period_late"),
    "sliding_mode.rotation": ("lever", "unit_length"),
    "disturbance.periodic_where": ("joints123", "cartesian"),
}
MAX_TEXT = 10_000               # characters of a description


# ---------------------------------------------------------------------------------------------------------
# YAML as users write it: the YAML 1.2 core schema (1e-3 is a number, 010 is ten, `no` is a string) and
# duplicate keys refused.  PyYAML's safe_load follows YAML 1.1, where 1e-3 is the string "1e-3".

class _Loader(yaml.SafeLoader):
    yaml_implicit_resolvers = {k: [r for r in v if r[0] not in (
        "tag:yaml.org,2002:float", "tag:yaml.org,2002:int", "tag:yaml.org,2002:bool")]
        for k, v in yaml.SafeLoader.yaml_implicit_resolvers.items()}

    def construct_mapping(self, node, deep=False):
        seen = {}
        for key_node, _ in node.value:
            if isinstance(key_node, yaml.ScalarNode) and key_node.tag != "tag:yaml.org,2002:merge":
                key = (key_node.tag, key_node.value)
                if key in seen:
                    raise _DuplicateKey(key_node.value, seen[key], key_node.start_mark.line + 1)
                seen[key] = key_node.start_mark.line + 1
        return super().construct_mapping(node, deep=deep)


class _DuplicateKey(yaml.YAMLError):
    def __init__(self, key: str, first: int, second: int):
        super().__init__(f"{_key(key)}: duplicate key (lines {first} and {second})")


_Loader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|True|TRUE|false|False|FALSE)$"),
                              list("tTfF"))
_Loader.add_implicit_resolver("tag:yaml.org,2002:int", re.compile(r"^(?:[-+]?[0-9]+|0o[0-7]+|0x[0-9a-fA-F]+)$"),
                              list("-+0123456789"))
_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^(?:[-+]?(?:\.[0-9]+|[0-9]+(?:\.[0-9]*)?)(?:[eE][-+]?[0-9]+)?"
               r"|[-+]?\.(?:inf|Inf|INF)|\.(?:nan|NaN|NAN))$"), list("-+0123456789."))


def _int(loader, node):
    text = loader.construct_scalar(node)
    if text.startswith(("0o", "0x")):
        return int(text[2:], 8 if text[1] == "o" else 16)
    return int(text)


def _float(loader, node):
    text = loader.construct_scalar(node).lower()
    if text.endswith("inf"):
        return -math.inf if text.startswith("-") else math.inf
    return math.nan if text == ".nan" else float(text)


_Loader.add_constructor("tag:yaml.org,2002:int", _int)
_Loader.add_constructor("tag:yaml.org,2002:float", _float)


def parse_yaml(text: str, where: str):
    """The YAML value of ``text`` (1.2 core schema, duplicate keys refused); ScenarioError if it is not YAML."""
    try:
        return _bounded_copy(yaml.load(text, Loader=_Loader), [MAX_NODES], where)
    except _DuplicateKey as exc:
        raise ScenarioError(f"{where}: {exc}") from None
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{where}: not valid YAML: {' '.join(str(exc).split())}") from None
    except ScenarioError:
        raise
    except RecursionError:
        raise ScenarioError(f"{where}: a value refers to itself or is nested too deeply") from None
    except (ValueError, OverflowError) as exc:
        raise ScenarioError(f"{where}: not valid YAML: {' '.join(str(exc).split()) or type(exc).__name__}") from None


def _bounded_copy(x, budget: list, where: str):
    """A plain copy of a parsed document (aliases expanded), refused past ``budget`` values."""
    budget[0] -= 1
    if budget[0] < 0:
        raise ScenarioError(f"{where}: more than {MAX_NODES} values once its aliases are expanded")
    if isinstance(x, dict):
        return {k: _bounded_copy(v, budget, where) for k, v in x.items()}
    if isinstance(x, list):
        return [_bounded_copy(v, budget, where) for v in x]
    return x


def read_text_file(path, what: str, max_bytes: int) -> str:
    """The UTF-8 text of a user's YAML file (a scenario, a sweep or tuning spec), or a one-line
    ScenarioError naming it: missing, a folder, unreadable, over ``max_bytes``, not UTF-8."""
    path = Path(path)
    try:
        if path.is_dir():
            raise ScenarioError(f"{path}: is a folder, not a {what} file")
        if not path.exists():
            raise ScenarioError(f"{path}: no such file")
        data = path.read_bytes()
    except OSError as exc:
        raise ScenarioError(f"{path}: cannot read: {exc.strerror or exc}") from None
    if len(data) > max_bytes:
        raise ScenarioError(f"{path}: {len(data)} bytes: too large for a {what} (at most {max_bytes})")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError(f"{path}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset {exc.start})") from None


def _read(path: Path) -> str:
    """The text of a scenario file, or a one-line ScenarioError (missing, a folder, not UTF-8, empty)."""
    text = read_text_file(path, "scenario", MAX_FILE_BYTES)
    if not text.strip():
        raise ScenarioError(f"{path}: empty file (a scenario needs at least `base: paper` or a name)")
    return text


# ---------------------------------------------------------------------------------------------------------
# Names and paths

def known_scenarios() -> list[str]:
    """The names of the scenarios that ship with the package."""
    return sorted(p.stem for p in SCENARIO_DIR.glob("*.yaml"))


def is_path(name_or_path: str) -> bool:
    """A scenario argument is a path when it has a path separator or ends in .yaml/.yml, else a name."""
    return "/" in name_or_path or "\\" in name_or_path or name_or_path.endswith((".yaml", ".yml"))


def resolve(name_or_path: str, relative_to: Path | None = None) -> Path:
    """The file of a scenario: a path (see ``is_path``; relative ones to ``relative_to``) or a package name."""
    if is_path(name_or_path):
        p = Path(name_or_path).expanduser()
        return p if relative_to is None or p.is_absolute() else relative_to / p
    if name_or_path not in known_scenarios():
        raise ScenarioError(f"{name_or_path}: no such scenario (known: {', '.join(known_scenarios())}; "
                            "a file needs a / or a .yaml ending)")
    return SCENARIO_DIR / f"{name_or_path}.yaml"


# ---------------------------------------------------------------------------------------------------------
# Layers: base files, the file itself, overrides; each leaf remembers who gave it (for the messages)

_show = reprlib.Repr()
_show.maxstring, _show.maxother, _show.maxlist, _show.maxdict, _show.maxlevel = 60, 60, 8, 4, 3


def _fmt(value) -> str:
    return " ".join(_show.repr(value).split())


def _key(key) -> str:
    """A key as a message shows it: dotted names plain, anything else quoted on one line."""
    return key if isinstance(key, str) and re.fullmatch(r"[\w.\[\]]{1,200}", key, re.ASCII) else _fmt(key)


def _merge(dst: dict, src: dict, origin: dict, where: str, prefix: str = "") -> None:
    for key, value in src.items():
        full = f"{prefix}{key}"
        if isinstance(value, dict) and isinstance(dst.get(key), dict):
            _merge(dst[key], value, origin, where, full + ".")
        else:
            dst[key] = value
            for k in [k for k in origin if k == full or k.startswith(full + ".")]:
                del origin[k]
            origin[full] = where


def _layers(path: Path, seen: tuple = ()) -> tuple[dict, dict]:
    """The merged raw mapping of ``path`` and its bases, and the file each leaf came from."""
    try:
        real = path.resolve()
    except (OSError, RuntimeError) as exc:
        raise ScenarioError(f"{path}: cannot read: {exc}") from None
    if len(seen) >= MAX_BASE_DEPTH or real in seen:
        raise ScenarioError(f"{path}: base = {path.stem!r}: the chain of bases loops or is deeper than "
                            f"{MAX_BASE_DEPTH}")
    return _layered(parse_yaml(_read(path), str(path)), str(path), path.parent, seen + (real,))


def _layered(raw, where: str, folder: Path | None, seen: tuple = ()) -> tuple[dict, dict]:
    """``raw`` merged over its ``base`` (a name, or a path relative to ``folder``), with the leaves' origins."""
    if raw is None:
        raise ScenarioError(f"{where}: empty (a scenario needs at least `base: paper` or a name)")
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where}: <top> = {_fmt(raw)}: must be a mapping of keys to values")
    merged, origin = {}, {}
    if "base" in raw:
        raw = dict(raw)
        base = raw.pop("base")
        if not isinstance(base, str) or not base:
            raise ScenarioError(f"{where}: base = {_fmt(base)}: must be a scenario name or a path")
        try:
            base_path = resolve(base, relative_to=folder)
        except ScenarioError as exc:
            raise ScenarioError(f"{where}: base = {base!r}: {str(exc).split(': ', 1)[1]}") from None
        merged, origin = _layers(base_path, seen)
    _merge(merged, raw, origin, where)
    return merged, origin


def _set_dotted(raw: dict, key, value, where: str, origin: dict) -> None:
    if not isinstance(key, str) or not key or any(not part for part in key.split(".")):
        raise ScenarioError(f"{where}: {_key(key)}: must be a dotted key like sliding_mode.Lambda")
    schema, node, parts = Scenario, raw, key.split(".")
    for i, part in enumerate(parts):
        hints = typing.get_type_hints(schema) if dataclasses.is_dataclass(schema) else {}
        if part not in hints:
            known = ", ".join(hints) if hints else "none: it is not a group"
            raise ScenarioError(f"{where}: {_key(key)} = {_fmt(value)}: unknown key {_key('.'.join(parts[:i + 1]))} "
                                f"(known: {known})")
        schema = hints[part]
        if i < len(parts) - 1:
            if not isinstance(node.get(part), dict):
                node[part] = {}
            node = node[part]
    _merge(node, {parts[-1]: value}, origin, where, "".join(p + "." for p in parts[:-1]))


# ---------------------------------------------------------------------------------------------------------
# Types: the raw mapping into the dataclasses, every key known, every value of its type

def _origin_of(origin: dict, key: str, default: str) -> str:
    key = key.split("[")[0]
    while key:
        if key in origin:
            return origin[key]
        key = key.rpartition(".")[0]
    return default


def _build(raw, schema, prefix: str, where):
    hints = typing.get_type_hints(schema)
    if not isinstance(raw, dict):
        raise ScenarioError(f"{where(prefix)}: {prefix.rstrip('.') or '<top>'} = {_fmt(raw)}: must be a mapping")
    obj = schema()
    for key, value in raw.items():
        full = f"{prefix}{key}"
        if not isinstance(key, str) or key not in hints:
            raise ScenarioError(f"{where(full)}: {_key(full if isinstance(key, str) else key)} = {_fmt(value)}: "
                                f"unknown key (known: {', '.join(hints)})")
        setattr(obj, key, _typed(value, hints[key], full, where))
    return obj


def _number(value, kind, key, where):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or (kind is int and isinstance(value, float)):
        raise ScenarioError(f"{where(key)}: {key} = {_fmt(value)}: must be {'an integer' if kind is int else 'a number'}")
    if kind is float:
        try:
            value = float(value)
        except OverflowError:
            raise ScenarioError(f"{where(key)}: {key} = {_fmt(value)}: must be a finite number") from None
    if isinstance(value, float) and not math.isfinite(value):
        raise ScenarioError(f"{where(key)}: {key} = {_fmt(value)}: must be a finite number")
    return value


def _typed(value, kind, key, where):
    if dataclasses.is_dataclass(kind):
        return _build(value, kind, key + ".", where)
    if typing.get_origin(kind) is list:
        (item,) = typing.get_args(kind)
        if not isinstance(value, list):
            raise ScenarioError(f"{where(key)}: {key} = {_fmt(value)}: must be a list of numbers")
        return [_number(x, item, f"{key}[{i}]", where) for i, x in enumerate(value)]
    if kind in (int, float):
        return _number(value, kind, key, where)
    if kind is bool and not isinstance(value, bool):
        raise ScenarioError(f"{where(key)}: {key} = {_fmt(value)}: must be true or false")
    if kind is str and not isinstance(value, str):
        raise ScenarioError(f"{where(key)}: {key} = {_fmt(value)}: must be a string")
    return value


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
    for key in ("selection", "task_selection"):
        sel = getattr(s.force, key)
        if len(sel) != 6 or any(x not in (0.0, 1.0) for x in sel):
            bad(f"force.{key}", sel, "must be six entries of 0 or 1")
    L = s.sliding_mode.levers
    if len(L) != 2 or not all(1e-3 <= x <= 100.0 for x in L):
        bad("sliding_mode.levers", L, "must be two lengths in [0.001, 100] m (theta_x, theta_a)")
    if s.place.enabled:
        _check_place(s, bad)
    for key in ("q_init", "q_end"):
        q = getattr(s.trajectory, key)
        if len(q) != 6:
            bad(f"trajectory.{key}", q, "must have 6 entries")
        for i, x in enumerate(q):
            if not Q_LOWER[i] - 1e-12 <= x <= Q_UPPER[i] + 1e-12:
                bad(f"trajectory.{key}[{i}]", x, f"{JOINT_NAMES[i]} must be in Table 1's range "
                    f"[{Q_LOWER[i]:.6g}, {Q_UPPER[i]:.6g}]")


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


# ---------------------------------------------------------------------------------------------------------
# Entry points

def scenario_from_raw(raw: dict, origin: dict | None = None, where: str = "<scenario>",
                      overrides=None, override_label: str = "overrides") -> Scenario:
    """A validated Scenario from a raw mapping, with ``overrides`` (dotted key -> value) applied on top.

    ``overrides`` is a mapping or a list of (dotted key, value, label) triples; a label names the source
    of the value in messages (``--set``, ``--duration``).
    """
    origin = dict(origin or {})
    try:
        raw = _deepcopy(raw)
    except RecursionError:
        raise ScenarioError(f"{where}: a value refers to itself or is nested too deeply") from None
    for key, value, lab in _override_items(overrides, override_label):
        _set_dotted(raw, key, value, lab, origin)

    def label(key):
        return _origin_of(origin, key, where)
    try:
        scenario = _build(raw, Scenario, "", label)
    except RecursionError:
        raise ScenarioError(f"{where}: a value refers to itself or is nested too deeply") from None
    validate(scenario, label)
    return scenario


def _override_items(overrides, label: str) -> list[tuple]:
    """(key, value, label) triples from a mapping or a list of pairs/triples."""
    if overrides is None:
        return []
    if isinstance(overrides, dict):
        return [(k, v, label) for k, v in overrides.items()]
    if isinstance(overrides, (list, tuple)) and all(isinstance(i, (list, tuple)) and len(i) in (2, 3)
                                                      for i in overrides):
        return [(i[0], i[1], i[2] if len(i) == 3 else label) for i in overrides]
    raise ScenarioError(f"{label}: {_fmt(overrides)}: must map dotted keys to values")


def _deepcopy(x):
    if isinstance(x, dict):
        return {k: _deepcopy(v) for k, v in x.items()}
    if isinstance(x, list):
        return [_deepcopy(v) for v in x]
    return x


def load_scenario(name_or_path: str, overrides=None) -> Scenario:
    """Loads, layers and validates a scenario.

    Args:
        name_or_path: a package scenario name (``paper``) or a path (it has a ``/`` or ends in .yaml/.yml).
        overrides: dotted key -> value applied last, e.g. ``{"sliding_mode.Lambda": 40, "seed": 3}``
            (or a list of (key, value, label) triples).
    Returns:
        The Scenario.  Raises ScenarioError (one line: where, key, value, why) on any bad input.
    """
    if not isinstance(name_or_path, (str, Path)):
        raise ScenarioError(f"{_fmt(name_or_path)}: must be a scenario name or a path")
    path = name_or_path if isinstance(name_or_path, Path) else resolve(name_or_path)
    try:
        raw, origin = _layers(path)
    except RecursionError:
        raise ScenarioError(f"{path}: a value refers to itself or is nested too deeply") from None
    return scenario_from_raw(raw, origin, str(path), overrides)


def loads_scenario(text: str, where: str = "<string>", overrides=None) -> Scenario:
    """A scenario from YAML text (a ``base`` path is taken relative to the working folder)."""
    try:
        merged, origin = _layered(parse_yaml(text, where), where, None)
    except RecursionError:
        raise ScenarioError(f"{where}: a value refers to itself or is nested too deeply") from None
    return scenario_from_raw(merged, origin, where, overrides)


def parse_set(text: str) -> tuple[str, object]:
    """``dotted.key=value`` of ``--set`` as (key, value), the value parsed as YAML."""
    key, eq, value = text.partition("=")
    if not eq or not key.strip():
        raise ScenarioError(f"--set {text!r}: must be dotted.key=value, e.g. --set sliding_mode.Lambda=40")
    return key.strip(), parse_yaml(value, f"--set {key.strip()}") if value.strip() else ""


def dump_scenario(s: Scenario) -> str:
    """The scenario as YAML with every field (what a report records as having run)."""
    return yaml_dump_typed(s)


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
