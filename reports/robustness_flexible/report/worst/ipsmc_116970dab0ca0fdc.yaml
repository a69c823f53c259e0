# sweep run 116970dab0ca0fdc (ipsmc): actuators saturated more than half of the time at t = 1.000 s
# heavyarm run <this file> --controller ipsmc
base: paper_flexible
disturbance:
  scale: 0.7215459320995865
plant:
  boom:
    youngs_modulus: 201302512118.70587
  f_s: 212.0071961103703
  f_v: 3.1260604661188918
  payload_weight: 2173.7607986275675
duration: 10.0
seed: 0
