"""The evidence a verdict rests on, computed with library calls: the same calls the report makes.

Each function is one analysis of :class:`~.records.DesignResults` as ``design-report`` runs it
(:mod:`yawdamper.report.sections` calls these functions for its envelope, certificate-map and
limit-cycle sections, so a verdict computed here and the gate's are the same function of the same
inputs); :func:`~.engine.assess` calls them all.  The ``--quick`` sizes live here too
(:data:`QUICK_ENVELOPE_SHAPE`, :data:`QUICK_LMI_DEPTH`, :data:`ROBUST_MARGIN_QUICK_TIME_LIMIT`).
"""

from __future__ import annotations

from concurrent.futures import Executor

import numpy as np

from ..campaign import CampaignResult, run_campaign, spec_from_settings, store_directory
from ..design.cycle_criterion import LimitCycleCriterion, limit_cycle_criterion
from ..design.evaluate import ConditionsEvaluation, EnvelopeEvaluation, evaluate_envelope
from ..design.schema import LIMIT_CYCLE_QUICK_GRID, Design
from ..plant import Plant
from ..progress import Progress
from ..robust import CertificateMap
from ..robust import design_lft as _lft
from ..robust.criteria import certify_design, plan_maps
from ..robust.design_lft import RobustMarginCriterion

__all__ = ["QUICK_ENVELOPE_SHAPE", "QUICK_LMI_DEPTH", "LMI_DEPTH", "ROBUST_MARGIN_QUICK_TIME_LIMIT",
           "ROBUST_MARGIN_TIME_LIMIT", "nominal_point",
           "envelope_evidence", "grid_description", "map_evidence", "limit_cycle_evidence",
           "limit_cycle_description", "robust_margin_evidence", "campaign_evidence"]

#: (n_fill, n_dihedral) cell midpoints of the ``--quick`` envelope evaluation (a full run: the
#: design file's check grid).
QUICK_ENVELOPE_SHAPE = (6, 5)
#: Branch-and-bound depth limit of every certificate map, ``--quick`` and full run.  Every map of
#: the shipped designs is conclusive at depth 11 or less, so both give them the same verdicts.
QUICK_LMI_DEPTH, LMI_DEPTH = 12, 14
#: Seconds of the ``robust_margin`` proof over the envelope: a full report (the issue's budget) and
#: ``--quick``.
ROBUST_MARGIN_TIME_LIMIT = 120.0
ROBUST_MARGIN_QUICK_TIME_LIMIT = 60.0


def nominal_point(plant: Plant, design: Design) -> tuple[float, float]:
    """(fill, dihedral [rad]) of the plant as loaded, for the design's envelope tanks.

    Parameters
    ----------
    plant : Plant
    design : Design

    Returns
    -------
    (float, float)
    """
    wing = [t for t in plant.tanks if t.placement != "center"]
    chosen = [t for t in plant.tanks if t.name in design.envelope.tanks] or wing or list(plant.tanks)
    fill = float(chosen[0].fill) if chosen else 0.0
    dih = float(wing[0].dihedral) if wing else 0.0
    return fill, dih


def envelope_evidence(plant: Plant, design: Design, shape: tuple[int, int] | None = None, *,
                      executor: Executor | None = None, progress: bool = False) -> EnvelopeEvaluation:
    """Every point criterion over the design's check points (:meth:`~yawdamper.design.schema.Design.check_points`).

    Parameters
    ----------
    plant : Plant
    design : Design
    shape : (int, int), optional
        Cell midpoints (n_fill, n_dihedral); None: the design file's check grid
        (``--quick``: :data:`QUICK_ENVELOPE_SHAPE`).
    executor : concurrent.futures.Executor, optional
    progress : bool

    Returns
    -------
    EnvelopeEvaluation
    """
    fills, dihs = design.check_points(shape)
    return evaluate_envelope(plant, design, fills, dihs, executor=executor, progress=progress)


def grid_description(ev: EnvelopeEvaluation) -> str:
    """What the evaluation points are, for the scope of a grid verdict (read from the points).

    Parameters
    ----------
    ev : EnvelopeEvaluation

    Returns
    -------
    str
    """
    env = ev.design.envelope
    edges = (np.isclose(ev.fills.min(), env.fill_range[0]) and np.isclose(ev.fills.max(), env.fill_range[1])
             and np.isclose(ev.dihedrals.min(), env.dihedral_range[0])
             and np.isclose(ev.dihedrals.max(), env.dihedral_range[1]))
    where = "cell midpoints, envelope edges and corners" if edges else "the points given, not every edge"
    sch = ev.design.schedule or ev.design.q_schedule
    if (sch is not None and sch.fill is not None and sch.dihedral is not None and np.all(np.isin(sch.fill, ev.fills))
            and np.all(np.isin(sch.dihedral, ev.dihedrals))):
        where += ", schedule breakpoints"
    conds = f"{len(ev.conditions)} conditions x " if isinstance(ev, ConditionsEvaluation) else ""
    return f"{conds}{ev.fills.size} x {ev.dihedrals.size} grid: {where}"


