"""A run leaves nothing of its diagram behind (``figure5.Station.release``, ``sensors.weakly``).

pydrake 1.51 keeps a diagram that holds a Python system alive for good (a cycle through C++ that the
garbage collector cannot see): before the release, every 10 s run of ``paper`` left its whole diagram
and 5 MB behind, and a sweep of thousands of runs in one worker grew by gigabytes."""
import collections
import dataclasses
import gc

import pytest
from pydrake.systems.framework import Diagram, LeafSystem

from heavyarm.diagrams.run.simulation import simulate
from heavyarm.diagrams.scenario import load_scenario


def _alive() -> collections.Counter:
    """The systems and diagrams alive in this process, by type."""
    gc.collect()
    return collections.Counter(type(o).__name__ for o in gc.get_objects() if isinstance(o, (LeafSystem, Diagram)))


@pytest.mark.parametrize("name, controllers", [
    ("paper", ("ipsmc", "impedance", "computed_torque", "vdc")),     # the position loop, CT's separate sensor
    ("place", ("ipsmc", "computed_torque")),                          # the wrist sensor, contact monitor, supervisor
    ("paper_flexible_compensated", ("power",)),                       # the sag blocks, the inclinometer
    ("paper_hydraulic", ("sign",)),                                   # the valve drives
    ("paper_machine", ("ipsmc",)),                                    # noise, delay, lag: the separate blocks
])
def test_a_run_leaves_no_system_of_its_diagram_alive(name, controllers):
    """The second round of runs of each controller leaves exactly as many systems alive as the first
    left (the first fills the process's caches); a system whose C++ callback refers back to it, or a
    run that does not release its station, leaves one diagram more per run."""
    s = dataclasses.replace(load_scenario(name), duration=0.03)
    for c in controllers:
        simulate(s, c)
    before = _alive()
    for _ in range(2):
        for c in controllers:
            simulate(s, c)
    after = _alive()
    grew = {k: after[k] - before[k] for k in after if after[k] > before[k]}
    assert not grew, grew
