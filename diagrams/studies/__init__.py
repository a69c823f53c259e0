"""Studies over many runs: the ablation of the readings (``ablation``), the reading-sensitivity table
(``readings``), sweeps and tuning on Dask (``sweep``, ``tune``) and the benchmark (``bench``).  Imports the
report, run, scenario, recipe and systems rooms and ``heavyarm.diagrams.output``; only the CLI imports it.
"""
