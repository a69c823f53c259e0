"""The scenario: the typed, layered description of one experiment (``schema``), read from YAML files
(``files``, ``scenarios/*.yaml``), layered with ``base`` and ``--set`` overrides (``loading``) and checked
against stated ranges (``bounds``).  Imports only the recipe (each block's config lives beside its block)
and ``heavyarm.systems``; everything that runs or reports builds on it.
"""
from heavyarm.diagrams.scenario.bounds import check_memory, log_estimate, validate  # noqa: F401
from heavyarm.diagrams.scenario.files import SCENARIO_DIR, is_path, known_scenarios, resolve  # noqa: F401
from heavyarm.diagrams.scenario.loading import (dump_scenario, load_scenario, loads_scenario, parse_set,  # noqa: F401
                                                scenario_from_raw)
from heavyarm.diagrams.scenario.schema import BOUNDS, CHOICES, Scenario, ScenarioError  # noqa: F401
