"""Interval arithmetic with outward rounding, and first-order (gradient) interval enclosures.

The LMI certificates of :mod:`yawdamper.robust` need, on each cell of a parameter box, a
*rigorous* enclosure of every entry of the closed-loop matrices: the value at the cell
centre and a bound on the remainder of its affine model.  This module provides the numbers
that carry such enclosures through the same model code that builds the float matrices
(:func:`yawdamper.lateral.consistent_descriptor`, :func:`yawdamper.loop.assemble`):

:class:`Interval`
    A closed interval ``[lo, hi]`` and, optionally, an interval enclosure of the gradient of
    the quantity with respect to ``k`` box coordinates over the whole box (forward-mode
    differentiation in interval arithmetic).  ``x = Interval.variable(lo, hi, i, k)`` is box
    coordinate ``i``; every result of arithmetic on such numbers encloses the true range of
    the quantity and of its gradient over the box.

Functions :func:`sqrt`, :func:`sin`, :func:`cos`, :func:`tanh`, :func:`exp`, :func:`tanhc`
(``tanh(x)/x``) and :func:`absolute` dispatch on the argument: floats get :mod:`math`,
intervals get enclosures.

Rounding
--------
IEEE 754 ``+ - * /`` and ``sqrt`` are correctly rounded (error at most half an ulp), so one
``math.nextafter`` step outward on each bound encloses the exact result.  ``sin``, ``cos``,
``tanh`` and ``exp`` of the C library are accurate to about one ulp; their bounds are moved
outward by four ulps.  Ranges of non-monotone functions are taken from their critical
points (``sin``, ``cos``).  The bounds ``|tanhc'(x)| <= min(2|x|/3, 1/x^2)`` used for the
gradient of ``tanhc`` are proved in the docstring of :func:`tanhc`.

References
----------
Moore, R. E., Kearfott, R. B. and Cloud, M. J., *Introduction to Interval Analysis*, SIAM
2009, ch. 2-6 (interval arithmetic, outward rounding, the mean value form).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Union

__all__ = ["Interval", "Real", "sqrt", "square", "sin", "cos", "tanh", "exp", "tanhc", "absolute", "hull",
           "interval_matrix_bounds"]

_INF = math.inf


def _dn(x: float, n: int = 1) -> float:
    for _ in range(n):
        x = math.nextafter(x, -_INF)
    return x


def _up(x: float, n: int = 1) -> float:
    for _ in range(n):
        x = math.nextafter(x, _INF)
    return x


def _mul_bounds(a: float, b: float, c: float, d: float) -> tuple[float, float]:
    """Outward-rounded ``[a, b] * [c, d]``."""
    if a == b == 0.0 or c == d == 0.0:
        return 0.0, 0.0
    if a == b and a in (1.0, -1.0):  # x * 1 and x * -1 are exact
        return (c, d) if a > 0 else (-d, -c)
    if c == d and c in (1.0, -1.0):
        return (a, b) if c > 0 else (-b, -a)
    p = [0.0 if math.isnan(v) else v for v in (a * c, a * d, b * c, b * d)]  # 0 * inf: 0
    return _dn(min(p)), _up(max(p))


def _add_bounds(a: float, b: float, c: float, d: float) -> tuple[float, float]:
    """Outward-rounded ``[a, b] + [c, d]`` (exact when one term is exactly ``[0, 0]``: ``x + 0 = x``)."""
    if c == d == 0.0:
        return a, b
    if a == b == 0.0:
        return c, d
    return _dn(a + c), _up(b + d)


Grad = tuple[tuple[float, float], ...]


class Interval:
    """A closed interval ``[lo, hi]``, optionally with gradient enclosures.

    Parameters
    ----------
    lo, hi : float
        Bounds, ``lo <= hi`` (``-inf``/``inf`` allowed).
    grad : tuple of (float, float), optional
        Enclosures ``(glo_i, ghi_i)`` of the partial derivatives with respect to the box
        coordinates over the whole box; empty for a plain interval.
    """

    __slots__ = ("lo", "hi", "grad")

    def __init__(self, lo: float, hi: float | None = None, grad: Grad = ()) -> None:
        hi = lo if hi is None else hi
        if math.isnan(lo) or math.isnan(hi) or lo > hi:
            raise ValueError(f"not an interval: [{lo}, {hi}]")
        self.lo = float(lo)
        self.hi = float(hi)
        self.grad = grad

    # -- construction -------------------------------------------------------------------
    @classmethod
    def variable(cls, lo: float, hi: float, index: int, k: int) -> Interval:
        """Box coordinate ``index`` of ``k``: range ``[lo, hi]``, gradient the unit vector."""
        g = tuple((1.0, 1.0) if j == index else (0.0, 0.0) for j in range(k))
        return cls(lo, hi, g)

    @classmethod
    def point(cls, x: float) -> Interval:
        """The degenerate interval ``[x, x]`` (no gradient)."""
        return cls(x, x)

    # -- properties -----------------------------------------------------------------------
    @property
    def mid(self) -> float:
        """Midpoint."""
        if math.isinf(self.lo) or math.isinf(self.hi):
            return 0.0 if self.lo == -self.hi else (self.lo if math.isinf(self.hi) else self.hi)
        return 0.5 * (self.lo + self.hi)

    @property
    def rad(self) -> float:
        """Radius, rounded up (an upper bound of ``hi - mid`` and ``mid - lo``)."""
        m = self.mid
        return _up(max(self.hi - m, m - self.lo))

    @property
    def mag(self) -> float:
        """``max |x|`` over the interval."""
        return max(abs(self.lo), abs(self.hi))

    def contains(self, x: float) -> bool:
        """True if ``lo <= x <= hi``."""
        return self.lo <= x <= self.hi

    def is_zero(self) -> bool:
        """True for exactly ``[0, 0]``."""
        return self.lo == 0.0 and self.hi == 0.0

    def value(self) -> Interval:
        """The value enclosure without the gradient."""
        return Interval(self.lo, self.hi)

    def __repr__(self) -> str:
        g = f", grad={self.grad}" if self.grad else ""
        return f"Interval({self.lo!r}, {self.hi!r}{g})"

    def __float__(self) -> float:
        if self.lo == self.hi:
            return self.lo
        raise TypeError("an interval of non-zero width has no single float value")

    # -- arithmetic -----------------------------------------------------------------------
    def _k(self, other: Interval) -> int:
        return max(len(self.grad), len(other.grad))

    @staticmethod
    def _g(x: Interval, k: int) -> Grad:
        return x.grad if len(x.grad) == k else (x.grad + ((0.0, 0.0),) * (k - len(x.grad)) if x.grad else
                                               ((0.0, 0.0),) * k)

    def __add__(self, other: object) -> Interval:
        o = _as_interval(other)
        if o is None:
            return NotImplemented
        lo, hi = _add_bounds(self.lo, self.hi, o.lo, o.hi)
        k = self._k(o)
        if not k:
            return Interval(lo, hi)
        ga, gb = self._g(self, k), self._g(o, k)
        return Interval(lo, hi, tuple(_add_bounds(a[0], a[1], b[0], b[1]) for a, b in zip(ga, gb, strict=True)))

    __radd__ = __add__

    def __neg__(self) -> Interval:
        return Interval(-self.hi, -self.lo, tuple((-b, -a) for a, b in self.grad))

    def __sub__(self, other: object) -> Interval:
        o = _as_interval(other)
        if o is None:
            return NotImplemented
        return self + (-o)

    def __rsub__(self, other: object) -> Interval:
        o = _as_interval(other)
        if o is None:
            return NotImplemented
        return o + (-self)

    def __mul__(self, other: object) -> Interval:
        o = _as_interval(other)
        if o is None:
            return NotImplemented
        lo, hi = _mul_bounds(self.lo, self.hi, o.lo, o.hi)
        k = self._k(o)
        if not k:
            return Interval(lo, hi)
        ga, gb = self._g(self, k), self._g(o, k)
        grad = []
        for a, b in zip(ga, gb, strict=True):  # (fg)' = f' g + f g'
            p = _mul_bounds(a[0], a[1], o.lo, o.hi)
            q = _mul_bounds(self.lo, self.hi, b[0], b[1])
            grad.append(_add_bounds(p[0], p[1], q[0], q[1]))
        return Interval(lo, hi, tuple(grad))

    __rmul__ = __mul__

    def reciprocal(self) -> Interval:
        """``1 / x`` (unbounded when the interval contains 0)."""
        if self.lo <= 0.0 <= self.hi:
            g = tuple((-_INF, _INF) for _ in self.grad)
            return Interval(-_INF, _INF, g)
        lo, hi = _dn(1.0 / self.hi), _up(1.0 / self.lo)
        if not self.grad:
            return Interval(lo, hi)
        # (1/x)' = -x' / x^2
        s = _mul_bounds(lo, hi, lo, hi)
        ms = (-s[1], -s[0])
        return Interval(lo, hi, tuple(_mul_bounds(ms[0], ms[1], a, b) for a, b in self.grad))

    def __truediv__(self, other: object) -> Interval:
        o = _as_interval(other)
        if o is None:
            return NotImplemented
        return self * o.reciprocal()

    def __rtruediv__(self, other: object) -> Interval:
        o = _as_interval(other)
        if o is None:
            return NotImplemented
        return o * self.reciprocal()

    def __pow__(self, n: int) -> Interval:
        if not isinstance(n, int) or n < 0:
            return NotImplemented
        out: Interval = Interval(1.0, 1.0, tuple((0.0, 0.0) for _ in self.grad))
        if n == 0:
            return out
        if n == 2:
            return square(self)
        for _ in range(n):
            out = out * self
        return out

    # comparisons are deliberately not defined (an interval is not ordered)


Real = Union[float, Interval]  # noqa: UP007 (a runtime alias used in annotations)


def _as_interval(x: object) -> Interval | None:
    if isinstance(x, Interval):
        return x
    if isinstance(x, bool):
        return None
    if isinstance(x, int | float):
        v = float(x)
        return Interval(v, v)
    try:  # numpy scalars
        v = float(x)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return None
    return Interval(v, v)


def _chain(x: Interval, lo: float, hi: float, dlo: float, dhi: float) -> Interval:
    """Result with value ``[lo, hi]`` and gradient ``f'([x]) * x'`` (``f'`` in ``[dlo, dhi]``)."""
    if not x.grad:
        return Interval(lo, hi)
    return Interval(lo, hi, tuple(_mul_bounds(dlo, dhi, a, b) for a, b in x.grad))


def square(x: Interval) -> Interval:
    """``x^2`` (tighter than ``x * x``: never negative)."""
    if x.lo >= 0:
        lo, hi = _dn(x.lo * x.lo), _up(x.hi * x.hi)
    elif x.hi <= 0:
        lo, hi = _dn(x.hi * x.hi), _up(x.lo * x.lo)
    else:
        lo, hi = 0.0, _up(max(x.lo * x.lo, x.hi * x.hi))
    d = (_dn(2.0 * x.lo), _up(2.0 * x.hi))
    return _chain(x, max(lo, 0.0), hi, d[0], d[1])


def sqrt(x: Real) -> Real:
    """Square root (floats: :func:`math.sqrt`; intervals: monotone enclosure)."""
    if not isinstance(x, Interval):
        return math.sqrt(x)
    if x.hi < 0:
        raise ValueError(f"sqrt of a negative interval {x!r}")
    lo = _dn(math.sqrt(max(x.lo, 0.0))) if x.lo > 0 else 0.0
    hi = _up(math.sqrt(x.hi))
    lo = max(lo, 0.0)
    if lo > 0:  # d sqrt = 1 / (2 sqrt x)
        dlo, dhi = _dn(0.5 / hi), _up(0.5 / lo)
    else:
        dlo, dhi = (_dn(0.5 / hi) if hi > 0 else 0.0), _INF
    return _chain(x, lo, hi, dlo, dhi)


def _libm(v: float, f: Callable[[float], float]) -> tuple[float, float]:
    y = f(v)
    return _dn(y, 4), _up(y, 4)


def _trig_range(lo: float, hi: float, f: Callable[[float], float], max_at: float) -> tuple[float, float]:
    """Range of ``f`` (sin or cos) over ``[lo, hi]``; ``f`` has maxima at ``max_at + 2 pi n``
    and minima at ``max_at + pi + 2 pi n`` (critical points inside the interval included)."""
    if not (math.isfinite(lo) and math.isfinite(hi)) or hi - lo >= 2 * math.pi:
        return -1.0, 1.0
    ends = (_libm(lo, f), _libm(hi, f))
    ylo = min(e[0] for e in ends)
    yhi = max(e[1] for e in ends)
    tol = 1e-15 * max(1.0, abs(lo), abs(hi))  # include a critical point within rounding of an end
    for c, is_max in ((max_at, True), (max_at + math.pi, False)):
        n = math.ceil((lo - tol - c) / (2 * math.pi))
        if c + 2 * math.pi * n <= hi + tol:
            if is_max:
                yhi = 1.0
            else:
                ylo = -1.0
    return max(ylo, -1.0), min(yhi, 1.0)


def sin(x: Real) -> Real:
    """Sine."""
    if not isinstance(x, Interval):
        return math.sin(x)
    lo, hi = _trig_range(x.lo, x.hi, math.sin, math.pi / 2)
    dlo, dhi = _trig_range(x.lo, x.hi, math.cos, 0.0)  # d sin = cos
    return _chain(x, lo, hi, dlo, dhi)


def cos(x: Real) -> Real:
    """Cosine."""
    if not isinstance(x, Interval):
        return math.cos(x)
    lo, hi = _trig_range(x.lo, x.hi, math.cos, 0.0)
    mlo, mhi = _trig_range(x.lo, x.hi, math.sin, math.pi / 2)  # d cos = -sin
    return _chain(x, lo, hi, -mhi, -mlo)


def tanh(x: Real) -> Real:
    """Hyperbolic tangent (monotone; derivative ``1 - tanh^2`` in ``(0, 1]``)."""
    if not isinstance(x, Interval):
        return math.tanh(x)
    lo = max(_libm(x.lo, math.tanh)[0], -1.0)
    hi = min(_libm(x.hi, math.tanh)[1], 1.0)
    m = min(abs(x.lo), abs(x.hi)) if x.lo * x.hi > 0 else 0.0
    M = max(abs(x.lo), abs(x.hi))
    t_small, t_big = _libm(m, math.tanh)[0], _libm(M, math.tanh)[1]
    dlo = max(_dn(1.0 - min(t_big, 1.0) ** 2, 2), 0.0)
    dhi = min(_up(1.0 - max(t_small, 0.0) ** 2, 2), 1.0)
    return _chain(x, lo, hi, dlo, dhi)


def exp(x: Real) -> Real:
    """Exponential (monotone, derivative itself)."""
    if not isinstance(x, Interval):
        return math.exp(x)
    lo = max(_libm(x.lo, math.exp)[0], 0.0) if x.lo > -745 else 0.0
    hi = _libm(x.hi, math.exp)[1] if x.hi < 709 else _INF
    return _chain(x, lo, hi, lo, hi)


def _tanhc_float(v: float) -> float:
    a = abs(v)
    if a < 1e-4:
        return 1.0 - a * a / 3.0
    return math.tanh(a) / a


def _tanhc_bounds(a: float) -> tuple[float, float]:
    """Enclosure of ``tanh(a)/a`` at one point ``a >= 0``."""
    if a < 1e-4:  # 1 - a^2/3 <= tanhc(a) <= 1 - a^2/3 + 2 a^4 / 15 (alternating series)
        base = 1.0 - a * a / 3.0
        return _dn(base, 2), _up(base + 2.0 * a**4 / 15.0, 2)
    t = math.tanh(a)
    return _dn(_dn(t, 4) / a, 1), _up(_up(t, 4) / a, 1)


def tanhc(x: Real) -> Real:
    """``tanh(x) / x`` (1 at 0): the slosh-frequency and slosh-mass factor of a finite depth.

    Even and decreasing in ``|x|``.  Its derivative ``d(x)`` satisfies
    ``-min(2|x|/3, 1/x^2) <= d(x) <= 0`` for ``x >= 0`` (odd for ``x < 0``):
    ``d = -(tanh x - x sech^2 x) / x^2``; ``h(x) = 2x^3/3 - tanh x + x sech^2 x`` has
    ``h(0) = 0`` and ``h'(x) = 2x (x - sech^2 x tanh x) >= 0``, so ``|d| <= 2x/3``; and
    ``tanh x - x sech^2 x <= tanh x <= 1``, so ``|d| <= 1/x^2``.
    """
    if not isinstance(x, Interval):
        return _tanhc_float(x)
    a = 0.0 if x.lo <= 0.0 <= x.hi else min(abs(x.lo), abs(x.hi))
    b = max(abs(x.lo), abs(x.hi))
    lo = _tanhc_bounds(b)[0]
    hi = min(_tanhc_bounds(a)[1], 1.0)

    def bound(lo_abs: float, hi_abs: float) -> float:  # max |d| over |x| in [lo_abs, hi_abs]
        c1 = 2.0 * hi_abs / 3.0
        c2 = _INF if lo_abs == 0.0 else 1.0 / (lo_abs * lo_abs)
        return _up(min(c1, c2), 2)

    if x.lo >= 0:
        dlo, dhi = -bound(x.lo, x.hi), 0.0
    elif x.hi <= 0:
        dlo, dhi = 0.0, bound(-x.hi, -x.lo)
    else:
        m = bound(0.0, b)
        dlo, dhi = -m, m
    return _chain(x, lo, hi, dlo, dhi)


def absolute(x: Real) -> Real:
    """``|x|`` (value enclosure only for intervals: the gradient is dropped)."""
    if not isinstance(x, Interval):
        return abs(x)
    if x.lo >= 0:
        return Interval(x.lo, x.hi)
    if x.hi <= 0:
        return Interval(-x.hi, -x.lo)
    return Interval(0.0, max(-x.lo, x.hi))


def hull(values: Sequence[Real]) -> Interval:
    """Smallest interval containing every value (gradients dropped)."""
    lo, hi = _INF, -_INF
    for v in values:
        iv = _as_interval(v)
        if iv is None:
            raise TypeError(f"not a number: {v!r}")
        lo, hi = min(lo, iv.lo), max(hi, iv.hi)
    return Interval(lo, hi)


def interval_matrix_bounds(M: object) -> tuple[object, object]:
    """``(lo, hi)`` float arrays of a matrix whose entries are floats or intervals."""
    import numpy as np

    A = np.asarray(M, dtype=object)
    lo = np.empty(A.shape)
    hi = np.empty(A.shape)
    for idx, v in np.ndenumerate(A):
        iv = _as_interval(v)
        if iv is None:
            raise TypeError(f"matrix entry {idx} is not a number: {v!r}")
        lo[idx], hi[idx] = iv.lo, iv.hi
    return lo, hi


#: Threshold of the pivot choice of :func:`solve`: the diagonal is kept while its midpoint's
#: magnitude is at least this fraction of the largest in its column (the growth of the
#: elimination stays below ``(1 + 1/PIVOT_THRESHOLD)`` per step).
PIVOT_THRESHOLD = 0.1


def solve(M: object, B: object) -> object:
    """``M^-1 B`` by Gaussian elimination for matrices of floats or intervals (object arrays).

    Rows are pivoted by the magnitudes of the midpoints with a threshold: the diagonal is
    kept while its midpoint is at least :data:`PIVOT_THRESHOLD` times the largest below it
    and its interval excludes 0 (threshold partial pivoting, as in sparse LU).  Any fixed pivot order gives an
    enclosure of ``M^-1 B`` for every matrix in ``M``'s intervals (a pivot interval that
    contains 0 gives unbounded entries); keeping the diagonal keeps the structure of the
    model's pencils (block-triangular coupling of the fuel rows to the airframe rows, a
    symmetric positive definite mass matrix), where a row exchange would express one
    airframe row through the fuel row and widen every interval it touches (the dependency
    problem).  For float matrices use :func:`numpy.linalg.solve`.
    """
    import numpy as np

    A = np.array(M, dtype=object)
    X = np.array(B, dtype=object)
    n = A.shape[0]
    if A.shape != (n, n) or X.shape[0] != n:
        raise ValueError("solve needs a square matrix and a right-hand side with as many rows")
    if X.ndim == 1:
        X = X[:, None]

    def mid(v: object) -> float:
        return v.mid if isinstance(v, Interval) else float(v)  # type: ignore[arg-type]

    for k in range(n):
        p = max(range(k, n), key=lambda i: abs(mid(A[i, k])))
        d = A[k, k]
        if (abs(mid(d)) >= PIVOT_THRESHOLD * abs(mid(A[p, k]))
                and not (isinstance(d, Interval) and d.lo <= 0.0 <= d.hi)):
            p = k
        if p != k:
            A[[k, p]] = A[[p, k]]
            X[[k, p]] = X[[p, k]]
        piv = A[k, k]
        inv = (piv.reciprocal() if isinstance(piv, Interval) else 1.0 / piv)
        for i in range(k + 1, n):
            a = A[i, k]
            if isinstance(a, Interval) and a.is_zero() or (not isinstance(a, Interval) and a == 0):
                continue
            f = a * inv
            A[i, k + 1:] = A[i, k + 1:] - f * A[k, k + 1:]
            X[i] = X[i] - f * X[k]
            A[i, k] = 0.0
    for k in range(n - 1, -1, -1):
        s = X[k]
        for j in range(k + 1, n):
            a = A[k, j]
            if isinstance(a, Interval) and a.is_zero() or (not isinstance(a, Interval) and a == 0):
                continue
            s = s - a * X[j]
        piv = A[k, k]
        X[k] = s * (piv.reciprocal() if isinstance(piv, Interval) else 1.0 / piv)
    return X
