"""The numba side of the math namespaces (``_xp.py``): ``NUMBA``, the namespace ``xp`` of
``exact.py``'s closed forms inside numba kernels, and what every kernel that compiles
those functions needs (registering them, keeping its on-disk cache true to their files).

Imported on first use only (numba itself takes about half a second to import): by
``solver`` when it compiles its kernel, and by ``platform/_kernels.py``.

What it cannot do: it compiles nothing by itself; a function is compiled only where a
kernel that calls it is (``solver._solve_run``, the platform's kernels).
"""

from __future__ import annotations

import hashlib
import math
import os
import warnings

from numba import types
from numba.core import imputils
from numba.core.errors import UnsupportedBytecodeError
from numba.extending import (NativeValue, models, overload_attribute, overload_method,
                             register_jitable, register_model, typeof_impl, unbox)

from . import _xp


class _Namespace:
    """The math namespace ``xp`` of ``exact.py``'s functions inside numba kernels: the
    same names as ``_xp.SCALAR`` (``math`` on floats), compiled."""


NUMBA = _Namespace()


class _NamespaceType(types.Type):
    def __init__(self):
        super().__init__(name="tacan_core.xp.numba")


#: The numba type of :data:`NUMBA` (for a kernel's explicit signature).
NAMESPACE_TYPE = _NamespaceType()
register_model(_NamespaceType)(models.OpaqueModel)


@typeof_impl.register(_Namespace)
def _typeof_namespace(val, c):
    return NAMESPACE_TYPE


@imputils.lower_constant(_NamespaceType)
def _namespace_constant(context, builder, ty, pyval):
    return context.get_dummy_value()


@unbox(_NamespaceType)
def _unbox_namespace(typ, obj, c):
    return NativeValue(c.context.get_dummy_value())


def _method(name, fn, arity):
    """``xp.<name>(...)`` inside numba: ``fn(...)``."""
    if arity == 1:
        def typer(self, a):
            return lambda self, a: fn(a)
    elif arity == 2:
        def typer(self, a, b):
            return lambda self, a, b: fn(a, b)
    else:
        def typer(self, a, b, c):
            return lambda self, a, b, c: fn(a, b, c)
    overload_method(_NamespaceType, name)(typer)


#: Within [HYPOT_SMALL, HYPOT_LARGE] the larger of |a|, |b| can be squared without
#: overflow or loss to underflow (2^±500).
HYPOT_SMALL, HYPOT_LARGE = 2.0 ** -500, 2.0 ** 500


@register_jitable
def hypot(a, b):
    """√(a² + b²) [same unit as a, b], within 2 ulp of ``math.hypot``.

    libm's hypot (about 14 ns here, twice a sine) guards against overflow and underflow
    that cannot happen in this range: there the plain square root is used (about 1 ns),
    outside it (and for inf or NaN) ``math.hypot``. ``tests/test_realisation.py``
    checks it against ``math.hypot``.
    """
    m = max(abs(a), abs(b))
    if HYPOT_SMALL <= m <= HYPOT_LARGE:
        return math.sqrt(a * a + b * b)
    return math.hypot(a, b)


for _name, _arity in (("sin", 1), ("cos", 1), ("sqrt", 1), ("atan2", 2)):
    _method(_name, getattr(math, _name), _arity)
_method("hypot", hypot, 2)
_method("where", register_jitable(_xp._where_scalar), 3)
_method("divisor", register_jitable(_xp._identity), 1)    # a zero range gives NaN, as numpy


@overload_attribute(_NamespaceType, "pi")
def _namespace_pi(self):
    return lambda self: math.pi


_registered: set = set()


def jitable(*fns, inline: bool = False) -> None:
    """Let numba kernels call each of ``fns`` (plain functions written against ``xp``):
    ``register_jitable``, once per function however many kernels compose it. ``inline``:
    numba inlines the function's body into its callers (``inline="always"``: a per-sample
    composition called from a kernel's loop; about 15 % faster there, LLVM leaves such calls
    in place, for seconds more of the first compilation)."""
    for fn in fns:
        if fn not in _registered:
            register_jitable(inline="always" if inline else "never")(fn)
            _registered.add(fn)


def sources_digest(files) -> str:
    """A digest of the contents of ``files`` (the source files a kernel compiles from)."""
    digest = hashlib.sha256()
    for name in files:
        with open(name, "rb") as fh:
            digest.update(fh.read())
    return digest.hexdigest()


def check_compiled_sources(kernel, digest: str) -> None:
    """Empty ``kernel``'s on-disk cache when the files it compiles functions from have
    changed since the cache was written (``digest``: :func:`sources_digest` of them; numba
    itself checks only the kernel's own file)."""
    path = kernel._cache.cache_path
    if not path:
        return
    stamp = os.path.join(path, f"{kernel.__name__}.sources")
    try:
        with open(stamp) as fh:
            if fh.read() == digest:
                return
    except OSError:
        pass
    kernel._cache.flush()
    try:
        os.makedirs(path, exist_ok=True)
        with open(stamp, "w") as fh:
            fh.write(digest)
    except OSError:
        pass                                  # a read-only cache: compiled each process


def compile_or_explain(kernel, signature, digest: str, what: str) -> str | None:
    """Compile ``kernel`` for ``signature`` (or load it from its cache, emptied first if
    its sources changed) and allow no other signature; None when done. Where numba cannot
    compile the functions it composes because they are no longer plain functions
    (mutmut, ``tools/mutation/mutation``, wraps each one in a trampoline whose bytecode
    numba does not support), the reason, after one warning: the caller then takes its
    numpy path."""
    check_compiled_sources(kernel, digest)
    try:
        kernel.compile(signature)
    except UnsupportedBytecodeError as exc:
        return explain_unavailable(exc, what, stacklevel=3)
    kernel.disable_compile()
    return None


def explain_unavailable(exc: UnsupportedBytecodeError, what: str, stacklevel: int) -> str:
    """The reason numba gave for not compiling the ``what`` kernel (its first line), after
    one ``RuntimeWarning`` that the numpy path is used instead; ``stacklevel`` counts from
    the caller of this function, as ``warnings.warn``'s does."""
    reason = str(exc).splitlines()[0]
    warnings.warn(f"tacan_core: the {what} kernel cannot be compiled ({reason}); using "
                  "numpy arrays instead", RuntimeWarning, stacklevel=stacklevel + 1)
    return reason
