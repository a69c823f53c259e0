# sign tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 1.6865729542735222e-05
  laws:
    eps: 23.699506087453887
force:
  K_fp: 0.8213864498009258
