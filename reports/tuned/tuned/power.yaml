# power tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller power
base: paper
sliding_mode:
  Lambda: 13.001870004123553
  laws:
    eps: 804.6777417892732
    power_alpha: 0.795355632171136
  reaching_scale: force
  units: mm
force:
  K_fp: 1.061711383111198
  engage: contact
