"""The per-frequency D-G LMI of :mod:`.realmu`, posed to Clarabel directly (for large mixed structures).

The same two-stage problem as ``realmu._Problem`` (minimize ``t`` in ``Phi(D, G) <= t I`` with
``D_MIN I <= D <= I``, ``|G| <= gmax``; then, keeping half the margin, the best-conditioned
scalings), written as Clarabel's conic standard form ``A x + s = b``, ``s`` in PSD triangle
cones (Goulart & Chen, *Clarabel: an interior-point solver for conic programs with quadratic
objectives*, 2024).  Why a second copy: with the enclosure LFTs of :mod:`.envelope_mu` (30 and more
channels, a complex full block) cvxpy's parameter canonicalization of the ``(2q)^2 x K`` data
took seconds per frequency, against tens of milliseconds for the solve itself; the direct form
removes that.  Both return scalings that :func:`~.realmu.dg_scaling` re-checks from the returned
numbers (``D > 0``, the largest eigenvalue of ``Phi``), so a wrong answer of either can only
withhold a proof.  ``tests/test_envelope_mu.py`` ties the two: same sign of the optimum ``t`` on
random data.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp

from .solver import is_solver_failure

__all__ = ["DirectDG"]

#: SciPy's default relative tolerance of L-BFGS-B (``factr = 1e7``): :class:`DiagonalDG`'s default.
FTOL = 2.220446049250313e-09


def _svec_index(m: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Upper triangle, column by column, with ``sqrt 2`` on the off-diagonal (Clarabel's PSD triangle)."""
    iu, ju = [], []
    for j in range(m):
        for i in range(j + 1):
            iu.append(i)
            ju.append(j)
    ii, jj = np.array(iu), np.array(ju)
    w = np.where(ii == jj, 1.0, math.sqrt(2.0))
    return ii, jj, w


