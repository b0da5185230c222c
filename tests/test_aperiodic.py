"""No aperiodic divergence: ``det(-A) > 0`` proved over a cell (:mod:`yawdamper.robust.aperiodic`).

Closed forms where the answer is known (a rank-one coordinate's exact threshold, a remainder that
does or does not hold a singular member), the branch and bound on hand-built families (a real
root crossing zero in a narrow band is refuted and never certified; an oscillatory instability
leaves ``det(-A) > 0``, certified), and the scheduled design (a certified cell's sampled members
all have ``det(-A) > 0``; the margin over a part of the sloshing envelope is bracketed by a proof
at ``k >= 1`` and the vertex witness of the whole envelope, 1.093).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design.schema import load_design
from yawdamper.robust.aperiodic import _lu_batch, vertex_nonsingular
from yawdamper.robust.box import ParameterBox
from yawdamper.robust.design_lft import PROOF_PARAMETERS
from yawdamper.robust.envelope_margin import envelope_aperiodic_margin
from yawdamper.robust.envelope_mu import prove_envelope
from yawdamper.robust.family import ClosedLoopFamily, CustomFamily

ROOT = Path(__file__).resolve().parents[1]


def test_batched_lu_factors_and_determinant_signs():
    """Oracle: numpy's determinant.  ``L U`` reproduces each matrix to rounding (``L`` in the
    matrix's own rows) and the parity times the signs of ``U_ii`` is the sign of ``det``."""
    rng = np.random.default_rng(7)
    X = rng.normal(size=(64, 9, 9)) * rng.uniform(0.01, 100.0, size=(64, 1, 9))
    L, U, parity = _lu_batch(X)
    assert np.all(np.abs(L @ U - X) <= 1e-13 * (np.abs(L) @ np.abs(U)) + 1e-300)
    assert np.all(np.abs(np.tril(U, -1)) == 0.0)
    signs = parity * np.prod(np.sign(np.diagonal(U, axis1=1, axis2=2)), axis=1)
    assert np.array_equal(signs, np.sign(np.linalg.det(X)))


def _rank_one(c: float, rem: float = 0.0):
    # G0 = -I, one rank-one coordinate z e1 (c e1)': det(-X) = 1 - c z on |z| <= 1, plus |Delta| <= rem
    A = -np.eye(2)
    B = np.array([[1.0], [0.0]])
    C = np.array([[c, 0.0]])
    return vertex_nonsingular(A, B, C, ((0,),), ("z",), np.full((2, 2), rem))


def test_a_rank_one_coordinate_is_decided_at_its_vertices():
    """``det(-X) = 1 - c z``: positive on ``|z| <= 1`` exactly when ``c < 1``.  The vertices are
    exact for a rank-one coordinate (no entrywise bound of it): c = 0.999 is proved, c = 1.001
    is not (the sign at the vertex ``z = 1`` is wrong)."""
    assert _rank_one(0.999).proved
    bad = _rank_one(1.001)
    assert not bad.proved and "vertex" in bad.reason


def test_a_remainder_that_may_hold_a_singular_member_is_never_proved():
    """``-I + Delta`` with ``|Delta_ij| <= r``: ``Delta = r [[1, 1], [1, 1]]`` makes ``-I + Delta``
    singular at ``r = 1/2``, and ``rho(|(-I)^-1| R) = 2 r``: the test proves ``r = 0.49``, not
    ``r = 0.5``."""
    assert _rank_one(0.0, 0.49).proved
    assert not _rank_one(0.0, 0.5).proved


