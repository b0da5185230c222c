"""Which certificate map proves each handling-qualities criterion over the whole envelope.

A grid evaluation is evidence about its points only; the criteria a map can prove are
decided by one (:data:`CERTIFIED_BY`):

============================  ==================  ===============================================
criterion                     map                 proved at every point of the envelope
============================  ==================  ===============================================
``closed_loop_stable``        ``stability``       every root has ``Re < 0`` (heading excepted)
``spiral_T2``                 ``spiral_decay``    every root has ``Re < ln 2 / T2_min``
                                                  (MIL-F-8785C 3.3.1.3: no aperiodic divergence
                                                  doubling faster than ``T2_min``)
``dutch_roll_zeta``           ``dutch_roll``      MIL-F-8785C 3.3.1.1 Table VI minimums
``dutch_roll_zeta_omega``     ``dutch_roll``      (``zeta``, ``zeta omega``, ``omega``) of the
``dutch_roll_omega``          ``dutch_roll``      required level
``lmi_spiral_decay``          ``spiral_decay``    as ``spiral_T2``
``lmi_dutch_roll_damping``    ``dutch_roll``      all three Dutch roll minimums
============================  ==================  ===============================================

A certified stability map also proves the spiral criterion (``Re < 0 < ln 2 / T2``; the same
Lyapunov matrices satisfy the decay LMI with ``sigma > 0``), so the spiral map is computed only
where the stability map does not pass.  The Dutch roll map is computed with the minimums of
the required Dutch roll criteria only (the others relaxed to a negligible bound); when it is
violated and more than one is required, one map per criterion says which fails (an
inconclusive map leaves every Dutch roll criterion it covers unproved).

A design that accepts a slow spiral divergence (``[criteria] spiral_divergence = "accept"``,
MIL-F-8785C 3.3.1.3) has ``closed_loop_stable`` proved by the stability map where that map is
certified everywhere; elsewhere by the spiral-decay map (every root ``Re < ln 2 / T2_min``),
with the rest, that the one root with ``Re >= 0`` is real, from the grid
(:data:`ACCEPTED_DIVERGENCE`); a stability-map witness that is oscillatory refutes it.

Not proved by any map (evidence of the grid only, stated in each outcome): ``roll_tau``, the
margins, and the raise of the ``zeta omega`` minimum where ``omega^2 |phi/beta| > 20``
(MIL-F-8785C Table VI footnote; the map proves the Table VI value).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from concurrent.futures import Executor
from dataclasses import dataclass

from ..design.requirements import CATALOGUE, real_roots
from ..design.schema import Design, design_requirements
from ..design.schema.conditions import CONDITION_SEP
from ..plant import Plant
from ..progress import Progress
from ..threads import one_blas_thread
from .bnb import CellResult, CertificateMap, Criterion, certificate_map

__all__ = ["ACCEPTED_DIVERGENCE", "CERTIFIED_BY", "DUTCH_ROLL_CRITERIA", "MapPlan", "plan_maps", "certify_design",
           "condition_maps", "deciding_map", "oscillatory_instability"]

#: The map kind that decides each criterion over the whole envelope (the requirements kernel's
#: :attr:`~yawdamper.design.requirements.CriterionInfo.map_kind`).
CERTIFIED_BY: dict[str, str] = {n: c.map_kind for n, c in CATALOGUE.items() if c.map_kind is not None}
#: How ``closed_loop_stable`` is decided where a slow spiral divergence is accepted and the stability
#: map is not certified everywhere (the implication :func:`deciding_map` reports).
ACCEPTED_DIVERGENCE = ("slow spiral divergence accepted (spiral_divergence = \"accept\"): the map proves every "
                       "root Re < ln 2 / T2_min; that the one root with Re >= 0 is real rests on the grid")
#: The Dutch roll criteria, in the order of the map's ``dutch_roll`` thresholds.
DUTCH_ROLL_CRITERIA = tuple(n for n, c in CATALOGUE.items() if c.map_kind == "dutch_roll" and c.kind != "cert")
#: A Dutch roll minimum that is not required (it constrains nothing the model can reach).
_RELAXED = 1e-6


@dataclass(frozen=True)
class MapPlan:
    """The maps a design's required criteria call for, with their thresholds.

    Attributes
    ----------
    stability, spiral : bool
        Whether ``closed_loop_stable`` / the spiral criterion is required.
    t2_min : float
        Minimum time to double [s] (MIL-F-8785C Table VIII, the required level).
    dutch_roll : tuple of float or None
        ``(zeta, zeta omega [rad/s], omega [rad/s])`` minimums of Table VI for the required
        level, relaxed for the Dutch roll criteria not required; None: no Dutch roll map.
    dutch_roll_names : tuple of str
        The Dutch roll criteria required (``lmi_dutch_roll_damping`` requires all three).
    """

    stability: bool
    spiral: bool
    t2_min: float
    dutch_roll: tuple[float, float, float] | None
    dutch_roll_names: tuple[str, ...]


def plan_maps(design: Design, names: Sequence[str] | None = None) -> MapPlan:
    """The certificate maps for ``names`` (default the design's required criteria).

    Thresholds are those of the design's class, category, required level and threshold
    choice (MIL-F-8785C Tables VI and VIII via :func:`yawdamper.design.requirements.criteria.load_criteria`).

    Parameters
    ----------
    design : Design
    names : sequence of str, optional
    """
    cs = design.criteria
    req = tuple(cs.names if names is None else names)
    rq = design_requirements(cs)
    t2 = rq.t2_min
    dr_names = DUTCH_ROLL_CRITERIA if "lmi_dutch_roll_damping" in req else tuple(
        n for n in DUTCH_ROLL_CRITERIA if n in req)
    dr: tuple[float, float, float] | None = None
    if dr_names:
        full = rq.dutch_roll_minimums
        z, zw, w = (max(float(v), _RELAXED) if n in dr_names else _RELAXED
                    for n, v in zip(DUTCH_ROLL_CRITERIA, full, strict=True))
        dr = (z, zw, w)
    accept = rq.accepted_divergence > 0 and "closed_loop_stable" in req
    return MapPlan(stability="closed_loop_stable" in req,
                   spiral=accept or any(n in req for n in ("spiral_T2", "lmi_spiral_decay")),
                   t2_min=t2 if math.isfinite(t2) else math.inf, dutch_roll=dr, dutch_roll_names=dr_names)


@one_blas_thread
def certify_design(plant: Plant, design: Design, plan: MapPlan | None = None, *, max_depth: int = 14,
                   executor: Executor | None = None, progress: Progress | None = None
                   ) -> dict[str, CertificateMap]:
    """The certificate maps of a design's required criteria over its envelope.

    Parameters
    ----------
    plant : Plant
    design : Design
    plan : MapPlan, optional
        Default :func:`plan_maps` of the design's required criteria.
    max_depth : int
        Branch-and-bound depth limit of every map (the shipped designs certify at <= 10).
    executor : concurrent.futures.Executor, optional
    progress : Progress, optional
        A bar per map (decided fraction of the envelope).

    Returns
    -------
    dict of str to CertificateMap
        Keyed by map kind (``"stability"``, ``"spiral_decay"``, ``"dutch_roll"``) and, when
        the Dutch roll map is violated with several Dutch roll criteria required, by criterion name
        (``"dutch_roll_zeta"`` ...: one map per criterion).  ``"spiral_decay"`` is absent when
        a passing stability map proves it.  A multi-condition design
        (:attr:`~yawdamper.design.schema.Design.multi_condition`) gets the maps of every
        condition's fill x dihedral box (the design resolved there, with that condition's
        category and scheduled gain), keyed ``"<condition>/<kind>"`` (:func:`condition_maps`
        splits them); ``plant`` then serves only the others, and ``plan`` applies to the
        conditions of the design's category (the others get :func:`plan_maps` of theirs).
    """
    if design.multi_condition:
        out: dict[str, CertificateMap] = {}
        for cond, at in design.condition_designs():
            same = plan is not None and at.criteria.category == design.criteria.category
            for k, m in certify_design(cond.plant, at, plan if same else None, max_depth=max_depth,
                                       executor=executor, progress=progress).items():
                out[f"{cond.name}{CONDITION_SEP}{k}"] = m
        return out
    design = design.resolved(plant)
    plan = plan or plan_maps(design)
    allow = design.criteria.lmi_inconclusive == "pass"

    def run(criterion: Criterion, dutch_roll: tuple[float, float, float] | None = None) -> CertificateMap:
        return certificate_map(plant, design, criterion=criterion, t2_min=plan.t2_min, dutch_roll=dutch_roll,
                               max_depth=max_depth, executor=executor, allow_inconclusive=allow, progress=progress)

    maps: dict[str, CertificateMap] = {}
    if plan.stability:
        maps["stability"] = run("stability")
    if plan.spiral and not (plan.stability and maps["stability"].certified_everywhere):
        maps["spiral_decay"] = run("spiral_decay")
    if plan.dutch_roll is not None:
        m = maps["dutch_roll"] = run("dutch_roll", plan.dutch_roll)
        if m.counts["violated"] and len(plan.dutch_roll_names) > 1:
            z, zw, w = plan.dutch_roll
            for name, one in zip(DUTCH_ROLL_CRITERIA, ((z, _RELAXED, _RELAXED), (_RELAXED, zw, _RELAXED),
                                                      (_RELAXED, _RELAXED, w)), strict=True):
                if name in plan.dutch_roll_names:
                    maps[name] = run("dutch_roll", one)
    return maps


def condition_maps(maps: Mapping[str, CertificateMap]) -> dict[str, dict[str, CertificateMap]]:
    """The maps of :func:`certify_design` per condition: ``{condition: {kind: map}}``.

    Single-condition maps (keys without ``"/"``) come back under the condition ``""``.
    """
    out: dict[str, dict[str, CertificateMap]] = {}
    for k, m in maps.items():
        cond, _, kind = k.rpartition(CONDITION_SEP)
        out.setdefault(cond, {})[kind] = m
    return out


def deciding_map(name: str, maps: Mapping[str, CertificateMap],
                 spiral_divergence: str = "reject") -> tuple[CertificateMap, str] | None:
    """The map that decides criterion ``name`` and how (``""``, or the implication used).

    ``None`` when no map decides it (not a map criterion, or its map was not computed).  With
    ``spiral_divergence = "accept"`` (the design's), ``closed_loop_stable`` falls back to the
    spiral-decay map where the stability map is not certified everywhere
    (:data:`ACCEPTED_DIVERGENCE`).

    Parameters
    ----------
    name : str
        The criterion.
    maps : mapping of str to CertificateMap
        The maps of one condition.
    spiral_divergence : {"reject", "accept"}
    """
    kind = CERTIFIED_BY.get(name)
    if kind is None:
        return None
    if (name == "closed_loop_stable" and spiral_divergence == "accept" and "spiral_decay" in maps
            and not ("stability" in maps and maps["stability"].certified_everywhere)):
        return maps["spiral_decay"], ACCEPTED_DIVERGENCE
    if name in maps:
        return maps[name], ""
    if kind in maps:
        return maps[kind], ""
    if kind == "spiral_decay" and "stability" in maps and maps["stability"].certified_everywhere:
        return maps["stability"], "which proves it (Re < 0 < ln 2 / T2_min)"
    return None


def oscillatory_instability(maps: Mapping[str, CertificateMap], tol: float = 1e-9) -> CellResult | None:
    """A stability-map cell whose witness is an oscillatory root with ``Re >= 0``, or None.

    Where a slow spiral divergence is accepted such a witness is a counterexample all the same:
    only one real root may lie in the right half plane.
    """
    m = maps.get("stability")
    if m is None:
        return None
    for c in m.cells:
        lam = c.witness_eigenvalue
        if c.status == "violated" and lam is not None and lam.real >= 0 and not real_roots(lam, tol):
            return c
    return None
