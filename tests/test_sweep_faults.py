"""Studies that survive the cluster: faults of real processes (a `dask scheduler` and `dask worker` on
127.0.0.1, a worker killed with SIGKILL, workers paused by Dask's memory limit, a scheduler that is not
there) and results tables that are not ours (corrupt, truncated, empty, foreign, a folder)."""
import os
import signal
import socket
import subprocess
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from hypothesis import given, settings, strategies as st

from heavyarm.diagrams.output import OutputError, TMP_TAG
from heavyarm.diagrams.studies.sweep import RESULTS, load_spec, plan_runs, read_rows
from heavyarm.diagrams.studies.table import read_table, remove_stale_tables, write_table

CLI = [sys.executable, "-m", "heavyarm.diagrams.cli"]
DASK = str(Path(sys.executable).with_name("dask"))


def spec_file(tmp_path, duration=0.3, samples=2, controllers=("computed_torque",)) -> Path:
    spec = tmp_path / "tiny.yaml"
    spec.write_text(f"name: tiny\nbase: paper\ncontrollers: [{', '.join(controllers)}]\nduration: {duration}\n"
                    f"design: random\nsamples: {samples}\nseed: 3\n"
                    "factors:\n  plant.payload_weight: {distribution: uniform, low: 3000, high: 5000}\n")
    return spec


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextmanager
def dask_cluster(worker_args=(), env=None, scheduler_env=None, workers=True):
    """A real `dask scheduler` and (optionally) one `dask worker` (with its nanny) on 127.0.0.1."""
    port = free_port()
    procs = []
    try:
        procs.append(subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                                      env={**os.environ, **(scheduler_env or {})}))
        if workers:
            procs.append(subprocess.Popen([DASK, "worker", f"tcp://127.0.0.1:{port}", "--nthreads", "1", "--nworkers",
                                           "1", "--no-dashboard", "--host", "127.0.0.1", *worker_args],
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
                                          env={**os.environ, **(env or {})}))
        from dask.distributed import Client
        with Client(f"tcp://127.0.0.1:{port}", timeout="120s") as c:
            if workers:
                # registered in any status: Client.wait_for_workers counts only running ones, and the paused
                # worker's test pauses it as it starts (when its memory monitor runs before it registers,
                # it is never "running" and wait_for_workers timed out after 180 s)
                deadline = time.monotonic() + 180
                while not c.scheduler_info(n_workers=-1)["workers"]:
                    if time.monotonic() > deadline:
                        raise TimeoutError("no dask worker registered with the scheduler within 180 s")
                    time.sleep(0.2)
        yield f"tcp://127.0.0.1:{port}", procs
    finally:
        for p in reversed(procs):
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait(timeout=30)


def sweep(spec, out, *extra, timeout=240):
    return subprocess.run([*CLI, "sweep", str(spec), "--out", str(out), *extra], capture_output=True, text=True,
                          timeout=timeout, cwd=Path(spec).parent)


def one_line(stderr: str) -> str:
    lines = [x for x in stderr.splitlines() if x.strip()]
    assert len(lines) == 1 and "Traceback" not in stderr, stderr
    return lines[0]


# ---------------------------------------------------------------------------------------------------------
# A results table that is not ours: one line naming it and what to do, exit 2, the file untouched

def a_table(tmp_path) -> bytes:
    path = tmp_path / "t.parquet"
    write_table(path, [{"id": "a", "controller": "ipsmc", "success": True, "message": "finished", "worker_pid": 1,
                        "m.tracking.x.rms": 0.1}])
    return path.read_bytes()


@settings(max_examples=40, deadline=None)
@given(cut=st.floats(0.0, 0.999), garbage=st.binary(min_size=0, max_size=64))
def test_a_damaged_table_is_one_named_error(tmp_path_factory, cut, garbage):
    tmp = tmp_path_factory.mktemp("t")
    good = a_table(tmp)
    for data in (good[:int(cut * len(good))], garbage, garbage + good[len(garbage):]):
        if data == good:
            continue
        path = tmp / RESULTS
        path.write_bytes(data)
        try:
            rows = read_table(path)
        except OutputError as exc:
            text = str(exc)
            assert "\n" not in text and str(path) in text and "move it away" in text, text
        else:                       # garbage that happens to keep the file a whole Parquet table
            assert rows and rows[0]["id"] == "a"
        assert path.read_bytes() == data


