"""Real mu upper bounds by D-G scalings, valid on whole frequency intervals (no gridding).

The family is ``x' = A(delta) x`` with ``A(delta) = F_u(M, Delta)`` (:class:`~.uncertain.UMat`),
i.e. the interconnection of ``M(s) = D + C (sI - A)^-1 B`` with ``Delta = diag(delta_c)``,
``A = M22``, ``B = M21``, ``C = M12``, ``D = M11``.  With ``A`` stable, every member of the box
``|delta| <= 1`` is stable if ``det(I - M(j w) Delta) != 0`` for every ``w`` in ``[0, inf]``
(``w = inf``: ``det(I - D Delta) != 0``, the LFT well posed, so the eigenvalues are continuous in
``delta`` over the connected box and cannot cross the imaginary axis).

The D-G bound (Fan, Tits & Doyle, IEEE TAC 36(1), 1991; Young, Newlin & Doyle, CDC 1991): if
Hermitian ``D > 0`` and ``G`` that commute with ``Delta`` (block diagonal over the repeated
scalars) satisfy

    ``Phi(w) = M(jw)* D M(jw) + j (G M(jw) - M(jw)* G) - beta^2 D < 0``,

then ``mu(M(jw)) < beta``: no ``Delta`` with ``|delta| <= 1 / beta`` makes ``I - M Delta`` singular.
One solve per frequency gives ``(D, G)`` (cvxpy + Clarabel).  For a fixed ``(D, G)``,
``Phi(w) = [M; I]* Pi [M; I]`` with ``Pi = [[D, -jG], [jG, -beta^2 D]]``, and ``det Phi(jw) = 0``
only where ``j w`` is an eigenvalue of the Hamiltonian matrix :func:`hamiltonian` (Ferreres &
Biannic, "A mu analysis technique without frequency gridding", ACC 1998): between two such
frequencies the inertia of ``Phi`` is constant, so one evaluation decides a whole interval.  A
sweep (:func:`prove_mu_below`) covers ``[0, inf]`` with such intervals.

Every interval is re-checked from the returned numbers: ``D > 0`` and ``Phi(w0) < 0`` with
rounding margins (:func:`phi_margin`, including the error of ``M(jw0)`` from its solve), a slack
``eps`` kept out of the crossing computation (the interval is that of ``Phi + eps I < 0``,
strictly inside that of ``Phi < 0``), and the crossings of the Hamiltonian by a verified
enclosure: the Hamiltonian formed in ball arithmetic from the exact binary data and its
eigenvalues enclosed by Arb at 106, 212 and 424 bits (:func:`_crossings_arb`); every eigenvalue
whose ball meets the imaginary axis is a possible crossing, and the interval's ends are rounded
outward by the radius; an unresolved one gives no interval.  Samples of ``Phi`` inside the
interval are a diagnostic (they reject, never accept).  What is *not* proved by this default
route: ``Phi(w0) < 0`` is evaluated in floating point with the margins above (the error of
``M(j w0)`` estimated from ``cond(j w0 I - A)``), not in interval arithmetic.

``certify=True`` (:func:`prove_mu_below`) closes that gap: the Hamiltonian's interval is only a
proposal, and each interval is accepted on a generalized KYP certificate (Iwasaki & Hara 2005) or
a cover by resolvent-perturbation balls, re-checked from its returned numbers with a-priori
rounding-error bounds (:mod:`.kyp`); an interval without one ends the sweep, not proved.
"""

from __future__ import annotations

import math
import time
import warnings
from collections.abc import Sequence
from dataclasses import dataclass, replace
from functools import lru_cache
from typing import TYPE_CHECKING

import cvxpy as cp
import numpy as np

if TYPE_CHECKING:
    import flint

    from .dgsolve import DiagonalDG, DirectDG
from .kyp import BallCover, KYPCertificate, ball_cover, gkyp_certificate
from .solver import is_solver_failure

__all__ = ["LFTData", "MuInterval", "MuSweep", "hamiltonian", "dg_scaling", "prove_mu_below", "frequency_response",
           "eigenvalue_balls", "phi_margin", "m_error"]

D_MIN = 1e-7   # D >= D_MIN I (bounded condition number of the scaling)
G_MAX = 1e4
_EIG_IMAG_TOL = 1e-6
#: :func:`hamiltonian` (floating point) refuses an ``R`` of larger condition number.
_R_COND_MAX = 1e8
#: Unit roundoff of double precision.
_U = float(np.finfo(float).eps) / 2
#: The stopping tolerance of the sweep's local D-G minimizations (:class:`~.dgsolve.DiagonalDG`,
#: L-BFGS-B's relative decrease per iteration; SciPy's default is 2.2e-9).  A sweep wants each
#: scaling for the frequency interval it proves, not for the last digits of its eigenvalue at
#: one frequency.  On the scheduled design at ``k = 1`` (the whole envelope, 120 s, one process,
#: with :func:`~.cell_lft.descriptor_lft` and the split rule of ``envelope_mu._mu_split``;
#: ``benchmarks/bench_robust.py --k1``) 47.6 % of the box was proved against 45.8 % at the default
#: (one run each).  (With the split rule before, which re-solved the D-G test at this tolerance
#: too, the figures were 40 % against 18.5 %: most of that was the rule's.)  Only the sweep's
#: intervals use it; the split rule and the zero-frequency tests keep the default.
SWEEP_FTOL = 1e-2


