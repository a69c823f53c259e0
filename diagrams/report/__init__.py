"""What a reader gets from runs: the comparison report (``compare``, assembled from ``figures``, ``claims``,
``text`` and ``markup``), the place task's report (``place``), the sweep's report (``sweep``), the diagram's
picture (``diagram``) and the Meshcat playback (``playback``).  Imports run, scenario, recipe, systems and
``heavyarm.diagrams.output``; the studies and the CLI build on it.
"""
