"""Scenario input as users write it: YAML numbers, duplicate keys, bad files, layers, overrides, bounds.

The property tests mutate a valid scenario at random and require that loading either gives a scenario
that validates or raises ScenarioError with a one-line message, never any other exception.
"""
import dataclasses
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from heavyarm.diagrams.scenario import bounds, files, loading
from heavyarm.diagrams.scenario import (BOUNDS, SCENARIO_DIR, Scenario, ScenarioError, check_memory, dump_scenario, load_scenario, loads_scenario, parse_set)
from heavyarm.diagrams.scenario.files import parse_yaml

PAPER = load_scenario("paper")


def flat(s: Scenario) -> dict:
    return dict(bounds._walk(s))


# ---------------------------------------------------------------------------------------------------------
# YAML as users write it

@pytest.mark.parametrize("text,value", [
    ("1e-3", 1e-3), ("1.0e9", 1e9), ("-1e-3", -1e-3), ("1E5", 1e5), ("+2.5e+2", 250.0), (".5", 0.5),
    ("3", 3), ("010", 10), ("0x10", 16), ("0o17", 15), ("1.", 1.0),
    ("true", True), ("false", False), ("no", "no"), ("on", "on"), ("1_000", "1_000"), ("1:30", "1:30"),
])
def test_numbers_and_words_as_users_mean_them(text, value):
    got = parse_yaml(f"k: {text}\n", "t")["k"]
    assert got == value and type(got) is type(value)


def test_nan_and_inf_parse_and_are_refused_by_the_scenario():
    assert math.isnan(parse_yaml("k: .nan", "t")["k"]) and parse_yaml("k: -.inf", "t")["k"] == -math.inf
    with pytest.raises(ScenarioError, match=r"^<string>: impedance.K_d = nan: must be a finite number$"):
        loads_scenario("base: paper\nimpedance: {K_d: .nan}\n")


def test_exponent_numbers_load_into_the_scenario():
    s = loads_scenario("base: paper\ntime_step: 5e-4\nsliding_mode: {Lambda: 4.0e1}\n")
    assert s.time_step == 5e-4 and s.sliding_mode.Lambda == 40.0


@pytest.mark.parametrize("text,needle", [
    ("base: paper\nduration: 1\nduration: 2\n", "duration: duplicate key (lines 2 and 3)"),
    ("base: paper\nsliding_mode:\n  laws:\n    mu: 0.1\n    mu: 0.2\n", "mu: duplicate key (lines 4 and 5)"),
])
def test_duplicate_keys_are_an_error_naming_the_key(text, needle):
    with pytest.raises(ScenarioError) as e:
        loads_scenario(text)
    assert str(e.value) == f"<string>: {needle}"


def test_bad_files_give_one_line(tmp_path):
    cases = {"latin1.yaml": b"name: caf\xe9\n", "empty.yaml": b"", "blank.yaml": b"\n  \n", "big.yaml": b"#" * 1_000_001}
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
    (tmp_path / "folder.yaml").mkdir()
    expect = {"latin1.yaml": "not UTF-8 text (byte 0xe9 at offset 9)", "empty.yaml": "empty file",
              "blank.yaml": "empty file", "big.yaml": "too large", "folder.yaml": "is a folder",
              "missing.yaml": "no such file"}
    for name, why in expect.items():
        with pytest.raises(ScenarioError) as e:
            load_scenario(str(tmp_path / name))
        msg = str(e.value)
        assert msg.startswith(str(tmp_path / name) + ": ") and why in msg and "\n" not in msg, msg


