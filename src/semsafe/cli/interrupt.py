"""Ctrl+C on the command line: one line, exit code 130, within GRACE_S seconds.

The first SIGINT raises KeyboardInterrupt in the main thread: the command unwinds (worker pools
terminate their workers, ``worker_pool``) and ``main`` prints one line. That exception can be
lost (raised inside a ``__del__`` or a callback, Python prints "Exception ignored" and goes on)
or wait on a long C call (a render), so the first SIGINT also arms a timer: if the process still
runs GRACE_S later, it terminates its worker processes, prints the line and exits 130 at once.
A second Ctrl+C exits at once. A SystemError caused by the KeyboardInterrupt counts as it:
numba's loader turns a KeyboardInterrupt raised while it loads a cached kernel into one
(``exceptions.interrupted_by_ctrl_c``). For ``teleop`` and ``view`` Ctrl+C is the normal stop
(the loop ends, the summary is printed and the ``--record`` file written): no timer is armed,
and a second Ctrl+C still exits at once.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import sys
import threading

INTERRUPTED = 130
"""Exit code of a command stopped by Ctrl+C (128 + SIGINT), as shells report it."""
GRACE_S = 1.5
"""[s] How long the first Ctrl+C's KeyboardInterrupt has to unwind the command."""


class InterruptHandler:
    """SIGINT handling of one command run (module doc), while inside its ``with`` block (in the
    main thread; the previous handler is restored at its end)."""

    def __init__(self, command: str, hard_stop: bool) -> None:
        self.command, self.hard_stop = command, hard_stop
        self._said = threading.Lock()
        self._pressed = 0
        self._previous = None

    def __enter__(self) -> InterruptHandler:
        if threading.current_thread() is threading.main_thread():
            self._previous = signal.signal(signal.SIGINT, self._on_sigint)
        return self

    def __exit__(self, *exc) -> None:
        if self._previous is not None:
            signal.signal(signal.SIGINT, self._previous)

    def say(self) -> None:
        """Print the one line, once."""
        if self._said.acquire(blocking=False):
            print(f"semsafe: {self.command} interrupted", file=sys.stderr, flush=True)

    def _on_sigint(self, signum, frame) -> None:
        self._pressed += 1
        if self._pressed > 1:
            self._exit_now()
        if self.hard_stop:
            timer = threading.Timer(GRACE_S, self._exit_now)
            timer.daemon = True
            timer.start()
        raise KeyboardInterrupt

    def _exit_now(self) -> None:
        for child in multiprocessing.active_children():
            child.terminate()
        self.say()
        os._exit(INTERRUPTED)
