"""The enclosure coordinates of the whole-envelope proof (issue 20 item 5): products, element quantities,
the low band's determinant cover and its verified centre.

Oracles, not stored numbers: every member of a cell lies in its piece's enclosure at the
coordinates the member maps to; the model in the new coordinates reproduces the plain point model;
the new coordinate ranges hold the image of the cell in exact rational arithmetic.
"""

from __future__ import annotations

import math
from fractions import Fraction
from pathlib import Path

import numpy as np
import pytest

from yawdamper.design.schema.design_file import load_design
from yawdamper.io import load_plant
from yawdamper.robust.box import ParameterBox
from yawdamper.robust.enclosure import Coordinate, enclose
from yawdamper.robust.family import ClosedLoopFamily, _product_coordinate
from yawdamper.robust.margin import declared_ranges, scaled_ranges
from yawdamper.robust.realmu import eigenvalue_balls
from yawdamper.slosh import TankValues, element_dynamics

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("slosh_frequency_factor", "slosh_damping", "slosh_mass_factor", "gain_factor",
         "N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v")


def _cell(k: float, fill: tuple[float, float], dihedral_deg: tuple[float, float], **narrow: tuple[float, float]):
    design = load_design(ROOT / "designs" / "scheduled.toml")
    plant = load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    scaled, _ = scaled_ranges(declared_ranges(design, list(NAMES)), k)
    scaled.update(narrow)
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    box = ParameterBox.fill_dihedral(fill, tuple(math.radians(d) for d in dihedral_deg)).with_parameters(scaled)
    return fam, box


@pytest.mark.parametrize("element", [True, False])
def test_every_member_of_a_cell_lies_in_its_enclosure_at_its_image(element):
    """Oracle (Moore, Kearfott & Cloud 2009 sec. 6.4, the mean value form): 200 random members of a
    sloshing cell at k = 1 (fill 0.375..0.5, dihedral -2..-1.18 deg), the plain closed loop of
    :meth:`~.family.ClosedLoopFamily.state_matrix`, lie in the piece's enclosure ``G0 + sum z_i G_i
    +- R`` at ``z = (q(p) - c) / h`` with ``|z_i| <= 1``: the coordinates are a superset of the cell's
    image and the model in them is the point model.  Slack ``1e-12`` relative: the float point
    model's own rounding (the enclosure's ``R`` holds that of the interval model only)."""
    fam, box = _cell(1.0, (0.375, 0.5), (-2.0, -1.18))
    pieces = [p for p in fam.pieces(box, small_fill=True, element_coordinates=element) if p.structure]
    assert len(pieces) == 1
    piece = pieces[0]
    assert (piece.note == "element") == element
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=True)
    rng = np.random.default_rng(20)
    T = enc.scale
    for _ in range(200):
        th = tuple(rng.uniform(lo, hi) for lo, hi in zip(box.lower, box.upper, strict=True))
        q = fam.coordinate_values(box.names, th, piece.structure)
        z = np.array([(q[c.name] - c.centre) / c.half_width for c in enc.coordinates])
        assert np.all(np.abs(z) <= 1.0), dict(zip([c.name for c in enc.coordinates], z, strict=True))
        X, _ = fam.state_matrix(fam.values(box.names, th), piece.structure)
        Xs = X / T[:, None] * T[None, :]
        gap = np.abs(Xs - enc.at(z))
        assert np.all(gap <= enc.remainder + 1e-12 * (np.abs(Xs) + 1e-300))
        # the model in the cell's coordinates at the image is the point model
        vals = {**piece.fixed, **{c.name: q[c.name] for c in piece.coords}}
        Y, _ = piece.fn(vals)
        assert np.allclose(np.asarray(Y, dtype=float), X, rtol=1e-9, atol=1e-12)


def test_element_coordinates_shrink_the_remainder_at_the_slosh_resonance():
    """Why the element coordinates (measured, docstring of ``_element_coordinates``): on the cell above
    the remainder norm is at most 0.8 of the factor coordinates' (with their products; 0.045
    against 0.072 when measured).  Bound loose on purpose: the point is the direction."""
    fam, box = _cell(1.0, (0.375, 0.5), (-2.0, -1.18), slosh_frequency_factor=(0.8, 1.0),
                     slosh_damping=(0.3, 0.5), **{"N_dr'": (0.9, 1.0)})
    eps = {}
    for element in (True, False):
        piece = next(p for p in fam.pieces(box, small_fill=True, element_coordinates=element) if p.structure)
        eps[element] = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=True).eps
    assert eps[True] <= 0.8 * eps[False]


def test_product_coordinates_cover_their_factors_in_exact_arithmetic():
    """``_product_coordinate``: ``[c - h, c + h]`` holds ``a b`` (and ``a^2``) for every corner of the
    factors' exact ranges, checked in rationals on 2000 random (also sign-changing) ranges."""
    rng = np.random.default_rng(5)
    for _ in range(2000):
        a = Coordinate("a", float(rng.uniform(-2, 2)), float(rng.uniform(1e-6, 1.0)))
        b = Coordinate("b", float(rng.uniform(-2, 2)), float(rng.uniform(1e-6, 1.0)))
        for other in (b, None):
            co, _, _ = _product_coordinate("p", a, other)
            lo, hi = Fraction(co.centre) - Fraction(co.half_width), Fraction(co.centre) + Fraction(co.half_width)
            ea = (Fraction(a.centre) - Fraction(a.half_width), Fraction(a.centre) + Fraction(a.half_width))
            eb = ea if other is None else (Fraction(b.centre) - Fraction(b.half_width),
                                           Fraction(b.centre) + Fraction(b.half_width))
            for x in ea:
                for y in eb:
                    if other is None and x != y:
                        continue
                    assert lo <= x * y <= hi
            if other is None and ea[0] < 0 < ea[1]:
                assert lo <= 0 <= hi


