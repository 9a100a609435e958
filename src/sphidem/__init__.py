"""sphidem: weakly compressible SPH coupled two-way with an image-based level-set DEM.

Grains come from 3D images (CT scans, labelled volumes, binary masks), triangle meshes or
analytic shapes; see ``sphidem.grains``. SI units throughout, z up.
"""

from .threads import configure_environment as _configure_environment

_configure_environment()  # before any module imports numba (see sphidem.threads)

__version__ = "0.1.0"
