"""The command line never destroys what the user has, fails before the work, and exits honestly (issue 9).

Subprocess tests run ``python -m heavyarm.diagrams.cli`` in a scratch folder with short simulations
(one controller, a fraction of a second).
"""
import hashlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from heavyarm.diagrams.cli.main import build_parser, controller_list, UsageError
from heavyarm.diagrams import output
from heavyarm.diagrams.output import MARKER, TMP_TAG, OutputError

ROOT = Path(__file__).resolve().parents[1]
SHORT = ["--controllers", "ipsmc", "--duration", "0.3"]


def cli(*args, cwd, env=None, timeout=300):
    return subprocess.run([sys.executable, "-m", "heavyarm.diagrams.cli", *map(str, args)], cwd=cwd,
                          capture_output=True, text=True, timeout=timeout, env={**os.environ, **(env or {})},
                          umask=0o022)


def snapshot(root: Path) -> dict:
    """Every path below ``root`` with its mode and content hash (a byte-for-byte picture)."""
    out = {}
    for p in sorted(root.rglob("*")):
        st = p.lstat()
        out[str(p.relative_to(root))] = (st.st_mode, hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None)
    return out


def one_error_line(p, *needles):
    lines = p.stderr.strip().splitlines()
    assert p.returncode == 2, p.stderr
    assert len(lines) == 1 and lines[0].startswith("heavyarm: error: ") and "Traceback" not in p.stderr, p.stderr
    for n in needles:
        assert n in lines[0], lines[0]
    return lines[0]


def temporaries(folder: Path) -> list[str]:
    return [p.name for p in folder.iterdir() if TMP_TAG in p.name]


# ---------------------------------------------------------------------------------------------------------
# Rule 1: only new folders or our own reports; rule 3: refused before any simulation

def test_a_foreign_folder_and_a_file_survive_byte_for_byte(tmp_path):
    thesis = tmp_path / "thesis"
    (thesis / "chapters").mkdir(parents=True)
    (thesis / "chapters" / "one.tex").write_text("\\chapter{One}\n")
    (thesis / "notes.md").write_bytes(b"\x00\x01 binary too")
    (tmp_path / "results.txt").write_text("my numbers\n")
    (tmp_path / "paper").write_text("a stray file called paper: [not a scenario\n")  # must not shadow `paper`
    before = snapshot(tmp_path)
    start = time.perf_counter()
    p = cli("compare", "paper", "--out", thesis, *SHORT, cwd=tmp_path)
    one_error_line(p, str(thesis), "is not a heavyarm report")
    p = cli("compare", "paper", "--out", "results.txt", *SHORT, cwd=tmp_path)
    one_error_line(p, "results.txt", "is a file")
    p = cli("run", "paper", "--out", "thesis", "--duration", "0.3", cwd=tmp_path)
    one_error_line(p, "thesis")
    p = cli("play", "paper", "--html", "results.txt", "--duration", "0.3", cwd=tmp_path)
    one_error_line(p, "results.txt", "not written by heavyarm")
    assert time.perf_counter() - start < 60      # four refusals, no simulation among them
    assert snapshot(tmp_path) == before


def test_a_scenario_name_that_is_a_path_is_refused(tmp_path):
    (tmp_path / "urdf").mkdir()
    (tmp_path / "urdf" / "arm.urdf").write_text("<robot/>")
    (tmp_path / "evil.yaml").write_text('base: paper\nname: "../urdf"\n')
    (tmp_path / "sub").mkdir()
    before = snapshot(tmp_path)
    p = cli("compare", "../evil.yaml", *SHORT, cwd=tmp_path / "sub")
    one_error_line(p, "evil.yaml: name = '../urdf': must be a file-name slug")
    assert snapshot(tmp_path) == before


