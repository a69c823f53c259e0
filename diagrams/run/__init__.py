"""One run and its numbers: ``simulate`` / ``simulate_many`` build the recipe for a scenario and run it under
the divergence watch, into a ``RunResult`` with its ``metrics`` (and the contact task's ``contact_metrics``).
Imports the scenario, the recipe and ``heavyarm.systems``; never the reports or studies built on it.
"""
