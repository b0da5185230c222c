"""Robust stability margin over declared uncertain parameters, in the manner of MATLAB ``robstab``.

The declared ranges (a design's ``[uncertainty]`` table) are scaled about their nominal values
by a factor ``k``: parameter ``q`` spans ``[q0 - k (q0 - q_lo), q0 + k (q_hi - q0)]`` (clipped
to the parameter's physical range, e.g. a slosh damping ratio >= 0), over the whole
fuel-fraction x dihedral envelope.  The margin is bracketed by two numbers:

``lower``
    the largest ``k`` tried whose certificate map (:func:`~.bnb.certificate_map`) is certified in
    every cell: a *proof* that every member of the scaled box meets the criterion;
``upper``
    the smallest ``k`` that contains a *witness*, a parameter point where the criterion is
    broken (computed eigenvalues; the witness and its eigenvalue are returned).  A witness
    found at a scaled box ``k`` is a point of every box with ``k' >= k_w``, its own normalized
    distance from the nominal (the largest ``|q - q0|`` over the declared deviation on its
    side), so ``upper = k_w``.

A bisection between the last certified and the first uncertified factor narrows the bracket to
``tol``; inconclusive maps lower nothing and prove nothing (they end the certified side), and
when the bracket has no witness yet, factors growing by 25 % up to ``k_max`` are tried for one.  As for
``robstab``, ``lower >= 1`` means the declared uncertainty is covered with margin ``lower``, and
``upper < 1`` that the declared uncertainty contains a violation.  Derivative factors are
``1 + delta`` of the design file's fractions ``delta`` (:mod:`yawdamper.design.schema.uncertainty`).

References
----------
MathWorks, *Robust Control Toolbox*, ``robstab`` (stability margin: lower and upper bounds on
the largest normalized uncertainty for which the system stays stable, with the destabilizing
perturbation at the upper bound); Zhou, Doyle & Glover, *Robust and Optimal Control*,
Prentice Hall 1996, ch. 10 (the structured singular value as a stability margin).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

from ..derivatives import DERIVATIVE_NAMES
from ..design.schema import Design
from ..errors import InputError
from ..plant import Plant
from ..progress import Progress
from ..threads import one_blas_thread
from .bnb import CertificateMap, Criterion, certificate_map, map_family
from .box import PARAMETERS, POSITIVE_PARAMETERS, ParameterBox
from .family import CustomFamily

__all__ = ["MarginStep", "RobustMargin", "robust_margin", "family_margin", "LINEAR_PARAMETERS"]

#: Uncertain parameters the linear closed loop depends on (the others, e.g. the servo rate
#: limit, act only in the nonlinear simulation and have no margin here).
LINEAR_PARAMETERS = tuple(n for n in PARAMETERS if n not in ("fill", "dihedral"))


@dataclass(frozen=True)
class MarginStep:
    """One certificate map of the search.

    Attributes
    ----------
    k : float
        Scale factor of the declared ranges.
    verdict : {"certified", "violated", "inconclusive"}
    cells : int
    elapsed : float
        Wall time of the map [s].
    clipped : tuple of str
        Parameters whose scaled range was clipped to its physical range.
    """

    k: float
    verdict: str
    cells: int
    elapsed: float
    clipped: tuple[str, ...] = ()


@dataclass(frozen=True)
class RobustMargin:
    """The bracket ``lower <= margin <= upper`` of the robust margin.

    Attributes
    ----------
    names : tuple of str
        The scaled uncertain parameters (box names besides ``fill`` and ``dihedral``).
    ranges : dict
        ``name -> (nominal, lower, upper)`` at ``k = 1`` (SI; derivative factors ``1 + delta``).
    criterion : str
        ``"stability"`` or ``"spiral_decay"``.
    lower : float
        Largest ``k`` certified (0 when even the smallest tried is not).
    upper : float
        Smallest ``k`` containing a witness (``inf``: none found up to ``k_max``).
    witness : dict or None
        The witness parameters at ``upper`` (``fill``, ``dihedral`` [rad] and the scaled ones).
    witness_eigenvalue : complex or None
    witness_value : float
        Largest real part at the witness [1/s].
    steps : tuple of MarginStep
        The maps of the search, in order.
    k_max, tol : float
    """

    names: tuple[str, ...]
    ranges: Mapping[str, tuple[float, float, float]]
    criterion: str
    lower: float
    upper: float
    witness: Mapping[str, float] | None
    witness_eigenvalue: complex | None
    witness_value: float
    steps: tuple[MarginStep, ...]
    k_max: float
    tol: float

    @property
    def covers_declared(self) -> bool:
        """The declared ranges (``k = 1``) are certified."""
        return self.lower >= 1.0

    def summary(self) -> str:
        """One line: the bracket, and the witness."""
        up = (f"no violation found up to k = {self.k_max:.3g}" if math.isinf(self.upper)
              else f"violated from k = {self.upper:.3g} (upper bound)")
        w = ""
        if self.witness is not None:
            pts = ", ".join(_show(k, v) for k, v in self.witness.items())
            w = f"; witness ({pts}) with Re(lambda) = {self.witness_value:.4g} 1/s"
        return (f"robust {self.criterion} margin over {', '.join(self.names)}: certified up to k = "
                f"{self.lower:.3g} (lower bound), {up}{w}; "
                f"{len(self.steps)} map{'' if len(self.steps) == 1 else 's'}")


def _show(name: str, value: float) -> str:
    """A witness coordinate in the design file's terms (derivatives as the fraction ``delta``)."""
    if name == "dihedral":
        return f"{name}={math.degrees(value):.3g} deg"
    if name in DERIVATIVE_NAMES:
        return f"{name} delta={value - 1.0:+.4g} (factor {value:.4g})"
    return f"{name}={value:.4g}"


