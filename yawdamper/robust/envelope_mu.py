"""Robust stability of a design's declared uncertainty over the *whole* fill x dihedral envelope.

Method (issue 20, items 4 and 5)
--------------------------------
The certificate maps' interval enclosure (:mod:`.enclosure`, Moore, Kearfott & Cloud 2009 sec.
6.4, the mean value form) gives, on a cell of the envelope x declared box, every closed-loop state
matrix of the cell as a member of

    ``G(z, Delta) = G0 + sum_i z_i G_i + Delta``,  ``z in [-1, 1]^k``,  ``|Delta| <= R`` entrywise,

with coordinates ``sqrt(fill)``, dihedral, the scheduled gain over the cell and the declared
parameters (the non-affine slosh frequency and mass factors included: their curvature is in
``R``), by the sequential mean value form (:data:`SEQUENTIAL`: each interaction counted once;
on the scheduled design it halves ``R`` and proves ``k = 0.25`` over the whole envelope in 37
cells and 21.5 s against 98 cells and 45.5 s with the plain form).  This set is turned into a
linear fractional representation and its stability is decided by the mixed-mu upper bound of
:mod:`.realmu`:

1. **Real channels.** Each slope is factorized by an SVD, ``G_i = L_i R_i`` with rank ``r_i``
   (singular values below ``1e-10`` of the largest dropped); the factorization's residual
   ``E_i = G_i - L_i R_i`` is bounded entrywise with the rounding of its own computation
   (``|fl(E_i)| (1 + 2u) + 2 (r_i + 2) u (|L_i| |R_i| + |G_i|)``, Higham 2002 sec. 3.5) and,
   since ``|z_i| <= 1``, added to ``R``.  ``z_i`` becomes a real scalar repeated ``r_i`` times.
1b. **The pencil pair** (:data:`DESCRIPTOR`, the element-coordinate pieces of a design's family).
   There the pencil ``(E, A)`` is affine in the element quantities, but its state matrix
   ``E^-1 A`` is not: the mean value form of ``E^-1 A`` puts the elimination of ``E`` into ``R``
   (norm 0.71 on a sloshing cell of fill 0.5..1 at ``k = 1``).  Such a piece is enclosed as the
   pair ``[Et; At]`` instead (:class:`~.family.DescriptorFn`: the unit rows eliminated, the rest
   premultiplied by the centre's float ``E_dd^-1``), whose remainder is the dihedral's curvature
   alone (0.0014 on that cell), and :func:`descriptor_lft` builds the LFT of ``Et xdot = At x``
   without the division (the feedback carries it; exact binary data, well posed where every
   ``Et`` of the set is invertible).  There the mu bound at the slosh frequency fell from 1.4 to
   0.88.  The low band then takes its tests C and D on the family itself (the determinant cover:
   the pencil's LFT set holds the family, not the state enclosure's set).
2. **The remainder block.** Any ``Delta`` with ``|Delta| <= R`` is ``diag(a) Theta diag(b)`` with
   ``a_i = sqrt(row sum_i R)``, ``b_j = sqrt(column sum_j R)`` restricted to the rows and columns
   where ``R`` is not zero, and ``|Theta| <= W``, ``W_ij = R_ij / (a_i b_j)``.  By the Schur test
   (Schur 1911; Horn & Johnson, *Topics in Matrix Analysis*, 1991, sec. 5.6, for ``W >= 0``,
   ``W q <= alpha p``, ``W' p <= beta q`` gives ``||W||_2 <= sqrt(alpha beta)``) with ``p = a``,
   ``q = b``, and since ``||Theta||_2 <= || |Theta| ||_2 <= ||W||_2``, ``||Theta||_2 <= rho`` with
   ``rho`` the smaller of that bound and :func:`~.enclosure.norm2_bound` of ``W``.  ``Theta /
   rho`` is one complex full block (padded square; a real matrix is a special complex one), its
   channels scaled by ``sqrt(rho)``.
3. **The mu test.** With the mixed structure (real repeated scalars with D-G scalings, the full
   block with ``D = d I``, ``G = 0``: Fan, Tits & Doyle, IEEE TAC 36(1), 1991; Young, Newlin &
   Doyle, CDC 1991) :func:`~.realmu.prove_mu_below` proves ``mu(M(jw)) < 1`` on the whole
   frequency axis by intervals of fixed scalings (Ferreres & Biannic 1998, no gridding; with
   :data:`CERTIFY`, each interval with a generalized KYP certificate re-checked with
   rounding-error bounds, :mod:`.kyp`).  With the LFT's nominal state matrix proved Hurwitz
   (:func:`~.kyp.hurwitz_certificate`: a re-checked Lyapunov matrix or the exact Routh test) and
   the LFT well posed (no feedthrough), no eigenvalue of any member can reach the imaginary axis
   along the connected set from the nominal: every matrix of the cell is stable.  When the sweep
   fails at ``w = 0`` and the cell's slowest mode is a lone real root (the spiral), the low-band
   proof of :mod:`.lowband` is tried instead: the sweep above a radius ``r``, the same sweep on
   the half circle ``|s| = r`` in the left half-plane (a Cayley transform), one eigenvalue inside
   it at the nominal, and no singular real member (the D-G test at ``w = 0`` with the kinematic
   columns taken out, then at the vertices of the rank-one coordinates).  A cell whose low band
   stops at that test is split by the determinant test's rule (:func:`_aperiodic_split`).
4. **Structures.** Each state structure that can occur in a cell (a tank sloshing, or held by
   gravity; :meth:`~.family.ClosedLoopFamily.candidate_structures`) is proved on the whole cell.
   A cell touching an empty tank is enclosed in the fill-scaled slosh coordinates of the maps,
   ``K0 = S^-1 H S^-1`` with ``H`` similar to the state matrix and ``S = diag(I, fill^(1/4) I)``
   on the fuel states: a congruence, not a similarity, so its eigenvalues are not the closed
   loop's and the mu route does not apply.  Such a piece is first put to the sweep of
   :func:`~.cell_lft.fuel_frequency_lft` (:data:`FUEL_FREQUENCY`): the fuel rows of ``sI - X``
   divided by ``sqrt(fill)`` leave the fuel's own frequency ``sigma = s / sqrt(fill)``, which the
   bilinear map turns into complex scalars ``|z| <= 1`` (the right half-plane), so one sweep over
   the body's frequency proves every fill of the cell above 0 at once: the fuel roots that crowd
   ``s = 0`` with the fill never come near the test.  A shallow cell not touching fill 0 whose
   sweep fails at ``w = 0`` (the fuel roots near ``s = 0`` with the spiral, fill at most
   :data:`FUEL_FREQUENCY_FILL`) is tried in this form too.  Failing that, a piece at an empty tank
   is proved as the maps prove it, by a block-diagonal Lyapunov matrix (:func:`_cell_proved`);
   before 2026-12-25 the mu sweep was run on ``K0`` itself, which proved nothing about the closed
   loop there.  The determinant test
   takes the fill-scaled form wherever the fuel sloshes: ``det K0 = det H / det(S)^2`` has the
   sign of ``det H``.  The envelope is first split at the outermost fixity boundaries
   (:func:`~.bnb.initial_cells`), as the maps are.
5. **Branch and bound** (Roos & Biannic 2010, ONERA SMAC).  A cell not proved gets a witness
   search on the plain-float closed loop (:meth:`~.family.ClosedLoopFamily.point`, the one
   assembly: the sample grid of the maps, then a bounded local search); an unstable point is a
   witness (refuted).  Otherwise the cell is split along the axis whose enclosure share dominates
   (:func:`~.bnb.split_axis`), down to ``max_depth``; a cell at the limit with neither proof nor
   witness is inconclusive, never a pass.
6. **Margin.** :mod:`.envelope_margin` scales the declared ranges about nominal by ``k`` and
   brackets the factor: every lower bound is a proof of this module over the whole envelope,
   every upper bound a witness of its searches.

What is proved and what is not: the nominal of every cell's LFT is proved Hurwitz by a re-checked
certificate (:func:`~.kyp.hurwitz_certificate`); the enclosure is interval arithmetic with its
coordinates rounded outward; the LFT is built from it with the factorization residual bounded as
above; the balancing similarity is by powers of two (exact).  The frequency intervals of
:func:`~.realmu.prove_mu_below` rest on its stated limits (``Phi(w0)`` in floating point with
rounding margins; the Hamiltonian's eigenvalues are a verified Arb enclosure): the certify mode
(:data:`CERTIFY`), which would make them re-checked GKYP certificates, proves no cell of the 747
loop yet.  Nothing is sampled in a proof.
"""