@pytest.mark.parametrize("args,needle", [
    (["compare", "paper", "--duration", "nan"], "--duration: duration = nan: must be a finite number"),
    (["compare", "paper", "--duration", "1e9"], "--duration: duration = 1000000000.0: must be in (0, 3600] s"),
    (["compare", "paper", "--set", "sliding_mode.Lamda=40"], "--set: sliding_mode.Lamda = 40: unknown key"),
    (["compare", "paper", "--set", "seed=-3"], "--set: seed = -3: must be in [0, 4294967295]"),
    (["compare", "paper", "--controllers", "ipsmc", "pid"], "unknown controller 'pid'"),
    (["compare", "paper", "--out", "no/such/parent"], "parent folder"),
    (["compare", "paper", "--set", "time_step=1e-5", "--duration", "3600"], "the logs would take about"),
    (["play", "paper", "--fps", "0"], "--fps = 0: must be in [1, 120]"),
    (["play", "paper", "--serve-seconds", "-1"], "--serve-seconds = -1: must be in"),
    (["bench", "--repeat", "0"], "--repeat = 0: must be in [1, 100]"),
    (["tune", str(Path(__file__).parents[1] / "docs/studies/tuned.yaml"), "--seed", "-1"],
     "--seed = -1: must be in [0, 4294967295]"),
    (["run", "nonesuch"], "nonesuch: no such scenario"),
    (["run", "paper", "--duration", "ten"], "invalid float value: 'ten'"),
])
def test_bad_input_is_one_line_exit_2_and_writes_nothing(tmp_path, args, needle):
    p = cli(*args, cwd=tmp_path)
    one_error_line(p, needle)
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------------------------------------------
# Rules 1, 2 and 6 on real runs: a report is replaced, a crash or Ctrl-C leaves the old one

