# `place` on the flexible boom (issue 13 item 7; as paper_flexible, docs/flexible_boom.md).
base: place
name: place_flexible
description: >-
  `place` on the flexible two-stage boom (four bending hinges, 2 % damping, started at its static
  equilibrium); the controllers keep the rigid model and measure only the actuated joints.  The
  stage springs are sized at half extension, where this plan places the load (q4 = 4.0, q5 = 12.0:
  54 % and 47 % of the strokes; docs/flexible_boom.md).
plant: {boom: {model: flexible, sizing_extension: 0.5}}