from __future__ import annotations

import math
import time
from collections.abc import Sequence
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from dataclasses import dataclass, field
from typing import Literal

import numpy as np

from ..parallel import executor_workers
from ..threads import one_blas_thread
from .aperiodic import Nonsingular, vertex_nonsingular
from .bnb import (
    MAX_VERTEX_COORDINATES,
    MapContext,
    envelope_boundaries,
    initial_cells,
    local_witness_search,
    split_axis,
    witness_search,
)
from .box import ParameterBox
from .cell_lft import CellLFT, cell_lft, dc_columns, descriptor_lft, fuel_frequency_lft
from .enclosure import MatrixEnclosure, enclose
from .family import CellPiece, ClosedLoopFamily, CustomFamily, DescriptorFn, Structure, _StructureFn
from .kyp import hurwitz_certificate
from .lmi import decay_certificate
from .lowband import ZeroFrequency, prove_low_band
from .realmu import SWEEP_FTOL, LFTData, dg_scaling, eigenvalue_balls, frequency_response, phi, prove_mu_below

#: Whether every frequency interval must carry a re-checked GKYP certificate (:mod:`.kyp`).  Off:
#: on the 747 cells the certify mode proves no cell (its GKYP LMIs fail near w = 0, as on the
#: stiff two-cart peer), so the intervals rest on ``Phi(w0)`` in floating point with rounding margins.
CERTIFY = False
#: The default of :func:`prove_envelope`'s ``sequential``: the cells enclosed by the sequential mean
#: value form (:func:`~.enclosure.enclose`).
SEQUENTIAL = True
#: Element-coordinate pieces enclosed as the pencil pair and put to :func:`descriptor_lft` (off:
#: the state matrix and :func:`cell_lft`, the benchmark's baseline).
DESCRIPTOR = True

#: Pieces near an empty tank first put to the sweep of :func:`~.cell_lft.fuel_frequency_lft` (the fuel's
#: frequency as an uncertainty), then to the block-diagonal Lyapunov matrix (off: the Lyapunov matrix alone,
#: the benchmark's baseline).
FUEL_FREQUENCY = True

__all__ = ["CERTIFY", "SEQUENTIAL", "CellLFT", "cell_lft", "dc_columns", "descriptor_lft", "EnvelopeCell",
           "EnvelopeProof", "prove_envelope", "Test", "crossed", "rightmost"]

#: Lyapunov matrices per structure, passed from a cell to its children.
Hints = dict[Structure, np.ndarray]


# ---------------------------------------------------------------------------------- branch and bound
Status = Literal["certified", "violated", "inconclusive"]
#: What :func:`prove_envelope` proves: stability, or ``det(-A) > 0`` (:mod:`.aperiodic`).
Test = Literal["stability", "aperiodic"]


