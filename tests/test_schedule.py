"""Gain scheduling: batched candidate scoring (oracles), sweep, schedule fit and exports, off-grid check."""

import math
import tomllib
import xml.etree.ElementTree as ET
from pathlib import Path
from concurrent.futures import ThreadPoolExecutor
from dataclasses import replace

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design import schedule as S
from yawdamper.design.evaluate import evaluate_envelope
from yawdamper.design.margins import loop_margins
from yawdamper.design.spec import design_from_dict, load_design
from yawdamper.loop import closed_loop, loop_transfer

BASE = load_design("designs/abzug1996-baseline.toml")
SCHED = load_design("designs/scheduled.toml")
PLANT = yd.load_plant(BASE.plant)


def _matrices(fill=0.75, dih=math.radians(2.2)):
    sys_ = yd.lateral_model(yd.with_dihedral(yd.with_fill(PLANT, fill, ("inboard_main",)), dih))
    return sys_, S._loop_matrices(sys_, BASE.damper)


def test_affine_closed_loop_matches_closed_loop_poles():
    """Oracle: eig(A + k b c) equals the poles of yawdamper.loop.closed_loop (rtol 1e-9: round-off)."""
    sys_, (A, b, c, _) = _matrices()
    for k in (0.0, 1.5, 3.98, 9.0):
        got = np.sort_complex(np.linalg.eigvals(A + k * np.outer(b, c)))
        ref = np.sort_complex(np.linalg.eigvals(closed_loop(sys_, replace(BASE.damper, gain=k)).A))
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)


def test_candidate_disk_margin_matches_loop_margins():
    """Oracle: the grid disk margin agrees with loop_margins (rtol 2 %: 250-point frequency grid)."""
    sys_, (A, b, c, st) = _matrices()
    st_ = S.ObjectiveSettings.from_design(BASE)
    gains = np.array([2.0, 3.98, 6.0])
    J, M = S.candidate_scores(A, b, c, st, gains, replace(st_, cap=1e9))
    alpha = M[:, 5] * st_.thresholds[5] + st_.thresholds[5]
    for k, a in zip(gains, alpha):
        ref = loop_margins(loop_transfer(sys_, replace(BASE.damper, gain=k))).disk_margin.alpha
        assert a == pytest.approx(ref, rel=0.02)


def test_candidate_modal_margins_match_hq_levels():
    """Oracle: the vectorized mode picking agrees with mode_table + hq_levels (rtol 1e-6)."""
    from yawdamper.design.criteria import hq_levels
    from yawdamper.modes import mode_table
    sys_, (A, b, c, st) = _matrices()
    settings = replace(S.ObjectiveSettings.from_design(BASE), cap=1e9)
    J, M = S.candidate_scores(A, b, c, st, np.array([3.98]), settings)
    a = hq_levels(mode_table(closed_loop(sys_, BASE.damper)))
    for i, n in enumerate(S.OBJECTIVE_CRITERIA[:4]):
        assert M[0, i] == pytest.approx(a.get(n).normalized_margin, rel=1e-6), n


def test_sweep_serial_equals_executor_and_prefers_damping():
    f, d, k = np.array([0.0, 0.75]), np.radians([2.2, 6.5]), np.linspace(0, 8, 17)
    r1 = S.sweep(PLANT, BASE, f, d, k, progress=False)
    with ThreadPoolExecutor(2) as ex:
        r2 = S.sweep(PLANT, BASE, f, d, k, executor=ex, progress=False)
    np.testing.assert_array_equal(r1.objective, r2.objective)
    g, a, J = r1.best()
    assert np.all(g > 0)  # some yaw damping always beats none (open-loop zeta*omega is Level 2)
    assert r1.fixed.tolist() == [[True, True], [False, True]]
    gf, af, jf = r1.best_fixed()
    assert jf <= J.min() + 1e-12  # one gain for all points cannot beat each point's best


def test_fit_schedule_and_exports_round_trip():
    f, d, k = np.array([0.0, 0.5, 1.0]), np.radians([0.0, 2.0, 4.0]), np.linspace(0.5, 8, 16)
    r = S.sweep(PLANT, BASE, f, d, k, washouts=[0.2, 0.368], progress=False)
    s = S.fit_schedule(r)
    g, a, _ = r.best()
    np.testing.assert_array_equal(s.gain, g)
    np.testing.assert_array_equal(s.washout, a)
    # TOML text -> design file -> same table
    text = S.schedule_to_toml(s)
    tab = tomllib.loads(text)["schedule"]
    raw = tomllib.loads(Path("designs/abzug1996-baseline.toml").read_text())
    raw["schedule"] = tab
    des = design_from_dict(raw)
    np.testing.assert_allclose(des.schedule.gain, s.gain, atol=1e-6)
    np.testing.assert_allclose(des.schedule.dihedral, s.dihedral, atol=1e-7)
    gains, points = S.schedule_to_statefbk(s)
    assert len(gains) == len(points) == 9 and gains[0].shape == (1, 1)
    assert points[4] == [0.5, pytest.approx(math.radians(2.0))] and gains[4][0, 0] == s.gain[1, 1]
    root = ET.fromstring(S.schedule_to_jsbsim(s))
    assert root.tag == "scheduled_gain"
    rows = root.find("table/tableData").text.strip().splitlines()
    assert len(rows) == 4 and float(rows[2].split()[0]) == 50.0


def test_scheduled_design_meets_its_criteria_off_grid_next_to_baseline():
    """The shipped scheduled design on an off-grid set (every other check point, 10 x 9).

    Its file records ``expected = "pass"``; the baseline is evaluated on the same points.
    """
    cf, cd = SCHED.envelope.check_points()
    f, d = cf[::2], cd[::2]
    _, dd = SCHED.envelope.design_points()
    assert np.min(np.abs(d[:, None] - dd[None, :])) > 1e-9  # off the design grid
    comp = S.compare_schedule(PLANT, SCHED, BASE, f, d, progress=False)
    ev = comp.scheduled
    assert ev.fixed.any() and not ev.fixed.all()  # both sides of the fixity boundary
    assert ev.matches_expected, comp.summary()
    assert ev.passed == SCHED.expected_pass, comp.summary()
    assert comp.baseline.matches_expected, comp.summary()


@pytest.mark.slow
@pytest.mark.parametrize("path", ["designs/abzug1996-baseline.toml", "designs/retuned-fixed-gain.toml",
                                  "designs/scheduled.toml"])
def test_shipped_designs_meet_their_recorded_outcome(path):
    des = load_design(path)
    ev = evaluate_envelope(PLANT, des, progress=False)
    assert ev.matches_expected, ev.summary()


def test_plots_return_artists():
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from yawdamper.design.envelope import fixity_map
    from yawdamper.plots.schedule import plot_criterion_map, plot_gain_schedule
    s = SCHED.schedule
    fig, (a1, a2) = plt.subplots(1, 2)
    try:
        out = plot_gain_schedule(s, ax=a1, fixed=fixity_map(PLANT, s.fill, s.dihedral))
        assert out["mesh"] is not None and out["boundary"] is not None
        ev = evaluate_envelope(PLANT, SCHED, [0.25, 0.75], np.radians([-1.5, 2.2, 6.5]), progress=False)
        out = plot_criterion_map(ev, "dutch_roll_zeta_omega", "value", ax=a2)
        assert out["mesh"].get_array().size == 6 and out["boundary"] is not None
        assert plot_criterion_map(ev, "spiral_T2", ax=a2)["colorbar"] is not None
    finally:
        plt.close(fig)
