"""The linear fractional representation of one cell's enclosure (steps 1, 1b and 2 of :mod:`.envelope_mu`).

:func:`cell_lft` turns a state-matrix enclosure ``G0 + sum z_i G_i + Delta`` (:mod:`.enclosure`)
into an LFT: each slope factorized by an SVD into real repeated-scalar channels, the remainder
and the factorization residuals into one complex full block, weighted by a Schur-test
factorization (:func:`_schur_weights`).  :func:`descriptor_lft` does the same for an enclosed
pencil pair ``[Et; At]`` (:class:`~.family.DescriptorFn`) without forming ``Et^-1``.
:func:`dc_columns` finds the kinematic columns that no determinant depends on (for the
determinant test of :mod:`.aperiodic` and the low band of :mod:`.lowband`).  The branch and
bound that decides the cells is :mod:`.envelope_mu`; its docstring states the method and what
is proved.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .enclosure import MatrixEnclosure, norm2_bound
from .realmu import LFTData

__all__ = ["CellLFT", "cell_lft", "descriptor_lft", "dc_columns", "fuel_frequency_lft", "MOVE_RE_BELOW",
           "MOVE_RE_FRACTION"]

_U = 2.0 ** -53
_RANK_RTOL = 1e-10
_WEIGHT_FLOOR = 1e-3


@dataclass(frozen=True)
class CellLFT:
    """The LFT of one cell's enclosure (steps 1-2 of :mod:`.envelope_mu`).

    Attributes
    ----------
    lft : LFTData
        ``A = G0``; the real blocks are the varying coordinates (``names``), the complex full block
        (``lft.full``) the remainder.
    remainder : ndarray
        Entrywise bound of the remainder, the factorization residuals included.
    rho : float
        Norm bound of the weighted remainder ``Theta`` (Schur test).
    ranks : dict
        Channels per coordinate.
    outputs : ndarray or None
        :func:`descriptor_lft`: the full block's outputs as rows over ``[x; xdot]`` (its inputs
        are ``lft.B``'s columns of the block); None for :func:`cell_lft` (rows over ``x``: ``lft.C``'s).
    """

    lft: LFTData
    remainder: np.ndarray
    rho: float
    ranks: dict[str, int]
    outputs: np.ndarray | None = None

    def member(self, z: Sequence[float], theta: np.ndarray | None = None) -> np.ndarray:
        """``G0 + sum z_i G_i + Delta`` of the LFT at real values ``z`` (per real block) and a full-block value."""
        lft = self.lft
        dv = lft.channel_values(np.asarray(z, dtype=float)).astype(complex)
        Dl = np.diag(dv)
        if theta is not None and lft.full:
            fb = list(lft.full[0])
            Dl[np.ix_(fb, fb)] = theta
        out = lft.A + lft.B @ Dl @ np.linalg.solve(np.eye(lft.q) - lft.D @ Dl, lft.C)
        return out.real if theta is None or np.isrealobj(theta) else out


def _factor(G: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``G = L Rf + E``: SVD factors and an entrywise bound of ``|E|`` with its own rounding."""
    U, s, Vt = np.linalg.svd(G)
    top = float(s[0]) if s.size else 0.0
    r = int(np.sum(s > _RANK_RTOL * top)) if top > 0 else 0
    L = U[:, :r] * np.sqrt(s[:r])[None, :]
    Rf = np.sqrt(s[:r])[:, None] * Vt[:r]
    E = G - L @ Rf
    bound = np.abs(E) * (1 + 4 * _U) + 2 * (r + 2) * 2 * _U * (np.abs(L) @ np.abs(Rf) + np.abs(G))
    return L, Rf, bound * (1 + 1e-12)


