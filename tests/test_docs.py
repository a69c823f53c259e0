"""The documentation holds: erratum citations resolve, public code is documented.

(a) Every erratum id cited in ``systems/``, ``diagrams/`` or ``urdf/`` (``ERRATA S4``, ``ERRATA J1-J4``,
    ``(E5)``, ``# I1``, ``ERRATA section S``; ranges expanded) names a heading of docs/errata.md.
(b) Every public function and class of ``heavyarm.systems`` and ``heavyarm.diagrams`` has a docstring,
    and the entry points document their arguments and results (``Args:`` and ``Returns:``).
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import io
import pkgutil
import re
import tokenize
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
ERRATA = ROOT / "docs" / "errata.md"
CITING_DIRS = ("systems", "diagrams", "urdf")
TEXT_SUFFIXES = {".yaml", ".yml", ".urdf", ".xml", ".txt", ".md", ".toml", ".cfg"}
PACKAGES = ("heavyarm.systems", "heavyarm.diagrams")
ENTRY_POINTS = ("simulate", "load_scenario", "build", "compare", "write_report", "main")

# --- (a) erratum citations -------------------------------------------------------------------------

# An id is a section letter with an optional number (K, K1, S12); in a range the second end may
# repeat the letter or not: S1-S4, S1-4, S1–S4, S1..S4.
_ID = r"[A-Z][0-9]{0,2}"
_IDN = r"[A-Z][0-9]{1,2}"
_SEP = r"\s*(?:-|–|\.\.)\s*"


def _list(item: str) -> str:
    one = rf"{item}(?:{_SEP}[A-Z]?[0-9]{{1,2}})?"
    return rf"{one}(?:\s*(?:,|/|&|\band\b)\s*{one})*"


_CITATION_PATTERNS = (
    # ERRATA S4, ERRATA J1-J4, ERRATA K, I, J, ERRATA section S, ERRATA.md I3
    re.compile(rf"\bERRATA(?:\.md)?(?:\s+sections?)?\s+({_list(_ID)})(?!\w)"),
    # (E5), (E2, E3), (E1: ...), (R1-R6)
    re.compile(rf"\(\s*({_list(_IDN)})\s*(?=[):;,])"),
    # the last item of a parenthetical list: (-4.17, -95.8, E7)
    re.compile(rf",\s*({_IDN})\s*\)"),
    # a comment that is only ids: "# I1", "# S1-S4"
    re.compile(rf"#\s*({_list(_IDN)})\s*$", re.M),
    # a link into the file: errata.md#s4
    re.compile(r"errata\.md#([A-Za-z][0-9]{0,2})(?![0-9A-Za-z])"),
)
_RANGE = re.compile(rf"^({_ID}){_SEP}([A-Z]?)([0-9]{{1,2}})$")


def expand(token: str) -> list[str]:
    """'S1-S4' -> ['S1', 'S2', 'S3', 'S4'], 'J2' -> ['J2'], 'K' -> ['K']; a malformed range
    (letters differ, or backwards) is returned as itself, so it fails to resolve."""
    token = token.strip()
    m = _RANGE.match(token)
    if not m:
        return [token.upper()]
    start, letter, end = m.group(1), m.group(2), int(m.group(3))
    head, first = start[0], start[1:]
    if not first or (letter and letter != head) or int(first) > end:
        return [token]
    return [f"{head}{i}" for i in range(int(first), end + 1)]


def citations_in_text(text: str) -> set[str]:
    """Every erratum id that ``text`` cites, ranges expanded."""
    found = set()
    for pattern in _CITATION_PATTERNS:
        for m in pattern.finditer(text):
            for part in re.split(r"\s*(?:,|/|&|\band\b)\s*", m.group(1)):
                if part:
                    found.update(expand(part))
    return found


def _python_prose(source: str) -> list[str]:
    """The comments and string literals of a Python source (ids are cited there, never in code:
    ``I3 = np.eye(3)`` is not a citation)."""
    kinds = {tokenize.COMMENT, tokenize.STRING}
    if hasattr(tokenize, "FSTRING_MIDDLE"):          # Python >= 3.12 splits f-strings
        kinds.add(tokenize.FSTRING_MIDDLE)
    return [tok.string for tok in tokenize.generate_tokens(io.StringIO(source).readline) if tok.type in kinds]


def citations_in_file(path: Path) -> set[str]:
    text = path.read_text(encoding="utf-8")
    if path.suffix == ".py":
        return set().union(*(citations_in_text(chunk) for chunk in _python_prose(text)))
    return citations_in_text(text)


def cited_ids(root: Path = ROOT) -> dict[str, list[str]]:
    """id -> the files (relative paths) that cite it, over CITING_DIRS."""
    where: dict[str, list[str]] = {}
    for top in CITING_DIRS:
        for path in sorted((root / top).rglob("*")):
            if not path.is_file() or "__pycache__" in path.parts:
                continue
            if path.suffix != ".py" and path.suffix not in TEXT_SUFFIXES:
                continue
            for cid in citations_in_file(path):
                where.setdefault(cid, []).append(str(path.relative_to(root)))
    return where


_HEADING = re.compile(r"^(#{2,4})\s+([A-Z][0-9]{0,2})\s+[—–-]\s+\S", re.M)


def errata_headings(text: str | None = None) -> list[tuple[int, str]]:
    """(level, id) of every id heading of docs/errata.md, in order."""
    text = ERRATA.read_text(encoding="utf-8") if text is None else text
    return [(len(m.group(1)), m.group(2)) for m in _HEADING.finditer(text)]


def unresolved(ids, headings) -> list[str]:
    known = {h for _, h in headings}
    return sorted(i for i in ids if i not in known)


def test_every_cited_erratum_resolves_to_a_heading():
    cited = cited_ids()
    assert len(cited) >= 20, f"the citation scan found only {sorted(cited)}: is it still looking?"
    missing = unresolved(cited, errata_headings())
    assert not missing, "erratum ids cited in code with no heading in docs/errata.md: " + "; ".join(
        f"{i} (in {', '.join(cited[i])})" for i in missing)


def test_a_made_up_id_does_not_resolve():
    headings = errata_headings()
    text = 'raise ValueError("x (ERRATA Z9)")  # see ERRATA S4, ERRATA S98-S99 and (Q7)'
    ids = set().union(*(citations_in_text(c) for c in _python_prose(text)))
    assert ids == {"Z9", "S4", "S98", "S99", "Q7"}
    assert unresolved(ids, headings) == ["Q7", "S98", "S99", "Z9"]


@pytest.mark.parametrize("text, ids", [
    ("(paper eqs. 14-24; ERRATA J1-J4, S1-S4).", {f"J{i}" for i in range(1, 5)} | {f"S{i}" for i in range(1, 5)}),
    ("Kinematics (paper section 2.1, ERRATA K, I, J).", {"K", "I", "J"}),
    ("ERRATA section S: ds/dt = -law(s)", {"S"}),
    ("read as ERRATA.md says (E1-E7).", {f"E{i}" for i in range(1, 8)}),
    ("over 8 s (E4), then hold; f_dis on joints 1-3 (E6)", {"E4", "E6"}),
    ("# q6 = -pi/2 (E1: the printed -pi is outside Table 1's range)", {"E1"}),
    ("[0.2 t^3 mm, 7 t^3 mm] (E2, E3)", {"E2", "E3"}),
    ("The poles (-4.17, -95.8, E7) do not depend", {"E7"}),
    ("# I1", {"I1"}),
    ("(ERRATA R1-R6)", {f"R{i}" for i in range(1, 7)}),
    ("ERRATA S1–S3 and R2..R3", {"S1", "S2", "S3", "R2", "R3"}),
    ("stable above 1.8 ms: see ERRATA S4.", {"S4"}),
    ("ERRATA Sx is no id", set()),
    ("see docs/errata.md#p2", {"P2"}),
    ("PRRPPR (P R R P P R: lift, luff)", set()),
    ("Inputs: x_d (6: task coordinates), F_f (3, N)", set()),
    ("ERRATA.md records each one", set()),
])
def test_citation_patterns(text, ids):
    assert citations_in_text(text) == ids


def test_code_is_not_read_as_citation():
    source = "I3 = np.eye(3)\nC[0:3, 0:3] = I3   # x_d = x_r + e\nf(a, I3)\n"
    assert set().union(*(citations_in_text(c) for c in _python_prose(source))) == set()


def test_a_bad_range_does_not_resolve():
    assert expand("S4-S1") == ["S4-S1"]
    assert expand("S1-R3") == ["S1-R3"]
    assert expand("S1-3") == ["S1", "S2", "S3"]


def test_errata_headings_are_unique_grouped_and_complete():
    headings = errata_headings()
    ids = [h for _, h in headings]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    assert not dup, f"duplicate erratum headings: {dup}"
    groups = {h for level, h in headings if len(h) == 1}
    assert {h[0] for h in ids} <= groups, "an erratum id without its section heading"
    # the ids of the interpretation log the project started from, so citations written against it resolve
    expected = ({f"K{i}" for i in range(1, 6)} | {f"I{i}" for i in range(1, 7)} | {f"J{i}" for i in range(1, 5)}
                | {f"S{i}" for i in range(1, 8)} | {f"E{i}" for i in range(1, 8)} | {f"R{i}" for i in range(1, 7)}
                | {f"P{i}" for i in range(1, 4)})
    assert not expected - set(ids), f"missing errata sections: {sorted(expected - set(ids))}"


def test_docs_index_links_resolve():
    index = (ROOT / "docs" / "README.md").read_text(encoding="utf-8")
    for target in re.findall(r"\]\(([^)#:]+)(?:#[^)]*)?\)", index):
        if target.endswith(".md") and target != "readings.md":     # readings.md lands from another branch
            assert (ROOT / "docs" / target).is_file(), f"docs/README.md links to a missing {target}"


# --- (b) docstrings --------------------------------------------------------------------------------

def public_modules() -> list[str]:
    """Every module of PACKAGES (``__main__`` modules are skipped: importing them runs the CLI)."""
    names = []
    for pkg_name in PACKAGES:
        pkg = importlib.import_module(pkg_name)
        names.append(pkg_name)
        for info in pkgutil.walk_packages(pkg.__path__, pkg_name + "."):
            if info.name.rsplit(".", 1)[-1] != "__main__":
                names.append(info.name)
    return names


def _own_doc(obj) -> str | None:
    doc = obj.__dict__.get("__doc__") if inspect.isclass(obj) else obj.__doc__
    if inspect.isclass(obj) and dataclasses.is_dataclass(obj) and doc and doc.startswith(obj.__name__ + "("):
        return None     # the signature dataclasses writes when there is no docstring
    return doc if doc and doc.strip() else None


def public_objects():
    """(module name, name, object) of every public function and class defined in PACKAGES."""
    for mod_name in public_modules():
        mod = importlib.import_module(mod_name)
        for name, obj in vars(mod).items():
            if name.startswith("_") or not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", None) == mod_name:
                yield mod_name, name, obj


def missing_docstrings() -> list[str]:
    return sorted(f"{m}:{n}" for m, n, obj in public_objects() if _own_doc(obj) is None)


def entry_points() -> dict[str, list[tuple[str, object]]]:
    found = {name: [] for name in ENTRY_POINTS}
    for m, n, obj in public_objects():
        if n in found and inspect.isfunction(obj):
            found[n].append((m, obj))
    return found


def undocumented_entry_points() -> list[str]:
    bad = []
    for name, defs in entry_points().items():
        for mod_name, obj in defs:
            doc = _own_doc(obj) or ""
            lacks = [s for s in ("Args", "Returns") if not re.search(rf"^\s*{s}:\s*$", doc, re.M)]
            if lacks:
                bad.append(f"{mod_name}:{name} (no {' / '.join(lacks)})")
    return sorted(bad)


def test_the_walk_sees_the_packages_and_entry_points():
    mods = public_modules()
    assert "heavyarm.systems.kinematics" in mods and len(mods) >= 10, mods
    assert sum(1 for _ in public_objects()) >= 40
    absent = [n for n, defs in entry_points().items() if not defs]
    assert not absent, f"entry points not found in {PACKAGES}: {absent}"


def test_every_public_function_and_class_has_a_docstring():
    missing = missing_docstrings()
    assert not missing, f"{len(missing)} without a docstring: " + ", ".join(missing)


def test_entry_points_document_args_and_returns():
    bad = undocumented_entry_points()
    assert not bad, "entry points without Args:/Returns: sections: " + ", ".join(bad)


if __name__ == "__main__":      # python tests/test_docs.py: print the lists
    print("cited:", ", ".join(sorted(cited_ids())))
    print("unresolved:", unresolved(cited_ids(), errata_headings()))
    print("missing docstrings:", *missing_docstrings(), sep="\n  ")
    print("entry points without Args/Returns:", *undocumented_entry_points(), sep="\n  ")
