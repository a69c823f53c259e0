"""Ctrl-C for the command line (``cli.main``): never lost, never a traceback."""
from __future__ import annotations

import _thread
import signal
import sys
import threading
import time

REDELIVER_EVERY = 0.002     # [s] how often a dropped Ctrl-C is raised again until it lands


class CtrlC:
    """Ctrl-C raises KeyboardInterrupt, as Python's own handler does, and is never lost.

    Python drops an exception raised inside a weakref callback or a ``__del__`` (it prints "Exception
    ignored" and goes on), so a Ctrl-C landing there would be lost, and the command would run to its
    end and write its output.  Here such a dropped KeyboardInterrupt prints nothing and is raised again
    from a helper thread: a real SIGINT sent to the main thread (``signal.pthread_kill``, every
    ``REDELIVER_EVERY`` while it is pending), so that a blocking call the main thread is in (a pipe
    read from a forked worker, a ``waitpid``) returns and the handler runs at once; it raises there
    unless the main thread is inside our own hook (then the next try does).  Should it land in a
    finalizer once more, it is dropped and raised again, until it stops the command as at any other
    instant, and the half-written output is removed.  It is also remembered (``pressed``), for
    ``cli.main`` to end a command as interrupted should something have swallowed it all the same.
    Outside the main thread (no signal handler can be set there) it does nothing."""

    def __init__(self):
        self.pressed, self._saved = False, None
        self._pending, self._thread = False, None
        self._in_hook = 0           # how deep the main thread is in our hook (only it counts)
        self._lock = threading.RLock()

    def _on_sigint(self, signum, frame):
        self.pressed = True
        with self._lock:
            if self._in_hook:           # raised here, it would be dropped once more: the next try
                self._later()
                return
            self._pending = False
        raise KeyboardInterrupt

    def _unraisable(self, info):
        main = threading.current_thread() is threading.main_thread()
        self._in_hook += main
        try:
            if isinstance(info.exc_type, type) and issubclass(info.exc_type, KeyboardInterrupt):
                with self._lock:
                    self._later()
            else:
                self._saved[1](info)
        finally:
            self._in_hook -= main

    def _later(self):
        """A Ctrl-C to raise again (under the lock)."""
        self._pending = True
        if self._thread is None:
            self._thread = threading.Thread(target=self._redeliver, name="heavyarm-ctrl-c", daemon=True)
            self._thread.start()

    def _redeliver(self):
        while True:
            time.sleep(REDELIVER_EVERY)
            with self._lock:        # the handler decides under the same lock: no trip left once it raised
                if not self._pending:
                    self._thread = None
                    return
                if hasattr(signal, "pthread_kill"):
                    signal.pthread_kill(threading.main_thread().ident, signal.SIGINT)
                else:                       # Windows: a flag the main thread reads between bytecodes
                    _thread.interrupt_main(signal.SIGINT)

    def __enter__(self):
        try:
            self._saved = (signal.signal(signal.SIGINT, self._on_sigint), sys.unraisablehook)
        except ValueError:      # not the main thread
            return self
        sys.unraisablehook = self._unraisable
        return self

    def __exit__(self, *exc):
        self.close()
        return False

    def close(self):
        """Puts back Python's handler and hook, and stops any redelivery; again does nothing.  A Ctrl-C
        landing as ``__exit__`` starts aborts it before its first line: ``cli.main`` calls this once
        more in its ``finally``."""
        if self._saved is None:
            return
        try:                                # put back first: a Ctrl-C just now must not leave ours set
            signal.signal(signal.SIGINT, self._saved[0])
            sys.unraisablehook = self._saved[1]
            self._saved = None
        finally:
            with self._lock:
                self._pending = False       # the command has ended: cli.main reads ``pressed``
