# ipsmc tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller ipsmc
base: paper
sliding_mode:
  Lambda: 36.90504145008415
  laws:
    eps: 34.86605569455214
    k1: 2.8896007293636945
    k2: 1.3880643817627705
    mu: 0.05604233350302036
    phi: 0.10917622500347057
  reaching_scale: inertia
  units: mm
force:
  K_fp: 0.8884162667435683
  engage: contact
