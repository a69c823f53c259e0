# sweep run a4fb3ebcb435916f (sign): raised ValueError: link mass scales are not implemented for the flexible boom
# heavyarm run <this file> --controller sign
base: paper
disturbance:
  scale: 1.1643882924811337
plant:
  boom:
    model: flexible
    youngs_modulus: 165506438061.90646
  f_s: 90.63575137225527
  f_v: 1.766390603198694
  link_mass_scale: 1.060992476341891
  payload_weight: 2466.432536977975
duration: 10.0
seed: 0
