"""``heavyarm diagram``: the built diagram of figure 5 as Graphviz (and SVG/PNG where Debian's graphviz
is installed), so the wiring can be read as a picture."""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

from heavyarm.diagrams.recipe.figure5 import build


def diagram_graphviz(scenario, controller: str, max_depth: int = 1) -> str:
    """The Graphviz source of ``controller``'s diagram (``Diagram.GetGraphvizString``).

    ``max_depth`` = 1 shows the blocks of figure 5 without the inside of the plant and the baselines.
    """
    return build(scenario, controller).diagram.GetGraphvizString(max_depth=max_depth)


def render(dot_text: str, fmt: str = "svg") -> bytes | None:
    """The picture of ``dot_text`` in ``fmt`` ("svg" or "png") by graphviz's ``dot``; None without it."""
    dot = shutil.which("dot")
    if dot is None:
        return None
    return subprocess.run([dot, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, check=True,
                          timeout=60).stdout