@dataclass(frozen=True)
class EnvelopeCell:
    """One decided cell of :func:`prove_envelope`.

    Attributes
    ----------
    lower, upper : tuple of float
        The cell (parameter units, radians).
    status : {"certified", "violated", "inconclusive"}
    depth : int
    witness : dict or None
        Parameter values of an unstable point (``violated``).
    eigenvalue : complex or None
        Its rightmost eigenvalue.
    note : str
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    status: Status
    depth: int
    witness: dict[str, float] | None = None
    eigenvalue: complex | None = None
    note: str = ""


@dataclass(frozen=True)
class EnvelopeProof:
    """Outcome of :func:`prove_envelope` on one box.

    Attributes
    ----------
    status : {"certified", "violated", "inconclusive"}
        ``certified``: every cell proved (every member of the box stable); ``violated``: a witness.
    cells : tuple of EnvelopeCell
    names : tuple of str
        The box's parameters.
    elapsed : float
    solves : int
        Frequency-interval solves of the mu sweeps.
    """

    status: Status
    cells: tuple[EnvelopeCell, ...]
    names: tuple[str, ...]
    elapsed: float
    solves: int

    @property
    def witness(self) -> EnvelopeCell | None:
        """The violated cell with the rightmost witness eigenvalue, if any."""
        bad = [c for c in self.cells if c.status == "violated" and c.eigenvalue is not None]
        return max(bad, key=lambda c: c.eigenvalue.real) if bad else None  # type: ignore[union-attr]


@dataclass(frozen=True)
class _Outcome:
    """What :func:`_cell_proved` found: proved, or why not, with what the split rule needs."""

    proved: bool
    why: str = ""
    solves: int = 0
    enc: MatrixEnclosure | None = None
    piece: CellPiece | None = None
    #: the determinant test that failed when the low band stopped at its test D
    det: tuple[Nonsingular, CellLFT] | None = None
    #: Lyapunov matrices of the fill-scaled pieces (candidates for the children)
    hints: Hints = field(default_factory=dict)
    #: the LFT whose whole-axis sweep failed at ``w > 0`` and the frequency where it stopped
    where: tuple[LFTData, float] | None = None


def _cell_proved(family: ClosedLoopFamily | CustomFamily, box: ParameterBox, deadline: float,
                 certify: bool = CERTIFY, low_band: bool = True, sequential: bool = SEQUENTIAL,
                 hints: Hints | None = None, refute: bool = False, root: ParameterBox | None = None) -> _Outcome:
    """Every structure of the cell proved?

    The mu route needs matrices *similar* to the closed loop's.  The fill-scaled form of a cell
    touching an empty tank is not: it is ``K0 = S^-1 H S^-1`` with ``H`` similar to the state
    matrix and ``S = diag(I, fill^(1/4) I)`` (:mod:`.bnb`), a congruence, whose eigenvalues
    differ (``tests/test_envelope_mu.py``).  Such a piece is first put to the sweep of
    :func:`~.cell_lft.fuel_frequency_lft` (the fuel's frequency as complex scalars, every fill
    above 0 at once; :func:`_fuel_frequency_proved`), else proved as the maps prove it: a
    block-diagonal Lyapunov matrix ``P`` commuting with ``S`` and ``He(P K0) < 0`` on every
    member (:func:`~.lmi.decay_certificate`, re-checked at the vertices, the coordinates beyond
    :data:`~.bnb.MAX_VERTEX_COORDINATES` folded into the remainder), so ``He(P H) = S He(P K0) S
    < 0`` at each constant point with fill > 0.  ``hints``: the parent's matrices, tried first
    (re-checked at every vertex like any candidate: 0.45 s of SDP saved per cell where one holds).
    ``refute``: skip that SDP where a member of the enclosure is unstable (above the depth limit).
    """
    pieces = (family.pieces(box, small_fill=True, element_coordinates=True) if isinstance(family, ClosedLoopFamily)
              else family.pieces(box, small_fill=True))
    if not pieces:
        return _Outcome(False, "no closed-loop structure for the cell")
    solves = 0
    found: Hints = {}
    for piece in pieces:
        pencil = DESCRIPTOR and piece.note == "element" and isinstance(piece.fn, _StructureFn)
        if pencil:  # the pencil pair, without the elimination of E (descriptor_lft)
            assert isinstance(piece.fn, _StructureFn)
            centre = {**{k: float(v) for k, v in piece.fixed.items()}, **{c.name: c.centre for c in piece.coords}}
            enc = enclose(DescriptorFn(piece.fn, centre), piece.coords, piece.fixed, scales=piece.scales,
                          sequential=sequential)
        else:
            enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=sequential)
        if not math.isfinite(enc.eps):
            return _Outcome(False, "the enclosure is unbounded", solves, enc, piece, hints=found)
        at: tuple[LFTData, float] | None = None
        if piece.blocks is not None and FUEL_FREQUENCY:  # the two time scales near an empty tank
            ok, ns, at = _fuel_frequency_proved(enc, piece, deadline, certify)
            solves += ns
            if ok:
                continue
        if piece.blocks is not None:  # the congruent fill-scaled form near an empty tank (docstring)
            h = (hints or {}).get(piece.structure)
            # refute: a member of the enclosure with Re >= 0 means no P exists, so the SDP (0.45 s)
            # is skipped and the cell split (lmi.decay_refutation; it never certifies)
            cert = decay_certificate(enc.folded(MAX_VERTEX_COORDINATES), 0.0, blocks=piece.blocks,
                                     hints=() if h is None else (h,), refute=refute)
            solves += 1
            if cert.P is not None:
                found[piece.structure] = cert.P
            if not cert.certified:
                return _Outcome(False, f"near the empty tank: no block-diagonal Lyapunov certificate ({cert.status})"
                                + ("" if at is None else f" and the fuel-frequency sweep stopped at w = {at[1]:.3g}"),
                                solves, enc, piece, hints=found, where=at)
            continue
        try:
            cl = descriptor_lft(enc) if pencil else cell_lft(enc)
            # the nominal of the cell's LFT (its state matrix as stored) proved Hurwitz: a re-checked
            # Lyapunov matrix or the exact Routh test (kyp.hurwitz_certificate), no tolerance
            if not hurwitz_certificate(np.asarray(cl.lft.A, dtype=float)):
                return _Outcome(False, "the cell centre's matrix is not proved stable", solves, enc, piece)
            if cl.lft.q == 0:
                continue
            # certify=True: every frequency interval carries a re-checked generalized KYP certificate
            bal = cl.lft.balanced()
            sw = prove_mu_below(bal, 1.0, deadline=deadline, certify=certify)
            solves += sw.solves
            if (not sw.proved and sw.failed_at == 0.0 and FUEL_FREQUENCY and piece.note == "element"
                    and isinstance(family, ClosedLoopFamily)
                    and box.value("fill", family.nominal("fill"))[1] <= FUEL_FREQUENCY_FILL):
                # a shallow tank whose fuel roots crowd s = 0 with the spiral: its fill-scaled form
                fs = family.pieces(box, small_fill=True, fill_scaled=True, structures=(piece.structure,))
                if fs and fs[0].blocks is not None:
                    fenc = enclose(fs[0].fn, fs[0].coords, fs[0].fixed, scales=fs[0].scales, sequential=sequential)
                    ok, ns, _ = _fuel_frequency_proved(fenc, fs[0], deadline, certify)
                    solves += ns
                    if ok:
                        continue
            if low_band and not sw.proved and sw.failed_at == 0.0:
                # the slow real root (the spiral) near s = 0: the low-band proof (.lowband)
                cover = (_CoverTask(family, box, root or box, piece.structure, deadline, sequential)
                         if isinstance(family, ClosedLoopFamily) else None)
                if pencil:
                    # the pencil's LFT set holds the family, not the state enclosure's set: D and C
                    # on the family itself (C'' and D'' of .lowband, the determinant cover)
                    zero, det, zcl = None, None, None
                    lb = prove_low_band(bal, deadline=deadline, certify=certify, zero_cover=cover)
                else:
                    dc = dc_columns(enc)
                    zcl = cell_lft(enc, dc) if dc else cl
                    zero = zcl.lft.balanced() if dc else None
                    # test D by the determinant test first (.aperiodic): on the enclosure's own set
                    # (G0 + sum z_i G_i + Delta, |Delta| <= R; the dc-masked one has the same
                    # determinants), a convex subset of the LFT's real members that holds the cell, so
                    # the low band's segment argument runs inside it
                    det = _det_positive(zcl)
                    lb = prove_low_band(bal, deadline=deadline, certify=certify, zero=zero, zero_proved=det.proved,
                                        zero_cover=cover)
                if lb is not None:
                    solves += lb.solves
                    if lb.proved:
                        continue
                    at = (bal, lb.frequency) if lb.frequency is not None and math.isfinite(lb.frequency) else None
                    if lb.failed == "D" and det is None:  # the split rule of the determinant test
                        senc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales,
                                       sequential=sequential)
                        zcl = cell_lft(senc, dc_columns(senc))
                        det = _det_positive(zcl)
                        enc = senc
                    return _Outcome(False, f"w = 0: {sw.reason}; low band: {lb.reason}", solves, enc, piece,
                                    (det, zcl) if lb.failed == "D" and det is not None and zcl is not None else None,
                                    where=at)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError) as exc:
            return _Outcome(False, f"numerical failure: {exc}", solves, enc, piece)
        if not sw.proved:
            return _Outcome(False, sw.reason, solves, enc, piece,
                            where=None if sw.failed_at is None else (bal, sw.failed_at))
    return _Outcome(True, "", solves)


#: The highest fill of a cell whose sloshing piece, failing the sweep at ``w = 0``, is also tried in its
#: fill-scaled form by :func:`_fuel_frequency_proved` (its fuel roots are then near ``s = 0``).
FUEL_FREQUENCY_FILL = 0.125


def _fuel_frequency_proved(enc: MatrixEnclosure, piece: CellPiece, deadline: float, certify: bool
                           ) -> tuple[bool, int, tuple[LFTData, float] | None]:
    """The sweep of :func:`~.cell_lft.fuel_frequency_lft` on a fill-scaled piece: proved, solves, where it stopped.

    Proved means every closed loop of the cell with a positive fill is stable (the function's
    docstring); the nominal of the LFT must be proved Hurwitz first (:func:`~.kyp.hurwitz_certificate`).
    """
    assert piece.blocks is not None
    if not math.isfinite(enc.eps):
        return False, 0, None
    try:
        ff = fuel_frequency_lft(cell_lft(enc), piece.blocks)
        if not hurwitz_certificate(np.asarray(ff.A, dtype=float)):
            return False, 0, None
        bal = ff.balanced()
        sw = prove_mu_below(bal, 1.0, deadline=deadline, certify=certify)
    except (np.linalg.LinAlgError, ValueError, ZeroDivisionError):
        return False, 0, None
    return sw.proved, sw.solves, None if sw.proved or sw.failed_at is None else (bal, sw.failed_at)


#: Sub-cells the determinant cover (:class:`_CoverTask`) may enclose per cell, and its depth.
COVER_CELLS = 64
COVER_DEPTH = 12


@dataclass(frozen=True)
class _CoverTask:
    """Tests C'' and D'' of :mod:`.lowband` on one piece of a cell: its family's centre and determinant.

    The cell's own enclosure (its LFT set ``L``) failed the determinant test, or its coordinates
    are a superset of the cell's image (the element coordinates of
    :meth:`~.family.ClosedLoopFamily.pieces`) whose corners need not be nonsingular.  What the low
    band needs is less: a path of real members of ``L`` from a start that satisfies C to every
    member of the cell, with no singular matrix on it.  The path here is the family itself along
    a segment of the *cell* (the parameter box): ``p -> X_s(p)``, the piece's structure ``s``
    extended over the cell, each ``X_s(p)`` in ``L``.

    - **C''**: the exact ``X_s(p_c)`` at the cell's centre, enclosed by interval arithmetic in
      the box's own coordinates, is Hurwitz with at most one eigenvalue in ``|s| < r`` (Arb discs
      of the whole interval matrix, none meeting the circle or the axis).
    - **D''**: ``det(-X_s(p)) > 0`` on the cell: the cell is split, each part enclosed in the
      fill-scaled form (a congruence, which keeps the sign of the determinant; the box's own
      form where the cell touches an empty tank) and put to :func:`_det_positive`, until every
      part passes.  Parts split by :func:`_aperiodic_split`, as the determinant proof's cells.

    Unlike a split of the cell, the sweeps A and B are not repeated on the parts: on the
    scheduled design at ``k = 1`` the spiral's margin asks for small parts near one vertex of
    the derivative box while the rest of the proof holds on large cells.  Gives up (never a
    pass) after :data:`COVER_CELLS` parts, :data:`COVER_DEPTH` halvings or at the deadline.
    """

    family: ClosedLoopFamily
    cell: ParameterBox
    root: ParameterBox
    structure: Structure
    deadline: float
    sequential: bool

    def __call__(self, r: float) -> ZeroFrequency:
        fam, cell = self.family, self.cell
        # C'': the centre member, enclosed at the centre point of the cell
        c = tuple(float(v) for v in cell.point(np.zeros(len(cell.names))))
        pt = ParameterBox(cell.names, c, c)
        pc = fam.pieces(pt, structures=(self.structure,), element_coordinates=False)[0]
        e0 = enclose(pc.fn, pc.coords, pc.fixed, scales=pc.scales)
        # every member of the point's enclosure (a coordinate left by the outward rounding of sqrt(fill)
        # has a tiny width), all coordinates folded into the remainder: G0 +- R
        balls = eigenvalue_balls(e0.G0, radius=e0.folded(0).remainder, tol=1e-3)
        if balls is None:
            return ZeroFrequency(False, "C'': the centre's eigenvalues are not resolved", (), math.inf)
        ev, err = balls
        inside, outside = np.abs(ev) + err < r, np.abs(ev) - err > r
        if not (np.all(ev.real + err < 0.0) and np.all(inside | outside) and int(inside.sum()) <= 1):
            return ZeroFrequency(False, "C'': the centre member is not proved Hurwitz with at most one "
                                 f"eigenvalue in |s| < {r:.3g}", (), math.inf)
        # D'': the cell's family nonsingular
        lo_fill = cell.value("fill", fam.nominal("fill"))[0]
        stack: list[tuple[ParameterBox, int]] = [(cell, 0)]
        parts = 0
        while stack:
            sub, depth = stack.pop()
            if time.monotonic() > self.deadline:
                return ZeroFrequency(False, "D'' (determinant cover): out of time", (), math.inf)
            pcs = fam.pieces(sub, small_fill=True, fill_scaled=lo_fill > 0.0, structures=(self.structure,),
                             element_coordinates=False)
            piece = pcs[0]
            enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=self.sequential)
            parts += 1
            if not math.isfinite(enc.eps):
                return ZeroFrequency(False, "D'' (determinant cover): an enclosure is unbounded", (), math.inf)
            cl = cell_lft(enc, dc_columns(enc))
            ns = _det_positive(cl)
            if ns.proved:
                continue
            if depth >= COVER_DEPTH or parts >= COVER_CELLS:
                return ZeroFrequency(False, f"D'' (determinant cover, {parts} parts, depth {depth}): {ns.reason}",
                                     (), ns.excess)
            axis = _aperiodic_split(sub, self.root, enc, piece, ns, cl)
            stack.extend((h, depth + 1) for h in sub.split(axis))
        return ZeroFrequency(True, f"D'' by the determinant cover ({parts} parts)", (), -math.inf)


@dataclass(frozen=True)
class _Decision:
    """What :func:`_decide` found on one cell: a final cell, or the axis to split it along."""

    cell: EnvelopeCell | None
    split: int | None
    solves: int
    hints: Hints = field(default_factory=dict)


def _decide(ctx: MapContext, cell: ParameterBox, depth: int, time_left: float, low_band: bool,
            sequential: bool, test: Test = "stability", hints: Hints | None = None) -> _Decision:
    """One cell of :func:`prove_envelope`: proof, witness search, split or give up (picklable, for a worker).

    ``time_left`` is relative (seconds from now), so that a worker of another process (or
    machine) keeps the caller's budget.
    """
    deadline = time.monotonic() + time_left
    box = ctx.root
    family = ctx.family
    if time_left <= 0.0:
        return _Decision(EnvelopeCell(cell.lower, cell.upper, "inconclusive", depth, note="out of time"), None, 0)
    if test == "aperiodic":
        return _decide_aperiodic(ctx, cell, depth, sequential)
    # the proof first: a proved cell has no unstable member, so its sample grid need not be
    # searched (the grid took a sixth of the time on the scheduled design)
    out = _cell_proved(family, cell, deadline, low_band=low_band, sequential=sequential, hints=hints,
                       refute=depth < ctx.max_depth, root=box)
    ns, enc, piece = out.solves, out.enc, out.piece
    if out.proved:
        return _Decision(EnvelopeCell(cell.lower, cell.upper, "certified", depth), None, ns)
    v, lam, th, z0 = witness_search(ctx, cell)
    if v > 1e-9:
        return _Decision(EnvelopeCell(cell.lower, cell.upper, "violated", depth, dict(zip(cell.names, th, strict=True)),
                                      lam, "witness on the sample grid"), None, ns)
    if depth < ctx.max_depth and enc is not None and piece is not None and time.monotonic() < deadline:
        # stopped at test D (a singular member not excluded): the determinant test's split rule
        dih = _empty_tank_split(cell, box, piece) if piece.blocks is not None else None
        if out.det is not None:
            axis = _aperiodic_split(cell, box, enc, piece, out.det[0], out.det[1])
        elif dih is not None:
            axis = dih
        elif out.where is not None:
            axis = _mu_split(cell, box, enc, piece, *out.where)
        else:
            axis = split_axis(cell, box, enc, piece)
        return _Decision(None, axis, ns, out.hints)
    lv, llam, lth = local_witness_search(ctx, cell, z0)
    if math.isfinite(lv) and lv > 1e-9:
        wit = dict(zip(cell.names, lth, strict=True))
        return _Decision(EnvelopeCell(cell.lower, cell.upper, "violated", depth, wit, llam,
                                      "witness from the local search"), None, ns)
    return _Decision(EnvelopeCell(cell.lower, cell.upper, "inconclusive", depth, note=out.why), None, ns)


def _decide_aperiodic(ctx: MapContext, cell: ParameterBox, depth: int, sequential: bool) -> _Decision:
    """:func:`_decide` for ``test = "aperiodic"``: ``det(-A) > 0`` proved (:mod:`.aperiodic`), refuted or split."""
    family = ctx.family
    pieces = family.pieces(cell, small_fill=True, fill_scaled=True)
    if not pieces:
        return _Decision(EnvelopeCell(cell.lower, cell.upper, "inconclusive", depth,
                                      note="no closed-loop structure for the cell"), None, 0)
    why, axis = "", None
    for piece in pieces:
        enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales, sequential=sequential)
        if not math.isfinite(enc.eps):
            why = "the enclosure is unbounded"
            break
        try:
            cl = cell_lft(enc, dc_columns(enc))
            ns = _det_positive(cl)
        except (np.linalg.LinAlgError, ValueError, ZeroDivisionError) as exc:
            why = f"numerical failure: {exc}"
            break
        if not ns.proved:
            why, axis = ns.reason, _aperiodic_split(cell, ctx.root, enc, piece, ns, cl)
            break
    else:
        return _Decision(EnvelopeCell(cell.lower, cell.upper, "certified", depth), None, 0)
    # the sample grid at the first and the last depth, the centre between (the grid took a fifth
    # of the time of a proof at k = 0.75 on the scheduled design, where det(-A) > 0 throughout)
    split = depth < ctx.max_depth and axis is not None
    pts = cell.grid(ctx.n_samples) if depth == 0 or not split else np.zeros((1, len(cell.names)))
    for z in pts:
        th = tuple(float(v) for v in cell.point(z))
        bad, lam = crossed(family, cell.names, th, aperiodic=True)
        if bad:
            wit = dict(zip(cell.names, th, strict=True))
            return _Decision(EnvelopeCell(cell.lower, cell.upper, "violated", depth, wit, lam,
                                          "det(-A) <= 0 on the sample grid"), None, 0)
    if split:
        return _Decision(None, axis, 0)
    return _Decision(EnvelopeCell(cell.lower, cell.upper, "inconclusive", depth, note=why), None, 0)


def _det_positive(cl: CellLFT) -> Nonsingular:
    """:func:`~.aperiodic.vertex_nonsingular` on a cell's LFT (its real blocks and entrywise remainder)."""
    return vertex_nonsingular(cl.lft.A, cl.lft.B, cl.lft.C, cl.lft.blocks, cl.lft.names, cl.remainder)


