"""The readings of issue 20 (docs/readings.md 1.5, 2.1; docs/errata.md T1-T3), each held to what it
must do physically, and the ablation's chain ending on `paper`."""
import dataclasses

import numpy as np
import pytest

from heavyarm.diagrams import load_scenario, simulate
from heavyarm.diagrams.studies.ablation import STEPS
from heavyarm.systems.sliding_mode import unit_scales


def test_the_ablation_chain_ends_on_paper():
    """paper_si plus every step up to "= paper" is `paper` in every field but its name and text, so the
    ablation's rows measure the readings it names and nothing else."""
    overrides = {}
    for label, _, step in STEPS:
        overrides.update(step)
        if label.endswith("= paper"):
            break
    a, b = load_scenario("paper_si", overrides=overrides), load_scenario("paper")
    strip = dict(name="x", description="")
    assert dataclasses.replace(a, **strip) == dataclasses.replace(b, **strip)


@pytest.mark.parametrize("units, length", [("mm", 1e3), ("si", 1.0)])
def test_the_rotational_reaching_term_acts_at_its_lever(units, length):
    """A rate s on theta_x is the tool's speed L s at the lever L; the law's force f there is the moment
    L f (W = I), and its acceleration a the angular acceleration a / L (W = D_y).  By hand, L = 12 m:
    s = 1 mrad/s is 12 mm/s at the tool, 12 in the law's mm/s; 35 N there is 420 N m."""
    L = np.array([12.0, 0.5])
    U, V = unit_scales(units, "force", L)
    assert U[3] * 1e-3 == pytest.approx(12.0 * 1e-3 * length)           # 1 mrad/s -> 12 mm/s (12e-3 m/s)
    assert V[3] * 35.0 == pytest.approx(420.0)                          # 35 N at 12 m -> 420 N m
    assert V[4] * 35.0 == pytest.approx(17.5)
    assert np.allclose(U[[0, 1, 2, 5]], length) and np.allclose(V[[0, 1, 2, 5]], 1.0)
    Ui, Vi = unit_scales(units, "inertia", L)
    assert np.allclose(Ui, U) and Vi[3] * (12.0 * length) == pytest.approx(1.0)   # a / L
    # the earlier reading is a lever of one unit length: 1 mm (N mm on rad/s) or 1 m
    U0, V0 = unit_scales(units, "force", None)
    assert np.allclose(U0[3:5], 1.0) and np.allclose(V0[3:5], 1.0 / length)


@pytest.fixture(scope="module")
def heavy_links():
    """The links 20 % heavier than every controller believes, Lambda = 40, over 5.5 s of the motion."""
    s = load_scenario("paper", overrides={"sliding_mode.Lambda": 40.0, "plant.link_mass_scale": 1.2,
                                          "duration": 5.5})
    lever = simulate(s, "ipsmc")
    unit = simulate(dataclasses.replace(s, sliding_mode=dataclasses.replace(s.sliding_mode,
                                                                            rotation="unit_length")), "ipsmc")
    return lever, unit


def _pitch_error(r):
    return np.abs(r["x_r"][:, 3] - r["x_e"][:, 3]).max()


def test_the_luff_pitch_holds_with_heavier_links(heavy_links):
    """With the links 20 % heavier (about 110 kN m of the luff's 547 kN m unmodelled) the luff pitch
    theta_x is held by the reaching term at the boom's lever: the IPSMC law needs a tool-equivalent
    9 kN, which k1 |s|^3 gives at s of about 12 mm/s, i.e. e = s / Lambda = 0.3 mm at 12 m, 0.03 mrad.
    Read as N mm on rad/s the term gives next to nothing, and the pitch drifts by milliradians."""
    lever, unit = heavy_links
    assert lever.success and _pitch_error(lever) < 0.5e-3
    assert _pitch_error(unit) > 5e-3


def test_free_motion_is_position_controlled_and_holds_a_heavier_load():
    """Force control engages only in contact: in free space the wrist force is m (a + g), with nothing
    to push on.  Engaged throughout, eq. 25 with the believed 4000 N as its reference regulates the
    wrist force, not the height: under a 6000 N load its fixed point is a = g (m_believed / m - 1) < 0,
    so z sinks until the lift rests on its stop.  Position-controlled in free motion (Lambda = 40), the
    same load is held to millimetres."""
    ov = {"sliding_mode.Lambda": 40.0, "plant.payload_weight": 6000.0, "duration": 3.0}
    held = simulate(load_scenario("paper", overrides=ov), "ipsmc")
    sinks = simulate(load_scenario("paper_always_force", overrides=ov), "ipsmc")
    z_held = np.abs(held.tracking_error("z")).max()
    assert held.success and z_held < 0.02
    assert (not sinks.success) or np.abs(sinks.tracking_error("z")).max() > 10 * z_held
    # it sinks: the tool ends below the plan
    assert sinks.tracking_error("z")[-1] > 0.05


def test_the_reading_grid_is_every_combination_with_papers_first():
    """2 x 2 x 2 readings, each once, `paper`'s reading first and equal to the `paper` scenario's own values."""
    from heavyarm.diagrams.studies.readings import PAPER, grid, short_verdict
    rows = grid()
    assert len(rows) == 8 and len({r[:3] for r in rows}) == 8 and rows[0][:3] == PAPER
    s = load_scenario("paper")
    paper = load_scenario("paper", overrides=rows[0][3])
    assert paper == s
    assert short_verdict("does not agree") == "no"
    assert short_verdict("within the bound; the improvement is not resolved (both below 0.1 mm)") == \
        "bound met, ranking unresolved"
    assert short_verdict("agrees where resolved (some errors below 0.1 mm)") == "agrees where resolved"
