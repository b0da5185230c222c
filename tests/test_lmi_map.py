"""Certificate maps: proofs never contradicted by dense grids, witnesses that violate, the bump test,
the closed-loop family against yawdamper.loop, enclosures against samples, the small-fill corner."""

from __future__ import annotations

import math

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design.schema.envelope import plant_at
from yawdamper.interval import exp
from yawdamper.loop import YawDamper, closed_loop
from yawdamper.robust import ClosedLoopFamily, CustomFamily, ParameterBox, certificate_map, lmi, map_family
from yawdamper.robust.enclosure import enclose

BASELINE = YawDamper(3.98, 0.368)
DEG = math.radians(1.0)


def _dense_max_real(family, box, n=9):
    worst = -math.inf
    for z in box.grid(n):
        A, _ = family.point(box.names, tuple(box.point(z)))
        worst = max(worst, float(np.max(np.linalg.eigvals(A).real)))
    return worst


# -- the family is the loop ----------------------------------------------------------------------
@pytest.mark.parametrize("formulation", ["consistent", "abzug1996"])
def test_family_state_matrix_equals_closed_loop(plant, formulation):
    """Oracle: yawdamper.loop.closed_loop of yawdamper.lateral_model at the same point (heading
    removed where decoupled); 1e-12 relative: the same equations, assembled two ways."""
    fam = ClosedLoopFamily(plant, BASELINE, formulation=formulation)
    for f, d in [(0.75, 2.2), (0.3, 1.0), (0.05, 2.3), (0.0, 3.0), (1.0, 2.0)]:
        A, states = fam.point(("fill", "dihedral"), (f, d * DEG))
        cl = closed_loop(yd.lateral_model(plant_at(plant, f, d * DEG), formulation), BASELINE)
        keep = [i for i, s in enumerate(cl.state_labels) if s in states]
        assert tuple(cl.state_labels[i] for i in keep) == states
        ref = np.asarray(cl.A)[np.ix_(keep, keep)]
        np.testing.assert_allclose(A, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())


