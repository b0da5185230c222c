"""The declared box over the whole envelope (issue 20 item 5): enclosure LFT + mixed mu, branch and bound.

Closed-form families (``CustomFamily``) whose instability lies between grid points, in an envelope
coordinate (``sqrt(fill)``) or in a non-affine parameter, are never certified and are refuted with
a witness; a stable one is certified.  The remainder block is checked against sampled members
of a cell of the shipped scheduled design (oracle: each sampled matrix is ``G0 + sum z_i G_i +
Bf Theta Cf`` with ``||Theta||_2 <= 1``).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design.schema import load_design
from yawdamper.robust import realmu
from yawdamper.robust.box import ParameterBox
from yawdamper.robust.cell_lft import cell_lft
from yawdamper.robust.dgsolve import DirectDG, ScaledNormD
from yawdamper.robust.enclosure import enclose
from yawdamper.robust.envelope_mu import prove_envelope
from yawdamper.robust.family import ClosedLoopFamily, CustomFamily
from yawdamper.robust.margin import declared_ranges

ROOT = Path(__file__).resolve().parents[1]


def _osc(a, w):
    return np.array([[a, w], [-w, a]], dtype=object)


def test_band_in_fill_between_grid_points_is_refuted_never_certified():
    """``Re = 0.01 - 1000 (sqrt(fill) - 0.643)^2 > 0`` only for fill in about (0.4094, 0.4175):
    between the points of a 21-point fill grid (0.40, 0.45) and of the corners; never certified,
    refuted by a witness inside the band (closed form)."""
    fam = CustomFamily(lambda v: _osc(0.01 - 1000.0 * (v["sqrt_fill"] - 0.643) ** 2, v["N_r'"]), ("x1", "x2"))
    box = ParameterBox(("fill", "N_r'"), (0.0, 0.8), (1.0, 1.2))
    for f in np.linspace(0.0, 1.0, 21):  # the grid misses it
        assert 0.01 - 1000.0 * (math.sqrt(f) - 0.643) ** 2 < 0
    pr = prove_envelope(fam, box, max_depth=14, time_limit=60.0)
    assert pr.status == "violated"
    w = pr.witness
    assert w is not None and w.witness is not None and w.eigenvalue is not None
    assert w.eigenvalue.real > 0 and 0.4094 < w.witness["fill"] < 0.4176
    # the witness is a real unstable point of the family (plain floats)
    A, _ = fam.point(("fill", "N_r'"), (w.witness["fill"], w.witness["N_r'"]))
    assert np.linalg.eigvals(A).real.max() > 0
    # no certified cell holds the band
    for c in pr.cells:
        if c.status == "certified":
            assert c.upper[0] < 0.4094 or c.lower[0] > 0.4176


def test_non_affine_parameter_destabilizing_between_its_corners_is_refuted():
    """``Re = 0.004 - 10 (f - 1.03)^2`` with ``f`` the slosh frequency factor in 0.8..1.2: unstable
    only for ``|f - 1.03| < 0.02``, missed by the corners and the centre."""
    fam = CustomFamily(lambda v: _osc(0.004 - 10.0 * (v["slosh_frequency_factor"] - 1.03) ** 2
                                      - 0.01 * v["sqrt_fill"], 1.0), ("x1", "x2"))
    box = ParameterBox(("fill", "slosh_frequency_factor"), (0.0, 0.8), (0.01, 1.2))
    pr = prove_envelope(fam, box, max_depth=14, time_limit=60.0)
    assert pr.status == "violated"
    f = pr.witness.witness["slosh_frequency_factor"]
    assert abs(f - 1.03) < 0.02


def test_a_stable_non_rational_family_is_certified_on_the_whole_box():
    """``Re = -0.3 + 0.2 (sqrt(fill) - 0.5)^2 <= -0.25``: every member stable, proved."""
    fam = CustomFamily(lambda v: _osc(-0.3 + 0.2 * (v["sqrt_fill"] - 0.5) ** 2, v["N_r'"]), ("x1", "x2"))
    box = ParameterBox(("fill", "N_r'"), (0.0, 0.8), (1.0, 1.2))
    pr = prove_envelope(fam, box, max_depth=8, time_limit=60.0)
    assert pr.status == "certified"
    assert all(c.status == "certified" for c in pr.cells)


def test_out_of_time_is_inconclusive_never_a_pass():
    fam = CustomFamily(lambda v: _osc(-0.3 + 0.2 * (v["sqrt_fill"] - 0.5) ** 2, v["N_r'"]), ("x1", "x2"))
    box = ParameterBox(("fill", "N_r'"), (0.0, 0.8), (1.0, 1.2))
    pr = prove_envelope(fam, box, max_depth=8, time_limit=0.0)
    assert pr.status == "inconclusive"


@pytest.fixture(scope="module", params=[False, True], ids=["plain", "fill-scaled"])
def scheduled_cell(request):
    plant = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    design = load_design(ROOT / "designs" / "scheduled.toml")
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    names = ["N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v", "slosh_frequency_factor", "slosh_damping",
             "slosh_mass_factor", "gain_factor"]
    rr = {n: (r[1], r[2]) for n, r in declared_ranges(design, names).items()}
    box = ParameterBox.fill_dihedral((0.25, 0.35), (math.radians(2.0), math.radians(3.0))).with_parameters(rr)
    piece = next(p for p in fam.pieces(box, small_fill=True, fill_scaled=request.param) if p.structure)
    assert (piece.note == "small-fill") == request.param
    return fam, box, piece


def test_pieces_have_the_closed_loop_eigenvalues_up_to_the_fill_scaling(scheduled_cell):
    """Invariant: the piece the proofs enclose has the eigenvalues of the one assembly
    (``family.state_matrix``) at random points of the cell: the plain piece itself, the
    fill-scaled one (``K0``) only after the congruence ``S K0 S``, ``S = diag(I, fill^(1/4) I)``
    on the fuel states (yawdamper.robust.bnb), which is why the mu route of envelope_mu must not
    take it as it is (tolerance 1e-7 of the largest modulus: eigenvalues of two realizations of
    one matrix in floating point)."""
    fam, box, piece = scheduled_cell
    rng = np.random.default_rng(11)
    differ = 0.0
    for _ in range(10):
        theta = box.point(rng.uniform(-1, 1, len(box.names)))
        values = fam.values(box.names, tuple(theta))
        vals = {("sqrt_fill" if n == "fill" else n): (math.sqrt(v) if n == "fill" else float(v))
                for n, v in zip(box.names, theta, strict=True)}
        d = fam.damper_fn(values["fill"], values["dihedral"])  # the schedule; the piece applies gain_factor
        vals["gain"], vals["washout"] = d.gain, d.washout
        K, states = piece.fn(vals)
        K = np.asarray(K, dtype=float)
        s = np.ones(len(states))
        if piece.blocks is not None:
            s[list(piece.blocks[1])] = values["fill"] ** 0.25
        B, _ = fam.state_matrix(values, piece.structure)
        eb = np.sort_complex(np.linalg.eigvals(B))
        ea = np.sort_complex(np.linalg.eigvals(s[:, None] * K * s[None, :]))
        assert np.allclose(ea, eb, rtol=0, atol=1e-7 * float(np.abs(eb).max()))
        differ = max(differ, float(np.abs(np.sort_complex(np.linalg.eigvals(K)) - eb).max()))
    assert (differ > 1e-3) == (piece.blocks is not None)  # K0 itself is not similar


@pytest.mark.parametrize("sequential", [False, True])
def test_remainder_block_bounds_the_remainder_at_sampled_members(scheduled_cell, sequential):
    """Oracle: at random points of a sloshing cell of designs/scheduled.toml (fill 0.25..0.35,
    dihedral 2..3 deg, the declared box), the closed loop's matrix (plain floats, the one
    assembly, in the enclosure's scaled states) minus the LFT's real part ``G0 + sum z_i L_i R_i``
    is ``Bf Theta Cf`` with ``||Theta||_2 <= 1`` (tolerance 1e-9 relative: the float rounding of
    the sampled matrix itself); for the plain and the sequential mean value forms."""
    fam, box, piece = scheduled_cell
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=sequential)
    cl = cell_lft(enc)
    lft = cl.lft
    assert lft.full and cl.rho <= 1.0 + 1e-9
    fb = list(lft.full[0])
    Bf, Cf = lft.B[:, fb], lft.C[fb, :]
    rows = np.nonzero(np.abs(Bf).sum(axis=1))[0]
    cols = np.nonzero(np.abs(Cf).sum(axis=0))[0]
    rng = np.random.default_rng(7)
    coord_index = {c.name: i for i, c in enumerate(enc.coordinates)}
    for _ in range(25):
        vals = {}
        z = np.zeros(len(lft.blocks))
        for c in enc.coordinates:
            vals[c.name] = float(c.centre + c.half_width * rng.uniform(-1, 1))
        G, _ = piece.fn(vals)
        G = enc.scale[None, :] * np.asarray(G, dtype=float) / enc.scale[:, None]  # T^-1 G T
        for j, name in enumerate(lft.names):
            c = enc.coordinates[coord_index[name]]
            z[j] = (vals[name] - c.centre) / c.half_width
        D = G - cl.member(z)
        scale = 1e-9 * max(1.0, float(np.abs(G).max()))
        outside = np.ones_like(D, dtype=bool)
        outside[np.ix_(rows, cols)] = False
        assert np.all(np.abs(D[outside]) <= scale)
        Bi = Bf[rows][:, : len(rows)]
        Ci = Cf[: len(cols)][:, cols]
        theta = np.linalg.solve(Bi, D[np.ix_(rows, cols)]) @ np.linalg.inv(Ci)
        assert np.linalg.norm(theta, 2) <= 1.0 + 1e-6
        assert np.all(np.abs(D) <= cl.remainder * (1 + 1e-9) + scale)


def test_a_sloshing_cell_of_the_declared_box_is_proved_on_a_small_cell():
    """A small cell of designs/scheduled.toml (fill 0.25..0.26, dihedral 2..2.1 deg, the declared
    box scaled by 0.1) is proved stable: the whole chain (enclosure, LFT, mixed mu sweep)."""
    plant = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    design = load_design(ROOT / "designs" / "scheduled.toml")
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    rr = {n: (r[0] - 0.1 * (r[0] - r[1]), r[0] + 0.1 * (r[2] - r[0]))
          for n, r in declared_ranges(design, ["N_r'", "slosh_frequency_factor", "slosh_mass_factor"]).items()}
    box = ParameterBox.fill_dihedral((0.25, 0.26), (math.radians(2.0), math.radians(2.1))).with_parameters(rr)
    pr = prove_envelope(fam, box, max_depth=2, time_limit=60.0)
    assert pr.status == "certified"


def test_complex_full_block_bound_is_the_hinf_norm():
    """One complex full block: mu = sigma_max, so the sweep proves ``beta`` just above
    ``max_w ||M(jw)||`` (dense 20001-point oracle grid, 1 % margin) and not just below."""
    A = np.array([[-0.2, 1.0], [-1.0, -0.2]])
    B = np.array([[1.0, 0.3], [0.0, 1.0]])
    C = np.array([[1.0, 0.0], [0.5, 1.0]])
    sys = realmu.LFTData(A, B, C, np.zeros((2, 2)), (), (), ((0, 1),))
    hinf = max(np.linalg.norm(realmu.frequency_response(sys, w), 2) for w in np.linspace(0, 5, 20001))
    assert realmu.prove_mu_below(sys, 1.01 * hinf).proved
    assert not realmu.prove_mu_below(sys, 0.99 * hinf).proved


def test_direct_clarabel_dg_agrees_with_the_cvxpy_problem():
    """``DirectDG`` (Clarabel directly) and realmu's cvxpy problem: the same optimum ``t`` on random
    data without a full block (tolerance 1e-5: the solvers' accuracy)."""
    rng = np.random.default_rng(3)
    blocks = ((0,), (1, 2))
    for _ in range(3):
        M = (rng.standard_normal((3, 3)) + 1j * rng.standard_normal((3, 3))) * 0.4
        a = DirectDG(blocks, 3).solve(M, 1.0)
        b = realmu._Problem(blocks, 3).solve(M, 1.0)
        assert a is not None and b is not None
        assert a[2] == pytest.approx(b[2], abs=1e-5)


def test_scaled_norm_scalings_are_valid_for_the_structure():
    """``ScaledNormD``: ``D`` positive diagonal, constant on the full block, ``G = 0``; its ``t``
    is the scaled norm's (re-computed)."""
    rng = np.random.default_rng(5)
    M = rng.standard_normal((4, 4)) + 1j * rng.standard_normal((4, 4))
    Dm, Gm, t = ScaledNormD(((0,), (1,)), 4, ((2, 3),)).solve(M, 1.0)
    d = np.real(np.diag(Dm))
    assert np.all(d > 0) and d[2] == d[3] and not np.any(Gm)
    e = np.sqrt(d)
    s = np.linalg.norm((e[:, None] * M) / e[None, :], 2)
    assert t == pytest.approx((s * s - 1.0) / max(1.0, np.linalg.norm(M, 2)) ** 2)
    assert s <= np.linalg.norm(M, 2) + 1e-12


def test_slosh_remainder_on_a_point_of_the_envelope_is_the_mass_interaction_and_quadratic():
    """Why a point cell of the envelope still carries a remainder at ``k = 1`` (fill 0.3..0.3001 x
    dihedral 2..2.001 deg of designs/scheduled.toml): with the product coordinates (``f^2``, ``zeta
    f``) the model is affine in each slosh coordinate alone, and what is left is their interaction
    with the sloshing mass through the elimination of ``E`` (``m omega^2``, ``m zeta omega`` in the
    airframe rows).  The mass's and the damping product's shares dwarf every derivative's, the
    stiffness product's is below the damping's, and halving the declared ranges divides each by
    about 4 (the mean value form's remainder is quadratic in the widths: ratio 3.5..4.5, higher-order
    terms and outward rounding allowing for the rest).  At a point of fill the element coordinates
    (``m``, ``omega^2``, ``2 zeta omega``) are the same parametrization: the remainder norms agree
    within 1 %."""
    plant = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    design = load_design(ROOT / "designs" / "scheduled.toml")
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    slosh = ("slosh_frequency_factor", "slosh_damping", "slosh_mass_factor")
    derivs = ("N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v")
    ranges = declared_ranges(design, [*slosh, *derivs])

    def parts(k, element=False):
        rr = {n: (r[0] - k * (r[0] - r[1]), r[0] + k * (r[2] - r[0])) for n, r in ranges.items()}
        box = ParameterBox.fill_dihedral((0.3, 0.3001), (math.radians(2.0), math.radians(2.001))).with_parameters(rr)
        piece = next(p for p in fam.pieces(box, small_fill=True, element_coordinates=element) if p.structure)
        enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
        return {c.name: float(enc.remainder_parts[j + 1]) for j, c in enumerate(enc.coordinates)}, enc.eps

    (one, eps), (half, _) = parts(1.0), parts(0.5)
    top = max(one[d] for d in derivs)
    for n in ("slosh_mass_factor", "slosh_damping_factor"):
        assert one[n] > 10.0 * top
    assert one["slosh_stiffness_factor"] < one["slosh_damping_factor"]
    for n in ("slosh_mass_factor", "slosh_damping_factor", "slosh_stiffness_factor"):
        assert 3.5 <= one[n] / half[n] <= 4.5
    _, eps_el = parts(1.0, element=True)
    assert eps_el == pytest.approx(eps, rel=0.01)


def test_cell_coordinates_cover_the_cell_in_exact_arithmetic():
    """Review finding: ``c +- h`` rounded to nearest missed a cell end by one ulp in 40 % of random
    cells (slivers between neighbours unproved); the half-width and the sqrt of the fill bounds are
    now rounded outward: checked in exact rationals."""
    from fractions import Fraction

    import numpy as np

    from yawdamper.robust.box import ParameterBox
    from yawdamper.robust.family import box_coordinates

    rng = np.random.default_rng(11)
    for _ in range(2000):
        f = np.sort(rng.uniform(0.0, 1.0, 2))
        d = np.sort(rng.uniform(-0.03, 0.12, 2))
        box = ParameterBox(("fill", "dihedral"), (f[0], d[0]), (f[1], d[1]))
        coords, _, _ = box_coordinates(box)
        for c, (lo, hi) in zip(coords, (box.coordinate_bounds(0), box.coordinate_bounds(1)), strict=True):
            assert Fraction(c.centre) - Fraction(c.half_width) <= Fraction(lo)
            assert Fraction(c.centre) + Fraction(c.half_width) >= Fraction(hi)
        a, b = box.coordinate_bounds(0)
        assert Fraction(a) ** 2 <= Fraction(f[0]) and Fraction(b) ** 2 >= Fraction(f[1])


def test_sequential_form_halves_a_bilinear_remainder_and_keeps_plain_shares():
    """Hansen (1968): on ``f = c + a x y`` over ``|x - 1| <= hx``, ``|y - 2| <= hy`` the plain mean
    value form's remainder is ``2 |a| hx hy`` (each slope carries the other's width), the
    sequential form's ``|a| hx hy`` (exact: the range of ``a (x - 1) (y - 2)``), up to the
    outward rounding (1e-12 relative); the remainder shares the split rule reads stay the plain
    form's.  A second, affine coordinate ``t`` adds no remainder in either form."""
    a, hx, hy, ht = 3.0, 0.25, 0.5, 0.75

    def fn(v):
        x, y, t = v["x"], v["y"], v["t"]
        return np.array([[a * x * y + t, 1.0], [0.0, -1.0]], dtype=object), ("u", "v")

    from yawdamper.robust.enclosure import Coordinate

    coords = (Coordinate("x", 1.0, hx), Coordinate("y", 2.0, hy), Coordinate("t", 0.0, ht))
    plain = enclose(fn, coords)
    seq = enclose(fn, coords, sequential=True)
    r_plain = float(plain.remainder[0, 0] / plain.scale[0] * plain.scale[0])
    r_seq = float(seq.remainder[0, 0])
    assert r_plain == pytest.approx(2 * a * hx * hy, rel=1e-12, abs=1e-12)
    assert r_seq == pytest.approx(a * hx * hy, rel=1e-12, abs=1e-12)
    np.testing.assert_allclose(seq.remainder_parts, plain.remainder_parts, rtol=1e-12)
    # the sequential LFT still contains every member (corners and random points)
    rng = np.random.default_rng(3)
    for z in [*map(np.array, [(1, 1, 1), (-1, 1, -1), (1, -1, 1), (-1, -1, -1)]), *rng.uniform(-1, 1, (20, 3))]:
        vals = {c.name: c.centre + c.half_width * zi for c, zi in zip(coords, z, strict=True)}
        G, _ = fn(vals)
        G = np.asarray(G, dtype=float)
        assert np.all(np.abs(G - seq.at(z)) <= seq.remainder * (1 + 1e-12) + 1e-12)


def _stable_family(v):
    return _osc(-0.3 + 0.2 * (v["sqrt_fill"] - 0.5) ** 2, v["N_r'"])


def _band_family(v):
    return _osc(0.01 - 1000.0 * (v["sqrt_fill"] - 0.643) ** 2, v["N_r'"])


@pytest.mark.parametrize("kind", ["threads", "processes"])
def test_cells_decided_on_an_executor_give_the_serial_proof(kind):
    """``prove_envelope(executor=...)``: the same cells decided the same way as serially (a
    stable family: the same certified cells; the band of the first test: refuted inside the
    band), on a thread pool and on a spawned process pool (the task and the family pickled)."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

    box = ParameterBox(("fill", "N_r'"), (0.0, 0.8), (1.0, 1.2))
    stable = CustomFamily(_stable_family, ("x1", "x2"))
    band = CustomFamily(_band_family, ("x1", "x2"))
    serial = prove_envelope(stable, box, max_depth=8, time_limit=60.0)
    ex = (ThreadPoolExecutor(2) if kind == "threads"
          else ProcessPoolExecutor(2, mp_context=multiprocessing.get_context("spawn")))
    with ex:
        par = prove_envelope(stable, box, max_depth=8, time_limit=60.0, executor=ex)
        bad = prove_envelope(band, box, max_depth=14, time_limit=60.0, executor=ex)
    assert par.status == serial.status == "certified"
    key = sorted((c.lower, c.upper, c.status) for c in serial.cells)
    assert sorted((c.lower, c.upper, c.status) for c in par.cells) == key
    assert bad.status == "violated"
    w = bad.witness
    assert w is not None and w.witness is not None and 0.4094 < w.witness["fill"] < 0.4176
    assert not any(c.status == "certified" and c.lower[0] <= 0.4176 and c.upper[0] >= 0.4094 for c in bad.cells)


def _ray_family(v):
    # Re = -0.05 + 0.5 (1 - N_r'): unstable for N_r' < 0.9, i.e. beyond k = 0.5 of the declared -0.2
    return _osc(-0.05 + 0.5 * (1.0 - v["N_r'"]) + 0.0 * v["sqrt_fill"], 1.0)


def test_global_witness_finds_the_least_destabilizing_factor_along_its_ray():
    """Closed form: ``N_r'`` declared 1 +- 0.2 and ``Re = -0.05 + 0.5 (1 - N_r')`` is unstable exactly
    beyond ``k = 0.5`` (with the fill irrelevant); the search from the box at ``k = 1.5`` returns a
    witness with ``Re > 0`` at ``k`` within 1e-6 of 0.5 (30 bisections of the ray) and its
    complex eigenvalue; a family stable on the whole box gives None.  Evidence of points: the
    witness is re-evaluated on the plain-float family."""
    from yawdamper.robust.envelope_margin import global_witness
    from yawdamper.robust.margin import box_distance

    ranges = {"N_r'": (1.0, 0.8, 1.2)}
    base = ParameterBox(("fill",), (0.0,), (1.0,))
    fam = CustomFamily(_ray_family, ("x1", "x2"))
    w = global_witness(fam, base, ranges, 1.5, 20.0)
    assert w is not None
    point, eig = w
    assert box_distance(ranges, point) == pytest.approx(0.5, abs=1e-6)
    A, _ = fam.point(("fill", "N_r'"), (point["fill"], point["N_r'"]))
    assert np.linalg.eigvals(A).real.max() > 0 and eig.real > 0 and abs(eig.imag) == pytest.approx(1.0)
    assert global_witness(CustomFamily(_stable_family, ("x1", "x2")), base, ranges, 1.5, 5.0) is None


def _corner_family(v):
    # Re = -0.3 + 0.1 (d1 + d2 + d3 + d4), d_i = (x_i - 1) / 0.2: the nearest unstable point of the
    # declared box scaled by k is its all-upper vertex, unstable exactly beyond k = 0.75
    d = sum((v[f"x{i}"] - 1.0) / 0.2 for i in range(1, 5))
    return _osc(-0.3 + 0.1 * d + 0.0 * v["sqrt_fill"], 1.0)


def test_vertex_rays_find_the_nearest_unstable_vertex():
    """Closed form: four parameters ``1 +- 0.2`` and ``Re = -0.3 + 0.1 sum d_i`` (``d_i`` the
    normalized deviations) put the nearest unstable point at the all-upper vertex, ``k = 0.75``.
    A ray towards a random point of the box meets instability only where ``sum d_i > 3``, at a
    larger ``k`` (0.75 only on the diagonal); the sensitivity-signed vertex ray of
    :func:`~yawdamper.robust.envelope_margin._vertex_witness` finds 0.75 to 1e-5 (eight steps of
    ``1.5 / 8`` then 20 bisections: 1.8e-7), and :func:`global_witness` keeps it."""
    from yawdamper.robust.envelope_margin import _vertex_witness, global_witness
    from yawdamper.robust.margin import box_distance

    ranges = {f"x{i}": (1.0, 0.8, 1.2) for i in range(1, 5)}
    base = ParameterBox(("fill",), (0.0,), (1.0,))
    fam = CustomFamily(_corner_family, ("x1", "x2"))
    w = _vertex_witness(fam, base, ranges, 1.5, time.monotonic() + 30.0)
    assert w is not None
    assert box_distance(ranges, w[0]) == pytest.approx(0.75, abs=1e-5)
    assert all(w[0][n] > 1.0 for n in ranges) and w[1].real > 0
    g = global_witness(fam, base, ranges, 1.5, 5.0)
    assert g is not None and box_distance(ranges, g[0]) == pytest.approx(0.75, abs=1e-5)


def test_a_cell_at_the_empty_tank_is_proved_only_by_the_routes_made_for_the_fill_scaled_form(monkeypatch):
    """Regression (2026-12-25): a cell touching an empty tank is enclosed in the fill-scaled form
    ``K0``, a congruence of the closed loop (see the eigenvalue test above); the mu sweep once ran
    on ``K0`` and "proved" it.  Now such a cell of designs/scheduled.toml (fill 0..0.0625,
    dihedral 2..2.1 deg, N_r' and the slosh frequency factor at a tenth of their ranges) is
    proved by the block-diagonal Lyapunov certificate or by the sweep with the fuel's frequency
    as an uncertainty (``fuel_frequency_lft``, which takes ``K0`` apart into the body and the fuel
    and is tested in ``tests/test_fuel_frequency.py``); with the certificate refused and that
    sweep off it is not proved at all: no other route accepts ``K0``."""
    from yawdamper.robust import envelope_mu as em
    from yawdamper.robust.lmi import LMICertificate

    plant = yd.load_plant(ROOT / "plants" / "b747-100-fc2.toml")
    design = load_design(ROOT / "designs" / "scheduled.toml")
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    rr = {n: (r[0] - 0.1 * (r[0] - r[1]), r[0] + 0.1 * (r[2] - r[0]))
          for n, r in declared_ranges(design, ["N_r'", "slosh_frequency_factor"]).items()}
    box = ParameterBox.fill_dihedral((0.0, 0.0625), (math.radians(2.0), math.radians(2.1))).with_parameters(rr)
    assert any(p.blocks is not None for p in fam.pieces(box, small_fill=True))
    assert em._cell_proved(fam, box, time.monotonic() + 60.0).proved

    def refuse(enc, sigma, **kw):
        return LMICertificate("decay", False, "refused", "", -1.0, enc.eps, sigma, 0, 0.0)

    monkeypatch.setattr(em, "decay_certificate", refuse)
    assert em._cell_proved(fam, box, time.monotonic() + 60.0).proved  # the fuel-frequency sweep
    monkeypatch.setattr(em, "FUEL_FREQUENCY", False)
    out = em._cell_proved(fam, box, time.monotonic() + 60.0)
    assert not out.proved and "Lyapunov" in out.why


def test_a_failed_sweep_is_split_along_the_parameter_that_matters_at_its_frequency():
    """A lightly damped oscillator ``x'' + (0.02 + 0.03 y) x' + (1 + 0.2 z) x = 0`` (``z`` the slosh
    frequency factor's offset, ``y`` N_r''s) beside a fast decoupled mode ``w' = -(5 + 3 u) w``
    (``u`` L_p''s), each over +-1 after scaling: the sweep fails below the resonance (0.89 rad/s).
    Oracle: the D-G upper bound of mu there (bisection, 1e-4) with each block's range halved in turn
    (0.97 at the cell: 0.49 with ``z`` halved, 0.75 with ``y``, 0.97 with ``u``).  The sensitivity
    rule splits the block that lowers it most, ``z`` (axis 0), where the enclosure-share rule, led
    by the largest slope, ``u``'s, splits ``u`` (axis 2), which cannot help."""
    from yawdamper.robust import envelope_mu as em
    from yawdamper.robust.bnb import split_axis

    def fn(v):
        z = (v["slosh_frequency_factor"] - 1.0) / 0.2
        y = (v["N_r'"] - 1.0) / 0.2
        u = (v["L_p'"] - 1.0) / 0.2
        return np.array([[0.0, 1.0, 0.0], [-(1.0 + 0.2 * z), -(0.02 + 0.03 * y), 0.0],
                         [0.0, 0.0, -(5.0 + 3.0 * u)]], dtype=object)

    fam = CustomFamily(fn, ("x", "xdot", "w"))
    box = ParameterBox(("slosh_frequency_factor", "N_r'", "L_p'"), (0.8, 0.8, 0.8), (1.2, 1.2, 1.2))
    piece = fam.pieces(box)[0]
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
    bal = cell_lft(enc).lft.balanced()
    sw = realmu.prove_mu_below(bal, 1.0)
    assert not sw.proved and sw.failed_at is not None and 0 < sw.failed_at < math.inf
    mus = []
    for chans in bal.blocks:
        h = np.ones(bal.q)
        h[list(chans)] = 0.5
        half = realmu.LFTData(bal.A, bal.B, h[:, None] * bal.C, h[:, None] * bal.D, bal.blocks, bal.names, bal.full)
        mus.append(realmu.mu_upper(half, sw.failed_at, rtol=1e-4))
    best = bal.names[int(np.argmin(mus))]
    assert best == "slosh_frequency_factor"
    assert box.names[em._mu_split(box, box, enc, piece, bal, sw.failed_at)] == best
    assert box.names[split_axis(box, box, enc, piece)] == "L_p'"
