"""Ctrl-C for the command line (``cli.main``): never lost, never a traceback."""
from __future__ import annotations

import signal
import sys


class CtrlC:
    """Ctrl-C raises KeyboardInterrupt, as Python's own handler does, and is also remembered: Python
    drops an exception raised inside a weakref callback or a ``__del__`` (it prints "Exception ignored"
    and goes on), so a Ctrl-C landing there would be lost and the command would run to its end.
    ``cli.main`` then ends it as interrupted all the same, and such a dropped KeyboardInterrupt prints
    nothing.  Outside the main thread (no signal handler can be set there) it does nothing."""

    def __init__(self):
        self.pressed, self._saved = False, None

    def _on_sigint(self, signum, frame):
        self.pressed = True
        raise KeyboardInterrupt

    def _unraisable(self, info):
        if not (isinstance(info.exc_type, type) and issubclass(info.exc_type, KeyboardInterrupt)):
            self._saved[1](info)

    def __enter__(self):
        try:
            self._saved = (signal.signal(signal.SIGINT, self._on_sigint), sys.unraisablehook)
        except ValueError:      # not the main thread
            return self
        sys.unraisablehook = self._unraisable
        return self

    def __exit__(self, *exc):
        if self._saved is not None:
            signal.signal(signal.SIGINT, self._saved[0])
            sys.unraisablehook = self._saved[1]
        return False
