"""Rigorous affine enclosures of the closed-loop state matrix over a cell (the mean value form).

For a cell with coordinates ``q_i`` in ``[c_i - h_i, c_i + h_i]`` (``sqrt(fill)``, dihedral,
the scheduled gain and washout, declared uncertain parameters) and normalized coordinates
``z_i = (q_i - c_i) / h_i`` in ``[-1, 1]``, every entry of the state matrix ``G(q)`` (the
descriptor pencil of :mod:`.family` with its coupled rows eliminated in interval arithmetic,
:meth:`~.family.ClosedLoopFamily.state_space`) satisfies

    ``G(q) = G(c) + J(xi) (q - c)``  for some ``xi`` in the cell (mean value theorem),

so with interval enclosures ``[J_i]`` of the partial derivatives over the whole cell
(:class:`yawdamper.interval.Interval` gradients, computed by running the model code on
interval numbers) and ``[G(c)]`` of the centre value,

    ``G(q) = G0 + sum_i z_i G_i + Delta(q)``,   ``|Delta(q)| <= R`` entrywise,

with ``G0 = mid [G(c)]``, ``G_i = h_i mid [J_i]`` and ``R = rad [G(c)] + sum_i h_i rad [J_i]``
plus the rounding of the float vertex sums ``G0 + sum_i v_i G_i``.  Nothing is sampled:
every step is interval arithmetic with outward rounding.  The spectral norm of any
``Delta`` with ``|Delta| <= R`` is at most ``||R||_2 <= min(||R||_F, sqrt(||R||_1 ||R||_inf))``,
which is the ``eps`` the LMIs of :mod:`.lmi` cover.

The sequential (Hansen's mixed) form, ``sequential=True``, takes the coordinates in an order
``o_1, ..., o_k`` and the slope of ``o_p`` over ``X_o1 x ... x X_op`` with the later coordinates
at their centres: ``G(q) - G(c)`` is the telescoping sum of one-coordinate differences, each by
the mean value theorem in that coordinate alone.  A bilinear interaction ``a q_i q_j`` then costs
``|a| h_i h_j`` once (its exact range) instead of once in each slope.  The order is by decreasing
share of the plain form (the largest gets its slope with all the others at their centres);
coordinates of a negligible share keep their plain slopes, a superset.  On the scheduled
design's sloshing cells the remainder norm about halves (0.055 to 0.030 on the cell of fill
0.19..0.25, dihedral -2..-1.18 deg at ``k = 1``) for one model call per coordinate re-evaluated.

States are scaled by powers of two (exact in floating point) from a balancing of the
centre's matrix, a similarity that leaves the eigenvalues unchanged.  Constants that the
model code computes from the plant data in double precision (dimensional derivatives, trig
of fixed angles) are covered by a relative margin of ``1e-13`` on every entry.

References
----------
Moore, Kearfott & Cloud, *Introduction to Interval Analysis*, SIAM 2009, sec. 6.4 (mean value
form); Neumaier, *Interval Methods for Systems of Equations*, CUP 1990, ch. 2; Hansen, "On
solving systems of equations using interval arithmetic", *Math. Comp.* 22 (1968) 374-384 (the
sequential form).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import scipy.linalg

from ..interval import Interval, Real

_U = 2.0**-52


@dataclass(frozen=True)
class Coordinate:
    """One coordinate of a cell: name, centre and half-width (of the smooth coordinate)."""

    name: str
    centre: float
    half_width: float

    @classmethod
    def covering(cls, name: str, lo: float, hi: float) -> Coordinate:
        """The coordinate whose ``[c - h, c + h]`` covers ``[lo, hi]`` in exact arithmetic.

        ``c`` is the rounded midpoint and ``h`` one ulp above the rounded reach from it to
        either end (the one rounding rule of every cell coordinate).
        """
        c = 0.5 * (lo + hi)
        return cls(name, c, math.nextafter(max(c - lo, hi - c), math.inf))


@dataclass(frozen=True)
class MatrixEnclosure:
    """``G(z) in G0 + sum z_i G_i + {Delta : |Delta| <= R}`` on ``z in [-1, 1]^k`` (scaled states).

    Attributes
    ----------
    G0 : ndarray (n, n)
    slopes : ndarray (k, n, n)
    remainder : ndarray (n, n)
        Entrywise bound ``R`` (rounding of the vertex sums included).
    eps : float
        Upper bound of the spectral norm of any ``Delta`` with ``|Delta| <= R``.
    coordinates : tuple of Coordinate
    states : tuple of str
    scale : ndarray
        State scaling (powers of two): ``G_scaled = T^-1 G T``, ``T = diag(scale)``.
    remainder_parts : ndarray (k + 1,)
        Norms of the centre's rounding enclosure and of each coordinate's remainder share
        (for choosing a split axis).
    """

    G0: np.ndarray
    slopes: np.ndarray
    remainder: np.ndarray
    eps: float
    coordinates: tuple[Coordinate, ...]
    states: tuple[str, ...]
    scale: np.ndarray
    remainder_parts: np.ndarray

    @property
    def n(self) -> int:
        """State dimension (the columns: a stack of square matrices, :func:`enclose`, has more rows)."""
        return self.G0.shape[1]

    def at(self, z: Sequence[float]) -> np.ndarray:
        """``G0 + sum z_i G_i``."""
        if not len(self.slopes):
            return self.G0.copy()
        return self.G0 + np.tensordot(np.asarray(z, dtype=float), self.slopes, axes=1)

    @property
    def varying(self) -> tuple[int, ...]:
        """Indices of the coordinates with a slope that is not zero (the others need no vertices)."""
        return tuple(i for i in range(len(self.slopes)) if np.any(self.slopes[i]))

    def vertex_coordinates(self) -> np.ndarray:
        """The vertices of ``[-1, 1]^k`` along the varying coordinates (0 along the others)."""
        k, var = len(self.slopes), self.varying
        out = np.zeros((2 ** len(var), k))
        for r, v in enumerate(itertools.product((-1.0, 1.0), repeat=len(var))):
            out[r, list(var)] = v
        return out

    def vertices(self) -> list[np.ndarray]:
        """``G`` at the vertices of the cell."""
        return [self.at(v) for v in self.vertex_coordinates()]

    def folded(self, keep: int) -> MatrixEnclosure:
        """The same family with all but ``keep`` varying coordinates folded into the remainder.

        ``z_j G_j`` with ``|z_j| <= 1`` lies in ``{Delta : |Delta| <= |G_j|}``, so adding
        ``|G_j|`` (and the rounding of the vertex sums, which no longer include it) to ``R``
        encloses every member: a looser but rigorous enclosure with ``2^keep`` vertices.  The
        coordinates with the largest slopes (spectral norm) are kept; a folded coordinate keeps
        its place with a zero slope, its share moving to :attr:`remainder_parts`.
        """
        var = self.varying
        if len(var) <= keep:
            return self
        norms = {i: float(np.linalg.norm(self.slopes[i], 2)) for i in var}
        fold = sorted(var, key=lambda i: norms[i])[: len(var) - keep]
        slopes = self.slopes.copy()
        R = self.remainder.copy()
        parts = self.remainder_parts.copy()
        for i in fold:
            share = np.abs(slopes[i]) * (1.0 + 4 * _U)
            R = R + share
            parts[i + 1] = parts[i + 1] + norm2_bound(share)
            slopes[i] = 0.0
        R = R + 2 * _U * (np.abs(self.G0) + np.sum(np.abs(self.slopes), axis=0))
        return MatrixEnclosure(G0=self.G0, slopes=slopes, remainder=R, eps=norm2_bound(R),
                               coordinates=self.coordinates, states=self.states, scale=self.scale,
                               remainder_parts=parts)

    @classmethod
    def from_affine(cls, A0: np.ndarray, slopes: Sequence[np.ndarray] = (), eps: float = 0.0,
                    states: Sequence[str] | None = None) -> MatrixEnclosure:
        """A hand-built affine family ``A0 + sum z_k A_k`` with a remainder bound ``eps`` (no scaling)."""
        G0 = np.asarray(A0, dtype=float)
        n = G0.shape[0]
        sl = np.array([np.asarray(x, dtype=float) for x in slopes]).reshape(len(slopes), n, n)
        coords = tuple(Coordinate(f"z{i}", 0.0, 1.0) for i in range(len(slopes)))
        return cls(G0=G0, slopes=sl, remainder=np.zeros((n, n)), eps=float(eps), coordinates=coords,
                   states=tuple(states or (f"x{i}" for i in range(n))), scale=np.ones(n),
                   remainder_parts=np.zeros(len(slopes) + 1))

    def physical(self, M: np.ndarray) -> np.ndarray:
        """A matrix of the scaled coordinates back in the model's states (``T M T^-1``)."""
        return M * self.scale[:, None] / self.scale[None, :]


