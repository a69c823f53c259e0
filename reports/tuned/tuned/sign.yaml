# sign tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 0.09469170308457585
  laws:
    eps: 598.1221901152552
force:
  K_fp: 0.14207211639577388