def test_family_uncertain_parameters_equal_the_changed_plant(plant):
    """Tank parameters, servo and gain factor through the family equal the plant and damper changed
    by hand (the one meaning of each uncertain parameter, yawdamper.robust.family)."""
    fam = ClosedLoopFamily(plant, BASELINE)
    names = ("fill", "dihedral", "slosh_damping", "slosh_frequency_factor", "slosh_mass_factor",
             "tank_axis_offset", "servo_natural_frequency", "gain_factor")
    theta = (0.6, 2.0 * DEG, 0.3, 1.1, 0.9, 1.5, 15.0, 1.2)
    A, states = fam.point(names, theta)
    t = plant.tank("inboard_main")
    p = yd.with_tank(plant_at(plant, 0.6, 2.0 * DEG), "inboard_main", damping=0.3, frequency_factor=1.1,
                     mass_factor=0.9, x_centroid=t.x_centroid + 1.5 / math.cos(t.sweep))
    d = YawDamper(3.98 * 1.2, 0.368, servo=yd.RudderServo(natural_frequency=15.0))
    cl = closed_loop(yd.lateral_model(p), d)
    keep = [i for i, s in enumerate(cl.state_labels) if s != "psi"]
    np.testing.assert_allclose(A, np.asarray(cl.A)[np.ix_(keep, keep)], rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("formulation, fill, dihedral", [
    ("consistent", (0.6, 0.8), (1.5, 3.0)),
    ("consistent", (0.0, 0.1), (-1.0, 5.0)),
    ("abzug1996", (0.0, 0.0625), (-1.183, 5.625)),  # the fuel row's coupling to the airframe rows
    ("abzug1996", (0.5, 0.75), (-1.183, 5.625)),
])
def test_enclosure_contains_the_matrix_at_random_points(plant, formulation, fill, dihedral):
    """Oracle: on a sloshing cell, A(q) at random points lies in G0 + sum z G_i +- R."""
    fam = ClosedLoopFamily(plant, BASELINE, formulation=formulation)
    box = ParameterBox.fill_dihedral(fill, (dihedral[0] * DEG, dihedral[1] * DEG))
    piece = [pc for pc in fam.pieces(box) if pc.structure][0]
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
    t = enc.scale
    rng = np.random.default_rng(0)
    for u in rng.uniform(-1, 1, (100, 2)):
        th = box.point(u)
        A, _ = fam.state_matrix(fam.values(box.names, th), piece.structure)
        As = A * t[None, :] / t[:, None]
        # the point in the piece's coordinates (sqrt(fill), or the element coordinates of a sloshing piece)
        q = fam.coordinate_values(box.names, th, piece.structure)
        z = np.array([(q[c.name] - c.centre) / c.half_width for c in enc.coordinates])
        assert np.all(np.abs(z) <= 1.0)
        assert np.all(np.abs(As - enc.at(z)) <= enc.remainder * (1 + 1e-9) + 1e-15)


# -- the bump test (issue 10, item 2) -------------------------------------------------------------
def _bump_family(theta_star=0.37, width=0.01, height=1.0):
    """``A = [[0, 1], [-1, -0.6 + bump]]``, a Gaussian bump of the damping term around
    ``theta_star`` that makes the system unstable in a narrow band (``-0.6 + 1.0 > 0``)."""

    def fn(v):
        t = v["theta"]
        b = height * exp(-((t - theta_star) / width) * ((t - theta_star) / width))
        return np.array([[0.0, 1.0], [-1.0, -0.6 + b]], dtype=object)

    return CustomFamily(fn, ("x1", "x2"), name="bump")


def test_bump_between_old_sampling_points_is_never_certified():
    fam = _bump_family()
    box = ParameterBox(("theta",), (0.0,), (1.0,))
    # the old method's view: 5 samples per axis, all stable and an exactly affine fit (residual 0):
    # with its sampled bound (max residual plus twice the sampled slopes) the cell was "certified"
    samples = np.linspace(0.0, 1.0, 5)
    mats = [np.asarray(fam.point(box.names, (s,))[0], dtype=float) for s in samples]
    assert all(np.max(np.linalg.eigvals(M).real) < 0 for M in mats)
    fit = np.polyfit(samples, [M[1, 1] for M in mats], 1)
    assert np.max(np.abs(np.polyval(fit, samples) - [M[1, 1] for M in mats])) < 1e-12
    # the rigorous map
    m = map_family(fam, box, criterion="stability", max_depth=10)
    bump_cells = [c for c in m.cells if c.lower[0] <= 0.37 <= c.upper[0]]
    assert bump_cells and all(c.status != "certified" for c in bump_cells)
    assert any(c.status == "violated" for c in bump_cells)
    for c in m.cells:  # every certified cell really is stable, every witness really violates
        if c.status == "certified":
            assert _dense_max_real(fam, ParameterBox(box.names, c.lower, c.upper), 41) < 0
        if c.status == "violated":
            A, _ = fam.point(box.names, c.witness)
            assert np.max(np.linalg.eigvals(A).real) > 0
    assert not m.passed and "refuted" in m.statement


# -- cross-validation on the shipped plant ----------------------------------------------------------
@pytest.fixture(scope="module")
def mixed_map(plant):
    """A decay bound between the sloshing spiral (-0.022 1/s) and the fuel-fixed one (-0.0275) on a
    box across the upper fixity boundary: cells certified where the fuel is held, violated where it
    sloshes."""
    box = ParameterBox.fill_dihedral((0.3, 0.9), (3.0 * DEG, 7.0 * DEG))
    return certificate_map(plant, BASELINE, box, sigma=-0.025, max_depth=3)


def test_never_certified_where_a_dense_grid_finds_a_violation(plant, mixed_map):
    fam = ClosedLoopFamily(plant, BASELINE)
    counts = mixed_map.counts
    assert counts["certified"] > 0 and counts["violated"] > 0
    for c in mixed_map.cells:
        if c.status == "certified":
            assert _dense_max_real(fam, ParameterBox(mixed_map.names, c.lower, c.upper), 5) < mixed_map.sigma


def test_witness_really_violates(plant, mixed_map):
    fam = ClosedLoopFamily(plant, BASELINE)
    for c in mixed_map.violated:
        A, _ = fam.point(mixed_map.names, c.witness)
        assert np.max(np.linalg.eigvals(A).real) > mixed_map.sigma
        assert ParameterBox(mixed_map.names, c.lower, c.upper).contains(c.witness)


def test_cells_tile_the_box(mixed_map):
    assert sum(mixed_map.area_fractions.values()) == pytest.approx(1.0, abs=1e-12)


def test_destabilizing_gain_is_refuted(plant):
    bad = YawDamper(-3.98, 0.368)  # wrong sign: the Dutch roll is unstable everywhere
    box = ParameterBox.fill_dihedral((0.2, 0.8), (0.0, 4.0 * DEG))
    m = certificate_map(plant, bad, box, criterion="stability", max_depth=2)
    assert m.counts["violated"] == len(m.cells)
    assert not m.passed


def test_small_fill_corner_needs_and_gets_the_scaled_form(plant):
    """Near an empty tank the slosh roots go to 0: no plain Lyapunov proof of Re < 0 covers fill 0;
    the fill-scaled form with a block-diagonal P does (yawdamper.robust.bnb docstring)."""
    fam = ClosedLoopFamily(plant, BASELINE)
    box = ParameterBox.fill_dihedral((0.0, 0.002), (2.2 * DEG, 2.3 * DEG))
    slosh = [pc for pc in fam.pieces(box, small_fill=True) if pc.structure]
    assert slosh and slosh[0].blocks is not None  # the scaled form with the block structure
    enc = enclose(slosh[0].fn, slosh[0].coords, slosh[0].fixed, scales=slosh[0].scales)
    assert lmi.decay_certificate(enc, 0.0, blocks=slosh[0].blocks).certified
    plain = [pc for pc in fam.pieces(box, small_fill=False) if pc.structure][0]
    encp = enclose(plain.fn, plain.coords, plain.fixed, scales=plain.scales)
    assert not lmi.decay_certificate(encp, 0.0).certified
    m = certificate_map(plant, BASELINE, box, criterion="stability", max_depth=4)
    assert m.passed and any("small-fill" in c.method for c in m.cells)


def test_dutch_roll_region_certified_and_refuted(plant):
    box = ParameterBox.fill_dihedral((0.6, 0.9), (1.5 * DEG, 3.0 * DEG))
    ok = certificate_map(plant, BASELINE, box, criterion="dutch_roll", max_depth=6)
    assert ok.passed
    weak = YawDamper(0.5, 0.368)  # a weak damper: zeta*omega below 0.15 rad/s
    bad = certificate_map(plant, weak, box, criterion="dutch_roll", max_depth=2)
    assert bad.counts["violated"] > 0 and bad.worst_witness.witness_value < 0


def test_bad_map_arguments(plant):
    with pytest.raises(yd.InputError, match="criterion"):
        certificate_map(plant, BASELINE, criterion="spiral")
    with pytest.raises(yd.InputError, match="max_depth"):
        certificate_map(plant, BASELINE, max_depth=-1)
    with pytest.raises(yd.InputError, match="box"):
        ParameterBox(("fill", "not a name"), (0, 0), (1, 1))
    with pytest.raises(yd.InputError, match="without a meaning in the plant"):  # a name of one's own model
        certificate_map(plant, BASELINE, ParameterBox(("fill", "bogus"), (0, 0), (1, 1)), max_depth=0)


def test_point_memo_changes_no_cell(plant, monkeypatch):
    """The map keeps its point evaluations (children share their parent's corners); with the
    memo off every cell is the same."""
    from yawdamper.robust import bnb

    box = ParameterBox.fill_dihedral((0.0, 0.3), (-1.0 * DEG, 5.0 * DEG))
    kept = certificate_map(plant, BASELINE, box, criterion="dutch_roll", max_depth=5)
    monkeypatch.setattr(bnb, "MAX_SAMPLES_KEPT", 0)
    fresh = certificate_map(plant, BASELINE, box, criterion="dutch_roll", max_depth=5)
    assert len(kept.cells) > 4
    assert [(c.box, c.status, c.method, c.worst_value, c.witness) for c in kept.cells] == \
        [(c.box, c.status, c.method, c.worst_value, c.witness) for c in fresh.cells]
