"""Plant construction, diagram wiring, scenarios, simulation, metrics, reports and the CLI."""

from diagrams.scenario import Scenario, ScenarioError, load_scenario  # noqa: E402,F401


def simulate(scenario, controller="ipsmc", **kwargs):
    """``from diagrams import load_scenario, simulate``: see diagrams.simulate.simulate."""
    from diagrams.simulate import simulate as _simulate
    return _simulate(scenario, controller, **kwargs)
