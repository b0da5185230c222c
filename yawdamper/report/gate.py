"""The CI gate: pass/fail per design and criterion, exit codes and JUnit XML.

Exit codes of ``design-report --gate``: 0 when every criterion of every design passes,
1 when any fails, 2 on bad input or an internal error.  ``--check-expected`` instead
exits 0 iff every design's outcome equals the one recorded in its file (the paper's
baseline is expected to fail some criteria).  A criterion whose evaluation is not
available counts as a failure; an inconclusive LMI certificate counts as a failure
unless the design's criteria say ``lmi_inconclusive = "pass"``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

from ._util import fmt
from .collect import CRITERIA, CriterionOutcome, DesignRecord, Section

__all__ = ["criteria_outcomes", "GateResult", "gate", "write_junit", "EXIT_PASS", "EXIT_FAIL",
           "EXIT_ERROR"]

EXIT_PASS, EXIT_FAIL, EXIT_ERROR = 0, 1, 2


def _point_text(p: Mapping[str, Any]) -> str:
    return ", ".join(f"{k}={fmt(v)}" for k, v in p.items())


def criteria_outcomes(design: Any, sections: Mapping[str, Section],
                      results: Mapping[str, Any]) -> tuple[CriterionOutcome, ...]:
    """Pass/fail per criterion of one design from its collected sections.

    The envelope section supplies the handling-qualities and margin criteria, the LMI
    section the ``lmi_*`` criteria.  A required criterion without data is
    ``"not_available"`` (a failure); criteria evaluated but not required by the design
    are kept with ``required=False`` (shown, not gated).

    Parameters
    ----------
    design : Design
    sections : mapping of str to Section
    results : mapping
        Raw result objects (unused here; kept for symmetry with the figures).

    Returns
    -------
    tuple of CriterionOutcome
    """
    required = _required_criteria(design)
    have: dict[str, CriterionOutcome] = {}
    for key in ("envelope", "lmi"):
        sec = sections.get(key)
        if sec is None or not sec.ok:
            continue
        for c in sec.data.get("criteria", []):
            have[c["name"]] = CriterionOutcome(
                name=c["name"], status="pass" if c.get("passed") else "fail",
                value=c.get("worst_value"), threshold=c.get("threshold"),
                worst_point=c.get("worst_point") or {}, message=c.get("message", ""))
    out = []
    for name in required:
        if name in have:
            out.append(have[name])
        else:
            why = "not evaluated (its analysis is not available in this run)"
            out.append(CriterionOutcome(name, "not_available", message=why))
    for name, c in have.items():
        if name not in required:
            out.append(replace(c, required=False))
    order = {n: i for i, n in enumerate(CRITERIA)}
    return tuple(sorted(out, key=lambda c: (not c.required, order.get(c.name, len(order)))))


def _required_criteria(design: Any) -> tuple[str, ...]:
    crit = getattr(design, "criteria", None)
    names = getattr(crit, "names", None) or getattr(crit, "required", None)
    if callable(names):
        names = names()
    if names:
        return tuple(n for n in CRITERIA if n in set(names)) + tuple(
            n for n in names if n not in CRITERIA)
    return CRITERIA


@dataclass(frozen=True)
class GateResult:
    """Outcome of the gate over all designs.

    Attributes
    ----------
    exit_code : int
        0 pass, 1 fail.
    lines : tuple of str
        Human-readable summary, one line per design.
    check_expected : bool
        Whether the comparison was against the recorded expected outcomes.
    """

    exit_code: int
    lines: tuple[str, ...]
    check_expected: bool


def gate(designs: Sequence[DesignRecord], check_expected: bool = False) -> GateResult:
    """Decide the exit code of the gate.

    Parameters
    ----------
    designs : sequence of DesignRecord
    check_expected : bool
        Compare every design's outcome with the one its file records instead of
        requiring every criterion to pass.

    Returns
    -------
    GateResult
    """
    lines = []
    ok = True
    for d in designs:
        fails = list(d.failures)
        if check_expected:
            good = d.as_expected
            exp = d.expected.get("failures", [])
            lines.append(f"{'OK  ' if good else 'FAIL'} {d.name}: fails {fails or 'nothing'}; "
                         f"expected to fail {list(exp) or 'nothing'}")
        else:
            good = not fails
            lines.append(f"{'PASS' if good else 'FAIL'} {d.name}" +
                         (f": {', '.join(fails)}" if fails else ""))
        ok &= good
    return GateResult(EXIT_PASS if ok else EXIT_FAIL, tuple(lines), check_expected)


def _message(c: CriterionOutcome) -> str:
    parts = [c.message] if c.message else []
    if c.value is not None:
        parts.append(f"worst value {fmt(c.value)}" +
                     (f" (required {fmt(c.threshold)})" if c.threshold is not None else ""))
    if c.worst_point:
        parts.append(f"at {_point_text(c.worst_point)}")
    return "; ".join(parts) or c.status


def write_junit(designs: Sequence[DesignRecord], path: str | Path, check_expected: bool = False,
                elapsed: float = 0.0) -> Path:
    """Write one JUnit test case per design x criterion.

    A testsuite per design, a testcase per criterion (``classname`` = the design's slug);
    a failing criterion gets ``<failure message=...>`` with its worst point.  With
    ``check_expected`` a failure recorded as expected in the design file is reported as
    ``<skipped>`` and an unexpected pass as a failure.

    Parameters
    ----------
    designs : sequence of DesignRecord
    path : path
    check_expected : bool
    elapsed : float
        Total time [s] (shown on the root element).

    Returns
    -------
    Path
    """
    root = ET.Element("testsuites", name="design-report", time=f"{elapsed:.3f}")
    total = fails = skips = 0
    for d in designs:
        suite = ET.SubElement(root, "testsuite", name=d.name)
        n = nf = ns = 0
        expected = set(d.expected.get("failures", ()))
        for c in d.gated:
            n += 1
            case = ET.SubElement(suite, "testcase", name=c.name, classname=f"design-report.{d.slug}")
            msg = _message(c)
            if check_expected and c.name in expected:
                if c.passed:
                    nf += 1
                    ET.SubElement(case, "failure", message=f"expected to fail but passed; {msg}",
                                  type="UnexpectedPass").text = msg
                else:
                    ns += 1
                    ET.SubElement(case, "skipped", message=f"expected failure: {msg}")
            elif not c.passed:
                nf += 1
                kind = "NotAvailable" if c.status == "not_available" else "CriterionFailed"
                ET.SubElement(case, "failure", message=msg, type=kind).text = msg
        suite.set("tests", str(n))
        suite.set("failures", str(nf))
        suite.set("errors", "0")
        suite.set("skipped", str(ns))
        total, fails, skips = total + n, fails + nf, skips + ns
    root.set("tests", str(total))
    root.set("failures", str(fails))
    root.set("errors", "0")
    root.set("skipped", str(skips))
    ET.indent(root)
    p = Path(path)
    tmp = p.with_name(f".{p.name}.tmp")
    ET.ElementTree(root).write(tmp, encoding="utf-8", xml_declaration=True)
    tmp.replace(p)
    return p

