"""Weakly compressible SPH fluid, DualSPHysics v5 formulation (Domínguez et al. 2022).

Wendland C2 kernel, Tait EOS, artificial (and optional laminar) viscosity, Fourtakas density
diffusion, symplectic integration with a variable CFL time step, DBC or mDBC walls, cell-linked
neighbour lists, probes, VTK output. Public surface::

    from sphidem.sph import FluidParameters, FluidSystem, build_case, run_fluid_case

(:class:`FluidModel` the constants, :class:`FluidState` the arrays, :class:`FluidSystem` the solver.)
"""

from .boundary import BoundaryParticles, body_force_torque, tank_walls, wall_layers
from .cases import (FluidCase, build_case, dam_break_case, fill_block, hydrostatic_case,
                    run_fluid_case, surge_case, surge_front, tank_system)
from .probes import DiagnosticsWriter, ProbeWriter, probe_pressure, water_level
from .model import FluidModel
from .state import FluidState
from .system import Every, FluidInstabilityError, FluidParameters, FluidSystem
from .vtk_output import VtkWriter, write_pvd, write_vtp

__all__ = [
    "BoundaryParticles", "DiagnosticsWriter", "Every", "FluidCase", "FluidInstabilityError",
    "FluidModel", "FluidParameters", "FluidState", "FluidSystem", "ProbeWriter", "VtkWriter", "body_force_torque",
    "build_case", "dam_break_case", "fill_block", "hydrostatic_case", "probe_pressure",
    "run_fluid_case", "surge_case", "surge_front", "tank_system", "tank_walls", "wall_layers",
    "water_level", "write_pvd", "write_vtp",
]