def _aperiodic_split(cell: ParameterBox, root: ParameterBox, enc: MatrixEnclosure, piece: CellPiece,
                     ns: Nonsingular, cl: CellLFT) -> int:
    """Axis to split for the determinant test: the coordinate of largest share at the worst vertex.

    The remainder's share goes to the coordinate of largest remainder share among those the test
    saw (a coordinate the kinematic columns took out, the slosh damping, can shrink nothing).
    Rank-one coordinates are enumerated exactly, so only their remainder shares count.  The
    coordinate's axis is :func:`_weighted_axis`'s.  No candidate axis may shrink below 1/64 of the
    widest (relative to the root).
    """
    seen = set(cl.lft.names)
    best = max(ns.scores, key=ns.scores.__getitem__) if ns.scores else "remainder"
    if best == "remainder":
        best = _largest_share(enc, seen)
    widths = cell.relative_widths(root)
    rel = widths.__getitem__
    cand = sorted({i for c in enc.coordinates if c.name in seen for i in _axes(piece, c.name)})
    ax = _weighted_axis(piece, best, widths)
    if ax is None:
        ax = max(cand, key=rel) if cand else cell.longest_axis(root)
    if cand:
        top = max(cand, key=rel)
        if rel(ax) * 64 < rel(top):
            ax = top
    return ax


