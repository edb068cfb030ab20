"""Figures of the experiments, saved as PNGs (matplotlib without a display)."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from semsafe.viz.plots import pyplot


@contextmanager
def two_panels(path: Path, size: tuple[float, float], title: str = "") -> Iterator[tuple]:
    """Yield (left axes, right axes); on exit lay them out and write ``path``."""
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=size)
    try:
        yield left, right
        if title:
            fig.suptitle(title)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
    finally:
        plt.close(fig)
