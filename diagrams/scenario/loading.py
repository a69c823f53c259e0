"""Loading a scenario: a file with its ``base`` layers, then dotted-key overrides (``--set``,
``load_scenario(..., overrides=...)``) on top, typed into the schema and validated; and writing it back
(``dump_scenario``)."""

import dataclasses
import math
import typing
from pathlib import Path

from pydrake.common.yaml import yaml_dump_typed

from heavyarm.diagrams.scenario.bounds import validate
from heavyarm.diagrams.scenario.files import _read, parse_yaml, resolve
from heavyarm.diagrams.scenario.schema import Scenario, ScenarioError, _fmt, _key

MAX_BASE_DEPTH = 8              # base: chains longer than this are refused (and catch cycles early)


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
