"""Worst-case criteria over an uncertain model's box, built on :func:`~.robstab.robstab`.

:func:`worst_decay` brackets the worst-case largest real part (robstab of the shifted model
``A - sigma I``), :func:`damping_cone` is the real ``2n`` matrix stable exactly when every
eigenvalue has damping above ``zeta``, and :func:`worst_mode_damping` brackets the worst-case
damping ratio of one mode (the Dutch roll) over the box.  Split from :mod:`.robstab` (the
margin itself, its proofs and its witness searches), whose box proof, witness directions and
spectral abscissa these reuse.
"""

from __future__ import annotations

import math
import time
from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np
from scipy.optimize import minimize

from ..errors import InputError
from ..threads import one_blas_thread
from .realmu import LFTData
from .robstab import lft_data, prove_box, robstab, sample_directions, spectral_abscissa, spectral_abscissa_grad
from .uncertain import USS, UMat, block, is_dynamic

__all__ = ["worst_decay", "damping_cone", "ModeDamping", "worst_mode_damping"]


@one_blas_thread
def worst_decay(model: USS | UMat, *, k: float = 1.0, rtol: float = 1e-3, time_limit: float = 60.0
                ) -> tuple[float, float, Mapping[str, float]]:
    """The worst-case decay over the box at factor ``k``: ``(proved, witnessed, witness)``.

    ``proved``: every member has all eigenvalues with ``Re < proved`` (the robust stability margin
    of ``A - proved I`` is at least ``k``, :func:`robstab` with ``shift``); ``witnessed``: the
    largest real part at ``witness``, a member of the box (local maximization from the vertices
    and Sobol' points of the box).  ``witnessed <= max Re <= proved``; a bisection on the shift
    narrows the gap to ``rtol`` of the larger magnitude.

    Parameters
    ----------
    model : USS or UMat
        The uncertain model (its state matrix is analysed).
    k : float
        Scaling of the declared ranges about the nominal.
    rtol : float
        Relative width at which the bisection stops.
    time_limit : float
        [s]; past it no further shift is proved (the last proved one is returned).

    Returns
    -------
    tuple of (float, float, mapping of str to float)
        ``(proved, witnessed, witness)``, rates in 1/s.
    """
    t0 = time.monotonic()
    sys, params = lft_data(model)
    names = sys.names
    lo1 = np.array([params[n].delta_range[0] for n in names]) * k
    hi1 = np.array([params[n].delta_range[1] for n in names]) * k
    pts = sample_directions(len(names), lo1, hi1, 64)
    al = spectral_abscissa(sys, pts)
    d0 = pts[int(np.argmax(al))]

    def f(d: np.ndarray) -> tuple[float, np.ndarray]:
        a, g, _ = spectral_abscissa_grad(sys, d)
        return -a, -g

    r = minimize(f, d0, jac=True, method="L-BFGS-B", bounds=list(zip(lo1, hi1, strict=True)))
    d1 = np.clip(r.x, lo1, hi1)
    a1 = float(spectral_abscissa(sys, d1[None])[0])
    wd, best = (d1, a1) if a1 >= float(al.max()) else (d0, float(al.max()))
    witness = {n: params[n].value(float(x)) for n, x in zip(names, wd, strict=True)}

    def proved(sigma: float) -> bool:
        if time.monotonic() - t0 > time_limit:
            return False
        shifted, _ = lft_data(model, sigma)
        if float(np.linalg.eigvals(shifted.A).real.max()) >= 0.0:
            return False
        return prove_box(shifted, lo1, hi1, 64, t0 + time_limit).proved

    gap = max(abs(best), 1e-3)
    lo_s, hi_s = best, best + 0.05 * gap
    while not proved(hi_s):
        lo_s, hi_s = hi_s, hi_s + 2.0 * (hi_s - lo_s)
        if time.monotonic() - t0 > time_limit:
            return math.inf, best, witness
    while hi_s - lo_s > rtol * max(abs(hi_s), abs(lo_s), 1e-9) and time.monotonic() - t0 < time_limit:
        mid = 0.5 * (lo_s + hi_s)
        if proved(mid):
            hi_s = mid
        else:
            lo_s = mid
    return hi_s, best, witness


def damping_cone(model: USS | UMat, zeta: float) -> UMat:
    """The real ``2n`` matrix whose stability means every eigenvalue of ``A`` has damping ratio ``> zeta``.

    With ``theta = arcsin(zeta)``, ``[[cos(theta) A, -sin(theta) A], [sin(theta) A, cos(theta) A]]``
    has the eigenvalues ``exp(+-j theta) lambda`` of ``A``: all in the open left half-plane iff
    every ``lambda`` lies in the sector ``|arg(-lambda)| < pi/2 - theta``, i.e. ``zeta(lambda) > zeta``
    (real ``lambda < 0`` included).  ``robstab(damping_cone(model, zeta))`` is then the margin of
    the damping requirement (Gutman & Jury's rotation; each parameter occurs twice as often).
    """
    if not (0.0 <= zeta < 1.0):
        raise InputError("zeta must lie in [0, 1)", key="zeta", value=zeta)
    A = model.lft() if isinstance(model, USS) else model
    dyn = [n for n, p in getattr(A, "params", {}).items() if is_dynamic(p)]
    if dyn:  # the cone is a statement about a real state matrix
        raise InputError("this analysis takes real parameters only (robstab handles dynamic elements)",
                         key=dyn[0], value=A.params[dyn[0]])
    th = math.asin(zeta)
    c, s = math.cos(th), math.sin(th)
    out = block([[c * A, -s * A], [s * A, c * A]])
    assert isinstance(out, UMat)
    return out


