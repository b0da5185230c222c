"""Gain scheduling of the yaw damper over fuel fraction and dihedral.

At each design-grid point the yaw damper gain (and, optionally, the washout frequency)
is chosen from a candidate set.  For a fixed washout the closed loop is affine in the
gain: with the loop broken at the servo input, ``delta_r_cmd = k r_wo``, so
``A_cl(k) = A + k b c`` (``b`` the servo-input column, ``c`` the ``r_wo`` row of the
open-loop augmented plant, :func:`yawdamper.loop.augmented_plant`; ``d = 0`` because the
servo is strictly proper).  All candidate gains of a point are solved with one batched
``numpy.linalg.eig`` call, and ``L(j omega) = -k G(j omega)`` gives every candidate's
disk margin from one frequency response.

Objective (stated, and the same everywhere in this module)
----------------------------------------------------------
Maximize ``J(k) = min_c m_c(k) - penalty * |k| / 1 s`` over the candidates, where the
``m_c`` are the normalized margins of the modal criteria and of the disk margin,
``(value - threshold) / |threshold|`` for minimums and ``(threshold - value) /
threshold`` for maximums, each capped at ``cap`` (default 1: a criterion met with 100 %
margin does not drive the choice), at the required level of the design's criteria.  A
closed loop that is not stable scores ``-10 - max Re(lambda)``.  The default penalty
(0.005 per second of gain) prefers the smaller gain among near-ties (less rudder
activity).  Modes are identified per candidate by participation factors, as in
:func:`yawdamper.modes.mode_table` but vectorized (greedy instead of Hungarian
assignment); the chosen design is always re-evaluated with the full tools
(:func:`yawdamper.design.evaluate.evaluate_envelope`).

Grid points where the fuel does not slosh (empty, full, gravity-fixed) use the
airframe-only plant (:mod:`yawdamper.design.envelope`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from ..errors import InputError
from ..lateral import lateral_model
from ..loop import YawDamper, augmented_plant
from ..plant import Plant
from ..units import deg
from .criteria import CriteriaData, disk_alpha_from_gm_db, load_criteria
from .envelope import is_fixed, plant_at
from .evaluate import EnvelopeEvaluation, evaluate_envelope, run_rows
from .spec import Design, GainSchedule

#: Criteria in the sweep objective (normalized margins, in this order).
OBJECTIVE_CRITERIA = ("dutch_roll_zeta", "dutch_roll_zeta_omega", "dutch_roll_omega", "roll_tau",
                      "spiral_T2", "disk_margin")
DEFAULT_GAINS = np.linspace(0.0, 12.0, 200)
OMEGA = np.logspace(-2.5, 2.5, 250)


@dataclass(frozen=True)
class ObjectiveSettings:
    """Thresholds and weights of the per-point objective (see the module docstring).

    Attributes
    ----------
    thresholds : tuple of float
        Required-level thresholds of :data:`OBJECTIVE_CRITERIA` (zeta [-], zeta*omega
        [rad/s], omega [rad/s], roll tau max [s], spiral T2 min [s], disk alpha [-]).
    cap : float
        Clip of each normalized margin (default 10, the clip of
        :class:`yawdamper.design.criteria.CriterionResult.normalized_margin`; no margin
        that decides a choice comes near it, so the objective does not saturate).
    penalty : float
        Objective penalty per second of gain (default 0: the soft minimum already
        separates near-ties).
    temperature : float
        Temperature ``t`` of the soft minimum over the criteria (default 0.02; 0 gives
        the hard minimum).
    """

    thresholds: tuple[float, ...]
    cap: float = 10.0
    penalty: float = 0.0
    temperature: float = 0.02

    def __post_init__(self) -> None:
        if len(self.thresholds) != len(OBJECTIVE_CRITERIA) or not all(math.isfinite(t) and t > 0
                                                                     for t in self.thresholds):
            raise InputError(f"expected {len(OBJECTIVE_CRITERIA)} finite positive thresholds "
                             f"({', '.join(OBJECTIVE_CRITERIA)})", key="thresholds", value=list(self.thresholds))
        for k in ("cap", "penalty", "temperature"):
            v = getattr(self, k)
            if not (isinstance(v, int | float) and not math.isnan(v) and v >= 0) or (k == "cap" and v <= 0):
                raise InputError(f"{k} must be a number >= 0" + (" (and > 0)" if k == "cap" else ""), key=k,
                                 value=v)

    @classmethod
    def from_design(cls, design: Design, criteria: CriteriaData | None = None, cap: float = 10.0,
                    penalty: float = 0.0, temperature: float = 0.02) -> ObjectiveSettings:
        """Thresholds at the design's class, category and required level.

        Parameters
        ----------
        design : Design
        criteria : CriteriaData, optional
            Default :func:`yawdamper.design.criteria.load_criteria` with the design's choice.
        cap, penalty, temperature : float
            See the class attributes.

        Returns
        -------
        ObjectiveSettings
        """
        cs = design.criteria
        cd = criteria or load_criteria(choice=cs.choice)
        lv = cs.level
        dr = cd.dutch_roll[(lv, cs.category, cs.aircraft_class)]
        key = (cs.category, cs.aircraft_class)
        return cls((dr.zeta_min, dr.zeta_omega_min, dr.omega_min, cd.roll_tau_max[key][lv - 1],
                    cd.spiral_t2_min[key][lv - 1], disk_alpha_from_gm_db(cs.requirement.disk_margin_gm_db)),
                   cap, penalty, temperature)

    def combine(self, margins: np.ndarray, gains: Any = 0.0) -> np.ndarray:
        """The objective of normalized margins (last axis: the criteria), before the stability test.

        ``J = softmin_t(m) - penalty |k|`` with ``softmin_t(m) = -t log sum_c exp(-m_c / t)``
        (hard minimum for ``t = 0``); ``min m - t log C <= softmin_t(m) <= min m``.

        Parameters
        ----------
        margins : ndarray
            Normalized margins, criteria along the last axis (already clipped at ``cap``).
        gains : float or ndarray
            Gains [s] for the penalty, broadcast against ``margins[..., 0]``.

        Returns
        -------
        ndarray
        """
        m = np.asarray(margins, dtype=float)
        return softmin(m, self.temperature, axis=-1) - self.penalty * np.abs(gains)


def softmin(values: np.ndarray, temperature: float, axis: int = -1) -> np.ndarray:
    """Soft minimum ``-t log sum exp(-v / t)`` along ``axis`` (hard minimum for ``t = 0``).

    Computed about the hard minimum, so it is exact to round-off for any spread of the
    values; ``min v - t log n <= softmin <= min v``.

    Parameters
    ----------
    values : ndarray
    temperature : float
        ``t >= 0``.
    axis : int

    Returns
    -------
    ndarray
    """
    v = np.asarray(values, dtype=float)
    lo = v.min(axis=axis, keepdims=True)
    if temperature <= 0:
        return np.squeeze(lo, axis=axis)
    with np.errstate(invalid="ignore"):
        s = np.exp(-(v - lo) / temperature).sum(axis=axis, keepdims=True)
    return np.squeeze(lo - temperature * np.log(s), axis=axis)


def _loop_matrices(plant_sys: Any, damper: YawDamper) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[str]]:
    ol = augmented_plant(plant_sys, damper)
    i_in = list(ol.input_labels).index("delta_r_cmd")
    i_out = list(ol.output_labels).index("r_wo")
    A = np.asarray(ol.A, dtype=float)
    b = np.asarray(ol.B, dtype=float)[:, i_in]
    c = np.asarray(ol.C, dtype=float)[i_out, :]
    if abs(float(np.asarray(ol.D)[i_out, i_in])) > 0:
        raise ValueError("the loop has a direct feedthrough; A_cl(k) = A + k b c does not hold")
    return A, b, c, list(ol.state_labels)


def _group_masks(states: list[str]) -> dict[str, np.ndarray]:
    s = np.array(states)
    slosh = np.array([x.startswith(("e_", "edot_")) for x in states])
    servo = np.array([x.startswith("delta_r") for x in states])
    return {"beta_r": np.isin(s, ["beta", "r"]), "p": s == "p", "phi": s == "phi", "psi": s == "psi",
            "slosh": slosh, "servo": servo}


def candidate_scores(A: np.ndarray, b: np.ndarray, c: np.ndarray, states: list[str], gains: np.ndarray,
                     settings: ObjectiveSettings, omega: np.ndarray = OMEGA) -> tuple[np.ndarray, np.ndarray]:
    """Objective and normalized margins of every candidate gain at one point.

    Parameters
    ----------
    A, b, c : ndarray
        Open-loop augmented plant (``n x n``), servo-input column, ``r_wo`` row.
    states : list of str
    gains : ndarray
        Candidate gains ``k`` (CR-2144 convention) [s].
    settings : ObjectiveSettings
    omega : ndarray
        Frequency grid of the disk margin [rad/s].

    Returns
    -------
    objective : ndarray, shape (K,)
    margins : ndarray, shape (K, len(OBJECTIVE_CRITERIA))
        Capped normalized margins (NaN-free; missing modes give -1).
    """
    k = np.asarray(gains, dtype=float)
    Acl = A[None, :, :] + k[:, None, None] * np.outer(b, c)[None, :, :]
    w, V = np.linalg.eig(Acl)
    W = np.linalg.inv(V)  # rows are left eigenvectors
    P = np.abs(np.swapaxes(W, 1, 2) * V)  # P[k, state, mode] (Perez-Arriaga et al. 1982)
    P = P / np.maximum(P.sum(axis=1, keepdims=True), 1e-300)
    g = _group_masks(states)
    part = {n: P[:, m, :].sum(axis=1) for n, m in g.items()}  # (K, n)
    tol = 1e-9 * np.maximum(1.0, np.abs(w))
    neutral = (np.abs(w) <= 1e-8) & (part["psi"] > 0.5)
    re = np.where(neutral, -np.inf, w.real)
    max_re = re.max(axis=1)
    stable = max_re < 0
    own = (part["slosh"] <= 0.5) & (part["servo"] <= 0.5)
    osc = (w.imag > tol) & own
    real = (np.abs(w.imag) <= tol) & own & ~neutral
    K = k.size
    rows = np.arange(K)
    thr = settings.thresholds
    m = np.full((K, len(OBJECTIVE_CRITERIA)), -1.0)
    # Dutch roll: the oscillatory airframe mode with the largest beta + r participation
    s_dr = np.where(osc, part["beta_r"], -np.inf)
    j = np.argmax(s_dr, axis=1)
    has = np.isfinite(s_dr[rows, j])
    lam = w[rows, j]
    wn = np.abs(lam)
    zeta = np.where(wn > 0, -lam.real / np.where(wn > 0, wn, 1.0), 1.0)
    m[has, 0] = (zeta[has] - thr[0]) / abs(thr[0])
    m[has, 1] = (zeta[has] * wn[has] - thr[1]) / (abs(thr[1]) if thr[1] else 1.0)
    m[has, 2] = (wn[has] - thr[2]) / abs(thr[2])
    # roll: the real root with the largest p participation; spiral: largest phi among the rest
    s_r = np.where(real, part["p"], -np.inf)
    jr = np.argmax(s_r, axis=1)
    hr = np.isfinite(s_r[rows, jr])
    lr = w[rows, jr].real
    tau = np.where(lr < 0, -1.0 / np.where(lr < 0, lr, -1.0), np.inf)
    m[hr, 3] = (thr[3] - tau[hr]) / thr[3]
    s_s = np.where(real, part["phi"], -np.inf)
    s_s[rows, jr] = -np.inf
    js = np.argmax(s_s, axis=1)
    hs = np.isfinite(s_s[rows, js])
    ls = w[rows, js].real
    t2 = np.where(ls > 0, math.log(2) / np.where(ls > 0, ls, 1.0), np.inf)
    m[hs, 4] = np.where(np.isinf(t2[hs]), settings.cap, (t2[hs] - thr[4]) / thr[4])
    # symmetric disk margin, alpha = 1 / max |S - 1/2| with L = -k G (Seiler et al. 2020)
    G = (c[None, :] @ np.linalg.solve(1j * omega[:, None, None] * np.eye(A.shape[0])[None] - A[None],
                                       np.broadcast_to(b[:, None], (omega.size, b.size, 1))))[:, 0, 0]
    L = -k[:, None] * G[None, :]
    alpha = 1.0 / np.max(np.abs((1 - L) / (2 * (1 + L))), axis=1)
    m[:, 5] = (alpha - thr[5]) / thr[5]
    m = np.minimum(m, settings.cap)
    J = settings.combine(m, k)
    J = np.where(stable, J, -10.0 - max_re)
    return J, m


def _sweep_point(plant: Plant, design: Design, fill: float, dihedrals: np.ndarray, gains: np.ndarray,
                 washouts: np.ndarray, settings: ObjectiveSettings) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    nd, nw, nk = len(dihedrals), len(washouts), len(gains)
    J = np.empty((nd, nw, nk))
    M = np.empty((nd, nw, nk, len(OBJECTIVE_CRITERIA)))
    fixed = np.zeros(nd, dtype=bool)
    for j, d in enumerate(dihedrals):
        p = plant_at(plant, fill, float(d), design.envelope.tanks)
        fixed[j] = is_fixed(p, design.envelope.tanks)
        sys_ = lateral_model(p, design.formulation)
        for i, a in enumerate(washouts):
            A, b, c, states = _loop_matrices(sys_, replace(design.damper, washout=float(a)))
            J[j, i], M[j, i] = candidate_scores(A, b, c, states, gains, settings)
    return J, M, fixed


@dataclass(frozen=True, eq=False)
class SweepResult:
    """Objective of every candidate at every design point.

    Attributes
    ----------
    fills, dihedrals : ndarray
        Grid (dihedral in rad).
    gains : ndarray
        Candidate gains, CR-2144 convention [s].
    washouts : ndarray
        Candidate washout frequencies [1/s].
    objective : ndarray
        ``(nf, nd, nw, nk)``.
    margins : ndarray
        ``(nf, nd, nw, nk, len(OBJECTIVE_CRITERIA))`` capped normalized margins.
    fixed : ndarray
        ``(nf, nd)``: True where the fuel gives no slosh mode (airframe-only plant).
    settings : ObjectiveSettings
    convention : str
        Convention of the design's damper (the schedule is written in it).
    """

    fills: np.ndarray
    dihedrals: np.ndarray
    gains: np.ndarray
    washouts: np.ndarray
    objective: np.ndarray
    margins: np.ndarray
    fixed: np.ndarray
    settings: ObjectiveSettings
    convention: str = "cr2144"

    def best(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Per point: best gain [s, CR-2144], best washout [1/s] and best objective."""
        nf, nd, nw, nk = self.objective.shape
        flat = self.objective.reshape(nf, nd, nw * nk)
        idx = np.argmax(flat, axis=2)
        iw, ik = np.unravel_index(idx, (nw, nk))
        return self.gains[ik], self.washouts[iw], np.take_along_axis(flat, idx[..., None], 2)[..., 0]

    def best_fixed(self) -> tuple[float, float, float]:
        """The single (gain, washout) maximizing the worst-case objective over all points.

        Returns ``(gain [s, CR-2144], washout [1/s], worst objective)``.
        """
        worst = self.objective.min(axis=(0, 1))  # (nw, nk)
        iw, ik = np.unravel_index(int(np.argmax(worst)), worst.shape)
        return float(self.gains[ik]), float(self.washouts[iw]), float(worst[iw, ik])


