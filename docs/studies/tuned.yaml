# Equal-budget tuning of every controller, then the held-out comparison:
# `heavyarm tune docs/studies/tuned.yaml --out reports/tuned` (5 x 20 x 2 + 5 x 2 x 2 = 220 runs of 10 s).
# A small budget, sized for the 2-core machine the committed study ran on: raise `trials` for a real one.
name: tuned
description: >-
  Every controller tuned with the same 20 trials (the first is the paper's gains) on the nominal machine
  and on one 50 % heavier with heavier links, then run held out on two machines tuning never saw.
base: paper
controllers: [ipsmc, power, sign, computed_torque, impedance]
duration: 10.0
trials: 20
seed: 0
objective: {chattering_weight: 0.01, saturation_weight: 0.1, divergence_penalty: 10.0}
training:
  - {plant.payload_weight: 4000.0}
  - {plant.payload_weight: 6000.0, plant.link_mass_scale: 1.2}
held_out:
  - {plant.payload_weight: 5000.0, plant.f_v: 100.0, plant.f_s: 100.0}
  - {plant.payload_weight: 3000.0, plant.link_mass_scale: 0.9, disturbance.scale: 2.0}