def test_aliases_that_loop_or_explode_are_refused_quickly():
    import time
    laughs = "a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + "".join(
        f"{chr(98 + i)}: &{chr(98 + i)} [{', '.join(['*' + chr(97 + i)] * 9)}]\n" for i in range(9))
    start = time.perf_counter()
    for text, why in [("base: paper\nsliding_mode: &x {laws: *x}\n", "refers to itself"),
                      ("base: paper\nforce: &x {selection: [*x]}\n", "refers to itself"),
                      (laughs, "more than 100000 values once its aliases are expanded"),
                      ("duration: " + "[" * 5000, "nested too deeply")]:
        with pytest.raises(ScenarioError, match=why):
            loads_scenario(text)
    assert time.perf_counter() - start < 5
    s = loads_scenario("base: paper\nsliding_mode:\n  laws: &l {mu: 0.02, eps: 30.0}\n")   # an anchor is fine
    assert s.sliding_mode.laws.mu == 0.02


def test_overrides_of_the_wrong_shape_are_a_scenario_error():
    for bad in ("seed=1", 5, [("seed",)], [1, 2]):
        with pytest.raises(ScenarioError, match="must map dotted keys to values"):
            load_scenario("paper", overrides=bad)
    from pathlib import Path
    assert load_scenario(Path(SCENARIO_DIR / "paper_tuned.yaml")).name == "paper_tuned"


def test_a_name_is_a_package_scenario_and_a_path_needs_a_separator_or_suffix(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "paper").write_text("not: [valid")      # a stray file must not shadow the scenario
    assert load_scenario("paper") == PAPER
    assert files.is_path("./paper") and files.is_path("x.yml") and files.is_path("a/b") and not files.is_path("paper")
    with pytest.raises(ScenarioError, match=r"^\./paper|^paper: not valid YAML"):
        load_scenario("./paper")
    with pytest.raises(ScenarioError, match="no such scenario"):
        load_scenario("..")


# ---------------------------------------------------------------------------------------------------------
# Layers and overrides

VARIANTS = {   # the keys each variant changes against its base (besides name and description)
    "paper_tuned": {"sliding_mode.Lambda"},
    "paper_cubic": {"duration", "trajectory.kind"},
    "paper_si": {"trajectory.plan_duration", "disturbance.sign_form", "sliding_mode.units", "force.mixing",
                 "force.sensor_filter", "reference_timing", "sliding_mode.rotation", "force.engage"},
    "paper_always_force": {"force.engage"},
    "paper_si_literal": {"impedance.M_d", "impedance.B_d", "impedance.K_d"},
}
BASES = {"paper_si_literal": "paper_si"}


@pytest.mark.parametrize("name", sorted(VARIANTS))
def test_variants_are_overrides_of_paper(name):
    raw = yaml.safe_load((SCENARIO_DIR / f"{name}.yaml").read_text())
    base = load_scenario(BASES.get(name, "paper"))
    assert raw["base"] == BASES.get(name, "paper")
    leaves = {k for k, _ in bounds._walk(load_scenario(name))}
    written = set()

    def collect(d, prefix=""):
        for k, v in d.items():
            (collect(v, f"{prefix}{k}.") if isinstance(v, dict) else written.add(f"{prefix}{k}"))
    collect(raw)
    assert written - {"base", "name", "description"} == VARIANTS[name] and written <= leaves | {"base"}
    a, b = flat(base), flat(load_scenario(name))
    assert {k for k in a if a[k] != b[k]} == VARIANTS[name] | {"name", "description"}
    assert PAPER.description not in b["description"]                 # no drifting copy of paper's text
    assert "quintic joint plan from q_init" not in load_scenario("paper_cubic").description