def sweep(plant: Plant, design: Design, fills: Sequence[float] | None = None,
          dihedrals: Sequence[float] | None = None, gains: Sequence[float] = DEFAULT_GAINS,
          washouts: Sequence[float] | None = None, settings: ObjectiveSettings | None = None,
          executor: Executor | None = None, progress: bool = True) -> SweepResult:
    """Score every candidate gain (and washout) at every design-grid point.

    Parameters
    ----------
    plant : Plant
    design : Design
        Supplies the damper structure (servo, convention), formulation, criteria and
        envelope (default grid: :meth:`Envelope.design_points`).
    fills, dihedrals : sequence of float, optional
        Grid (dihedral in rad).
    gains : sequence of float
        Candidate gains in CR-2144 convention [s] (default 200 gains on 0..12 s).
    washouts : sequence of float, optional
        Candidate washouts [1/s] (default: the design's washout only).
    settings : ObjectiveSettings, optional
        Default :meth:`ObjectiveSettings.from_design`.
    executor : concurrent.futures.Executor, optional
        One task per fill row.
    progress : bool
        Progress bar on stderr.

    Returns
    -------
    SweepResult
    """
    df, dd = design.envelope.design_points()
    f = np.asarray(df if fills is None else fills, dtype=float)
    d = np.asarray(dd if dihedrals is None else dihedrals, dtype=float)
    k = np.asarray(gains, dtype=float)
    wo = np.asarray([design.damper.washout] if washouts is None else washouts, dtype=float)
    st = settings or ObjectiveSettings.from_design(design)
    rows = run_rows(_sweep_point, [(plant, design, float(x), d, k, wo, st) for x in f], executor, progress,
                    f"sweep {len(f)}x{len(d)}x{len(wo) * len(k)}")
    J = np.stack([r[0] for r in rows])
    M = np.stack([r[1] for r in rows])
    fx = np.stack([r[2] for r in rows])
    return SweepResult(f, d, k, wo, J, M, fx, st, design.damper.convention)