def dc_columns(enc: MatrixEnclosure) -> tuple[tuple[int, int], ...]:
    """Pairs ``(i, j)``: row ``i`` of every member is ``c e_j'`` with ``c`` bounded away from 0.

    Such a row (an exact kinematic row, ``d e / dt = edot``, ``d delta_r / dt = delta_r_rate``:
    slopes and remainder only in its one non-zero entry of ``G0``) forces ``x_j = 0`` in every
    null vector, and expanding ``det X`` along it leaves ``c`` times a minor without column
    ``j``: ``det X`` does not depend on the rest of column ``j``.
    """
    out = []
    G0 = np.asarray(enc.G0, dtype=float)
    R = np.asarray(enc.remainder, dtype=float)
    for i in range(enc.n):
        nz = np.nonzero(G0[i])[0]
        if nz.size != 1:
            continue
        j = int(nz[0])
        others = np.ones(enc.n, dtype=bool)
        others[j] = False
        if np.any(R[i, others] != 0) or any(np.any(enc.slopes[k][i, others] != 0) for k in enc.varying):
            continue
        spread = float(R[i, j]) + sum(abs(float(enc.slopes[k][i, j])) for k in enc.varying)
        if abs(float(G0[i, j])) > 2.0 * spread:
            out.append((i, j))
    return tuple(out)


def _schur_weights(R: np.ndarray, pow2_columns: bool = False
                   ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, float] | None:
    """Rows, columns, weights ``a``, ``b``, ``rho`` of step 2 (:mod:`.envelope_mu`) for a remainder bound ``R``.

    Every ``Delta`` with ``|Delta| <= R`` is ``diag(a) Theta diag(b)`` on the rows ``Irow`` and
    columns ``Jcol`` where ``R`` is not zero, with ``||Theta||_2 <= rho`` (the Schur test, or
    :func:`~.enclosure.norm2_bound` of ``W = R / (a b')`` where smaller).  Weights floored at 1e-3
    of the largest (rows of rounding-level remainder would otherwise give the block near-zero
    channels that break the LMI's conditioning); any positive weights are valid in the Schur test,
    and with ``a_i^2 >= row sum``, ``b_j^2 >= column sum``, ``alpha, beta <= 1``.
    ``pow2_columns``: ``b`` rounded up to powers of two.  None if ``R`` is zero.
    """
    rs, cs = R.sum(axis=1), R.sum(axis=0)
    Irow = np.nonzero(rs > 0)[0]
    Jcol = np.nonzero(cs > 0)[0]
    if not (Irow.size and Jcol.size):
        return None
    if not np.all(np.isfinite(R)):
        raise ValueError("the enclosure's remainder is not finite")
    a = np.sqrt(rs[Irow])
    b = np.sqrt(cs[Jcol])
    a = np.maximum(a, _WEIGHT_FLOOR * float(a.max()))
    b = np.maximum(b, _WEIGHT_FLOOR * float(b.max()))
    if pow2_columns:
        b = np.exp2(np.ceil(np.log2(b)))
    W = R[np.ix_(Irow, Jcol)] / (a[:, None] * b[None, :])
    alpha = float(np.max((W @ b) / a))
    beta = float(np.max((W.T @ a) / b))
    schur = math.sqrt(alpha * beta) * (1.0 + 1e-12 * W.size)
    return Irow, Jcol, a, b, min(schur, norm2_bound(W))


