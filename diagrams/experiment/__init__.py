"""The experiment: scenarios, simulation, metrics, the report, playback and the benchmark.

Builds diagrams through ``heavyarm.diagrams.recipe``; the CLI builds on it.
"""
