"""Optional dependencies (the extras of ``pyproject.toml``): import one, or say how to install it."""

from __future__ import annotations

import importlib
from types import ModuleType

from semsafe.exceptions import FrameError


def require(module: str, extra: str, where: str) -> ModuleType:
    """``module`` imported, or a ``FrameError`` at ``where`` naming ``pip install 'semsafe[extra]'``."""
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise FrameError(where, f"needs {module}: pip install 'semsafe[{extra}]' ({exc})") from exc
