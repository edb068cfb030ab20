"""SessionLog: a certified run recorded step by step, saved as one ``.npz`` file.

Per loop step: time t [s], joint state q, dq [rad, rad/s], the nominal and the sent command
[rad/s], the barrier values h (with their names), the filter's status and the watchdog's event,
and, on a simulated robot, the scene's time of the joint reading (where its moving objects
were). ``semsafe eval SCENE --session FILE`` scores it against the scene's ground truth
(``GroundTruth.score_joint_states``). Arrays: ``t``, ``scene_t`` (T,) [s] (NaN without a scene
clock), ``q``, ``dq``, ``u_nominal``, ``u_sent`` (T, n), ``h`` (T, m) (NaN where a step had no
filter answer), ``status``, ``event`` (T,) strings, ``barrier_names`` (m,), ``rate_hz``,
``mode`` and ``scene`` (the name of the scene or map driven, "" when not given) scalars.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import numpy as np

from semsafe.control.runtime.certified_loop import LoopStep
from semsafe.exceptions import SemsafeError


class SessionLog:
    """Collects ``LoopStep``s (pass ``log.add`` as the loop's ``on_step``) and saves them;
    ``scene_clock`` maps a reading's stamp [s] to the scene's time [s] (``SimRobot.scene_time``)."""

    def __init__(
        self,
        barrier_names: tuple[str, ...],
        rate_hz: float,
        mode: str,
        scene: str = "",
        scene_clock: Callable[[float], float] | None = None,
    ) -> None:
        self.barrier_names = tuple(barrier_names)
        self.rate_hz = float(rate_hz)
        self.mode = mode
        self.scene = scene
        self.scene_clock = scene_clock
        self.rows: list[tuple] = []

    def add(self, step: LoopStep) -> None:
        """Record one step."""
        h = np.full(len(self.barrier_names), np.nan)
        if step.result is not None and step.result.h.size == h.size:
            h = step.result.h
        status = "" if step.result is None else step.result.status.value
        scene_t = np.nan if self.scene_clock is None else self.scene_clock(step.reading.stamp)
        reading = step.reading
        row = (step.t, reading.q, reading.dq, step.u_nominal, step.u_sent, h, status, step.event, scene_t)
        self.rows.append(row)

    def arrays(self) -> dict[str, np.ndarray]:
        """The recorded steps as the arrays of the session file (module doc)."""
        cols = list(zip(*self.rows, strict=True)) if self.rows else [[]] * 9
        t, n, m = len(self.rows), 7, len(self.barrier_names)
        return {
            "t": np.asarray(cols[0], float),
            "scene_t": np.asarray(cols[8], float),
            "q": np.asarray(cols[1], float).reshape(t, n),
            "dq": np.asarray(cols[2], float).reshape(t, n),
            "u_nominal": np.asarray(cols[3], float).reshape(t, n),
            "u_sent": np.asarray(cols[4], float).reshape(t, n),
            "h": np.asarray(cols[5], float).reshape(t, m),
            "status": np.asarray(cols[6], str),
            "event": np.asarray(cols[7], str),
            "barrier_names": np.asarray(self.barrier_names, str),
            "rate_hz": np.asarray(self.rate_hz),
            "mode": np.asarray(self.mode),
            "scene": np.asarray(self.scene),
        }

    def save(self, path: str | Path) -> Path:
        """Write the ``.npz`` file (module doc); returns its path."""
        path = Path(path)
        if not path.parent.is_dir():
            raise SemsafeError(f"{path}: the folder {path.parent} does not exist")
        with path.open("wb") as f:
            np.savez_compressed(f, **self.arrays())
        return path


def load_session(path: str | Path) -> dict[str, np.ndarray]:
    """The arrays of a saved session (module doc); a clear error for anything else."""
    try:
        with np.load(path, allow_pickle=False) as data:
            session = {k: data[k] for k in data.files}
    except (OSError, ValueError, EOFError) as exc:
        raise SemsafeError(f"{path}: not a semsafe session file ({exc})") from exc
    missing = {"t", "q", "dq"} - set(session)
    if missing:
        raise SemsafeError(f"{path}: not a semsafe session file (no {', '.join(sorted(missing))})")
    return session
