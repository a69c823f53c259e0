"""The Dask side of a study: a cluster on loopback, a scheduler that fails fast, runs lost to the cluster
told apart from results, and a stall reported after a stated time.

- ``start_client`` connects to ``--scheduler`` within ``CONNECT_TIMEOUT`` seconds or raises
  ``ClusterError`` (one line), before the study writes anything; a local cluster listens on 127.0.0.1
  only (scheduler, workers, dashboard) and its worker processes ignore SIGINT, so Ctrl-C in a terminal
  (SIGINT to the whole process group) reaches only the client, which prints one line and closes them.
- ``gather_rows`` yields each future's row as it finishes.  A future that fails in the cluster
  (``KilledWorker``: its worker died too often; ``CancelledError``; a lost connection) is reported as
  ``Lost`` with the reason, never as a row.  When no future finishes for ``stall_timeout`` seconds it
  raises ``ClusterStalled`` naming the workers Dask paused (memory limit) or saying none is left.
"""
from __future__ import annotations

import os
import signal
import time
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

CONNECT_TIMEOUT = 5.0           # s to reach a --scheduler before giving up
STALL_TIMEOUT = 600.0           # s without a finished run before a study reports the cluster stuck
POLL = 1.0                      # s between looks at the cluster while waiting


class ClusterError(Exception):
    """The cluster cannot be used (unreachable scheduler): the message is one line; exit ``code``."""
    code = 2


class ClusterStalled(ClusterError):
    """No run finished for ``stall_timeout`` seconds: the message names the paused workers."""
    code = 4


class RunsLost(ClusterError):
    """Runs the cluster lost (a study that cannot go on without them, e.g. a tuning batch)."""
    code = 4


@dataclass(frozen=True)
class Lost:
    """A task the cluster lost (not a result of the run): its key and why."""
    key: str
    reason: str