#: The dihedral width (relative to the root) below which :func:`_empty_tank_split` leaves the axis choice to
#: the enclosure.
EMPTY_TANK_DIHEDRAL = 0.3


def _empty_tank_split(cell: ParameterBox, root: ParameterBox, piece: CellPiece) -> int | None:
    """The dihedral, for a cell at an empty tank whose Lyapunov route failed, while it is wide.

    Near an empty tank the fuel sloshes only where its tank axis is nearly level (the fixity
    margin of :func:`yawdamper.slosh.fixity_margin`: the travel shrinks with the fill, the
    gravity component along the axis with the dihedral's distance from level), a narrow band of
    dihedral.  A cell wide in dihedral carries the sloshing structure over all of it and fails;
    halving the dihedral leaves most halves with the rigid structure alone (on the scheduled design
    at ``k = 1``, fill 0..1/16 and dihedral -1.18..0.52 deg: proved in 0.2 s where -1.18..5.63 deg
    failed after any split of the others).  A heuristic: which axis is split never affects
    soundness.  None when the dihedral is narrower than :data:`EMPTY_TANK_DIHEDRAL` of the root.
    """
    if "dihedral" not in cell.names:
        return None
    i = cell.names.index("dihedral")
    return i if cell.relative_widths(root)[i] > EMPTY_TANK_DIHEDRAL else None


