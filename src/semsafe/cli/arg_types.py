"""Argument types of the ``semsafe`` command: checked numbers with one-line errors."""

from __future__ import annotations

import argparse
import math


def positive_int(text: str) -> int:
    value = int(text)
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be a positive integer, got {text}")
    return value


def duration(text: str) -> float:
    value = float(text)
    if not (math.isfinite(value) and value > 0):
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text}")
    return value


def rate(text: str) -> float:
    value = float(text)
    if not 1.0 <= value <= 1000.0:
        raise argparse.ArgumentTypeError(f"rate must lie in [1, 1000] Hz, got {text}")
    return value


def renamed(new: str, meaning: str) -> type[argparse.Action]:
    """An action for a flag that was renamed: using it is an error naming ``new`` (``meaning``:
    what the new flag chooses), before any work starts."""

    class Renamed(argparse.Action):
        def __call__(self, parser, namespace, values, option_string=None) -> None:
            parser.error(f"{option_string} is now {new} ({meaning})")

    return Renamed