def test_a_report_is_replaced_and_a_crash_or_ctrl_c_leaves_the_old_one(tmp_path):
    rep = tmp_path / "rep"
    p = cli("compare", "paper", "--out", rep, *SHORT, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert (rep / MARKER).read_text().startswith("heavyarm report")
    assert "duration: 0.3" in (rep / "scenario.yaml").read_text()          # exactly what ran
    claims = [line for line in (rep / "report.md").read_text().splitlines() if line.startswith(("| X error",
                                                                                                "| Y error", "| Z error"))]
    assert len(claims) == 3 and all("not evaluated" in line and "agrees" not in line for line in claims)
    assert oct(rep.stat().st_mode & 0o777) == oct(0o755)                    # the umask, not mkdtemp's 0700
    assert "\r" not in p.stderr and "Meshcat listening" not in p.stderr + p.stdout
    assert [l.split()[0] for l in p.stderr.splitlines() if "simulated in" in l] == ["ipsmc"]
    assert "writing the report" in p.stderr
    old = snapshot(rep)

    # a crash while writing: the old report stays whole, the temporary goes
    p = cli("compare", "paper", "--out", rep, *SHORT, cwd=tmp_path, env={output.TEST_HOOK: "crash"})
    assert p.returncode == 1 and "simulated crash" in p.stderr
    assert snapshot(rep) == old and temporaries(tmp_path) == []

    # Ctrl-C while writing: exit 130, one line, the old report whole, no temporary
    proc = subprocess.Popen([sys.executable, "-m", "heavyarm.diagrams.cli", "compare", "paper", "--out", str(rep),
                             *SHORT], cwd=tmp_path, stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True,
                            env={**os.environ, output.TEST_HOOK: "pause"})
    for line in proc.stderr:
        if "waiting before the output is moved in" in line:
            break
    assert temporaries(tmp_path), "the new report should be staged beside the old one"
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert err.strip().splitlines() == ["heavyarm: interrupted (Ctrl-C); nothing half-written was left"]
    assert snapshot(rep) == old and temporaries(tmp_path) == []

    # a stale temporary of ours from a killed process goes; a look-alike that is not ours stays
    stale = tmp_path / f".rep{TMP_TAG}999999999-dead"
    stale.mkdir()
    (stale / MARKER).write_text("heavyarm report\n")
    lookalike = tmp_path / f".rep{TMP_TAG}999999999-mine"
    lookalike.mkdir()
    (lookalike / "work.txt").write_text("not heavyarm's")
    (rep / "extra.txt").write_text("inside our own report: replaced with it")
    p = cli("compare", "paper", "--out", rep, "--controllers", "computed_torque", "--duration", "0.2",
            "--set", "seed=7", cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    assert not (rep / "extra.txt").exists() and (rep / "series_computed_torque.npz").is_file()
    assert not (rep / "series_ipsmc.npz").exists()
    text = (rep / "scenario.yaml").read_text()
    assert "duration: 0.2" in text and "seed: 7" in text
    assert temporaries(tmp_path) == [lookalike.name] and (lookalike / "work.txt").is_file()


def test_ctrl_c_during_the_simulations_exits_130_and_writes_nothing(tmp_path):
    proc = subprocess.Popen([sys.executable, "-m", "heavyarm.diagrams.cli", "compare", "paper", "--out", "rep",
                             "--controllers", "computed_torque", "ipsmc", "--duration", "8"], cwd=tmp_path,
                            stderr=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    for line in proc.stderr:         # the first run's line: the second run is under way
        if "simulated in" in line:
            break
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    assert err.strip().splitlines()[-1] == "heavyarm: interrupted (Ctrl-C); nothing half-written was left"
    assert "Traceback" not in err and list(tmp_path.iterdir()) == []


def test_a_diverged_run_exits_3_says_why_and_still_writes_the_report(tmp_path):
    p = cli("run", "paper_si_literal", "--duration", "2", cwd=tmp_path)
    assert p.returncode == 3, p.stderr
    reason = [line for line in p.stderr.splitlines() if line.startswith("heavyarm: ipsmc diverged: ")]
    assert len(reason) == 1 and " at t = " in reason[0] and "diverged: diverged" not in reason[0]
    assert "DIVERGED" in p.stdout
    p = cli("compare", "paper_si_literal", "--controllers", "ipsmc", "--duration", "2", cwd=tmp_path)
    assert p.returncode == 3, p.stderr
    md = (tmp_path / "reports" / "paper_si_literal" / "report.md").read_text()
    why = reason[0].split("diverged: ", 1)[1]
    assert "## Runs that diverged" in md and why in md


def test_help_documents_the_exit_codes():
    text = build_parser().format_help()
    for code in ("0 ", "2 ", "3 ", "130"):
        assert f"\n  {code}" in text
    readme = (ROOT / "README.md").read_text()
    assert "| 130 |" in readme and "| 3 |" in readme


# ---------------------------------------------------------------------------------------------------------
# Command-line details, in process

def test_controllers_space_or_comma_separated_and_deduplicated():
    assert controller_list(["ipsmc", "power"]) == controller_list(["ipsmc,power"]) == ["ipsmc", "power"]
    assert controller_list(["ipsmc,power", "ipsmc", "power,sign"]) == ["ipsmc", "power", "sign"]
    args = build_parser().parse_args(["compare", "paper", "--controllers", "ipsmc", "power", "--set", "seed=1",
                                      "--set", "sliding_mode.Lambda=40"])
    assert controller_list(args.controllers) == ["ipsmc", "power"]
    assert args.overrides == ["seed=1", "sliding_mode.Lambda=40"]
    with pytest.raises(UsageError):
        controller_list([","])


def test_progress_uses_carriage_returns_only_on_a_terminal():
    import io
    from heavyarm.diagrams.cli.main import Progress

    class Result:
        t, wall_time, success, message = [0.0, 1.0], 0.5, True, "finished"

    class Tty(io.StringIO):
        def isatty(self):
            return True
    for stream, tty in ((io.StringIO(), False), (Tty(), True)):
        p = Progress(stream)
        for t in (0.5, 1.0):
            p("ipsmc", t, 1.0)
        p.done("ipsmc", Result())
        text = stream.getvalue()
        assert ("\r" in text) == tty
        assert text.count("\n") == 1 and "ipsmc" in text.splitlines()[-1]


def test_staging_permissions_follow_the_umask(tmp_path):
    old = os.umask(0o027)
    try:
        with output.report_folder(tmp_path / "r") as tmp:
            (tmp / "a.txt").write_text("x")
    finally:
        os.umask(old)
    assert oct((tmp_path / "r").stat().st_mode & 0o777) == oct(0o750)
    assert oct((tmp_path / "r" / "a.txt").stat().st_mode & 0o777) == oct(0o640)


def test_an_error_while_writing_removes_the_temporary_and_keeps_the_old(tmp_path):
    with output.report_folder(tmp_path / "r") as tmp:
        (tmp / "v").write_text("1")
    with pytest.raises(ZeroDivisionError):
        with output.report_folder(tmp_path / "r") as tmp:
            (tmp / "v").write_text("2")
            1 / 0
    assert (tmp_path / "r" / "v").read_text() == "1" and sorted(os.listdir(tmp_path)) == ["r"]
    with output.report_folder(tmp_path / "r") as tmp:
        (tmp / "v").write_text("3")
    assert (tmp_path / "r" / "v").read_text() == "3" and sorted(os.listdir(tmp_path)) == ["r"]


def test_report_writer_crash_mid_write_keeps_the_old_report(tmp_path, monkeypatch):
    from heavyarm.diagrams import load_scenario, simulate
    from heavyarm.diagrams.report import compare as report
    s = load_scenario("paper", overrides={"duration": 0.05})
    results = {"ipsmc": simulate(s, "ipsmc")}
    report.write_report(results, s, tmp_path / "r")
    before = snapshot(tmp_path / "r")

    def boom(*a, **k):
        raise RuntimeError("disk full while drawing the figures")
    monkeypatch.setattr(report, "_figures", boom)
    with pytest.raises(RuntimeError):
        report.write_report(results, s, tmp_path / "r")
    assert snapshot(tmp_path / "r") == before and sorted(os.listdir(tmp_path)) == ["r"]


def test_playback_file_only_new_or_ours(tmp_path):
    mine = output.write_html(tmp_path / "play.html", "<html><head></head><body>1</body></html>")
    assert output.HTML_MARKER in mine.read_text()
    output.write_html(mine, "<html><head></head><body>2</body></html>")     # ours: replaced
    assert "2" in mine.read_text() and sorted(os.listdir(tmp_path)) == ["play.html"]
    (tmp_path / "user.html").write_text("<html>my page</html>")
    with pytest.raises(OutputError, match="not written by heavyarm"):
        output.write_html(tmp_path / "user.html", "<html></html>")
    assert (tmp_path / "user.html").read_text() == "<html>my page</html>"
    with pytest.raises(OutputError, match="is a folder"):
        output.write_html(tmp_path, "<html></html>")


def test_a_symlink_is_refused(tmp_path):
    (tmp_path / "real").mkdir()
    (tmp_path / "link").symlink_to(tmp_path / "real")
    with pytest.raises(OutputError, match="symbolic link"):
        output.check_folder(tmp_path / "link")


WATCH = """
import os, sys, time
path, stop = sys.argv[1], sys.argv[2]
seen = missing = 0
while not os.path.exists(stop):
    seen += 1
    if not os.path.exists(path):
        missing += 1
print(seen, missing)
"""


def test_replacing_a_report_never_leaves_the_path_empty(tmp_path):
    out, stop = tmp_path / "r", tmp_path / "stop"
    with output.report_folder(out) as tmp:
        (tmp / "v").write_text("0")
    watcher = subprocess.Popen([sys.executable, "-c", WATCH, str(out / "v"), str(stop)], stdout=subprocess.PIPE,
                               text=True)       # another process looks at the path all the time
    try:
        time.sleep(0.3)
        for i in range(1, 300):
            with output.report_folder(out) as tmp:
                (tmp / "v").write_text(str(i))
    finally:
        stop.write_text("")
        seen, missing = map(int, watcher.communicate(timeout=30)[0].split())
    assert seen > 1000 and missing == 0, (seen, missing)
    assert (out / "v").read_text() == "299" and sorted(os.listdir(tmp_path)) == ["r", "stop"]


def test_temporaries_are_ignored_by_git(tmp_path):
    name = f".paper{TMP_TAG}12345-abcd1234"
    for path in (name, f"reports/{name}"):
        assert subprocess.run(["git", "check-ignore", "--no-index", "-q", path], cwd=ROOT).returncode == 0, path


def test_a_stale_playback_temporary_is_removed_and_a_look_alike_kept(tmp_path):
    ours = tmp_path / f".p.html{TMP_TAG}999999999-aaaa"
    ours.write_text(output.mark_html("<html><head></head></html>"))
    theirs = tmp_path / f".p.html{TMP_TAG}999999999-bbbb"
    theirs.write_text("someone else's file")
    running = tmp_path / f".p.html{TMP_TAG}{os.getpid()}-cccc"     # a live process's temporary
    running.write_text(output.mark_html("<html><head></head></html>"))
    output.write_html(tmp_path / "p.html", "<html><head></head></html>")
    assert sorted(os.listdir(tmp_path)) == sorted(["p.html", theirs.name, running.name])
