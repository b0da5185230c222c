"""Robust stability margin of any uncertain model, two-sided, in the manner of MATLAB ``robstab``.

``robstab(model)`` takes a :class:`~.uncertain.USS` (or the :class:`~.uncertain.UMat` of a state
matrix) and returns a :class:`StabilityMargin`: the largest factor ``k`` such that every member
with each parameter within ``k`` times its declared deviation from the nominal is stable,
bracketed by

``lower``
    a **proof**: the box ``k = lower`` is covered by sub-boxes, each with a stable centre and a
    D-G bound ``mu < 1`` of its recentred LFT valid on the whole frequency axis
    (:func:`~.realmu.prove_mu_below`, Ferreres & Biannic 1998; branch and bound over the box as in
    Roos & Biannic, ACC 2010, where one scaling is too conservative);
``upper``
    a **witness**: parameter values at ``k = upper`` where the state matrix, evaluated directly
    (not through the LFT bound), has an eigenvalue with ``Re >= 0``; returned with that
    eigenvalue and its frequency (the critical frequency).

The witness search: the rays through the vertices of the declared box (all of them up to 2^10)
and through scrambled Sobol' points of its boundary, each sampled in ``k`` and bisected to the
first unstable factor; then a local optimization (L-BFGS-B on the largest real part, with its
eigenvalue gradient) of the best rays, shrinking ``k`` while an unstable point remains.  A
sub-box whose proof fails is searched the same way (its centre, its corners, a local ascent), so
a narrow instability pocket inside the box is found by the branch and bound even when every ray
misses it; the box is never certified either way.

Sensitivity (``robstab``'s ``Sensitivity`` option): the percentage change of the margin per
percent change of each parameter's range, from the witness: with ``g`` the gradient of the
largest real part at the witness ``delta_w`` (on the stability boundary),
``s_i = 100 g_i delta_i / (g . delta)``, which sum to 100 (the margin is homogeneous of degree
-1 in the ranges).

Dynamic elements (:class:`~.uncertain.ULTIDyn`, MATLAB ``ultidyn``): their channels are a complex
full block of the LFT (``LFTData.full``: ``D = d I``, ``G = 0``; Fan, Tits & Doyle 1991), its ball
scaled by ``k`` with the real box; the branch and bound splits the real parameters only.  The
witness is then the real values and an all-pass ``Delta(s)`` (:func:`lti_witness`) that the
closed loop with ``Delta(s)`` inserted (:func:`dynamic_closed_loop`) shows unstable by its
eigenvalues; its sensitivity comes from :func:`_dyn_sensitivity`.

Asymmetric ranges: the normalized ``delta`` of :class:`~.uncertain.UReal` spans
``[-lower_dev/w, upper_dev/w]``; the box at factor ``k`` is that box times ``k``, about the nominal.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

import numpy as np
from scipy.optimize import minimize
from scipy.stats import qmc

from ..errors import InputError
from ..threads import one_blas_thread
from .kyp import hurwitz_certificate
from .realmu import LFTData, MuSweep, eigenvalue_balls, mu_upper, prove_mu_below, structure
from .uncertain import USS, UMat, UReal, is_dynamic

__all__ = ["StabilityMargin", "robstab", "lft_data", "spectral_abscissa", "spectral_abscissa_grad", "sample_directions",
           "prove_box", "BoxProof"]

_EIG_TOL = 1e-9


@dataclass(frozen=True)
class LTIWitness:
    """A destabilizing value of a dynamic element: ``Delta(s) = gain (a - s) / (a + s)``.

    A stable real-rational all-pass times ``gain`` (physical units: ``|gain|`` is its H-infinity
    norm), ``Delta(j w) = |gain| exp(j phase)``; ``a = inf`` is the constant ``gain``
    (``gain = 0``: the element was not needed, the witness is real).  Realization
    ``x' = -a x + z``, ``w = 2 a gain x - gain z``.
    """

    gain: float
    a: float
    phase: float
    frequency: float

    def describe(self) -> str:
        """A short text: the LTI and its value at the critical frequency."""
        if math.isinf(self.a):
            return f"{self.gain:.5g} (constant)"
        return (f"{self.gain:.5g}*({self.a:.5g}-s)/({self.a:.5g}+s), |{abs(self.gain):.5g}| "
                f"at {math.degrees(self.phase):.4g} deg")


@dataclass(frozen=True)
class StabilityMargin:
    """A bracket ``lower <= margin <= upper`` of the robust stability margin.

    Attributes
    ----------
    lower : float
        Proved: every member within ``lower`` times the declared ranges is stable.
    upper : float
        A witness at this factor is unstable (``inf``: none found up to ``k_max``).
    critical_frequency : float or None
        ``|Im|`` of the witness's unstable eigenvalue [rad/s]; ``inf`` when the LFT is ill posed
        between the nominal and the witness (``det(I - D Delta)`` changed sign: a pole left
        through infinity, as for a time constant crossing zero).
    witness : dict or None
        The destabilizing parameter values (physical units), ``robstab``'s ``wcu``.
    witness_eigenvalue : complex or None
    sensitivity : dict
        Per parameter, percent change of the margin per percent change of its range.
    names : tuple of str
    boxes : int
        Sub-boxes of the proof of ``lower``.
    solves : int
        D-G solves (one LMI each).
    elapsed : float
        Wall time [s].
    notes : tuple of str
        What stopped the proof short of ``upper``, if anything.
    dynamic : tuple of str
        The dynamic elements (:class:`~.uncertain.ULTIDyn`, complex full blocks); ``names`` ends
        with them, ``witness`` holds the real parameters only.
    lti_witness : dict
        Per dynamic element, the destabilizing LTI ``Delta(s)`` (:class:`LTIWitness`).
    """

    lower: float
    upper: float
    critical_frequency: float | None
    witness: Mapping[str, float] | None
    witness_eigenvalue: complex | None
    sensitivity: Mapping[str, float]
    names: tuple[str, ...]
    boxes: int
    solves: int
    elapsed: float
    notes: tuple[str, ...] = field(default=())
    dynamic: tuple[str, ...] = field(default=())
    lti_witness: Mapping[str, LTIWitness] = field(default_factory=dict)

    @property
    def robustly_stable(self) -> bool:
        """The declared box (``k = 1``) is proved stable."""
        return self.lower >= 1.0

    @property
    def refuted(self) -> bool:
        """The declared box holds an unstable member (a witness with ``k <= 1``)."""
        return self.upper <= 1.0

    def summary(self) -> str:
        """One line, as ``robstab`` reports it."""
        up = "no destabilizing values found" if math.isinf(self.upper) else f"upper {self.upper:.5g}"
        s = f"stability margin: lower {self.lower:.5g} (proved), {up}"
        if self.witness is not None:
            w = ", ".join([f"{k}={v:.5g}" for k, v in self.witness.items()]
                          + [f"{k}={v.describe()}" for k, v in self.lti_witness.items()])
            s += f" (witness {w}; critical frequency {self.critical_frequency:.5g} rad/s)"
        if self.dynamic:
            s += f"; dynamic (complex LTI) elements: {', '.join(self.dynamic)}"
        verdict = ("stable over the declared box" if self.robustly_stable else
                   "UNSTABLE inside the declared box" if self.refuted else "declared box not decided")
        return f"{s}: {verdict}"


def lft_data(model: USS | UMat, shift: float = 0.0, *, dynamic: bool = False) -> tuple[LFTData, dict[str, UReal]]:
    """The state-matrix LFT of a model (``A - shift I``), balanced, and its parameters.

    With ``dynamic``, the channels of each :class:`~.uncertain.ULTIDyn` become a complex full
    block of ``LFTData.full`` (``names`` and ``blocks`` are then the real parameters only; the
    returned dict holds every element).  Without it a dynamic element is an error: the analyses
    that read the state matrix alone (a grid, a decay shift) would take it for a real constant.
    """
    A = model.lft() if isinstance(model, USS) else model
    if not isinstance(A, UMat):
        raise InputError("expected a USS or the UMat of a state matrix", key="model", value=type(model).__name__)
    if A.shape[0] != A.shape[1]:
        raise InputError("the state matrix must be square", key="model", value=A.shape)
    A = A.reduced()
    names, blocks = structure(A.channels)
    if not names:
        raise InputError("the model has no uncertain parameter", key="model", value=A)
    dyn = tuple(n for n in names if is_dynamic(A.params[n]))
    if dyn and not dynamic:
        raise InputError("this analysis takes real parameters only (robstab handles dynamic elements)",
                         key=dyn[0], value=A.params[dyn[0]])
    if dyn and shift != 0.0:
        raise InputError("a decay shift is not defined with dynamic uncertainty", key="shift", value=shift)
    real = tuple(j for j, n in enumerate(names) if n not in dyn)
    full = tuple(blocks[j] for j, n in enumerate(names) if n in dyn)
    sysd = LFTData(A.M22 - shift * np.eye(A.shape[0]), A.M21, A.M12, A.M11, tuple(blocks[j] for j in real),
                   tuple(names[j] for j in real), full)
    return sysd.balanced(), {n: A.params[n] for n in names}


def _scale_full(sys: LFTData, k: float) -> LFTData:
    """The LFT with each complex full block's ball scaled by ``k`` (its columns of ``B`` and ``D``)."""
    if not sys.full:
        return sys
    cols = [i for fb in sys.full for i in fb]
    B, D = sys.B.copy(), sys.D.copy()
    B[:, cols] *= k
    D[:, cols] *= k
    return replace(sys, B=B, D=D)


