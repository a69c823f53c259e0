# sweep run ce4e07dbb6bae961 (ipsmc): actuators saturated more than half of the time at t = 1.000 s
# heavyarm run <this file> --controller ipsmc
base: paper_flexible
disturbance:
  scale: 2.618184697105355
plant:
  boom:
    youngs_modulus: 169920316179.77893
  f_s: 321.8278557397759
  f_v: 38.637330929819065
  payload_weight: 5970.877621624919
duration: 10.0
seed: 0
