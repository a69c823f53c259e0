# sweep run 2ccf69454cc3ab9c (sign): raised ValueError: link mass scales are not implemented for the flexible boom
# heavyarm run <this file> --controller sign
base: paper
disturbance:
  scale: 1.8875212652002396
plant:
  boom:
    model: flexible
    youngs_modulus: 185532884059.49432
  f_s: 333.50976900405226
  f_v: 30.672532673927886
  link_mass_scale: 1.1541296729813875
  payload_weight: 4816.870381610231
duration: 10.0
seed: 0
