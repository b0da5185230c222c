"""The pencil-pair LFT of the whole-envelope proof (issue 20 item 5): ``descriptor_lft``.

Oracles, not stored numbers: every member of a sloshing cell of the scheduled design is the LFT
evaluated at its own coordinates and at a full-block value of norm at most one, built from the
member's pencil; the LFT's data are exact copies (times powers of two) of the state-space data;
the LFT proves less conservatively than the state-matrix enclosure on the same cell.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from yawdamper.design.schema.design_file import load_design
from yawdamper.io import load_plant
from yawdamper.robust.box import ParameterBox
from yawdamper.robust.cell_lft import cell_lft, descriptor_lft
from yawdamper.robust.enclosure import enclose
from yawdamper.robust.family import ClosedLoopFamily, DescriptorFn
from yawdamper.robust.margin import declared_ranges, scaled_ranges
from yawdamper.robust.realmu import mu_upper

ROOT = Path(__file__).resolve().parents[1]
NAMES = ("slosh_frequency_factor", "slosh_damping", "slosh_mass_factor", "gain_factor",
         "N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v")


def _piece(fill: tuple[float, float], dihedral_deg: tuple[float, float]):
    design = load_design(ROOT / "designs" / "scheduled.toml")
    plant = load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    scaled, _ = scaled_ranges(declared_ranges(design, list(NAMES)), 1.0)
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    box = ParameterBox.fill_dihedral(fill, tuple(math.radians(d) for d in dihedral_deg)).with_parameters(scaled)
    pieces = [p for p in fam.pieces(box, small_fill=True, element_coordinates=True) if p.note == "element"]
    assert len(pieces) == 1
    piece = pieces[0]
    centre = {**{k: float(v) for k, v in piece.fixed.items()}, **{c.name: c.centre for c in piece.coords}}
    return fam, box, piece, DescriptorFn(piece.fn, centre)


@pytest.fixture(scope="module")
def sloshing_cell():
    return _piece((0.5, 1.0), (-2.0, -1.18))


def test_every_member_of_a_cell_is_a_member_of_the_descriptor_lft(sloshing_cell):
    """Oracle: at 40 random members of a sloshing cell at k = 1 (fill 0.5..1, dihedral -2..-1.18
    deg), with the member's pencil ``(Et, At)`` (plain floats) and its element coordinates ``z``,
    the remainder ``[At - At0 - sum z_i At_i, -(Et - I - sum z_i Et_i)]`` (the velocity columns
    moved to the state side through ``G = Et^-1 At``) is bounded by the LFT's ``R``, the
    full-block value ``Theta`` it needs has norm at most 1, and the LFT at ``(z, Theta)`` is the
    member's state matrix ``G``.  Tolerance 1e-9 relative: the float rounding of the sampled
    pencil (the enclosure's own rounding is in ``R``)."""
    fam, box, piece, dfn = sloshing_cell
    enc = enclose(dfn, piece.coords, piece.fixed, scales=piece.scales, sequential=True)
    cl = descriptor_lft(enc)
    lft, n = cl.lft, enc.n
    assert lft.full and cl.outputs is not None and cl.rho <= 1.0 + 1e-9
    fb = list(lft.full[0])
    Bf = lft.B[:, fb]
    T = enc.scale
    index = {c.name: i for i, c in enumerate(enc.coordinates)}
    E0, A0 = enc.G0[:n], enc.G0[n:]
    RE = cl.remainder[:, n:]
    rng = np.random.default_rng(21)
    for _ in range(40):
        th = tuple(rng.uniform(lo, hi) for lo, hi in zip(box.lower, box.upper, strict=True))
        q = fam.coordinate_values(box.names, th, piece.structure)
        zc = np.array([(q[c.name] - c.centre) / c.half_width for c in enc.coordinates])
        assert np.all(np.abs(zc) <= 1.0)
        Ep, Ap = np.split(np.asarray(dfn({**piece.fixed, **{c.name: q[c.name] for c in piece.coords}})[0],
                                     dtype=float), 2)
        Ep = Ep / T[:, None] * T[None, :]
        Ap = Ap / T[:, None] * T[None, :]
        G = np.linalg.solve(Ep, Ap)
        X, _ = fam.state_matrix(fam.values(box.names, th), piece.structure)
        assert np.allclose(G, X / T[:, None] * T[None, :], rtol=1e-9, atol=1e-12)  # the one assembly
        dE = Ep - np.eye(n) - np.tensordot(zc, enc.slopes[:, :n], axes=1)
        dA = Ap - A0 - np.tensordot(zc, enc.slopes[:, n:], axes=1)
        moved = [j for j in range(n) if not np.any(RE[:, j])]
        dX = dA - dE[:, moved] @ G[moved]
        dV = -dE.copy()
        dV[:, moved] = 0.0
        total = np.hstack([dX, dV])
        tol = 1e-9 * max(1.0, float(np.abs(Ap).max()))
        assert np.all(np.abs(total) <= cl.remainder * (1 + 1e-9) + tol)
        theta = np.linalg.pinv(Bf) @ total @ np.linalg.pinv(cl.outputs)
        assert np.allclose(Bf @ theta @ cl.outputs, total, atol=tol)
        assert np.linalg.norm(theta, 2) <= 1.0 + 1e-6
        z = np.array([zc[index[name]] for name in lft.names])
        assert np.allclose(cl.member(z, theta), G, rtol=1e-8, atol=1e-10)
    assert np.allclose(E0, np.eye(n), atol=1e-12)  # Et0 is the identity up to rounding


def test_the_lft_data_are_exact_copies_of_the_state_space_data(sloshing_cell):
    """Every velocity channel's ``C`` and ``D`` rows are rows of ``A`` and ``B`` times a power of two,
    bit for bit (so the frequency sweep works on the LFT the family is a member of, not on a
    rounded product)."""
    _fam, _box, piece, dfn = sloshing_cell
    cl = descriptor_lft(enclose(dfn, piece.coords, piece.fixed, scales=piece.scales, sequential=True))
    lft = cl.lft
    rows = [c for c in range(lft.q) if np.any(lft.D[c])]
    assert rows  # the mass coordinate has a velocity channel
    def copy_of_a_row(c: int) -> bool:
        for j in range(lft.n):
            nz = np.nonzero(lft.B[j])[0]
            if nz.size == 0 or not np.array_equal(np.nonzero(lft.D[c])[0], nz):
                continue
            ratio = float(lft.D[c][nz[0]] / lft.B[j][nz[0]])
            if (ratio > 0 and math.log2(ratio) == round(math.log2(ratio)) and np.array_equal(lft.D[c], ratio * lft.B[j])
                    and np.array_equal(lft.C[c], ratio * lft.A[j])):
                return True
        return False

    assert all(copy_of_a_row(c) for c in rows)


def test_the_pencil_lft_is_tighter_than_the_state_enclosure(sloshing_cell):
    """Why (measured in ``descriptor_lft``'s docstring): on the cell above the remainder norm falls
    from 0.71 (the elimination of ``E`` in the state matrix) to below 0.01, and the mu upper bound
    at the slosh frequency (0.3 rad/s) from 1.4 to below 0.95 (D-G bounds, 3e-3 bisection)."""
    _fam, _box, piece, dfn = sloshing_cell
    enc_state = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=True)
    enc_pair = enclose(dfn, piece.coords, piece.fixed, scales=piece.scales, sequential=True)
    assert enc_state.eps > 0.5 and enc_pair.eps < 0.01
    old = cell_lft(enc_state).lft.balanced()
    new = descriptor_lft(enc_pair).lft.balanced()
    assert mu_upper(new, 0.3, rtol=3e-3) < 0.95 < 1.3 < mu_upper(old, 0.3, rtol=3e-3)
