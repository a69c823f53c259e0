"""Plant construction, diagram wiring, scenarios, simulation, metrics, reports and the CLI.

``from diagrams import load_scenario, simulate``: a scenario object in, a RunResult out.
"""
from diagrams.scenario import Scenario, ScenarioError, load_scenario  # noqa: F401
from diagrams.simulation import RunResult, simulate  # noqa: F401
