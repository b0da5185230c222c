"""The yaw damper's closed loop as an LFT in its declared derivative scatter, for :func:`~.robstab.robstab`.

At one envelope point (fill, dihedral) the closed-loop state matrix of
:class:`~.family.ClosedLoopFamily` (the same assembly as every other result) depends on the
derivative factors ``1 + delta`` of the design's ``[uncertainty]`` table.  They scale the
body-axis primed derivatives, which enter the state matrix affinely; so
``A(p) = A0 + sum_i (p_i - p_i0) A_i`` exactly, with ``A_i`` from central differences over the
declared range (exact for an affine map).  The affinity is *checked* at random points of the
box (a parameter that does not enter affinely, e.g. a slosh frequency factor that enters
squared, is refused with an error naming it: the interval enclosure of
:func:`~.margin.robust_margin` covers those).  Each ``A_i = U_i V_i'`` (SVD, rank ``r_i``) is a
scalar repeated ``r_i`` times in the LFT.

What is proved where: at each envelope point analysed, :func:`~.robstab.robstab` proves (lower)
or refutes (upper, witness) the derivative box; over fill x dihedral, :func:`envelope_margin`
is evidence at its grid points only (the fill and dihedral enter through ``sqrt`` and ``tanh``,
not rationally).  The design-file criterion ``robust_margin`` (:func:`robust_margin_criterion`)
is decided by the proof over the whole envelope instead (:mod:`.envelope_mu`).
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

import numpy as np

from ..derivatives import DERIVATIVE_NAMES
from ..design.schema import Design
from ..errors import InputError
from ..hardware import series as hw_series
from ..loop import YawDamper
from ..plant import Plant
from ..threads import one_blas_thread
from .family import ClosedLoopFamily
from .margin import declared_ranges
from .robstab import StabilityMargin, robstab

if TYPE_CHECKING:
    from .envelope_margin import EnvelopeRobustMargin
from .uncertain import USS, UMat, UReal, feedback, series


def yaw_damper_loop(plant: USS, damper: YawDamper, *, rudder_input: int, yaw_rate_output: int) -> USS:
    """The yaw damper loop around an uncertain airframe of your own (a :class:`~.uncertain.USS`).

    The damper's command path (delay, servo) and measurement path (sensor, washout) are the
    blocks :func:`yawdamper.loop.assemble` uses (``damper.command_blocks()``,
    ``measurement_blocks()``), and the law is ``delta_r_cmd = K r_wo`` in the CR-2144 sign
    convention, as there.  This is a second assembly of the loop, for uncertain matrices (the
    one assembly works on floats and intervals); ``tests/test_design_lft.py`` ties the two:
    same closed-loop eigenvalues at the nominal and at sampled parameter values.

    Parameters
    ----------
    plant : USS
        The airframe, e.g. ``uss(A, B, C, D)`` with ``UReal`` derivatives of your own names.
    damper : YawDamper
    rudder_input, yaw_rate_output : int
        Column of ``delta_r`` in ``B`` and row of ``r`` in ``C``.

    Returns
    -------
    USS
        Input ``delta_r_cmd`` (an added command), output ``r``.
    """
    n_in, n_out = plant.B.shape[1], plant.C.shape[0]
    if not (0 <= rudder_input < n_in and 0 <= yaw_rate_output < n_out):
        raise InputError("rudder_input / yaw_rate_output out of range", key="yaw_damper_loop",
                         value=(rudder_input, yaw_rate_output))
    col = np.zeros((n_in, 1))
    col[rudder_input, 0] = 1.0
    row = np.zeros((1, n_out))
    row[0, yaw_rate_output] = 1.0
    P = USS(plant.A, plant.B @ col, UMat.constant(row) @ plant.C, UMat.constant(row) @ plant.D @ col)
    Ac, Bc, Cc, Dc = hw_series([b for b, _ in damper.command_blocks()])
    Am, Bm, Cm, Dm = hw_series([b for b, _ in damper.measurement_blocks()])
    cmd = USS(*(UMat.constant(np.atleast_2d(x)) for x in (Ac, Bc, Cc, Dc)))
    meas = USS(*(UMat.constant(np.atleast_2d(x)) for x in (Am, Bm, Cm, Dm)))
    open_loop = series(series(cmd, P), meas)  # delta_r_cmd -> r_wo
    return feedback(open_loop, float(damper.gain), sign=+1)

__all__ = ["point_lft", "EnvelopeMargin", "envelope_margin", "yaw_damper_loop", "AFFINE_PARAMETERS",
           "PROOF_PARAMETERS", "ROBUST_MARGIN_GRID", "RobustMarginCriterion", "robust_margin_criterion"]

_AFFINE_RTOL = 1e-8


def _family(plant: Plant, design: Design) -> ClosedLoopFamily:
    tanks = tuple(design.envelope.tanks) if design.envelope is not None else ("inboard_main",)
    return ClosedLoopFamily(plant, design, tanks=tanks, formulation=design.formulation)


def point_lft(plant: Plant, design: Design, names: Sequence[str] | None = None, *, fill: float,
              dihedral: float, seed: int = 20) -> UMat:
    """The closed-loop state matrix at ``(fill, dihedral [rad])`` as an LFT in the declared parameters.

    Parameter names are the design file's (``"N_r'"`` ...); a derivative's ``UReal`` is its
    factor ``1 + delta`` with the declared range.

    Raises
    ------
    InputError
        If a parameter does not enter the state matrix affinely, or the structure (which tanks
        slosh) changes inside the box.
    """
    ranges = declared_ranges(design, names)
    fam = _family(plant, design)
    order = list(ranges)
    base = {"fill": float(fill), "dihedral": float(dihedral)}

    def at(theta: dict[str, float]) -> np.ndarray:
        A, _ = fam.state_matrix({**base, **theta}, structure)
        return A

    nominal = {n: r[0] for n, r in ranges.items()}
    structure = fam.structure_at({**base, **nominal})
    A0 = at(nominal)
    ureals = {n: UReal(n, r[0], range=(r[1], r[2])) for n, r in ranges.items()}
    cols, rows, chans = [], [], []
    slopes: dict[str, np.ndarray] = {}
    for n in order:
        w = ureals[n].width
        Ai = (at({**nominal, n: nominal[n] + w}) - at({**nominal, n: nominal[n] - w})) / (2.0 * w)
        slopes[n] = Ai
        U, s, Vt = np.linalg.svd(Ai * w)
        r = int(np.sum(s > 1e-12 * max(1.0, float(s[0]) if s.size else 0.0) * max(Ai.shape)))
        for j in range(r):
            cols.append(U[:, j] * math.sqrt(s[j]))
            rows.append(Vt[j] * math.sqrt(s[j]))
            chans.append(n)
    rng = np.random.default_rng(seed)
    scale = max(1.0, float(np.abs(A0).max()))
    for _ in range(6):  # affinity check at random points of the box
        th = {n: float(rng.uniform(ranges[n][1], ranges[n][2])) for n in order}
        pred = A0 + sum(((th[n] - nominal[n]) * slopes[n] for n in order), np.zeros_like(A0))
        err = float(np.abs(at(th) - pred).max())
        if err > _AFFINE_RTOL * scale:
            worst = max(order, key=lambda n: float(np.abs(at({**nominal, n: ranges[n][2]})
                                                          - A0 - (ranges[n][2] - nominal[n]) * slopes[n]).max()))
            raise InputError("this parameter does not enter the state matrix affinely; its margin needs the "
                             "interval enclosure (robust_margin)", file=str(design.file), key="uncertainty",
                             value=worst)
    if not chans:
        raise InputError("the declared parameters do not change the closed loop", key="uncertainty", value=order)
    q = len(chans)
    B = np.array(cols).T
    C = np.array(rows)
    return UMat(np.zeros((q, q)), C, B, A0, tuple(chans), {n: ureals[n] for n in dict.fromkeys(chans)})


@dataclass(frozen=True)
class EnvelopeMargin:
    """The derivative-box margin at each analysed envelope point.

    Attributes
    ----------
    points : tuple of (fill, dihedral [rad], StabilityMargin)
    lower, upper : float
        Smallest proved lower bound and smallest witnessed upper bound over the points.
    worst : tuple of (fill, dihedral)
        The point of the smallest upper bound (or lower bound when no witness was found).
    elapsed : float
    statement : str
        What is proved.
    """

    points: tuple[tuple[float, float, StabilityMargin], ...]
    lower: float
    upper: float
    worst: tuple[float, float]
    elapsed: float
    statement: str

    def summary(self) -> str:
        """One line."""
        up = "no destabilizing values found" if math.isinf(self.upper) else f"upper {self.upper:.4g}"
        where = f"fill {self.worst[0]:.3g}, dihedral {math.degrees(self.worst[1]):.3g} deg"
        return (f"derivative-box margin over {len(self.points)} envelope points: lower {self.lower:.4g} (proved at "
                f"each point), {up}; worst at {where}; {self.elapsed:.1f} s")


@one_blas_thread
def envelope_margin(plant: Plant, design: Design, names: Sequence[str] | None = None, *,
                    grid: tuple[int, int] = (5, 4), time_limit: float = 120.0, k_max: float = 4.0,
                    tol: float = 0.01) -> EnvelopeMargin:
    """:func:`~.robstab.robstab` of :func:`point_lft` on a fill x dihedral grid of the design envelope.

    Fill ``0`` and ``1`` (no sloshing states) are included as grid points.  The time limit is
    shared by the points (the first always runs); a point not reached is left out (its absence
    is in ``points``), and the points whose share ran out before a proof are tried again with
    the time the others left.
    """
    env = design.envelope
    if env is None:
        raise InputError("the design has no [envelope]", file=str(design.file), key="envelope")
    t0 = time.monotonic()
    fills = np.linspace(env.fill_range[0], env.fill_range[1], grid[0])
    dihs = np.linspace(env.dihedral_range[0], env.dihedral_range[1], grid[1])
    out: list[tuple[float, float, StabilityMargin]] = []
    n_pts = len(fills) * len(dihs)
    for i, (f, d) in enumerate((f, d) for f in fills for d in dihs):
        left = time_limit - (time.monotonic() - t0)
        if left <= 0 and out:  # the first point always runs (an empty result would bound nothing)
            break
        A = point_lft(plant, design, names, fill=float(f), dihedral=float(d))
        m = robstab(A, k_max=k_max, tol=tol, time_limit=max(1.0, left / max(1, n_pts - i)), sensitivity=True)
        out.append((float(f), float(d), m))
    # a second pass: the points whose share ran out before any proof get the time the others left
    retry = [j for j, (_, _, m) in enumerate(out) if m.lower <= 0.0]
    for done, j in enumerate(retry):
        left = time_limit - (time.monotonic() - t0)
        if left <= 1.0:
            break
        f, d, _ = out[j]
        A = point_lft(plant, design, names, fill=f, dihedral=d)
        m = robstab(A, k_max=k_max, tol=tol, time_limit=left / (len(retry) - done), sensitivity=True)
        if m.lower > out[j][2].lower:
            out[j] = (f, d, m)
    lower = min(m.lower for _, _, m in out)
    upper = min(m.upper for _, _, m in out)
    key = (lambda t: t[2].upper) if math.isfinite(upper) else (lambda t: t[2].lower)
    wf, wd, _ = min(out, key=key)
    stmt = (f"at each of {len(out)} fill x dihedral grid points the derivative box scaled by {lower:.4g} is proved "
            f"stable (D-G real mu, no frequency gridding); between the grid points this is evidence only")
    return EnvelopeMargin(tuple(out), lower, upper, (wf, wd), time.monotonic() - t0, stmt)


#: Declared parameters that enter the closed-loop state matrix affinely at an envelope point (the
#: derivative factors, the slosh damping, the gain scatter): what :func:`point_lft` accepts.
AFFINE_PARAMETERS = (*DERIVATIVE_NAMES, "slosh_damping", "gain_factor")
#: Declared parameters :func:`robust_margin_criterion` proves over the whole envelope (issue 20
#: item 5: the derivatives, the slosh frequency, damping and mass factors, the gain scatter).
PROOF_PARAMETERS = (*DERIVATIVE_NAMES, "slosh_frequency_factor", "slosh_damping", "slosh_mass_factor", "gain_factor")
#: Fill x dihedral points of :func:`envelope_margin` in the benchmark (fill 0 and 1 included).
ROBUST_MARGIN_GRID = (5, 4)


@dataclass(frozen=True)
class RobustMarginCriterion:
    """The design-file criterion ``robust_margin``: the declared box proved at ``k >= 1`` over the envelope.

    Attributes
    ----------
    status : {"pass", "fail", "inconclusive"}
        ``pass``: the whole fill x dihedral envelope x the declared box is proved stable (lower
        bound ``>= 1``, :func:`~.envelope_margin.envelope_robust_margin`); ``fail``: a witness with
        ``k <= 1`` (an unstable member of the declared box); ``inconclusive`` otherwise (counts
        as a failure in the gate).
    proof : EnvelopeRobustMargin
        The bracket, the witness, its critical frequency and the sensitivities.
    names : tuple of str
        The declared parameters proved.
    not_covered : tuple of str
        Declared parameters of the linear model the proof leaves at nominal.
    time_limit : float
    scope : str
        What the verdict covers.
    """

    status: Literal["pass", "fail", "inconclusive"]
    proof: EnvelopeRobustMargin
    names: tuple[str, ...]
    not_covered: tuple[str, ...]
    time_limit: float
    scope: str

    @property
    def passed(self) -> bool:
        """True only for ``status == "pass"``."""
        return self.status == "pass"


@one_blas_thread
def robust_margin_criterion(plant: Plant, design: Design, *, time_limit: float = 120.0, k_max: float = 1.5,
                            tol: float = 0.1, max_depth: int = 10,
                            executor: Executor | None = None) -> RobustMarginCriterion:
    """Decide ``robust_margin`` by the proof over the whole envelope (:mod:`.envelope_mu`).

    Passes only when every member of the fill x dihedral envelope x the declared box of
    :data:`PROOF_PARAMETERS` is proved stable (``k = 1`` certified); fails when a witness lies
    in the declared box (``k <= 1``); otherwise (cells undecided within ``time_limit``) it is
    inconclusive, a failure.  ``executor``: the cells are decided on it (its workers at once).

    Raises
    ------
    InputError
        If the design declares none of :data:`PROOF_PARAMETERS`.
    """
    from .envelope_margin import envelope_robust_margin
    from .margin import LINEAR_PARAMETERS

    have = [p.name for p in design.uncertainty]
    names = tuple(n for n in have if n in PROOF_PARAMETERS)
    if not names:
        raise InputError(f"robust_margin needs declared parameters among {list(PROOF_PARAMETERS)}",
                         file=str(design.file), key="uncertainty", value=have)
    not_covered = tuple(n for n in have if n in LINEAR_PARAMETERS and n not in names)
    pm = envelope_robust_margin(plant, design, names, k_max=k_max, tol=tol, time_limit=time_limit,
                                max_depth=max_depth, executor=executor)
    status: Literal["pass", "fail", "inconclusive"]
    if pm.lower >= pm.upper:  # a witness inside a proved box: the proof is not to be trusted
        status = "inconclusive"
    elif pm.lower >= 1.0:
        status = "pass"
    elif pm.upper <= 1.0:
        status = "fail"
    else:
        status = "inconclusive"
    what = ", ".join(names)
    excl = f"; not covered (left at nominal): {', '.join(not_covered)}" if not_covered else ""
    if status == "pass":
        scope = (f"declared box of {what} proved stable at k >= {pm.lower:.3g} over the whole fill x dihedral "
                 f"envelope (interval enclosure per cell, its remainder a complex block, mu < 1 on the whole "
                 f"frequency axis){excl}")
    elif status == "fail":
        w = pm.witness or {}
        where = (f"fill {w.get('fill', math.nan):.3g}, dihedral {math.degrees(w.get('dihedral', math.nan)):.3g} deg, "
                 f"critical frequency {pm.critical_frequency:.3g} rad/s")
        scope = (f"refuted: a member of the declared box of {what} is unstable (witness at k = {pm.upper:.3g}: "
                 f"{where}){excl}")
    else:
        above = (f" (a witness at k = {pm.upper:.3g} bounds the margin above)" if math.isfinite(pm.upper) else "")
        scope = (f"inconclusive: the whole envelope is proved only up to k = {pm.lower:.3g} < 1 and no witness "
                 f"was found at k <= 1 within {time_limit:.0f} s{above}; counts as a failure{excl}")
    return RobustMarginCriterion(status, pm, names, not_covered, time_limit, scope)