def fit_schedule(result: SweepResult, washout: bool | None = None, source: str = "") -> GainSchedule:
    """Tabulate the best gain (and washout) of each design point as a :class:`GainSchedule`.

    Parameters
    ----------
    result : SweepResult
    washout : bool, optional
        Include a washout table; default: if more than one washout was a candidate.
    source : str
        Provenance text stored with the schedule.

    Returns
    -------
    GainSchedule
        Gains in the design's convention; linear interpolation between breakpoints.
    """
    g, a, _ = result.best()
    sign = 1.0 if result.convention == "cr2144" else -1.0
    use_w = (result.washouts.size > 1) if washout is None else washout
    return GainSchedule(result.fills, result.dihedrals, sign * g, a if use_w else None, "linear",
                        result.convention, source or "yawdamper.design.schedule.sweep + fit_schedule "
                        "(max-min normalized criterion margin, gain penalty)")


# ----------------------------------------------------------------------------------------
#: Criteria whose worst case over the fit set the robust fit never lets fall below the
#: fixed gain's (the objective itself is always constrained as well).
DUTCH_ROLL_CRITERIA = ("dutch_roll_zeta", "dutch_roll_zeta_omega", "dutch_roll_omega")


def fit_points(fills: Sequence[float], dihedrals: Sequence[float], subdivisions: int = 3
               ) -> tuple[np.ndarray, np.ndarray]:
    """Breakpoints plus ``subdivisions - 1`` evenly spaced points inside every interval.

    With the default 3 subdivisions of the usual 11 x 10 design grid (steps 0.1 and
    1 deg) the fit set is 31 x 28 points, disjoint from the 20 x 18 check set (cell
    midpoints of steps 0.05 and 0.5 deg), which stays an independent test.

    Parameters
    ----------
    fills, dihedrals : sequence of float
        Strictly increasing breakpoints (dihedral in rad).
    subdivisions : int
        Intervals per breakpoint interval (>= 1).

    Returns
    -------
    fills, dihedrals : ndarray
    """
    if not (isinstance(subdivisions, int) and subdivisions >= 1):
        raise InputError("subdivisions must be an integer >= 1", key="subdivisions", value=subdivisions)

    def one(x: Sequence[float], key: str) -> np.ndarray:
        b = np.asarray(x, dtype=float)
        if b.ndim != 1 or b.size < 2 or not np.all(np.diff(b) > 0):
            raise InputError("breakpoints must be >= 2 strictly increasing numbers", key=key, value=b.tolist())
        t = np.arange(subdivisions) / subdivisions
        return np.append((b[:-1, None] + t[None, :] * np.diff(b)[:, None]).ravel(), b[-1])

    return one(fills, "fills"), one(dihedrals, "dihedrals")


