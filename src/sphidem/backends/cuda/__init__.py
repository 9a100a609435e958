"""The CUDA backend: numba-cuda kernels around the same plain laws and bodies as the CPU.

Imported only when ``run.backend = "cuda"`` is chosen (numba-cuda is an optional dependency,
``pip install sphidem[cuda]``). :mod:`.compiler` compiles the plain functions as device
functions, :mod:`.kernels` wraps them in one-thread-per-particle kernels, :mod:`.cells` builds
the cell lists by a device sort, :mod:`.state` holds the fluid's state on the device,
:mod:`.fluid` is the fluid backend (the step's and the coupling's operations on it) and
:mod:`.dem` the DEM sub-steps on the device.
"""
