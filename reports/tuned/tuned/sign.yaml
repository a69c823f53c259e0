# sign tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 4.0507570477199435
  laws:
    eps: 51.828230809242974
  reaching_scale: force
  units: mm
force:
  K_fp: 0.3735487502078183
  engage: contact