#: Relative margin on every entry for constants computed in double precision (see above).
CONSTANT_ROUNDING = 1e-13
#: Coordinates whose plain share is below this fraction of the largest keep their plain slopes in
#: the sequential form (:func:`enclose`): re-evaluating them would cost a model call each for a
#: negligible gain.
SEQUENTIAL_FLOOR = 0.05


def _bounds(M: np.ndarray) -> tuple[np.ndarray, np.ndarray, list[np.ndarray], list[np.ndarray], int]:
    """Value bounds and gradient bounds of an object matrix of intervals/floats."""
    lo = np.empty(M.shape)
    hi = np.empty(M.shape)
    k = 0
    for v in M.flat:
        if isinstance(v, Interval) and v.grad:
            k = len(v.grad)
            break
    glo = [np.zeros(M.shape) for _ in range(k)]
    ghi = [np.zeros(M.shape) for _ in range(k)]
    for idx, v in np.ndenumerate(M):
        if isinstance(v, Interval):
            lo[idx], hi[idx] = v.lo, v.hi
            for i, (a, b) in enumerate(v.grad):
                glo[i][idx], ghi[i][idx] = a, b
        else:
            lo[idx] = hi[idx] = float(v)
    return lo, hi, glo, ghi, k


def _pow2(x: np.ndarray) -> np.ndarray:
    x = np.where((x > 0) & np.isfinite(x), x, 1.0)
    return np.exp2(np.round(np.log2(x)))


