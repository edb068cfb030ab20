"""Progress of long commands on stderr: a tqdm bar on a terminal, plain lines otherwise.

``Progress(total, what)`` is called with the count done so far. On a terminal it draws a tqdm
bar; in a log (stderr not a terminal) it prints one line at every tenth of the total, so CI
logs get ten lines, not a stream of carriage returns. ``enabled=False`` makes it silent (``--json``
runs keep stderr for warnings only).
"""

from __future__ import annotations

import sys


class Progress:
    """Progress of ``total`` items called ``what`` (module doc)."""

    def __init__(self, total: int, what: str, enabled: bool = True) -> None:
        self.total, self.what, self.enabled = max(int(total), 1), what, enabled
        self._bar = None
        self._shown = -1
        if enabled and sys.stderr.isatty():
            from tqdm import tqdm

            self._bar = tqdm(total=self.total, desc=what, unit="", leave=True, file=sys.stderr)

    def __call__(self, done: int, total: int | None = None) -> None:
        """``done`` of ``total`` (default: the total given at the start) are finished."""
        if not self.enabled:
            return
        if total is not None and total != self.total:
            self.total = max(int(total), 1)
            if self._bar is not None:
                self._bar.total = self.total
        if self._bar is not None:
            self._bar.update(done - self._bar.n)
            if done >= self.total:
                self._bar.close()
            return
        tenth = 10 * done // self.total
        if tenth != self._shown:
            self._shown = tenth
            print(f"  {self.what}: {done}/{self.total}", file=sys.stderr, flush=True)
