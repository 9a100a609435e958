"""Compile every CUDA kernel of the backend to PTX for a given GPU, without a GPU.

    NUMBA_ENABLE_CUDASIM=0 python -m sphidem.backends.cuda.ptx_check [--cc 9.0]

The simulator (``NUMBA_ENABLE_CUDASIM=1``) runs the kernels as Python, so it cannot tell whether
numba-cuda can type and compile them for a real device; this does, with NVVM and NVRTC from the
``nvidia-cuda-nvcc-cu12`` and ``nvidia-cuda-nvrtc-cu12`` wheels (no driver needed). Each
kernel's argument types are listed in :data:`SIGNATURES`; a kernel missing there is an error.
"""

import argparse
import sys
import types


def _types():
    from numba import types as t

    f64, i64 = t.float64, t.int64
    return (f64, i64, f64[::1], f64[:, ::1], i64[::1], t.boolean, t.boolean[::1], f64[:, :, ::1],
            i64[:, ::1])


def signatures():
    """Kernel name → argument types (the launches of :mod:`.fluid` and :mod:`.cells`)."""
    f64, i64, A1, A2, I1, b, B1, A3, I2 = _types()
    pair_passes = {
        "fluid_pass": (A2, I1, f64, A2, A1, f64, f64, A1, f64, I1, I1, I1, f64, f64, f64, f64, f64,
                       f64, f64, f64, f64, f64, f64, f64, A2, A1, A1, A1),
        "boundary_pass": (I1, A2, A2, A1, A1, A1, f64, A2, f64, A1, f64, I1, I1, f64, f64, f64, f64,
                          f64, f64, A2),
        "dbc_rates": (A2, A2, A1, A2, f64, A1, f64, I1, I1, f64, f64, A1),
    }
    return {
        "kernels.pack": (A2, A2, A1, A1, I1, A2),
        "kernels.pressure": (A1, f64, f64, f64, A1),
        "kernels.mdbc_state": (A2, A2, A2, f64, A1, f64, I1, I1, f64, f64, f64, f64, f64, f64, f64, f64,
                               b, A1, A1),
        **{f"kernels.{k}": sig for k, sig in pair_passes.items()},
        **{f"kernels.{k}_mixed": sig for k, sig in pair_passes.items()},
        "kernels.predictor": (A2, A2, A1, A2, A1, f64, A2, A2, A1),
        "kernels.corrector": (A2, A2, A1, A2, A1, f64, A2, A2, A1),
        "kernels.wall_predictor": (A1, A1, f64, f64, A1),
        "kernels.wall_corrector": (A1, A1, f64, f64, A1),
        "kernels.verlet": (A2, A1, A2, A1, f64, b, A2, A2, A1),
        "kernels.wall_verlet": (A1, A1, f64, b, f64, A1),
        "kernels.velocity_change": (A2, A2, A2),
        "kernels.tank_planes": (A2, A2, A1, b, f64, A1, A2),
        "kernels.gather_rows": (A2, I1, A2),
        "kernels.gather": (A1, I1, A1),
        "kernels.squares": (A2, A2, A1, A1),
        "kernels.not_finite": (A2, A2, A1, A1),
        "kernels.not_finite_1d": (A1, A1),
        "kernels.positive": (A1, A1),
        "kernels.corrections": (A1, A2, f64, A1, A1, A1, A1),
        "kernels.outliers": (A2, A1, A1, A1, A1, b, f64, f64, f64, B1, B1, A1),
        "kernels.place": (I1, I1, A2, A2, A2, A2, A3, A2, A2, A2, A2, A2, A2),
        "kernels.force_torque": (I1, A2, A2, f64, I1, A2, A3),
        "kernels.solid_surfaces": (A2, A2, A2, A2, A2, A3, I1, A1, A1, I1, I2, A2, A1, A1, f64, I1, I1, I1, b, A1, b,
                                   f64, f64, A2, I2, A3, A1, A2, A1),
        "kernels.grain_corrections": (A2, A1, f64, A2, A2, I2, A3, A3, A2),
        "dem.rotations": (A2, A3),
        "dem.node_positions": (A2, A3, I1, I1, I1, A2, A2),
        "dem.slot_overlaps": (I2, I1, A2, A3, A1, I1, I1, A2, A1, I1, I2, A2, A1, A1, A2),
        "dem.pair_forces": (I2, I1, A2, A2, A2, A3, A1, A1, I1, I1, I1, A1, A2, A1, I1, I2, A2, A1, A1, A2, A2,
                            f64, f64, b, A1, f64, f64, A2, A2, A2, A1, I1),
        "dem.wall_forces": (A2, A2, A2, A1, I1, I1, I1, A1, A2, A2, A2, A3, f64, f64, b, A1, f64, f64, B1, A2, A2,
                            A1),
        "dem.gather_and_integrate": (I2, I1, I1, I1, A2, A2, A2, A2, A2, A1, A1, A2, A2, A2, A2, A2, A2, A2, A2, B1,
                                     i64, f64, f64, A2, A2),
        "cells._keys": (A2, A1, f64, I1, I1),
        "cells._starts": (I1, I1, i64, i64, I1),
    }


def kernels():
    """Every CUDA kernel of the backend's modules: qualified name → dispatcher."""
    from . import cells, dem
    from . import kernels as k

    out = {}
    for mod_name, mod in (("kernels", k), ("cells", cells), ("dem", dem)):
        for name, obj in vars(mod).items():
            if type(obj).__name__ in ("CUDADispatcher", "FakeCUDAKernel") and not _is_device(obj):
                out[f"{mod_name}.{name}"] = obj
    return out


def _is_device(obj):
    opts = getattr(obj, "targetoptions", None)
    return bool(opts.get("device")) if opts is not None else bool(getattr(obj, "_device", False))


def compile_all(cc=(9, 0)):
    """PTX of every kernel for compute capability ``cc``: name → PTX text."""
    from numba import config, cuda

    if config.ENABLE_CUDASIM:
        raise RuntimeError("set NUMBA_ENABLE_CUDASIM=0: the simulator compiles nothing")
    import numba.cuda.dispatcher as disp

    # device functions ask the current device for its compute capability: answer for it
    disp.get_current_device = lambda: types.SimpleNamespace(compute_capability=tuple(cc))
    sigs = signatures()
    found = kernels()
    missing = sorted(set(found) - set(sigs))
    if missing:
        raise RuntimeError(f"no signature for {missing} in sphidem.backends.cuda.ptx_check.signatures")
    out = {}
    for name, fn in found.items():
        ptx, _ = cuda.compile_ptx(fn.py_func, sigs[name], cc=tuple(cc))
        out[name] = ptx
    return out


def float_instructions(ptx):
    """(float32, float64) arithmetic instructions in a PTX text (add, mul, fma, div, sqrt, ...)."""
    import re

    ops = r"(?:add|sub|mul|fma|div|sqrt|rcp|rsqrt|neg|abs|min|max)"
    return tuple(len(re.findall(rf"^\s*{ops}(?:\.\w+)*\.f{bits}\b", ptx, re.M)) for bits in (32, 64))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cc", default="9.0", help="compute capability, e.g. 9.0 (H100/H200)")
    a = ap.parse_args(argv)
    cc = tuple(int(p) for p in a.cc.split("."))
    for name, ptx in compile_all(cc).items():
        f32, f64 = float_instructions(ptx)
        print(f"{name:28s} {len(ptx):8d} characters of PTX, {f32:4d} float32 / {f64:4d} float64 instructions")
    return 0


if __name__ == "__main__":
    sys.exit(main())
