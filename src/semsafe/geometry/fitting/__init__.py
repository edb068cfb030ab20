"""Fitting superquadrics to point clouds.

``single_fit`` fits one superquadric and grows it into a conservative envelope, with its
least-squares problem (``least_squares``), compiled residuals and Jacobians (``residuals``) and
the plate model of thin clouds (``plate_distance``); ``union_fit`` splits non-convex clouds
into unions (``plane_hypotheses`` scores split planes, ``cloud_neighbours`` shares one
neighbour query); ``cloud_envelope`` fits a subsample of a cloud of any size and holds the
whole of it.
"""

from semsafe.geometry.fitting.cloud_envelope import fit_cloud, fit_clouds
from semsafe.geometry.fitting.single_fit import SuperquadricFit, fit_superquadric
from semsafe.geometry.fitting.union_fit import UnionFit, fit_union

__all__ = ["SuperquadricFit", "UnionFit", "fit_cloud", "fit_clouds", "fit_superquadric", "fit_union"]
