# power tuned by `heavyarm tune` (6 trials, objective in report.md)
# heavyarm run <this file> --controller power
base: paper
sliding_mode:
  Lambda: 55.67232047731105
  laws:
    eps: 14.135935551752295
    power_alpha: 0.7333800304661316
force:
  K_fp: 1.057789839505809