def _weighted_axis(piece: CellPiece, name: str, widths: Sequence[float]) -> int | None:
    """The box axis through which coordinate ``name`` shrinks most: the largest weight x relative width.

    A coordinate of several axes (a scheduled gain, an element coordinate of
    :meth:`~.family.ClosedLoopFamily.pieces`) is split along the axis of its largest share of
    the coordinate's width (:attr:`~.family.CellPiece.axis_weights`) times that axis' remaining
    relative width; no axis below 1/64 of the widest.  None if it has none.
    """
    w = piece.axis_weights.get(name)
    if w is None:
        return None
    widest = max(widths)
    cand = [i for i, x in enumerate(w) if x != 0.0 and widths[i] * 64 >= widest and widths[i] > 0]
    return max(cand, key=lambda i: abs(w[i]) * widths[i]) if cand else None


def _axes(piece: CellPiece, name: str) -> list[int]:
    """The box axes coordinate ``name`` varies along (:attr:`~.family.CellPiece.axis_weights`)."""
    w = piece.axis_weights.get(name)
    return [] if w is None else [int(i) for i in np.nonzero(np.asarray(w))[0]]


def _largest_share(enc: MatrixEnclosure, among: set[str] | None = None) -> str:
    """The coordinate (of ``among``, default all) with the largest share of the enclosure's remainder."""
    shares = {c.name: float(enc.remainder_parts[j + 1]) for j, c in enumerate(enc.coordinates)
              if among is None or c.name in among}
    return max(shares, key=shares.__getitem__) if shares else ""


