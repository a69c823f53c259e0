# sweep run 38403a0371cabde9 (sign): q2_luff rests on its upper stop, where the plan does not go, for 0.2 s at t = 1.060 s
# heavyarm run <this file> --controller sign
base: paper
disturbance:
  scale: 2.5053974884370938
plant:
  f_s: 147.13380749106346
  f_v: 296.27616650293623
  link_mass_scale: 0.857686097804675
  payload_weight: 2105.3563016320572
duration: 10.0
seed: 0
