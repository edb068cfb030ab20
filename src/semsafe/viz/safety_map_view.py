"""A picture of a safety map: top view and 3-D view, envelopes by object, forbidden regions in red."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from scipy.spatial import ConvexHull

from semsafe.geometry.shapes.surface_sampling import sample_superquadric
from semsafe.world.safety_map import SafetyMap

POINTS_PER_ENVELOPE = 600
GRID_ROWS = 16
"""Latitudes of each drawn surface (twice as many longitudes)."""
REGION_CLIP_Z = 0.6
"""[m] Regions that reach the workspace top are drawn up to this height, so the scene stays legible."""


def _surface(parts, rng: np.random.Generator) -> np.ndarray:
    """Points (N, 3) [m] on the envelopes (margin 0) of ``parts``."""
    clouds = [sample_superquadric(p.envelope(0.0), POINTS_PER_ENVELOPE, rng)[0] for p in parts]
    return np.vstack(clouds) if clouds else np.zeros((0, 3))


def _surface_grid(sq, rows: int = GRID_ROWS) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(X, Y, Z), each (rows, 2 rows) [m]: the surface of ``sq`` on a latitude-longitude grid of
    directions in its own frame, each ray from the centre ended where the gauge is 1 (the
    surface is star-shaped about the centre), for ``plot_surface``."""
    lat, lon = np.meshgrid(np.linspace(-np.pi / 2, np.pi / 2, rows), np.linspace(-np.pi, np.pi, 2 * rows))
    local = np.stack([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)], axis=-1)
    u = local.reshape(-1, 3) @ sq.rotation.T
    points = sq.center + u / sq.gauge(sq.center + u)[0][:, None]
    return tuple(points[:, k].reshape(lat.shape).T for k in range(3))


def save_safety_map_picture(safety_map: SafetyMap, path: str | Path) -> None:
    """Write a PNG: top view (x forward up the page, y to the robot's left; each region's
    outline from above) and a 3-D view (every envelope and region drawn as a surface)."""
    from semsafe.viz.plots import pyplot

    plt = pyplot()

    rng = np.random.default_rng(0)
    fig = plt.figure(figsize=(12, 5.5))
    top = fig.add_subplot(1, 2, 1)
    view = fig.add_subplot(1, 2, 2, projection="3d")
    colours = plt.get_cmap("tab10")
    for k, obj in enumerate(safety_map.objects):
        pts = _surface(obj.parts, rng)
        c = colours(k % 10)
        top.scatter(pts[:, 1], pts[:, 0], s=1, color=c, alpha=0.6)
        for part in obj.parts:
            view.plot_surface(*_surface_grid(part.envelope(0.0)), color=c, alpha=0.6, linewidth=0)
        centre = pts.mean(axis=0)
        flag = " (unknown)" if obj.name in safety_map.context.unknown else ""
        top.annotate(obj.name + flag, (centre[1], centre[0]), fontsize=8, ha="center", weight="bold")
    for region in safety_map.regions:
        for part in region.parts:
            pts = _surface([part], rng)
            pts = pts[pts[:, 2] <= REGION_CLIP_Z]
            if len(pts) < 4:
                continue
            hull = ConvexHull(pts[:, :2])
            outline = pts[np.append(hull.vertices, hull.vertices[0])]
            top.fill(outline[:, 1], outline[:, 0], color="red", alpha=0.08)
            top.plot(outline[:, 1], outline[:, 0], color="red", lw=0.8, alpha=0.7)
            x, y, z = _surface_grid(part.envelope(0.0))
            view.plot_surface(x, y, np.minimum(z, REGION_CLIP_Z), color="red", alpha=0.15, linewidth=0)
    top.scatter([0.0], [0.0], marker="^", s=80, color="black")
    top.annotate(
        "robot base", (0.0, 0.0), fontsize=8, xytext=(0, -12), textcoords="offset points", ha="center"
    )
    top.set_xlabel("y [m] (robot's left)")
    top.set_ylabel("x [m] (forward)")
    top.invert_xaxis()
    top.set_aspect("equal")
    held = safety_map.held.name if safety_map.held else "nothing"
    ctx = safety_map.context
    top.set_title(
        f"held: {held}; {len(ctx.relations)} unsafe relations, caution {len(ctx.caution)}, "
        f"rotation {ctx.rotation}",
        fontsize=9,
    )
    view.set_xlabel("x [m]")
    view.set_ylabel("y [m]")
    view.set_zlabel("z [m]")
    view.set_title("envelopes (colour) and forbidden regions (red)", fontsize=9)
    view.set_box_aspect([hi - lo for lo, hi in (view.get_xlim3d(), view.get_ylim3d(), view.get_zlim3d())])
    view.view_init(elev=25, azim=-140)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
