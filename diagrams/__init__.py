"""Plant construction, diagram wiring, scenarios, simulation, metrics, reports and the CLI."""