def map_evidence(plant: Plant, design: Design, max_depth: int = LMI_DEPTH, *, executor: Executor | None = None,
                 progress: Progress | None = None) -> dict[str, CertificateMap]:
    """The certificate maps that decide the design's required criteria over its whole envelope.

    :func:`yawdamper.robust.criteria.plan_maps` picks them, :func:`~yawdamper.robust.criteria.certify_design`
    proves them.

    Parameters
    ----------
    plant : Plant
    design : Design
    max_depth : int
        Branch-and-bound depth limit (``--quick``: :data:`QUICK_LMI_DEPTH`).
    executor : concurrent.futures.Executor, optional
    progress : Progress, optional

    Returns
    -------
    dict of str to CertificateMap
    """
    return certify_design(plant, design, plan_maps(design), max_depth=max_depth, executor=executor,
                          progress=progress)


def limit_cycle_description(lc: LimitCycleCriterion, design: Design, quick: bool, loaded: bool) -> str:
    """What the limit-cycle points are, for the scope of its grid verdict.

    Parameters
    ----------
    lc : LimitCycleCriterion
    design : Design
    quick : bool
        The ``--quick`` point set.
    loaded : bool
        Whether the plant's loaded point is among the points.

    Returns
    -------
    str
    """
    g = LIMIT_CYCLE_QUICK_GRID if quick else design.criteria.limit_cycle_grid
    where = ", the plant's loaded point" if loaded else ""
    return (f"{lc.fills.size} x {lc.dihedrals.size} grid: {g[0]} x {g[1]} cell midpoints, envelope edges and "
            f"corners{where}; harmonic balance at each point")


def limit_cycle_evidence(plant: Plant, design: Design, quick: bool = False, *, progress: bool = False
                         ) -> tuple[LimitCycleCriterion, str]:
    """``limit_cycle`` on the design's limit-cycle point set, and what the points are.

    The point set is :meth:`~yawdamper.design.schema.Design.limit_cycle_points` (``quick``: 1 x 1
    cell midpoints and the edges; else the design's ``limit_cycle_grid``, the edges and the plant's
    loaded point, :func:`nominal_point`).

    Parameters
    ----------
    plant : Plant
    design : Design
    quick : bool
    progress : bool

    Returns
    -------
    (LimitCycleCriterion, str)
        The criterion and :func:`limit_cycle_description` of its points.
    """
    loaded = nominal_point(plant, design)
    # the quick set is the midpoint and the edges (3 x 3): the loaded point's row and column would
    # add sloshing points at about 1 s of CPU each with the damper on
    fills, dihs = design.limit_cycle_points(quick, None if quick else loaded)
    lc = limit_cycle_criterion(plant, design, fills=fills, dihedrals=dihs, progress=progress)
    inside = bool(np.any(np.isclose(fills, loaded[0])) and np.any(np.isclose(dihs, loaded[1])))
    return lc, limit_cycle_description(lc, design, quick, inside)


def robust_margin_evidence(plant: Plant, design: Design, quick: bool = False, *,
                           executor: Executor | None = None) -> RobustMarginCriterion:
    """``robust_margin``: the declared box proved over the whole envelope (:mod:`yawdamper.robust.envelope_mu`).

    Parameters
    ----------
    plant : Plant
    design : Design
    quick : bool
        The proof's time budget: :data:`ROBUST_MARGIN_QUICK_TIME_LIMIT` (else
        :data:`ROBUST_MARGIN_TIME_LIMIT`); cells left undecided make it inconclusive, a failure.
    executor : concurrent.futures.Executor, optional
        The proof's cells are decided on it.

    Returns
    -------
    RobustMarginCriterion
    """
    limit = ROBUST_MARGIN_QUICK_TIME_LIMIT if quick else ROBUST_MARGIN_TIME_LIMIT
    return _lft.robust_margin_criterion(plant, design, time_limit=limit, executor=executor)


def campaign_evidence(plant: Plant, design: Design, store: str | None = None, *, executor: Executor | None = None,
                      progress: Progress | bool = False) -> CampaignResult | None:
    """The Monte Carlo campaign of the design's ``[clearance]`` section (None without one).

    The one recipe (the report's clearance section calls it): :func:`yawdamper.campaign.spec_from_settings`,
    the store directory under ``store`` (:func:`yawdamper.campaign.store_directory`), then
    :func:`yawdamper.campaign.run_campaign`.

    Parameters
    ----------
    plant : Plant
    design : Design
    store : str, optional
        Directory of the campaign stores; None keeps the campaign in memory.
    executor : concurrent.futures.Executor, optional
    progress : Progress or bool

    Returns
    -------
    CampaignResult or None
    """
    if design.clearance is None:
        return None
    spec = spec_from_settings(plant, design.clearance)
    out = None if store is None else store_directory(store, plant, design, spec)
    return run_campaign(plant, design, spec, out=out, executor=executor, progress=progress)