@dataclass(frozen=True, eq=False)
class RobustFit:
    """A gain schedule fitted for the worst case inside its cells, with its diagnostics.

    Attributes
    ----------
    schedule : GainSchedule
        Gain table (design convention) on the breakpoints; no washout table.
    fixed_gain : float
        The start: the best single gain on the fit set [s, CR-2144].
    washout : float
        The washout frequency of the fit (fixed) [1/s].
    fit : SweepResult
        Candidate scores on the fit points.
    objective : ndarray
        ``(nf_fit, nd_fit)`` per-point objective of the schedule (interpolated in gain).
    objective_fixed : ndarray
        The same for the fixed gain.
    margins, margins_fixed : ndarray
        ``(nf_fit, nd_fit, len(OBJECTIVE_CRITERIA))`` normalized margins, schedule and fixed gain.
    cell_score, cell_score_fixed : ndarray
        ``(nf - 1, nd - 1)`` soft minimum of the objective over the fit points of each cell.
    fit_value, fit_value_fixed : float
        Fit objective ``sum(cell_score) - smoothness * sum(dG^2)`` of both.
    iterations : int
        Coordinate sweeps until no entry changed.
    smoothness : float
        Weight of the neighbour-difference penalty [1/s^2].
    constrained : tuple of str
        Criteria whose fit-set worst case may not fall below the fixed gain's.
    """

    schedule: GainSchedule
    fixed_gain: float
    washout: float
    fit: SweepResult
    objective: np.ndarray
    objective_fixed: np.ndarray
    margins: np.ndarray
    margins_fixed: np.ndarray
    cell_score: np.ndarray
    cell_score_fixed: np.ndarray
    fit_value: float
    fit_value_fixed: float
    iterations: int
    smoothness: float
    constrained: tuple[str, ...]

    def worst(self, name: str = "objective") -> tuple[float, float]:
        """Worst value over the fit set, ``(schedule, fixed gain)``, of the objective or a criterion margin.

        Parameters
        ----------
        name : str
            ``"objective"`` or one of :data:`OBJECTIVE_CRITERIA` (normalized margin).

        Returns
        -------
        (float, float)
        """
        if name == "objective":
            return float(self.objective.min()), float(self.objective_fixed.min())
        if name not in OBJECTIVE_CRITERIA:
            raise InputError(f"expected 'objective' or one of {list(OBJECTIVE_CRITERIA)}", key="name", value=name)
        i = OBJECTIVE_CRITERIA.index(name)
        return float(self.margins[..., i].min()), float(self.margins_fixed[..., i].min())

    @property
    def max_step(self) -> float:
        """Largest difference between neighbouring table entries [s]."""
        g = self.schedule.gain
        return float(max(np.abs(np.diff(g, axis=0)).max(initial=0.0), np.abs(np.diff(g, axis=1)).max(initial=0.0)))

    def summary(self) -> str:
        """Plain-text comparison of the schedule with the fixed gain on the fit set."""
        g = self.schedule.gain
        lines = [f"robust schedule: gain {g.min():.3f}..{g.max():.3f} s (fixed {self.fixed_gain:.3f} s), "
                 f"washout {self.washout:g} 1/s, max neighbour step {self.max_step:.3f} s, "
                 f"{self.iterations} sweeps",
                 f"  fit objective {self.fit_value:.4f} (fixed gain {self.fit_value_fixed:.4f}) on "
                 f"{self.objective.size} fit points"]
        for n in ("objective", *OBJECTIVE_CRITERIA):
            s, f = self.worst(n)
            lines.append(f"  worst {n:<22} {s:8.4f}   fixed gain {f:8.4f}")
        return "\n".join(lines)


