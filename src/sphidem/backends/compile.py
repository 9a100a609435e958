"""One source, several compilers: plain functions compiled per backend.

A *plain* function (marked with :func:`plain`) is ordinary Python on scalars and arrays: the
physical laws of :mod:`sphidem.physics` and the per-particle bodies of the passes. No backend's
decorator is on it. A :class:`Compiler` turns it into one backend's function (numba ``njit``
for the CPU, ``cuda.jit(device=True)`` for CUDA): it compiles a copy whose globals bind every
plain function the source names to that function's compiled twin for the same backend (compiled
first, recursively), and the names in ``swaps`` to backend-specific replacements (a CPU
vectorisation intrinsic that a GPU does not need, say). So a law calls another law by its plain
name, and each backend gets a call graph of its own compiled functions (the fbpic pattern,
``../shared/STYLE.md``).

A plain function's globals are read when it is compiled: what it calls must be defined (or
imported) above it in its module.

**Precision variants.** A compiler made with ``literal=np.float32`` compiles each plain function
from its source with every float literal ``c`` written ``literal(c)``: numba types a bare
literal as float64, and float32·float64 is float64, so without this one ``0.5 * q`` would
widen a whole float32 chain. The names :func:`sphidem.precision.real` and
:func:`~sphidem.precision.wide` (identities by default) are swapped for the narrow and wide types,
so that a body can say which of its values are pair arithmetic and which are sums.
"""

from __future__ import annotations

import ast
import inspect
import textwrap
import types

PLAIN_TAG = "_sphidem_plain"
"""Attribute that marks a plain function; its value names the CPU option set (see
:func:`plain`)."""


def plain(fn=None, *, options="scalar"):
    """Mark ``fn`` as a plain function, to be compiled per backend (returns ``fn`` unchanged).

    ``options``: the CPU option set, "pairs" (the SPH pair loops and what they inline: NumPy's
    error model, :data:`sphidem.precision.JIT_PAIRS`), "pairs-parallel" (their ``prange``
    loops, CPU only), "strict" (IEEE arithmetic, no fastmath: :data:`~sphidem.precision.JIT_STRICT`),
    "kernel" (a CUDA kernel, GPU only) or "scalar" (:data:`~sphidem.precision.JIT`);
    "inline" and "pairs-inline": "scalar" and "pairs", inlined into each caller by numba.

    Mark "inline" a per-element body that a loop calls once per particle, node or grain: on the
    CPU a call that LLVM leaves as a call costs more than a short body's work, 200 ns for the
    impermeability's grain lookup (17 arguments, 12 of them arrays, each passed as its 7-11
    fields) against 12 ns inlined (docs/performance.md, 2026-12-25, fourth session). A body
    called with more than 30 arguments cannot be inlined (CPython passes such a call as
    ``f(*args)``, which numba's inliner refuses): the fluid pass's and the DEM pair's bodies
    keep their call, small beside their work. CUDA inlines device functions itself.
    """
    def mark(f):
        setattr(f, PLAIN_TAG, options)
        return f

    return mark(fn) if fn is not None else mark


def is_plain(obj) -> bool:
    """Whether ``obj`` is a function marked by :func:`plain`."""
    return isinstance(obj, types.FunctionType) and hasattr(obj, PLAIN_TAG)


class Compiler:
    """Compiles plain functions for one backend.

    ``jit(fn, options)`` compiles one Python function (``options`` from its :func:`plain`
    mark); ``swaps`` maps global names to plain functions (or compiled objects) used instead
    of what the source's module binds to them. Each plain function is compiled once per
    compiler (``compiler(fn)`` returns the same object every time).
    """

    def __init__(self, name, jit, swaps=None, literal=None):
        self.name = name
        self.jit = jit
        self.swaps = dict(swaps or {})
        self.literal = literal
        self._done = {}

    def __call__(self, fn):
        key = id(fn)
        if key in self._done:
            return self._done[key][1]
        if not is_plain(fn):
            raise TypeError(f"{fn!r} is not marked as a plain function")
        ns = dict(fn.__globals__)
        code = fn.__code__ if self.literal is None else _literals_cast(fn, ns, self.literal)
        twin = types.FunctionType(code, ns, fn.__name__, fn.__defaults__, fn.__closure__)
        # numba's cache keys a function by module, qualified name and bytecode, not by its
        # globals: a variant with other callees must not share the original's entries
        twin.__qualname__ = fn.__qualname__ if self.literal is None else f"{fn.__qualname__}_{self.name}"
        twin.__module__ = fn.__module__
        twin.__doc__ = fn.__doc__
        # the backends' decorators compile on the first call, so the twin's globals can be
        # bound after it is registered (plain functions that name each other terminate)
        compiled = self.jit(twin, getattr(fn, PLAIN_TAG))
        self._done[key] = (fn, compiled)  # fn kept alive: the key is its id
        for name in _global_names(fn.__code__):
            if name in self.swaps:
                sw = self.swaps[name]
                ns[name] = self(sw) if is_plain(sw) else sw
            elif is_plain(ns.get(name)):
                ns[name] = self(ns[name])
        return compiled


LITERAL_CAST = "_sphidem_literal"
"""Global name the float literals of a precision variant are wrapped in."""


class _CastFloats(ast.NodeTransformer):
    def visit_Constant(self, node):
        if type(node.value) is float:
            return ast.copy_location(ast.Call(ast.Name(LITERAL_CAST, ast.Load()), [node], []), node)
        return node


def _literals_cast(fn, ns, cast):
    """The code of ``fn`` recompiled from its source with each float literal c as cast(c)."""
    tree = ast.parse(textwrap.dedent(inspect.getsource(fn)))
    tree.body[0].decorator_list = []
    tree = ast.fix_missing_locations(_CastFloats().visit(tree))
    ast.increment_lineno(tree, fn.__code__.co_firstlineno - 1)
    ns[LITERAL_CAST] = cast
    scratch = dict(ns)
    exec(compile(tree, fn.__code__.co_filename, "exec"), scratch)
    return scratch[fn.__name__].__code__


def _global_names(code):
    """The global names a code object (and the code nested in it) may read."""
    names = set(code.co_names)
    for const in code.co_consts:
        if isinstance(const, types.CodeType):
            names |= _global_names(const)
    return names