def cell_lft(enc: MatrixEnclosure, drop_columns: Sequence[tuple[int, int]] = ()) -> CellLFT:
    """The mixed real / complex-full LFT of an enclosure (:mod:`.envelope_mu`, steps 1-2).

    ``drop_columns`` (pairs ``(i, j)`` of :func:`dc_columns`): the slopes and the remainder are
    zeroed in column ``j`` but row ``i``, for the zero-frequency test of :mod:`.lowband` (the
    determinant of every member unchanged).
    """
    n = enc.n
    cols: list[np.ndarray] = []
    rows: list[np.ndarray] = []
    blocks: list[tuple[int, ...]] = []
    names: list[str] = []
    ranks: dict[str, int] = {}
    mask = np.zeros((n, n), dtype=bool)
    for _, j0 in drop_columns:
        mask[:, j0] = True
    for i0, j0 in drop_columns:  # after all columns: a column shared by two pairs keeps both rows
        mask[i0, j0] = False
    R = np.array(enc.remainder, dtype=float)
    R[mask] = 0.0
    q = 0
    for i in enc.varying:
        Gi = np.array(enc.slopes[i], dtype=float)
        Gi[mask] = 0.0
        L, Rf, E = _factor(Gi)
        R = R + E
        r = L.shape[1]
        if r == 0:
            continue
        cols.append(L)
        rows.append(Rf)
        blocks.append(tuple(range(q, q + r)))
        names.append(enc.coordinates[i].name)
        ranks[enc.coordinates[i].name] = r
        q += r
    full: tuple[tuple[int, ...], ...] = ()
    rho = 0.0
    sw = _schur_weights(R)
    if sw is not None:
        Irow, Jcol, a, b, rho = sw
        m = max(Irow.size, Jcol.size)
        Bf = np.zeros((n, m))
        Cf = np.zeros((m, n))
        Bf[Irow, np.arange(Irow.size)] = a * math.sqrt(rho)
        Cf[np.arange(Jcol.size), Jcol] = b * math.sqrt(rho)
        cols.append(Bf)
        rows.append(Cf)
        full = (tuple(range(q, q + m)),)
        q += m
    B = np.hstack(cols) if cols else np.zeros((n, 0))
    C = np.vstack(rows) if rows else np.zeros((0, n))
    lft = LFTData(np.array(enc.G0, dtype=float), B, C, np.zeros((q, q)), tuple(blocks), tuple(names), full)
    return CellLFT(lft, R, rho, ranks)


#: :func:`descriptor_lft` moves the pencil's ``E`` remainder to the state side while
#: ``||Et - I||_inf`` stays below this (the bound ``1 / (1 - f)`` of ``||Et^-1||_inf``).
MOVE_RE_BELOW = 0.9
#: ... for the columns whose moved bound is at most this fraction of the largest remainder entry.
MOVE_RE_FRACTION = 1e-6


