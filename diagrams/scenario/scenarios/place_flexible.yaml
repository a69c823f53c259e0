# `place` on the flexible boom (issue 13 item 7; as paper_flexible, docs/flexible_boom.md).
base: place
name: place_flexible
description: >-
  `place` on the flexible two-stage boom (four bending hinges, 2 % damping, started at its static
  equilibrium); the controllers keep the rigid model and measure only the actuated joints.
plant: {boom: {model: flexible}}
