"""Scenario files as users write them: YAML 1.2 read safely (duplicate keys refused, aliases bounded),
the size of a file bounded, and a scenario named or given as a path resolved to its file."""

import math
import re
from pathlib import Path

import yaml

from heavyarm.diagrams.scenario.schema import ScenarioError, _key


SCENARIO_DIR = Path(__file__).resolve().parent / "scenarios"
MAX_FILE_BYTES = 1_000_000      # a scenario is a few kB; anything this large is not one
MAX_NODES = 100_000             # values in one YAML document once its aliases are expanded (a scenario has ~60)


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
