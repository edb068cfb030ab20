"""Exceptions of semsafe: one root, one subclass per failure; and how to tell Ctrl+C's."""

from __future__ import annotations


class SemsafeError(Exception):
    """Root of every error semsafe raises on purpose.

    Subclasses whose constructor takes other arguments than the message keep them in
    ``_fields`` order, so that an error survives pickling (worker pools send them back)."""

    _fields: tuple[str, ...] = ()

    def __reduce__(self):
        if not self._fields:
            return super().__reduce__()
        return type(self), tuple(getattr(self, f) for f in self._fields)


class InvalidInputError(SemsafeError, ValueError):
    """An argument has a wrong shape, a non-finite value or is out of range."""


class SceneError(SemsafeError):
    """A scene file is malformed. Carries the file and the field that failed.

    Attributes:
        path: The scene file.
        field: Dotted path of the offending field, e.g. ``objects[2].parts[0].size``.
    """

    _fields = ("path", "field", "message")

    def __init__(self, path: str, field: str, message: str) -> None:
        self.path = path
        self.field = field
        self.message = message
        super().__init__(f"{path}: {field}: {message}")


class SafetyMapError(SceneError):
    """A safety map folder is malformed: names the file (``safety_map.yaml``) and the field."""


class RobotModelError(SemsafeError):
    """A robot model or its spec is inconsistent (unknown joint, body or site)."""


class UnknownNameError(SemsafeError, KeyError):
    """A name (object, relation, solver, backend) is not one of the valid choices."""

    _fields = ("kind", "name", "choices")

    def __init__(self, kind: str, name: str, choices: list[str] | tuple[str, ...]) -> None:
        self.kind = kind
        self.name = name
        self.choices = tuple(choices)
        super().__init__(f"unknown {kind} {name!r}; valid choices: {', '.join(map(str, choices))}")

    def __str__(self) -> str:  # KeyError would quote the message
        return self.args[0]


class SolverNotInstalledError(SemsafeError, ImportError):
    """A QP backend was asked for whose package is not installed."""


class PointCloudError(SemsafeError):
    """A point cloud cannot be read or cannot be fitted. Carries the source and the reason."""

    _fields = ("source", "reason")

    def __init__(self, source: str, reason: str) -> None:
        self.source = source
        self.reason = reason
        super().__init__(f"{source}: {reason}" if source else reason)


class DatasetError(SemsafeError):
    """A reasoning benchmark dataset is malformed. Names the file, the case and the field."""

    _fields = ("path", "case", "field", "message")

    def __init__(self, path: str, case: str, field: str, message: str) -> None:
        self.path = path
        self.case = case
        self.field = field
        self.message = message
        super().__init__(f"{path}: case {case}: {field}: {message}")


class ReasoningError(SemsafeError):
    """Semantic reasoning cannot start (no objects, an unreadable image, a failed description)."""


class FrameError(SemsafeError):
    """An RGB-D frame or a frame folder is unusable. Names the frame (or file) and the reason."""

    _fields = ("frame", "reason")

    def __init__(self, frame: str, reason: str) -> None:
        self.frame = frame
        self.reason = reason
        super().__init__(f"{frame}: {reason}")


class RobotConnectionError(SemsafeError):
    """A robot (real or simulated) cannot be reached, or refused a command."""


def interrupted_by_ctrl_c(exc: BaseException | None) -> bool:
    """Whether ``exc`` is Ctrl+C's KeyboardInterrupt, or was caused by one: numba's loader turns
    a KeyboardInterrupt raised while it loads a cached kernel into a SystemError."""
    while exc is not None:
        if isinstance(exc, KeyboardInterrupt):
            return True
        exc = exc.__cause__ or exc.__context__
    return False
