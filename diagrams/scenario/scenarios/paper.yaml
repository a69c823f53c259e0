# Section 4 of the paper in one consistent reading (docs/errata.md E1-E7, R1-R6; docs/readings.md).
name: paper
description: >-
  Section 4, read in one unit system: every parameter the paper gives (the sliding surface and
  reaching law, the impedance) in its own N-mm-s units, converted at one boundary (R1); every
  controller's model is the whole nominal arm with its 4000 N payload (R2); the selection of eq. 26
  in task space, the paper's force joints 1, 2, 6 read as force control along z, the one direction
  their force reference covers (R3), engaged where there is something to push on: free motion, all of
  this task, is position-controlled on every axis (T-series reading of issue 20, docs/readings.md 1.5); f_dis with a smooth sign (tanh, v0 = 1 mm/s) and a 50 Hz force-sensor filter (R4); eq. 12
  on the plan and K_fp = 0.5 (R5); the quintic plan q_init -> q_end over 8.25 s, the shortest inside
  the joints' velocity limits (R6), then hold, with the lift 0.3 m above its lower stop (P3);
  Lambda = 1e-4 as printed (E5; the "A = 40" reading is paper_tuned); the reaching law acts on the
  rotational axes at the tool's lever (docs/readings.md 2.1).  Every discrete loop reads the plan
  sample of the state it reads (docs/figure5.md, Timing).
duration: 10.0
time_step: 0.001
seed: 0
# Truth and belief (issue 12): the simulated machine, and what every controller's model holds.
plant: {payload_weight: 4000.0, f_v: 0.1, f_s: 0.5, boom: {model: rigid}}
controller_model: {payload_weight: 4000.0, f_v: 0.1, f_s: 0.5}
trajectory:
  kind: quintic
  # q6 = -pi/2 (E1: the printed -pi is outside Table 1's range).  The lift starts and stays 0.3 m
  # above its lower stop (P3): at the paper's q1 = 0 the stop carries whatever lift force a controller
  # lacks, and none of what it has too much, so it hides errors unequally.
  q_init: [0.3, 3.141592653589793, -1.5707963267948966, 0.42, 10.16485, -1.5707963267948966]
  q_end: [0.3, 3.141592653589793, -1.5707963267948966, 7.0, 14.1, -1.5707963267948966]
  plan_duration: 8.25   # R6: 8 s asks 1.542 m/s of q4 (limit 1.5 m/s); 8.225 s is the shortest feasible
disturbance:
  enabled: true
  sign_gain: 10.0
  viscous_gain: 8.0
  periodic_amplitude: 20.0
  periodic_where: joints123
  sign_form: tanh        # R4: sign(qdot) as tanh(qdot / v0); the literal sign flips every step at rest
  sign_velocity: 0.001
# M_d = 1, B_d = 100, K_d = 400 in the paper's own units (N, mm, s; Table 1 and q are in mm):
# 1 N s^2/mm = 1000 kg, 100 N s/mm = 1e5 N s/m, 400 N/mm = 4e5 N/m.  The poles (-4.17, -95.8, E7)
# do not depend on the reading.  Read in SI (1 kg, 100 N s/m, 400 N/m), a 5 N force error asks for
# 5 m/s^2 of the 9 t arm and every impedance-based controller saturates: see paper_si_literal.
impedance: {M_d: 1000.0, B_d: 100000.0, K_d: 400000.0}
sliding_mode:
  Lambda: 0.0001
  reaching_scale: force
  units: mm              # R1: s in mm/s into the law, the reaching force in N
  rotation: lever        # on theta_x and theta_a the law acts at a lever: s L is the tool's speed, L rho the moment
  levers: [11.9, 0.1]    # m: theta_x at the tool's distance from the luff's axis at home (q4 + q5 + a6); theta_a at
                         # 0.1 m, bounded by the 1 ms loop: from 0.3 m on the yaw's sampled loop limit-cycles
                         # (docs/readings.md 2.1)
  laws: {eps: 35.0, alpha1: 0.25, alpha2: 0.5, mu: 0.01, phi: 0.1, k1: 5.0, beta1: 3.0, k2: 5.0, beta2: 2.0,
         power_alpha: 0.5}
# R3: S on the task coordinates [x, y, z, theta_x, theta_a, sigma] (1 = position): force control along
# z, the one task direction of the force joints 1, 2, 6 that the force reference F_d of eq. 25 covers
# (it is a force, with no moment: under force control theta_x and theta_a would have no feedback at
# all); R5: K_fp = 0.5 is not in the paper (stable for K_fp < 3.5, docs/readings.md); sensor filter
# 1/(2 pi 50 Hz).  engage: contact: the force axes are force-controlled only in contact (the place task's
# supervisor switches them); in free space the wrist force is m (a + g), with nothing to push on, and
# eq. 25 could only shape the vertical acceleration (`paper_always_force` keeps the earlier reading).
force: {K_fp: 0.5, mixing: task, task_selection: [1.0, 1.0, 0.0, 1.0, 1.0, 1.0], engage: contact,
        selection: [0.0, 0.0, 1.0, 1.0, 1.0, 0.0], sensor_filter: 0.00318}
baselines: {omega_n: 10.0}
