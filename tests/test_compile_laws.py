"""The compiler of plain functions: each backend gets its own call graph of compiled twins."""

import math

import numba
import pytest

from sphidem.backends.compile import Compiler, is_plain, plain


@plain
def _square(x):
    return x * x


@plain
def _norm(x, y):
    return math.sqrt(_square(x) + _square(y))


@plain
def _marker(x):
    return x


@plain
def _uses_marker(x):
    return _marker(x) + 1.0


def test_a_plain_function_compiles_with_its_callees():
    cpu = Compiler("cpu-test", lambda fn, options: numba.njit(fn))
    norm = cpu(_norm)
    assert norm(3.0, 4.0) == 5.0
    assert cpu(_norm) is norm  # once per compiler
    assert isinstance(cpu(_square), numba.core.registry.CPUDispatcher)
    assert _norm(3.0, 4.0) == 5.0  # the plain function itself is untouched, and runs as Python


def test_swaps_replace_a_callee_for_one_backend_only():
    @plain
    def doubled(x):
        return 2.0 * x

    swapped = Compiler("swap", lambda fn, options: numba.njit(fn), swaps={"_marker": doubled})
    plain_cpu = Compiler("plain", lambda fn, options: numba.njit(fn))
    assert swapped(_uses_marker)(3.0) == 7.0
    assert plain_cpu(_uses_marker)(3.0) == 4.0


def test_only_marked_functions_compile():
    def unmarked(x):
        return x

    assert not is_plain(unmarked) and is_plain(_square)
    with pytest.raises(TypeError, match="not marked as a plain function"):
        Compiler("x", lambda fn, options: fn)(unmarked)


def test_the_mixed_compilers_keep_the_pair_laws_in_float32():
    """Float literals are narrowed with the arguments: every pair law returns float32 from
    float32 arguments (a bare 0.5 or 1.0 would widen the whole chain to float64)."""
    import numpy as np

    from sphidem.backends.cpu.compiler import cpu, cpu_mixed
    from sphidem.physics import kernel, sph_pairs

    f32 = np.float32
    for law, n in ((kernel.wendland_f_near, 3), (kernel.wendland_wf_near, 4), (sph_pairs.momentum_pair, 15),
                   (sph_pairs.continuity_pair, 3), (sph_pairs.hydrostatic_density_series, 2),
                   (sph_pairs.diffusion_pair, 6), (sph_pairs.artificial_viscosity, 5)):
        fn = cpu_mixed(law)
        out = fn(*[f32(0.3 + 0.1 * k) for k in range(n)])
        ret = fn.nopython_signatures[0].return_type
        assert all(t == numba.float32 for t in getattr(ret, "types", (ret,))), (law.__name__, ret)
        ref = cpu(law)(*[0.3 + 0.1 * k for k in range(n)])
        np.testing.assert_allclose(out, ref, rtol=1e-6)  # the same law, in float32
    # each variant has its own name in numba's cache (the cache keys on name and bytecode only)
    assert cpu_mixed(kernel.wendland_f_near).py_func.__qualname__ != cpu(kernel.wendland_f_near).py_func.__qualname__


@plain
def _literal_heavy(x):
    return 0.5 * x + 1.0 / 3.0


def test_a_literal_cast_compiles_from_the_source_with_every_float_literal_cast():
    import numpy as np

    narrow = Compiler("narrow", lambda fn, options: numba.njit(fn), literal=np.float32)
    fn = narrow(_literal_heavy)
    assert fn(np.float32(2.0)) == np.float32(0.5) * np.float32(2.0) + np.float32(1.0) / np.float32(3.0)
    assert fn.nopython_signatures[0].return_type == numba.float32
    assert Compiler("wide", lambda fn, options: numba.njit(fn))(_literal_heavy)(np.float32(2.0)) == 1.0 + 1.0 / 3.0