def test_overrides_in_python_and_their_errors():
    s = load_scenario("paper", overrides={"sliding_mode.Lambda": 40, "seed": 3})
    assert s.sliding_mode.Lambda == 40.0 and isinstance(s.sliding_mode.Lambda, float) and s.seed == 3
    assert dataclasses.replace(s, seed=0, name="paper_tuned", description="") == dataclasses.replace(
        load_scenario("paper_tuned"), description="")
    s = load_scenario("paper", overrides={"sliding_mode.laws": {"mu": 0.02}})   # a group merges, keeps the rest
    assert s.sliding_mode.laws.mu == 0.02 and s.sliding_mode.laws.eps == PAPER.sliding_mode.laws.eps
    for key, needle in [("sliding_mode.Lamda", "unknown key sliding_mode.Lamda"), ("nope", "unknown key nope"),
                        ("duration.x", "unknown key duration.x"), ("a..b", "must be a dotted key")]:
        with pytest.raises(ScenarioError) as e:
            load_scenario("paper", overrides={key: 1})
        assert str(e.value).startswith("overrides: ") and needle in str(e.value)
    with pytest.raises(ScenarioError, match=r"^--set: sliding_mode.laws.mu = 2.0: must be in \(0, 1\)$"):
        load_scenario("paper_tuned", overrides=[("sliding_mode.laws.mu", 2, "--set")])


def test_a_bad_value_names_the_layer_that_gave_it(tmp_path):
    f = tmp_path / "mine.yaml"
    f.write_text("base: paper\nname: mine\nimpedance: {K_d: -1}\n")
    with pytest.raises(ScenarioError, match=rf"^{f}: impedance.K_d = -1.0: must be in \(0, 1e\+10\] N/m$"):
        load_scenario(str(f))
    f.write_text(f"base: {SCENARIO_DIR / 'paper_tuned.yaml'}\nname: mine\n")
    assert load_scenario(str(f)).sliding_mode.Lambda == 40.0                # a base may be a path
    f.write_text("base: mine.yaml\n")
    with pytest.raises(ScenarioError, match="loops"):
        load_scenario(str(f))


def test_set_values_are_yaml():
    assert parse_set("sliding_mode.Lambda=4e1") == ("sliding_mode.Lambda", 40.0)
    assert parse_set("force.selection=[0, 0, 1, 1, 1, 0]") == ("force.selection", [0, 0, 1, 1, 1, 0])
    assert parse_set("trajectory.kind=cubic") == ("trajectory.kind", "cubic")
    with pytest.raises(ScenarioError, match="must be dotted.key=value"):
        parse_set("seed")


def test_dump_reloads_as_the_same_scenario():
    for name in ("paper", "paper_tuned", "paper_cubic", "paper_si_literal"):
        s = load_scenario(name, overrides={"duration": 0.3, "time_step": 1e-5})
        assert loads_scenario(dump_scenario(s)) == s


# ---------------------------------------------------------------------------------------------------------
# Bounds

NUMBERS = sorted(k for k, v in bounds._walk(Scenario()) if isinstance(v, (int, float)) and not isinstance(v, bool))


def test_every_number_has_a_stated_range():
    assert set(NUMBERS) == set(BOUNDS), "a numeric scenario field without a range, or a range without a field"


@pytest.mark.parametrize("key", NUMBERS)
def test_each_range_is_enforced_at_both_ends(key):
    lo, hi, lo_in, hi_in, _ = BOUNDS[key]
    as_int = isinstance(flat(PAPER)[key], int)
    for bad in (hi * 10 + 1, -abs(hi) - 1) + (() if lo_in else (lo,)) + (() if hi_in else (hi,)):
        with pytest.raises(ScenarioError) as e:
            load_scenario("paper", overrides={key: int(bad) if as_int else float(bad)})
        assert str(e.value).startswith(f"overrides: {key} = ") and "must be in" in str(e.value)
    if not as_int:
        with pytest.raises(ScenarioError, match="finite"):
            load_scenario("paper", overrides={key: math.inf})


@pytest.mark.parametrize("name", ["", ".", "..", "../urdf", "a/b", "a b", "x\\y", "ü"])
def test_name_must_be_a_slug(name):
    with pytest.raises(ScenarioError, match=r"^overrides: name = .*: must be a file-name slug"):
        load_scenario("paper", overrides={"name": name})


