"""The scene files that ship with semsafe (the paper's Table II scenes and a cluttered desk)."""

from pathlib import Path

SCENE_DIR = Path(__file__).parent


def shipped_scenes() -> list[Path]:
    """The shipped scene files, sorted by name."""
    return sorted(SCENE_DIR.glob("*.yaml"))
