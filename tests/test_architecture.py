"""The house's rules (docs/architecture.md): the import contract of pyproject.toml holds, no module is
over 600 lines, and a comparison report is a pure function of its runs, so moving code between rooms
cannot change one without a test noticing."""
import dataclasses
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from conftest import ROOT

MAX_LINES = 600


def test_the_import_contract_holds():
    """lint-imports (import-linter, the test extra) on pyproject.toml's contracts: the layers, the
    forbidden imports of output and systems, and no circle between the modules of any package."""
    tool = shutil.which("lint-imports", path=str(Path(sys.executable).parent)) or shutil.which("lint-imports")
    if tool is None:
        if os.environ.get("CI") == "true":
            pytest.fail("lint-imports is not installed (pip install -e '.[test]')")
        pytest.skip("lint-imports is not installed (pip install -e '.[test]')")
    p = subprocess.run([tool, "--no-cache"], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stdout + p.stderr
    assert "0 broken" in p.stdout


def test_no_module_is_over_600_lines():
    sizes = {str(p.relative_to(ROOT)): len(p.read_text().splitlines())
             for folder in ("systems", "diagrams") for p in (ROOT / folder).rglob("*.py")}
    assert not {p: n for p, n in sizes.items() if n > MAX_LINES}


def test_every_room_says_what_it_is_for():
    for room in ("scenario", "run", "report", "studies", "cli", "recipe"):
        doc = (ROOT / "diagrams" / room / "__init__.py").read_text()
        assert doc.startswith('"""') and "import" in doc.split('"""')[1].lower(), room


def _without_provenance(text: str) -> str:
    return "\n".join(line for line in text.splitlines() if not line.startswith("Provenance: "))


@pytest.mark.parametrize("name", ["paper", "place"])
def test_a_report_is_its_runs_and_nothing_else(tmp_path, name):
    """Two reports of the same short runs are the same files, byte for byte but the provenance line
    (metrics.json, every series, report.md, the list of figures), and their series are the runs a fresh
    ``simulate`` gives: what ``heavyarm compare`` writes depends on the runs alone."""
    from heavyarm.diagrams import load_scenario, simulate
    from heavyarm.diagrams.report.compare import compare, write_report
    s = load_scenario(name)
    controllers = ("ipsmc", "computed_torque")
    results = compare(s, tmp_path / "a", controllers, duration=0.3)
    short = _short(s)
    write_report(results, short, tmp_path / "b")
    a, b = tmp_path / "a", tmp_path / "b"
    assert (a / "metrics.json").read_bytes() == (b / "metrics.json").read_bytes()
    assert (a / "scenario.yaml").read_bytes() == (b / "scenario.yaml").read_bytes()
    assert _without_provenance((a / "report.md").read_text()) == _without_provenance((b / "report.md").read_text())
    assert sorted(p.name for p in (a / "figures").iterdir()) == sorted(p.name for p in (b / "figures").iterdir())
    for c in controllers:
        fresh = simulate(short, c)
        for folder in (a, b):
            with np.load(folder / f"series_{c}.npz") as data:
                np.testing.assert_array_equal(data["t"], fresh.t)
                for signal, values in fresh.signals.items():
                    np.testing.assert_array_equal(data[signal], values, err_msg=f"{c} {signal}")
        stored = json.loads((a / "metrics.json").read_text())[c]
        assert json.dumps(stored, sort_keys=True) == json.dumps(fresh.metrics.to_dict(), sort_keys=True)


def _short(s):
    return dataclasses.replace(s, duration=0.3)
