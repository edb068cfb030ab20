"""Geometry: superquadrics and primitive solids, and superquadrics fitted to point clouds.

* ``shapes``: the superquadric (its gauge, gradients and packing for compiled kernels), the
  primitive solids of scene files and their enclosing superquadrics, fitted parts as obstacles,
  and surface sampling.
* ``fitting``: one superquadric fitted to a cloud (its least-squares problem and compiled
  residuals; plates for thin clouds), unions for non-convex clouds, and the envelope that holds
  a whole measured cloud.
* ``rotations``: rotation conversions, in one place; ``pointcloud_io``: clouds from files.

Geometry knows nothing of the world model: the relation regions built on shapes live in
``semsafe.world``.
"""
