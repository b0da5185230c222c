"""The ``robust_margin`` criterion in the report and the gate: its section and its outcome.

The numerics are :func:`yawdamper.robust.design_lft.robust_margin_criterion`, run as the verdict
engine's evidence (:func:`yawdamper.verdict.evidence.robust_margin_evidence`; the declared box
proved at ``k >= 1`` over the whole fill x dihedral envelope, :mod:`yawdamper.robust.envelope_mu`);
this module only turns its result into a report section (summary and generic tables: the bracket,
each factor tried, the witness with its critical frequency, the parameter sensitivities); its
outcome is the verdict engine's (:func:`yawdamper.verdict.robust_margin_outcome`, handed on here).
Kept apart from :mod:`.sections` so the criterion's report code is in one place.
"""

from __future__ import annotations

import math
from typing import Any

from ..design.schema import Design
from ..plant import Plant
from ..verdict.evidence import robust_margin_evidence
from ..verdict.outcomes import robust_margin_outcome, robust_margin_witness
from .records import ReportOptions, Section

__all__ = ["ROBUST_MARGIN_TITLE", "robust_margin_section", "robust_margin_outcome"]

ROBUST_MARGIN_TITLE = "Robust stability margin of the declared uncertainty (over the whole envelope)"


def robust_margin_section(plant: Plant, design: Design, opts: ReportOptions
                          ) -> tuple[dict[str, Any], dict[str, Any]] | Section:
    """The section of ``robust_margin`` (computed only when the design requires it).

    The proof is the verdict engine's evidence (:func:`~yawdamper.verdict.evidence.robust_margin_evidence`:
    :data:`~yawdamper.verdict.evidence.ROBUST_MARGIN_QUICK_TIME_LIMIT` with ``--quick``, else
    :data:`~yawdamper.verdict.evidence.ROBUST_MARGIN_TIME_LIMIT`), so the report and the gate
    decide it alike.

    Returns
    -------
    (dict, dict) or Section
        The section data (``summary``, ``tables``, ``status``, ``scope``) and ``{"robust_margin": result}``
        for :class:`~.records.DesignResults`; a ``not_available`` section when not required.
    """
    key = "robust_margin"
    if key not in design.criteria.names:
        return Section(key, ROBUST_MARGIN_TITLE, "not_available",
                       "robust_margin is not required by this design (no robust margin computed)")
    rm = robust_margin_evidence(plant, design, opts.quick, executor=opts.executor)
    pm = rm.proof
    _, wtext = robust_margin_witness(rm)
    up = "inf" if math.isinf(pm.upper) else f"{pm.upper:.4g}"
    summary: list[list[Any]] = [
        ["verdict", f"{rm.status.upper()}: {rm.scope}"],
        ["parameters proved", ", ".join(rm.names)],
        ["declared, not covered (left at nominal)", ", ".join(rm.not_covered) or "none"],
        ["bracket over the whole envelope [lower proved, upper witness]", f"[{pm.lower:.4g}, {up}]"],
        ["witness", wtext],
        ["what is proved", pm.statement],
        ["wall time [s]", pm.elapsed]]
    rows = [[t.k, t.status, t.cells, t.elapsed, t.note] for t in pm.trials]
    sens = [[n, v] for n, v in sorted(pm.sensitivity.items(), key=lambda kv: -abs(kv[1]))]
    tables = [{"title": "Boxes tried (the envelope x the declared box scaled by k; a proof or a witness covers "
                        "the whole envelope)",
               "columns": ["k", "outcome", "cells", "time [s]", "note"], "rows": rows},
              {"title": "Sensitivity of the margin at the witness (% change per % change of each range)",
               "columns": ["parameter", "sensitivity [%]"], "rows": sens}]
    data = {"status": rm.status, "scope": rm.scope, "lower": pm.lower, "upper": pm.upper, "names": list(rm.names),
            "not_covered": list(rm.not_covered), "summary": summary, "tables": tables}
    return data, {"robust_margin": rm}