def scaled_ranges(ranges: Mapping[str, tuple[float, float, float]], k: float
            ) -> tuple[dict[str, tuple[float, float]], tuple[str, ...]]:
    out: dict[str, tuple[float, float]] = {}
    clipped = []
    for n, (q0, lo, hi) in ranges.items():
        a, b = q0 - k * (q0 - lo), q0 + k * (hi - q0)
        # physical ranges: a damping ratio >= 0, factors and frequencies > 0
        floor = 0.0 if n == "slosh_damping" else (1e-3 * abs(q0) if n in POSITIVE_PARAMETERS else -math.inf)
        if a < floor:
            a = floor
            clipped.append(n)
        out[n] = (a, b)
    return out, tuple(clipped)


def box_distance(ranges: Mapping[str, tuple[float, float, float]], theta: Mapping[str, float]) -> float:
    """Normalized distance of a point from the nominal: the smallest ``k`` whose box holds it."""
    d = 0.0
    for n, (q0, lo, hi) in ranges.items():
        v = theta[n]
        dev = (q0 - lo) if v < q0 else (hi - q0)
        if dev > 0:
            d = max(d, abs(v - q0) / dev)
    return d


def _search(run: Callable[[float], CertificateMap], ranges: Mapping[str, tuple[float, float, float]],
            criterion: str, k_max: float, tol: float, progress: Progress | None) -> RobustMargin:
    if not (math.isfinite(k_max) and k_max > 0):
        raise InputError("k_max must be a positive number", key="k_max", value=k_max)
    if not (0 < tol < 1):
        raise InputError("tol must lie in (0, 1)", key="tol", value=tol)
    steps: list[MarginStep] = []
    best: dict[str, object] = {"upper": math.inf, "witness": None, "eig": None, "value": math.nan}

    def test(k: float) -> bool:
        t0 = time.perf_counter()
        m = run(k)
        n = m.counts
        verdict = "violated" if n["violated"] else ("inconclusive" if n["inconclusive"] else "certified")
        steps.append(MarginStep(k, verdict, len(m.cells), time.perf_counter() - t0, scaled_ranges(ranges, k)[1]))
        if progress is not None:
            progress.note(f"robust margin: k = {k:.4g} {verdict} ({len(m.cells)} cells)")
        ww = m.worst_witness
        if ww is not None and ww.witness is not None:
            theta = dict(zip(m.names, ww.witness, strict=True))
            kw = min(k, box_distance(ranges, theta))
            if kw < float(best["upper"]):  # type: ignore[arg-type]
                best.update(upper=kw, witness=theta, eig=ww.witness_eigenvalue, value=ww.witness_value)
        return verdict == "certified"

    def upper() -> float:
        return float(best["upper"])  # type: ignore[arg-type]

    def wide(a: float, b: float) -> bool:
        return b - a > tol * max(1.0, a)

    # 1. bracket the certified side: lower certified, bad not (doubling up, halving down)
    lower, bad = 0.0, math.inf
    k = min(1.0, k_max)
    if test(k):
        lower = k
        while lower < k_max:
            k = min(2.0 * lower, k_max)
            if not test(k):
                bad = k
                break
            lower = k
    else:
        bad = k
        while bad > tol:
            k = bad / 2.0
            if test(k):
                lower = k
                break
            bad = k
    # 2. bisect it: the last certified and the first uncertified factor
    bad = min(bad, upper())
    while math.isfinite(bad) and lower > 0 and wide(lower, bad):
        k = 0.5 * (lower + bad)
        if test(k):
            lower = k
        else:
            bad = min(k, upper())
    # 3. the witness side: the largest factor tried without a witness (no smaller than bad) and the
    # smallest witness distance; beyond every factor tried without one, grow by 25 % up to k_max
    nowit = bad if math.isfinite(bad) else lower
    while math.isfinite(nowit) and nowit < k_max and (math.isinf(upper()) or wide(nowit, upper())):
        k = min(1.25 * nowit, k_max) if math.isinf(upper()) else 0.5 * (nowit + upper())
        if test(k):
            lower = max(lower, k)
        if upper() > k:
            nowit = k
    w = best["witness"]
    return RobustMargin(names=tuple(ranges), ranges=dict(ranges), criterion=criterion, lower=lower,
                        upper=float(best["upper"]), witness=w if isinstance(w, dict) else None,  # type: ignore[arg-type]
                        witness_eigenvalue=best["eig"] if isinstance(best["eig"], complex) else None,
                        witness_value=float(best["value"]), steps=tuple(steps), k_max=k_max, tol=tol)  # type: ignore[arg-type]


