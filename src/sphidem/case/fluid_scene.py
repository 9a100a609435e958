"""From a case's [fluid] and [sph] sections to a :class:`~sphidem.sph.FluidSystem` in the tank.

Fluid particles fill the blocks on the lattice (i + ½)dp; those inside a grain (φ ≥ 0) are
removed, and those closer than ``sph.grain_clearance``·dp outside its surface.

With mDBC the default clearance is 0: every lattice site outside the grain stays fluid, as
DualSPHysics' GenCase fills a geometry. Where the grain's lattice meets the fluid's (a grain
centred on a lattice node, or ``sph.grain_lattice = "tank"``) fluid and boundary particles
then continue one lattice across the surface; elsewhere the spacing across it averages dp,
not 1.5 dp as with a dp/2 clearance. With one lattice, the fluid load on a grain at rest in still water is ρ_f g
times the grain's lattice volume (the number of sites with φ ≥ 0, times dp³): measured on a
fixed sphere of R = 4 dp at mid-depth, 1.045 ρ_f g V, its lattice volume being 1.045 V; a
lattice-aligned 8 dp cube 1.000. A clearance of dp/2 (the old rule, still the DBC default)
leaves empty sites wherever a curved surface passes between lattice sites; the fluid fills
them and stays compressed within one kernel support of the surface (up to +19 % of the
hydrostatic pressure), and the same sphere felt 1.15 ρ_f g V, at R = 2 dp 1.09.
On lattice-aligned faces both rules keep the site exactly dp/2 outside (removing it too left
a gap of 2dp and floated a box a whole dp too high). The tank walls are layers of boundary
particles covering 2h.
"""

from __future__ import annotations

import math

import numpy as np

from ..backends import require
from ..dem.rigid_motion import rotation_matrices
from ..errors import InputError
from ..precision import REAL
from ..sph import FluidParameters, FluidSystem, fill_block, tank_walls, wall_layers


def fluid_parameters(case) -> FluidParameters:
    f, s = case.fluid, case.sph
    return FluidParameters(dp=f.dp, hdp=s.hdp, rho0=f.density, coefsound=s.coefsound, alpha=s.alpha,
                           delta=s.delta, nu=f.viscosity, boundary=s.boundary, cfl=s.cfl,
                           gravity=tuple(case.dem.gravity), h_swl=s.h_swl, resort_every=s.resort_every,
                           parallel=case.run.parallel, mdbc_dry=s.mdbc_dry,
                           p_min=-math.inf if s.min_pressure is None else s.min_pressure, wall_loads=s.wall_loads,
                           impermeable=s.impermeable, precision=case.run.precision,
                           mdbc_corrector=s.mdbc_corrector, integrator=s.integrator,
                           verlet_steps=s.verlet_steps)


def build_fluid(case, source, model=None, state=None) -> FluidSystem:
    """The fluid system of ``case``, with the grains' volumes cut out of the water."""
    params = fluid_parameters(case)
    dp = params.dp
    size = np.asarray(case.domain.size, REAL)
    blocks = []
    for k, b in enumerate(case.fluid.blocks):
        lo, hi = np.asarray(b.min), np.asarray(b.max)
        if np.any(hi <= lo) or np.any(lo < 0) or np.any(hi > size + 1e-12):
            raise InputError(source, f"block [{lo.tolist()}, {hi.tolist()}] m must lie inside the tank "
                             f"[0, {size.tolist()}] m with max > min", field=f"fluid.blocks.{k}")
        blocks.append(fill_block(lo, hi, dp))
    fluid_x = np.concatenate(blocks)
    if fluid_x.shape[0] == 0:
        raise InputError(source, f"the blocks hold no particle at dp = {dp} m", field="fluid.blocks")
    if model is not None and model.n_grains:
        rot = rotation_matrices(state.q)
        keep = np.ones(len(fluid_x), bool)
        clear = case.sph.grain_clearance
        clear = (0.0 if params.boundary == "mdbc" else 0.5) * dp if clear is None else clear * dp
        for g in range(model.n_grains):
            shape = model.shapes[model.grain_shape[g]]
            near = np.linalg.norm(fluid_x - state.x[g], axis=1) < shape.bounding_radius + dp
            if near.any():
                body = (fluid_x[near] - state.x[g]) @ rot[g]
                phi, _ = shape.phi_grad(body)
                idx = np.nonzero(near)[0]
                # remove the sites inside, and those closer than the clearance outside (a site
                # exactly at the clearance is kept, up to round-off)
                keep[idx[phi > -clear * (1.0 - 1e-6) if clear > 0 else phi >= 0.0]] = False
        fluid_x = fluid_x[keep]
    h = params.hdp * dp
    layers = wall_layers(h, dp)
    walls = tank_walls(size, dp, layers)
    pad = layers * dp + 2.0 * h
    lo = -np.full(3, pad)
    hi = size + pad
    hi[2] = size[2] + case.sph.headroom
    backend = require(case.run.backend, source=f"{source}: run")
    try:
        return FluidSystem.build(params, fluid_x, walls, lo, hi, tank_size=size, open_top=case.domain.open_top,
                                 backend=backend)
    except InputError as exc:
        raise InputError(source, exc.problem, field=f"sph.{exc.field}" if exc.field else "sph") from None
