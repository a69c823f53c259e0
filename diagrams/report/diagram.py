"""``heavyarm diagram``: the built diagram of figure 5 as Graphviz (and SVG/PNG where Debian's graphviz
is installed), so the wiring can be read as a picture."""
from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

from heavyarm.diagrams.recipe.figure5 import build


def diagram_graphviz(scenario, controller: str, max_depth: int = 1) -> str:
    """The Graphviz source of ``controller``'s diagram (``Diagram.GetGraphvizString``).

    ``max_depth`` = 1 shows the blocks of figure 5 without the inside of the plant and the baselines.
    The picture is the diagram of separate blocks (``build(..., fused=False)``: the force sensor, its
    filter and the friction compensation each drawn as its own block); the fused diagram that runs
    computes the same equations in fewer callbacks and gives the same results (tests/test_compiled.py).
    """
    return stable_dot(build(scenario, controller, fused=False).diagram.GetGraphvizString(max_depth=max_depth))


_SYSTEM_ID = re.compile(r"(?<![A-Za-z0-9_])(_|s|cluster)(\d+)(?![0-9])")


def stable_dot(text: str) -> str:
    """``text`` (GetGraphvizString's) with Drake's system ids numbered in their order of appearance.
    Drake names each system's node by its unique id (``s284``, ``cluster366diagram``, ``digraph _366``),
    which counts every system the process has built so far: the same diagram drawn after a different
    number of earlier runs would be another file.  Only the ids that name a node or a cluster of this
    text are renumbered; the picture is the same.  The edges, which Drake writes in the order of an
    unordered container, are sorted in place, so the text is the same from one process to the next."""
    known = set(re.findall(r"^s(\d+) \[", text, re.M) + re.findall(r"cluster(\d+)diagram", text)
                + re.findall(r"^digraph _(\d+)", text, re.M))
    order: dict[str, str] = {}
    for m in _SYSTEM_ID.finditer(text):
        if m.group(2) in known and m.group(2) not in order:
            order[m.group(2)] = str(len(order))
    text = _SYSTEM_ID.sub(lambda m: m.group(1) + order[m.group(2)] if m.group(2) in order else m.group(0), text)
    lines = text.split("\n")       # and the edges, which Drake lists in no fixed order, sorted where they stand
    edges = [i for i, line in enumerate(lines) if _EDGE.match(line)]
    for i, line in zip(edges, sorted(lines[i] for i in edges)):
        lines[i] = line
    return "\n".join(lines)


_EDGE = re.compile(r"^s\d+:y\d+:e -> s\d+:u\d+:w$")


def render(dot_text: str, fmt: str = "svg") -> bytes | None:
    """The picture of ``dot_text`` in ``fmt`` ("svg" or "png") by graphviz's ``dot``; None without it."""
    dot = shutil.which("dot")
    if dot is None:
        return None
    return subprocess.run([dot, f"-T{fmt}"], input=dot_text.encode(), capture_output=True, check=True,
                          timeout=60).stdout


_ELEMENT_ID = re.compile(rb' id="(?:edge|node|clust|graph|a_edge|a_node)\d+"')


def stable_svg(svg: bytes) -> bytes:
    """``svg`` without graphviz's running element ids (``id="edge18"``): they number the edges in the
    order of the dot text, which Drake's GetGraphvizString does not keep from one process to the next,
    while the picture itself is the same; without them the same diagram is the same file."""
    return _ELEMENT_ID.sub(b"", svg)


def write_diagram(scenario, controller: str, base: Path) -> list[Path]:
    """Writes ``base``.dot and, where graphviz is installed, ``base``.svg, each through a temporary
    sibling, and each refusing to replace a file heavyarm did not write (``output.write_file``).

    Args:
        scenario: the scenario; controller: a name of ``recipe.figure5.CONTROLLERS``; base: the path
            without suffix.
    Returns:
        The paths written.
    """
    from heavyarm.diagrams.output import HTML_MARKER, check_file, write_file
    base = Path(base)
    paths = [base.with_name(base.name + ".dot"), base.with_name(base.name + ".svg")]
    for p in paths:
        check_file(p)                    # before any work: refuse a foreign file at either path
    text = diagram_graphviz(scenario, controller)
    written = [write_file(paths[0], f"// {HTML_MARKER}\n{text}")]
    svg = render(text, "svg")
    if svg is not None:
        svg = stable_svg(svg)
        head, sep, rest = svg.decode().partition("?>")
        svg_text = f"{head}{sep}\n<!-- {HTML_MARKER} -->{rest}" if sep else f"<!-- {HTML_MARKER} -->{svg.decode()}"
        written.append(write_file(paths[1], svg_text))
    return written