def default_workers() -> int:
    """One worker per core this process may run on."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


@contextmanager
def sigint_ignored():
    """SIGINT ignored while the block runs (in the main thread): processes started inside inherit it."""
    import threading
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def quiet_sync_cancel(record) -> bool:
    """A filter of the ``tornado.application`` logger: drops the traceback of distributed's
    ``sync`` cancelling a call that a Ctrl-C interrupted before the call had started (distributed
    2026.11: its ``cancel`` reads a ``future`` not yet assigned, NameError, logged from the event loop
    into the terminal after the one line: 1 Ctrl-C of a sweep in 20).  The call is cancelled all the
    same (it never started); every other record passes (a NameError of ours, however named, too).
    Installed once per process on a global logger, it stays there after the client closes."""
    exc = record.exc_info[1] if record.exc_info else None
    if not (isinstance(exc, NameError) and "'future'" in str(exc)):
        return True
    tb = exc.__traceback__
    while tb is not None and tb.tb_next is not None:
        tb = tb.tb_next
    code = tb.tb_frame.f_code if tb is not None else None      # raised in distributed.utils' cancel itself
    return not (code is not None and code.co_name == "cancel"
                and Path(code.co_filename).parts[-2:] == ("distributed", "utils.py"))


def start_client(workers: int | None = None, scheduler: str | None = None):
    """A Dask client: on ``scheduler`` (tcp://HOST:PORT or tls://), reached within ``CONNECT_TIMEOUT``
    s or ``ClusterError``; or on a new LocalCluster of ``workers`` single-threaded worker processes
    (default one per core) listening on 127.0.0.1 only, dashboard too, ignoring SIGINT.

    Returns (client, cluster or None); close both when done.
    """
    from dask.distributed import Client, LocalCluster
    import dask
    import logging
    tornado_log = logging.getLogger("tornado.application")
    if quiet_sync_cancel not in tornado_log.filters:
        tornado_log.addFilter(quiet_sync_cancel)
    dask.config.set({"distributed.worker.daemon": False, "logging.distributed": "error",
                     "distributed.comm.timeouts.connect": f"{CONNECT_TIMEOUT:g}s"})
    if scheduler:
        try:
            return Client(scheduler, timeout=f"{CONNECT_TIMEOUT:g}s"), None
        except (OSError, TimeoutError) as exc:
            why = " ".join(str(exc).split())[:160]
            raise ClusterError(f"--scheduler = {scheduler}: not reachable within {CONNECT_TIMEOUT:g} s ({why}); "
                               "start it (docs/sweeps.md) or leave --scheduler out for a local cluster") from None
    n = workers or default_workers()
    # Ctrl-C is the client's: the worker processes ignore SIGINT, those started now (they inherit SIG_IGN)
    # and those a nanny restarts after a death (worker_setup, preloaded into every worker)
    dask.config.set({"distributed.worker.preload": ["heavyarm.diagrams.studies.worker_setup"]})
    with sigint_ignored():
        cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0", silence_logs=40,
                               env={"OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1", "MKL_NUM_THREADS": "1"})
    return Client(cluster), cluster


def close_quietly(client, cluster) -> None:
    """Closes the client and the local cluster, Ctrl-C ignored meanwhile (a second Ctrl-C must not
    leave worker processes behind or print their tracebacks)."""
    import logging
    with sigint_ignored():
        logging.getLogger("distributed").setLevel(logging.CRITICAL)
        try:
            client.close(timeout=10)
        except Exception:   # noqa: BLE001 (a lost scheduler: nothing left to close)
            pass
        if cluster is not None:
            try:
                cluster.close(timeout=10)
            except Exception:   # noqa: BLE001
                pass


def paused_workers(client) -> tuple[list[str], int]:
    """The addresses of workers Dask has paused (memory limit), and how many workers there are."""
    try:
        workers = client.scheduler_info(n_workers=-1).get("workers", {})
    except TypeError:
        workers = client.scheduler_info().get("workers", {})
    except Exception:   # noqa: BLE001 (the scheduler itself is gone)
        return [], 0
    return sorted(a for a, w in workers.items() if str(w.get("status", "")).endswith("paused")), len(workers)


def _stalled(client, pending: int, stall_timeout: float) -> ClusterStalled:
    paused, n = paused_workers(client)
    if paused:
        why = (f"{len(paused)} of {n} workers paused by Dask's memory limit ({', '.join(paused[:4])}"
               f"{', ...' if len(paused) > 4 else ''})")
    elif n == 0:
        why = "no worker is connected to the scheduler"
    else:
        why = f"{n} workers connected, none finished a run"
    return ClusterStalled(f"the cluster finished no run for {stall_timeout:g} s ({why}); {pending} runs left. "
                          "The table holds every finished run: give the workers more memory (or fewer per "
                          "machine) and run the same command again")


def gather_rows(client, futures: list, stall_timeout: float = STALL_TIMEOUT):
    """Yields ``(future, row)`` for each future as it finishes, ``(future, Lost)`` for each one the
    cluster lost; raises ``ClusterStalled`` when none finishes for ``stall_timeout`` s."""
    from dask.distributed import wait
    order = {f.key: i for i, f in enumerate(futures)}
    pending = set(futures)
    last = time.monotonic()
    while pending:
        try:
            done, pending = wait(list(pending), timeout=min(POLL, stall_timeout), return_when="FIRST_COMPLETED")
        except TimeoutError:
            done = set()
        except Exception:   # noqa: BLE001 (wait raises for cancelled futures: look at each one below)
            done = {f for f in pending if f.status != "pending"}
            pending = pending - done
        if not done:
            if time.monotonic() - last > stall_timeout:
                raise _stalled(client, len(pending), stall_timeout)
            continue
        last = time.monotonic()
        for fut in sorted(done, key=lambda f: order[f.key]):
            if fut.status == "finished":
                yield fut, fut.result()
                continue
            try:
                fut.result()
                reason = f"future {fut.status}"
            except BaseException as exc:   # noqa: BLE001 (KilledWorker, CancelledError, CommClosedError, ...)
                if isinstance(exc, KeyboardInterrupt):
                    raise
                reason = f"{type(exc).__name__}: {' '.join(str(exc).split())[:200]}"
            yield fut, Lost(fut.key, reason)
