"""The laws of :mod:`sphidem.physics` compiled for the CPU, for loops that call them directly."""

from ...physics import contact, eos, impermeability, kernel, levelset, mdbc, sph_pairs
from .compiler import cpu

wendland_alpha_d = cpu(kernel.wendland_alpha_d)
wendland_w = cpu(kernel.wendland_w)
wendland_f = cpu(kernel.wendland_f)
wendland_f_near = cpu(kernel.wendland_f_near)
wendland_wf_near = cpu(kernel.wendland_wf_near)

tait_pressure = cpu(eos.tait_pressure)
floored_pressure = cpu(eos.floored_pressure)
tait_density = cpu(eos.tait_density)
hydrostatic_density = cpu(eos.hydrostatic_density)

artificial_viscosity = cpu(sph_pairs.artificial_viscosity)
momentum_pair = cpu(sph_pairs.momentum_pair)
continuity_pair = cpu(sph_pairs.continuity_pair)
hydrostatic_density_series = cpu(sph_pairs.hydrostatic_density_series)
diffusion_pair = cpu(sph_pairs.diffusion_pair)

solve4 = cpu(mdbc.solve4)
linear_extrapolation = cpu(mdbc.linear_extrapolation)

phi_grad_flat = cpu(levelset.phi_grad_flat)

damping_ratio = cpu(contact.damping_ratio)
contact_dashpot = cpu(contact.contact_dashpot)
node_force = cpu(contact.node_force)

surface_contact = cpu(impermeability.surface_contact)
two_surface_contact = cpu(impermeability.two_surface_contact)
