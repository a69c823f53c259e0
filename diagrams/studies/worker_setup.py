"""Loaded by every worker process of a local cluster (Dask's ``distributed.worker.preload``), also one
its nanny restarts after a death: SIGINT ignored, so Ctrl-C in a terminal stops only the client, which
then closes the cluster (one line, no worker tracebacks); and the heartbeat that finds the scheduler
already closed says nothing (``quiet_heartbeat``)."""
import logging
import signal
import threading

LOST_HEARTBEAT = "Failed to communicate with scheduler during heartbeat"


def quiet_heartbeat(record: logging.LogRecord) -> bool:
    """A filter of the ``distributed.worker`` logger: drops the traceback a worker logs when its
    heartbeat finds the scheduler gone.  When the client closes the cluster (its end, an error, Ctrl-C)
    a heartbeat in flight meets the closed scheduler (a race of Dask's shutdown, dask/distributed
    #9032), and the worker prints a 30-line traceback into the user's terminal (CI: 1 full run in 4,
    after Ctrl-C of a sweep).  A scheduler lost mid-sweep is the client's to report (exit 4), so
    nothing is lost; every other record passes."""
    return not str(record.msg).startswith(LOST_HEARTBEAT)


def dask_setup(worker) -> None:
    """Dask's preload hook (runs in the worker process when it starts)."""
    if threading.current_thread() is threading.main_thread():
        signal.signal(signal.SIGINT, signal.SIG_IGN)
    log = logging.getLogger("distributed.worker")
    if quiet_heartbeat not in log.filters:
        log.addFilter(quiet_heartbeat)
