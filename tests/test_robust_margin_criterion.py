"""The design-file criterion ``robust_margin`` (issue 20 item 5): decided by the proof over the envelope.

Passes only when the declared box is proved at ``k >= 1`` over the whole fill x dihedral envelope
(:mod:`yawdamper.robust.envelope_mu`; evidence ``certificate``); fails on a witness at ``k <= 1``;
otherwise inconclusive, which fails.  The passing case is the part of the envelope where gravity
holds the fuel (no sloshing states), whose declared box the proof decides in seconds; the
shipped design's whole envelope is not proved in a short budget (inconclusive, a failure: README).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design.requirements import CATALOGUE
from yawdamper.design.schema import load_design
from yawdamper.report import robust_section
from yawdamper.report.records import ReportOptions, Section
from yawdamper.robust.design_lft import robust_margin_criterion
from yawdamper.robust.family import ClosedLoopFamily
from yawdamper.verdict import DesignResults, criteria_outcomes, evidence

ROOT = Path(__file__).resolve().parents[1]
PLANT = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
DESIGN_FILE = ROOT / "designs" / "envelope" / "scheduled-robust-margin.toml"


def _variant(tmp_path: Path, name: str, *pairs: tuple[str, str]) -> Path:
    text = DESIGN_FILE.read_text(encoding="utf-8").replace('plant = "../../plants/', f'plant = "{ROOT}/plants/')
    for old, new in pairs:
        assert old in text
        text = text.replace(old, new)
    p = tmp_path / f"{name}.toml"
    p.write_text(text, encoding="utf-8")
    return p


@pytest.fixture(scope="module")
def design():
    return load_design(DESIGN_FILE)


@pytest.fixture(scope="module")
def full_tank(tmp_path_factory):
    """The scheduled design on fill 0..0.3 x dihedral 6.5..7 deg, where gravity holds the fuel at a
    tank end over the whole declared box (no sloshing states: ``candidate_structures`` proves it)."""
    p = _variant(tmp_path_factory.mktemp("held"), "gravity-held",
                 ('fill_max = { value = 1.0,', 'fill_max = { value = 0.3,'),
                 ('dihedral_min = { value = -2.0,', 'dihedral_min = { value = 6.5,'))
    return load_design(p)


@pytest.fixture(scope="module")
def passing(full_tank):
    return robust_margin_criterion(PLANT, full_tank, time_limit=60.0, tol=0.5)


def test_catalogue_entry_is_a_proof_over_the_envelope():
    c = CATALOGUE["robust_margin"]
    assert c.kind == "cert" and c.group == "lmi" and c.map_kind is None
    assert c.evidence == "certificate" and "whole fill x dihedral envelope" in c.title


def test_declared_box_proved_over_the_whole_envelope_passes(passing):
    rm = passing
    assert rm.status == "pass" and rm.passed
    pm = rm.proof
    assert pm.lower >= 1.0 and pm.trials[0].k == 1.0 and pm.trials[0].status == "certified"
    assert "over the whole fill x dihedral envelope" in rm.scope
    # the non-affine slosh factors are proved, not excluded
    assert {"slosh_frequency_factor", "slosh_mass_factor", "N_r'", "gain_factor"} <= set(rm.names)
    assert "tank_axis_offset" in rm.not_covered and "tank_axis_offset" in rm.scope
    out = robust_section.robust_margin_outcome(rm)
    assert out.passed and out.evidence == "certificate" and out.threshold == 1.0 and out.value >= 1.0
    assert out.scope == rm.scope


def test_the_gate_reads_the_criterion_from_the_results(full_tank, passing):
    outs = {o.name: o for o in criteria_outcomes(full_tank, DesignResults(robust_margin=passing))}
    assert outs["robust_margin"].required and outs["robust_margin"].passed
    outs = {o.name: o for o in criteria_outcomes(full_tank, DesignResults())}
    assert outs["robust_margin"].status == "not_available"


def test_a_witness_inside_the_declared_box_fails(tmp_path):
    """N_r' declared -90 %..+90 %: the Dutch roll diverges inside the box (the interval maps found
    N_r' -70 % unstable, README): refuted, with the witness's critical frequency, and the witness
    is an unstable point of the closed loop (plain floats, the one assembly)."""
    p = _variant(tmp_path, "wide", ('"N_r\'" = { nominal = 0.0, lower = -0.2, upper = 0.2,',
                                    '"N_r\'" = { nominal = 0.0, lower = -0.9, upper = 0.9,'))
    d = load_design(p)
    rm = robust_margin_criterion(PLANT, d, time_limit=20.0, tol=0.5)
    assert rm.status == "fail" and not rm.passed
    pm = rm.proof
    assert pm.upper <= 1.0 and pm.witness is not None and math.isfinite(pm.critical_frequency)
    fam = ClosedLoopFamily(PLANT, d, tanks=tuple(d.envelope.tanks), formulation=d.formulation)
    A, _ = fam.point(tuple(pm.witness), tuple(pm.witness.values()))
    assert np.linalg.eigvals(A).real.max() > 0
    assert sum(pm.sensitivity.values()) == pytest.approx(100.0, abs=1e-6)
    out = robust_section.robust_margin_outcome(rm)
    assert out.status == "fail" and out.value <= 1.0 and "refuted" in out.scope
    assert "critical frequency" in out.message


def test_an_undecided_envelope_is_inconclusive_and_fails(design):
    """The shipped design in a 4-s budget: neither proved nor refuted, a failure."""
    rm = robust_margin_criterion(PLANT, design, time_limit=4.0)
    assert rm.status == "inconclusive" and not rm.passed
    assert "counts as a failure" in rm.scope
    assert not robust_section.robust_margin_outcome(rm).passed


def test_section_shows_bracket_witness_and_sensitivities(tmp_path, monkeypatch):
    p = _variant(tmp_path, "wide", ('"N_r\'" = { nominal = 0.0, lower = -0.2, upper = 0.2,',
                                    '"N_r\'" = { nominal = 0.0, lower = -0.9, upper = 0.9,'))
    monkeypatch.setattr(evidence, "ROBUST_MARGIN_QUICK_TIME_LIMIT", 10.0)
    built = robust_section.robust_margin_section(PLANT, load_design(p), ReportOptions.make(quick=True))
    assert not isinstance(built, Section)
    data, objs = built
    assert objs["robust_margin"].status == "fail"
    keys = [row[0] for row in data["summary"]]
    assert "witness" in keys and any(k.startswith("bracket over the whole envelope") for k in keys)
    titles = [t["title"] for t in data["tables"]]
    assert any(t.startswith("Boxes tried") for t in titles)
    sens = next(t for t in data["tables"] if t["title"].startswith("Sensitivity"))
    assert sum(r[1] for r in sens["rows"]) == pytest.approx(100.0, abs=1e-6)


def test_section_not_computed_when_not_required():
    d = load_design(ROOT / "designs" / "scheduled.toml")
    s = robust_section.robust_margin_section(PLANT, d, ReportOptions.make(quick=True))
    assert isinstance(s, Section) and s.status == "not_available"


def test_a_declared_range_that_would_be_clipped_is_never_proved(tmp_path):
    """Review finding: the k-scaling floors a factor at 1e-3 of its nominal; a declared mass factor
    down to 1e-4 would have been analysed only from 1e-3 up, and a pass would cover less than the
    declared box. At k <= 1 a clipped box is now inconclusive, never proved."""
    p = _variant(tmp_path, "clipped", ('slosh_mass_factor = { nominal = 1.0, lower = 0.7,',
                                       'slosh_mass_factor = { nominal = 1.0, lower = 0.0001,'))
    rm = robust_margin_criterion(PLANT, load_design(p), time_limit=3.0)
    assert rm.status != "pass" and not rm.passed
    first = next(t for t in rm.proof.trials if t.k == 1.0)  # after the vertex rays' witness (k = 1.093)
    assert first.status == "inconclusive" and "clipped" in first.note


def test_a_witness_inside_a_proved_box_is_not_a_pass(monkeypatch, design):
    """Review finding: a proof at k = 1 beside a witness at k <= 1 contradict each other; the
    criterion reads that as inconclusive (a failure), never as a pass."""
    from dataclasses import replace

    from yawdamper.robust import envelope_margin

    real = envelope_margin.envelope_robust_margin

    def contradictory(*a, **k):
        pm = real(*a, **{**k, "time_limit": 1.0})
        return replace(pm, lower=1.2, upper=0.9)

    monkeypatch.setattr(envelope_margin, "envelope_robust_margin", contradictory)
    rm = robust_margin_criterion(PLANT, design, time_limit=1.0)
    assert rm.status == "inconclusive" and not rm.passed
