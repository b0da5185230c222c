"""The declared box's margin over the whole fill x dihedral envelope: a bracket by the factor ``k``.

The proofs are :mod:`.envelope_mu`'s (:func:`~.envelope_mu.prove_envelope`, stability or, with
``test = "aperiodic"``, ``det(-A) > 0``); this module chooses the boxes and finds the witnesses.
The declared ranges are scaled about nominal by ``k`` (:func:`~.margin.scaled_ranges`, a damping
ratio floored at 0; a declared box that would need clipping at ``k <= 1`` is never reported
proved), the envelope kept at full range; the bracket is ``[lower proved, upper witnessed]`` as
:func:`~.robstab.robstab`'s.  The vertex rays of :func:`_vertex_witness` come first; then
``k = 1``; when it is neither proved nor refuted, :data:`LADDER` upwards, each factor with all
the time left, and at the end a global search for a witness (:func:`global_witness`:
differential evolution; evidence of points, the bracket's upper side).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field

import numpy as np

from ..design.schema import Design
from ..design.schema.envelope import Envelope
from ..errors import InputError
from ..plant import Plant
from ..threads import one_blas_thread
from .box import ParameterBox
from .envelope_mu import SEQUENTIAL, EnvelopeProof, Status, Test, crossed, prove_envelope, rightmost
from .family import ClosedLoopFamily, CustomFamily
from .margin import box_distance, declared_ranges, scaled_ranges

__all__ = ["LADDER", "GLOBAL_SEARCH_SHARE", "VERTEX_SHARE", "VERTEX_GRID", "MarginTrial", "EnvelopeRobustMargin",
           "global_witness", "envelope_robust_margin", "envelope_aperiodic_margin"]

#: Share of :func:`envelope_robust_margin`'s time for its global witness search when ``k = 1`` is undecided.
GLOBAL_SEARCH_SHARE = 0.15
#: Largest share of :func:`envelope_robust_margin`'s time for its vertex rays, run first.
VERTEX_SHARE = 0.1
#: Fractions of each envelope coordinate's range where :func:`_vertex_witness` starts its rays.
VERTEX_GRID = (0.125, 0.375, 0.625, 0.875)
#: Factors tried upwards when ``k = 1`` is neither proved nor refuted (:func:`envelope_robust_margin`).
LADDER = (0.25, 0.375, 0.5, 0.75)


@dataclass(frozen=True)
class MarginTrial:
    """One scaled box tried: its factor ``k``, outcome, cells and time."""

    k: float
    status: Status
    cells: int
    elapsed: float
    note: str = ""


@dataclass(frozen=True)
class EnvelopeRobustMargin:
    """Robust stability margin of the declared box over the whole envelope (proof, not grid).

    Attributes
    ----------
    lower : float
        Largest factor ``k`` whose whole box (envelope x declared ranges scaled by ``k``) is proved
        stable (0 if none).
    upper : float
        Smallest factor at which a witness was found (``inf`` if none).
    witness : dict or None
        The witness's parameter values (fill, dihedral [rad], declared parameters in box units).
    eigenvalue : complex or None
        Its rightmost eigenvalue; :attr:`critical_frequency` is its imaginary part.
    sensitivity : dict
        Percent change of the margin per percent change of each declared range at the witness
        (``100 g_i d_i / (g . d)``, ``g`` the gradient of the largest real part), as robstab's.
    trials : tuple of MarginTrial
    ranges : dict
        The declared ranges ``name -> (nominal, lower, upper)`` (``k = 1``).
    elapsed : float
    statement : str
    """

    lower: float
    upper: float
    witness: dict[str, float] | None
    eigenvalue: complex | None
    sensitivity: dict[str, float]
    trials: tuple[MarginTrial, ...]
    ranges: dict[str, tuple[float, float, float]]
    elapsed: float
    statement: str
    envelope: dict[str, tuple[float, float]] = field(default_factory=dict)
    test: Test = "stability"

    @property
    def critical_frequency(self) -> float:
        """``|Im|`` of the witness eigenvalue [rad/s] (NaN without a witness)."""
        return abs(self.eigenvalue.imag) if self.eigenvalue is not None else math.nan

    def summary(self) -> str:
        """One line."""
        up = "no witness found" if math.isinf(self.upper) else f"witness at k = {self.upper:.4g}"
        if self.eigenvalue is not None:
            up += f" (Re {self.eigenvalue.real:+.3g} 1/s, w = {self.critical_frequency:.3g} rad/s)"
        what = "envelope robust margin" if self.test == "stability" else "envelope aperiodic margin (det(-A) > 0)"
        return (f"{what}: proved k >= {self.lower:.4g} over the whole envelope, {up}; "
                f"{len(self.trials)} boxes, {self.elapsed:.1f} s")


def _sensitivity(family: ClosedLoopFamily, names: Sequence[str], theta: Mapping[str, float],
                 ranges: Mapping[str, tuple[float, float, float]]) -> dict[str, float]:
    """``100 g_i d_i / (g . d)`` at the witness, ``g`` by central differences of the largest real part."""
    keys = list(names)
    base = np.array([theta[n] for n in keys])

    def alpha(x: np.ndarray) -> float:
        return rightmost(family, keys, x)[0]

    out: dict[str, float] = {}
    contrib = {}
    for i, n in enumerate(keys):
        if n not in ranges:
            continue
        q0, lo, hi = ranges[n]
        h = 1e-6 * max(hi - lo, 1e-12)
        xp, xm = base.copy(), base.copy()
        xp[i] += h
        xm[i] -= h
        g = (alpha(xp) - alpha(xm)) / (2 * h)
        contrib[n] = g * (base[i] - q0)
    tot = sum(contrib.values())
    if tot == 0 or not math.isfinite(tot):
        return out
    return {n: 100.0 * c / tot for n, c in contrib.items()}


def global_witness(family: ClosedLoopFamily | CustomFamily, base: ParameterBox,
                   ranges: Mapping[str, tuple[float, float, float]],
                   k: float, time_limit: float, seed: int = 1, vertices: bool = True
                   ) -> tuple[dict[str, float], complex] | None:
    """An unstable point of the envelope x the declared box scaled by ``k``, as near the nominal as found.

    First (unless ``vertices`` is False) the vertex rays of :func:`_vertex_witness` (the declared
    parameters at a vertex of the scaled box, signed by each mode's eigenvalue sensitivities, from
    a grid of the envelope); then, in the box of the best of them, differential evolution
    (scipy, seeded; Storn & Price 1997) maximizes the largest real part of the closed loop
    (:meth:`~.family.ClosedLoopFamily.point`, the one assembly) over the box and stops at the
    first point with ``Re > 1e-9``.  From there the declared parameters are bisected towards
    their nominals (fill and dihedral kept) to the least unstable multiple of the deviation; the
    search is then repeated in the box of that point's ``k`` (:func:`~.margin.box_distance`)
    shrunk by 0.1 %, until a search finds nothing or ``time_limit`` s are spent.  Evidence of
    points only: the upper side of a bracket, never a proof.  None when no unstable point is
    found.
    """
    t_end = time.monotonic() + max(time_limit, 0.0)
    found = _vertex_witness(family, base, ranges, k, t_end) if vertices else None
    if found is not None:
        k = 0.999 * box_distance(ranges, found[0])
    while time.monotonic() < t_end:
        w = _unstable_point(family, base, ranges, k, t_end, seed)
        if w is None:
            break
        kw = box_distance(ranges, w[0])
        if found is not None and kw >= box_distance(ranges, found[0]):
            break
        found, k = w, 0.999 * kw
    return found


def _vertex_witness(family: ClosedLoopFamily | CustomFamily, base: ParameterBox,
                    ranges: Mapping[str, tuple[float, float, float]],
                    k_max: float, t_end: float, aperiodic: bool = False) -> tuple[dict[str, float], complex] | None:
    """Unstable vertices of the declared box along rays from the nominal, the nearest found.

    A parameter that enters the closed loop affinely with rank one (a derivative factor, the gain
    scatter) enters ``det(s I - A)`` affinely (``det(Y + z u v') = det Y (1 + z v' Y^-1 u)``); for
    fixed other parameters, ``det(-A)`` on a box of them is a convex combination of its values at
    the vertices (the argument of :mod:`.lowband`, test D), so the first real root to reach ``s =
    0`` as the box grows does so at a vertex.  Complex pairs have no such property, but a
    vertex signed by the first-order sensitivities of the pair's real part is the classical first
    guess (Ferreres 1999, ch. 6: the vertex of the linearized problem).  So, at each point of a
    :data:`VERTEX_GRID` of the envelope and for each mode of the nominal there, the parameters go
    to the side that increases that mode's real part (``Re(w' dA v / w' v)``, left and right
    eigenvectors, ``dA`` by central differences), and the smallest ``k`` whose vertex of that
    sign is unstable is found along the ray (eight steps up to the best ``k`` so far, then 20
    bisections).  The best sign pattern is improved by single flips, then its envelope point by a
    short Nelder-Mead search.  Evidence of points only, as :func:`global_witness`; None when no
    ray below ``k_max`` meets an unstable point.  ``aperiodic``: a point with ``det(-A) <= 0``
    instead (:func:`~.envelope_mu.crossed`), the upper side of :func:`envelope_aperiodic_margin`.
    """
    from scipy.linalg import eig
    from scipy.optimize import minimize

    env = base.names
    pnames = list(ranges)
    names = tuple(env) + tuple(pnames)
    nominal = [ranges[n][0] for n in pnames]
    best_k, best_e = k_max, 0j
    found: dict[str, float] | None = None

    def vertex(e: Sequence[float], sigma: Sequence[int], k: float) -> list[float]:
        scaled, _ = scaled_ranges(ranges, k)
        return list(e) + [scaled[n][0] if s < 0 else (scaled[n][1] if s > 0 else q)
                          for n, s, q in zip(pnames, sigma, nominal, strict=True)]

    def ray(e: Sequence[float], sigma: Sequence[int]) -> float:
        nonlocal best_k, found, best_e
        cap = best_k
        prev = 0.0
        for j in range(1, 9):
            kk = cap * j / 8
            if crossed(family, names, vertex(e, sigma, kk), aperiodic)[0]:
                break
            prev = kk
        else:
            return math.inf
        lo, hi = prev, kk
        for _ in range(20):
            mid = 0.5 * (lo + hi)
            if crossed(family, names, vertex(e, sigma, mid), aperiodic)[0]:
                hi = mid
            else:
                lo = mid
        x = vertex(e, sigma, hi)
        bad, lam = crossed(family, names, x, aperiodic)
        point = dict(zip(names, (float(v) for v in x), strict=True))
        kw = box_distance(ranges, point)
        if bad and kw < best_k:
            best_k, found, best_e = kw, point, lam
        return kw

    def signs(e: Sequence[float]) -> list[tuple[int, ...]]:
        x0 = list(e) + nominal
        A0, _ = family.point(names, tuple(x0))
        lam, wl, vr = eig(A0, left=True, right=True)
        grads = np.zeros((len(pnames), len(lam)))
        for i, n in enumerate(pnames):
            q0, lo, hi = ranges[n]
            h = 1e-6 * max(hi - lo, 1e-12)
            xp, xm = list(x0), list(x0)
            xp[len(env) + i] += h
            xm[len(env) + i] -= h
            Ap, _ = family.point(names, tuple(xp))
            Am, _ = family.point(names, tuple(xm))
            if Ap.shape != A0.shape or Am.shape != A0.shape:
                continue  # the structure changes here: that parameter stays at its nominal
            dA = (Ap - Am) / (2 * h)
            for j in range(len(lam)):
                den = wl[:, j].conj() @ vr[:, j]
                if abs(den) > 0:
                    grads[i, j] = float(np.real(wl[:, j].conj() @ dA @ vr[:, j] / den))
        order = [j for j in np.argsort(-lam.real) if lam[j].imag >= 0]
        out: list[tuple[int, ...]] = []
        for j in order:
            sg = tuple(int(np.sign(g)) for g in grads[:, j])
            if any(sg) and sg not in out:
                out.append(sg)
        return out

    grid = [tuple(lo + f * (hi - lo) for f in (VERTEX_GRID if hi > lo else (0.0,)))
            for lo, hi in zip(base.lower, base.upper, strict=True)]
    tried: list[tuple[float, tuple[float, ...], tuple[int, ...]]] = []
    try:
        for e in itertools.product(*grid):
            for sg in signs(e):
                if time.monotonic() > t_end:
                    break
                tried.append((ray(e, sg), e, sg))
        if found is None:
            return None
        _, e, sg = min(tried)
        improved = True
        while improved and time.monotonic() < t_end:
            improved = False
            for i in range(len(sg)):
                if time.monotonic() > t_end:
                    break
                flip = sg[:i] + (-sg[i] if sg[i] else 1,) + sg[i + 1:]
                k0 = best_k
                if ray(e, flip) < k0:
                    sg, improved = flip, True

        def g(y: np.ndarray) -> float:
            if time.monotonic() > t_end:
                return best_k
            ey = [min(max(v, lo), hi) for v, lo, hi in zip(y, base.lower, base.upper, strict=True)]
            return min(ray(ey, sg), k_max)

        minimize(g, np.array(e, dtype=float), method="Nelder-Mead", options={"maxfev": 40})
    except (ValueError, np.linalg.LinAlgError):
        pass
    return None if found is None else (found, best_e)


def _unstable_point(family: ClosedLoopFamily | CustomFamily, base: ParameterBox,
                    ranges: Mapping[str, tuple[float, float, float]],
                    k: float, t_end: float, seed: int) -> tuple[dict[str, float], complex] | None:
    """One search of :func:`global_witness`: the first unstable point found in the box at ``k``, moved along its ray."""
    from scipy.optimize import differential_evolution

    scaled, _ = scaled_ranges(dict(ranges), k)
    box = base.with_parameters(scaled)
    names = box.names
    best_a, best_x, best_e = -math.inf, np.zeros(len(names)), 0j

    def f(x: np.ndarray) -> float:
        nonlocal best_a, best_x, best_e
        a, e = rightmost(family, names, x)
        if a > best_a:
            best_a, best_x, best_e = a, np.array(x, dtype=float), e
        return -a

    def stop(intermediate_result: object) -> bool:
        return best_a > 1e-9 or time.monotonic() > t_end

    try:
        differential_evolution(f, list(zip(box.lower, box.upper, strict=True)), maxiter=200, popsize=10,
                               seed=seed, tol=0.0, polish=False, callback=stop)
    except (ValueError, np.linalg.LinAlgError):
        pass
    if not best_a > 1e-9:
        return None
    x0 = best_x
    nominal = np.array([ranges[n][0] if n in ranges else float(x0[i]) for i, n in enumerate(names)])
    lo, hi, e_hi = 0.0, 1.0, best_e
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        a, e = rightmost(family, names, nominal + mid * (x0 - nominal))
        if a > 1e-9:
            hi, e_hi = mid, e
        else:
            lo = mid
    x = nominal + hi * (x0 - nominal)
    return dict(zip(names, (float(v) for v in x), strict=True)), e_hi


def _margin_setup(plant: Plant, design: Design, names: Sequence[str] | None
                  ) -> tuple[Envelope, dict[str, tuple[float, float, float]], ClosedLoopFamily, ParameterBox]:
    """The envelope, the declared ranges, the closed-loop family and the fill x dihedral box of a margin."""
    env = design.envelope
    if env is None:
        raise InputError("the design has no [envelope]", file=str(design.file), key="envelope")
    ranges = declared_ranges(design, names)
    fam = ClosedLoopFamily(plant, design, tanks=tuple(env.tanks), formulation=design.formulation)
    return env, dict(ranges), fam, ParameterBox.fill_dihedral(env.fill_range, env.dihedral_range)


def _scaled_box(base: ParameterBox, ranges: Mapping[str, tuple[float, float, float]], k: float,
                trials: list[MarginTrial]) -> ParameterBox | None:
    """The envelope x the declared box scaled by ``k``; None (and a trial saying why) when the
    scaling would clip a declared range at ``k <= 1``: the box analysed would be smaller than the
    declared one, never a proof of it."""
    scaled, clipped = scaled_ranges(ranges, k)
    if clipped and k <= 1.0:
        trials.append(MarginTrial(k, "inconclusive", 0, 0.0, f"declared range clipped: {', '.join(clipped)}"))
        return None
    return base.with_parameters(scaled)


def _vertex_start(fam: ClosedLoopFamily, base: ParameterBox, ranges: Mapping[str, tuple[float, float, float]],
                  k_max: float, until: float, trials: list[MarginTrial], what: str, aperiodic: bool = False
                  ) -> tuple[float, dict[str, float] | None, complex | None]:
    """The bracket's first upper side from the vertex rays, recorded as a trial: ``(k, point, eigenvalue)``."""
    t = time.monotonic()
    vw = _vertex_witness(fam, base, ranges, k_max, until, aperiodic=aperiodic)
    if vw is None:
        return math.inf, None, None
    k = box_distance(ranges, vw[0])
    trials.append(MarginTrial(k_max, "violated", 0, time.monotonic() - t, f"{what} = {k:.4g} (vertex rays)"))
    return k, vw[0], vw[1]