def test_members_of_a_proved_set_have_positive_determinants():
    """Oracle: a random proved LFT set (two rank-one coordinates, one rank-two, a remainder);
    2000 sampled members (coordinates in ``[-1, 1]``, ``|Delta| <= R``, vertices and faces
    included) all have ``det(-X) > 0``."""
    rng = np.random.default_rng(3)
    n = 5
    A = -np.diag([1.0, 0.5, 2.0, 0.3, 3.0]) + 0.05 * rng.normal(size=(n, n))
    B = 0.04 * rng.normal(size=(n, 4))
    C = 0.04 * rng.normal(size=(4, n))
    blocks = ((0,), (1,), (2, 3))
    R = 1e-4 * rng.uniform(size=(n, n))
    ns = vertex_nonsingular(A, B, C, blocks, ("a", "b", "c"), R)
    assert ns.proved
    for _ in range(2000):
        z = rng.uniform(-1, 1, size=3)
        z[rng.uniform(size=3) < 0.3] = rng.choice([-1.0, 1.0])
        D = np.diag([z[0], z[1], z[2], z[2]])
        X = A + B @ D @ C + R * rng.uniform(-1, 1, size=(n, n))
        assert np.linalg.det(-X) > 0


def _real_band(v):
    # a real root a = 0.01 - 1000 (sqrt(fill) - 0.643)^2 >= 0 only for fill in about (0.4094, 0.4175)
    a = 0.01 - 1000.0 * (v["sqrt_fill"] - 0.643) ** 2
    return np.array([[a, 0.0 * a], [0.0 * a, -1.0 + 0.0 * a]], dtype=object)


def _osc_band(v):
    # the same band, as a complex pair a +- j: unstable in the band, det(-A) = a^2 + 1 > 0 everywhere
    a = 0.01 - 1000.0 * (v["sqrt_fill"] - 0.643) ** 2
    return np.array([[a, 1.0 + 0.0 * a], [-1.0 + 0.0 * a, a]], dtype=object)


def test_a_real_root_crossing_zero_in_a_narrow_band_is_refuted():
    """Closed form: ``det(-A) = a`` changes sign only in a band of fill about 0.008 wide between
    grid points; the branch and bound refutes it with a witness inside the band and certifies no
    cell that meets the band."""
    box = ParameterBox(("fill",), (0.0,), (1.0,))
    pr = prove_envelope(CustomFamily(_real_band, ("x1", "x2")), box, max_depth=16, time_limit=60.0, test="aperiodic")
    assert pr.status == "violated"
    w = pr.witness
    assert w is not None and w.witness is not None and 0.4094 < w.witness["fill"] < 0.4176
    assert w.eigenvalue is not None and w.eigenvalue.imag == 0.0 and w.eigenvalue.real >= 0.0
    assert not any(c.status == "certified" and c.lower[0] <= 0.4176 and c.upper[0] >= 0.4094 for c in pr.cells)


def test_an_oscillatory_instability_is_not_an_aperiodic_divergence():
    """The same band as a complex pair: the stability proof refutes it, the determinant test
    certifies the whole box (``det(-A) = a^2 + 1``): what ``test = "aperiodic"`` proves is the
    absence of a real root at ``s = 0``, not stability."""
    box = ParameterBox(("fill",), (0.0,), (1.0,))
    fam = CustomFamily(_osc_band, ("x1", "x2"))
    assert prove_envelope(fam, box, max_depth=16, time_limit=60.0, test="aperiodic").status == "certified"
    assert prove_envelope(fam, box, max_depth=14, time_limit=60.0).status == "violated"


@pytest.fixture(scope="module")
def sloshing_part(tmp_path_factory):
    """The scheduled design on fill 0.3..0.45 x dihedral 1..2 deg, where the fuel sloshes and the
    whole envelope's vertex witness lies (fill 0.375, dihedral 1.38 deg, k = 1.093)."""
    src = ROOT / "designs" / "scheduled.toml"
    text = src.read_text(encoding="utf-8").replace('plant = "../plants/', f'plant = "{ROOT}/plants/')
    for old, new in (('fill_min = { value = 0.0,', 'fill_min = { value = 0.3,'),
                     ('fill_max = { value = 1.0,', 'fill_max = { value = 0.45,'),
                     ('dihedral_min = { value = -2.0,', 'dihedral_min = { value = 1.0,'),
                     ('dihedral_max = { value = 7.0,', 'dihedral_max = { value = 2.0,')):
        assert old in text, old
        text = text.replace(old, new)
    p = tmp_path_factory.mktemp("slosh") / "sloshing-part.toml"
    p.write_text(text, encoding="utf-8")
    return load_design(p)