class DirectDG:
    """The D-G LMI of one structure (real repeated blocks, complex full blocks) for Clarabel.

    Parameters
    ----------
    blocks, q, full
        As :class:`~.realmu.LFTData`.
    """

    def __init__(self, blocks: tuple[tuple[int, ...], ...], q: int, full: tuple[tuple[int, ...], ...] = ()) -> None:
        from .realmu import D_MIN, G_MAX, dg_basis, full_block_basis, real_embedding

        self.basis = dg_basis(blocks, q)
        self.dbasis = self.basis + full_block_basis(full, q)
        self.Kd, self.Kg = len(self.dbasis), len(self.basis)
        self.m = 2 * q
        self._real = real_embedding
        self.d_min, self.g_max = D_MIN, G_MAX
        ii, jj, w = _svec_index(self.m)
        self.ii, self.jj, self.w = ii, jj, w
        self.eye = self.svec(np.eye(self.m))
        self.Ed = np.array([self.svec(real_embedding(E)) for E in self.dbasis]).T  # (ntri, Kd)
        self.Eg = (np.array([self.svec(real_embedding(E)) for E in self.basis]).T if self.basis
                   else np.zeros((len(ii), 0)))

    def svec(self, X: np.ndarray) -> np.ndarray:
        """Clarabel's vectorization of a symmetric matrix."""
        return X[self.ii, self.jj] * self.w

    def _solve(self, P: sp.csc_matrix, c: np.ndarray, A: np.ndarray, b: np.ndarray, cones: list
               ) -> np.ndarray | None:
        import clarabel

        st = clarabel.DefaultSettings()
        st.verbose = False
        # the chordal decomposition failed (NumericalError at the first iteration) on the nearly
        # diagonal Phi of a small remainder block; the dense cones solve
        st.chordal_decomposition_enable = False
        try:
            solver = clarabel.DefaultSolver(P, c, sp.csc_matrix(A), b, cones, st)
            sol = solver.solve()
        except BaseException as exc:  # a Rust panic of Clarabel is a BaseException
            if not is_solver_failure(exc):
                raise
            return None
        if str(sol.status) not in ("Solved", "AlmostSolved"):
            return None
        x = np.asarray(sol.x, dtype=float)
        return x if np.all(np.isfinite(x)) else None

    def solve(self, M: np.ndarray, beta: float, ftol: float | None = None
              ) -> tuple[np.ndarray, np.ndarray, float] | None:
        """``(D, G, t)`` as ``realmu._Problem.solve`` (second stage kept only if re-checked better).

        ``ftol`` is ignored (an interior-point solve).
        """
        import clarabel

        from .realmu import phi

        Mh = M.conj().T
        nm = max(1.0, float(np.linalg.norm(M, 2)))
        sc = nm ** 2
        gmax = self.g_max * nm
        Fd = np.array([self.svec(self._real(Mh @ E @ M - beta ** 2 * E)) for E in self.dbasis]).T / sc
        Fg = (np.array([self.svec(self._real(1j * (E @ M - Mh @ E))) for E in self.basis]).T / sc if self.basis
              else np.zeros((len(self.ii), 0)))
        nt = len(self.ii)
        Kd, Kg, m = self.Kd, self.Kg, self.m
        Z = np.zeros
        psd = clarabel.PSDTriangleConeT(m)
        # stage 1: x = [d, g, t]
        rows = [np.hstack([Fd, Fg, -self.eye[:, None]]),                       # t I - Phi >= 0
                np.hstack([-self.Ed, Z((nt, Kg)), Z((nt, 1))]),                # D - d_min I >= 0
                np.hstack([self.Ed, Z((nt, Kg)), Z((nt, 1))])]                 # I - D >= 0
        bs = [Z(nt), -self.d_min * self.eye, self.eye]
        cones = [psd, psd, psd]
        if Kg:
            rows += [np.hstack([Z((nt, Kd)), self.Eg, Z((nt, 1))]), np.hstack([Z((nt, Kd)), -self.Eg, Z((nt, 1))])]
            bs += [gmax * self.eye, gmax * self.eye]
            cones += [psd, psd]
        nv = Kd + Kg + 1
        c = np.zeros(nv)
        c[-1] = 1.0
        x1 = self._solve(sp.csc_matrix((nv, nv)), c, np.vstack(rows), np.concatenate(bs), cones)
        if x1 is None:
            return None
        t1 = float(x1[-1])

        def mats(v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            Dm = sum(v[k] * E for k, E in enumerate(self.dbasis))
            Gm = sum((v[Kd + k] * E for k, E in enumerate(self.basis)), np.zeros_like(self.dbasis[0]))
            return np.asarray(Dm), np.asarray(Gm)

        Dm, Gm = mats(x1)
        if t1 < 0:
            # stage 2: x = [d, g, s, gg]; minimize gg - 10 s with Phi <= t1/2 I, s I <= D <= I, |G| <= gg
            cap = 0.5 * t1
            e = self.eye[:, None]
            rows2 = [np.hstack([Fd, Fg, Z((nt, 2))]),
                     np.hstack([-self.Ed, Z((nt, Kg)), e, Z((nt, 1))]),
                     np.hstack([self.Ed, Z((nt, Kg)), Z((nt, 2))])]
            bs2 = [cap * self.eye, Z(nt), self.eye]
            cones2 = [psd, psd, psd]
            if Kg:
                rows2 += [np.hstack([Z((nt, Kd)), self.Eg, Z((nt, 1)), -e]),
                          np.hstack([Z((nt, Kd)), -self.Eg, Z((nt, 1)), -e])]
                bs2 += [Z(nt), Z(nt)]
                cones2 += [psd, psd]
            nv2 = Kd + Kg + 2
            srow = np.zeros((1, nv2))
            srow[0, Kd + Kg] = -1.0
            rows2.append(srow)
            bs2.append(np.array([-self.d_min]))
            cones2.append(clarabel.NonnegativeConeT(1))
            c2 = np.zeros(nv2)
            c2[Kd + Kg] = -10.0
            c2[Kd + Kg + 1] = 1.0 if Kg else 0.0
            if not Kg:  # no G: the gg column is unused; keep it bounded
                rows2.append(np.eye(1, nv2, nv2 - 1))
                bs2.append(np.zeros(1))
                cones2.append(clarabel.ZeroConeT(1))
            x2 = self._solve(sp.csc_matrix((nv2, nv2)), c2, np.vstack(rows2), np.concatenate(bs2), cones2)
            if x2 is not None:
                D2, G2 = mats(x2)
                lam2 = float(np.linalg.eigvalsh(phi(M, 0.5 * (D2 + D2.conj().T), 0.5 * (G2 + G2.conj().T),
                                                    beta)).max())
                if lam2 < 0.0:
                    Dm, Gm = D2, G2
        return Dm, Gm, t1


class ScaledNormD:
    """Scalings ``D`` diagonal, ``G = 0`` by minimizing ``sigma_max(D^1/2 M D^-1/2)`` (no SDP).

    ``G = 0`` and a positive diagonal ``D`` (constant on each complex full block) are feasible
    scalings of the D-G bound for any mixed structure, so ``sigma_max(D^1/2 M D^-1/2) < beta``
    proves ``mu(M) < beta`` (Doyle 1982; the complex-mu upper bound, which covers the real
    parameters as complex ones: conservative where the phase information of a real parameter
    matters, i.e. where the D-G bound's ``G`` would help).  The minimization over ``log d`` is
    convex (Sezginer & Overton 1990) and smooth where the largest singular value is simple: a few
    L-BFGS-B steps from Osborne's balancing, with the gradient ``sigma (|u_k|^2 - |v_k|^2) / 2``.
    The result is re-checked by :func:`~.realmu.dg_scaling` like every scaling; this class only
    proposes it, so a poor minimization can only withhold a proof.
    """

    def __init__(self, blocks: tuple[tuple[int, ...], ...], q: int, full: tuple[tuple[int, ...], ...] = ()) -> None:
        self.q = q
        group = np.arange(q)
        for fb in full:
            group[list(fb)] = fb[0]
        uniq, self.inv = np.unique(group, return_inverse=True)
        self.ng = len(uniq)

    def solve(self, M: np.ndarray, beta: float) -> tuple[np.ndarray, np.ndarray, float] | None:
        """``(D, G = 0, t)`` with ``t = (sigma^2 - beta^2) / max(1, ||M||)^2`` for the scaled ``M``."""
        from scipy.optimize import minimize

        q = self.q
        absM = np.abs(M)
        if not np.all(np.isfinite(absM)):
            return None

        def f(y: np.ndarray) -> tuple[float, np.ndarray]:
            x = y[self.inv]
            e = np.exp(0.5 * x)
            Mt = (e[:, None] * M) / e[None, :]
            U, s, Vh = np.linalg.svd(Mt)
            u, v = U[:, 0], Vh[0].conj()
            gx = 0.5 * s[0] * (np.abs(u) ** 2 - np.abs(v) ** 2)
            g = np.zeros(self.ng)
            np.add.at(g, self.inv, gx)
            return float(s[0]), g

        # start: Osborne-like balancing of |M| on the groups
        y = np.zeros(self.ng)
        for _ in range(20):
            x = y[self.inv]
            e = np.exp(0.5 * x)
            At = (e[:, None] * absM) / e[None, :]
            r = np.zeros(self.ng)
            c = np.zeros(self.ng)
            np.add.at(r, self.inv, At.sum(axis=1))
            np.add.at(c, self.inv, At.sum(axis=0))
            top = max(float(r.max()), float(c.max()), 1e-300)
            step = np.log(np.maximum(c, 1e-9 * top) / np.maximum(r, 1e-9 * top))
            y = np.clip(y + 0.5 * step, -30.0, 30.0)
            if np.max(np.abs(step)) < 1e-3:
                break
        try:
            res = minimize(f, y, jac=True, method="L-BFGS-B", bounds=[(-30.0, 30.0)] * self.ng,
                           options={"maxiter": 60})
            y = np.asarray(res.x) if res.fun <= f(y)[0] else y
        except (ValueError, np.linalg.LinAlgError):
            pass
        x = y[self.inv]
        x = x - x.max()
        x = np.maximum(x, math.log(1e-7))  # D_MIN of realmu: D in [1e-7, 1]
        d = np.exp(x)
        Dm = np.diag(d).astype(complex)
        e = np.exp(0.5 * x)
        s = float(np.linalg.norm((e[:, None] * M) / e[None, :], 2))
        nm = max(1.0, float(np.linalg.norm(M, 2)))
        return Dm, np.zeros((q, q), dtype=complex), (s * s - beta * beta) / (nm * nm)


class DiagonalDG(ScaledNormD):
    """Diagonal ``D`` and ``G`` scalings by a local minimization of the scaled D-G eigenvalue (no SDP).

    With ``S = D^1/2 M D^-1/2`` and ``Gh = D^-1/2 G D^-1/2 = diag(gh)`` (diagonal: it commutes
    with every repeated real scalar; zero on a complex full block),
    ``D^-1/2 Phi D^-1/2 = S* S + j (Gh S - S* Gh) - beta^2 I``, so ``mu(M) < beta`` when
    ``f = lambda_max(S* S + j (Gh S - S* Gh)) < beta^2`` (Fan, Tits & Doyle 1991, with the scalings
    restricted to diagonals: still an upper bound).  ``f`` is minimized over ``log d`` and ``gh``
    by L-BFGS-B from the scaled-norm solution (:class:`ScaledNormD`, ``gh = 0``), with the gradient
    of a simple largest eigenvalue (``v`` its unit eigenvector, ``u = S v``, ``w = gh v``):
    ``df/dgh_k = -2 Im(conj(v_k) u_k)``, ``df/dx_k = Re(|u_k|^2 - conj((S* u)_k) v_k)
    - Im(conj(w_k) u_k - conj((S* w)_k) v_k)``.  A local minimum of a nonsmooth function is no
    optimum, but any scalings it returns are re-checked by :func:`~.realmu.dg_scaling` from the
    numbers; it can only withhold a proof.
    """

    def __init__(self, blocks: tuple[tuple[int, ...], ...], q: int, full: tuple[tuple[int, ...], ...] = (),
                 crep: tuple[tuple[int, ...], ...] = ()) -> None:
        super().__init__(blocks, q, full)
        real = np.zeros(q, dtype=bool)
        for b in blocks:
            real[list(b)] = True
        self.real = np.nonzero(real)[0]
        self.crep = crep

    def objective(self, M: np.ndarray, p: np.ndarray) -> tuple[float, np.ndarray]:
        """``f`` and its gradient at ``p = [log d per group, gh per real channel]``."""
        q = self.q
        x = p[: self.ng][self.inv]
        gh = np.zeros(q)
        gh[self.real] = p[self.ng:]
        e = np.exp(0.5 * x)
        S = (e[:, None] * M) / e[None, :]
        Sh = S.conj().T
        H = Sh @ S + 1j * (gh[:, None] * S - Sh * gh[None, :])
        lam, V = np.linalg.eigh(0.5 * (H + H.conj().T))
        v = V[:, -1]
        u = S @ v
        w = gh * v
        dg = -2.0 * np.imag(v.conj() * u)
        dx = np.real(np.abs(u) ** 2 - (Sh @ u).conj() * v) - np.imag(w.conj() * u - (Sh @ w).conj() * v)
        gx = np.zeros(self.ng)
        np.add.at(gx, self.inv, dx)
        return float(lam[-1]), np.concatenate([gx, dg[self.real]])

    def solve(self, M: np.ndarray, beta: float, ftol: float | None = None
              ) -> tuple[np.ndarray, np.ndarray, float] | None:
        """``(D, G, t)``: ``t = (f - beta^2) / max(1, ||M||)^2`` at the scalings found.

        ``ftol``: L-BFGS-B's relative decrease per iteration below which it stops (default
        :data:`FTOL`; :data:`~.realmu.SWEEP_FTOL` for the frequency sweep).
        """
        from scipy.optimize import minimize

        start = super().solve(M, beta)
        if start is None:
            return None
        q, nr = self.q, len(self.real)
        y0 = np.log(np.real(np.diag(start[0])))
        y0 = np.array([y0[self.inv == g][0] for g in range(self.ng)])
        ridx = self.real

        def f(p: np.ndarray) -> tuple[float, np.ndarray]:
            return self.objective(M, p)

        p0 = np.concatenate([y0, np.zeros(nr)])
        try:
            res = minimize(f, p0, jac=True, method="L-BFGS-B",
                           bounds=[(-30.0, 30.0)] * self.ng + [(-1e3, 1e3)] * nr,
                           options={"maxiter": 200, "ftol": FTOL if ftol is None else ftol})
            p = np.asarray(res.x) if res.fun <= f(p0)[0] else p0
        except (ValueError, np.linalg.LinAlgError):
            p = p0
        x = p[: self.ng][self.inv]
        shift = x.max()
        x = np.maximum(x - shift, math.log(1e-7))
        d = np.exp(x)
        gh = np.zeros(q)
        gh[ridx] = p[self.ng:]
        Dm = np.diag(d).astype(complex)
        Gm = np.diag(gh * d).astype(complex)
        val, _ = f(np.concatenate([[*(x[self.inv == g][0] for g in range(self.ng))], gh[ridx]]))
        if self.crep and val >= beta * beta:  # only where the diagonal scalings do not prove
            Dm, Gm, val = self._repeated(M, np.exp(0.5 * x), gh, Dm, Gm, val)
        nm = max(1.0, float(np.linalg.norm(M, 2)))
        return Dm, Gm, (val - beta * beta) / (nm * nm)

    def _repeated(self, M: np.ndarray, e: np.ndarray, gh: np.ndarray, Dm: np.ndarray, Gm: np.ndarray,
                  val: float) -> tuple[np.ndarray, np.ndarray, float]:
        """A full Hermitian ``D`` on each repeated complex scalar block, from the diagonal solution.

        ``D = E W* W E`` with ``E = diag(e)`` the diagonal solution's ``D^1/2`` and ``W`` the
        identity but for any invertible block ``X`` on a repeated complex scalar ``z I`` (which
        commutes with it; ``G`` is zero there, so ``G = E Gh E`` is unchanged):
        ``W E Phi E W* ~ S'* S' + j (Gh S' - S'* Gh) - beta^2 I`` with ``S' = W S W^-1``.  ``X`` is
        found by Nelder-Mead from the identity; kept only if it lowers ``f``, and re-checked by
        :func:`~.realmu.dg_scaling` like every scaling.  ``D`` and ``G`` are divided by the largest
        eigenvalue of ``D`` (``Phi`` scales with them: its sign is kept).
        """
        from scipy.optimize import minimize

        q = self.q
        S = (e[:, None] * M) / e[None, :]
        Gh = np.diag(gh)
        W = np.eye(q, dtype=complex)
        best = val
        for cb in self.crep:
            idx = list(cb)
            k = len(idx)
            if k < 2:
                continue

            def f(y: np.ndarray, idx: list[int] = idx, k: int = k) -> float:
                X = (y[: k * k] + 1j * y[k * k:]).reshape(k, k)
                Wt = W.copy()
                Wt[np.ix_(idx, idx)] = X
                try:
                    St = Wt @ S @ np.linalg.inv(Wt)
                except np.linalg.LinAlgError:
                    return math.inf
                Sh = St.conj().T
                H = Sh @ St + 1j * (Gh @ St - Sh @ Gh)
                v = float(np.linalg.eigvalsh(0.5 * (H + H.conj().T))[-1])
                return v if math.isfinite(v) else math.inf

            y0 = np.concatenate([np.eye(k).reshape(-1), np.zeros(k * k)])
            try:
                res = minimize(f, y0, method="Nelder-Mead", options={"maxiter": 400 * k, "xatol": 1e-6,
                                                                      "fatol": 1e-9 * max(best, 1.0)})
            except (ValueError, np.linalg.LinAlgError):
                continue
            if res.fun < best and np.all(np.isfinite(res.x)):
                best = float(res.fun)
                W[np.ix_(idx, idx)] = (res.x[: k * k] + 1j * res.x[k * k:]).reshape(k, k)
        if best >= val:
            return Dm, Gm, val
        E = np.diag(e).astype(complex)
        D2 = E @ W.conj().T @ W @ E
        D2 = 0.5 * (D2 + D2.conj().T)
        top = float(np.linalg.eigvalsh(D2).max())
        return D2 / top, Gm / top, best
