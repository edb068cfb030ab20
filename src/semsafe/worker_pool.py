"""Process pools that stop at once on Ctrl+C.

``worker_pool(workers)`` yields a ``ProcessPoolExecutor`` whose workers ignore SIGINT, so Ctrl+C
reaches the parent alone (a terminal sends it to the whole process group, and a worker's
traceback per core would follow the parent's). When the body ends by an exception,
KeyboardInterrupt included, queued tasks are cancelled and the workers terminated instead of
waited for: ``ProcessPoolExecutor``'s own exit waits for the running tasks (a demo took 31-33 s
to stop during its episodes). A normal exit waits for every worker as usual.
"""

from __future__ import annotations

import signal
from collections.abc import Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from multiprocessing.context import BaseContext


def ignore_sigint() -> None:
    """In a child process: leave Ctrl+C to the parent, which terminates its children."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


@contextmanager
def worker_pool(workers: int, mp_context: BaseContext | None = None) -> Iterator[ProcessPoolExecutor]:
    """A pool of ``workers`` processes (module doc); ``mp_context`` as in ``ProcessPoolExecutor``."""
    pool = ProcessPoolExecutor(workers, mp_context=mp_context, initializer=ignore_sigint)
    try:
        yield pool
    except BaseException:
        # The executor keeps its processes in a private dict (Python 3.14 adds terminate_workers).
        processes = list((getattr(pool, "_processes", None) or {}).values())
        pool.shutdown(wait=False, cancel_futures=True)
        for process in processes:
            process.terminate()
        for process in processes:
            process.join(timeout=1.0)
        raise
    pool.shutdown(wait=True)
