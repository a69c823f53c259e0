# sweep run 99ef11c5a78b33f7 (power): q1_lift rests on its lower stop, where the plan does not go, for 0.2 s at t = 7.610 s
# heavyarm run <this file> --controller power
base: paper_flexible
disturbance:
  scale: 1.6223166163469394
plant:
  boom:
    youngs_modulus: 297362332504.4294
  f_s: 592.0652453056668
  f_v: 1.9636142110812855
  payload_weight: 3795.240474913728
duration: 10.0
seed: 0
