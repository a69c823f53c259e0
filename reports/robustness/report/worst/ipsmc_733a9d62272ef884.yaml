# sweep run 733a9d62272ef884 (ipsmc): q2_luff rests on its upper stop, where the plan does not go, for 0.2 s at t = 1.580 s
# heavyarm run <this file> --controller ipsmc
base: paper
disturbance:
  scale: 1.2037101479420498
plant:
  f_s: 1.2065398248422272
  f_v: 15.084557522980575
  link_mass_scale: 0.8751305735127219
  payload_weight: 2380.2999357340846
duration: 10.0
seed: 0