# ---------------------------------------------------------------------------------- dynamic witnesses
def _closed_real(sys: LFTData, delta: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """``(A, B, C, D)`` from the full-block channels to themselves, the real channels closed at ``delta``."""
    f = [i for fb in sys.full for i in fb]
    r = [i for b in sys.blocks for i in b]
    dv = sys.channel_values(delta)[r]
    Drr = sys.D[np.ix_(r, r)]
    Q = np.linalg.solve(np.eye(len(r)) - dv[:, None] * Drr, np.diag(dv)) if r else np.zeros((0, 0))
    Br, Bf, Cr, Cf = sys.B[:, r], sys.B[:, f], sys.C[r, :], sys.C[f, :]
    Drf, Dfr, Dff = sys.D[np.ix_(r, f)], sys.D[np.ix_(f, r)], sys.D[np.ix_(f, f)]
    return Br @ Q @ Cr + sys.A, Bf + Br @ Q @ Drf, Cf + Dfr @ Q @ Cr, Dff + Dfr @ Q @ Drf


def _rho(Mf: np.ndarray) -> tuple[float, complex]:
    """Spectral radius of ``M_ff(jw)`` and the eigenvalue reaching it."""
    ev = np.linalg.eigvals(Mf)
    i = int(np.argmax(np.abs(ev)))
    return float(abs(ev[i])), complex(ev[i])


@dataclass
class _DynWitness:
    k: float            # max(real factor, |Delta|)
    delta: np.ndarray   # the real parameters (normalized)
    gain: complex       # the complex Delta (normalized units) at w
    w: float


def _complex_margin(sys: LFTData, delta: np.ndarray, n_w: int = 240) -> tuple[float, complex, float]:
    """``1 / max_w rho(M_ff(jw))`` at real ``delta``: the smallest complex ``Delta = g I`` (one
    scalar on every full channel) with ``det(I - M_ff(jw) Delta) = 0``; ``(size, Delta, w)``.

    The maximum is searched on a logarithmic grid around the poles, refined locally: a witness,
    not a proof (any frequency gives a valid destabilizing ``Delta``; the eigenvalue check decides).
    ``0`` when the state matrix at ``delta`` is itself unstable.
    """
    from scipy.optimize import minimize_scalar

    A, B, C, D = _closed_real(sys, delta)
    lam, V = np.linalg.eig(A)
    if not np.all(np.isfinite(lam)) or lam.real.max() >= 0:
        return 0.0, 0j, 0.0
    Vi = np.linalg.inv(V)
    CV, ViB = C @ V, Vi @ B

    def M(w: float) -> np.ndarray:
        if math.isinf(w):
            return D
        return D + (CV / (1j * w - lam)[None, :]) @ ViB

    mags = np.abs(lam[np.abs(lam) > 0])
    lo_w = 1e-3 * (float(mags.min()) if mags.size else 1.0)
    hi_w = 1e3 * (float(mags.max()) if mags.size else 1.0)
    ws = np.concatenate([[0.0], np.geomspace(lo_w, hi_w, n_w)])
    vals = np.array([_rho(M(float(w)))[0] for w in ws])
    i = int(np.argmax(vals))
    best_w, best = float(ws[i]), float(vals[i])
    if 0 < i < len(ws) - 1:
        r = minimize_scalar(lambda lw: -_rho(M(math.exp(lw)))[0],
                            bounds=(math.log(max(ws[i - 1], lo_w * 0.5)), math.log(ws[i + 1])), method="bounded",
                            options={"xatol": 1e-10})
        if -r.fun > best:
            best_w, best = math.exp(float(r.x)), float(-r.fun)
    rho_inf = _rho(D)[0]
    if rho_inf > best:
        best_w, best = math.inf, rho_inf
    if best <= 0:
        return math.inf, 0j, best_w
    _, ev = _rho(M(best_w))
    return 1.0 / best, 1.0 / ev, best_w


def _find_dyn_witness(sys: LFTData, lo1: np.ndarray, hi1: np.ndarray, k_max: float, n_sobol: int = 64
                      ) -> _DynWitness | None:
    """The smallest ``max(k_real, |Delta|)`` that destabilizes: rays in the real box, then a polish."""
    p = len(lo1)

    def F(d: np.ndarray) -> tuple[float, float, complex, float]:
        c, g, w = _complex_margin(sys, d)
        return max(_kfactor(d, lo1, hi1) if p else 0.0, c), c, g, w

    c0, g0, w0 = _complex_margin(sys, np.zeros(p))
    best = _DynWitness(c0, np.zeros(p), g0, w0) if math.isfinite(c0) else None
    if p:
        dirs = sample_directions(p, lo1, hi1, n_sobol)
        ts = k_max * (np.arange(1, 33) / 32) ** 1.5
        cands: list[tuple[float, np.ndarray]] = []
        for dvec in dirs:
            prev = 0.0
            for t in ts:
                if best is not None and t >= best.k:
                    break
                c = _complex_margin(sys, t * dvec, n_w=120)[0]
                if c <= t:  # crossing in (prev, t]: bisect t = c(t dir)
                    a, b = prev, float(t)
                    for _ in range(30):
                        m = 0.5 * (a + b)
                        if _complex_margin(sys, m * dvec, n_w=120)[0] <= m:
                            b = m
                        else:
                            a = m
                    cands.append((b, b * dvec))
                    break
                prev = float(t)
        cands.sort(key=lambda x: x[0])
        for _, d in cands[:3]:
            val, c, g, w = F(d)
            if best is None or val < best.k:
                best = _DynWitness(val, d, g, w)
        if best is not None and p:
            from scipy.optimize import minimize

            r = minimize(lambda d: F(np.asarray(d))[0], best.delta, method="Nelder-Mead",
                         options={"xatol": 1e-7, "fatol": 1e-7, "maxiter": 200 * p})
            d = np.asarray(r.x)
            val, c, g, w = F(d)
            if val < best.k:
                best = _DynWitness(val, d, g, w)
    if best is None or best.k > k_max:
        return None
    return best


def lti_witness(gain: complex, w: float) -> tuple[float, float, float]:
    """A real-rational stable ``Delta(s)`` with ``Delta(jw) = gain`` and ``||Delta||_inf = |gain|``.

    ``Delta(s) = sign |gain| (a - s) / (a + s)`` (an all-pass, ``a > 0``) whose phase at ``w``
    matches ``gain``'s: ``(a - jw)/(a + jw)`` has phase ``-2 atan(w/a)`` in ``(-pi, 0)``, and the
    sign ``-1`` adds ``pi``.  A real gain (``w = 0``, ``inf``, or a real ``gain``) is the constant
    ``Re gain`` (``a = inf``).  Returns ``(sign * |gain|, a, phase)``; ``a = inf`` for a constant.
    """
    g = abs(gain)
    phi = math.atan2(gain.imag, gain.real)
    if w == 0.0 or math.isinf(w) or abs(gain.imag) <= 1e-12 * max(g, 1e-300):
        return float(np.sign(gain.real) or 1.0) * g, math.inf, phi
    if phi < 0:   # sign +1: -2 atan(w/a) = phi
        return g, w / math.tan(-phi / 2), phi
    return -g, w / math.tan((math.pi - phi) / 2), phi  # sign -1: pi - 2 atan(w/a) = phi


def dynamic_closed_loop(sys: LFTData, delta: np.ndarray, k: float, a: float) -> np.ndarray:
    """The state matrix with the real parameters at ``delta`` and ``Delta(s) = k (a - s)/(a + s)``
    on every full channel (normalized units; ``a = inf``: the constant ``k``), states ``[x, x_Delta]``."""
    A, B, C, D = _closed_real(sys, delta)
    q = B.shape[1]
    n = A.shape[0]
    eye = np.eye(q)
    if math.isinf(a):  # static Delta = k
        E = np.linalg.inv(eye - k * D)
        return A + k * B @ E @ C
    # Delta = k (-1 + 2a/(s + a)): x_d' = -a x_d + z, w = 2 a k x_d - k z
    cd, dd = 2 * a * k, -k
    E = np.linalg.inv(eye - dd * D)           # w = E (cd x_d + dd C x)
    Wx, Wd = E @ (dd * C), E @ (cd * eye)
    Zx, Zd = C + D @ Wx, D @ Wd               # z = Zx x + Zd x_d
    top = np.hstack([A + B @ Wx, B @ Wd])
    bot = np.hstack([Zx, -a * eye + Zd])
    out = np.vstack([top, bot])
    assert out.shape == (n + q, n + q)
    return out


# ---------------------------------------------------------------------------------- evaluation
def _states(sys: LFTData, deltas: np.ndarray) -> np.ndarray:
    """Stacked ``A(delta)`` for ``deltas`` of shape ``(N, p)``."""
    N = deltas.shape[0]
    dv = np.zeros((N, sys.q))
    for j, b in enumerate(sys.blocks):
        dv[:, list(b)] = deltas[:, [j]]
    K = np.eye(sys.q)[None] - sys.D[None] * dv[:, None, :]
    X = np.linalg.solve(K, np.broadcast_to(sys.C, (N, *sys.C.shape)))
    return sys.A[None] + (sys.B[None] * dv[:, None, :]) @ X


def spectral_abscissa(sys: LFTData, deltas: np.ndarray) -> np.ndarray:
    """Largest real part of the eigenvalues at each point (``inf`` where ill posed)."""
    out = np.full(deltas.shape[0], np.inf)
    with np.errstate(all="ignore"):
        try:
            ev = np.linalg.eigvals(_states(sys, deltas))
            out = ev.real.max(axis=1)
        except np.linalg.LinAlgError:
            for i in range(deltas.shape[0]):
                try:
                    out[i] = np.linalg.eigvals(_states(sys, deltas[i:i + 1])[0]).real.max()
                except np.linalg.LinAlgError:
                    out[i] = np.inf
    return np.where(np.isfinite(out), out, np.inf)


def spectral_abscissa_grad(sys: LFTData, delta: np.ndarray) -> tuple[float, np.ndarray, complex]:
    """Largest real part, its gradient in ``delta`` (eigenvalue perturbation), and the eigenvalue."""
    import scipy.linalg as sla

    dv = sys.channel_values(delta)
    eye = np.eye(sys.q)
    L = sys.B @ np.linalg.inv(eye - dv[:, None] * sys.D)  # B (I - Delta D)^-1
    R = np.linalg.solve(eye - sys.D * dv[None, :], sys.C)  # (I - D Delta)^-1 C
    A = sys.A + (sys.B * dv[None, :]) @ R
    # dA/d delta_j = B (I - Delta D)^-1 E_j (I - D Delta)^-1 C, E_j the channels of parameter j
    ev, vl, vr = sla.eig(A, left=True, right=True)
    i = int(np.argmax(ev.real))
    x, y = vr[:, i], vl[:, i]
    den = y.conj() @ x
    g = np.zeros(len(sys.blocks))
    if abs(den) > 1e-300:
        yl = y.conj() @ L
        rx = R @ x
        for j, b in enumerate(sys.blocks):
            g[j] = float(np.real(np.sum(yl[list(b)] * rx[list(b)]) / den))
    return float(ev[i].real), g, complex(ev[i])


def _kfactor(delta: np.ndarray, lo1: np.ndarray, hi1: np.ndarray) -> float:
    """The factor ``k`` of the declared box that ``delta`` needs."""
    up = np.where(hi1 > 0, hi1, np.inf)
    dn = np.where(lo1 < 0, lo1, -np.inf)
    r = np.where(delta > 0, delta / up, np.where(delta < 0, delta / dn, 0.0))
    return float(np.max(np.abs(r)))


# ---------------------------------------------------------------------------------- witnesses
@dataclass
class _Witness:
    k: float
    delta: np.ndarray
    alpha: float


def _ray_search(sys: LFTData, dirs: np.ndarray, k_max: float, n_t: int = 48) -> list[_Witness]:
    """First unstable factor along each ray ``t * dir`` (dirs scaled so ``k(dir) = 1``)."""
    ts = k_max * (np.arange(1, n_t + 1) / n_t) ** 1.5
    P = (ts[None, :, None] * dirs[:, None, :]).reshape(-1, dirs.shape[1])
    al = spectral_abscissa(sys, P).reshape(dirs.shape[0], n_t)
    out: list[_Witness] = []
    for i in range(dirs.shape[0]):
        hit = np.nonzero(al[i] > _EIG_TOL)[0]
        if not hit.size:
            continue
        j = int(hit[0])
        a, b = (ts[j - 1] if j else 0.0), ts[j]
        for _ in range(40):
            if b - a <= 1e-7 * b:
                break
            m = 0.5 * (a + b)
            if spectral_abscissa(sys, (m * dirs[i])[None])[0] > _EIG_TOL:
                b = m
            else:
                a = m
        out.append(_Witness(b, b * dirs[i], float(spectral_abscissa(sys, (b * dirs[i])[None])[0])))
    out.sort(key=lambda w: w.k)
    return out


def _local_shrink(sys: LFTData, w: _Witness, lo1: np.ndarray, hi1: np.ndarray, iters: int = 14) -> _Witness:
    """Shrink ``k`` while a local maximization of the largest real part over ``k``-box stays unstable."""
    best = w
    k_lo = 0.0
    for _ in range(iters):
        if best.k - k_lo <= 2e-5 * best.k:
            break
        k = 0.5 * (k_lo + best.k) if k_lo > 0 else 0.97 * best.k
        bounds = list(zip(k * lo1, k * hi1, strict=True))
        x0 = np.clip(best.delta * (k / best.k), k * lo1, k * hi1)

        def f(d: np.ndarray) -> tuple[float, np.ndarray]:
            try:
                a, g, _ = spectral_abscissa_grad(sys, d)
            except (np.linalg.LinAlgError, ValueError):
                return 1e6, np.zeros_like(d)
            return -a, -g

        r = minimize(f, x0, jac=True, method="L-BFGS-B", bounds=bounds, options={"maxiter": 60})
        d = np.clip(r.x, k * lo1, k * hi1)
        a = float(spectral_abscissa(sys, d[None])[0])
        if a > _EIG_TOL:
            best = _Witness(_kfactor(d, lo1, hi1), d, a)
        else:
            k_lo = k
    return best


def sample_directions(p: int, lo1: np.ndarray, hi1: np.ndarray, n_sobol: int, seed: int = 20261224) -> np.ndarray:
    """Vertices of the declared box and Sobol' points on its boundary, scaled to ``k = 1``."""
    dirs = []
    if p <= 10:
        import itertools

        for s in itertools.product((0, 1), repeat=p):
            dirs.append(np.where(np.array(s) == 1, hi1, lo1))
    else:
        rng = np.random.default_rng(seed)
        for _ in range(1024):
            pick = rng.integers(0, 2, p)
            dirs.append(np.where(pick == 1, hi1, lo1))
    for j in range(p):  # the axes
        for v in (lo1[j], hi1[j]):
            e = np.zeros(p)
            e[j] = v
            dirs.append(e)
    if n_sobol:
        u = qmc.Sobol(p, scramble=True, seed=seed).random(n_sobol) * 2 - 1
        for x in u:
            d = np.where(x > 0, x * hi1, -x * lo1)
            kk = _kfactor(d, lo1, hi1)
            if kk > 0:
                dirs.append(d / kk)
    return np.array(dirs)


def _find_witness(sys: LFTData, lo1: np.ndarray, hi1: np.ndarray, k_max: float, n_sobol: int = 256
                  ) -> _Witness | None:
    p = len(lo1)
    ws = _ray_search(sys, sample_directions(p, lo1, hi1, n_sobol), k_max)
    if not ws:
        return None
    best = None
    for w in ws[:4]:
        r = _local_shrink(sys, w, lo1, hi1)
        if best is None or r.k < best.k:
            best = r
    return best


def _box_witness(sys: LFTData, c: np.ndarray, h: np.ndarray) -> np.ndarray | None:
    """An unstable point of the sub-box ``c +- h`` if a cheap search finds one."""
    import itertools

    p = len(c)
    pts = [c]
    if p <= 8:
        pts += [c + h * np.array(s) for s in itertools.product((-1.0, 1.0), repeat=p)]
    pts_a = np.array(pts)
    al = spectral_abscissa(sys, pts_a)
    if np.any(al > _EIG_TOL):
        return pts_a[int(np.argmax(al))]

    def f(d: np.ndarray) -> tuple[float, np.ndarray]:
        a, g, _ = spectral_abscissa_grad(sys, d)
        return -a, -g

    x0 = pts_a[int(np.argmax(al))]
    try:
        r = minimize(f, x0, jac=True, method="L-BFGS-B", bounds=list(zip(c - h, c + h, strict=True)),
                     options={"maxiter": 40})
    except (np.linalg.LinAlgError, ValueError):
        return None
    d = np.clip(r.x, c - h, c + h)
    return d if spectral_abscissa(sys, d[None])[0] > _EIG_TOL else None


# ---------------------------------------------------------------------------------- proof
@dataclass
class BoxProof:
    """Outcome of :func:`prove_box`: proved, boxes and frequency solves used, a witness (normalized) or
    None, a note, and the frequency where a sweep failed."""

    proved: bool
    boxes: int
    solves: int
    witness: np.ndarray | None
    note: str
    failed_at: float | None = None


def stable_with_margin(Ac: np.ndarray) -> bool:
    """Every eigenvalue of ``Ac`` in the open left half-plane by more than its verified error.

    The eigenvalues are enclosed by Arb (:func:`~.realmu.eigenvalue_balls`: discs that provably
    hold them, from the exact binary entries), and each disc must lie left of
    ``-_EIG_TOL max|Ac|``.  A box whose centre fails this, or whose eigenvalues Arb does not
    isolate (an exactly defective one), is not proved.  Until 2026-12-25 the disc was the
    first-order ``4 n kappa_i u ||Ac||_F``, an estimate.
    """
    if Ac.shape[0] == 0:
        return True
    if not np.all(np.isfinite(Ac)):
        return False
    balls = eigenvalue_balls(np.asarray(Ac, dtype=float))
    if balls is None:
        return False
    c, r = balls
    floor = _EIG_TOL * max(1.0, float(np.abs(Ac).max()))
    return bool(np.all(c.real + np.maximum(r, floor) < 0.0))


def prove_box(sys: LFTData, lo: np.ndarray, hi: np.ndarray, max_boxes: int, deadline: float,
               certify: bool = False) -> BoxProof:
    """Branch and bound: prove every member of the box ``lo..hi`` (normalized) stable."""
    stack = [(lo, hi)]
    boxes = solves = 0
    note = ""
    failed_at: float | None = None
    while stack:
        a, b = stack.pop()
        c, h = 0.5 * (a + b), 0.5 * (b - a)
        boxes += 1
        if boxes > max_boxes or time.monotonic() > deadline:
            return BoxProof(False, boxes, solves, None, note or f"more than {max_boxes} boxes or out of time",
                          failed_at)
        Ac = sys.state_matrix(c)
        if not stable_with_margin(Ac) and not len(c):
            return BoxProof(False, boxes, solves, None, "the nominal is not proved stable")
        if not stable_with_margin(Ac):
            return BoxProof(False, boxes, solves, c if spectral_abscissa(sys, c[None])[0] > _EIG_TOL else None,
                          "a box centre is not proved stable (eigenvalues within their error bounds of the axis)")
        try:
            rec = sys.recentred(c, h).balanced()
            if certify and not hurwitz_certificate(rec.A):  # the nominal of the proof, by Lyapunov
                return BoxProof(False, boxes, solves, None, "a box centre is not proved stable (Lyapunov re-check)")
            sw: MuSweep = prove_mu_below(rec, 1.0, deadline=deadline, certify=certify)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError) as e:
            sw = MuSweep(False, (), None, f"numerical failure: {e}", 0)
        solves += sw.solves
        if sw.proved:
            continue
        note = sw.reason
        failed_at = sw.failed_at
        if not len(c):  # no real parameter to split (dynamic elements only)
            return BoxProof(False, boxes, solves, None, note, failed_at)
        w = _box_witness(sys, c, h)
        if w is not None:
            return BoxProof(False, boxes, solves, w, "witness in a sub-box")
        # split the longest side (relative to the box of the margin)
        j = int(np.argmax(h))
        m = c[j]
        b1, a2 = b.copy(), a.copy()
        b1[j] = m
        a2[j] = m
        stack.extend([(a2, b), (a, b1)])
    return BoxProof(True, boxes, solves, None, "")


