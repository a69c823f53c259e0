"""Committed reports are the same files on another CPU: the numbers a report stores are rounded
(metrics to 10 significant digits, the bound-(40) summary to 6) so that the last-bit differences of
another machine's eigensolver or FFT do not reach them, and a rewrite that reproduces a report keeps
its provenance line, so `heavyarm compare paper` leaves `git status` clean.

"Another CPU" is stood in for by a second, independent method for the same quantity (LAPACK's
divide-and-conquer against its QL eigensolver; a complex FFT against the real one): their results differ in
the last bits, as another machine's vectorised kernels do, and the stored numbers must not."""
import math
import shutil

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from heavyarm.diagrams import load_scenario, simulate
from heavyarm.diagrams.run.metrics import HF_CUTOFF, STORED_DIGITS, high_frequency_share, stable
from heavyarm.diagrams.run.simulation import LYAPUNOV_DIGITS, lyapunov_summary


def digits(x: float) -> int:
    """Significant digits of x's shortest repr."""
    m = repr(abs(x)).split("e")[0].replace(".", "").lstrip("0")
    return len(m.rstrip("0")) or 1


def floats(tree):
    if isinstance(tree, float):
        yield tree
    elif isinstance(tree, dict):
        for v in tree.values():
            yield from floats(v)
    elif isinstance(tree, (list, tuple)):
        for v in tree:
            yield from floats(v)


@pytest.fixture(scope="module")
def run():
    scenario = load_scenario("paper", overrides={"duration": 1.5})
    return scenario, simulate(scenario, "sign")


def test_every_stored_number_is_rounded(run):
    _, r = run
    stored = [x for x in floats(r.metrics.to_dict()) if math.isfinite(x)]
    assert len(stored) > 30 and max(digits(x) for x in stored) <= STORED_DIGITS
    assert max(digits(x) for x in floats(r.lyapunov)) <= LYAPUNOV_DIGITS
    v = r["V"][r["V"] != 0]
    assert np.all(np.abs(v - np.array([float(f"{x:.{STORED_DIGITS}g}") for x in v])) <= 4e-16 * np.abs(v))


def test_the_bound_40_summary_is_the_same_with_another_eigensolver_and_summation(run, monkeypatch):
    """D_x's eigenvalues by LAPACK's QL/QR driver instead of numpy's divide-and-conquer,
    V = 1/2 s^T D_x s contracted in another order, and D_x itself one ulp off (the compiled chain's
    last bits on another CPU): the raw numbers move in their last bits; the stored summary does not."""
    import scipy.linalg  # noqa: F401
    from heavyarm.systems import stability
    scenario, r = run
    assert scenario.sliding_mode.reaching_scale == "force"     # D_x is the task inertia along the run
    summary = lambda: lyapunov_summary(scenario, r)                # noqa: E731
    raw = {}
    real_check = stability.lyapunov_check

    def keep_raw(*a, **k):
        if raw and k.get("mass_matrices") is not None:     # the second run: D(q) one ulp off, as another
            D = k["mass_matrices"]                          # CPU's compiled chain may give it
            k = {**k, "mass_matrices": lambda q: np.nextafter(D(q), np.inf)}
        c = real_check(*a, **k)
        raw.setdefault("runs", []).append((c.lam, c.V_max_after, c.bound))
        return c
    monkeypatch.setattr("heavyarm.diagrams.run.simulation.lyapunov_check", keep_raw)
    first = summary()
    real_einsum = np.einsum
    def other_eigvalsh(a):
        a = np.asarray(a)
        n = a.shape[-1]
        return np.array([scipy.linalg.eigh(m, eigvals_only=True, driver="ev")
                         for m in a.reshape(-1, n, n)]).reshape(a.shape[:-1])
    monkeypatch.setattr(np.linalg, "eigvalsh", other_eigvalsh)
    def other_einsum(spec, *ops, **k):     # V = 1/2 s^T D s as a batched matmul: another summation order
        if spec == "ki,kij,kj->k":
            sk, Dk, sk2 = (np.asarray(o) for o in ops)
            return (np.matmul(np.matmul(sk[:, None, :], Dk), sk2[:, :, None]))[:, 0, 0]
        return real_einsum(spec, *ops, **k)
    monkeypatch.setattr(np, "einsum", other_einsum)
    second = summary()
    monkeypatch.undo()
    (lam1, v1, b1), (lam2, v2, b2) = raw["runs"]
    assert (lam1, v1, b1) != (lam2, v2, b2)                  # the raw numbers differ
    assert first == second == r.lyapunov                     # the stored ones do not


