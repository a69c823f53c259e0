# Equal-budget tuning of every controller, then the held-out comparison:
# `heavyarm tune docs/studies/tuned.yaml --out reports/tuned` (6 x 20 x 2 + 6 x 2 x 5 = 300 runs of 10 s).
# A small budget, sized for the 2-core machine the committed study ran on: raise `trials` for a real one.
name: tuned
description: >-
  Every controller tuned with the same 20 trials (the first is the paper's gains; the hybrid laws also
  search the structural options: where force control along z applies, W and the units of the law's
  numbers) on the nominal machine and on one 50 % heavier with heavier links, then run held out on five
  machines tuning never saw: two rigid ones with other payloads, friction and disturbances, and three
  with what an ideal rigid machine does not have: the hydraulic lag and rate limit (20 ms, 5 limits/s),
  the flexible boom, and a 2 ms measurement delay on every sensor.
base: paper
controllers: [ipsmc, power, sign, computed_torque, impedance, vdc]
duration: 10.0
trials: 20
seed: 0
batch: 1                      # one trial at a time, as the committed study was run (2 workers, 2 training runs)
objective: {chattering_weight: 0.01, saturation_weight: 0.1, divergence_penalty: 10.0}
training:
  - {plant.payload_weight: 4000.0}
  - {plant.payload_weight: 6000.0, plant.link_mass_scale: 1.2}
held_out:
  - {plant.payload_weight: 5000.0, plant.f_v: 100.0, plant.f_s: 100.0}
  - {plant.payload_weight: 3000.0, plant.link_mass_scale: 0.9, disturbance.scale: 2.0}
  - {plant.actuators.time_constant: 0.02, plant.actuators.rate_limit: 5.0}
  - {plant.boom.model: flexible}
  - {plant.sensors.delay_steps: 2}