def _proof_trial(pr: EnvelopeProof, ranges: Mapping[str, tuple[float, float, float]], k: float,
                 trials: list[MarginTrial], what: str) -> tuple[float, dict[str, float], complex | None] | None:
    """Record one proof as a trial; its witness as ``(k, point, eigenvalue)`` when refuted."""
    w = pr.witness
    out = None
    note = ""
    if pr.status == "violated" and w is not None and w.witness is not None:
        kw = max(box_distance(ranges, w.witness), 1e-12)
        note = f"{what} = {kw:.4g}"
        out = (kw, w.witness, w.eigenvalue)
    trials.append(MarginTrial(k, pr.status, len(pr.cells), pr.elapsed, note))
    return out


@one_blas_thread
def envelope_robust_margin(plant: Plant, design: Design, names: Sequence[str] | None = None, *,
                           k_max: float = 1.5, tol: float = 0.1, time_limit: float = 120.0,
                           max_depth: int = 10, low_band: bool = True,
                           executor: Executor | None = None, sequential: bool = SEQUENTIAL) -> EnvelopeRobustMargin:
    """Bracket the declared box's stability margin over the whole fill x dihedral envelope.

    The vertex rays of :func:`_vertex_witness` come first (at most :data:`VERTEX_SHARE` of the
    time): a witness at ``k <= 1`` refutes the declared box without a proof.  Otherwise ``k = 1``
    is decided first (half the time left); when it is neither proved nor refuted the factors
    of :data:`LADDER` are tried upwards, each with all the time left, up to the first not proved;
    the bracket is then narrowed by bisection (towards ``k_max`` when ``k = 1`` is proved) while
    time is left, to a relative width ``tol``.  When ``k = 1`` was undecided, those proofs leave
    :data:`GLOBAL_SEARCH_SHARE` of the time to a global search for a witness in the box at
    ``k_max`` or just inside the vertex witness (:func:`global_witness`, differential evolution),
    the bracket's upper side.  Every lower bound is a
    proof over the whole envelope (:func:`~.envelope_mu.prove_envelope`, ``low_band`` passed on), every upper
    bound a witness.  ``executor``: each box's cells are decided on it; ``low_band`` and
    ``sequential`` are passed on (:func:`~.envelope_mu.prove_envelope`).

    Raises
    ------
    InputError
        If the design has no envelope or declares no parameter of the linear model.
    """
    env, ranges, fam, base = _margin_setup(plant, design, names)
    t0 = time.monotonic()
    deadline = t0 + time_limit
    trials: list[MarginTrial] = []
    lower = 0.0
    # the vertex rays first (seconds): a witness inside the declared box refutes k = 1 at once,
    # and one outside it caps the factors tried
    upper, wit, lam = _vertex_start(fam, base, ranges, k_max, t0 + VERTEX_SHARE * time_limit, trials, "witness at k")

    def run(k: float, share: float = 0.5) -> Status:
        nonlocal upper, wit, lam
        box = _scaled_box(base, ranges, k, trials)
        if box is None:
            return "inconclusive"
        left = end - time.monotonic()
        # k = 1 may take half the budget, each later factor its share of what is left
        pr = prove_envelope(fam, box, max_depth=max_depth, time_limit=max(share * left, 1.0), low_band=low_band,
                            executor=executor, sequential=sequential)
        w = _proof_trial(pr, ranges, k, trials, "witness at k")
        if w is not None and w[0] < upper:
            upper, wit, lam = w
        return pr.status

    end = deadline
    s1 = "violated" if upper <= 1.0 else run(1.0)
    hi = k_max if s1 == "certified" else min(1.0, upper)
    search = s1 == "inconclusive"
    if search:
        # the proofs below leave GLOBAL_SEARCH_SHARE of the time to the witness search at the end
        end = deadline - GLOBAL_SEARCH_SHARE * time_limit
    if s1 == "certified":
        lower = 1.0
    elif upper > 1.0:
        # k = 1 undecided, no witness in it: climb from a small box (cheap proofs first, each with all
        # the time left) so that the time ends on the largest box proved, not on halved budgets
        for k in LADDER:
            if time.monotonic() > end - 1.0 or k >= hi:
                break
            s = run(k, share=1.0)
            if s != "certified":
                hi = min(hi, k)
                break
            lower = k
    while time.monotonic() < end - 1.0:
        top = min(hi, upper)
        if top - lower <= tol * max(top, 1e-9) and math.isfinite(top):
            break
        k = top if (s1 == "certified" and not trials[1:] and math.isinf(upper)) else 0.5 * (lower + top)
        if k <= lower:
            break
        s = run(k)
        if s == "certified":
            lower = k
            if k >= k_max:
                break
        else:
            hi = k
    if search and time.monotonic() < deadline - 1.0:
        # the bracket's upper side: a global search of the box at k_max for an unstable point
        # (evidence of points, a witness when unstable), moved towards the nominal
        t1 = time.monotonic()
        k_gw = min(k_max, 0.999 * upper)
        gw = global_witness(fam, base, ranges, k_gw, deadline - t1 - 0.5, vertices=False)
        if gw is not None and box_distance(ranges, gw[0]) < upper:
            upper, wit, lam = box_distance(ranges, gw[0]), gw[0], gw[1]
            trials.append(MarginTrial(k_gw, "violated", 0, time.monotonic() - t1,
                                      f"witness at k = {upper:.4g} (global search, differential evolution)"))
        else:
            trials.append(MarginTrial(k_gw, "inconclusive", 0, time.monotonic() - t1,
                                      "global search (differential evolution): no nearer unstable point found"))
    sens = _sensitivity(fam, tuple(wit), wit, ranges) if wit is not None else {}
    stmt = (f"every member of the fill x dihedral envelope x the declared box scaled by {lower:.4g} is proved "
            f"stable (interval enclosure per cell, remainder as a complex full block, mixed mu < 1 on the whole "
            f"frequency axis); parameters: {', '.join(ranges)}")
    return EnvelopeRobustMargin(lower, upper, wit, lam, sens, tuple(trials), dict(ranges), time.monotonic() - t0,
                                stmt, {"fill": env.fill_range, "dihedral": env.dihedral_range})