def _mu_split(cell: ParameterBox, root: ParameterBox, enc: MatrixEnclosure, piece: CellPiece, lft: LFTData,
              w: float) -> int:
    """Axis to split where a frequency sweep failed: the coordinate whose range matters most there.

    At the failing frequency the D-G scalings are computed once; then each real block's channels
    and the remainder block's are scaled by 1/2 in turn (the coordinate's range halved, in the
    upper LFT) and the D-G test's largest eigenvalue recomputed with those scalings, in their own
    metric (``D^-1/2 Phi D^-1/2``); the block that lowers it most names the axis (the remainder
    block: the coordinate of largest remainder share).  Roos & Biannic's SMAC splits by such a
    sensitivity; a heuristic only (which axis is split never affects soundness).  Falls back to
    :func:`~.bnb.split_axis`.  No axis may shrink below 1/64 of the widest (relative to the root).
    Also where the low band's A or B failed (at that frequency; ``r`` for the arc).

    Measured on the scheduled design at ``k = 1`` (the whole envelope, two workers, with
    :func:`descriptor_lft` and :data:`~.realmu.SWEEP_FTOL`): 97.1 % of the volume certified in
    138 s, against 36.9 % in 300 s when the D-G test was re-solved for the three best blocks and
    their raw largest eigenvalues compared (the rule before 2026-12-25: two solves' eigenvalues
    differ by the scale and conditioning of their ``D`` and are not comparable), and 84.8 % in 300 s
    with the re-solved eigenvalues in their own metrics.
    """
    M = frequency_response(lft, w)
    base = dg_scaling(M, lft.blocks, 1.0, full=lft.full, ftol=SWEEP_FTOL, crep=lft.crep)  # as the sweep's
    if base is None or not math.isfinite(w):
        return split_axis(cell, root, enc, piece)
    Dm, Gm, _ = base
    d = np.sqrt(np.maximum(np.real(np.diag(Dm)), 1e-300))

    def kept(Mx: np.ndarray) -> float:  # the D-G test's largest eigenvalue with this frequency's scalings
        return float(np.linalg.eigvalsh(phi(Mx, Dm, Gm, 1.0) / d[:, None] / d[None, :])[-1])

    top = kept(M)
    gains: dict[str, float] = {}
    for name, chans in [*zip(lft.names, lft.blocks, strict=True), *(("", fb) for fb in lft.full)]:
        s = np.ones(lft.q)
        s[list(chans)] = 0.5
        key = name or _largest_share(enc)  # the remainder: its largest share
        gains[key] = max(gains.get(key, -math.inf), top - kept(s[:, None] * M))
    widths = cell.relative_widths(root)
    for name in sorted(gains, key=lambda n: -gains[n]):
        ax = _weighted_axis(piece, name, widths)
        if ax is not None:
            return ax
    return split_axis(cell, root, enc, piece)


@one_blas_thread
def _decide_task(args: tuple[MapContext, ParameterBox, int, float, bool, bool, Test, Hints]) -> _Decision:
    """:func:`_decide` of one argument tuple (the executor's task)."""
    return _decide(*args)


