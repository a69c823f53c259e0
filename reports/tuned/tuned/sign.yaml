# sign tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 0.0001
  laws:
    eps: 35.0
force:
  K_fp: 0.5
