# `paper` with the explicit cubic trajectory of section 4 instead of the quintic plan.
base: paper
name: paper_cubic
description: >-
  `paper` with the explicit desired trajectory of section 4 (a cubic in t) as offsets from home
  (ERRATA E2) instead of the quintic plan; it stays inside the joint ranges up to t = 7.37 s (E3), so
  the run is 7.3 s long.  Everything else (payload, disturbance, friction, impedance, IPSMC
  parameters) as `paper`.
duration: 7.3
trajectory:
  kind: cubic   # q_d = q_home + [0.2 t^3 mm, 0.1 deg sin t, 0.1 deg cos t, 7 t^3 mm, 7 t^3 mm, 0.005 deg t^3] (E2, E3)