def test_scheduled_design_sloshing_part_is_free_of_aperiodic_divergence_at_k_1(sloshing_part):
    """The declared box (the six derivatives, the slosh frequency, damping and mass factors, the
    gain scatter) at k = 1 over fill 0.3..0.45 x dihedral 1..2 deg: ``det(-A) > 0`` proved; the
    vertex rays put a member with ``det(-A) <= 0`` at k = 1.0934 (the spiral at ``s = 0``: a real
    eigenvalue), so the bracket is [1, 1.0934] within the bisection's 2 %."""
    plant = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    names = [u.name for u in sloshing_part.uncertainty if u.name in PROOF_PARAMETERS]
    m = envelope_aperiodic_margin(plant, sloshing_part, names, time_limit=20.0)
    assert m.test == "aperiodic" and m.lower >= 1.0
    assert m.upper == pytest.approx(1.0934, abs=5e-4)
    assert m.eigenvalue is not None and m.eigenvalue.imag == 0.0
    assert m.trials[1].k == 1.0 and m.trials[1].status == "certified"
    assert "det(-A) > 0" in m.statement and "aperiodic" in m.summary()


def test_a_certified_cell_of_the_scheduled_design_has_no_sampled_singular_member(sloshing_part):
    """Oracle: a cell around the worst point at k = 1 (fill 0.36..0.39, dihedral 1.2..1.5 deg, the
    whole declared box) certified by the determinant test; 300 random members (plain floats, the
    one assembly) all have ``det(-A) > 0``."""
    from yawdamper.robust.margin import declared_ranges, scaled_ranges

    plant = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    d = sloshing_part
    ranges = declared_ranges(d, [u.name for u in d.uncertainty if u.name in PROOF_PARAMETERS])
    scaled, _ = scaled_ranges(ranges, 1.0)
    fam = ClosedLoopFamily(plant, d, tanks=tuple(d.envelope.tanks), formulation=d.formulation)
    box = ParameterBox.fill_dihedral((0.36, 0.39), (np.radians(1.2), np.radians(1.5))).with_parameters(scaled)
    pr = prove_envelope(fam, box, max_depth=20, time_limit=60.0, test="aperiodic")
    assert pr.status == "certified"
    rng = np.random.default_rng(11)
    for _ in range(300):
        th = rng.uniform(box.lower, box.upper)
        A, _ = fam.point(box.names, tuple(th))
        assert np.linalg.det(-A) > 0


def test_two_blocks_of_one_name_both_count_and_a_negative_remainder_is_refused():
    """Review findings: ``-I`` with two rank-two slopes ``0.6 [e1 e2]``-shaped (together they make
    ``-I + 1.2 E`` singular) is never proved, whether or not the blocks share a name; a remainder
    bound with a negative entry is refused."""
    A = -np.eye(3)
    B = np.zeros((3, 4))
    C = np.zeros((4, 3))
    B[0, 0] = B[1, 1] = B[0, 2] = B[1, 3] = 0.6
    C[0, 0] = C[1, 1] = C[2, 0] = C[3, 1] = 1.0
    for names in (("a", "b"), ("a", "a")):
        assert not vertex_nonsingular(A, B, C, ((0, 1), (2, 3)), names, np.zeros((3, 3))).proved
    R = np.zeros((2, 2))
    R[0, 1] = -1e-3
    assert not vertex_nonsingular(-np.eye(2), np.zeros((2, 0)), np.zeros((0, 2)), (), (), R).proved
