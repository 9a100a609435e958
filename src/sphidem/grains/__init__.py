"""Grains for the image-based DEM: level sets, mass properties and surface nodes (DESIGN §3).

Entry points: :func:`from_mask` (a binary voxel image), :mod:`shapes` (sphere, box,
ellipsoid, meshes), :func:`library.grains_from_image` and :func:`library.ct_sample`.
"""

from .grain_shape import GrainShape, from_distance_grid, from_mask

__all__ = ["GrainShape", "from_mask", "from_distance_grid"]
