# sign tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 15.1952367534673
  laws:
    eps: 56.94507812258755
  reaching_scale: force
  units: mm
force:
  K_fp: 0.9963771019722456
  engage: contact
