"""The fuel's own frequency as an uncertainty near an empty tank (issue 20 item 5): ``fuel_frequency_lft``.

Oracles, not stored numbers: the LFT closed at a real parameter point and a fuel frequency
``sigma`` in the right half-plane is the body matrix with the fuel eliminated at ``sigma``
(a Schur complement computed apart); a family whose slow (fuel) subsystem is unstable for a
range of time-scale ratios is never proved; a stable two-time-scale family is proved; and a
cell of the scheduled design that touches the empty tank, where the Lyapunov route fails, is
proved, with every sampled member of positive fill stable.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from yawdamper.design.schema.design_file import load_design
from yawdamper.io import load_plant
from yawdamper.robust.box import ParameterBox
from yawdamper.robust.cell_lft import cell_lft, fuel_frequency_lft
from yawdamper.robust.enclosure import MatrixEnclosure, enclose
from yawdamper.robust.family import ClosedLoopFamily
from yawdamper.robust.kyp import hurwitz_certificate
from yawdamper.robust.lmi import decay_certificate
from yawdamper.robust.margin import declared_ranges, scaled_ranges
from yawdamper.robust.realmu import LFTData, prove_mu_below

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("slosh_frequency_factor", "slosh_damping", "slosh_mass_factor", "gain_factor",
         "N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v")


def _closed(lft: LFTData, values: np.ndarray) -> np.ndarray:
    """``A + B Delta (I - D Delta)^-1 C`` at per-channel (complex) values."""
    Dl = np.diag(values)
    return lft.A + lft.B @ Dl @ np.linalg.solve(np.eye(lft.q) - lft.D @ Dl, lft.C)


def _proved(lft: LFTData) -> bool:
    return hurwitz_certificate(lft.A) and prove_mu_below(lft.balanced(), 1.0).proved


def _affine(K0: np.ndarray, slopes: list[np.ndarray]) -> MatrixEnclosure:
    return MatrixEnclosure.from_affine(K0, slopes)


def test_the_closed_lft_is_the_body_with_the_fuel_eliminated_at_its_frequency():
    """Oracle: for a random 5-state ``K0 = G0 + z1 G1 + z2 G2`` (body 3, fuel 2), at 30 random real
    ``(z1, z2)`` and fuel frequencies ``sigma`` with ``Re sigma >= 0``, the LFT closed with
    ``z = (sigma - a) / (sigma + a)`` on its two complex scalar channels is
    ``K_bb + K_bf (sigma I - K_ff)^-1 K_fb`` of that member.  Tolerance 1e-9 relative: float
    rounding of two small solves."""
    rng = np.random.default_rng(3)
    n, b, f = 5, (0, 1, 2), (3, 4)
    G0 = rng.normal(size=(n, n)) - 3.0 * np.eye(n)
    slopes = [0.2 * rng.normal(size=(n, n)), 0.2 * np.outer(rng.normal(size=n), rng.normal(size=n))]
    cl = cell_lft(_affine(G0, slopes))
    lft = fuel_frequency_lft(cl, (b, f))
    Gff = G0[np.ix_(f, f)]
    a = math.sqrt(abs(float(np.linalg.det(Gff))))
    for _ in range(30):
        zr = rng.uniform(-1, 1, size=2)
        sigma = complex(abs(rng.normal()), rng.normal()) * 3.0
        z = (sigma - a) / (sigma + a)
        K = G0 + zr[0] * slopes[0] + zr[1] * slopes[1]
        want = (K[np.ix_(b, b)] + K[np.ix_(b, f)] @ np.linalg.solve(sigma * np.eye(2) - K[np.ix_(f, f)],
                                                                     K[np.ix_(f, b)]))
        vals = np.zeros(lft.q, dtype=complex)
        vals[:2] = z
        for blk, v in zip(lft.blocks, zr, strict=True):
            vals[list(blk)] = v
        got = _closed(lft, vals)
        assert np.allclose(got, want, rtol=1e-9, atol=1e-9 * np.abs(want).max())


def _two_scales(coupling: float, fuel_damping: float) -> np.ndarray:
    """A 2-state body (a lightly damped pair) and a 2-state fuel oscillator, coupled both ways."""
    Kbb = np.array([[-0.3, 1.0], [-1.0, -0.3]])
    Kff = np.array([[0.0, 1.0], [-1.0, -fuel_damping]])
    Kbf = coupling * np.array([[0.0, 1.0], [1.0, 0.0]])
    Kfb = coupling * np.array([[0.0, 0.0], [1.0, 1.0]])
    return np.block([[Kbb, Kbf], [Kfb, Kff]])


def _max_re_over_eps(K0: np.ndarray, f: tuple[int, ...]) -> float:
    worst = -math.inf
    for eps in np.geomspace(1e-4, 1e4, 161):
        X = K0.copy()
        X[list(f)] *= eps
        worst = max(worst, float(np.linalg.eigvals(X).real.max()))
    return worst


def test_a_family_unstable_at_some_time_scale_ratio_is_never_proved():
    """Soundness: with a strong coupling the slow subsystem ``K_ff - K_fb K_bb^-1 K_bf`` is
    unstable, so ``X(eps)`` has a right-half-plane root for small ``eps`` (checked on a grid of
    ``eps``); the sweep must not prove it, with or without a small parameter box."""
    b, f = (0, 1), (2, 3)
    K0 = _two_scales(1.2, 0.3)
    assert _max_re_over_eps(K0, f) > 0.0
    for width in (0.0, 0.05):
        slopes = [width * np.eye(4)] if width else []
        assert not _proved(fuel_frequency_lft(cell_lft(_affine(K0, slopes)), (b, f)))


def test_a_stable_two_time_scale_family_is_proved():
    """Oracle: a damped fuel (0.6) weakly coupled (0.2) to a lightly damped body, with a box of
    +-0.02 on every entry of the body block: every member is stable for every ``eps`` in
    ``[1e-4, 1e4]`` (checked at the box's corners on a grid of ``eps``) and the sweep proves the
    family.  (On constant matrices like this one the block-diagonal Lyapunov matrix proves as
    much; where the family has a wide parameter box it does not, see the 747 cell below.)"""
    b, f = (0, 1), (2, 3)
    K0 = _two_scales(0.2, 0.6)
    slopes = []
    for i in b:
        for j in b:
            E = np.zeros((4, 4))
            E[i, j] = 0.02
            slopes.append(E)
    for corner in range(16):
        K = K0 + sum((((corner >> k) & 1) * 2.0 - 1.0) * S for k, S in enumerate(slopes))
        assert _max_re_over_eps(K, f) < 0.0
    assert _proved(fuel_frequency_lft(cell_lft(_affine(K0, slopes)), (b, f)))


@pytest.fixture(scope="module")
def empty_tank_cell():
    """A cell of the scheduled design at k = 1 touching the empty tank near the level dihedral, with
    the slosh damping in its upper range: the branch and bound of 2026-12-25 left it undecided."""
    design = load_design(ROOT / "designs" / "scheduled.toml")
    plant = load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    scaled, _ = scaled_ranges(declared_ranges(design, list(NAMES)), 1.0)
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    box = ParameterBox.fill_dihedral((0.0, 0.0625), (0.00905327777015916, 0.03876077916604428))
    box = box.with_parameters(scaled)
    lo, hi = list(box.lower), list(box.upper)
    for name, rng in (("slosh_frequency_factor", (1.0, 1.2)), ("slosh_damping", (0.7, 0.9)), ("N_dr'", (0.9, 1.0))):
        i = box.names.index(name)
        lo[i], hi[i] = rng
    box = ParameterBox(box.names, tuple(lo), tuple(hi))
    pieces = [p for p in fam.pieces(box, small_fill=True, element_coordinates=True) if p.blocks is not None]
    assert len(pieces) == 1
    return fam, box, pieces[0]


def test_an_empty_tank_cell_of_the_scheduled_design_is_proved(empty_tank_cell):
    """The cell (fill 0..1/16, dihedral 0.52..2.22 deg, slosh damping 0.7..0.9, the rest of the
    declared box at k = 1): no block-diagonal Lyapunov matrix exists on its enclosure (the maps'
    route), the fuel-frequency sweep proves it; 60 random members with fill in (0, 1/16] are
    stable (the plain-float closed loop, the oracle; margin 0: stability)."""
    fam, box, piece = empty_tank_cell
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=True)
    assert not decay_certificate(enc.folded(5), 0.0, blocks=piece.blocks).certified
    assert _proved(fuel_frequency_lft(cell_lft(enc), piece.blocks))
    rng = np.random.default_rng(7)
    for _ in range(60):
        z = rng.uniform(-1, 1, size=len(box.names))
        th = list(box.point(z))
        th[box.names.index("fill")] = max(th[box.names.index("fill")], 1e-6)
        A, _ = fam.point(box.names, tuple(th))
        assert np.linalg.eigvals(A).real.max() < 0.0


def test_a_repeated_complex_scalar_gets_a_full_hermitian_scaling():
    """Oracle: ``mu`` of a single repeated complex scalar block ``z I`` is the spectral radius of
    ``M`` (Packard & Doyle 1993, sec. 9.1).  For a non-normal 2x2 ``M`` with ``rho(M) = 0.8`` and
    ``inf_diag ||d M d^-1|| > 1`` (checked on a grid), the D-G bound with the block declared
    repeated (``crep``) proves ``mu < 1`` with a non-diagonal Hermitian ``D``, while two independent
    complex scalars (1x1 full blocks, a superset) cannot; with ``rho(M) = 1.05`` it is never proved.
    Tolerance: the re-checked eigenvalue of ``Phi`` must be negative (a proof), nothing else."""
    from yawdamper.robust.realmu import dg_scaling

    V = np.array([[-0.704 - 2.325j, -1.265 - 0.219j], [-0.623 - 1.246j, 0.041 - 0.732j]])
    for rho, proved in ((0.8, True), (1.05, False)):
        M = V @ np.diag([rho, -rho * 0.9j]) @ np.linalg.inv(V)
        assert math.isclose(max(abs(np.linalg.eigvals(M))), rho, rel_tol=1e-12)
        diag_best = min(np.linalg.norm(np.diag([1.0, d]) @ M @ np.diag([1.0, 1.0 / d]), 2)
                        for d in np.geomspace(1e-4, 1e4, 801))
        assert diag_best > 1.0
        rep = dg_scaling(M, (), 1.0, crep=((0, 1),))
        ind = dg_scaling(M, (), 1.0, full=((0,), (1,)))
        assert ind is None or ind[2] >= 0.0
        if proved:
            assert rep is not None and rep[2] < 0.0
            Dm = rep[0]
            assert abs(Dm[0, 1]) > 0.0 and np.allclose(Dm, Dm.conj().T)
            assert np.linalg.eigvalsh(Dm).min() > 0.0
        else:
            assert rep is None or rep[2] >= 0.0
