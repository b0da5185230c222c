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
    """Thresholds and weights of the sweep objective (see the module docstring).

    Attributes
    ----------
    thresholds : tuple of float
        Required-level thresholds of :data:`OBJECTIVE_CRITERIA` (zeta [-], zeta*omega
        [rad/s], omega [rad/s], roll tau max [s], spiral T2 min [s], disk alpha [-]).
    cap : float
        Upper cap of each normalized margin.
    penalty : float
        Objective penalty per second of gain.
    """

    thresholds: tuple[float, ...]
    cap: float = 1.0
    penalty: float = 0.005

    @classmethod
    def from_design(cls, design: Design, criteria: CriteriaData | None = None, cap: float = 1.0,
                    penalty: float = 0.005) -> ObjectiveSettings:
        """Thresholds at the design's class, category and required level."""
        cs = design.criteria
        cd = criteria or load_criteria(choice=cs.choice)
        lv = cs.level
        dr = cd.dutch_roll[(lv, cs.category, cs.aircraft_class)]
        key = (cs.category, cs.aircraft_class)
        return cls((dr.zeta_min, dr.zeta_omega_min, dr.omega_min, cd.roll_tau_max[key][lv - 1],
                    cd.spiral_t2_min[key][lv - 1], disk_alpha_from_gm_db(cs.requirement.disk_margin_gm_db)),
                   cap, penalty)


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
    J = m.min(axis=1) - settings.penalty * np.abs(k)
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


def scheduled_design(design: Design, schedule: GainSchedule, name: str | None = None,
                     description: str | None = None) -> Design:
    """``design`` with ``schedule`` attached."""
    return replace(design, schedule=schedule, name=name or design.name,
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
