"""Backends: where the arrays live and which compiled loops run over them.

The physical laws (:mod:`sphidem.physics`) and the per-particle bodies of the passes are plain
functions, compiled per backend by a :class:`~sphidem.backends.compile.Compiler`:

- ``"cpu"`` (:mod:`.cpu`): numba ``njit``/``prange`` loops, float64, NumPy arrays;
- ``"cuda"`` (:mod:`.cuda`): numba-cuda kernels, device-resident arrays (``pip install
  sphidem[cuda]``, an NVIDIA GPU and driver; ``NUMBA_ENABLE_CUDASIM=1`` runs the same kernels
  in numba's simulator, slowly, for the tests).

``run.backend`` in a case file and ``sphidem run --backend`` choose one.
"""

from ..errors import InputError

BACKENDS = ("cpu", "cuda")


class BackendUnavailable(InputError):
    """The chosen backend cannot run here; the message names what is missing (one line; the CLI
    exits with status 2)."""


def cuda_missing() -> str | None:
    """None if the CUDA backend can run here, else what is missing (one line)."""
    try:
        from numba import cuda
    except ImportError as exc:  # numba-cuda not installed
        return f"numba-cuda is not installed ({exc}); install it with `pip install sphidem[cuda]`"
    try:
        if cuda.is_available():
            return None
    except Exception as exc:  # a broken driver or toolkit
        return f"numba-cuda found no usable GPU ({type(exc).__name__}: {exc})"
    return ("numba-cuda found no CUDA GPU and driver (set NUMBA_ENABLE_CUDASIM=1 to run its "
            "simulator, slowly)")


def require(name: str, source: str = "run") -> str:
    """Check that backend ``name`` exists and can run here; returns it, raises
    :class:`~sphidem.errors.InputError` (unknown name) or :class:`BackendUnavailable`."""
    if name not in BACKENDS:
        raise InputError(source, f"must be one of {BACKENDS}, got {name!r}", field="backend")
    if name == "cuda":
        missing = cuda_missing()
        if missing:
            raise BackendUnavailable(source, f"'cuda' cannot run here: {missing}", field="backend")
    return name


def fluid_backend(name: str):
    """The fluid backend class of backend ``name`` (:class:`~sphidem.backends.cpu.fluid.CpuFluid` or
    :class:`~sphidem.backends.cuda.fluid.CudaFluid`; the CUDA module is imported only when asked)."""
    if require(name) == "cuda":
        from .cuda.fluid import CudaFluid

        return CudaFluid
    from .cpu.fluid import CpuFluid

    return CpuFluid


def dem_backend(name: str):
    """(DemSolver class, state converter) of backend ``name``: the CUDA solver steps a state whose
    contact springs live on the device (:class:`~sphidem.backends.cuda.dem.CudaDemState`)."""
    if name == "cuda":
        require(name)
        from .cuda.dem import CudaDemSolver, CudaDemState

        return CudaDemSolver, CudaDemState.of
    from ..dem.solver import DemSolver

    return DemSolver, lambda state: state
