"""The wrist force sensor against Newton's law on the payload: ``python -m heavyarm.diagrams.studies.weld_force``.

F_e is the payload weld's reaction force (Drake's reaction-forces output port, rotated into the world
by ``sensors.weld_force_in_world``). In free space the same force follows from Newton's second law on the
payload alone, F = m (a_com - g), with the payload's centre-of-mass acceleration a_com = J_v a + Jdot_v v
from the plant's generalized accelerations (another output port of the same step). This module steps the
paper diagram and compares the two at every step, the kinematics taken at the state before the step and
after it. Issue 24 weighed reading the force this way (a vector port, no pybind11 conversion of the eight
spatial forces): it agrees to about 1e-8 of the load, which is the sensor's physics but not its numbers
(docs/speed.md).
"""
from __future__ import annotations

import numpy as np


def agreement(scenario_name: str = "paper", controller: str = "ipsmc", duration: float = 2.0, skip: int = 5,
              overrides: dict | None = None) -> dict:
    """Relative differences max |F_newton - F_e| / max |F_e| at every step after the first ``skip`` of
    ``controller`` on ``scenario_name`` (with ``overrides``, as ``--set`` takes them): ``pre``
    (kinematics at the state the step started from) and ``post`` (at the state it reached), each as
    max and median over the steps."""
    from pydrake.multibody.tree import JacobianWrtVariable, JointIndex
    from heavyarm.diagrams.scenario import load_scenario
    from heavyarm.diagrams.studies.bench import _simulator
    from heavyarm.systems.sensors import weld_force_in_world, weld_joint
    scenario = load_scenario(scenario_name, overrides=overrides or {})
    sim, station = _simulator(scenario, controller, True, station=True)
    plant = station.plant
    ctx = plant.GetMyContextFromRoot(sim.get_context())
    index, at_rest = weld_joint(plant)
    payload = plant.get_joint(JointIndex(index)).child_body()
    m, world, g = payload.default_mass(), plant.world_frame(), plant.gravity_field().gravity_vector()
    com = payload.CalcCenterOfMassInBodyFrame(plant.CreateDefaultContext())
    scratch = plant.CreateDefaultContext()

    def newton(x, a):
        plant.SetPositionsAndVelocities(scratch, x)
        J = plant.CalcJacobianTranslationalVelocity(scratch, JacobianWrtVariable.kV, payload.body_frame(), com,
                                                    world, world)
        bias = plant.CalcBiasTranslationalAcceleration(scratch, JacobianWrtVariable.kV, payload.body_frame(), com,
                                                       world, world)[:, 0]
        return m * (J @ a + bias - g)

    dt = scenario.time_step
    diffs = {"pre": [], "post": []}
    for k in range(1, int(round(duration / dt)) + 1):
        before = plant.GetPositionsAndVelocities(ctx).copy()
        sim.AdvanceTo(k * dt)
        after = plant.GetPositionsAndVelocities(ctx)
        F_e = weld_force_in_world(plant.get_reaction_forces_output_port().Eval(ctx)[index].translational(),
                                  after[:6], at_rest)
        a = plant.get_generalized_acceleration_output_port().Eval(ctx)
        if k > skip:
            size = np.abs(F_e).max()
            for key, x in (("pre", before), ("post", after)):
                diffs[key].append(np.abs(newton(x, a) - F_e).max() / size)
    return {key: {"max": float(np.max(v)), "median": float(np.median(v))} for key, v in diffs.items()}


if __name__ == "__main__":
    r = agreement()
    print("F_e (the weld's reaction, rotated into the world) against m (a_com - g), relative to the load,")
    print("paper with ipsmc, 2 s, every step after the fifth:")
    for key, text in (("pre", "kinematics at the state before the step"), ("post", "at the state after it")):
        print(f"  {text:42s} max {r[key]['max']:.2e}, median {r[key]['median']:.2e}")
