"""The figure-5 recipe, the experiment and the command line.

``from heavyarm.diagrams import load_scenario, simulate``: a scenario in, a ``RunResult`` out.
Rooms, imports pointing down only: ``cli`` -> ``experiment`` -> ``recipe`` -> ``heavyarm.systems``.
"""
from heavyarm.diagrams.experiment.result import RunResult  # noqa: F401
from heavyarm.diagrams.experiment.scenario import Scenario, ScenarioError, load_scenario  # noqa: F401
from heavyarm.diagrams.experiment.simulation import simulate  # noqa: F401
from heavyarm.diagrams.recipe.figure5 import CONTROLLERS, build  # noqa: F401