def descriptor_lft(enc: MatrixEnclosure) -> CellLFT:
    """The LFT of an enclosed pencil pair ``[Et; At]`` (:class:`~.family.DescriptorFn`), without ``Et^-1``.

    With ``Et(z) in Et0 + sum z_i Et_i + D_E`` and ``At(z) in At0 + sum z_i At_i + D_A``
    (``|D_E| <= R_E``, ``|D_A| <= R_A``: the enclosure's two halves), ``Et xdot = At x`` is
    exactly

        ``xdot = At0 x + sum z_i (At_i x - Et_i xdot) + (D_A x - D_E' xdot)``,

    ``D_E' = D_E - (I - Et0)`` (``|I - Et0|``, rounding-level since ``Et0`` is near the
    identity, added to ``R_E``).  Each ``z_i`` is a real scalar repeated over two kinds of
    channels: ``At_i = L_i R_i`` by :func:`_factor` (residual to ``R_A``) with outputs ``R_i x``,
    and the columns ``J_i`` where ``Et_i`` is not zero, with outputs ``xdot_j = At0[j] x + B[j] u``
    and inputs ``-Et_i[:, J_i]``.  The remainder ``[D_A, -D_E']`` acting on ``[x; xdot]`` is one
    complex full block as in :func:`cell_lft` (the Schur test with weights ``a``, ``b``), its
    column weights powers of two.  Every entry of ``C`` and ``D`` is then a copy of an entry of
    ``A = At0`` and ``B`` times a power of two: the LFT's data are exact binary numbers, and the
    LFT is well posed exactly where every ``Et`` of the set is invertible (the D-G test at
    ``w = inf``).  The state matrices ``Et^-1 At`` of the cell are members of it: the nonlinear
    elimination of ``Et`` that :func:`cell_lft`'s enclosure must bound by its remainder is carried
    by the LFT's feedback instead.
    """
    n = enc.n
    if enc.G0.shape != (2 * n, n):
        raise ValueError("descriptor_lft needs the enclosure of a stacked pencil pair [Et; At]")
    E0, A0 = np.array(enc.G0[:n], dtype=float), np.array(enc.G0[n:], dtype=float)
    RE = np.array(enc.remainder[:n], dtype=float)
    RA = np.array(enc.remainder[n:], dtype=float)
    dev = np.abs(np.eye(n) - E0)
    RE = RE + dev * (1.0 + 4 * _U) + 2 * _U * dev
    in_cols: list[np.ndarray] = []
    x_rows: list[tuple[int, np.ndarray]] = []       # (block, C row) of the outputs R_i x
    xd_rows: list[tuple[int, int, float]] = []      # (block, state j, power-of-two weight) of outputs xdot_j
    blocks: list[list[int]] = []
    names: list[str] = []
    ranks: dict[str, int] = {}
    q = 0
    for i in enc.varying:
        Ai = np.array(enc.slopes[i][n:], dtype=float)
        Ei = np.array(enc.slopes[i][:n], dtype=float)
        L, Rf, res = _factor(Ai)
        RA = RA + res
        J = [int(j) for j in np.nonzero(np.any(Ei != 0.0, axis=0))[0]]
        r = L.shape[1] + len(J)
        if r == 0:
            continue
        chans = list(range(q, q + r))
        for k in range(L.shape[1]):
            in_cols.append(L[:, k])
            x_rows.append((q + k, Rf[k]))
        for k, j in enumerate(J):
            in_cols.append(-Ei[:, j])
            xd_rows.append((q + L.shape[1] + k, j, 1.0))
        blocks.append(chans)
        names.append(enc.coordinates[i].name)
        ranks[enc.coordinates[i].name] = r
        q += r
    # columns of RE of negligible effect moved to the x side: with F = Et - I, |F| <= sum |Et_i|
    # + RE and f = ||F||_inf < 1, ||Et^-1||_inf <= c = 1 / (1 - f) bounds every entry of Et^-1,
    # so every member G = Et^-1 At has |G_jk| <= c colsum_k(Abar) (Abar >= |At|), and column j's
    # D_E'[:, j] xdot_j = D_E'[:, j] G[j] x with |D_E'[:, j] G[j]| <= c RE[:, j] colsum(Abar)'.
    # The rounding-level columns (the centre's deviation from the identity) go there, so that
    # the full block keeps few velocity columns.
    slope_E = sum((np.abs(np.asarray(enc.slopes[i][:n], dtype=float)) for i in enc.varying), np.zeros((n, n)))
    f = float(np.max(np.sum(slope_E + RE, axis=1))) * (1.0 + 4 * n * _U) if np.any(RE) else 0.0
    if 0.0 < f < MOVE_RE_BELOW:
        c = 1.0 / (1.0 - f) * (1.0 + 4 * _U)
        Abar = (np.abs(A0) + sum((np.abs(np.asarray(enc.slopes[i][n:], dtype=float)) for i in enc.varying),
                                 np.zeros((n, n))) + RA) * (1.0 + 4 * (len(enc.varying) + 2) * _U)
        cs_A = Abar.sum(axis=0) * (1.0 + 2 * n * _U)
        top = max(float(RA.max(initial=0.0)), float(RE.max(initial=0.0)))
        cols = [j for j in range(n) if np.any(RE[:, j])
                and c * float(RE[:, j].max()) * float(cs_A.max()) <= MOVE_RE_FRACTION * top]
        if cols and np.all(np.isfinite(cs_A)):
            move = c * np.outer(RE[:, cols].sum(axis=1), cs_A) * (1.0 + 4 * (n + 2) * _U)
            RA = (RA + move) * (1.0 + 2 * _U)
            RE[:, cols] = 0.0
    full: tuple[tuple[int, ...], ...] = ()
    R = np.hstack([RA, RE])  # acting on [x; xdot]
    outputs = np.zeros((0, 2 * n))
    rho = 0.0
    sw = _schur_weights(R, pow2_columns=True)  # the column weights multiply rows of A and B: exact
    if sw is not None:
        Irow, Jcol, a, b, rho = sw
        m = max(Irow.size, Jcol.size)
        fb = list(range(q, q + m))
        for k in range(m):
            col = np.zeros(n)
            if k < Irow.size:
                col[Irow[k]] = a[k] * rho * (1.0 + 4 * _U)  # rounded up: the set only grows
            in_cols.append(col)
        for k in range(m):
            if k >= Jcol.size:
                x_rows.append((q + k, np.zeros(n)))
            elif Jcol[k] < n:
                row = np.zeros(n)
                row[Jcol[k]] = b[k]
                x_rows.append((q + k, row))
            else:
                xd_rows.append((q + k, int(Jcol[k]) - n, float(b[k])))
        outputs = np.zeros((m, 2 * n))
        outputs[np.arange(Jcol.size), Jcol] = b
        full = (tuple(fb),)
        q += m
    B = np.column_stack(in_cols) if in_cols else np.zeros((n, 0))
    C = np.zeros((q, n))
    D = np.zeros((q, q))
    for c, row in x_rows:
        C[c] = row
    for c, j, w in xd_rows:  # xdot_j = A0[j] x + B[j] u, times a power of two: exact
        C[c] = w * A0[j]
        D[c] = w * B[j]
    lft = LFTData(A0, B, C, D, tuple(tuple(b) for b in blocks), tuple(names), full)
    return CellLFT(lft, R, rho, ranks, outputs)


