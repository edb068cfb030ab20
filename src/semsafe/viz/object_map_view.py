"""A picture of an object map: every object's points seen from above, each named at its centroid."""

from __future__ import annotations

from pathlib import Path

from semsafe.perception.object_map import ObjectMap
from semsafe.viz.plots import pyplot


def save_object_map_picture(object_map: ObjectMap, path: str | Path) -> None:
    """A PNG of every object's points seen from above, each named at its centroid."""
    plt = pyplot()

    fig, ax = plt.subplots(figsize=(6, 6))
    for o in object_map.objects:
        step = max(1, len(o.points) // 4000)
        p = o.points[::step]
        ax.scatter(p[:, 1], p[:, 0], s=1, c=o.colors[::step] / 255.0)
        c = o.points.mean(axis=0)
        ax.annotate(o.name, (c[1], c[0]), fontsize=8, ha="center")
    ax.set_xlabel("y [m] (robot's left)")
    ax.set_ylabel("x [m] (forward)")
    ax.invert_xaxis()
    ax.set_aspect("equal")
    ax.set_title(f"object map: {len(object_map.objects)} objects from {object_map.frames} frames")
    fig.savefig(path, dpi=120, bbox_inches="tight")
    plt.close(fig)