def test_memory_estimate_refuses_what_does_not_fit():
    big = load_scenario("paper", overrides={"duration": 3600, "time_step": 1e-5})
    with pytest.raises(ScenarioError) as e:
        check_memory(big, 5, "paper.yaml", available=16 * 10**9)
    msg = str(e.value)
    assert "duration = 3600 s at time_step = 1e-05 s" in msg and f"({bounds.LOGGED_SIGNALS} signals x 8 bytes x 5 runs" in msg
    assert f"{bounds.log_estimate(big, 5)[1] / 1e9:.3g} GB" in msg
    check_memory(PAPER, 5, "paper.yaml", available=16 * 10**9)   # the paper fits in a laptop


def test_the_signal_count_bounds_what_a_run_logs():
    from heavyarm.diagrams.run.simulation import simulate
    from heavyarm.diagrams.recipe.figure5 import CONTROLLERS
    for c in CONTROLLERS:
        r = simulate(PAPER, c, duration=0.004)
        assert 1 + sum(v.shape[1] for v in r.signals.values()) <= bounds.LOGGED_SIGNALS, c


# ---------------------------------------------------------------------------------------------------------
# Properties: random mutations of a valid scenario load or fail with one line, never anything else

VALID = parse_yaml(dump_scenario(PAPER), "dump")


def _leaves(d, prefix=()):
    for k, v in d.items():
        yield from _leaves(v, prefix + (k,)) if isinstance(v, dict) else [prefix + (k,)]


LEAVES = list(_leaves(VALID)) + [("trajectory",), ("sliding_mode", "laws"), ("force",)]
KEYS = st.one_of(st.sampled_from(LEAVES),
                 st.tuples(st.sampled_from([(), ("sliding_mode",), ("disturbance",)]),
                           st.text(min_size=0, max_size=8)).map(lambda t: t[0] + (t[1],)))
TEXT = st.text(alphabet=st.characters(blacklist_categories=("Cs",)), max_size=30)
SCALARS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30),
    st.sampled_from([0, -1, 1e-300, 1e300, 2**32, 2**63, -0.0, 0.5, 1.8e-3, 3600.0]),
    TEXT, st.booleans(), st.none())
VALUES = st.one_of(SCALARS, st.lists(SCALARS, max_size=8), st.dictionaries(TEXT, SCALARS, max_size=3))


def _mutate(raw, path, value):
    node = raw
    for k in path[:-1]:
        if not isinstance(node.get(k), dict):
            node[k] = {}
        node = node[k]
    if value is _DELETE:
        node.pop(path[-1], None)
    else:
        node[path[-1]] = value


_DELETE = object()


def _check_outcome(load):
    try:
        s = load()
    except ScenarioError as exc:
        msg = str(exc)
        assert msg and "\n" not in msg and len(msg) < 1000, msg
        return None
    bounds.validate(s)   # a scenario that loads validates, and reloads as itself from its dump
    assert loads_scenario(dump_scenario(s)) == s
    return s


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(st.lists(st.tuples(KEYS, st.one_of(VALUES, st.just(_DELETE))), min_size=1, max_size=4))
def test_mutated_yaml_loads_or_fails_in_one_line(mutations):
    raw = loading._deepcopy(VALID)
    for path, value in mutations:
        _mutate(raw, path, value)
    text = yaml.safe_dump(raw, allow_unicode=True)
    _check_outcome(lambda: loads_scenario(text))


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(st.one_of(KEYS.map(".".join), TEXT), VALUES), min_size=1, max_size=3))
def test_random_overrides_load_or_fail_in_one_line(overrides):
    _check_outcome(lambda: load_scenario("paper", overrides=overrides))


@settings(max_examples=200, deadline=None)
@given(st.integers(0, len(dump_scenario(PAPER))), st.integers(0, 20), TEXT)
def test_edited_text_loads_or_fails_in_one_line(at, cut, insert):
    text = dump_scenario(PAPER)
    _check_outcome(lambda: loads_scenario(text[:at] + insert + text[at + cut:]))