def test_slosh_coefficients_from_the_product_coordinates_are_the_factors():
    """``TankValues.stiffness_factor = f^2``, ``damping_factor = zeta f`` give the element of ``f``,
    ``zeta`` (exact in real arithmetic; 1e-14 relative for the floats' order of operations)."""
    plant = load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    tank = next(t for t in plant.tanks if t.placement == "pair")
    base = TankValues.of(tank)
    th = plant.flight.theta0
    for f, z in ((0.8, 0.1), (1.0, 0.5), (1.2, 0.9)):
        a = element_dynamics(tank, TankValues(base.sqrt_fill, base.dihedral, z, f, base.mass_factor,
                                              base.x_centroid), th, plant.slosh)[0]
        b = element_dynamics(tank, TankValues(base.sqrt_fill, base.dihedral, 0.0, 0.0, base.mass_factor,
                                              base.x_centroid, f * f, z * f), th, plant.slosh)[0]
        assert float(b.stiffness) == pytest.approx(float(a.stiffness), rel=1e-14)
        assert float(b.damping_coefficient) == pytest.approx(float(a.damping_coefficient), rel=1e-14)
        assert float(b.mass) == float(a.mass)


def test_eigenvalue_balls_of_a_ball_matrix_hold_every_member():
    """``eigenvalue_balls(X, radius=R)``: 50 random real perturbations ``|Y - X| <= R`` of random 6x6
    matrices have every eigenvalue in a returned disc (Arb's ball semantics)."""
    rng = np.random.default_rng(3)
    for _ in range(10):
        X = rng.normal(size=(6, 6))
        R = np.full((6, 6), 1e-9)
        balls = eigenvalue_balls(X, radius=R, tol=1e-3)
        assert balls is not None
        c, r = balls
        for _ in range(50):
            Y = X + R * rng.uniform(-1, 1, size=(6, 6))
            for lam in np.linalg.eigvals(Y):
                assert np.min(np.abs(lam - c) - r) <= 1e-12


def test_the_determinant_cover_proves_a_cell_its_own_enclosure_cannot():
    """Low band C'' and D'' (:mod:`yawdamper.robust.lowband`): at k = 1, fill 0.375..0.5, dihedral
    -2..-1.18 deg, slosh damping 0.1..0.5, the element enclosure's determinant test fails (its
    corners forget how mass and stiffness move with the fill) while the cover of the cell itself
    proves ``det(-A) > 0``, and the cell is proved.  300 sampled members: all stable."""
    from yawdamper.robust.envelope_mu import _cell_proved, _det_positive, cell_lft, dc_columns

    fam, box = _cell(1.0, (0.375, 0.5), (-2.0, -1.18), slosh_damping=(0.1, 0.5))
    piece = next(p for p in fam.pieces(box, small_fill=True, element_coordinates=True) if p.structure)
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=True)
    assert not _det_positive(cell_lft(enc, dc_columns(enc))).proved
    import time

    out = _cell_proved(fam, box, time.monotonic() + 60.0, root=box)
    assert out.proved, out.why
    rng = np.random.default_rng(9)
    for _ in range(300):
        th = tuple(rng.uniform(lo, hi) for lo, hi in zip(box.lower, box.upper, strict=True))
        A, _ = fam.state_matrix(fam.values(box.names, th))
        assert np.linalg.eigvals(A).real.max() < 0


def test_the_cover_refuses_a_wrong_count_and_gives_up_at_its_budget(monkeypatch):
    """Never a pass on what it has not shown: with a radius holding every eigenvalue the centre's
    count fails (C''); with one part allowed, the cover that needs more parts gives up (D'')."""
    import time

    import yawdamper.robust.envelope_mu as em

    fam, box = _cell(1.0, (0.375, 0.5), (-2.0, -1.18), slosh_damping=(0.1, 0.5))
    s = next(p for p in fam.pieces(box, small_fill=True) if p.structure).structure
    task = em._CoverTask(fam, box, box, s, time.monotonic() + 60.0, True)
    bad = task(1e3)
    assert not bad.proved and "C''" in bad.reason
    monkeypatch.setattr(em, "COVER_CELLS", 1)
    small = task(0.05)
    assert not small.proved and "D''" in small.reason


def test_the_cover_refuses_a_callable_damper_schedule():
    """Review finding: ``pieces()`` froze a callable ``damper_fn`` at each box's centre (only a
    Design's schedule becomes a coordinate), so no enclosure held the cell's family: ``pieces()``
    raises, and with it the cover, never a pass."""
    import time

    import yawdamper.robust.envelope_mu as em
    from yawdamper.loop import YawDamper

    fam0, box = _cell(1.0, (0.375, 0.5), (-2.0, -1.18), slosh_damping=(0.1, 0.5))
    damper = fam0.damper_fn(0.4, math.radians(-1.5))

    def schedule(fill: float, dihedral: float) -> YawDamper:
        return damper

    fam = ClosedLoopFamily(fam0.plant, schedule, tanks=fam0.tanks, formulation=fam0.formulation)
    s = next(p for p in fam0.pieces(box, small_fill=True) if p.structure).structure
    from yawdamper.errors import InputError

    with pytest.raises(InputError, match="callable damper schedule"):
        em._CoverTask(fam, box, box, s, time.monotonic() + 30.0, True)(0.05)
    # and no enclosure of such a family at all (the certificate maps and the mu route alike)
    with pytest.raises(InputError, match="callable damper schedule"):
        fam.pieces(box)