@one_blas_thread
def envelope_aperiodic_margin(plant: Plant, design: Design, names: Sequence[str] | None = None, *,
                              k_max: float = 1.5, tol: float = 0.02, time_limit: float = 120.0,
                              max_depth: int = 24, executor: Executor | None = None,
                              sequential: bool = SEQUENTIAL) -> EnvelopeRobustMargin:
    """Bracket the factor of the declared box up to which no member has a real root at ``s = 0``.

    The lower side is a proof over the whole fill x dihedral envelope that ``det(-A) > 0`` for
    every member (:func:`~.envelope_mu.prove_envelope` with ``test = "aperiodic"``, :mod:`.aperiodic`): no
    aperiodic (spiral) divergence.  It says nothing about oscillatory instability, which
    :func:`envelope_robust_margin` decides.  The upper side is a point with ``det(-A) <= 0``
    from the vertex rays of :func:`_vertex_witness` (at most :data:`VERTEX_SHARE` of the time;
    evidence of points).  ``k = 1`` first, then bisection between the proved factor and the
    witness (or ``k_max``) to a relative width ``tol``, each box with all the time left; a box
    not decided in time counts as not proved.  Same result type as
    :func:`envelope_robust_margin` (``test = "aperiodic"``).

    Raises
    ------
    InputError
        If the design has no envelope or declares no parameter of the linear model.
    """
    env, ranges, fam, base = _margin_setup(plant, design, names)
    t0 = time.monotonic()
    deadline = t0 + time_limit
    trials: list[MarginTrial] = []
    lower = 0.0
    upper, wit, lam = _vertex_start(fam, base, ranges, k_max, t0 + VERTEX_SHARE * time_limit, trials,
                                    "det(-A) <= 0 at k", aperiodic=True)

    def run(k: float) -> Status:
        nonlocal upper, wit, lam
        box = _scaled_box(base, ranges, k, trials)
        if box is None:
            return "inconclusive"
        pr = prove_envelope(fam, box, max_depth=max_depth, time_limit=max(deadline - time.monotonic(), 1.0),
                            executor=executor, sequential=sequential, test="aperiodic")
        w = _proof_trial(pr, ranges, k, trials, "det(-A) <= 0 at k")
        if w is not None and w[0] < upper:
            upper, wit, lam = w
        return pr.status

    hi = min(k_max, upper)
    k = 1.0 if upper > 1.0 else 0.5 * upper
    while time.monotonic() < deadline - 1.0 and k > lower:
        if run(k) == "certified":
            lower = k
        else:
            hi = min(hi, k)
        top = min(hi, upper)
        if top - lower <= tol * max(top, 1e-9):
            break
        k = 0.5 * (lower + top)
    sens = _sensitivity(fam, tuple(wit), wit, ranges) if wit is not None else {}
    stmt = (f"every member of the fill x dihedral envelope x the declared box scaled by {lower:.4g} is proved to "
            f"have det(-A) > 0 (no real root at s = 0: no aperiodic divergence; interval enclosure per cell, "
            f"rank-one coordinates at their vertices, a preconditioned nonsingularity test); parameters: "
            f"{', '.join(ranges)}")
    return EnvelopeRobustMargin(lower, upper, wit, lam, sens, tuple(trials), dict(ranges), time.monotonic() - t0,
                                stmt, {"fill": env.fill_range, "dihedral": env.dihedral_range}, "aperiodic")
