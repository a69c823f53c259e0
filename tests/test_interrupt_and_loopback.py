"""Ctrl-C in a terminal (SIGINT to the whole process group) gives one line and exit 130 from every
process, and every server listens where it is told: 127.0.0.1 by default (Meshcat, the local cluster
and its dashboard), and the docs' external-cluster commands on the address they give.  Real processes
throughout: the CLI in its own process group, a real LocalCluster, real `dask scheduler`/`dask worker`."""
import os
import re
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import psutil
import pytest

from heavyarm.diagrams.studies.sweep import RESULTS, read_rows

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-m", "heavyarm.diagrams.cli"]
DASK = str(Path(sys.executable).with_name("dask"))


class Watched:
    """A CLI process in its own process group (as a terminal's foreground job), stderr collected."""

    def __init__(self, args, cwd):
        self.proc = subprocess.Popen([*CLI, *args], cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                                     text=True, start_new_session=True)
        self.err, self.out = [], []
        threading.Thread(target=self._read, args=(self.proc.stderr, self.err), daemon=True).start()
        threading.Thread(target=self._read, args=(self.proc.stdout, self.out), daemon=True).start()

    @staticmethod
    def _read(stream, into):
        for line in stream:
            into.append(line)

    def wait_for(self, text: str, timeout=180.0):
        deadline = time.time() + timeout
        while time.time() < deadline:
            if any(text in x for x in self.err + self.out):
                return
            if self.proc.poll() is not None:
                break
            time.sleep(0.05)
        raise AssertionError(f"never saw {text!r}: {''.join(self.err)}")

    def family(self) -> list[psutil.Process]:
        return [psutil.Process(self.proc.pid), *psutil.Process(self.proc.pid).children(recursive=True)]

    def ctrl_c(self, timeout=60.0):
        """SIGINT to the whole process group, as a terminal's Ctrl-C; returns (rc, stderr, processes)."""
        family = self.family()
        os.killpg(self.proc.pid, signal.SIGINT)
        rc = self.proc.wait(timeout=timeout)
        time.sleep(0.5)
        return rc, "".join(self.err), family


def assert_one_line_and_all_gone(rc, stderr, family):
    assert rc == 130, stderr
    assert "Traceback" not in stderr and "KeyboardInterrupt" not in stderr, stderr
    said = [x for x in stderr.splitlines() if x.startswith("heavyarm:")]
    assert said == ["heavyarm: interrupted (Ctrl-C); nothing half-written was left"], stderr
    deadline = time.time() + 20
    while time.time() < deadline and any(p.is_running() and p.status() != psutil.STATUS_ZOMBIE for p in family):
        time.sleep(0.2)
    left = [p.pid for p in family if p.is_running() and p.status() != psutil.STATUS_ZOMBIE]
    assert not left, f"processes left running after Ctrl-C: {left}"


def test_ctrl_c_during_a_sweep_on_a_local_cluster(tmp_path):
    spec = tmp_path / "s.yaml"
    spec.write_text("name: s\nbase: paper\ncontrollers: [computed_torque, impedance]\nduration: 3.0\n"
                    "replications: 4\n")
    w = Watched(["sweep", str(spec), "--out", str(tmp_path / "out"), "--workers", "2"], tmp_path)
    w.wait_for("1/8 runs")
    assert len(w.family()) >= 3                 # the client, and the workers of its local cluster
    rc, err, family = w.ctrl_c()
    assert_one_line_and_all_gone(rc, err, family)
    rows = read_rows(tmp_path / "out" / RESULTS)          # a whole table of what finished
    assert 1 <= len(rows) < 8
    assert not [p for p in (tmp_path / "out").iterdir() if ".heavyarm-tmp-" in p.name]


def test_ctrl_c_while_compare_draws_its_figures_in_forked_processes(tmp_path):
    out = tmp_path / "rep"
    w = Watched(["compare", "paper", "--duration", "0.5", "--controllers", "ipsmc,sign,computed_torque",
                 "--out", str(out)], tmp_path)
    w.wait_for("writing the report")
    deadline = time.time() + 120                # into the figures (drawn by this process and a fork)
    while not list(tmp_path.glob(".rep.heavyarm-tmp-*/figures/*.png")) and time.time() < deadline:
        time.sleep(0.02)
    assert len(w.family()) >= 2, "the figures' fork was not running"
    rc, err, family = w.ctrl_c()
    assert_one_line_and_all_gone(rc, err, family)
    assert not out.exists() and not list(tmp_path.glob(".rep.heavyarm-tmp-*"))


