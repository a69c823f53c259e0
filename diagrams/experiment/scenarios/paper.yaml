# Section 4 of the paper, with the ambiguous items read as ERRATA.md says (E1-E7).
name: paper
description: >-
  Section 4: quintic joint plan from q_init to q_end over 8 s (E4), then hold; 4000 N payload;
  f_dis on every joint, its 3-vector on joints 1-3 (E6); f_v = 0.1, f_s = 0.5; the paper's impedance
  and IPSMC parameters, Lambda = 1e-4 (E5), eq. 24 as printed (reaching term in newtons); the
  impedance parameters in the paper's N-mm-s units.
duration: 10.0
time_step: 0.001
seed: 0
# Truth and belief (issue 12): the simulated machine, and what every controller's model holds.
plant: {payload_weight: 4000.0, f_v: 0.1, f_s: 0.5, boom: {model: rigid}}
controller_model: {payload_weight: 4000.0, f_v: 0.1, f_s: 0.5}
trajectory:
  kind: quintic
  # q6 = -pi/2 (E1: the printed -pi is outside Table 1's range)
  q_init: [0.0, 3.141592653589793, -1.5707963267948966, 0.42, 10.16485, -1.5707963267948966]
  q_end: [0.0, 3.141592653589793, -1.5707963267948966, 7.0, 14.1, -1.5707963267948966]
  plan_duration: 8.0
disturbance:
  enabled: true
  sign_gain: 10.0
  viscous_gain: 8.0
  periodic_amplitude: 20.0
  periodic_where: joints123
# M_d = 1, B_d = 100, K_d = 400 in the paper's own units (N, mm, s; Table 1 and q are in mm):
# 1 N s^2/mm = 1000 kg, 100 N s/mm = 1e5 N s/m, 400 N/mm = 4e5 N/m.  The poles (-4.17, -95.8, E7)
# do not depend on the reading.  Read in SI (1 kg, 100 N s/m, 400 N/m), a 5 N force error asks for
# 5 m/s^2 of the 9 t arm and every impedance-based controller saturates: see paper_si_literal.
impedance: {M_d: 1000.0, B_d: 100000.0, K_d: 400000.0}
sliding_mode:
  Lambda: 0.0001
  reaching_scale: force
  laws: {eps: 35.0, alpha1: 0.25, alpha2: 0.5, mu: 0.01, phi: 0.1, k1: 5.0, beta1: 3.0, k2: 5.0, beta2: 2.0,
         power_alpha: 0.5}
force: {K_fp: 0.5, selection: [0.0, 0.0, 1.0, 1.0, 1.0, 0.0], mixing: additive}
baselines: {omega_n: 10.0}