@dataclass(frozen=True)
class LFTData:
    """The constant LFT of a state matrix: ``A(delta) = A + B Delta (I - D Delta)^-1 C``.

    Attributes
    ----------
    A, B, C, D : ndarray
        ``M22, M21, M12, M11`` of the :class:`~.uncertain.UMat`.
    blocks : tuple of tuple of int
        Channel indices of each parameter (a repeated real scalar each), in ``names`` order.
    names : tuple of str
    full : tuple of tuple of int
        Channel indices of complex full blocks (default none): there ``Delta`` is any complex
        square matrix of spectral norm ``<= 1`` (nominal 0), scaled by ``D = d I`` and ``G = 0``
        (Fan, Tits & Doyle 1991, the mixed structure), e.g. an enclosure's remainder
        (:mod:`.envelope_mu`).  ``delta`` arguments name the real parameters only.
    crep : tuple of tuple of int
        Channel indices of repeated complex scalars ``z I`` (default none, nominal 0, ``|z| <= 1``):
        ``D`` is any Hermitian positive definite matrix on such a block and ``G`` is zero there
        (the fuel's own frequency of :func:`~.cell_lft.fuel_frequency_lft`).
    """

    A: np.ndarray
    B: np.ndarray
    C: np.ndarray
    D: np.ndarray
    blocks: tuple[tuple[int, ...], ...]
    names: tuple[str, ...]
    full: tuple[tuple[int, ...], ...] = ()
    crep: tuple[tuple[int, ...], ...] = ()

    @property
    def n(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    @property
    def q(self) -> int:
        """Number of channels."""
        return int(self.D.shape[0])

    def channel_values(self, delta: np.ndarray) -> np.ndarray:
        """Per-channel values of per-parameter ``delta``."""
        out = np.zeros(self.q)
        for b, d in zip(self.blocks, delta, strict=True):
            out[list(b)] = d
        return out

    def state_matrix(self, delta: np.ndarray) -> np.ndarray:
        """``A(delta)`` at per-parameter normalized values."""
        dv = self.channel_values(np.asarray(delta, dtype=float))
        X = np.linalg.solve(np.eye(self.q) - self.D * dv[None, :], self.C)
        return self.A + (self.B * dv[None, :]) @ X

    def recentred(self, centre: np.ndarray, half: np.ndarray) -> LFTData:
        """The LFT of the sub-box ``delta = centre + half * delta'`` in ``delta'`` in ``[-1, 1]``.

        Absorbing ``Delta = Cc + H Delta'``: with ``Q = (I - D Cc)^-1``,
        ``D' = Q D H``, ``C' = Q C``, ``B' = B (I + Cc Q D) H``, ``A' = A + B Cc Q C``.
        """
        cc = self.channel_values(np.asarray(centre, dtype=float))
        hh = self.channel_values(np.asarray(half, dtype=float))
        for fb in self.full + self.crep:  # a complex block keeps its unit ball
            hh[list(fb)] = 1.0
        Q = np.linalg.inv(np.eye(self.q) - self.D * cc[None, :])
        QD, QC = Q @ self.D, Q @ self.C
        A2 = self.A + (self.B * cc[None, :]) @ QC
        B2 = (self.B + (self.B * cc[None, :]) @ QD) * hh[None, :]
        return replace(self, A=A2, B=B2, C=QC, D=QD * hh[None, :])

    def balanced(self) -> LFTData:
        """A diagonal similarity of states and channels (``diag`` commutes with ``Delta``): smaller norms."""
        import scipy.linalg as sla

        n = self.n
        big = np.block([[self.A, self.B], [self.C, self.D]])
        _, (s, _p) = sla.matrix_balance(big, permute=False, separate=True)
        sx, sw = s[:n], tie_full(s[n:], self.full)
        return replace(self, A=self.A * (1 / sx)[:, None] * sx[None, :],
                       B=self.B * (1 / sx)[:, None] * sw[None, :],
                       C=self.C * (1 / sw)[:, None] * sx[None, :],
                       D=self.D * (1 / sw)[:, None] * sw[None, :])


def tie_full(S: np.ndarray, full: tuple[tuple[int, ...], ...]) -> np.ndarray:
    """A channel scaling made constant (a power of two near the geometric mean) on each full block.

    A diagonal similarity ``S M S^-1`` of the channels leaves ``det(I - M Delta)`` unchanged only if
    ``S^-1 Delta S`` is again in the structure: for a complex full block that needs ``S = s I``.
    """
    if not full:
        return S
    S = np.array(S, dtype=float)
    for fb in full:
        idx = list(fb)
        S[idx] = 2.0 ** round(float(np.mean(np.log2(S[idx]))))
    return S


def frequency_response(sys: LFTData, w: float) -> np.ndarray:
    """``M(jw)``; ``w = inf`` gives ``D``."""
    if math.isinf(w):
        return sys.D.astype(complex)
    return sys.D + sys.C @ np.linalg.solve(1j * w * np.eye(sys.n) - sys.A, sys.B)


@lru_cache(maxsize=64)
def full_block_basis(full: tuple[tuple[int, ...], ...], q: int) -> tuple[np.ndarray, ...]:
    """``D`` basis of complex full blocks: the identity on each block (``G`` is zero there)."""
    out = []
    for fb in full:
        E = np.zeros((q, q), dtype=complex)
        E[list(fb), list(fb)] = 1.0
        out.append(E)
    return tuple(out)


@lru_cache(maxsize=64)
def dg_basis(blocks: tuple[tuple[int, ...], ...], q: int) -> tuple[np.ndarray, ...]:
    """Hermitian basis matrices commuting with the repeated-scalar structure."""
    out = []
    for b in blocks:
        for i, ci in enumerate(b):
            E = np.zeros((q, q), dtype=complex)
            E[ci, ci] = 1.0
            out.append(E)
            for cj in b[i + 1:]:
                E = np.zeros((q, q), dtype=complex)
                E[ci, cj] = E[cj, ci] = 1.0
                out.append(E)
                E = np.zeros((q, q), dtype=complex)
                E[ci, cj], E[cj, ci] = 1j, -1j
                out.append(E)
    return tuple(out)


def real_embedding(H: np.ndarray) -> np.ndarray:
    """Real symmetric embedding of a Hermitian matrix (same definiteness)."""
    return np.block([[H.real, -H.imag], [H.imag, H.real]])


def phi(M: np.ndarray, Dm: np.ndarray, Gm: np.ndarray, beta: float) -> np.ndarray:
    """``M* D M + j (G M - M* G) - beta^2 D`` (Hermitian)."""
    Mh = M.conj().T
    P = Mh @ Dm @ M + 1j * (Gm @ M - Mh @ Gm) - beta ** 2 * Dm
    return 0.5 * (P + P.conj().T)


def _combination(x: cp.Variable, offset: int, basis: tuple[np.ndarray, ...]) -> cp.Expression:
    """``sum_k x[offset + k] * real(basis[k])`` as one cvxpy expression."""
    stack = np.array([real_embedding(E).reshape(-1, order="F") for E in basis]).T
    m = 2 * basis[0].shape[0]
    return cp.reshape(stack @ x[offset:offset + len(basis)], (m, m), order="F")


class _Problem:
    """The per-frequency D-G LMI as a cvxpy problem with parameters (compiled once per structure)."""

    def __init__(self, blocks: tuple[tuple[int, ...], ...], q: int,
                 full: tuple[tuple[int, ...], ...] = ()) -> None:
        self.basis = dg_basis(blocks, q)
        self.dbasis = self.basis + full_block_basis(full, q)  # G has no part on a complex full block
        K = len(self.dbasis)
        m = 2 * q
        self.K, self.m = K, m
        self.F = cp.Parameter((m * m, K + len(self.basis)))
        self.x = cp.Variable(K + len(self.basis))
        self.t = cp.Variable()
        self.gmax = cp.Parameter(nonneg=True)
        L = cp.reshape(self.F @ self.x, (m, m), order="F")
        Dr = _combination(self.x, 0, self.dbasis)
        Gr = (_combination(self.x, K, self.basis) if self.basis
              else cp.Constant(np.zeros((m, m))))
        cons = [0.5 * (L + L.T) << self.t * np.eye(m), Dr >> D_MIN * np.eye(m), Dr << np.eye(m),
                Gr << self.gmax * np.eye(m), Gr >> -self.gmax * np.eye(m)]
        self.prob = cp.Problem(cp.Minimize(self.t), cons)
        # second stage: keep half the margin, make the scalings well conditioned (small G, D far
        # from singular), which widens the frequency interval on which they hold
        self.cap = cp.Parameter()
        self.s = cp.Variable()
        self.g = cp.Variable()
        cons2 = [0.5 * (L + L.T) << self.cap * np.eye(m), Dr >> self.s * np.eye(m), Dr << np.eye(m),
                 Gr << self.g * np.eye(m), Gr >> -self.g * np.eye(m), self.s >= D_MIN]
        self.prob2 = cp.Problem(cp.Minimize(self.g - 10.0 * self.s), cons2)

    def solve(self, M: np.ndarray, beta: float, ftol: float | None = None
              ) -> tuple[np.ndarray, np.ndarray, float] | None:
        """The second stage's scalings, or the first stage's when the second is not better re-checked.

        ``ftol`` is ignored: the interior-point solve runs to its own tolerances.
        """
        Mh = M.conj().T
        self.gmax.value = G_MAX * max(1.0, float(np.linalg.norm(M, 2)))
        cols = []
        for E in self.dbasis:
            cols.append(real_embedding(Mh @ E @ M - beta ** 2 * E).reshape(-1, order="F"))
        for E in self.basis:
            cols.append(real_embedding(1j * (E @ M - Mh @ E)).reshape(-1, order="F"))
        sc = max(1.0, float(np.linalg.norm(M, 2))) ** 2
        self.F.value = np.array(cols).T / sc
        try:
            with warnings.catch_warnings():  # "may be inaccurate": the result is re-checked anyway
                warnings.simplefilter("ignore")
                self.prob.solve(solver=cp.CLARABEL)
        except BaseException as exc:  # a Rust panic of Clarabel is a BaseException
            if not is_solver_failure(exc):
                raise
            return None
        if self.prob.status not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self.x.value is None:
            return None
        x = x1 = np.asarray(self.x.value)
        if self.t.value is None:
            return None
        t1 = float(self.t.value)
        if t1 < 0:
            self.cap.value = 0.5 * t1
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    self.prob2.solve(solver=cp.CLARABEL)
                if self.prob2.status in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) and self.x.value is not None:
                    x = np.asarray(self.x.value)
            except BaseException as exc:
                if not is_solver_failure(exc):
                    raise
        def mats(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            Dm = sum(v[k] * E for k, E in enumerate(self.dbasis))
            Gm = sum((v[self.K + k] * E for k, E in enumerate(self.basis)), np.zeros_like(self.dbasis[0]))
            return np.asarray(Dm), np.asarray(Gm)

        Dm, Gm = mats(x)
        if x is not x1:  # keep the second stage only if its recomputed margin is negative
            lam2 = float(np.linalg.eigvalsh(phi(M, 0.5 * (Dm + Dm.conj().T), 0.5 * (Gm + Gm.conj().T), beta)).max())
            if not lam2 < 0.0:
                Dm, Gm = mats(x1)
        return Dm, Gm, t1


@lru_cache(maxsize=16)
def _problem(blocks: tuple[tuple[int, ...], ...], q: int, full: tuple[tuple[int, ...], ...] = (),
             crep: tuple[tuple[int, ...], ...] = ()) -> _Problem | DirectDG | DiagonalDG:
    if full or crep:  # the enclosure LFTs (many channels): no SDP per frequency, see .dgsolve
        from .dgsolve import DiagonalDG

        return DiagonalDG(blocks, q, full, crep)
    return _Problem(blocks, q, full)


def _osborne(M: np.ndarray, iters: int = 30, spread: float = 1e6) -> np.ndarray:
    """Diagonal ``S`` balancing the off-diagonal row and column sums of ``|S M S^-1|`` (Osborne 1960).

    Sums are floored at ``1e-9`` of the largest entry (a zero row, as when a parameter's signal
    vanishes at low frequency, would otherwise drive ``S`` to overflow) and ``S`` kept within a
    ``spread`` of its largest value.
    """
    A = np.abs(M).astype(float)
    np.fill_diagonal(A, 0.0)
    S = np.ones(A.shape[0])
    top = float(A.max(initial=0.0))
    if top == 0.0:
        return S
    for _ in range(iters):
        At = S[:, None] * A / S[None, :]
        floor = 1e-9 * float(At.max())
        f = np.sqrt(np.maximum(At.sum(axis=0), floor) / np.maximum(At.sum(axis=1), floor))
        S = S * f
        S = np.clip(S / S.max(), 1.0 / spread, 1.0)
        if np.all(np.abs(f - 1.0) < 1e-3):
            break
    return S


def dg_scaling(M: np.ndarray, blocks: tuple[tuple[int, ...], ...], beta: float, balance: bool = True,
               full: tuple[tuple[int, ...], ...] = (), ftol: float | None = None,
               crep: tuple[tuple[int, ...], ...] = ()) -> tuple[np.ndarray, np.ndarray, float] | None:
    """The scalings ``(D, G)`` minimizing ``t`` in ``Phi <= t I`` at one frequency, re-checked.

    ``ftol``: the stopping tolerance of :class:`~.dgsolve.DiagonalDG`'s local minimization
    (default its own; the SDP ignores it).

    ``M`` is first balanced by a diagonal similarity ``S M S^-1`` (it commutes with ``Delta``;
    ``D = S D~ S``, ``G = S G~ S`` and ``Phi = S Phi~ S`` map the solution back, a congruence)
    and the LMI is divided by ``max(1, ||M||)^2``, so that a frequency where ``||M||`` is in the
    hundreds (real mu small only through ``G``) is not lost to the solver's scaling.

    Returns ``(D, G, lam)`` with ``lam`` the largest eigenvalue of ``Phi~`` recomputed from the
    returned numbers (``lam < 0``: ``mu(M) < beta`` proved at this frequency), or None when the
    solver fails or the returned ``D`` is not positive definite.
    """
    q = M.shape[0]
    S = tie_full(_osborne(M), full) if balance else np.ones(q)
    Mt = (S[:, None] * M) / S[None, :]
    res = _problem(blocks, q, full, crep).solve(Mt, beta, ftol)
    if res is None:
        return None
    Dt, Gt, _t = res
    Dt = 0.5 * (Dt + Dt.conj().T)
    Gt = 0.5 * (Gt + Gt.conj().T)
    if float(np.linalg.eigvalsh(Dt).min()) <= 64.0 * q * _U * float(np.linalg.norm(Dt, 2)):  # D > 0 with a margin
        return None
    # the sign of Phi is that of Phi~ = S^-1 Phi S^-1 (a congruence): checked where it is well scaled
    lam = float(np.linalg.eigvalsh(phi(Mt, Dt, Gt, beta)).max())
    return S[:, None] * Dt * S[None, :], S[:, None] * Gt * S[None, :], lam


def hamiltonian(sys: LFTData, Dm: np.ndarray, Gm: np.ndarray, beta: float, eps: float) -> np.ndarray | None:
    """The Hamiltonian matrix whose imaginary eigenvalues ``j w`` contain every ``w`` with ``det(Phi(w) + eps I) = 0``.

    With ``N = [D; I]``, ``Cn = [C; 0]``, ``Pi = [[D_s, -jG], [jG, -beta^2 D_s + eps I]]``,
    ``R = N* Pi N``, ``S = N* Pi Cn``, ``Q = Cn* Pi Cn``: ``Phi(jw) u = 0`` with
    ``x = (jwI - A)^-1 B u`` and ``lam = (-jwI - A*)^-1 Cn* Pi (Cn x + N u)`` gives
    ``u = -R^-1 (S x + B* lam)`` and ``jw [x; lam] = H [x; lam]`` with
    ``H = [[A - B R^-1 S, -B R^-1 B*], [-Q + S* R^-1 S, -A* + S* R^-1 B*]]``.
    None if ``R`` is singular.
    """
    q = sys.q
    Dm_ = sys.D
    # the Hermitian parts of the scalings (``phi``'s Phi is that of them), as in _crossings_arb
    Dm = 0.5 * (Dm + Dm.conj().T)
    Gm = 0.5 * (Gm + Gm.conj().T)
    Y = -beta ** 2 * Dm + eps * np.eye(q)
    Dh = Dm_.conj().T
    R = Dh @ Dm @ Dm_ - 1j * Dh @ Gm + 1j * Gm @ Dm_ + Y
    R = 0.5 * (R + R.conj().T)
    S = (Dh @ Dm + 1j * Gm) @ sys.C
    Qm = sys.C.T @ Dm @ sys.C
    try:
        Ri = np.linalg.inv(R)
    except np.linalg.LinAlgError:
        return None
    if not np.all(np.isfinite(Ri)) or np.linalg.cond(R) > _R_COND_MAX:
        return None
    A, B = sys.A, sys.B
    Bh = B.T
    top = np.hstack([A - B @ Ri @ S, -B @ Ri @ Bh])
    bot = np.hstack([-Qm + S.conj().T @ Ri @ S, -A.T + S.conj().T @ Ri @ Bh])
    return np.vstack([top, bot])


def _acb(X: np.ndarray, radius: np.ndarray | None = None) -> flint.acb_mat:
    """The float (or complex) matrix ``X`` as an exact Arb ball matrix (binary numbers: no rounding).

    ``radius``: an entrywise real radius of the balls (``X`` real), rounded up by Arb.
    """
    import flint

    if radius is not None:
        Xr, R = np.asarray(X, dtype=float), np.asarray(radius, dtype=float)
        return flint.acb_mat([[flint.acb(flint.arb(float(x), float(r)), 0) for x, r in zip(xrow, rrow, strict=True)]
                              for xrow, rrow in zip(Xr, R, strict=True)])
    Z = np.asarray(X, dtype=complex)
    return flint.acb_mat([[flint.acb(float(z.real), float(z.imag)) for z in row] for row in Z])


def _up(x: flint.arb) -> float:
    """An upper bound of ``|x|`` as a float (rounded up)."""
    return math.nextafter(float(x.abs_upper()), math.inf)


def _balls(H: flint.acb_mat, tol: float = 1e-8) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
    """Arb's enclosure of the eigenvalues of a ball matrix: midpoints and radii of the real and
    imaginary parts (rounded up, with ``1e-12`` relative for the midpoints' rounding to floats), or
    None when they are not isolated or a ball is not small (``tol``) against its eigenvalue."""
    try:
        ev = H.eig(multiple=True)
    except ValueError:
        return None
    mid = np.empty(len(ev), dtype=complex)
    r_re, r_im = np.empty(len(ev)), np.empty(len(ev))
    for i, e in enumerate(ev):
        mag = _up(abs(e))
        a, b = _up(e.real.rad()), _up(e.imag.rad())
        if not (math.isfinite(mag) and max(a, b) <= tol * max(1.0, mag)):
            return None
        slack = 1e-12 * max(1.0, mag)
        mid[i] = complex(float(e.real.mid()), float(e.imag.mid()))
        r_re[i], r_im[i] = a + slack, b + slack
    return mid, r_re, r_im


def eigenvalue_balls(X: np.ndarray, prec: int = 106, max_prec: int = 424, radius: np.ndarray | None = None,
                     tol: float = 1e-8) -> tuple[np.ndarray, np.ndarray] | None:
    """Verified enclosures of the eigenvalues of the float matrix ``X``: centres and radii.

    Every eigenvalue of ``X`` (with multiplicity) lies in a disc ``|lambda - c_i| <= r_i``
    (Arb's ``acb_mat_eig_multiple`` on the exact binary entries, at ``prec`` bits doubled up to
    ``max_prec`` until every ball is small against its eigenvalue).  None if not resolved.
    ``radius``: an entrywise radius (real, ``>= 0``); the discs then hold the eigenvalues of
    every real matrix ``Y`` with ``|Y - X| <= radius`` (Arb's balls: the result encloses that of
    every point of the input balls).  ``tol``: the largest ball radius accepted, relative to
    ``max(1, |lambda|)`` (Arb's enclosure of a ball matrix is much wider than its radius).
    """
    import flint

    with flint.ctx.workprec(prec):
        out = _balls(_acb(X, radius), tol)
    if out is None:
        return None if prec >= max_prec else eigenvalue_balls(X, 2 * prec, max_prec, radius, tol)
    mid, a, b = out
    return mid, np.hypot(a, b) * (1.0 + 1e-15)


def _crossings_arb(A: np.ndarray, B: np.ndarray, C: np.ndarray, D: np.ndarray, Dm: np.ndarray, Gm: np.ndarray,
                   beta: float, eps: float, prec: int = 106, max_prec: int = 424
                   ) -> tuple[np.ndarray, np.ndarray] | None:
    """Crossing frequencies ``w >= 0`` of the imaginary axis by the Hamiltonian's eigenvalues, verified.

    The data ``A ... Gm`` are exact binary numbers; the Hermitian parts of ``Dm`` and ``Gm`` (of
    which :func:`phi` is the ``Phi``), ``beta^2``, ``R``, ``R^-1`` (proved invertible or
    refused) and the four blocks of the Hamiltonian of :func:`hamiltonian` are formed in complex
    ball arithmetic at ``prec`` bits (python-flint's ``acb_mat``), so the ball matrix contains the
    exact Hamiltonian of the data, and ``acb_mat.eig(multiple=True)`` (Arb,
    ``acb_mat_eig_multiple``: a certified refinement with Rump's bound for clusters, overlapping
    balls counted with multiplicity) returns balls that provably contain all its eigenvalues.
    An eigenvalue whose ball meets the imaginary axis (or lies within ``_EIG_IMAG_TOL`` of it)
    is a possible crossing at ``|Im|`` give or take the ball's radius (the caller rounds the
    interval ends outward).  When the eigenvalues cannot be isolated,
    ``R`` is not proved invertible, or a ball is not small against its eigenvalue (``1e-8``
    relative), the precision is doubled up to ``max_prec`` bits; None if it is still not
    resolved: no interval, never a guess.

    History: until 2026-12-25 the crossings came from the double-precision eigenvalues with
    first-order error bounds ``4 n kappa u ||H||_F``, and from an mpmath Hamiltonian with the
    same bounds at 32-128 digits where those were large (a near-defective cluster near ``w =
    0`` moved by 0.03 rad/s in double precision).  Both were estimates; this enclosure is a
    proof, took no measurable time more on the envelope proof (k = 1/4: 21.2 s against 23.1 s)
    and 4 ms instead of 0.2-0.3 s where mpmath was needed (the two-cart peer 24.6 s -> 1.2 s).

    Returns
    -------
    (ndarray, ndarray) or None
        Centres ``|Im lambda|`` and radii.
    """
    import flint

    q, n = D.shape[0], A.shape[0]
    with flint.ctx.workprec(prec):
        Am, Bm, Cm, Dd, Ds, G = _acb(A), _acb(B), _acb(C), _acb(D), _acb(Dm), _acb(Gm)
        # the Hermitian parts of D and G, in balls: Phi (``phi``) is that of them, and a scaling
        # returned through a non-power-of-two balancing is Hermitian only to rounding (review)
        half = flint.acb(0.5)
        Ds = half * (Ds + Ds.conjugate().transpose())
        G = half * (G + G.conjugate().transpose())
        Dh = Dd.conjugate().transpose()
        j = flint.acb(0, 1)
        b2 = flint.acb(beta) * flint.acb(beta)  # beta^2 in balls, not rounded in floats
        R = Dh * Ds * Dd - j * (Dh * G) + j * (G * Dd) - b2 * Ds + flint.acb(eps) * flint.acb_mat(q, q, 1)
        S = (Dh * Ds + j * G) * Cm
        Q = Cm.transpose() * Ds * Cm
        Bt, Sh = Bm.transpose(), S.conjugate().transpose()
        try:
            Ri = R.inv()
        except ZeroDivisionError:
            return None if prec >= max_prec else _crossings_arb(A, B, C, D, Dm, Gm, beta, eps, 2 * prec, max_prec)
        blocks = (Am - Bm * Ri * S, -(Bm * Ri * Bt), -Q + Sh * Ri * S, -Am.transpose() + Sh * Ri * Bt)
        H = flint.acb_mat(2 * n, 2 * n)
        for k, T in enumerate(blocks):
            r0, c0 = (k // 2) * n, (k % 2) * n
            for i in range(n):
                for jj in range(n):
                    H[r0 + i, c0 + jj] = T[i, jj]
        balls = _balls(H)
    if balls is None:
        return None if prec >= max_prec else _crossings_arb(A, B, C, D, Dm, Gm, beta, eps, 2 * prec, max_prec)
    mid, r_re, r_im = balls
    mag = np.abs(mid)
    on = np.abs(mid.real) <= r_re + _EIG_IMAG_TOL * np.maximum(1.0, mag)
    cen, rad = np.abs(mid.imag[on]), r_im[on]
    return np.array(cen, dtype=float), np.array(rad, dtype=float)


def phi_margin(M: np.ndarray, Dm: np.ndarray, Gm: np.ndarray, beta: float, err_m: float = 0.0) -> float:
    """Rounding margin ``gamma`` of ``max eig Phi < 0``: accepted only if ``max eig Phi <= -gamma``.

    ``gamma = 64 q u (||M||^2 ||D|| + 2 ||G|| ||M|| + beta^2 ||D||)`` (the rounding of the products
    and of the eigenvalue), plus ``(2 ||M|| ||D|| + 2 ||G||) err_m`` for an error ``err_m`` of ``M``
    itself (from the solve of ``(jwI - A) X = B``: about ``cond(jwI - A) u ||M||``).
    """
    q = M.shape[0]
    nm, nd, ng = (float(np.linalg.norm(X, 2)) for X in (M, Dm, Gm))
    return 64.0 * q * _U * (nm * nm * nd + 2.0 * ng * nm + beta * beta * nd) + (2.0 * nm * nd + 2.0 * ng) * err_m


def m_error(sys: LFTData, w: float, M: np.ndarray) -> float:
    """Error estimate of ``M(jw)`` from its solve: ``4 n cond(jwI - A) u ||M||`` (0 at ``w = inf``)."""
    if math.isinf(w) or sys.A.shape[0] == 0:
        return 0.0
    K = 1j * w * np.eye(sys.A.shape[0]) - sys.A
    return 4.0 * sys.A.shape[0] * float(np.linalg.cond(K)) * _U * float(np.linalg.norm(M, 2))


@dataclass(frozen=True)
class MuInterval:
    """A frequency interval on which one scaling proves ``mu < beta``.

    Attributes
    ----------
    lo, hi : float
        The closed interval (``hi`` may be ``inf``) on which the certificate proves ``Phi < 0``.
    w0 : float
        The frequency at which ``(D, G)`` was computed.
    lam : float
        Largest eigenvalue of ``Phi(w0)`` (negative).
    certificate : KYPCertificate or BallCover or None
        The re-checked generalized KYP certificate of the interval (:mod:`.kyp`; ``certify=True``),
        or its cover by resolvent-perturbation balls (a finite interval where the LMI failed),
        for the realization of :func:`_interval_at` (the given one with a power-of-two channel
        scaling, or the given one).
    """

    lo: float
    hi: float
    w0: float
    lam: float
    certificate: KYPCertificate | BallCover | None = None


@dataclass(frozen=True)
class MuSweep:
    """Outcome of :func:`prove_mu_below`.

    Attributes
    ----------
    proved : bool
        ``mu(M(jw)) < beta`` for every ``w`` in ``[0, inf]`` (with nominal stability, a proof that
        every member of the box ``|delta| <= 1 / beta`` is stable).
    intervals : tuple of MuInterval
    failed_at : float or None
        A frequency where no scaling was found (``lam >= 0`` or a solver failure).
    reason : str
    solves : int
    """

    proved: bool
    intervals: tuple[MuInterval, ...]
    failed_at: float | None
    reason: str
    solves: int


def _structured(X: np.ndarray, blocks: tuple[tuple[int, ...], ...]) -> bool:
    """``X`` is exactly zero outside the diagonal blocks of the parameters (it commutes with ``Delta``)."""
    mask = np.zeros(X.shape, dtype=bool)
    for b in blocks:
        mask[np.ix_(list(b), list(b))] = True
    return bool(np.all(X[~mask] == 0))


def _certified(sys: LFTData, Dm: np.ndarray, Gm: np.ndarray, beta: float, w0: float, lo: float, hi: float,
               tries: int = 4) -> KYPCertificate | BallCover | None:
    """A re-checked GKYP certificate (:func:`.kyp.gkyp_certificate`) of ``Phi < 0`` on ``[lo, hi]``, or on less.

    The Hamiltonian's interval is a proposal: when its certificate fails (solver, LMI or re-check),
    a finite interval is tried by resolvent-perturbation balls (:func:`.kyp.ball_cover`: the GKYP
    LMI is ill-conditioned on intervals far below a stiff loop's fast poles), then the end away
    from the covered side is pulled towards ``w0`` (halving the logarithmic distance; for
    ``w0 = inf`` the lower end is raised), up to ``tries`` times.  None if nothing is certified.
    """
    for _ in range(tries):
        cert: KYPCertificate | BallCover | None = gkyp_certificate(sys.A, sys.B, sys.C, sys.D, Dm, Gm, beta, lo, hi)
        if cert is None and math.isfinite(hi):
            cert = ball_cover(sys.A, sys.B, sys.C, sys.D, Dm, Gm, beta, lo, hi)
        if cert is not None:
            return cert
        if math.isinf(w0):
            lo = max(2.0 * lo, 1.0) if lo < 1.0 else lo * 4.0
        elif math.isinf(hi):
            hi = 16.0 * max(w0, lo, 1.0)
        else:
            hi = math.sqrt(max(w0, lo, 1e-300) * hi) if max(w0, lo) > 0 else 0.5 * hi
            if hi <= max(w0, lo):
                return None
    return None


def _unit_scaled(sys: LFTData, Dm: np.ndarray, Gm: np.ndarray, eps: float
                 ) -> tuple[LFTData, np.ndarray, np.ndarray, float]:
    """The Hamiltonian's data with diagonal scalings brought near ``D = I`` by an exact congruence.

    Without feedthrough the Hamiltonian's ``R = -beta^2 D + eps I`` has the condition number of
    ``D`` (up to ``1e7`` for :class:`~.dgsolve.DiagonalDG`), which sent the enclosure LFTs of
    :mod:`.envelope_mu` to the mpmath Hamiltonian (three quarters of a cell's time).  For diagonal
    ``D, G`` and ``T = 2^round(log2 sqrt(D))`` (powers of two, constant on a full block since ``D``
    is: it commutes with ``Delta``), ``M' = T M T^-1`` (``B' = B T^-1``, ``C' = T C``, exact) with
    ``D' = T^-1 D T^-1``, ``G' = T^-1 G T^-1`` gives ``Phi(M, D, G) = T Phi(M', D', G') T``, a
    congruence: ``Phi' < -eps' I`` on an interval proves ``Phi < 0`` there (Fan, Tits & Doyle 1991
    scalings are defined up to this congruence).  ``eps' = eps / max(T)^2``: ``Phi(w0) <= -2 eps I``
    gives ``Phi'(w0) <= -2 eps T^-2 <= -2 eps' I``.  Other data are returned unchanged.
    """
    off = Dm - np.diag(np.diag(Dm))
    goff = Gm - np.diag(np.diag(Gm))
    d = np.real(np.diag(Dm))
    if np.any(sys.D != 0) or np.any(off != 0) or np.any(goff != 0) or np.any(d <= 0) or np.any(np.diag(Dm).imag != 0):
        return sys, Dm, Gm, eps
    T = np.exp2(np.round(0.5 * np.log2(d)))
    T = tie_full(T, sys.full)
    if np.all(T == 1.0):
        return sys, Dm, Gm, eps
    s2 = replace(sys, B=sys.B / T[None, :], C=T[:, None] * sys.C)
    D2 = Dm / (T[:, None] * T[None, :])
    G2 = Gm / (T[:, None] * T[None, :])
    return s2, D2, G2, eps / float(np.max(T) ** 2)


def _interval_at(sys0: LFTData, w0: float, beta: float, blocks: tuple[tuple[int, ...], ...],
                 certify: bool = False) -> tuple[MuInterval | None, str]:
    """The interval of the D-G scaling computed at ``w0`` (None and the reason when there is none).

    With ``certify``, the channel balancing of ``M(j w0)`` is tried with its alternative (none):
    at ``w0 = 0`` first (the balancing of ``M(0)``, a channel vanishing there, leaves intervals
    too tiny to certify), at ``w0 = inf`` as a fallback; one solve each, at the ends only.
    """
    if not certify:
        return _interval_once(sys0, w0, beta, blocks, False, True)
    order = (False, True) if w0 == 0.0 else (True, False) if math.isinf(w0) else (True,)
    iv, why = None, ""
    for bal in order:
        iv, why = _interval_once(sys0, w0, beta, blocks, True, bal)
        if iv is not None:
            break
    return iv, why


def _interval_once(sys0: LFTData, w0: float, beta: float, blocks: tuple[tuple[int, ...], ...],
                   certify: bool, balance: bool) -> tuple[MuInterval | None, str]:
    # a constant channel scaling S balancing M(j w0) (commutes with Delta), rounded to powers of
    # two so that S M(s) S^-1, on which every step below works, is exactly the same M
    S = _osborne(frequency_response(sys0, w0)) if balance else np.ones(sys0.q)
    S = tie_full(np.exp2(np.round(np.log2(S))), sys0.full)  # constant on a full block (commutes with Delta)
    sys = replace(sys0, B=sys0.B / S[None, :], C=S[:, None] * sys0.C, D=S[:, None] * sys0.D / S[None, :])
    M = frequency_response(sys, w0)
    sc = dg_scaling(M, blocks, beta, balance=False, full=sys0.full, ftol=SWEEP_FTOL, crep=sys0.crep)
    if sc is None:
        return None, "solver failure"
    Dm, Gm, lam = sc
    gamma = phi_margin(M, Dm, Gm, beta, m_error(sys, w0, M))
    if lam >= -gamma:
        return None, f"no D-G scaling at w = {w0:.6g} rad/s (max eig {lam:.3g}, rounding margin {gamma:.2g})"
    eps = -0.5 * lam
    hsys, hD, hG, heps = (sys, Dm, Gm, eps) if certify else _unit_scaled(sys, Dm, Gm, eps)
    # the crossings of the Hamiltonian by a verified enclosure (Arb balls, :func:`_crossings_arb`)
    cr = _crossings_arb(hsys.A, hsys.B, hsys.C, hsys.D, hD, hG, beta, heps)
    if cr is None:
        return None, f"Hamiltonian eigenvalues not resolved at w0 = {w0:.6g} rad/s (not isolated at 424 bits)"
    c, r = cr
    # the proposed interval's ends rounded outward: a crossing is anywhere in [c - r, c + r]
    if math.isinf(w0):
        lo, hi = (float((c + r).max()) if c.size else 0.0), math.inf
    else:
        if np.any((c - r <= w0) & (w0 <= c + r)):
            return None, f"a possible crossing within its error bound of w0 = {w0:.6g} rad/s"
        below, above = (c + r)[c + r < w0], (c - r)[c - r > w0]
        lo = float(below.max()) if below.size else 0.0
        hi = float(above.min()) if above.size else math.inf
    # samples of Phi < 0 inside the interval: a diagnostic (they can reject, never accept)
    fin_hi = hi if math.isfinite(hi) else max(10.0 * max(lo, w0 if math.isfinite(w0) else 0.0, 1.0), 1e6)
    a, b = max(lo, 1e-9 * max(fin_hi, 1.0)), fin_hi
    pts = list(np.geomspace(a, b, 9)[1:-1]) if b > a else []
    if lo == 0.0:
        pts.append(0.0)
    if math.isinf(hi):
        pts.append(math.inf)
    for p in pts:
        Mp = frequency_response(sys, p)
        if float(np.linalg.eigvalsh(phi(Mp, Dm, Gm, beta)).max()) >= -phi_margin(Mp, Dm, Gm, beta):
            return None, f"re-check failed at w = {p:.6g} rad/s"
    if not certify:
        return MuInterval(lo, hi, w0, lam), ""
    # certify: the interval is only a proposal; the proof is a generalized KYP certificate on it
    # (or on a shrunk part), re-checked with rounding-error bounds from its returned numbers.  It
    # is posed on the channel-scaled realization, else on the realization as given with the
    # scalings S Dm S, S Gm S (S powers of two: exact; Phi of the two differ by the congruence
    # by S), since the channel scaling that balances M(j w0) can be far from balanced elsewhere
    if not (_structured(Dm, blocks + sys0.full + sys0.crep) and _structured(Gm, blocks)):
        return None, "scalings not block diagonal over the parameters"  # by construction: never
    cert = _certified(sys, Dm, Gm, beta, w0, lo, hi)
    if cert is None and not np.all(S == 1.0):
        cert = _certified(sys0, S[:, None] * Dm * S[None, :], S[:, None] * Gm * S[None, :], beta, w0, lo, hi)
    if cert is None:
        return None, f"no re-checked GKYP certificate on [{lo:.6g}, {hi:.6g}] rad/s (w0 = {w0:.6g})"
    return MuInterval(cert.lo, cert.hi, w0, lam, cert), ""


def prove_mu_below(sys: LFTData, beta: float = 1.0, *, max_solves: int = 300,
                   deadline: float | None = None, certify: bool = False, w_min: float = 0.0) -> MuSweep:
    """Prove ``mu(M(jw)) < beta`` on all of ``[w_min, inf]`` by intervals of fixed D-G scalings.

    The ends first (``w = w_min``, default 0, and ``w = inf``), then, from the lowest uncovered frequency up, a
    scaling computed at that frequency covers the interval of :func:`hamiltonian` around it.
    The nominal stability of ``sys.A`` is *not* checked here (see :mod:`.robstab`).  Past
    ``deadline`` (a ``time.monotonic()`` value) the sweep stops, not proved.

    ``certify=True``: every interval must carry a generalized KYP certificate re-checked with
    rigorous rounding-error bounds (:mod:`.kyp`); the Hamiltonian's interval is then only a
    proposal, and an interval without a passed certificate ends the sweep, not proved.  Without
    it the intervals rest on the verified enclosure of the Hamiltonian's eigenvalues and on ``Phi(w0)``
    in floating point with rounding margins.
    """
    blocks = sys.blocks
    ints: list[MuInterval] = []
    solves = 0
    top = math.inf
    if not (w_min >= 0.0 and math.isfinite(w_min)):
        raise ValueError(f"w_min must be finite and >= 0, not {w_min!r}")
    for w0 in (math.inf, float(w_min)):
        iv, why = _interval_at(sys, w0, beta, blocks, certify)
        solves += 1
        if iv is None:
            return MuSweep(False, tuple(ints), w0, why, solves)
        ints.append(iv)
        if math.isinf(w0):
            top = iv.lo
    reach = ints[-1].hi  # covered [w_min, reach) and (top, inf]
    step = 0.0  # relative look-ahead: the next scaling is computed a little above the covered end
    while reach <= top:
        if solves >= max_solves:
            return MuSweep(False, tuple(ints), reach, f"more than {max_solves} frequency intervals", solves)
        if deadline is not None and time.monotonic() > deadline:
            return MuSweep(False, tuple(ints), reach, "out of time", solves)
        w0 = reach * (1.0 + step)
        if w0 > top:
            w0 = reach
        iv, why = _interval_at(sys, w0, beta, blocks, certify)
        solves += 1
        if iv is not None and iv.lo < reach < iv.hi:
            ints.append(iv)
            step = min(0.5 * (iv.hi / w0 - 1.0), 1.0) if math.isfinite(iv.hi) else 0.0
            reach = iv.hi
            continue
        if step == 0.0:
            if iv is None:
                return MuSweep(False, tuple(ints), reach, why, solves)
            return MuSweep(False, tuple(ints), reach, f"no interval around w = {reach:.6g} rad/s", solves)
        step = 0.0  # the look-ahead missed the covered end: solve at the end itself
    return MuSweep(True, tuple(ints), None, "", solves)


def mu_upper(sys: LFTData, w: float, *, lo: float = 0.0, hi: float | None = None, rtol: float = 1e-3) -> float:
    """The D-G upper bound of ``mu(M(jw))`` at one frequency (bisection on ``beta``)."""
    M = frequency_response(sys, w)
    S = tie_full(_osborne(M), sys.full)
    hi = hi if hi is not None else max(float(np.linalg.norm((S[:, None] * M) / S[None, :], 2)) * 1.01, 1e-9)
    for _ in range(60):
        if hi - lo <= rtol * hi:
            break
        mid = 0.5 * (lo + hi)
        sc = dg_scaling(M, sys.blocks, mid, full=sys.full, crep=sys.crep)
        if sc is not None and sc[2] < 0:
            hi = mid
        else:
            lo = mid
    return hi


def structure(channels: Sequence[str]) -> tuple[tuple[str, ...], tuple[tuple[int, ...], ...]]:
    """Parameter names in order and the channel indices of each."""
    names = tuple(dict.fromkeys(channels))
    return names, tuple(tuple(i for i, c in enumerate(channels) if c == n) for n in names)
