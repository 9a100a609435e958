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
