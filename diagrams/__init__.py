"""The figure-5 recipe, the experiment and the command line.

``from heavyarm.diagrams import load_scenario, simulate``: a scenario in, a ``RunResult`` out.
Rooms, imports pointing down only: ``cli`` -> ``experiment`` -> ``recipe`` -> ``heavyarm.systems``.
The names below are imported on first use, so that ``heavyarm --help`` (and a Ctrl-C during start-up)
does not wait for Drake to load.
"""
import importlib

_NAMES = {
    "RunResult": "heavyarm.diagrams.experiment.result",
    "Scenario": "heavyarm.diagrams.experiment.scenario",
    "ScenarioError": "heavyarm.diagrams.experiment.scenario",
    "load_scenario": "heavyarm.diagrams.experiment.scenario",
    "simulate": "heavyarm.diagrams.experiment.simulation",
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
