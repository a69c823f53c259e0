# `paper` as the first version of the project read it (kept to show what each reading changes).
base: paper
name: paper_si
description: >-
  The first reading of section 4: the sliding-mode law in SI (eps = 35 N on s in m/s), the payload
  left out of the position loop's model and carried by the force loop on joints 1, 2 and 6 (joint
  "additive" mixing, docs/errata.md P4), the literal sign(qdot) of f_dis, an unfiltered force
  sensor and the 8 s quintic (which asks 1.542 m/s of q4).  The impedance stays in N-mm-s.  As the
  first version ran it: the loops read the plan one period late, z force-controlled also in free space,
  and the reaching law on the rotations at one unit length (issue 20).
trajectory: {plan_duration: 8.0}
disturbance: {sign_form: sign}
reference_timing: one_period_late
sliding_mode: {units: si, rotation: unit_length}
force: {mixing: additive, sensor_filter: 0.0, engage: always}
