"""The low-band proof of :mod:`yawdamper.robust.lowband`: a slow real root near ``s = 0``.

Oracles: the Cayley realization against the direct frequency response on the circle; the
zero-frequency test against sampled real members of the LFT set (their determinants); the
kinematic columns of :func:`~yawdamper.robust.cell_lft.dc_columns` against the determinants
of sampled members; a cell of the shipped scheduled design that the whole-axis sweep cannot
prove (its spiral near ``s = 0``) proved by the low band, its sampled members all stable; and a
slow root that crosses zero inside the box, refuted with a witness and never certified.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from yawdamper.design.schema import load_design
from yawdamper.io import load_plant
from yawdamper.robust.box import ParameterBox
from yawdamper.robust.cell_lft import cell_lft, dc_columns
from yawdamper.robust.enclosure import enclose
from yawdamper.robust.envelope_mu import prove_envelope
from yawdamper.robust.family import ClosedLoopFamily, CustomFamily
from yawdamper.robust.lowband import cayley, low_band_radius, prove_low_band, zero_frequency
from yawdamper.robust.margin import declared_ranges, scaled_ranges
from yawdamper.robust.realmu import LFTData, frequency_response, prove_mu_below

ROOT = Path(__file__).resolve().parents[1]


def _random_lft(rng: np.random.Generator, n: int = 5, ranks: tuple[int, ...] = (1, 1, 1, 2), full: int = 2,
                scale: float = 0.15) -> LFTData:
    """A stable ``A`` with a slow real root and real channels (rank ``ranks``) and one full block."""
    T = rng.normal(size=(n, n))
    lam = np.array([-0.02, -0.6, -1.0, -2.0, -3.0][:n])
    A = T @ np.diag(lam) @ np.linalg.inv(T)
    q = sum(ranks) + full
    B = scale * rng.normal(size=(n, q))
    C = scale * rng.normal(size=(q, n))
    blocks, k = [], 0
    for r in ranks:
        blocks.append(tuple(range(k, k + r)))
        k += r
    return LFTData(A, B, C, np.zeros((q, q)), tuple(blocks), tuple(f"p{i}" for i in range(len(ranks))),
                   (tuple(range(k, k + full)),) if full else ())


def _member(sys: LFTData, rng: np.random.Generator) -> np.ndarray:
    """A real member: real parameters in [-1, 1] (vertices half the time), a real full block of norm <= 1."""
    z = rng.uniform(-1, 1, len(sys.blocks))
    if rng.random() < 0.5:
        z = np.sign(z)
    dv = sys.channel_values(z)
    Dl = np.diag(dv)
    for fb in sys.full:
        th = rng.normal(size=(len(fb), len(fb)))
        th /= max(np.linalg.norm(th, 2), 1e-12)
        Dl[np.ix_(list(fb), list(fb))] = th * rng.uniform(0.5, 1.0)
    return sys.A + sys.B @ Dl @ sys.C


def test_cayley_maps_the_circle_onto_the_imaginary_axis():
    """``M'(j nu) = M(r (1 + j nu) / (1 - j nu))``; rtol 1e-9: the realization's rounding, cond(rI + A) ~ 1e2."""
    rng = np.random.default_rng(3)
    sys = _random_lft(rng)
    r = 0.11
    arc = cayley(sys, r)
    for nu in (0.0, 0.4, 1.0, 3.0, 40.0):
        s = r * (1 + 1j * nu) / (1 - 1j * nu)
        assert abs(abs(s) - r) < 1e-15
        direct = sys.C @ np.linalg.solve(s * np.eye(sys.n) - sys.A, sys.B) + sys.D
        np.testing.assert_allclose(frequency_response(arc, nu), direct, rtol=1e-9, atol=1e-12)


def test_low_band_radius_needs_a_lone_real_slow_root():
    assert low_band_radius(np.diag([-0.01, -1.0, -2.0])) == pytest.approx(0.1)
    assert low_band_radius(np.diag([-0.5, -1.0, -2.0])) is None  # no gap
    osc = np.array([[-0.01, 0.02, 0.0], [-0.02, -0.01, 0.0], [0.0, 0.0, -1.0]])
    assert low_band_radius(osc) is None  # the slowest pair is complex


@pytest.mark.parametrize("seed", range(12))
def test_zero_frequency_proof_holds_for_sampled_real_members(seed):
    """Whenever D is proved, every sampled real member has ``det(-X) > 0`` (vertices included)."""
    rng = np.random.default_rng(100 + seed)
    sys = _random_lft(rng, scale=0.05 + 0.02 * (seed % 4))
    zf = zero_frequency(sys)
    if not zf.proved:
        assert zf.excess > -1e-9  # the measure a branch and bound splits by: not proved, not below 0
        return
    for _ in range(400):
        X = _member(sys, rng)
        assert np.linalg.det(-X) > 0, (seed, zf.fixed)


@pytest.mark.parametrize("seed", range(12))
def test_the_vertex_route_alone_holds_for_sampled_real_members(seed):
    """The vertex enumeration on its own (the plain test skipped): when it proves, every sampled real
    member has ``det(-X) > 0``; its coordinates are rank-one ones."""
    rng = np.random.default_rng(300 + seed)
    sys = _random_lft(rng, scale=0.04 + 0.02 * (seed % 3), ranks=(1, 1, 1, 1, 2))
    zf = zero_frequency(sys, vertices_only=True)
    assert set(zf.fixed) <= {"p0", "p1", "p2", "p3"}
    if not zf.proved:
        return
    assert zf.fixed
    for _ in range(400):
        assert np.linalg.det(-_member(sys, rng)) > 0, (seed, zf.fixed)


def _scheduled_cell(k: float, fill: tuple[float, float], dihedral_deg: tuple[float, float]):
    design = load_design(ROOT / "designs" / "scheduled.toml")
    plant = load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    names = [p.name for p in design.uncertainty if p.name in ("slosh_frequency_factor", "slosh_damping",
                                                              "slosh_mass_factor", "gain_factor", "N_beta'",
                                                              "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v")]
    scaled, _ = scaled_ranges(declared_ranges(design, names), k)
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    box = ParameterBox.fill_dihedral(fill, tuple(math.radians(d) for d in dihedral_deg)).with_parameters(scaled)
    return fam, box


def test_dc_columns_leave_every_determinant_unchanged():
    """Members of the dropped-column set have the determinant of the member they stand for (rtol 1e-9)."""
    fam, box = _scheduled_cell(1.0, (0.19, 0.25), (-2.0, -1.18))
    rng = np.random.default_rng(7)
    for piece in fam.pieces(box, small_fill=True):
        enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
        dc = dc_columns(enc)
        assert dc  # the rudder servo's and (sloshing) the fuel's kinematic rows
        for _ in range(20):
            z = rng.uniform(-1, 1, len(enc.slopes))
            X = enc.at(z)
            Xt = X.copy()
            for i, j in dc:
                rows = [r for r in range(enc.n) if r != i]
                Xt[rows, j] = enc.G0[rows, j]
            assert np.linalg.det(Xt) == pytest.approx(np.linalg.det(X), rel=1e-9)


def test_low_band_radius_moves_between_the_slow_root_and_the_next_mode():
    """``low_band_radius(A, exponent=t)`` is ``|l1|^(1 - t) |l2|^t``: strictly between the two
    magnitudes and increasing in ``t`` (what :func:`prove_low_band` moves when A or B fails)."""
    from yawdamper.robust.lowband import RADIUS_EXPONENTS, low_band_radius

    A = np.diag([-0.02, -0.6, -1.3]) + np.diag([0.1, 0.2], 1)
    rs = [low_band_radius(A, exponent=t) for t in RADIUS_EXPONENTS]
    assert all(r is not None for r in rs)
    assert all(0.02 < r < 0.6 for r in rs) and rs == sorted(rs)
    assert low_band_radius(A) == pytest.approx(math.sqrt(0.02 * 0.6), rel=1e-9)


def test_low_band_proves_a_scheduled_cell_the_whole_axis_sweep_cannot():
    """A cell of the whole-envelope proof at k = 0.5 (sloshing piece in the factor coordinates; fill
    0.5-0.625, dihedral -2 to -1.18 deg, the declared ranges halved): the spiral near ``s = 0``
    makes the whole-axis sweep fail at ``w = 0``; tests A-D prove it.  (Since 2026-12-25 the proof
    encloses such cells in the element coordinates, where the whole-axis sweep alone proves this
    one; the factor coordinates keep the low band's own case.)  Sampled members: all stable."""
    fam, _ = _scheduled_cell(0.5, (0.5, 0.625), (-2.0, -1.18))
    lo = (0.5, math.radians(-2.0), 0.9, 0.3, 0.85, 0.95, 0.925, 0.9, 0.9, 0.925, 0.95, 0.925)
    hi = (0.625, math.radians(-1.18), 1.1, 0.7, 1.0, 1.05, 1.075, 1.1, 1.1, 1.075, 1.05, 1.075)
    names = ("fill", "dihedral", "slosh_frequency_factor", "slosh_damping", "slosh_mass_factor", "gain_factor",
             "N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v")
    box = ParameterBox(names, lo, hi)
    piece = next(p for p in fam.pieces(box, small_fill=True, element_coordinates=False) if p.structure)
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
    bal = cell_lft(enc).lft.balanced()
    sweep = prove_mu_below(bal, 1.0)
    assert not sweep.proved and sweep.failed_at == 0.0
    dc = dc_columns(enc)
    lb = prove_low_band(bal, zero=cell_lft(enc, dc).lft.balanced())
    assert lb is not None and lb.proved, lb
    rng = np.random.default_rng(11)
    for _ in range(300):
        th = tuple(rng.uniform(a, b) for a, b in zip(lo, hi, strict=True))
        vals = fam.values(names, th)
        if fam.structure_at(vals) != piece.structure:
            continue
        A, _ = fam.state_matrix(vals, piece.structure)
        assert np.linalg.eigvals(A).real.max() < 0


def test_a_slow_root_crossing_zero_inside_the_box_is_refuted_never_certified():
    """``det(-A) = 4.25 (0.02 - 0.01 u) - 0.5 g^2 s^2`` with a pair at -0.5 +- 2j: the slow root crosses
    zero for ``|s| > s*`` inside the box; a witness, and no certified cell holds an unstable point."""
    g = 0.3

    def fn(v):
        u, s = v["u"], v["s"]
        return np.array([[-0.02 + 0.01 * u, g * s, 0.0], [g * s, -0.5, 2.0], [0.0, -2.0, -0.5]], dtype=object)

    fam = CustomFamily(fn, ("x1", "x2", "x3"))
    s_star = math.sqrt(4.25 * 0.01 / (0.5 * g * g))  # at u = 1
    box = ParameterBox(("u", "s"), (-1.0, -1.3 * s_star), (1.0, 1.3 * s_star))
    pr = prove_envelope(fam, box, max_depth=10, time_limit=30.0)
    assert pr.status == "violated"
    w = pr.witness
    assert w is not None and w.witness is not None
    A = np.array(fn(w.witness), dtype=float)
    assert np.linalg.eigvals(A).real.max() > 0
    rng = np.random.default_rng(2)
    for c in pr.cells:
        if c.status != "certified":
            continue
        for _ in range(50):
            th = {n: rng.uniform(lo, hi) for n, lo, hi in zip(pr.names, c.lower, c.upper, strict=True)}
            assert np.linalg.eigvals(np.array(fn(th), dtype=float)).real.max() < 0