def test_ctrl_c_while_play_all_simulates_in_forked_processes(tmp_path):
    w = Watched(["play", "paper", "--controller", "all", "--duration", "3", "--html", str(tmp_path / "p.html")],
                tmp_path)
    w.wait_for("simulated in")                  # one run done; the fork is still running its share
    rc, err, family = w.ctrl_c()
    assert_one_line_and_all_gone(rc, err, family)
    assert not (tmp_path / "p.html").exists()


# ---------------------------------------------------------------------------------------------------------
# Where the servers listen

def listening(procs) -> set[str]:
    """The addresses of every listening TCP socket of ``procs`` (and their children)."""
    pids = set()
    for p in procs:
        try:
            pids |= {p.pid, *(c.pid for c in p.children(recursive=True))}
        except psutil.NoSuchProcess:
            pass
    return {c.laddr.ip for c in psutil.net_connections("tcp") if c.status == psutil.CONN_LISTEN and c.pid in pids}


def test_play_serves_meshcat_on_loopback_only_with_a_legend(tmp_path):
    w = Watched(["play", "paper", "--controller", "ipsmc", "--duration", "0.1", "--serve-seconds", "60"], tmp_path)
    w.wait_for("Meshcat: http://")
    line = next(x for x in w.out if "Meshcat:" in x)
    assert re.search(r"http://127\.0\.0\.1:\d+", line), line
    addrs = listening([psutil.Process(w.proc.pid)])
    assert addrs == {"127.0.0.1"}, addrs
    import urllib.request
    port = int(re.search(r":(\d+)", line.split("http://")[1]).group(1))
    assert urllib.request.urlopen(f"http://127.0.0.1:{port}/", timeout=10).status == 200
    w.proc.send_signal(signal.SIGINT)           # stopping the server is how play ends
    assert w.proc.wait(timeout=30) == 0


def test_the_playback_page_names_each_arm_in_its_colour(tmp_path):
    from heavyarm.diagrams.report.playback import COLORS, SPACING, legend_html
    html = legend_html(["ipsmc", "sign", "impedance"])
    for i, c in enumerate(["ipsmc", "sign", "impedance"]):
        assert f"background:{COLORS[c]}" in html and f"{c} <span" in html and f"x = {SPACING * i:g} m" in html


def test_the_local_cluster_and_its_dashboard_listen_on_loopback_only():
    from heavyarm.diagrams.studies.cluster import close_quietly, start_client
    client, cluster = start_client(workers=1)
    try:
        addrs = listening([psutil.Process()])
        assert addrs == {"127.0.0.1"}, addrs
        assert client.dashboard_link.startswith("http://127.0.0.1:")
    finally:
        close_quietly(client, cluster)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_the_docs_external_cluster_commands_bind_where_they_say():
    text = (ROOT / "docs" / "sweeps.md").read_text()
    section = text[text.index("## A cluster on other machines"):]
    block = section[section.index("```") + 3:]
    block = block[:block.index("```")]
    commands = [x.strip() for x in block.strip().splitlines()]
    assert [c.split()[:2] for c in commands] == [["dask", "scheduler"], ["dask", "worker"]]
    port, dash = free_port(), free_port()
    procs = []
    try:
        for cmd in commands:
            cmd = (cmd.replace("8786", str(port)).replace("8787", str(dash)).replace("10.0.0.5", "127.0.0.1")
                   .replace("10.0.0.6", "127.0.0.1").replace("--nworkers 8", "--nworkers 1"))
            assert "--host" in cmd and "--dashboard-address" in cmd
            procs.append(subprocess.Popen([DASK, *cmd.split()[1:]], stdout=subprocess.DEVNULL,
                                          stderr=subprocess.DEVNULL, start_new_session=True))
        from dask.distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout="60s") as c:
            c.wait_for_workers(1, timeout=60)
            worker = next(iter(c.scheduler_info()["workers"].values()))
        assert worker["host"] == "127.0.0.1"
        addrs = listening([psutil.Process(p.pid) for p in procs])
        assert addrs == {"127.0.0.1"}, addrs
        import urllib.request
        assert urllib.request.urlopen(f"http://127.0.0.1:{dash}/status", timeout=10).status == 200
    finally:
        for p in procs[::-1]:
            os.killpg(p.pid, signal.SIGKILL)
            p.wait(timeout=30)