def _checked_dyn(sys: LFTData, dw: _DynWitness, lo1: np.ndarray, hi1: np.ndarray
                 ) -> tuple[_DynWitness, float, float, complex] | None:
    """The dynamic witness made strictly unstable and checked by the eigenvalues of the closed loop
    with the LTI ``Delta(s)`` inserted (:func:`dynamic_closed_loop`), not through the mu bound."""
    kr = _kfactor(dw.delta, lo1, hi1) if len(lo1) else 0.0
    for eps in (1e-6, 1e-5, 1e-4, 1e-3):
        g = dw.gain * (1.0 + eps)
        sg, a, _ = lti_witness(g, dw.w)
        try:
            ev = np.linalg.eigvals(dynamic_closed_loop(sys, dw.delta, sg, a))
        except np.linalg.LinAlgError:
            continue
        i = int(np.argmax(ev.real))
        if np.isfinite(ev[i]) and ev[i].real > _EIG_TOL * max(1.0, abs(ev[i])):
            return _DynWitness(max(kr, abs(g)), dw.delta, g, dw.w), sg, a, complex(ev[i])
    return None


def _dyn_sensitivity(sys: LFTData, dw: _DynWitness, lo1: np.ndarray, hi1: np.ndarray, names: tuple[str, ...],
                     dyn: tuple[str, ...]) -> dict[str, float]:
    """Percent change of the margin per percent change of each element's range, at a dynamic witness.

    At the witness the margin ``K`` solves ``c(delta(K)) / lambda_d = K``, ``c`` the complex margin
    ``1 / rho(M_ff(j w_c))`` at the real values and ``delta_j = K lambda_j u_j`` on the real
    parameters at their faces (``u_j = delta_j / K``; the others are interior, where ``c`` is
    stationary).  Implicit differentiation in the range factors ``lambda`` gives
    ``s_j = 100 g_j u_j / (G - 1)``, ``s_d = -100 w_d / (G - 1)`` with ``g = grad c``,
    ``G = g . u`` and ``w_d = -(dc / d lambda_d) / c`` (``sum w_d = 1``): they sum to 100, as the
    margin is homogeneous of degree -1 in the ranges.  Derivatives by central differences at
    fixed ``w_c`` (the maximizing frequency: its own variation is second order).
    """
    w = dw.w

    def c_at(d: np.ndarray, lam_cols: dict[int, float] | None = None) -> float:
        A, B, C, D = _closed_real(sys, d)
        if lam_cols:
            s = np.ones(B.shape[1])
            for i, v in lam_cols.items():
                s[i] = v
            B, D = B * s[None, :], D * s[None, :]
        Mf = D if math.isinf(w) else D + C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B)
        return 1.0 / max(_rho(Mf)[0], 1e-300)

    K = dw.k
    d0 = dw.delta
    c0 = c_at(d0)
    h = 1e-6
    g = np.zeros(len(names))
    u = np.zeros(len(names))
    for j in range(len(names)):
        e = np.zeros(len(names))
        e[j] = h
        g[j] = (c_at(d0 + e) - c_at(d0 - e)) / (2 * h)
        face = hi1[j] if d0[j] > 0 else lo1[j]
        if abs(d0[j]) >= (1 - 1e-4) * K * abs(face) and d0[j] != 0:
            u[j] = d0[j] / K
    G = float(g @ u)
    # channel positions of each dynamic element within the full channels, in order
    pos, col = {}, 0
    for n, fb in zip(dyn, sys.full, strict=True):
        pos[n] = list(range(col, col + len(fb)))
        col += len(fb)
    om = {}
    for n in dyn:
        up = c_at(d0, dict.fromkeys(pos[n], 1 + h))
        dn = c_at(d0, dict.fromkeys(pos[n], 1 - h))
        om[n] = -((up - dn) / (2 * h)) / c0
    out = {n: 100.0 * float(g[j] * u[j]) / (G - 1.0) for j, n in enumerate(names)}
    out.update({n: -100.0 * om[n] / (G - 1.0) for n in dyn})
    return out


