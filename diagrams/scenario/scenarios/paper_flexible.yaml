# `paper` on the flexible boom (issue 12 item 2; docs/flexible_boom.md).
base: paper
name: paper_flexible
description: >-
  `paper` on a flexible two-stage boom: four bending hinges (vertical and horizontal) sized from the
  box sections (E = 210 GPa), 2 % damping of the first mode, started at the static equilibrium.
  The controllers keep the rigid model and measure only the actuated joints, as on the machine.
plant: {boom: {model: flexible}}
