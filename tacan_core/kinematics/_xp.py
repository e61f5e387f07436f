"""Two interchangeable math namespaces for the closed-form kernels.

The kernels in ``exact.py`` are written once against ``xp``: ``SCALAR`` evaluates them
with the ``math`` module on Python floats (a single sample in microseconds), ``ARRAY``
with numpy ufuncs on arrays (one vectorised pass, no Python loop over samples). Both
give the same results to rounding. A third namespace, ``_compiled.NUMBA``, compiles the
same functions with numba inside per-sample loops (``solve``'s array path of the exact
model, the realisation stage, the aircraft's view).

``divisor(n)`` is what a length ``n`` is divided by to make a unit vector: ``n`` itself,
except that on Python floats a zero length divides by 1 (no ZeroDivisionError; the caller
reports the zero range).
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np


def _where_scalar(cond, a, b):
    return a if cond else b


def _divisor_scalar(n):
    return n if n > 0 else 1.0


def _identity(n):
    return n


SCALAR = SimpleNamespace(
    sin=math.sin, cos=math.cos, atan2=math.atan2, hypot=math.hypot, sqrt=math.sqrt,
    where=_where_scalar, divisor=_divisor_scalar, pi=math.pi,
)

ARRAY = SimpleNamespace(
    sin=np.sin, cos=np.cos, atan2=np.arctan2, hypot=np.hypot, sqrt=np.sqrt,
    where=np.where, divisor=_identity, pi=math.pi,
)


def wrap_pi(xp, angle):
    """Map atan2's -π to +π, so that an angle in [-π, π] lands in (-π, π]."""
    return xp.where(angle <= -math.pi, angle + 2.0 * math.pi, angle)
