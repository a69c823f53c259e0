# sweep run 0eac440ef6c00963 (ipsmc): actuators saturated more than half of the time at t = 2.500 s
# heavyarm run <this file> --controller ipsmc
base: paper_flexible
disturbance:
  scale: 2.8930262826843176
plant:
  boom:
    youngs_modulus: 404775645619.89655
  f_s: 89.19680561482396
  f_v: 825.8694408242867
  payload_weight: 3582.6433558759427
duration: 10.0
seed: 0
