# sweep run b24bacb31a233915 (ipsmc): q2_luff rests on its upper stop, where the plan does not go, for 0.2 s at t = 2.730 s
# heavyarm run <this file> --controller ipsmc
base: paper
disturbance:
  scale: 1.7015662413091783
plant:
  f_s: 153.0297680598369
  f_v: 3.338284179067795
  link_mass_scale: 0.9707589098429537
  payload_weight: 3407.480665770514
duration: 10.0
seed: 0
