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
    from a helper thread (``_thread.interrupt_main``, every ``REDELIVER_EVERY`` while it is pending):
    the handler runs at the main thread's next bytecode, and it raises there unless that is inside our
    own hook (then the next try does).  Should it land in a finalizer once more, it is dropped and
    raised again, until it stops the command as at any other instant, and the half-written output is
    removed.  It is also remembered (``pressed``), for ``cli.main`` to end a command as interrupted
    should something have swallowed it all the same.  Outside the main thread (no signal handler can be
    set there) it does nothing."""

    def __init__(self):
        self.pressed, self._saved = False, None
        self._pending, self._in_hook, self._thread = False, False, None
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
        self._in_hook = True
        try:
            if isinstance(info.exc_type, type) and issubclass(info.exc_type, KeyboardInterrupt):
                with self._lock:
                    self._later()
            else:
                self._saved[1](info)
        finally:
            self._in_hook = False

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
                _thread.interrupt_main(signal.SIGINT)

    def __enter__(self):
        try:
            self._saved = (signal.signal(signal.SIGINT, self._on_sigint), sys.unraisablehook)
        except ValueError:      # not the main thread
            return self
        sys.unraisablehook = self._unraisable
        return self

    def __exit__(self, *exc):
        if self._saved is not None:
            with self._lock:
                self._pending = False       # the command has ended: cli.main reads ``pressed``
            signal.signal(signal.SIGINT, self._saved[0])
            sys.unraisablehook = self._saved[1]
        return False
