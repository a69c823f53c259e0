# power tuned by `heavyarm tune` (20 trials, objective in report.md)
# heavyarm run <this file> --controller power
base: paper
sliding_mode:
  Lambda: 75.06056656200147
  laws:
    eps: 243.4173938737065
    power_alpha: 0.8936002596190109
  reaching_scale: inertia
  units: mm
force:
  K_fp: 0.6181689654117983
  engage: contact