def declared_ranges(design: Design, names: Sequence[str] | None = None) -> dict[str, tuple[float, float, float]]:
    """``name -> (nominal, lower, upper)`` of the design's uncertain parameters (box units).

    Derivative fractions ``delta`` become factors ``1 + delta``; parameters the linear
    closed loop does not depend on are left out (``servo_rate_limit``).
    """
    have = {p.name: p for p in design.uncertainty}
    pick = [n for n in (names if names is not None else have) if n in LINEAR_PARAMETERS]
    missing = [n for n in (names or ()) if n not in have]
    if missing:
        raise InputError("not declared in the design's [uncertainty] table", file=str(design.file),
                         key="uncertainty", value=missing)
    if names is not None:
        other = [n for n in names if n not in LINEAR_PARAMETERS]
        if other:
            raise InputError(f"no linear-model margin for these parameters; expected some of "
                             f"{list(LINEAR_PARAMETERS)}", key="names", value=other)
    out = {}
    for n in pick:
        p = have[n]
        shift = 1.0 if n in DERIVATIVE_NAMES else 0.0
        out[n] = (p.nominal + shift, p.lower + shift, p.upper + shift)
    if not out:
        raise InputError("no uncertain parameter of the linear model is declared", file=str(design.file),
                         key="uncertainty", value=list(have))
    return out


@one_blas_thread
def robust_margin(plant: Plant, design: Design, names: Sequence[str] | None = None, *,
                  criterion: Criterion = "stability", k_max: float = 4.0, tol: float = 0.05, max_depth: int = 10,
                  executor: Executor | None = None, progress: Progress | None = None) -> RobustMargin:
    """Robust margin of a design over its envelope and declared uncertain parameters.

    Parameters
    ----------
    plant : Plant
    design : Design
        Its ``[uncertainty]`` table gives the ranges at ``k = 1``.
    names : sequence of str, optional
        The parameters to scale (default every declared one the linear model depends on).
    criterion : {"stability", "spiral_decay"}
    k_max : float
        Largest factor tried.
    tol : float
        Relative width of the final bracket.
    max_depth : int
        Depth limit of each map.
    executor, progress
        As :func:`~.bnb.certificate_map`.

    Returns
    -------
    RobustMargin
    """
    if criterion not in ("stability", "spiral_decay"):
        raise InputError("criterion must be 'stability' or 'spiral_decay'", key="criterion", value=criterion)
    ranges = declared_ranges(design, names)
    env = design.envelope
    base = ParameterBox.fill_dihedral(env.fill_range, env.dihedral_range)

    def run(k: float) -> CertificateMap:
        return certificate_map(plant, design, base.with_parameters(scaled_ranges(ranges, k)[0]), criterion=criterion,
                               max_depth=max_depth, executor=executor, progress=progress)

    return _search(run, ranges, criterion, k_max, tol, progress)


@one_blas_thread
def family_margin(family: CustomFamily, base: ParameterBox | None, ranges: Mapping[str, tuple[float, float, float]], *,
                  criterion: Criterion = "stability", sigma: float = 0.0, k_max: float = 4.0, tol: float = 0.05,
                  max_depth: int = 10, progress: Progress | None = None) -> RobustMargin:
    """:func:`robust_margin` of a hand-built family (tests, oracles, user models).

    ``base`` is the box of the unscaled parameters (``None``: there are none); ``ranges`` gives
    ``(nominal, lower, upper)`` of the scaled ones at ``k = 1``.  Parameter names are the
    model's own (any Python identifiers, :class:`~.box.ParameterBox`).

    Parameters
    ----------
    family : CustomFamily
    base : ParameterBox or None
    ranges : mapping of str to (float, float, float)
    criterion : {"stability", "spiral_decay", "dutch_roll"}
    sigma : float
        Decay bound [1/s].
    k_max, tol : float
        Largest scale tried and the bisection tolerance on it.
    max_depth : int
    progress : Progress, optional
        See :func:`robust_margin`.
    """
    for n in ranges:
        if base is not None and n in base.names:
            raise InputError("a scaled parameter must not be in the base box", key="ranges", value=n)

    def run(k: float) -> CertificateMap:
        scaled = scaled_ranges(ranges, k)[0]
        box = (base.with_parameters(scaled) if base is not None else
               ParameterBox(tuple(scaled), tuple(lo for lo, _ in scaled.values()),
                            tuple(hi for _, hi in scaled.values())))
        return map_family(family, box, criterion=criterion, sigma=sigma, max_depth=max_depth)

    return _search(run, dict(ranges), criterion, k_max, tol, progress)
