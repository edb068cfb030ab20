"""Checking a YAML document field by field: the one helper every reader of semsafe's files uses.

A ``FieldChecker`` is made with the reader's own error, a function of (field path, message)
that names its file (``SceneError``, ``RobotModelError``, ``DatasetError``); each check takes a
value and its field path (``objects[2].parts[0].size``, empty for the document itself) and
returns the checked value or raises that error, so every file reports a bad field the same way:
``FILE: FIELD: MESSAGE``, on one line.
"""

from __future__ import annotations

from collections.abc import Callable, Collection
from typing import Any

import numpy as np


def field_path(where: str, key: str) -> str:
    """The path of field ``key`` inside the field ``where`` (empty: the document)."""
    return f"{where}.{key}" if where else key


class FieldChecker:
    """The checks of one document, raising ``error(field, message)`` (module doc)."""

    def __init__(self, error: Callable[[str, str], Exception]) -> None:
        self.error = error

    def fail(self, where: str, message: str) -> Exception:
        """The reader's error for the field ``where`` (to raise)."""
        return self.error(where, message)

    def mapping(
        self, value: Any, where: str, allowed: Collection[str], required: Collection[str] = ()
    ) -> dict:
        """``value`` as a mapping with only ``allowed`` keys and every ``required`` one."""
        if not isinstance(value, dict):
            raise self.fail(where, f"must be a mapping, got {type(value).__name__}")
        unknown = sorted(set(map(str, value)) - set(allowed))
        if unknown:
            raise self.fail(
                field_path(where, unknown[0]), f"unknown field; valid fields: {', '.join(sorted(allowed))}"
            )
        missing = [key for key in sorted(required) if key not in value]
        if missing:
            raise self.fail(field_path(where, missing[0]), "required field missing")
        return value

    def text(self, value: Any, where: str) -> str:
        """A non-empty string."""
        if not isinstance(value, str) or not value.strip():
            raise self.fail(where, "must be a non-empty string")
        return value

    def string(self, value: Any, where: str) -> str:
        """Any string."""
        if not isinstance(value, str):
            raise self.fail(where, "must be a string")
        return value

    def names(
        self, value: Any, where: str, within: Collection[str] | None = None, what: str = "object names"
    ):
        """A list of non-empty strings (``what`` says what they name), each in ``within`` if
        given."""
        if not (isinstance(value, list) and all(isinstance(v, str) and v for v in value)):
            raise self.fail(where, f"must be a list of {what}")
        if within is not None and not all(v in within for v in value):
            raise self.fail(where, f"must be a list of {what}")
        return value

    def numbers(self, value: Any, where: str, length: int | None = None) -> np.ndarray:
        """A list of finite numbers (``length`` of them, if given) as a float array."""
        if not isinstance(value, list) or not all(
            isinstance(v, int | float) and not isinstance(v, bool) for v in value
        ):
            raise self.fail(where, f"must be a list of numbers, got {value!r}")
        try:
            arr = np.array(value, dtype=float)
        except OverflowError as exc:
            raise self.fail(where, "values must be finite") from exc
        if length is not None and arr.size != length:
            raise self.fail(where, f"must have {length} values, got {arr.size}")
        if not np.all(np.isfinite(arr)):
            raise self.fail(where, "values must be finite")
        return arr