def _weights(bf: np.ndarray, bd: np.ndarray, pf: np.ndarray, pd: np.ndarray) -> np.ndarray:
    """Bilinear interpolation weights ``(P, nf * nd)`` of the fit points (rows raster over pf, pd)."""
    def axis(b: np.ndarray, x: np.ndarray) -> np.ndarray:
        x = np.clip(x, b[0], b[-1])
        i = np.clip(np.searchsorted(b, x, side="right") - 1, 0, b.size - 2)
        t = (x - b[i]) / (b[i + 1] - b[i])
        w = np.zeros((x.size, b.size))
        w[np.arange(x.size), i] = 1.0 - t
        w[np.arange(x.size), i + 1] += t
        return w
    wf, wd = axis(bf, pf), axis(bd, pd)
    return np.einsum("ia,jb->ijab", wf, wd).reshape(pf.size * pd.size, bf.size * bd.size)


def _cells(bf: np.ndarray, bd: np.ndarray, pf: np.ndarray, pd: np.ndarray) -> list[np.ndarray]:
    """Fit-point indices inside each closed cell, raster order over (nf - 1, nd - 1)."""
    ef, ed = 1e-12 * (bf[-1] - bf[0]), 1e-12 * (bd[-1] - bd[0])
    F, D = np.meshgrid(pf, pd, indexing="ij")
    F, D = F.ravel(), D.ravel()
    out = []
    for i in range(bf.size - 1):
        for j in range(bd.size - 1):
            out.append(np.flatnonzero((F >= bf[i] - ef) & (F <= bf[i + 1] + ef) & (D >= bd[j] - ed)
                                      & (D <= bd[j + 1] + ed)))
    return out


def _interp(table: np.ndarray, grid: np.ndarray, pts: np.ndarray, x: np.ndarray) -> np.ndarray:
    """Linear interpolation along the gain grid: ``table[pts, k(x)]`` for ``x`` of shape ``(V, len(pts))``."""
    idx = np.clip(np.searchsorted(grid, x), 1, grid.size - 1)
    t = (x - grid[idx - 1]) / (grid[idx] - grid[idx - 1])
    t = t.reshape(t.shape + (1,) * (table.ndim - 2))
    return table[pts, idx - 1] * (1.0 - t) + table[pts, idx] * t