def balance_scale(A: np.ndarray) -> np.ndarray:
    """State scaling (powers of two) of :func:`scipy.linalg.matrix_balance` (no permutation)."""
    try:
        _, (t, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
        return _pow2(np.asarray(t, dtype=float))
    except (ValueError, np.linalg.LinAlgError):
        return np.ones(A.shape[0])


def norm2_bound(R: np.ndarray) -> float:
    """An upper bound of ``||Delta||_2`` for every ``Delta`` with ``|Delta| <= R`` entrywise."""
    if not R.size:
        return 0.0
    if not np.all(np.isfinite(R)) or R.max() > 1e150:
        return math.inf
    fro = math.sqrt(float(np.sum(R * R)))
    n1 = float(np.max(np.sum(R, axis=0)))
    ninf = float(np.max(np.sum(R, axis=1)))
    b = min(fro, math.sqrt(n1 * ninf))
    return b * (1.0 + 1e-12 * R.size) + 1e-300  # the rounding of the sums themselves


def _slope_share(glo: np.ndarray, ghi: np.ndarray, h: float) -> tuple[np.ndarray, np.ndarray]:
    """A coordinate's slope ``mid(J) h`` and its remainder share ``rad(J) h`` (rounded up) from ``J in [glo, ghi]``."""
    with np.errstate(invalid="ignore", over="ignore"):  # unbounded gradients: infinite share
        gm = 0.5 * (glo + ghi)
        gr = np.maximum(ghi - gm, gm - glo)
    bad = ~(np.isfinite(gm) & np.isfinite(gr))
    gm = np.where(bad, 0.0, gm)
    gr = np.where(bad, np.inf, gr)
    slope = gm * h
    with np.errstate(invalid="ignore", over="ignore"):
        share = gr * h * (1.0 + 4 * _U) + CONSTANT_ROUNDING * np.abs(slope)
    return slope, np.where(np.isnan(share), np.inf, share)


def _sequence(glo: list[np.ndarray], ghi: list[np.ndarray], coords: Sequence[Coordinate]) -> tuple[list[int], int]:
    """The order of the sequential form and how many of its first coordinates to re-evaluate.

    Coordinates by decreasing share ``|slope width| h`` of the plain mean value form (the first
    gets its slope with all the others at their centres); those whose share is below
    :data:`SEQUENTIAL_FLOOR` of the largest come last and keep their plain slopes.
    """
    share = [float(np.nansum(np.minimum(ghi[i] - glo[i], 1e300))) * c.half_width for i, c in enumerate(coords)]
    order = sorted(range(len(coords)), key=lambda i: -share[i])
    top = max(share) if share else 0.0
    return order, sum(1 for v in share if v > SEQUENTIAL_FLOOR * top)


def enclose(fn: Callable[[Mapping[str, Real]], tuple[np.ndarray, tuple[str, ...]]],
            coords: Sequence[Coordinate], fixed: Mapping[str, Real] | None = None,
            scales: Sequence[np.ndarray] = (), sequential: bool = False,
            order: Sequence[int] | None = None) -> MatrixEnclosure:
    """Enclose the square matrix ``fn(values) -> (G, states)`` over a cell.

    ``G`` may also be a vertical stack of square matrices (``s n x n``, a pencil's pair: each is
    scaled by the same state similarity ``T^-1 G_k T``, chosen from the balancing of the last).

    Parameters
    ----------
    fn : callable
        Builds ``(G, states)`` from a mapping of coordinate names to numbers; called once
        with point intervals at the centre and once with gradient intervals over the cell.
    coords : sequence of Coordinate
        The cell's coordinates with non-zero width.
    fixed : mapping, optional
        Values of the other parameters.
    scales : sequence of ndarray
        Candidate state scalings (powers of two) besides the balancing of the centre matrix;
        the one giving the smallest remainder norm is used.
    sequential : bool
        Hansen's sequential form (module docstring): one more model call per coordinate of a
        non-negligible share.  ``remainder_parts`` stay the plain form's shares (the split rule
        of :func:`~.bnb.split_axis` reads them: the first coordinates of the order carry no
        interaction in the sequential form, though their width causes it).
    order : sequence of int, optional
        The sequential form's order (default: by decreasing plain share); every coordinate
        listed is re-evaluated.

    Returns
    -------
    MatrixEnclosure
    """
    fixed = dict(fixed or {})
    k = len(coords)
    # 1. the centre value, as a point enclosure (rounding of the model code itself)
    cvals: dict[str, Real] = {key: (Interval(v, v) if isinstance(v, float | int) else v) for key, v in fixed.items()}
    for c in coords:
        cvals[c.name] = Interval(c.centre, c.centre)
    Gc, states = fn(cvals)
    lo_c, hi_c, _, _, _ = _bounds(np.asarray(Gc, dtype=object))
    # 2. gradient enclosures over the whole cell
    bvals: dict[str, Real] = dict(fixed)
    for i, c in enumerate(coords):
        # the coordinate's range rounded outward (the cell is c + h z, |z| <= 1, in exact arithmetic)
        bvals[c.name] = Interval.variable(math.nextafter(c.centre - c.half_width, -math.inf),
                                          math.nextafter(c.centre + c.half_width, math.inf), i, k)
    Gb, states_b = fn(bvals)
    if tuple(states_b) != tuple(states):
        raise RuntimeError("the states differ between the centre and the cell")
    _, _, glo, ghi, kk = _bounds(np.asarray(Gb, dtype=object))
    shape = lo_c.shape
    plain_parts = None
    if sequential and k > 1 and kk == k:
        plain_parts = [_slope_share(glo[i], ghi[i], c.half_width)[1] for i, c in enumerate(coords)]
        order, m = _sequence(glo, ghi, coords) if order is None else (list(order), len(order))
        for pos, i in enumerate(order[:min(m, k - 1)]):
            # slope of coordinate i over X_order[0..pos] with the later coordinates at their centres
            # (the rest keep their slopes over the whole cell: a superset, as valid)
            # (one gradient component, the others' ranges as plain intervals: a fraction of the cost)
            svals: dict[str, Real] = dict(fixed)
            for j, c in enumerate(coords):
                b = bvals[c.name]
                assert isinstance(b, Interval)
                if j == i:
                    svals[c.name] = Interval.variable(b.lo, b.hi, 0, 1)
                elif j in order[:pos]:
                    svals[c.name] = Interval(b.lo, b.hi)
                else:
                    svals[c.name] = Interval(c.centre, c.centre)
            Gs, states_s = fn(svals)
            if tuple(states_s) != tuple(states):
                raise RuntimeError("the states differ between the centre and the cell")
            _, _, slo, shi, ks = _bounds(np.asarray(Gs, dtype=object))
            if ks == 1:
                glo[i], ghi[i] = slo[0], shi[0]
            elif ks == 0:  # no dependence on coordinate i over this box
                glo[i], ghi[i] = np.zeros(shape), np.zeros(shape)
    if kk == 0:
        glo = [np.zeros(shape) for _ in range(k)]
        ghi = [np.zeros(shape) for _ in range(k)]
    elif kk != k:
        raise RuntimeError("gradient dimension mismatch")
    G0 = 0.5 * (lo_c + hi_c)
    R = np.maximum(hi_c - G0, G0 - lo_c) + CONSTANT_ROUNDING * np.abs(G0)
    slopes = np.zeros((k,) + shape)
    parts = [R.copy()]
    for i, c in enumerate(coords):
        slopes[i], share = _slope_share(glo[i], ghi[i], c.half_width)
        parts.append(share)
        R = R + share
    best: tuple[float, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray] | None = None
    n = shape[1]
    if shape[0] % n:
        raise ValueError(f"fn must give a square matrix or a stack of square ones, not shape {shape}")
    for t in [balance_scale(G0[-n:]), *(np.asarray(x, dtype=float) for x in scales)]:
        S = np.tile((1.0 / t)[:, None] * t[None, :], (shape[0] // n, 1))  # T^-1 G T, entrywise (powers of two: exact)
        G0s = G0 * S
        slopes_s = slopes * S[None]
        # rounding of the vertex sums G0 + sum v_i G_i done in floats by the LMI code
        Rs = R * S + (k + 2) * 2 * _U * (np.abs(G0s) + np.sum(np.abs(slopes_s), axis=0))
        e = norm2_bound(Rs) if np.all(np.isfinite(Rs)) else math.inf
        if best is None or e < best[0]:
            best = (e, t, S, G0s, slopes_s, Rs)
    assert best is not None
    eps, t, S, G0s, slopes_s, Rs = best
    if plain_parts is not None:
        parts = [parts[0], *plain_parts]
    pn = np.array([norm2_bound(q * S) if np.all(np.isfinite(q)) else math.inf for q in parts])
    return MatrixEnclosure(G0=G0s, slopes=slopes_s, remainder=Rs, eps=eps, coordinates=tuple(coords),
                           states=tuple(states), scale=t, remainder_parts=pn)
