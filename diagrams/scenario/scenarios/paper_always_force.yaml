# The earlier reading of eq. 26 (issue 20): z force-controlled throughout, also in free space, where the
# wrist force is m (a + g) and eq. 25 with the believed weight as its reference can only shape the vertical
# acceleration (under a payload error its fixed point is a = g (m_believed / m - 1): the arm sinks).
# `paper` engages force control at contact only (docs/readings.md section 1.5).
name: paper_always_force
base: paper
description: >-
  paper with the earlier reading of eq. 26: force control along z throughout the motion, also in free space.
force: {engage: always}
