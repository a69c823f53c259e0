"""The figure-5 recipe, the experiment's rooms and the command line.

``from heavyarm.diagrams import load_scenario, simulate``: a scenario in, a ``RunResult`` out.
Rooms, imports pointing down only (import-linter checks it, ``pyproject.toml``): ``cli`` -> ``studies`` ->
``report`` -> ``run`` -> ``scenario`` -> ``recipe`` -> ``heavyarm.systems``; ``output`` is below every writer.
docs/architecture.md draws them.
The names below are imported on first use, so that ``heavyarm --help`` (and a Ctrl-C during start-up)
does not wait for Drake to load.
"""
import importlib

_NAMES = {
    "RunResult": "heavyarm.diagrams.run.result",
    "Scenario": "heavyarm.diagrams.scenario",
    "ScenarioError": "heavyarm.diagrams.scenario",
    "load_scenario": "heavyarm.diagrams.scenario",
    "simulate": "heavyarm.diagrams.run.simulation",
    "CONTROLLERS": "heavyarm.diagrams.recipe.figure5",
    "build": "heavyarm.diagrams.recipe.figure5",
}
__all__ = sorted(_NAMES)


def __getattr__(name):
    """The public names of the package, imported from their modules when first asked for."""
    if name not in _NAMES:
        raise AttributeError(f"module 'heavyarm.diagrams' has no attribute {name!r}")
    value = getattr(importlib.import_module(_NAMES[name]), name)
    globals()[name] = value
    return value
