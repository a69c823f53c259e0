# sign tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller sign
base: paper
sliding_mode:
  Lambda: 32.92134070026144
  laws:
    eps: 32.54282056414212
  reaching_scale: force
  units: mm
force:
  K_fp: 1.190018532268387
  engage: contact
