# Placing the load on a truck bed (issue 13; docs/contact.md): the paper's arm, controllers and
# disturbance, on a task with contact.
base: paper
name: place
description: >-
  Put the 4000 N load down on a rubber-topped truck bed and press it with 2000 N: approach under
  position control 0.2 m above the bed's top to the hover over it (5 s), descend on the lift alone and creep at 5 mm/s to the
  touch; the supervisor detects the contact from the compensated wrist sensor (200 N for 5 ms) and
  switches z to force control (eq. 25 on the contact force, eq. 26 in task space), the set point
  ramps to 2000 N over 1 s, holds, ramps back to 0 and the load is lifted off at 14 s.  x, y and
  the tool yaw stay under position control throughout.  The plan itself ends 10 mm below the touch,
  which is what the position-only computed torque presses to.  Wrist sensor noise 20 N (std, per
  axis) before its 50 Hz filter.
duration: 17.0
trajectory:
  # from the paper's start with the load at the hover height (lift 0.45 m, the feet 0.2 m above the
  # bed's top; the approach must not drive the load into the bed's side) to the load hovering over the bed
  # (reach y = 17.3 m).  The lift's 0.65 m stroke is shared: 0.2 m to its upper stop at the hover, 0.24 m
  # to its lower stop pressed on the bed (errata P3: a stop near the plan carries what a controller lacks)
  q_init: [0.45, 3.141592653589793, -1.5707963267948966, 0.42, 10.16485, -1.5707963267948966]
  q_end: [0.45, 3.141592653589793, -1.5707963267948966, 4.0, 12.0, -1.5707963267948966]
  plan_duration: 5.0
plant: {sensors: {force_noise: 20.0}}
place:
  enabled: true
  bed: {center_x: 2.265, center_y: 17.3, height: -0.7}
