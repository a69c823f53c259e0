# sign tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 79.97172224239185
  laws:
    eps: 6.28366108841444
  reaching_scale: inertia
  units: mm
force:
  K_fp: 0.6141333484697213
  engage: contact
