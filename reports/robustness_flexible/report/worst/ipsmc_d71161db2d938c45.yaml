# sweep run d71161db2d938c45 (ipsmc): actuators saturated more than half of the time at t = 2.500 s
# heavyarm run <this file> --controller ipsmc
base: paper_flexible
disturbance:
  scale: 2.481656129752267
plant:
  boom:
    youngs_modulus: 380835542128.7127
  f_s: 1.4388270545706794
  f_v: 113.87999301859148
  payload_weight: 5691.494442779334
duration: 10.0
seed: 0
