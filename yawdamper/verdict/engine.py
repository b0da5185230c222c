"""The two entry points: :func:`decide` a design's verdict from its results, or :func:`assess` it.

:func:`decide` takes :class:`~.records.DesignResults` the user computed with library calls (any
subset: a criterion whose analysis is missing is ``not_available``, a failure) and returns the
frozen :class:`~.records.Verdict`.  :func:`assess` computes the evidence first, with the same
library calls as ``design-report`` (:mod:`.evidence`), so its verdict equals the gate's for the
same options.  The report's collector (:mod:`yawdamper.report.collect`) calls :func:`decide` on
the results its sections computed.
"""

from __future__ import annotations

from concurrent.futures import Executor

from ..design.schema import Design
from ..plant import Plant
from ..progress import Progress
from .evidence import (
    LMI_DEPTH,
    QUICK_ENVELOPE_SHAPE,
    QUICK_LMI_DEPTH,
    campaign_evidence,
    envelope_evidence,
    grid_description,
    limit_cycle_evidence,
    map_evidence,
    robust_margin_evidence,
)
from .outcomes import criteria_outcomes, deciding_evidence, weakest
from .records import DesignResults, Verdict

__all__ = ["decide", "assess"]


def decide(design: Design, results: DesignResults, *, points: str | None = None,
           limit_cycle_points: str = "") -> Verdict:
    """A design's verdict from its typed results: every criterion's outcome with its evidence.

    Parameters
    ----------
    design : Design
        The design (its required criteria, ``spiral_divergence``, ``lmi_inconclusive``).
    results : DesignResults
        ``envelope`` (:func:`yawdamper.design.evaluate.evaluate_envelope`), ``lmi_maps``
        (:func:`yawdamper.robust.criteria.certify_design`), ``limit_cycle``, ``robust_margin``,
        ``campaign``: whichever were computed.
    points : str, optional
        What the envelope points are, for the scope of the grid verdicts; default
        :func:`~.evidence.grid_description` of ``results.envelope``.
    limit_cycle_points : str
        What the limit-cycle points are (:func:`~.evidence.limit_cycle_description`).

    Returns
    -------
    Verdict
    """
    if points is None:
        points = grid_description(results.envelope) if results.envelope is not None else ""
    outcomes = criteria_outcomes(design, results, points, limit_cycle_points)
    return Verdict(design.name, outcomes, tuple(weakest(outcomes)), deciding_evidence(outcomes), results)


def assess(plant: Plant, design: Design, *, quick: bool = False, envelope_shape: tuple[int, int] | None = None,
           lmi_depth: int | None = None, executor: Executor | None = None, progress: bool = False,
           campaign_store: str | None = None) -> Verdict:
    """Compute the evidence of every required criterion and decide the design's verdict.

    The envelope grid, the certificate maps, and where the design requires them the limit-cycle
    point set, the robust margin and the Monte Carlo campaign of its ``[clearance]`` section, each
    as ``design-report`` computes them (``quick``: as ``design-report --quick``); the verdict is the
    gate's for the same options.

    Parameters
    ----------
    plant : Plant
    design : Design
    quick : bool
        The ``--quick`` sizes (:data:`~.evidence.QUICK_ENVELOPE_SHAPE`, :data:`~.evidence.QUICK_LMI_DEPTH`,
        the 1 x 1 limit-cycle set, :data:`~.evidence.ROBUST_MARGIN_QUICK_TIME_LIMIT`).
    envelope_shape : (int, int), optional
        Cell midpoints of the envelope grid (default: ``quick``'s, else the design file's check grid).
    lmi_depth : int, optional
        Depth limit of the certificate maps (default: ``quick``'s, else :data:`~.evidence.LMI_DEPTH`).
    executor : concurrent.futures.Executor, optional
        Splits the envelope sweep, the maps and the campaign.
    progress : bool
        Progress lines on stderr.
    campaign_store : str, optional
        Directory of the campaign stores (a stored campaign is loaded, not run again).

    Returns
    -------
    Verdict
    """
    shape = envelope_shape or (QUICK_ENVELOPE_SHAPE if quick else None)
    depth = lmi_depth or (QUICK_LMI_DEPTH if quick else LMI_DEPTH)
    names = design.criteria.names
    bar = Progress(0, enabled=progress)
    ev = envelope_evidence(plant, design, shape, executor=executor, progress=progress)
    maps = map_evidence(plant, design, depth, executor=executor, progress=bar)
    lc, lc_points = (limit_cycle_evidence(plant, design, quick, progress=progress) if "limit_cycle" in names
                     else (None, ""))
    rm = (robust_margin_evidence(plant, design, quick, executor=executor)
          if "robust_margin" in names else None)
    campaign = campaign_evidence(plant, design, campaign_store, executor=executor, progress=bar)
    results = DesignResults(envelope=ev, lmi_maps=maps, limit_cycle=lc, robust_margin=rm, campaign=campaign)
    return decide(design, results, limit_cycle_points=lc_points)