def fit_robust_schedule(result: SweepResult, fills: Sequence[float], dihedrals: Sequence[float], *,
                        smoothness: float = 0.02, temperature: float = 0.01, buffer: float = 0.05,
                        constrained: Sequence[str] = DUTCH_ROLL_CRITERIA, max_sweeps: int = 100,
                        source: str = "") -> RobustFit:
    """Fit a gain table for the worst case between its breakpoints, starting from the best fixed gain.

    The table ``G`` (breakpoints ``fills x dihedrals``, bilinear interpolation) maximizes

    ``Phi(G) = sum_cells softmin_tau {J_p(g_p(G)) : p in cell} - smoothness * sum_edges (G_a - G_b)^2``

    over the fit points ``p`` of ``result`` (denser than the breakpoints and inside every
    cell, also the cells that straddle the gravity-fixity boundary; see
    :func:`fit_points`), where ``g_p(G)`` is the interpolated gain at ``p`` and ``J_p``
    the per-point objective of :func:`candidate_scores`, interpolated linearly along the
    candidate gains.  The first term is each cell's worst case (a soft minimum,
    :func:`softmin`), the second a smoothness penalty on neighbouring entries (along fill
    and along dihedral).  Subject to floors, per fit point ``p`` and for the objective
    and each ``constrained`` criterion ``c``:

    ``m_c,p(G) >= min(m_c,p(k0), min_q m_c,q(k0) + buffer)``

    with ``k0`` the best fixed gain on the fit set (:meth:`SweepResult.best_fixed`): the
    schedule's worst case can never fall below the fixed gain's, and only where the
    fixed gain is itself within ``buffer`` of its worst case does the floor follow it.
    The search starts from ``G = k0`` everywhere (feasible, so ``Phi`` can only rise)
    and runs coordinate ascent: each entry in turn takes the candidate gain that
    maximizes ``Phi`` among those meeting the floors, until a sweep changes nothing.

    Parameters
    ----------
    result : SweepResult
        Sweep on the fit points (one washout, or several: the best fixed pair's washout
        is used).
    fills, dihedrals : sequence of float
        Breakpoints of the table (dihedral in rad), within the fit points' range.
    smoothness : float
        Penalty per squared neighbour difference [1/s^2].
    temperature : float
        Soft-minimum temperature over the points of a cell.
    buffer : float
        See the floors above (normalized margin).
    constrained : sequence of str
        Criteria of :data:`OBJECTIVE_CRITERIA` with floors (default the Dutch roll ones).
    max_sweeps : int
    source : str
        Provenance text stored with the schedule.

    Returns
    -------
    RobustFit
    """
    bf, bd = np.asarray(fills, dtype=float), np.asarray(dihedrals, dtype=float)
    pf, pd = result.fills, result.dihedrals
    for key, b, p in (("fills", bf, pf), ("dihedrals", bd, pd)):
        if b.ndim != 1 or b.size < 2 or not np.all(np.diff(b) > 0):
            raise InputError("breakpoints must be >= 2 strictly increasing numbers", key=key, value=b.tolist())
        if b[0] < p[0] - 1e-12 or b[-1] > p[-1] + 1e-12:
            raise InputError(f"breakpoints must lie within the fit points' range {p[0]:g}..{p[-1]:g}", key=key,
                             value=b.tolist())
    bad = [c for c in constrained if c not in OBJECTIVE_CRITERIA]
    if bad:
        raise InputError(f"expected criteria from {list(OBJECTIVE_CRITERIA)}", key="constrained", value=bad)
    for key, v in (("smoothness", smoothness), ("temperature", temperature), ("buffer", buffer)):
        if not (math.isfinite(v) and v >= 0):
            raise InputError(f"{key} must be a finite number >= 0", key=key, value=v)
    k0, a0, _ = result.best_fixed()
    iw = int(np.argmin(np.abs(result.washouts - a0)))
    grid = result.gains
    if grid.size < 2 or not np.all(np.diff(grid) > 0):
        raise InputError("the sweep's candidate gains must be >= 2 increasing values", key="gains",
                         value=grid.tolist())
    P = pf.size * pd.size
    J = result.objective[:, :, iw, :].reshape(P, grid.size)
    M = result.margins[:, :, iw, :, :].reshape(P, grid.size, len(OBJECTIVE_CRITERIA))
    ci = [OBJECTIVE_CRITERIA.index(c) for c in constrained]
    T = np.concatenate([J[:, :, None], M[:, :, ci]], axis=2)  # constrained quantities (P, K, 1 + len(ci))
    i0 = int(np.argmin(np.abs(grid - k0)))
    t0 = T[:, i0, :]
    floor = np.minimum(t0, t0.min(axis=0, keepdims=True) + buffer) - 1e-12
    W = _weights(bf, bd, pf, pd)
    cells = _cells(bf, bd, pf, pd)
    nf, nd = bf.size, bd.size
    G = np.full((nf, nd), float(grid[i0]))
    gp = W @ G.ravel()
    allp = np.arange(P)

    def cell_scores(Jp: np.ndarray) -> np.ndarray:
        return np.array([softmin(Jp[c], temperature) for c in cells]).reshape(nf - 1, nd - 1)

    def phi(Gt: np.ndarray, Jp: np.ndarray) -> float:
        return float(cell_scores(Jp).sum() - smoothness * ((np.diff(Gt, axis=0) ** 2).sum()
                                                           + (np.diff(Gt, axis=1) ** 2).sum()))

    sweeps = 0
    for sweeps in range(1, max_sweeps + 1):
        changed = False
        for a in range(nf):
            for b in range(nd):
                e = a * nd + b
                pts = np.flatnonzero(W[:, e] > 0)
                adj = [(ca, cb) for ca in (a - 1, a) for cb in (b - 1, b) if 0 <= ca < nf - 1 and 0 <= cb < nd - 1]
                x = gp[pts][None, :] + W[pts, e][None, :] * (grid[:, None] - G[a, b])  # (K, len(pts))
                Tn = _interp(T, grid, pts, x)  # (K, len(pts), q)
                ok = np.all(Tn >= floor[pts][None], axis=(1, 2))
                loc = {p: i for i, p in enumerate(pts)}
                Jn = Tn[:, :, 0]
                score = np.zeros(grid.size)
                for ca, cb in adj:
                    members = cells[ca * (nd - 1) + cb]
                    inside = np.array([loc.get(p, -1) for p in members])
                    vals = np.where(inside[None, :] >= 0, Jn[:, np.maximum(inside, 0)],
                                    _interp(T, grid, members, gp[members][None, :])[:, :, 0])
                    score += softmin(vals, temperature, axis=1)
                nbs = [G[u, v] for u, v in ((a - 1, b), (a + 1, b), (a, b - 1), (a, b + 1)) if 0 <= u < nf and 0 <= v < nd]
                score -= smoothness * sum((grid - g) ** 2 for g in nbs)
                score = np.where(ok, score, -np.inf)
                kbest = int(np.argmax(score))
                cur = int(np.argmin(np.abs(grid - G[a, b])))
                if ok[kbest] and score[kbest] > score[cur] + 1e-12 and grid[kbest] != G[a, b]:
                    gp[pts] = x[kbest]
                    G[a, b] = float(grid[kbest])
                    changed = True
        if not changed:
            break
    Jp = _interp(J, grid, allp, gp[None, :])[0]
    Mp = _interp(M, grid, allp, gp[None, :])[0]
    G0 = np.full((nf, nd), float(grid[i0]))
    sign = 1.0 if result.convention == "cr2144" else -1.0
    sched = GainSchedule(bf, bd, sign * G, None, "linear", result.convention,
                         source or "yawdamper.design.schedule.fit_robust_schedule (cell worst case, smoothness "
                         "penalty, floors at the best fixed gain)")
    shape = (pf.size, pd.size)
    return RobustFit(sched, float(grid[i0]), float(result.washouts[iw]), result, Jp.reshape(shape),
                     J[:, i0].reshape(shape), Mp.reshape(shape + (M.shape[2],)),
                     M[:, i0, :].reshape(shape + (M.shape[2],)), cell_scores(Jp), cell_scores(J[:, i0]),
                     phi(G, Jp), phi(G0, J[:, i0]), sweeps, float(smoothness), tuple(constrained))