def test_the_stored_high_frequency_share_is_the_same_with_another_fft(run):
    _, r = run
    t, tau = r.t, r["tau"]
    dt = float(np.median(np.diff(t)))
    real, complex_fft = np.fft.rfft, np.fft.fft
    differ = 0
    for i in range(6):
        u = tau[t >= 1.0, i]
        a = high_frequency_share(u, dt, HF_CUTOFF)
        np.fft.rfft = lambda x: complex_fft(x)[: len(x) // 2 + 1]     # a complex FFT, halved
        try:
            b = high_frequency_share(u, dt, HF_CUTOFF)
        finally:
            np.fft.rfft = real
        differ += a != b
        assert stable(a) == stable(b)
    assert differ > 0                                     # the two FFTs do differ before rounding


@settings(max_examples=200, deadline=None)
@given(x=st.floats(1e-12, 1e9), ulps=st.integers(-8, 8))
def test_a_few_ulps_almost_never_reach_the_tenth_digit(x, ulps):
    y = x * (1 + ulps * 2.0 ** -52)
    a, b = stable(x), stable(y)
    # Equal unless x lies within a few ulps of a rounding boundary of the 10th digit (then one step).
    assert a == b or abs(a - b) <= 1.01 * 10 ** (math.floor(math.log10(abs(x))) - STORED_DIGITS + 1)


def test_rewriting_a_report_that_reproduces_keeps_every_byte_and_its_provenance(tmp_path):
    from heavyarm.diagrams.report.compare import keep_provenance, write_report
    scenario = load_scenario("paper", overrides={"duration": 0.3})
    r = simulate(scenario, "computed_torque")
    out = tmp_path / "rep"
    write_report({"computed_torque": r}, scenario, out)
    md = (out / "report.md").read_text()
    date = next(x for x in md.splitlines() if x.startswith("Provenance: ")).split("written ")[1].split(" on ")[0]
    for name in ("report.md", "report.html"):          # as if written long ago, on another machine
        p = out / name
        p.write_text(p.read_text().replace(date, "1999-01-01 00:00 UTC"))
    before = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    write_report({"computed_torque": r}, scenario, out)             # the same run again
    after = {p.relative_to(out): p.read_bytes() for p in out.rglob("*") if p.is_file()}
    assert after == before                                           # git status: clean
    # A report with any other byte changed gets the new provenance line.
    other = tmp_path / "other"
    shutil.copytree(out, other)
    (other / "metrics.json").write_text((other / "metrics.json").read_text().replace("0", "1", 1))
    fresh = (out / "report.md").read_text().replace("1999-01-01 00:00 UTC", date)
    (out / "report.md").write_text(fresh)
    assert not keep_provenance(other, out) and (out / "report.md").read_text() == fresh


def test_the_diagram_svg_carries_no_running_element_ids():
    """graphviz numbers edges in the dot text's order, which Drake does not keep between processes (a
    fresh clone's main command gave id="edge15" where the committed file had id="edge18", the same
    picture): the written SVG has no such ids, and keeps everything else."""
    from heavyarm.diagrams.report.diagram import stable_svg
    svg = b'<g id="graph0" class="graph"><g id="node3" class="node"><title>a</title></g>' \
          b'<g id="edge18" class="edge"><title>a:e&#45;&gt;b:w</title><path d="M1,2"/></g><g id="clust2"/></g>'
    assert stable_svg(svg) == b'<g class="graph"><g class="node"><title>a</title></g>' \
        b'<g class="edge"><title>a:e&#45;&gt;b:w</title><path d="M1,2"/></g><g/></g>'
    import pathlib
    committed = pathlib.Path(__file__).parents[1] / "reports" / "paper" / "figures" / "diagram_ipsmc.svg"
    assert b' id="edge' not in committed.read_bytes()


def test_the_diagram_text_is_the_same_after_any_number_of_earlier_builds():
    """Drake names a diagram's nodes by system ids that count every system the process built before
    (the committed SVG said s284 where a process with two fewer earlier systems says s278), and lists
    the edges in no fixed order: ``stable_dot`` numbers the ids in their order of appearance and sorts
    the edges, so the same diagram is the same text; every label, port and edge is kept (the text with
    ids blanked and lines sorted equals Drake's own)."""
    import re
    from heavyarm.diagrams.recipe.figure5 import build
    from heavyarm.diagrams.report.diagram import diagram_graphviz
    from heavyarm.diagrams.scenario import load_scenario
    s = load_scenario("paper")
    first = diagram_graphviz(s, "ipsmc")
    for _ in range(3):
        build(s, "impedance")           # systems built in between move Drake's ids on
    raw = build(s, "ipsmc", fused=False).diagram.GetGraphvizString(max_depth=1)
    again = diagram_graphviz(s, "ipsmc")
    assert again == first and raw != first
    assert first.startswith("digraph _0 {")

    def blank(text):
        return sorted(re.sub(r"(?<![A-Za-z0-9_])(_|s|cluster)\d+(?![0-9])", r"\1#", text).split("\n"))
    assert blank(first) == blank(raw)
