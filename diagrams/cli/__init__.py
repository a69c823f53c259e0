"""The ``heavyarm`` command line (the outermost room: it imports the experiment, nothing imports it)."""
from heavyarm.diagrams.cli.main import main  # noqa: F401