#: :func:`fuel_frequency_lft` refuses a Cayley matrix ``aI - K_ff`` of a larger condition number.
COND_MAX = 1e6
#: ... and keeps the fuel's own channels (no basis change) where the normal basis is worse conditioned.
BASIS_COND_MAX = 1e4


def fuel_frequency_lft(cl: CellLFT, blocks: tuple[tuple[int, ...], ...]) -> LFTData:
    """The LFT of a fill-scaled cell with the fuel's own frequency as complex scalars (two time scales).

    Near an empty tank the cell's enclosure is that of the fill-scaled matrix ``K0`` (body states
    ``b``, fuel states ``f``; :mod:`.bnb`): the closed loop is similar to
    ``X(eps) = [[K_bb, K_bf], [eps K_fb, eps K_ff]]`` with ``eps = sqrt(fill)``, whose fuel roots
    go to ``s = 0`` with the fill (``eps eig(K_ff - K_fb K_bb^-1 K_bf)``), so no sweep over one
    frequency can prove a cell that touches fill 0.  Dividing the fuel rows of ``sI - X(eps)`` by
    ``eps`` leaves ``P(s, sigma) = [[sI - K_bb, -K_bf], [-K_fb, sigma I - K_ff]]`` at
    ``sigma = s / eps``: an eigenvalue ``s`` of ``X(eps)`` with ``Re s >= 0`` makes ``P(s, sigma)``
    singular with ``Re sigma >= 0`` too.  The fuel's frequency ``sigma`` becomes an uncertainty by
    the bilinear (Cayley) map ``sigma = a (1 + z) / (1 - z)``, ``|z| <= 1`` exactly where
    ``Re sigma >= 0`` (``a > 0``): the fuel rows ``sigma y = r`` (``r = G_f [x; y] + B_f w``, the
    cell's LFT) are ``p = a y + r``, ``v = z p``, ``y = (r - v) / a``, so with
    ``Y = (aI - G0_ff)^-1`` (the nominal only; the fuel block's uncertainty stays in the real
    channels ``w``)

        ``xdot = (G0_bb + G0_bf Y G0_fb) x - G0_bf Y v + (B_b + G0_bf Y B_f) w``,
        ``p = 2a Y G0_fb x + (I - 2a Y) v + 2a Y B_f w``,
        ``q = (C_b + C_f Y G0_fb) x - C_f Y v + (D + C_f Y B_f) w``:

    an LFT in the body states alone with ``z I`` on the channels ``(p, v)``.  If the mu sweep
    proves every member of it stable (the nominal Hurwitz, ``w = inf`` well posed), no ``X(eps)``
    of the cell, for any ``eps > 0``, has an eigenvalue with ``Re s >= 0``: every fill in
    ``(0, 1]`` of the cell (the fill-0 point has no fuel states and is another structure).
    ``zI`` commutes with any similarity of its channels; they are taken in the real basis
    (:func:`scipy.linalg.cdf2rdf`) that makes the nominal ``I - 2a Y`` block-diagonal and normal,
    and ``z I`` is a repeated complex scalar block (:attr:`~.realmu.LFTData.crep`: ``D`` any
    Hermitian positive definite matrix on it, ``G`` zero), whose diagonal D-scaling in that basis
    is already close to its exact bound (on a 747 cell's nominal: 0.590 against the spectral
    radius 0.588); :class:`~.dgsolve.DiagonalDG` fills in the rest of the block where the diagonal
    does not prove.  (Seeking the scalings instead in the eigenvector basis of ``M(jw)``'s own block
    at each frequency, with the data in the fuel's coordinates, proved less: 97.2 % of the 747's
    declared box at ``k = 1`` on two workers against 98.0 %.)  ``a`` is the nominal fuel block's
    ``|det G0_ff|^(1/nf)``, its natural frequency in the fill-scaled units (for one element).  The
    data are formed in floating point, as the low band's Cayley realization is (:mod:`.lowband`):
    ``Y`` with a relative error of about ``cond(aI - G0_ff) u``, refused above :data:`COND_MAX`
    (``aI - G0_ff`` is near singular only if the nominal fuel block has a real eigenvalue near
    ``a > 0``, i.e. is unstable), and the basis change with about ``cond(T) u``, ``T`` kept below
    :data:`BASIS_COND_MAX` (else the identity).  These errors are of the order of the rounding
    margins the sweep already allows for (:func:`~.realmu.phi_margin`), but, as for the low band's
    Cayley realization, not bounded apart: the route is at the sweep's level of proof ("what is not
    proved" in :mod:`.realmu`), not above it.
    """
    import scipy.linalg as sla

    L = cl.lft
    b, f = (list(x) for x in blocks)
    nf = len(f)
    G0, Bd, Cd, Dd = L.A, L.B, L.C, L.D
    Gff = G0[np.ix_(f, f)]
    a = abs(float(np.linalg.det(Gff))) ** (1.0 / nf) if nf else 1.0
    if not (math.isfinite(a) and a > 0.0):
        a = 1.0
    if np.linalg.cond(a * np.eye(nf) - Gff) > COND_MAX:
        raise ValueError("the fuel block's Cayley matrix aI - K_ff is nearly singular")
    Y = np.linalg.inv(a * np.eye(nf) - Gff)
    Gbb, Gbf, Gfb = G0[np.ix_(b, b)], G0[np.ix_(b, f)], G0[np.ix_(f, b)]
    Bb, Bf, Cb, Cf = Bd[b], Bd[f], Cd[:, b], Cd[:, f]
    Dpv = np.eye(nf) - 2.0 * a * Y
    T = np.eye(nf)
    ev, V = np.linalg.eig(Dpv)
    if np.all(np.isfinite(V)) and np.linalg.cond(V) < BASIS_COND_MAX:
        _, Vr = sla.cdf2rdf(ev, V)
        if np.linalg.cond(Vr) < BASIS_COND_MAX:
            T = np.real(Vr)
    Ti = np.linalg.inv(T)
    A = Gbb + Gbf @ Y @ Gfb
    B = np.hstack([-Gbf @ Y @ T, Bb + Gbf @ Y @ Bf])
    C = np.vstack([Ti @ (2.0 * a * Y @ Gfb), Cb + Cf @ Y @ Gfb])
    D = np.block([[Ti @ Dpv @ T, Ti @ (2.0 * a * Y @ Bf)], [-Cf @ Y @ T, Dd + Cf @ Y @ Bf]])

    def shift(blks: tuple[tuple[int, ...], ...]) -> tuple[tuple[int, ...], ...]:
        return tuple(tuple(i + nf for i in bb) for bb in blks)

    return LFTData(A, B, C, D, shift(L.blocks), L.names, shift(L.full), (tuple(range(nf)),))