@dataclass(frozen=True)
class ModeDamping:
    """Worst-case damping ratio of one mode (e.g. the Dutch roll) over a box: a bracket.

    Attributes
    ----------
    proved : float
        Every eigenvalue of every member has damping ratio ``> proved`` (:func:`damping_cone` at
        ``proved`` has margin ``>= k``): a proof, for every mode together, hence for this one.
    witnessed : float
        The mode's damping ratio at ``witness`` (a member of the box), tracked from its nominal
        eigenvalue: ``proved <= worst-case damping of the mode <= witnessed``.
    witness : dict of str to float
    eigenvalue : complex
        The mode's eigenvalue at the witness.
    nominal : complex
        The mode's nominal eigenvalue.
    note : str
        When another mode is less damped than this one, ``proved`` is that mode's bound, and the
        bracket is wide: the note says so.
    """

    proved: float
    witnessed: float
    witness: Mapping[str, float]
    eigenvalue: complex
    nominal: complex
    note: str = ""


def _zeta(lam: complex) -> float:
    return float(-lam.real / abs(lam)) if abs(lam) > 0 else 1.0


def _tracked(sys: LFTData, d: np.ndarray, lam0: complex, steps: int = 8) -> complex:
    """The eigenvalue continued from ``lam0`` (nominal) along the segment 0 -> ``d`` (nearest at each step)."""
    lam = lam0
    for t in np.linspace(0.0, 1.0, steps + 1)[1:]:
        ev = np.linalg.eigvals(sys.state_matrix(t * d))
        ev = ev[ev.imag >= 0] if lam.imag >= 0 else ev
        lam = complex(ev[int(np.argmin(np.abs(ev - lam)))])
    return lam


@one_blas_thread
def worst_mode_damping(model: USS | UMat, near: complex, *, k: float = 1.0, rtol: float = 0.01,
                       time_limit: float = 60.0) -> ModeDamping:
    """Worst-case damping ratio of the mode nearest ``near`` at the nominal (e.g. the Dutch roll).

    Parameters
    ----------
    model : USS or UMat
    near : complex
        Where the mode is at the nominal (its eigenvalue, or close to it).
    k : float
        Factor of the declared ranges (1: the declared box).
    rtol : float
        Relative width at which the bisection of the proved bound stops.
    time_limit : float
        Seconds for the whole bracket.

    Returns
    -------
    ModeDamping
        ``witnessed``: the smallest damping of the tracked mode found by a search over the
        vertices and Sobol' points of the box and a local minimization (L-BFGS-B, finite
        differences), each point's eigenvalue continued from the nominal (no mode swap); ``proved``:
        the largest ``zeta`` with ``robstab(damping_cone(model, zeta)).lower >= k`` (bisection), valid
        for every mode, so a lower bound of this one's worst case.
    """
    t0 = time.monotonic()
    sys, params = lft_data(model)
    names = sys.names
    ev0 = np.linalg.eigvals(sys.state_matrix(np.zeros(len(names))))
    lam0 = complex(ev0[int(np.argmin(np.abs(ev0 - complex(near))))])
    if lam0.imag < 0:
        lam0 = lam0.conjugate()
    lo1 = np.array([params[n].delta_range[0] for n in names]) * k
    hi1 = np.array([params[n].delta_range[1] for n in names]) * k
    pts = sample_directions(len(names), lo1, hi1, 64)
    z = np.array([_zeta(_tracked(sys, d, lam0)) for d in pts])
    d0 = pts[int(np.argmin(z))]
    r = minimize(lambda d: _zeta(_tracked(sys, np.clip(d, lo1, hi1), lam0)), d0, method="L-BFGS-B",
                 bounds=list(zip(lo1, hi1, strict=True)), options={"maxiter": 60})
    d1 = np.clip(r.x, lo1, hi1)
    wd = d1 if _zeta(_tracked(sys, d1, lam0)) <= float(z.min()) else d0
    lam_w = _tracked(sys, wd, lam0)
    zw = _zeta(lam_w)
    witness = {n: params[n].value(float(x)) for n, x in zip(names, wd, strict=True)}

    def proved(zeta: float) -> bool:
        left = time_limit - (time.monotonic() - t0)
        if left <= 0 or zeta <= 0.0:
            return zeta <= 0.0 and robstab(model, k_max=k, time_limit=max(left, 1.0)).lower >= k
        return robstab(damping_cone(model, zeta), k_max=k, time_limit=left).lower >= k

    lo_z, hi_z = 0.0, zw
    if not proved(0.0):
        return ModeDamping(-math.inf, zw, witness, lam_w, lam0, "the box is not proved stable")
    while hi_z - lo_z > rtol * max(hi_z, 1e-9) and time.monotonic() - t0 < time_limit:
        mid = 0.5 * (lo_z + hi_z)
        if proved(mid):
            lo_z = mid
        else:
            hi_z = mid
    note = ""
    others = [e for e in ev0 if abs(e - lam0) > 1e-9 * max(1.0, abs(lam0)) and abs(e - lam0.conjugate()) > 1e-9]
    if others and min(_zeta(complex(e)) for e in others) < _zeta(lam0):
        note = ("another mode is less damped than this one at the nominal: the proved bound covers every "
                "mode and may be that mode's")
    return ModeDamping(lo_z, zw, witness, lam_w, lam0, note)