def robust_schedule(plant: Plant, design: Design, fills: Sequence[float] | None = None,
                    dihedrals: Sequence[float] | None = None, gains: Sequence[float] = DEFAULT_GAINS,
                    washouts: Sequence[float] | None = None, subdivisions: int = 3,
                    settings: ObjectiveSettings | None = None, executor: Executor | None = None,
                    progress: bool = True, **fit_options: Any) -> RobustFit:
    """Sweep the fit points of a table and fit a robust, smooth schedule (:func:`fit_robust_schedule`).

    Parameters
    ----------
    plant : Plant
    design : Design
        Damper structure, formulation, criteria and envelope (default breakpoints:
        :meth:`Envelope.design_points`).
    fills, dihedrals : sequence of float, optional
        Table breakpoints (dihedral in rad).
    gains : sequence of float
        Candidate gains, CR-2144 convention [s].
    washouts : sequence of float, optional
        Candidate washouts [1/s] (default the design's): the best fixed pair's washout
        is kept fixed and only the gain is scheduled.
    subdivisions : int
        Fit points per breakpoint interval (:func:`fit_points`).
    settings : ObjectiveSettings, optional
    executor : concurrent.futures.Executor, optional
        One task per fit-point fill row.
    progress : bool
        Progress bar on stderr.
    **fit_options
        ``smoothness``, ``temperature``, ``buffer``, ``constrained``, ``max_sweeps``,
        ``source`` of :func:`fit_robust_schedule`.

    Returns
    -------
    RobustFit
    """
    allowed = {"smoothness", "temperature", "buffer", "constrained", "max_sweeps", "source"}
    extra = set(fit_options) - allowed
    if extra:
        raise InputError(f"unknown fit option; expected some of {sorted(allowed)}", key="fit_options",
                         value=sorted(extra))
    df, dd = design.envelope.design_points()
    bf = np.asarray(df if fills is None else fills, dtype=float)
    bd = np.asarray(dd if dihedrals is None else dihedrals, dtype=float)
    pf, pd = fit_points(bf, bd, subdivisions)
    res = sweep(plant, design, pf, pd, gains, washouts, settings, executor, progress)
    return fit_robust_schedule(res, bf, bd, **fit_options)


