"""What every fluid backend shares: the host-side operations on a state (set-up, exclusions,
probes), written once. A backend (:class:`~sphidem.backends.cpu.fluid.CpuFluid`,
:class:`~sphidem.backends.cuda.fluid.CudaFluid`) adds the step's operations on its own arrays.
"""

from __future__ import annotations

import numpy as np

from ..precision import INDEX
from ..sph import interaction as inter


def acc_targets(body, wall_loads: bool) -> np.ndarray:
    """The boundary particles whose fluid acceleration the boundary pass computes: the bodies'
    (the fluid load on them), and the fixed walls' only with ``wall_loads`` (their DBC density
    rate comes from the fluid pass)."""
    return np.nonzero((np.asarray(body) >= 0) | bool(wall_loads))[0].astype(INDEX)


class FluidBackend:
    """The shared part of a fluid backend; ``state`` is the backend's
    :class:`~sphidem.sph.state.FluidState` (or its device twin), ``model`` the
    :class:`~sphidem.sph.model.FluidModel`."""

    name = ""
    ghost_particles = False
    """It has ``sph.ghost_in_solid = "particle"`` (mDBC ghosts inside another solid)."""

    @property
    def n_fluid(self) -> int:
        return self.state.n_fluid

    @property
    def n_bound(self) -> int:
        return self.state.n_bound

    def boundary_changed(self) -> None:
        """The boundary particles were replaced (added, re-ordered, restored): the boundary
        pass's targets, whether there are bodies, and (per backend) the cell list."""
        body = self.state.bound.body
        self.acc_targets = acc_targets(body, self.model.params.wall_loads)
        self.has_bodies = bool(np.any(body >= 0))

    def add_boundary(self, particles, rho) -> None:
        """Append boundary particles with densities ``rho`` and re-sort the boundary by cell
        (on the host: a set-up step)."""
        self.state.append_boundary(particles, rho)
        self.state.sort_boundary(self.model.grid)
        self.boundary_changed()

    def exclude(self, mask) -> np.ndarray:
        """Remove the fluid particles of ``mask`` (on the host); returns their ids."""
        return self.state.remove_fluid(~np.asarray(mask, bool))

    def pressure(self, rho):
        """Tait pressure (Pa) of host densities ``rho`` (probes, outputs)."""
        p = self.model.params
        out = np.empty_like(rho)
        inter.pressure_parallel(rho, p.rho0, self.model.b_tait, p.p_min, out)
        return out
