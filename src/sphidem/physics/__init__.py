"""The physical laws, written once as plain scalar functions (math only, no backend decorator).

Each backend compiles them (:mod:`sphidem.backends`): ``njit`` for the CPU,
``cuda.jit(device=True)`` for CUDA. The modules:

- :mod:`.kernel`: Wendland C2 kernel W and its gradient factor F;
- :mod:`.eos`: Tait equation of state, sound speed, hydrostatic density;
- :mod:`.sph_pairs`: the pair terms of momentum (artificial and laminar viscosity), continuity
  and Fourtakas density diffusion;
- :mod:`.mdbc`: the 4×4 solve and the extrapolation of mDBC;
- :mod:`.levelset`: trilinear level-set value and gradient;
- :mod:`.contact`: the per-node DEM contact law.
"""
