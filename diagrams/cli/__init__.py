"""The ``heavyarm`` command line: the outermost room, it may import every room; nothing imports it."""
from heavyarm.diagrams.cli.main import main  # noqa: F401
