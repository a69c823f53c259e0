# power tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller power
base: paper
sliding_mode:
  Lambda: 31.265163384264845
  laws:
    eps: 407.3479668780967
    power_alpha: 0.8601477020293169
  reaching_scale: inertia
  units: mm
force:
  K_fp: 1.677135240381175
  engage: contact
