"""No aperiodic divergence: no member of a cell has a real eigenvalue at ``s = 0``.

A real root of the closed loop leaves the left half-plane through ``s = 0``, where
``det(-A) = 0``: the constant coefficient of the characteristic polynomial, the classical spiral
(aperiodic) stability boundary ``E = 0`` of the lateral quartic (Etkin & Reid, *Dynamics of
Flight*, 3rd ed., 1996, sec. 6.4; MIL-F-8785C's spiral requirement bounds the same root).  If
``det(-A) > 0`` for every member of a connected set that holds a Hurwitz matrix, no real root has
crossed zero anywhere in it: a real root in the right half-plane could then only come from a
complex pair that first crossed the imaginary axis away from ``s = 0`` (an oscillatory
instability, the business of :mod:`.envelope_mu`'s sweep).  :func:`vertex_nonsingular` proves
``det(-A) > 0`` on a cell's enclosure; :func:`~.envelope_mu.prove_envelope` with ``test =
"aperiodic"`` runs its branch and bound over the envelope x the declared box.

The test on one cell (its enclosure ``G0 + sum z_i G_i + Delta``, ``|z_i| <= 1``, ``|Delta| <= R``,
as the LFT of :func:`~.cell_lft.cell_lft` with the kinematic columns of
:func:`~.cell_lft.dc_columns` taken out, which leaves every determinant as it was):

1. **Vertices.** A coordinate whose slope has rank one, ``G_i = u_i v_i'`` (the derivative
   factors, the gain scatter; the factorization residual is in ``R``), enters ``det`` affinely:
   ``det(Y + z u v') = det Y (1 + z v' Y^-1 u)``.  For the others fixed, ``det(-X)`` is
   multi-affine in those coordinates, so it is a convex combination of its values at the
   vertices ``z = sigma``, ``sigma in {-1, 1}^m`` (the argument of :mod:`.lowband`'s test D):
   positive at every vertex set, positive on the cell.
2. **Each vertex set** ``X_sigma + sum_j z_j G_j + Delta`` (the other coordinates and the
   remainder) is shown nonsingular with one preconditioner ``P ~ X_sigma^-1``: for every member
   ``X``, ``|I - P X| <= K = |I - P X_sigma| + |P| (sum_j |G_j| + R + E)``, and ``rho(K) < 1``
   (Collatz-Wielandt: ``K v < v`` for ``v = (I - K)^-1 1 > 0``) gives ``rho(I - P X) < 1``,
   so ``P X`` is nonsingular with a positive determinant (its eigenvalues lie in the disc
   ``|lambda - 1| < 1``; Rump, "Verification methods", *Acta Numerica* 19, 2010, sec. 10.2).
   Every member then has the sign of ``det P^-1``, the sign at ``X_sigma``.
3. **The sign at the vertex** from the LU factors of the stored ``X_sigma``: ``X_sigma = P_l L U +
   F`` with ``|F| <= gamma_n P_l |L| |U|`` (Higham, *Accuracy and Stability of Numerical
   Algorithms*, 2nd ed., 2002, Thm 9.3); ``F`` is part of ``E`` in step 2, so the segment from
   ``P_l L U`` to ``X_sigma`` is nonsingular and ``sign det X_sigma = det P_l prod sign U_ii``,
   exactly.  ``E`` also holds the rounding of the vertex sum ``G0 + sum sigma_i G_i``
   (``gamma_(m+1) (|G0| + sum |G_i|)``) and of ``P X_sigma`` (``gamma_(n+1) |P| |X_sigma|``);
   ``K`` is inflated by ``1 + 4 (n + q + 2) u`` for the rounding of its non-negative sums, and
   ``K v`` by ``1 + 2 (n + 1) u``.

Nothing is sampled and no eigenvalue is computed; every bound is a-priori rounding analysis of
the numbers used.  The enclosure is the maps' (:mod:`.enclosure`, interval arithmetic); the
sloshing structures are enclosed in the fill-scaled slosh coordinates wherever the fuel
sloshes, which keeps the near-empty tank's steep ``sqrt(fill)`` dependence out of the
remainder.  That form is ``K0 = S^-1 H S^-1`` with ``H`` similar to the state matrix and ``S =
diag(I, fill^(1/4) I)`` (:mod:`.bnb`): a congruence, not a similarity, but ``det K0 = det H /
det(S)^2`` with ``det(S)^2 > 0`` for fill > 0 (the fill-0 point has no fuel states), so the sign
of ``det(-A)`` is the one proved.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field

import numpy as np

__all__ = ["MAX_VERTEX_COORDINATES", "Nonsingular", "vertex_nonsingular"]

_U = 2.0 ** -53
#: Entries below this (in magnitude, not zero) make the test refuse: the rounding bounds assume no underflow.
_TINY = 2.0 ** -900
#: At most this many rank-one coordinates are enumerated (``2^m`` vertices); beyond it the ones of
#: least influence ``|v' X^-1 u|`` are bounded entrywise with the other coordinates.
MAX_VERTEX_COORDINATES = 10


def _gamma(k: int) -> float:
    return k * _U / (1.0 - k * _U)


@dataclass(frozen=True)
class Nonsingular:
    """Outcome of :func:`vertex_nonsingular`.

    Attributes
    ----------
    proved : bool
        ``det(-X) > 0`` for every member of the cell's enclosure.
    reason : str
        Why not (empty when proved).
    excess : float
        Largest Collatz-Wielandt ratio ``max (K v)_i / v_i`` over the vertices (below 1 when
        proved; ``inf`` where ``(I - K)^-1 1`` is not positive or the vertex sign is wrong).
    scores : dict
        At the worst vertex, each coordinate's share of ``K v / v`` (``"remainder"`` for ``R``):
        what a split should shrink.
    vertices : int
    """

    proved: bool
    reason: str
    excess: float
    scores: dict[str, float] = field(default_factory=dict)
    vertices: int = 0


def vertex_nonsingular(lft_A: np.ndarray, lft_B: np.ndarray, lft_C: np.ndarray,
                       blocks: tuple[tuple[int, ...], ...], names: tuple[str, ...],
                       remainder: np.ndarray) -> Nonsingular:
    """Steps 1-3 of the module docstring on ``G0 = lft_A``, slopes ``lft_B[:, b] lft_C[b, :]`` per block.

    ``remainder`` is the entrywise bound ``R`` (the factorization residuals included, as
    :func:`~.cell_lft.cell_lft` returns it); the real blocks ``blocks`` (channels) carry the
    coordinates ``names``.
    """
    A = np.asarray(lft_A, dtype=float)
    n = A.shape[0]
    if n == 0:
        return Nonsingular(True, "", -math.inf)
    B = np.asarray(lft_B, dtype=float)
    C = np.asarray(lft_C, dtype=float)
    R = np.asarray(remainder, dtype=float)
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B)) and np.all(np.isfinite(C)) and np.all(np.isfinite(R))):
        return Nonsingular(False, "the enclosure is not finite", math.inf)
    if np.any(R < 0):
        return Nonsingular(False, "the remainder bound has a negative entry", math.inf)
    ones = [i for i, b in enumerate(blocks) if len(b) == 1]
    if len(ones) > MAX_VERTEX_COORDINATES:
        try:
            Ai = np.linalg.inv(A)
            infl = {i: abs(float(C[blocks[i][0]] @ Ai @ B[:, blocks[i][0]])) for i in ones}
        except np.linalg.LinAlgError:
            infl = {i: 0.0 for i in ones}
        ones = sorted(ones, key=lambda i: -infl[i])[:MAX_VERTEX_COORDINATES]
    rest = [i for i in range(len(blocks)) if i not in ones]
    q = max((len(b) for b in blocks), default=1)
    # entrywise bounds of what is not enumerated: the other coordinates and the remainder
    # (keyed by block: two blocks of one name must both count)
    parts: dict[int, np.ndarray] = {}
    for j in rest:
        ch = list(blocks[j])
        parts[j] = (np.abs(B[:, ch]) @ np.abs(C[ch, :])) * (1.0 + 2.0 * _gamma(len(ch) + 2))
    S = (R + sum(parts.values(), np.zeros((n, n)))) * (1.0 + 2.0 * _gamma(len(parts) + 2))
    U = np.column_stack([B[:, blocks[i][0]] for i in ones]) if ones else np.zeros((n, 0))
    V = np.vstack([C[blocks[i][0], :] for i in ones]) if ones else np.zeros((0, n))
    m = len(ones)
    # rounding of the vertex sums G0 + U diag(sigma) V (the same bound at every vertex)
    S = S + _gamma(m + 2) * (np.abs(A) + np.abs(U) @ np.abs(V)) * (1.0 + 2.0 * _gamma(m + 2))
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=m)), dtype=float).reshape(2 ** m, m)
    nv = len(signs)
    Xs = A[None, :, :] + np.einsum("im,km,mj->kij", U, signs, V)
    lo, up, parity = _lu_batch(Xs)
    # the gamma bounds assume no underflow: refuse entries near it (never met at these scales)
    for M in (Xs, lo, up):
        aM = np.abs(M)
        if np.any((aM > 0.0) & (aM < _TINY)):
            return Nonsingular(False, "entries too close to underflow for the rounding bounds", math.inf, vertices=nv)
    d = np.diagonal(up, axis1=1, axis2=2)
    if np.any(d == 0.0) or not np.all(np.isfinite(up)):
        return Nonsingular(False, "a vertex matrix is singular", math.inf, vertices=nv)
    # sign of det(-X_sigma): the permutation's parity, the signs of U_ii and (-1)^n, exact
    sgn = parity * np.prod(np.sign(d), axis=1) * (-1.0) ** n
    if np.any(sgn <= 0):
        return Nonsingular(False, "det(-A) <= 0 at a vertex of the cell's enclosure", math.inf, vertices=nv)
    try:
        P = np.linalg.inv(Xs)
    except np.linalg.LinAlgError:
        return Nonsingular(False, "a vertex matrix is singular", math.inf, vertices=nv)
    if not np.all(np.isfinite(P)) or float(np.abs(P).max()) > 1.0 / _TINY:
        return Nonsingular(False, "a vertex matrix is singular", math.inf, vertices=nv)
    eye = np.eye(n)
    # LU backward error |X_sigma - P_l L U| <= gamma_n P_l |L| |U| (Higham 2002, Thm 9.3), in the
    # rows of X_sigma: _lu_batch returns the factors of the row-permuted matrix and the inverse
    # permutation is applied to |L| |U| (a permutation of non-negative entries), doubled for safety
    F = 2.0 * _gamma(n) * (np.abs(lo) @ np.abs(up)) * (1.0 + 2.0 * _gamma(n))
    aP = np.abs(P)
    infl_k = 1.0 + 4.0 * (n + q + 2) * _U
    K = (np.abs(eye - P @ Xs) + _gamma(n + 1) * (eye + aP @ np.abs(Xs)) + aP @ (S[None] + F)) * infl_k
    with np.errstate(all="ignore"):
        try:
            v = np.linalg.solve(eye[None] - K, np.ones((nv, n, 1)))[..., 0]
        except np.linalg.LinAlgError:
            v = np.full((nv, n), -1.0)
        good = np.all(np.isfinite(v), axis=1) & np.all(v > 0, axis=1)
        ratio = np.where(good, np.max(np.einsum("kij,kj->ki", K, v) * (1.0 + 2.0 * (n + 1) * _U)
                                      / np.where(v > 0, v, 1.0), axis=1), np.inf)
    k = int(np.argmax(ratio))
    worst = float(ratio[k])
    if worst < 1.0:
        return Nonsingular(True, "", worst, vertices=nv)
    wP = aP[k]
    w = v[k] if good[k] else np.ones(n)
    scores: dict[str, float] = {}
    for j, Pm in parts.items():
        scores[names[j]] = max(scores.get(names[j], 0.0), float(np.max((wP @ (Pm @ w)) / w)))
    scores["remainder"] = float(np.max((wP @ (R @ w)) / w))
    return Nonsingular(False, f"no proof that det(-A) > 0 on the cell (Collatz-Wielandt ratio {worst:.3g})",
                       worst, scores, nv)


def _lu_batch(X: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Gaussian elimination with partial pivoting on a stack of matrices (numpy, vectorized).

    Returns ``L`` and ``U`` with ``L U = Pi X`` up to rounding for each matrix, with ``L`` and the
    bound ``|L| |U|`` expressed in the rows of ``X`` (``Pi' L``: the row permutation undone), and
    the parity (+1 or -1) of each ``Pi``.  Right-looking elimination, the operations of Higham's
    Theorem 9.3, so its componentwise backward error bound holds for the factors returned.
    """
    Xw = np.array(X, dtype=float)
    nb, n, _ = Xw.shape
    Lw = np.zeros_like(Xw)
    rows = np.tile(np.arange(n), (nb, 1))
    parity = np.ones(nb)
    b = np.arange(nb)
    for c in range(n):
        piv = c + np.argmax(np.abs(Xw[:, c:, c]), axis=1)
        swap = piv != c
        parity[swap] = -parity[swap]
        for M in (Xw, Lw):
            tmp = M[b, c, :].copy()
            M[b, c, :] = M[b, piv, :]
            M[b, piv, :] = tmp
        t = rows[b, c].copy()
        rows[b, c] = rows[b, piv]
        rows[b, piv] = t
        p = Xw[:, c, c]
        with np.errstate(all="ignore"):
            mult = np.where(p[:, None] != 0.0, Xw[:, c + 1:, c] / np.where(p[:, None] != 0.0, p[:, None], 1.0), 0.0)
        Lw[:, c + 1:, c] = mult
        Xw[:, c + 1:, c:] -= mult[:, :, None] * Xw[:, c, None, c:]
        Xw[:, c + 1:, c] = 0.0
    Lw[:, np.arange(n), np.arange(n)] = 1.0
    # back to the rows of X: row rows[k, i] of X is row i of Pi X
    inv = np.empty_like(rows)
    inv[b[:, None], rows] = np.arange(n)[None, :]
    Lx = Lw[b[:, None], inv, :]
    return Lx, np.triu(Xw), parity