def scheduled_design(design: Design, schedule: GainSchedule, name: str | None = None,
                     description: str | None = None, washout: float | None = None) -> Design:
    """``design`` with ``schedule`` attached.

    Parameters
    ----------
    design : Design
    schedule : GainSchedule
    name, description : str, optional
        Default: the design's.
    washout : float, optional
        Fixed washout frequency of the damper [1/s] (e.g. :attr:`RobustFit.washout`);
        default the design's.

    Returns
    -------
    Design
    """
    damper = design.damper if washout is None else replace(design.damper, washout=float(washout))
    return replace(design, schedule=schedule, damper=damper, name=name or design.name,
                   description=design.description if description is None else description)


# ----------------------------------------------------------------------------------------
def schedule_to_dict(schedule: GainSchedule) -> dict[str, Any]:
    """Plain-data form of a schedule (the ``[schedule]`` table of a design file)."""
    out: dict[str, Any] = {"interpolation": schedule.interpolation, "source": schedule.source,
                           "fill": [round(float(x), 6) for x in schedule.fill],
                           "dihedral_deg": [round(float(x) / deg, 6) for x in schedule.dihedral],
                           "gain_s": [[round(float(v), 6) for v in row] for row in schedule.gain]}
    if schedule.washout is not None:
        out["washout_per_s"] = [[round(float(v), 6) for v in row] for row in schedule.washout]
    return out


def _toml_value(v: Any) -> str:
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
    if isinstance(v, list):
        if v and isinstance(v[0], list):
            return "[\n" + ",\n".join("  " + _toml_value(r) for r in v) + ",\n]"
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    return repr(float(v)) if isinstance(v, float) else str(v)


def schedule_to_toml(schedule: GainSchedule) -> str:
    """The ``[schedule]`` table as TOML text (rows = fill, columns = dihedral)."""
    d = schedule_to_dict(schedule)
    lines = ["[schedule]", "# rows: fill breakpoints; columns: dihedral breakpoints"]
    lines += [f"{k} = {_toml_value(v)}" for k, v in d.items()]
    return "\n".join(lines) + "\n"


def schedule_to_statefbk(schedule: GainSchedule) -> tuple[list[np.ndarray], list[list[float]]]:
    """``(gains, points)`` as ``control.create_statefbk_iosystem`` takes a gain schedule.

    Each gain is a 1x1 array (rudder command per washed-out yaw rate, the schedule's
    convention); each point is ``[fill, dihedral_rad]``.  Use with
    ``gainsched_method="linear"``; note that python-control schedules *state*
    feedback, so the yaw damper must be posed as feedback of the washout output.
    """
    gains, points = [], []
    for i, f in enumerate(schedule.fill):
        for j, d in enumerate(schedule.dihedral):
            gains.append(np.array([[schedule.gain[i, j]]]))
            points.append([float(f), float(d)])
    return gains, points


def schedule_to_jsbsim(schedule: GainSchedule, input_property: str = "fcs/yaw-damper-washout-out",
                       fill_property: str = "propulsion/tank[1]/pct-full",
                       dihedral_property: str = "metrics/dihedral-deg", name: str = "fcs/yaw-damper-gain") -> str:
    """A JSBSim ``<scheduled_gain>`` XML snippet of the gain table.

    Fill is written in percent (JSBSim's ``pct-full``), dihedral in degrees.  The gain
    is in the schedule's rudder convention: check the sign against the JSBSim model's
    rudder convention before use.
    """
    cols = "".join(f"{float(d) / deg:10.3f}" for d in schedule.dihedral)
    rows = "\n".join(f"        {100 * float(f):8.2f}" + "".join(f"{float(v):10.4f}" for v in row)
                     for f, row in zip(schedule.fill, schedule.gain))
    return (f'<scheduled_gain name="{name}">\n'
            f"  <!-- yawdamper GainSchedule, {schedule.convention} rudder convention, gain in s -->\n"
            f"  <input>{input_property}</input>\n"
            "  <table>\n"
            f'    <independentVar lookup="row">{fill_property}</independentVar>\n'
            f'    <independentVar lookup="column">{dihedral_property}</independentVar>\n'
            "    <tableData>\n"
            f"                {cols}\n{rows}\n"
            "    </tableData>\n"
            "  </table>\n"
            "</scheduled_gain>\n")


# ----------------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class ScheduleComparison:
    """A scheduled design and a fixed-gain baseline evaluated on the same off-grid set."""

    scheduled: EnvelopeEvaluation
    baseline: EnvelopeEvaluation

    def summary(self) -> str:
        """Both summaries, one after the other."""
        return self.scheduled.summary() + "\n" + self.baseline.summary()


def compare_schedule(plant: Plant, scheduled: Design, baseline: Design, fills: Sequence[float] | None = None,
                     dihedrals: Sequence[float] | None = None, executor: Executor | None = None,
                     progress: bool = True) -> ScheduleComparison:
    """Evaluate a scheduled design next to a fixed-gain baseline on the same (off-grid) points.

    Defaults to the scheduled design's check points (:meth:`Envelope.check_points`),
    which are denser than and off the schedule's design grid.
    """
    cf, cd = scheduled.envelope.check_points()
    f = cf if fills is None else fills
    d = cd if dihedrals is None else dihedrals
    return ScheduleComparison(evaluate_envelope(plant, scheduled, f, d, executor, progress),
                              evaluate_envelope(plant, baseline, f, d, executor, progress))
