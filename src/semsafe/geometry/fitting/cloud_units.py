"""Scale-free fitting: a cloud in the fit's own units, and the fit back in the cloud's.

The fit's thresholds (a residual's robust scale, the plate test, the size prior, the split rules)
are tuned on tabletop objects in metres. So that they mean the same for any cloud, the fit works
in coordinates x_fit = (x - o) k, o the cloud's centroid and k = REFERENCE_RADIUS / r, r its RMS
distance from o: every cloud reaches the fit with RMS radius REFERENCE_RADIUS, whatever its units
or size, and a cloud scaled by s gives the fit scaled by s (exactly, but for rounding).
``implausible_extent`` tells when a cloud's extent is implausible in metres.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from semsafe.geometry.shapes.superquadric import Superquadric

REFERENCE_RADIUS = 0.05
"""[fit units] The RMS radius every cloud is fitted at: that of a tabletop object in metres."""
PLAUSIBLE_EXTENT = (0.005, 5.0)
"""[m] Extents of an object cloud in metres that a tabletop scene can hold."""


@dataclass(frozen=True)
class CloudUnits:
    """The map x_fit = (x - origin) * factor between a cloud's units and the fit's."""

    origin: np.ndarray
    factor: float

    @staticmethod
    def of(points: np.ndarray) -> CloudUnits:
        """The units of ``points`` (N, 3): centroid and REFERENCE_RADIUS / RMS radius."""
        origin = points.mean(axis=0)
        radius = float(np.sqrt(np.mean(np.sum((points - origin) ** 2, axis=1))))
        return CloudUnits(origin, REFERENCE_RADIUS / radius if radius > 0.0 else 1.0)

    def to_fit(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 3) in the fit's units."""
        return (np.asarray(points, dtype=float) - self.origin) * self.factor

    def superquadric_to_fit(self, sq: Superquadric) -> Superquadric:
        """``sq`` in the fit's units."""
        return Superquadric(
            (sq.center - self.origin) * self.factor, sq.rotation, sq.scale * self.factor, sq.epsilon
        )

    def superquadric_to_cloud(self, sq: Superquadric) -> Superquadric:
        """``sq`` of the fit back in the cloud's units."""
        return Superquadric(
            sq.center / self.factor + self.origin, sq.rotation, sq.scale / self.factor, sq.epsilon
        )

    def fit_to_fit(self, fit):
        """A ``SuperquadricFit`` in the cloud's units, in the fit's (a refit's start)."""
        return self._mapped(fit, self.superquadric_to_fit, self.factor, self.to_fit)

    def fit_to_cloud(self, fit):
        """A ``SuperquadricFit`` of the fit back in the cloud's units."""
        return self._mapped(fit, self.superquadric_to_cloud, 1.0 / self.factor, self.cloud_point)

    def cloud_point(self, points: np.ndarray) -> np.ndarray:
        """Points (N, 3) of the fit's units in the cloud's."""
        return np.asarray(points, dtype=float) / self.factor + self.origin

    @staticmethod
    def _mapped(fit, superquadric, length: float, point):
        return replace(
            fit,
            fitted=superquadric(fit.fitted),
            envelope=superquadric(fit.envelope),
            rms=fit.rms * length,
            sigma=fit.sigma * length,
            viewpoints=point(fit.viewpoints) if len(fit.viewpoints) else fit.viewpoints,
        )


def implausible_extent(points: np.ndarray) -> str | None:
    """A warning when the largest extent of ``points`` (N, 3) lies outside PLAUSIBLE_EXTENT read
    as metres (a cloud in millimetres, say), else None."""
    pts = np.asarray(points, dtype=float)
    if len(pts) == 0:
        return None
    extent = float(np.max(pts.max(axis=0) - pts.min(axis=0)))
    lo, hi = PLAUSIBLE_EXTENT
    if lo <= extent <= hi:
        return None
    return (
        f"the cloud spans {extent:.4g} units: implausible for an object in metres "
        f"({lo * 1e3:g} mm to {hi:g} m); convert it to metres (the filter's units)"
    )