@one_blas_thread
def prove_envelope(family: ClosedLoopFamily | CustomFamily, box: ParameterBox, *, max_depth: int = 10,
                   time_limit: float = 120.0, initial: Sequence[ParameterBox] | None = None,
                   n_samples: int = 3, low_band: bool = True, executor: Executor | None = None,
                   sequential: bool = SEQUENTIAL, test: Test = "stability") -> EnvelopeProof:
    """Prove every member of ``box`` stable, or refute with a witness (see the module docstring).

    Parameters
    ----------
    family : ClosedLoopFamily or CustomFamily
    box : ParameterBox
        The whole box (envelope and declared parameters).
    max_depth : int
        Split depth limit per cell.
    time_limit : float
        Seconds; cells left when it runs out are inconclusive.
    initial : sequence of ParameterBox, optional
        The first cells (default the box split at the fixity boundaries when ``family`` is a
        design's).
    n_samples : int
        Witness grid points per active axis (:meth:`~.box.ParameterBox.grid`).
    low_band : bool
        Try the low-band proof of :mod:`.lowband` where the whole-axis sweep fails at ``w = 0``
        (default; off: the sweep alone, the benchmark's baseline).
    sequential : bool
        Enclose the cells by the sequential mean value form (default :data:`SEQUENTIAL`; off:
        the plain form, the benchmark's baseline).
    executor : concurrent.futures.Executor, optional
        Cells are decided on it, as many at once as it has workers (:func:`~yawdamper.parallel.executor_workers`),
        taken depth first from the same stack as the serial proof.  Each cell is decided by the
        same function either way; which cells the time limit leaves undecided may differ.
    test : {"stability", "aperiodic"}
        ``"aperiodic"``: prove ``det(-A) > 0`` on every member instead (no real root at ``s =
        0``, :mod:`.aperiodic`); a witness is a sample point with ``det(-A) <= 0``.
    """
    t0 = time.monotonic()
    deadline = t0 + time_limit
    ctx = MapContext(family, box, "stability", 0.0, (0.0, 0.0, 0.0), max_depth, n_samples, True, True)
    if initial is None:
        initial = [box]
        if isinstance(family, ClosedLoopFamily) and "dihedral" in box.names:
            bds = envelope_boundaries(family.plant, family.tanks, box.value("dihedral", 0.0))
            initial = initial_cells(box, bds)
    stack: list[tuple[ParameterBox, int, Hints]] = [(c, 0, {}) for c in reversed(list(initial))]
    done: list[EnvelopeCell] = []
    solves = 0
    status: Status = "certified"

    def take(cell: ParameterBox, depth: int, d: _Decision) -> None:
        nonlocal solves, status
        solves += d.solves
        if d.split is not None:
            a, b = cell.split(d.split)
            stack.extend([(b, depth + 1, d.hints), (a, depth + 1, d.hints)])
            return
        assert d.cell is not None
        done.append(d.cell)
        if d.cell.status == "violated":
            status = "violated"
        elif d.cell.status == "inconclusive" and status == "certified":
            status = "inconclusive"

    if executor is None:
        while stack and status != "violated":
            cell, depth, hints = stack.pop()
            take(cell, depth, _decide(ctx, cell, depth, deadline - time.monotonic(), low_band, sequential, test,
                                      hints))
    else:
        width = max(1, executor_workers(executor))
        running: dict[Future[_Decision], tuple[ParameterBox, int, Hints]] = {}
        while (stack or running) and status != "violated":
            while stack and len(running) < width:
                cell, depth, hints = stack.pop()
                task = (ctx, cell, depth, deadline - time.monotonic(), low_band, sequential, test, hints)
                running[executor.submit(_decide_task, task)] = (cell, depth, hints)
            finished, _ = wait(list(running), return_when=FIRST_COMPLETED)
            for f in finished:
                cell, depth, _h = running.pop(f)
                take(cell, depth, f.result())
        for f, entry in running.items():  # refuted: the others are not waited for
            f.cancel()
            stack.append(entry)
    if status == "violated":
        for c, d, _h in stack:  # not decided: the box is refuted anyway
            done.append(EnvelopeCell(c.lower, c.upper, "inconclusive", d, note="not examined (refuted elsewhere)"))
    return EnvelopeProof(status, tuple(done), box.names, time.monotonic() - t0, solves)


# ---------------------------------------------------------------------------------- point evaluations
def crossed(family: ClosedLoopFamily | CustomFamily, names: Sequence[str], x: Sequence[float] | np.ndarray,
             aperiodic: bool = False) -> tuple[bool, complex]:
    """Whether the closed loop at a point is unstable (``Re > 1e-9``) or, with ``aperiodic``, has
    ``det(-A) <= 0`` (a real root at or beyond ``s = 0``), and the eigenvalue that shows it."""
    if not aperiodic:
        a, lam = rightmost(family, names, x)
        return a > 1e-9, lam
    A, _ = family.point(names, tuple(float(v) for v in x))
    ev = np.linalg.eigvals(A)
    real = ev[np.abs(ev.imag) <= 1e-12 * np.maximum(1.0, np.abs(ev))]
    lam = complex(real[np.argmax(real.real)]) if real.size else complex(ev[np.argmax(ev.real)])
    return bool(np.linalg.slogdet(-A)[0] <= 0), lam


def rightmost(family: ClosedLoopFamily | CustomFamily, names: Sequence[str], x: Sequence[float] | np.ndarray
               ) -> tuple[float, complex]:
    """The largest real part of the closed loop at a point (plain floats, the one assembly) and its eigenvalue."""
    A, _ = family.point(names, tuple(float(v) for v in x))
    ev = np.linalg.eigvals(A)
    i = int(np.argmax(ev.real))
    return float(ev[i].real), complex(ev[i])
