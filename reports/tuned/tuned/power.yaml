# power tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller power
base: paper
sliding_mode:
  Lambda: 0.0008256238551817397
  laws:
    eps: 65.97023504970086
    power_alpha: 0.6886163264207663
force:
  K_fp: 0.8296997648128437