def test_a_reader_that_goes_away_is_not_an_error(tmp_path):
    """`heavyarm model | head`: the pipe closed before heavyarm writes; no traceback, exit 141."""
    proc = subprocess.Popen([*CLI, "model"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, cwd=tmp_path)
    proc.stdout.close()                          # the reader is gone before the summary is printed
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141, err
    assert err == "", err


def test_a_worker_restarted_after_a_death_still_leaves_ctrl_c_to_the_client():
    """A nanny restarts a killed worker outside the client's start-up: the preloaded setup makes it
    ignore SIGINT too (without it, the new process has asyncio's KeyboardInterrupt handler)."""
    from heavyarm.diagrams.studies.cluster import close_quietly, start_client

    def sigint():
        return signal.getsignal(signal.SIGINT) == signal.SIG_IGN
    client, cluster = start_client(workers=1)
    try:
        assert list(client.run(sigint).values()) == [True]
        (first,) = client.run(os.getpid).values()
        os.kill(first, signal.SIGKILL)
        deadline = time.time() + 60
        while time.time() < deadline:
            try:
                pids = list(client.run(os.getpid).values())
                if pids and pids != [first]:
                    break
            except Exception:   # noqa: BLE001 (the worker is being restarted)
                pass
            time.sleep(0.2)
        assert pids and pids != [first]
        assert list(client.run(sigint).values()) == [True]
    finally:
        close_quietly(client, cluster)


def test_a_ctrl_c_python_drops_stops_the_command_where_it_is(monkeypatch, capsys):
    """A Ctrl-C that lands inside a ``__del__`` (or a weakref callback) raises there, where Python drops
    the exception ("Exception ignored") and goes on: the command would run to its end and write its
    output, as a compare did once when the interrupt hit the garbage collection of a figure.  Merely
    remembering it is not enough (CI, stop 30: the report was committed, then the exit said 130): it is
    raised again at the next bytecode outside the finalizer, so the command stops there; exit 130, its
    one line, no traceback and no word of the dropped exception."""
    import argparse
    import importlib
    cli = importlib.import_module("heavyarm.diagrams.cli.main")

    class Dropping:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
            for _ in range(10 ** 6):        # the handler runs here, inside __del__
                pass
    ran = []

    def command(args):
        Dropping()                          # collected at once: its __del__ takes the Ctrl-C
        t0 = time.perf_counter()
        while time.perf_counter() - t0 < 10.0:      # the command's work goes on (a figure, a run)
            pass
        ran.append("to the end")
        return 0
    parser = argparse.ArgumentParser()
    parser.set_defaults(func=command)
    monkeypatch.setattr(cli, "build_parser", lambda: parser)
    t0 = time.perf_counter()
    assert cli.main([]) == 130 and ran == []
    assert time.perf_counter() - t0 < 2.0               # stopped where it was, not at its end
    err = capsys.readouterr().err
    assert err.strip() == "heavyarm: interrupted (Ctrl-C); nothing half-written was left", err
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler    # put back


def test_a_dropped_ctrl_c_ends_a_blocking_wait_at_once(monkeypatch, capsys):
    """The dropped Ctrl-C is sent again as a real signal, so a blocking call (here a pipe read that is
    answered only after 10 s, as the result of a forked worker that ignores SIGINT) returns at once
    (a flag read between bytecodes, ``_thread.interrupt_main``, waited the whole 10 s); and a Ctrl-C
    that cuts ``CtrlC.__exit__`` short still leaves Python's handler and hook put back."""
    import argparse
    import importlib
    cli = importlib.import_module("heavyarm.diagrams.cli.main")
    ctrl_c = importlib.import_module("heavyarm.diagrams.cli.ctrl_c")

    class Dropping:
        def __del__(self):
            os.kill(os.getpid(), signal.SIGINT)
    r, w = os.pipe()
    threading.Timer(10.0, os.write, (w, b"x")).start()

    def waiting(args):
        Dropping()
        os.read(r, 1)                       # the worker's answer
        return 0

    def cut_short(frame, event, arg):       # a Ctrl-C as CtrlC.__exit__ starts, before its first line
        if event == "call" and frame.f_code is ctrl_c.CtrlC.__exit__.__code__:
            sys.settrace(None)
            os.kill(os.getpid(), signal.SIGINT)

    def quick(args):
        Dropping()
        sys.settrace(cut_short)
        return 0
    for command, within in ((waiting, 2.0), (quick, 2.0)):
        parser = argparse.ArgumentParser()
        parser.set_defaults(func=command)
        monkeypatch.setattr(cli, "build_parser", lambda: parser)
        hook, t0 = sys.unraisablehook, time.perf_counter()
        assert cli.main([]) == 130
        assert time.perf_counter() - t0 < within
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler and sys.unraisablehook is hook
    assert capsys.readouterr().err.count("heavyarm: interrupted (Ctrl-C)") == 2