@one_blas_thread
def robstab(model: USS | UMat, *, k_max: float = 10.0, tol: float = 0.002, max_boxes: int = 64,
            time_limit: float = 60.0, shift: float = 0.0, sensitivity: bool = True,
            certify: bool = False) -> StabilityMargin:
    """Robust stability margin of an uncertain model: a proved lower bound and a witnessed upper bound.

    Parameters
    ----------
    model : USS or UMat
        The closed loop (or its state matrix); real parameters (``UReal``) and SISO dynamic
        elements (``ULTIDyn``).
    k_max : float
        Largest factor of the declared ranges searched for a witness.
    tol : float
        Relative gap aimed at: the proof is attempted at ``upper / (1 + tol)``.
    max_boxes : int
        Sub-boxes of one proof attempt before it gives up (inconclusive, never a pass).
    time_limit : float
        Wall seconds for the whole computation (then the bracket found so far).
    shift : float
        Analyse ``A - shift I``: the margin for "every eigenvalue has ``Re < shift``" (a decay rate
        ``-shift`` when negative).  Refused with a dynamic element.
    sensitivity : bool
        Compute the per-parameter sensitivity from the witness.
    certify : bool
        Every frequency interval of the lower bound carries a generalized KYP certificate and every
        box centre a Lyapunov certificate, both re-checked with rigorous rounding-error bounds
        (:mod:`.kyp`); what cannot be so certified is inconclusive (a lower ``lower``).

    Returns
    -------
    StabilityMargin
    """
    t0 = time.monotonic()
    deadline = t0 + time_limit
    sys, params = lft_data(model, shift, dynamic=True)
    names = sys.names
    dyn = tuple(n for n in params if is_dynamic(params[n]))
    lo1 = np.array([params[n].delta_range[0] for n in names])
    hi1 = np.array([params[n].delta_range[1] for n in names])
    notes: list[str] = []
    a0 = float(np.linalg.eigvals(sys.A).real.max())
    if a0 >= 0:
        lam = complex(np.linalg.eigvals(sys.A)[int(np.argmax(np.linalg.eigvals(sys.A).real))])
        return StabilityMargin(0.0, 0.0, abs(lam.imag), {n: params[n].nominal for n in names}, lam + shift,
                               {n: 0.0 for n in names + dyn}, names + dyn, 0, 0, time.monotonic() - t0,
                               ("the nominal model is not stable",), dynamic=dyn)
    del a0
    wit = _find_witness(sys, lo1, hi1, k_max) if names else None
    upper = wit.k if wit is not None else math.inf
    dwit: tuple[_DynWitness, float, float, complex] | None = None  # (witness, signed gain, a, eigenvalue)
    if sys.full:
        dw = _find_dyn_witness(sys, lo1, hi1, min(k_max, upper))
        if dw is not None:
            dwit = _checked_dyn(sys, dw, lo1, hi1)
            if dwit is None:
                notes.append("a dynamic witness failed its eigenvalue check")
            elif dwit[0].k < upper:
                upper = dwit[0].k
            else:
                dwit = None
    lower = 0.0
    boxes = solves = 0
    target = (upper / (1.0 + tol)) if math.isfinite(upper) else k_max
    tried_fail: float | None = None
    backoff = max(4.0 * tol, 0.01)
    # branch and bound pays in few dimensions; beyond, a smaller factor is tried instead
    boxes_each = max_boxes if len(names) <= 4 else 1
    for _ in range(16):
        if time.monotonic() > deadline:
            notes.append("time limit reached")
            break
        # one attempt spends at most half the time left: a factor just below the witness can be
        # slow to prove, and a smaller one tried next must still find time
        now = time.monotonic()
        pr = prove_box(_scale_full(sys, target), target * lo1, target * hi1, boxes_each,
                        now + 0.5 * (deadline - now), certify)
        boxes += pr.boxes
        solves += pr.solves
        if pr.witness is not None:
            d = pr.witness
            kk = _kfactor(d, lo1, hi1)
            w2 = _local_shrink(sys, _Witness(kk, d, float(spectral_abscissa(sys, d[None])[0])), lo1, hi1)
            if w2.k < upper:
                wit, upper, dwit = w2, w2.k, None
            target = min(target, upper) / (1.0 + tol)
            tried_fail = None
            continue
        if pr.proved:
            lower = max(lower, target)
            if tried_fail is None or tried_fail <= target * (1 + tol):
                break
            target = math.sqrt(target * tried_fail)
            continue
        notes.append(f"k = {target:.5g} not proved: {pr.note}")
        tried_fail = target if tried_fail is None else min(tried_fail, target)
        if lower > 0:
            if tried_fail <= lower * (1 + 4 * tol):
                break
            target = math.sqrt(lower * tried_fail)
            continue
        # the D-G bound where the sweep failed says how much smaller the box must be
        mu_f = 0.0
        if pr.failed_at is not None and time.monotonic() < deadline:
            try:
                rec = _scale_full(sys, target).recentred(np.zeros(len(names)),
                                                         np.maximum(target * np.abs(lo1), target * np.abs(hi1)))
                mu_f = mu_upper(rec.balanced(), pr.failed_at, rtol=tol)
            except (np.linalg.LinAlgError, ValueError):
                mu_f = 0.0
        if mu_f > 1.0 + tol:
            target = target / mu_f * (1.0 - tol)
        else:
            target = target * (1.0 - backoff)
            backoff = min(3.0 * backoff, 0.5)
    sens: dict[str, float] = {n: 0.0 for n in names + dyn}
    crit = None
    wv: dict[str, float] | None = None
    lam_w: complex | None = None
    ltiw: dict[str, LTIWitness] = {}
    if dwit is not None:
        dw, sg, a_w, lam = dwit
        crit, lam_w = dw.w, lam
        wv = {n: params[n].value(float(d)) for n, d in zip(names, dw.delta, strict=True)}
        for n in dyn:
            b = params[n].width
            ltiw[n] = LTIWitness(sg * b, a_w, math.atan2(dw.gain.imag, dw.gain.real), dw.w)
        if sensitivity:
            sens = _dyn_sensitivity(sys, dw, lo1, hi1, names, dyn)
    elif wit is not None:
        try:
            a, g, lam = spectral_abscissa_grad(sys, wit.delta)
        except np.linalg.LinAlgError:  # an exactly ill-posed witness: det(I - D Delta) = 0, a pole at infinity
            g, lam = np.zeros(len(names)), complex(math.inf, 0.0)
            notes.append("the witness is exactly ill-posed (a pole at infinity): no sensitivity")
        lam_w = lam + shift
        crit = math.inf if math.isinf(lam.real) else abs(lam.imag)
        dv = sys.channel_values(wit.delta)
        if float(np.linalg.det(np.eye(sys.q) - sys.D * dv[None, :])) < 0.0:
            crit = math.inf  # det(I - D Delta) changed sign on the way: the pole came through infinity
        wv = {n: params[n].value(float(d)) for n, d in zip(names, wit.delta, strict=True)}
        ltiw = {n: LTIWitness(0.0, math.inf, 0.0, crit) for n in dyn}
        if sensitivity:
            den = float(g @ wit.delta)
            if abs(den) > 0:
                sens = {n: 100.0 * float(g[j] * wit.delta[j]) / den for j, n in enumerate(names)}
    return StabilityMargin(lower, upper, crit, wv, lam_w, sens, names + dyn, boxes, solves, time.monotonic() - t0,
                           tuple(notes), dynamic=dyn, lti_witness=ltiw)
