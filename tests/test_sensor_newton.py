"""The wrist force sensor against a second method: F_e (the weld's reaction through
``sensors.weld_force_in_world``) equals Newton's second law on the payload alone, m (a_com - g), from the
plant's own accelerations, while the arm carries the load along a plan.  A sensor with the wrong sign (a
difference of 2 |F|) would fail it, and so would the wrong rotation into the world on the tilted pose (luff 3.2 rad, slew -1.42 rad: the tool frame turned 0.06
and 0.15 rad from the world's, where a missing rotation is 6 % of the load).  The two agree to about
1e-8 of the load (not to rounding: Drake's reaction comes from its own evaluation of the step).  (The
mass and gravity both sides take from the same plant, so this does not check them; the fused loop's
``compiled.weld_force`` is held to this function in tests/test_compiled.py.)"""
import numpy as np

from heavyarm.diagrams.studies.weld_force import agreement

TILTED = {"trajectory.q_init": [0.3, 3.2, -1.42, 0.42, 10.16485, -1.5707963267948966],
          "trajectory.q_end": [0.3, 3.2, -1.42, 7.0, 14.1, -1.5707963267948966]}


def test_the_weld_force_is_the_payloads_mass_times_its_acceleration_less_gravity():
    for overrides in ({}, TILTED):
        r = agreement(duration=0.4, overrides=overrides)
        assert r["pre"]["max"] < 1e-6 and r["post"]["max"] < 1e-5, overrides


def test_the_tilted_pose_tells_a_missing_rotation():
    """The check above can tell: on the tilted pose a sensor that forgot the rotation is off by 6 % of the load."""
    import heavyarm.systems.sensors as sensors
    keep = sensors.weld_force_in_world
    try:
        sensors.weld_force_in_world = lambda F, q, at_rest: np.asarray(F, float)
        assert agreement(duration=0.05, overrides=TILTED)["pre"]["max"] > 0.03
    finally:
        sensors.weld_force_in_world = keep
