# sweep run 0e86c273eb8def07 (ipsmc): raised ValueError: link mass scales are not implemented for the flexible boom
# heavyarm run <this file> --controller ipsmc
base: paper
disturbance:
  scale: 2.5633840904474443
plant:
  boom:
    model: flexible
    youngs_modulus: 276076219208.6888
  f_s: 25.79021440826201
  f_v: 158.12872980566547
  link_mass_scale: 0.8063375317637591
  payload_weight: 4916.44083809921
duration: 10.0
seed: 0
