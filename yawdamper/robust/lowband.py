"""Robust stability of an LFT whose slowest mode is a real root near zero (the spiral).

A state matrix set whose members have one real eigenvalue close to the origin (the 747's spiral
mode: -0.02 1/s at the nominal, -0.0018 1/s at the worst member of the scheduled design's
declared box) defeats the whole-axis mu sweep at ``w = 0``: ``M(0)`` is large (the slow pole), the
D-G bound of a real ``M(0)`` is conservative, and the bound near ``w = 0+`` is continuous in ``w``.
But such a root can leave the left half-plane only through ``s = 0``; a complex pair would need a
second eigenvalue near the origin.  :func:`prove_low_band` turns that into a proof.

Let ``L`` be the cell's LFT set (:mod:`.envelope_mu`: the real coordinates in ``[-1, 1]`` and
the complex full block of the remainder, norm ``<= 1``), ``L_R`` its real members (a real
remainder block; every member of the family is one), ``G0`` its nominal, ``r > 0``,
``Omega = {|s| < r, Re s < 0}`` and ``Gamma = {r e^(j theta), pi/2 <= theta <= 3 pi/2}``.  If

A. no member of ``L`` has an eigenvalue ``j w`` with ``|w| >= r`` (:func:`~.realmu.prove_mu_below`
   with ``w_min = r``);
B. no member of ``L`` has an eigenvalue on ``Gamma`` (the same sweep on the Cayley transform of
   :func:`cayley`, which maps the circle ``|s| = r`` onto the imaginary axis and ``Gamma`` onto
   ``j nu``, ``|nu| >= 1``);
C. ``G0`` is Hurwitz (:func:`~.kyp.hurwitz_certificate`) with at most one eigenvalue in ``Omega``;
D. no member of ``L_R`` is singular (:func:`zero_frequency`);

then every member of ``L_R`` is Hurwitz.  Proof: ``L_R`` is convex; on the segment from ``G0`` to
a member ``X``, let ``t*`` be the first point with an eigenvalue ``j w*`` on the axis.  Before it
every eigenvalue is in the open left half-plane, so the count in ``Omega`` changes only across
``Gamma``: by B it stays at most one.  At ``t*``, ``|w*| >= r`` contradicts A, ``w* = 0``
contradicts D, and ``0 < |w*| < r`` would put the pair ``+-j w*`` (real matrices) in the closure
of ``Omega`` as limits of at least two eigenvalues in ``Omega``.  So there is no ``t*``.  (The
argument principle in this form: Ackermann, *Robust Control*, 2nd ed., 2002, sec. 3.1, the
boundary crossing theorem.)

C and D may be replaced by C'' and D'' for a *family* the LFT stands for: ``p -> X(p)``
continuous and real on a convex parameter cell ``P``, every ``X(p)`` in ``L``.  C'': ``X(p_c)``
at one point of ``P`` is Hurwitz with at most one eigenvalue in ``|s| < r``; D'': no ``X(p)`` is
singular.  The path is then ``X(p_c + t (p - p_c))``: real members of ``L`` (A and B hold on it),
nonsingular, starting where C holds, and the argument above runs unchanged: every ``X(p)`` is
Hurwitz.  What is proved is the family's stability (all a cell needs), not that of every member
of ``L_R``; ``L`` may then be a superset of the family's image much larger than the family
(:func:`~.envelope_mu.prove_envelope`'s element coordinates), whose corners need not be
nonsingular (the determinant cover of :mod:`.envelope_mu` proves D'' on the cell itself).

D is the mu test at ``w = 0`` restricted to real members.  The derivative factors, the gain
scatter and the slosh damping enter with rank one (:func:`~.cell_lft.cell_lft`), so
``det(-X)`` is affine in each of them separately (a rank-one update: ``det(Y + z u v') = det Y
(1 + z v' Y^-1 u)``) and, on a box of them, a convex combination of its values at the box's
vertices (weights ``prod (1 +- z_i) / 2``).  At each vertex the other coordinates and a real
remainder block are left: if ``mu(M_v(0)) < 1`` (D-G scalings, re-checked) and the vertex's
nominal is Hurwitz (so ``det(-X) > 0`` there), ``det(-X) > 0`` on the whole vertex set (it is
connected), hence on all of ``L_R``.

Before D, the columns no determinant depends on are taken out
(:func:`~.cell_lft.dc_columns`): a kinematic row ``d e / dt = edot`` is ``c e_j'`` in every
member, so ``det X = +- c minor(X)`` with column ``j`` deleted; zeroing that column's slopes and
remainder (row ``i`` kept) leaves every determinant as it was, and the slosh damping (it acts on
``edot`` only) and the remainder's share in the velocity columns drop out of the test.

Measured on the shipped scheduled design (``benchmarks/bench_robust.py``): the whole-envelope
proof with the declared box halved (k = 0.5) certified 143 cells and left 17 undecided in 60 s
with the low band, against 124 and 78 without it.  The vertex route of D has not yet been seen
to prove a cell that the plain test at ``w = 0`` could not (random LFTs, the 747's cells); it
brings the failing cells closer (largest D-G eigenvalue 0.0006 against 0.16) and is kept, tested
for soundness on its own.

What is proved and at what level: the same as the sweeps of :mod:`.realmu` (``Phi(w0)`` in
floating point with rounding margins).  The Cayley realization is formed in floating point: its
rounding (about ``cond(r I + A) u`` relative) is of the order the sweep's bounds already allow
for; the eigenvalue count of C is verified (each eigenvalue's Arb disc,
:func:`~.realmu.eigenvalue_balls`, must lie on one side of the circle).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from .kyp import hurwitz_certificate
from .realmu import LFTData, dg_scaling, eigenvalue_balls, frequency_response, m_error, phi_margin, prove_mu_below

__all__ = ["cayley", "low_band_radius", "ZeroFrequency", "zero_frequency", "LowBand", "prove_low_band"]

#: Largest number of rank-one coordinates whose vertices :func:`zero_frequency` enumerates.
MAX_VERTEX_COORDINATES = 7
#: Rank-one coordinates whose influence at ``w = 0`` is below this fraction of the largest are not
#: enumerated.
INFLUENCE_FLOOR = 1e-3


def cayley(sys: LFTData, r: float) -> LFTData:
    """The LFT in ``s' = (s - r) / (s + r)``: ``|s| = r`` becomes the imaginary axis.

    With ``s = r (1 + s') / (1 - s')``, ``(sI - A)^-1 = (1 - s') (s'I - A')^-1 (rI + A)^-1`` and
    ``A' = (rI + A)^-1 (A - rI)``, so ``M(s) = C (sI - A)^-1 B + D`` is
    ``D - C B' + 2 r C (rI + A)^-1 (s'I - A')^-1 B'`` with ``B' = (rI + A)^-1 B``.  ``s' = j nu``
    is ``s = r e^(j theta)``, ``theta = 2 arctan nu``: ``nu = 1`` is ``s = j r`` and ``nu = inf``
    is ``s = -r``.  The uncertainty structure is unchanged (only the realization of ``M``).
    """
    n = sys.n
    K = r * np.eye(n) + sys.A
    Ki = np.linalg.inv(K)
    A2 = Ki @ (sys.A - r * np.eye(n))
    B2 = Ki @ sys.B
    C2 = 2.0 * r * (sys.C @ Ki)
    D2 = sys.D - sys.C @ B2
    return replace(sys, A=A2, B=B2, C=C2, D=D2)


#: Exponents ``t`` of the low band radius ``|l1|^(1 - t) |l2|^t`` :func:`prove_low_band` may try,
#: and how many radii at most.
RADIUS_EXPONENTS = (0.2, 0.3, 0.5, 0.7)
RADIUS_TRIES = 3


def low_band_radius(A: np.ndarray, gap: float = 4.0, exponent: float = 0.5) -> float | None:
    """``r`` between the smallest and the next eigenvalue magnitude of ``A`` (geometric mean).

    ``exponent`` ``t``: ``r = |l1|^(1 - t) |l2|^t`` (0.5: the geometric mean).

    None unless the smallest is real and the next is at least ``gap`` times farther out (then a
    whole-axis sweep is the better test), or when an eigenvalue's verified disc
    (:func:`~.realmu.eigenvalue_balls`, Arb) meets the circle: the count of test C is proved.
    """
    bounds = eigenvalue_balls(A)
    if bounds is None or bounds[0].size < 2:
        return None
    ev, err = bounds
    order = np.argsort(np.abs(ev))
    l1, l2 = ev[order[0]], ev[order[1]]
    if abs(l1.imag) > 1e-12 * max(1.0, abs(l1)) or abs(l2) < gap * abs(l1) or abs(l1) == 0.0:
        return None
    r = abs(l1) ** (1.0 - exponent) * abs(l2) ** exponent
    inside = np.abs(ev) + err < r
    outside = np.abs(ev) - err > r
    if not np.all(inside | outside) or int(inside.sum()) != 1:
        return None
    return r


@dataclass(frozen=True)
class ZeroFrequency:
    """Outcome of :func:`zero_frequency`.

    Attributes
    ----------
    proved : bool
    reason : str
    fixed : tuple of str
        The coordinates whose vertices were enumerated.
    excess : float
        Largest eigenvalue of the D-G matrix of the test that failed (``inf`` on a solver or
        nominal failure, ``-inf`` when proved): how far the cell is from a proof.
    """

    proved: bool
    reason: str
    fixed: tuple[str, ...]
    excess: float


def zero_frequency(sys: LFTData, beta: float = 1.0, *, reference: LFTData | None = None,
                   vertices_only: bool = False) -> ZeroFrequency:
    """Test D of the module docstring: no real member of the LFT set is singular.

    The plain D-G test at ``w = 0`` first; if it fails, the rank-one coordinates (at most
    :data:`MAX_VERTEX_COORDINATES`, those of the largest ``|M0[:, i]| |M0[i, :]|`` at ``w = 0``,
    above :data:`INFLUENCE_FLOOR` of the largest) are fixed at each vertex of their box.

    ``reference``: the LFT whose members ``sys`` stands for at ``w = 0`` (``sys`` with columns
    that no member's determinant depends on zeroed: :func:`~.cell_lft.dc_columns`); each
    vertex's nominal Hurwitz test is made on it (the two have the same determinant there).
    ``vertices_only`` skips the plain test (for testing the vertex route on its own).
    """
    M0 = frequency_response(sys, 0.0)
    sc = None if vertices_only else dg_scaling(M0, sys.blocks, beta, full=sys.full, crep=sys.crep)
    if sc is not None and sc[2] < -_margin(sys, M0, sc, beta):
        return ZeroFrequency(True, "", (), -math.inf)
    ones = [i for i, b in enumerate(sys.blocks) if len(b) == 1]
    if not ones:
        return ZeroFrequency(False, "no D-G scaling at w = 0 and no rank-one coordinate to fix", (),
                             math.inf if sc is None else sc[2])
    # the coordinates of largest influence at w = 0: |column of M0| x |row of M0| at the channel
    infl = {i: float(np.linalg.norm(M0[:, sys.blocks[i][0]]) * np.linalg.norm(M0[sys.blocks[i][0], :]))
            for i in ones}
    top = max(infl.values())
    # a coordinate of negligible influence at w = 0 (the slosh damping acts on a velocity, the gain
    # through the washout's zero) stays a real block: its vertices would only multiply the solves
    vs = [i for i in sorted(ones, key=lambda i: -infl[i]) if infl[i] > INFLUENCE_FLOOR * top][:MAX_VERTEX_COORDINATES]
    k = len(sys.blocks)
    fixed = tuple(sys.names[i] for i in vs)
    for signs in itertools.product((-1.0, 1.0), repeat=len(vs)):
        centre = np.zeros(k)
        half = np.ones(k)
        for i, s in zip(vs, signs, strict=True):
            centre[i], half[i] = s, 0.0
        sub = _drop(sys.recentred(centre, half), vs)
        if not hurwitz_certificate(np.asarray(_vertex_nominal(reference or sys, sys, vs, signs), dtype=float)):
            return ZeroFrequency(False, f"a vertex's nominal is not proved stable ({_vertex_text(sys, vs, signs)})",
                                 fixed, math.inf)
        if sub.q == 0:
            continue
        Mv = frequency_response(sub, 0.0)
        sv = dg_scaling(Mv, sub.blocks, beta, full=sub.full, crep=sub.crep)
        if sv is None or sv[2] >= -_margin(sub, Mv, sv, beta):
            lam = "solver failure" if sv is None else f"max eig {sv[2]:.3g}"
            return ZeroFrequency(False, f"no D-G scaling at w = 0 at the vertex {_vertex_text(sys, vs, signs)} ({lam})",
                                 fixed, math.inf if sv is None else sv[2])
    return ZeroFrequency(True, "", fixed, -math.inf)


def _margin(sys: LFTData, M: np.ndarray, sc: tuple[np.ndarray, np.ndarray, float], beta: float) -> float:
    """The sweep's rounding margin at ``w = 0`` (:func:`~.realmu.phi_margin` with the solve error of ``M(0)``)."""
    return phi_margin(M, sc[0], sc[1], beta, m_error(sys, 0.0, M))


def _vertex_text(sys: LFTData, vs: list[int], signs: tuple[float, ...]) -> str:
    return ", ".join(f"{sys.names[i]} {'+' if s > 0 else '-'}1" for i, s in zip(vs, signs, strict=True))


def _vertex_nominal(ref: LFTData, sys: LFTData, vs: list[int], signs: tuple[float, ...]) -> np.ndarray:
    """``ref``'s state matrix with ``sys``'s coordinates ``vs`` at ``signs`` (by name), the others at 0."""
    delta = np.zeros(len(ref.blocks))
    for i, sgn in zip(vs, signs, strict=True):
        delta[ref.names.index(sys.names[i])] = sgn
    return ref.state_matrix(delta)


def _drop(sys: LFTData, fixed: list[int]) -> LFTData:
    """The LFT without the channels of the fixed coordinates (their values folded into ``A``)."""
    keep_blocks = [i for i in range(len(sys.blocks)) if i not in fixed]
    chans = ([c for i in keep_blocks for c in sys.blocks[i]] + [c for fb in sys.full for c in fb]
             + [c for cb in sys.crep for c in cb])
    pos = {c: j for j, c in enumerate(chans)}
    blocks = tuple(tuple(pos[c] for c in sys.blocks[i]) for i in keep_blocks)
    full = tuple(tuple(pos[c] for c in fb) for fb in sys.full)
    crep = tuple(tuple(pos[c] for c in cb) for cb in sys.crep)
    idx = np.array(chans, dtype=int)
    return LFTData(sys.A, sys.B[:, idx], sys.C[idx], sys.D[np.ix_(idx, idx)], blocks,
                   tuple(sys.names[i] for i in keep_blocks), full, crep)


@dataclass(frozen=True)
class LowBand:
    """Outcome of :func:`prove_low_band`.

    Attributes
    ----------
    proved : bool
    radius : float
        ``r`` [rad/s].
    reason : str
        Why not (empty when proved).
    solves : int
        Frequency-interval solves of the two sweeps.
    fixed : tuple of str
        Coordinates whose vertices the zero-frequency test enumerated.
    failed : str
        The test that failed: ``"C"`` (the nominal), ``"D"`` (no singular real member), ``"A"``
        (the axis above ``r``) or ``"B"`` (the arc); empty when proved.
    frequency : float or None
        Where A or B failed, as a frequency of the LFT itself (B: ``r``, the arc's end, for a
        split rule to look at); None otherwise.
    """

    proved: bool
    radius: float
    reason: str
    solves: int
    fixed: tuple[str, ...] = ()
    failed: str = ""
    frequency: float | None = None


def prove_low_band(sys: LFTData, *, deadline: float | None = None, certify: bool = False,
                   zero: LFTData | None = None, zero_proved: bool = False,
                   zero_cover: Callable[[float], ZeroFrequency] | None = None) -> LowBand | None:
    """Tests A-D of the module docstring on a balanced LFT (None when the slowest mode is not a lone real root).

    ``zero``: the LFT of the zero-frequency test D when it differs from ``sys`` (columns no
    determinant depends on zeroed, :func:`~.cell_lft.dc_columns`).  ``zero_proved``: the caller
    has proved D on a convex set of real members that holds every member it stands for (the
    determinant test of :mod:`.aperiodic` on the cell's enclosure, ``G0 + sum z_i G_i + Delta``
    with ``|Delta| <= R``); the proof's segments then run inside that set.  ``zero_cover``: where
    neither holds, C'' and D'' of the module docstring for the family the caller stands for,
    called with ``r`` once A and B are proved (it may cost many enclosures).
    """
    A0 = np.asarray(sys.A, dtype=float)
    r = low_band_radius(A0)
    if r is None:
        return None
    if not hurwitz_certificate(A0):
        return LowBand(False, r, "the nominal is not proved stable", 0, failed="C")
    if zero_proved:
        zf = ZeroFrequency(True, "D by the determinant test (.aperiodic)", (), -math.inf)
    elif zero_cover is not None:  # the vertex test has not been seen to prove what the cover cannot
        zf = ZeroFrequency(False, "D left to the caller's cover", (), math.inf)
    else:
        zf = zero_frequency(zero, reference=sys) if zero is not None else zero_frequency(sys)
    if not zf.proved and zero_cover is None:
        return LowBand(False, r, zf.reason, 0, zf.fixed, "D")
    # the radius: the geometric mean first; A failing just above r (the slow root's pole still
    # dominates M there) moves r out, B failing at s = -r (a real member's root on the arc) moves it
    # in, along the exponent of |l1|^(1 - t) |l2|^t (RADIUS_EXPONENTS); any r proves the same
    solves = 0
    why, failed, where = "", "", None
    tried: set[float] = set()
    t = 0.5
    for _ in range(RADIUS_TRIES):
        tried.add(t)
        rt = r if t == 0.5 else low_band_radius(A0, exponent=t)  # 0.5: the radius computed above
        if rt is None:
            break
        r = rt
        a = prove_mu_below(sys, 1.0, deadline=deadline, certify=certify, w_min=r)
        solves += a.solves
        if not a.proved:
            why, failed, where = f"axis above r = {r:.3g} rad/s: {a.reason}", "A", a.failed_at
            out = [x for x in RADIUS_EXPONENTS if x > t and x not in tried]
            if a.failed_at is not None and a.failed_at < 1.5 * r and out:
                t = min(out)
                continue
            break
        arc = cayley(sys, r).balanced()
        b = prove_mu_below(arc, 1.0, deadline=deadline, certify=certify, w_min=1.0)
        solves += b.solves
        if not b.proved:
            why, failed, where = f"arc |s| = {r:.3g}: {b.reason}", "B", r
            inward = [x for x in RADIUS_EXPONENTS if x < t and x not in tried]
            if b.failed_at is not None and math.isinf(b.failed_at) and inward:
                t = max(inward)
                continue
            break
        why, failed = "", ""
        break
    if failed:
        return LowBand(False, r, why, solves, failed=failed, frequency=where)
    if not zf.proved:
        assert zero_cover is not None
        zf = zero_cover(r)
        if not zf.proved:
            return LowBand(False, r, zf.reason, solves, zf.fixed, "D")
    return LowBand(True, r, "", solves, zf.fixed)
