"""Running episode tasks on a backend, streaming each result to a file as it finishes.

Backends: ``process`` (a local process pool; default) and ``ray`` (a Ray cluster: the local one
``ray.init()`` starts, or ``address``; ``pip install "semsafe[ray]"``). With ``results`` (a JSON
Lines file) every finished task is appended as ``{"task": [...], "result": {...}}`` and flushed,
so a campaign that is stopped loses nothing done; ``resume`` reads the file first and runs only
the tasks it lacks. Results come back in task order.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Sequence
from concurrent.futures import as_completed
from dataclasses import asdict
from pathlib import Path

from semsafe.exceptions import SemsafeError, UnknownNameError
from semsafe.sim.rollout import EpisodeResult
from semsafe.worker_pool import worker_pool

BACKENDS = ("process", "ray")


def result_document(result: EpisodeResult) -> dict:
    """The JSON form of an episode (step times left out: they describe this machine)."""
    doc = asdict(result)
    doc.pop("step_times")
    return doc


def _load(path: Path) -> dict[str, EpisodeResult]:
    """The results a file holds; a last line cut by a stop is dropped from the file (its task
    runs again)."""
    done, kept = {}, []
    lines = path.read_text().splitlines()
    for n, line in enumerate(lines, 1):
        try:
            entry = json.loads(line)
            done[json.dumps(entry["task"])] = EpisodeResult(**entry["result"])
            kept.append(line)
        except (ValueError, KeyError, TypeError) as exc:
            if n < len(lines):
                raise SemsafeError(f"{path}: line {n} is not a task result: {exc}") from exc
    path.write_text("".join(line + "\n" for line in kept))
    return done


def run_tasks(
    function: Callable[..., EpisodeResult],
    tasks: Sequence[tuple],
    backend: str = "process",
    workers: int | None = None,
    address: str | None = None,
    results: str | Path | None = None,
    resume: bool = False,
    progress: Callable[[int, int], None] | None = None,
    key: Callable[[tuple], list] = list,
) -> list[EpisodeResult]:
    """``function(*task)`` for every task (module doc); ``key(task)`` is the task's JSON
    identity in the results file (default: the whole task)."""
    if backend not in BACKENDS:
        raise UnknownNameError("backend", backend, BACKENDS)
    keys = [json.dumps(key(t)) for t in tasks]
    path = Path(results) if results else None
    done: dict[str, EpisodeResult] = _load(path) if (path and resume and path.exists()) else {}
    if path and not resume:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text("")
    todo = [k for k, key in enumerate(keys) if key not in done]
    out: dict[int, EpisodeResult] = {k: done[key] for k, key in enumerate(keys) if key in done}
    sink = path.open("a") if path else None

    def finished(k: int, result: EpisodeResult) -> None:
        out[k] = result
        if sink is not None:
            sink.write(json.dumps({"task": json.loads(keys[k]), "result": result_document(result)}) + "\n")
            sink.flush()
        if progress is not None:
            progress(len(out), len(tasks))

    try:
        if backend == "ray":
            _run_ray(function, tasks, todo, address, finished)
        elif (workers or os.cpu_count() or 1) > 1 and len(todo) > 1:
            with worker_pool(min(workers or os.cpu_count() or 1, len(todo))) as pool:
                futures = {pool.submit(function, *tasks[k]): k for k in todo}
                for future in as_completed(futures):
                    finished(futures[future], future.result())
        else:
            for k in todo:
                finished(k, function(*tasks[k]))
    finally:
        if sink is not None:
            sink.close()
    return [out[k] for k in range(len(tasks))]


def _run_ray(function, tasks, todo, address, finished) -> None:
    try:
        import ray
    except ImportError as exc:
        raise SemsafeError('the ray backend needs `pip install "semsafe[ray]"`') from exc
    if not ray.is_initialized():
        ray.init(address=address, include_dashboard=False, logging_level="ERROR", log_to_driver=False)
    remote = ray.remote(function)
    pending = {remote.remote(*tasks[k]): k for k in todo}
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1)
        for ref in ready:
            finished(pending.pop(ref), ray.get(ref))
