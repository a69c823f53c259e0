"""Plant construction, diagram wiring, scenarios, simulation, metrics, reports and the CLI.

``from heavyarm.diagrams import load_scenario, simulate``: a scenario object in, a RunResult out.
"""
from heavyarm.diagrams.experiment.scenario import Scenario, ScenarioError, load_scenario  # noqa: F401
from heavyarm.diagrams.experiment.simulation import RunResult, simulate  # noqa: F401
