# power tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller power
base: paper
sliding_mode:
  Lambda: 50.37526731743571
  laws:
    eps: 108.4644341484294
    power_alpha: 0.872202779343022
  reaching_scale: inertia
  units: mm
force:
  K_fp: 1.021933006991292
  engage: contact
