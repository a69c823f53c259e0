# sweep run 9b4ffaa3c9ebd80c (sign): finished
# heavyarm run <this file> --controller sign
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