def test_foreign_or_folder_or_empty_tables_are_refused_by_the_cli_untouched(tmp_path):
    spec = spec_file(tmp_path)
    cases = {"empty": b"", "truncated": a_table(tmp_path)[:200], "text": b"id,controller\n1,2\n"}
    buf = pa.BufferOutputStream()
    pq.write_table(pa.table({"x": [1.0, 2.0]}), buf)
    cases["foreign"] = buf.getvalue().to_pybytes()
    for name, data in [*cases.items(), ("folder", None)]:
        out = tmp_path / name
        out.mkdir()
        (out / ".heavyarm-report").write_text("heavyarm report\n")
        if data is None:
            (out / RESULTS).mkdir()
            (out / RESULTS / "keep").write_text("mine")
        else:
            (out / RESULTS).write_bytes(data)
        before = sorted(p.name for p in out.rglob("*"))
        p = sweep(spec, out, "--workers", "1", timeout=60)
        assert p.returncode == 2, (name, p.stderr)
        line = one_line(p.stderr)
        assert str(out / RESULTS) in line and "move it away" in line, line
        assert sorted(p.name for p in out.rglob("*")) == before, name      # nothing written, nothing removed
        if data is not None:
            assert (out / RESULTS).read_bytes() == data


def test_a_table_damaged_inside_is_refused_never_read_wrong(tmp_path):
    """Bytes overwritten inside a table (a bad sector, a copy cut and patched) leave the Parquet frame
    whole, so without the pages' CRCs half of such tables read without an error and with other
    values (107 of 200 such damages of reports/robustness/results.parquet).  Each page carries its CRC
    and the read checks it: 60 damages of a 300-row table, each refused or read exactly; and a table
    written without CRCs (before they were) still reads."""
    import random
    values = random.Random(1)                               # measured values: every bit of them matters
    rows = [{"id": f"r{i}", "controller": "ipsmc", "success": i % 7 != 0, "message": "finished", "worker_pid": 1,
             "m.tracking.x.rms": values.random(), "m.tracking.y.rms": values.random(),
             "set.plant.payload_weight": 3000.0 + 2000.0 * values.random()} for i in range(300)]
    path = tmp_path / RESULTS
    write_table(path, rows)
    good, rng, refused = path.read_bytes(), random.Random(4), 0
    for _ in range(60):
        at = rng.randrange(4, len(good) // 2)              # the pages (the footer is at the end)
        data = bytearray(good)
        data[at:at + 16] = bytes(rng.randrange(256) for _ in range(16))
        path.write_bytes(bytes(data))
        try:
            back = read_table(path)
        except OutputError:
            refused += 1
        else:
            assert back == rows
    assert refused >= 50                                    # without the CRCs: 27 of these 60, and 33 read wrong
    buf = pa.BufferOutputStream()
    pq.write_table(pa.Table.from_pylist(rows), buf)        # no CRCs
    path.write_bytes(buf.getvalue().to_pybytes())
    assert read_table(path) == rows


def test_a_process_that_read_a_table_exits_whole(tmp_path):
    """Reading a table leaves nothing behind that outlives the process: ``pq.read_table`` scanned on
    pyarrow's thread pool, and a pool thread could drop the last hold of the buffer during interpreter
    exit, which aborts the process ("terminate called without an active exception", exit 134 for a
    refused table: CI once, 11 exits in 40 of this script).  30 processes each read a foreign table."""
    table = tmp_path / RESULTS
    pq.write_table(pa.table({"x": [1.0, 2.0]}), table)
    script = ("from heavyarm.diagrams.output import OutputError\n"
              "from heavyarm.diagrams.studies.table import read_table\n"
              f"try:\n    read_table({str(table)!r})\nexcept OutputError:\n    pass\nelse:\n    raise SystemExit(5)\n")
    codes = []
    for _ in range(15):
        procs = [subprocess.Popen([sys.executable, "-c", script], stderr=subprocess.PIPE) for _ in range(2)]
        codes += [(p.wait(timeout=60), p.stderr.read().decode()[-200:]) for p in procs]
    assert [c for c in codes if c[0] != 0] == []


def test_the_temporary_table_of_a_killed_write_is_removed_once_its_process_is_gone(tmp_path):
    table = tmp_path / RESULTS
    write_table(table, [{"id": "a", "controller": "c", "success": True, "message": "", "worker_pid": 1}])
    dead = subprocess.Popen(["true"])
    dead.wait()
    alive = os.getpid()
    stale = tmp_path / f".{RESULTS}{TMP_TAG}{dead.pid}-0badf00d"
    live = tmp_path / f".{RESULTS}{TMP_TAG}{alive}-00c0ffee"
    stale.write_bytes(table.read_bytes()[:100])          # a write killed half-way
    live.write_bytes(b"being written")
    assert remove_stale_tables(table) == [stale]
    assert not stale.exists() and live.exists() and len(read_rows(table)) == 1


# ---------------------------------------------------------------------------------------------------------
# An unreachable scheduler: one line within seconds, nothing written

def test_an_unreachable_scheduler_fails_fast_before_anything_is_written(tmp_path):
    spec = spec_file(tmp_path)
    out = tmp_path / "out"
    # the same command refused one step earlier (an --out that is a file): what it costs to get there
    (tmp_path / "file").write_text("x")
    t = time.monotonic()
    p = sweep(spec, tmp_path / "file", "--scheduler", f"tcp://127.0.0.1:{free_port()}", timeout=120)
    before = time.monotonic() - t
    assert p.returncode == 2 and "is a file" in p.stderr, p.stderr
    t = time.monotonic()
    p = sweep(spec, out, "--scheduler", f"tcp://127.0.0.1:{free_port()}", timeout=120)
    took = time.monotonic() - t
    assert p.returncode == 2, p.stderr
    line = one_line(p.stderr)
    assert "--scheduler" in line and "not reachable within 5 s" in line, line
    assert not out.exists()
    assert took - before < 9, (took, before)      # 5 s to connect (the imports and the spec are in both)


# ---------------------------------------------------------------------------------------------------------
# A worker killed mid-run: not a result; reported apart (exit 4); the next run does it

def worker_pids(nanny_pid: int) -> list[int]:
    import psutil
    return [c.pid for c in psutil.Process(nanny_pid).children(recursive=True)
            if "python" in c.name().lower() or "dask" in " ".join(c.cmdline())]


def test_a_killed_worker_is_not_a_result_and_the_next_run_does_it(tmp_path):
    spec = spec_file(tmp_path, duration=10.0, samples=3)
    runs = plan_runs(load_spec(spec))
    out = tmp_path / "out"
    # allowed-failures 0: the first death of a worker running a task fails that task (KilledWorker)
    with dask_cluster(scheduler_env={"DASK_DISTRIBUTED__SCHEDULER__ALLOWED_FAILURES": "0"}) as (address, procs):
        proc = subprocess.Popen([*CLI, "sweep", str(spec), "--out", str(out), "--scheduler", address],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
        deadline = time.time() + 120
        while time.time() < deadline and len(read_rows(out / RESULTS)) < 1:
            time.sleep(0.05)
        assert read_rows(out / RESULTS), "no run finished"
        time.sleep(0.3)                                   # the next run is in flight on the one worker
        for pid in worker_pids(procs[1].pid):
            os.kill(pid, signal.SIGKILL)
        stdout, stderr = proc.communicate(timeout=180)
        assert proc.returncode == 4, stderr
        assert "Traceback" not in stderr
        last = [x for x in stderr.splitlines() if x.startswith("heavyarm:")]
        assert len(last) == 1 and "lost to the cluster" in last[0] and "KilledWorker" in last[0], stderr
        rows = read_rows(out / RESULTS)
        table = pq.read_table(out / RESULTS)
        assert 1 <= len(rows) < len(runs)
        assert all(r["worker_pid"] is not None and r["heavyarm_version"] and r["drake_version"] for r in rows)
        assert not any("KilledWorker" in (r["message"] or "") for r in table.to_pylist())
        assert "Incomplete" in (out / "report" / "report.md").read_text()
        # The same command on the healthy (restarted) worker does only the lost runs.
        p = sweep(spec, out, "--scheduler", address, timeout=180)
    assert p.returncode == 0, p.stderr
    assert f"{len(runs) - len(rows)} runs done, {len(rows)} found finished" in p.stderr
    assert [r["id"] for r in read_rows(out / RESULTS)] == [r.id for r in runs]
    assert "nan" not in p.stdout and "Incomplete" not in (out / "report" / "report.md").read_text()


def test_an_older_table_with_a_lost_run_stored_as_a_row_is_repaired_by_the_next_run(tmp_path):
    """Before, a run whose worker died was stored as a row without the worker's columns; the report
    then crashed on every rerun.  Such a row is not a result: the rerun does that run."""
    spec = spec_file(tmp_path, duration=0.2, samples=2)
    runs = plan_runs(load_spec(spec))
    out = tmp_path / "out"
    p = sweep(spec, out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    rows = read_rows(out / RESULTS)
    broken = [rows[0], {"id": rows[1]["id"], "controller": rows[1]["controller"], "success": False, "raised": True,
                        "message": "raised KilledWorker: Attempted to run task on a worker that died"}]
    write_table(out / RESULTS, broken)
    p = sweep(spec, out, "--workers", "1")
    assert p.returncode == 0, p.stderr
    assert "1 runs done, 1 found finished" in p.stderr and "nan" not in p.stdout
    again = read_rows(out / RESULTS)
    assert [r["id"] for r in again] == [r.id for r in runs] and all(r["success"] for r in again)


# ---------------------------------------------------------------------------------------------------------
# Workers paused by Dask's memory limit: reported after the stated stall timeout, exit 4

def test_paused_workers_are_reported_after_the_stall_timeout(tmp_path):
    spec = spec_file(tmp_path, duration=0.2, samples=2)
    out = tmp_path / "out"
    # A worker with a 400 MB limit paused at 10 % of it: it pauses as soon as it starts (Python alone is more).
    env = {"DASK_DISTRIBUTED__WORKER__MEMORY__PAUSE": "0.1", "DASK_DISTRIBUTED__WORKER__MEMORY__TARGET": "False",
           "DASK_DISTRIBUTED__WORKER__MEMORY__SPILL": "False", "DASK_DISTRIBUTED__WORKER__MEMORY__TERMINATE": "False",
           "DASK_DISTRIBUTED__WORKER__MEMORY__MONITOR_INTERVAL": "50ms"}
    with dask_cluster(worker_args=("--memory-limit", "400MB"), env=env) as (address, _):
        time.sleep(1.0)
        t = time.monotonic()
        p = sweep(spec, out, "--scheduler", address, "--stall-timeout", "4", timeout=120)
        took = time.monotonic() - t
    assert p.returncode == 4, p.stderr
    assert "Traceback" not in p.stderr
    line = [x for x in p.stderr.splitlines() if x.startswith("heavyarm:")]
    assert len(line) == 1 and "finished no run for 4 s" in line[0] and "paused by Dask's memory limit" in line[0], p.stderr
    assert "tcp://127.0.0.1:" in line[0]
    assert took < 40, took
    assert read_rows(out / RESULTS) == []


def test_a_task_cancelled_on_the_cluster_is_lost_not_a_result(tmp_path):
    """Another client cancels one run's task (its key is the run's id): that run is reported lost,
    exit 4, and is not in the table; the others are."""
    from dask.distributed import Client, Future
    spec = spec_file(tmp_path, duration=2.0, samples=3)
    runs = plan_runs(load_spec(spec))
    out = tmp_path / "out"
    with dask_cluster() as (address, _):
        proc = subprocess.Popen([*CLI, "sweep", str(spec), "--out", str(out), "--scheduler", address],
                                stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=tmp_path)
        victim = f"heavyarm-run-{runs[-1].id}"
        with Client(address, timeout="60s") as other:
            deadline = time.time() + 120
            while time.time() < deadline and victim not in other.who_has():
                time.sleep(0.05)
            assert victim in other.who_has(), "the sweep never submitted its runs"
            other.cancel([Future(victim, other)], force=True)
        _, stderr = proc.communicate(timeout=180)
    assert proc.returncode == 4, stderr
    said = [x for x in stderr.splitlines() if x.startswith("heavyarm:")]
    assert len(said) == 1 and "1 runs lost to the cluster" in said[0] and runs[-1].id in said[0], stderr
    assert "Traceback" not in stderr
    assert [r["id"] for r in read_rows(out / RESULTS)] == [r.id for r in runs[:-1]]
