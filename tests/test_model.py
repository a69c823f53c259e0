"""The URDF model: generated from Table 1, statics by hand, effort limits, the CLI summary."""
import subprocess
import sys

import numpy as np

from conftest import ROOT
from heavyarm.systems.kinematics import Q_HOME, Q_UPPER

sys.path.insert(0, str(ROOT / "urdf"))
import generate_urdf as gen  # noqa: E402

G = 9.81


def test_committed_urdf_is_the_generator_output():
    assert (ROOT / "urdf" / "heavy_long_arm.urdf").read_text() == gen.main(path=None)


def parts_at(q):
    """(mass, COM in base coordinates) of every moving part at q = home except the telescope strokes,
    from the mass budget (boxes at home), shifted by the telescope extension along +y."""
    d4, d5 = q[3] - Q_HOME[3], q[4] - Q_HOME[4]
    shift = {"boom_stage1": d4, "boom_stage2": d4 + d5, "wrist": d4 + d5}
    out = []
    for name, parts in gen.BODIES.items():
        for _, _, c, m in parts:
            out.append((m, np.array(c) + [0, shift.get(name, 0.0), 0]))
    tool = np.array([2.265, 11.89285 + d4 + d5, 0.0])
    out.append((gen.PAYLOAD_WEIGHT / G, tool + gen.PAYLOAD[2]))
    return out


def by_hand(q):
    """Lift: the whole moving weight.  Luff (axis along base x through y = 0, z = 0): the weight of
    everything beyond the luff joint times its y lever arm."""
    parts = parts_at(q)
    lift = sum(m for m, _ in parts) * G
    beyond_luff = parts[1:]
    luff = sum(m * G * c[1] for m, c in beyond_luff)
    return lift, luff


def test_statics_match_hand_moments(model_plant):
    from heavyarm.diagrams.recipe.arm import full_extension, holding_forces
    plant, ctx = model_plant
    for q in (Q_HOME, full_extension()):
        lift, luff = by_hand(q)
        tau = holding_forces(plant, ctx, q)
        assert abs(tau[0] - lift) < 0.01 * lift
        assert abs(tau[1] - luff) < 0.01 * luff
        assert np.all(np.abs(tau[2:]) < 1e-6 * abs(luff))     # slew, telescopes, wrist unloaded at q2 = pi


def test_effort_limits_exceed_worst_static_load(model_plant):
    from heavyarm.diagrams.recipe.arm import effort_limits, worst_holding_forces
    plant, ctx = model_plant
    worst = worst_holding_forces(plant, ctx)
    limits = effort_limits(plant)
    assert np.all(worst < 0.8 * limits)
    assert np.all(worst[:2] > 0.4 * limits[:2])     # the limits are real, not arbitrarily large


def test_plant_default_is_home_and_limits_are_table1(model_plant):
    plant, ctx = model_plant
    assert np.allclose(plant.GetPositions(plant.CreateDefaultContext()), Q_HOME)
    assert np.allclose(plant.GetPositionUpperLimits(), Q_UPPER)


def test_discrete_and_continuous_plants():
    from heavyarm.diagrams.recipe.machine import make_plant
    for dt in (1e-3, 0.0):
        _, plant, _ = make_plant(time_step=dt)
        assert plant.time_step() == dt and plant.num_actuators() == 6


def test_cli_model_prints_summary():
    out = subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", "model"], cwd=ROOT, capture_output=True,
                         text=True, check=True).stdout
    for word in ("q1_lift", "q6_wrist", "payload", "static holding force", "reach envelope", "limit"):
        assert word in out
