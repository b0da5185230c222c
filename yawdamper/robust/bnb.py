"""Branch and bound over a parameter box: certified, violated and inconclusive cells.

Criteria
--------
``"stability"``
    every closed-loop eigenvalue has ``Re < 0`` (the heading integrator excepted where it is
    decoupled); ``closed_loop_stable`` everywhere.
``"spiral_decay"``
    every eigenvalue has ``Re < sigma = ln 2 / T2_min`` (MIL-F-8785C 3.3.1.3: no aperiodic
    divergence faster than the spiral requirement); ``spiral_T2`` everywhere.
``"dutch_roll"``
    the Dutch roll pair stays in the Level region ``zeta >= zeta_min``, ``zeta omega >=
    zeta_omega_min``, ``omega >= omega_min`` (MIL-F-8785C 3.3.1.1, Table VI).

Each cell is handled in this order:

1. *Witness search.*  The actual closed loop (actual structure, the schedule's gain) on a
   grid of the cell, corners and centre included.  A point that violates the criterion by
   more than its eigenvalues' rounding makes the cell **violated**, with the point as witness.
2. *Certificate.*  For every state structure that can occur in the cell (decided
   rigorously, :meth:`~.family.ClosedLoopFamily.candidate_structures`) the closed-loop pencil
   is enclosed over the whole cell (:func:`~.enclosure.enclose`, interval arithmetic, no
   sampling) and the LMI of :mod:`.lmi` is tried, first as a candidate, then with the solver.
   All structures certified: **certified**.  Above the depth limit the solver is not called
   where a member of the enclosure breaks the decay bound (:func:`~.lmi.decay_refutation`:
   then no certificate exists on the cell and the SDP could only fail); the cell is split.
3. Otherwise the cell is split in two along the axis that contributes most to the
   enclosure (relative to the root box) until ``max_depth``.  At the depth limit a local
   search from the worst sample (:func:`scipy.optimize.minimize`, Nelder-Mead, bounded)
   looks for a violation: found, the cell is **violated** with that witness; else it is
   **inconclusive** and carries the worst value found.

What a certified cell proves
----------------------------
``spiral_decay`` / ``stability``: at every parameter point of the cell (the box's uncertain
parameters included), for every gain the schedule takes on the cell and every structure
the fuel can have there, every eigenvalue of the closed-loop pencil has real part below
``sigma``; the quadratic certificate also holds for parameters varying in time inside the
cell.  Near an empty tank the proof uses the fill-scaled pencil (slosh coordinates divided
by powers of ``sqrt(fill)``) with a block-diagonal Lyapunov matrix: ``He(P K0) - 2 sigma P < 0``
for ``K0 = S^-1 H S^-1`` with ``H`` similar to the state matrix and ``S = diag(I, fill^(1/4) I)``
commuting with ``P``, so ``He(P (H - sigma I)) = S (He(P K0) - 2 sigma P S^-2) S < 0`` for every
fill in ``(0, 1]`` (``P S^-2 >= P`` because ``S <= I``, which needs ``sigma >= 0``; the fill-0
point has no fuel states and is certified as the other structure); this proof holds for
constant parameters.  ``dutch_roll``: exactly one conjugate pair stays inside a small oval
around the cell centre's Dutch roll eigenvalue, and the oval lies inside the Level region,
so the Dutch roll -- followed continuously from the cell centre -- meets the three criteria.
Certificates are sufficient, not necessary, and say nothing outside the linear model.
"""

from __future__ import annotations

import functools
import math
import time
from collections.abc import Sequence
from concurrent.futures import Executor
from dataclasses import dataclass, field
from typing import Any, Literal

import control as ct
import numpy as np
import scipy.optimize

from ..design.requirements import resolve
from ..design.schema import Design, design_requirements
from ..errors import InputError
from ..modes import mode_table
from ..plant import Plant
from ..plotresult import PlotResult, plot_with
from ..progress import Progress
from ..threads import one_blas_thread
from .boundaries import FixityBoundary, fixity_boundaries
from .box import ParameterBox
from .enclosure import MatrixEnclosure, enclose
from .family import CellPiece, ClosedLoopFamily, CustomFamily, DesignLike, Structure
from .lmi import LMICertificate, decay_certificate
from .modal import modal_region_certificate

Criterion = Literal["stability", "spiral_decay", "dutch_roll"]
Status = Literal["certified", "violated", "inconclusive"]
CRITERIA_NAMES = ("stability", "spiral_decay", "dutch_roll")
_CLASS_III_C_L1 = resolve("III", "C", 1)

#: MIL-F-8785C 3.3.1.3 Table VIII, Class III, Level 1: spiral time to double >= 20 s (read from the
#: requirements kernel when this module is imported; :func:`certificate_map` resolves a design's own).
T2_LEVEL1_CLASS_III = _CLASS_III_C_L1.t2_min
#: MIL-F-8785C 3.3.1.1 Table VI, Class III, Category C, Level 1: Dutch roll zeta >= 0.08,
#: zeta omega >= 0.15 rad/s, omega >= 0.4 rad/s (the stricter of the secondary sources; the kernel's).
DUTCH_ROLL_LEVEL1_CLASS_III_C = _CLASS_III_C_L1.dutch_roll_minimums


def sigma_from_t2(t2_min: float) -> float:
    """Decay bound ``sigma = ln 2 / T2`` [1/s] from a minimum time to double [s].

    MIL-F-8785C 3.3.1.3: a real root ``lambda > 0`` doubles in ``T2 = ln 2 / lambda``; the
    requirement ``T2 >= T2_min`` is ``lambda <= ln 2 / T2_min``.

    Parameters
    ----------
    t2_min : float
        Minimum time to double [s].
    """
    if not (math.isfinite(t2_min) and t2_min > 0):
        raise InputError("t2_min must be a positive time [s]", key="t2_min", value=t2_min)
    return math.log(2.0) / t2_min


@dataclass(frozen=True)
class CellResult:
    """Outcome for one cell.

    Attributes
    ----------
    lower, upper : tuple of float
        Cell bounds (the map's parameter names and SI units).
    depth : int
        Number of splits from the root box.
    status : {"certified", "violated", "inconclusive"}
    structures : tuple of tuple of str
        Sloshing-element sets that can occur in the cell (all certified when certified).
    n_states : tuple of int
        Pencil dimension per structure.
    method : str
        Certificate per structure, ``+``-joined (``candidate``, ``sdp``, ``small-fill``).
    witness : tuple of float or None
        Parameter values of a violating point.
    witness_eigenvalue : complex or None
        The violating eigenvalue (decay) or the Dutch roll eigenvalue (region).
    witness_value : float
        The criterion value at the witness: its real part [1/s] (decay) or the worst
        normalized Dutch roll margin [-] (region, negative).
    worst_value : float
        The worst value found on the cell (samples and, for inconclusive cells, a local
        search): the largest real part, or the smallest normalized Dutch roll margin.
    worst_point : tuple of float or None
        Where ``worst_value`` was found.
    margin : float
        Smallest re-check margin over the structures (certified cells).
    eps : float
        Largest enclosure remainder norm over the structures.
    solver_status : str
        Certificate status per structure, ``+``-joined.
    gain_range : tuple of float or None
        Range of the scheduled gain [s, CR-2144] the certificate covers.
    note : str
    """

    lower: tuple[float, ...]
    upper: tuple[float, ...]
    depth: int
    status: Status
    structures: tuple[Structure, ...] = ()
    n_states: tuple[int, ...] = ()
    method: str = ""
    witness: tuple[float, ...] | None = None
    witness_eigenvalue: complex | None = None
    witness_value: float = float("nan")
    worst_value: float = float("nan")
    worst_point: tuple[float, ...] | None = None
    margin: float = float("nan")
    eps: float = float("nan")
    solver_status: str = ""
    gain_range: tuple[float, float] | None = None
    note: str = ""

    @property
    def box(self) -> tuple[tuple[float, ...], tuple[float, ...]]:
        """``(lower, upper)``."""
        return self.lower, self.upper


@dataclass(frozen=True)
class CertificateMap:
    """Certified / violated / inconclusive cells covering a parameter box.

    Attributes
    ----------
    names : tuple of str
        Parameter names (``fill`` [-], ``dihedral`` [rad], uncertain parameters).
    box : ParameterBox
        The root box.
    criterion : {"stability", "spiral_decay", "dutch_roll"}
    sigma : float
        Decay bound [1/s] (``spiral_decay``: ``ln 2 / t2_min``; ``stability``: 0).
    t2_min : float
        Minimum spiral time to double [s] (inf for ``stability``).
    dutch_roll : tuple of float
        ``(zeta_min, zeta_omega_min [rad/s], omega_min [rad/s])`` of ``dutch_roll``.
    formulation : str
    design_name : str
    cells : tuple of CellResult
    boundaries : tuple of FixityBoundary
        Gravity-fixity boundaries (for plots).
    allow_inconclusive : bool
        Whether inconclusive cells count as a pass.
    max_depth : int
    elapsed : float
        Wall time [s].
    """

    names: tuple[str, ...]
    box: ParameterBox
    criterion: Criterion
    sigma: float
    t2_min: float
    dutch_roll: tuple[float, float, float]
    formulation: str
    design_name: str
    cells: tuple[CellResult, ...]
    boundaries: tuple[FixityBoundary, ...] = ()
    allow_inconclusive: bool = False
    max_depth: int = 0
    elapsed: float = 0.0

    @property
    def counts(self) -> dict[str, int]:
        """Number of cells per status."""
        out = {"certified": 0, "violated": 0, "inconclusive": 0}
        for c in self.cells:
            out[c.status] += 1
        return out

    @property
    def area_fractions(self) -> dict[str, float]:
        """Fraction of the root box's volume per status (active axes only)."""
        out = {"certified": 0.0, "violated": 0.0, "inconclusive": 0.0}
        for c in self.cells:
            out[c.status] += ParameterBox(self.names, c.lower, c.upper).volume_fraction(self.box)
        return out

    @property
    def conclusive_fraction(self) -> float:
        """Fraction of the box that is certified or violated."""
        a = self.area_fractions
        return a["certified"] + a["violated"]

    @property
    def passed(self) -> bool:
        """No violated cell, and no inconclusive cell unless ``allow_inconclusive``."""
        n = self.counts
        return n["violated"] == 0 and (self.allow_inconclusive or n["inconclusive"] == 0)

    @property
    def certified_everywhere(self) -> bool:
        """Every cell certified: a proof over the whole box (no inconclusive cell let pass)."""
        return bool(self.cells) and self.counts["certified"] == len(self.cells)

    @property
    def violated(self) -> tuple[CellResult, ...]:
        """Violated cells."""
        return tuple(c for c in self.cells if c.status == "violated")

    @property
    def worst_witness(self) -> CellResult | None:
        """The violated cell with the worst witness."""
        v = self.violated
        if not v:
            return None
        if self.criterion == "dutch_roll":
            return min(v, key=lambda c: c.witness_value)
        return max(v, key=lambda c: c.witness_value)

    @property
    def worst_found(self) -> CellResult | None:
        """The cell with the worst value found (violated or not)."""
        cells = [c for c in self.cells if math.isfinite(c.worst_value)]
        if not cells:
            return None
        if self.criterion == "dutch_roll":
            return min(cells, key=lambda c: c.worst_value)
        return max(cells, key=lambda c: c.worst_value)

    def plot(self, ax: Any = None, **kwargs: Any) -> PlotResult:
        """The map of certified, violated and inconclusive cells.

        :func:`yawdamper.plots.lmi.plot_certificate_map`, like python-control's ``response.plot()``.

        The plots module is imported here, when called, so the numerics never import matplotlib.

        Parameters
        ----------
        ax : matplotlib Axes, optional
        **kwargs
            Passed to :func:`~yawdamper.plots.lmi.plot_certificate_map`.

        Returns
        -------
        PlotResult
        """
        return plot_with("lmi.plot_certificate_map", self, ax, **kwargs)

    def cell_at(self, theta: Sequence[float]) -> CellResult | None:
        """The cell containing ``theta`` (first match on a shared edge)."""
        t = np.asarray(theta, dtype=float)
        for c in self.cells:
            if np.all(t >= np.array(c.lower) - 1e-12) and np.all(t <= np.array(c.upper) + 1e-12):
                return c
        return None

    @property
    def requirement(self) -> str:
        """The criterion in words."""
        if self.criterion == "stability":
            return "Re(lambda) < 0 (closed-loop stability)"
        if self.criterion == "spiral_decay":
            return f"Re(lambda) < {self.sigma:.4f} 1/s (T2 >= {self.t2_min:g} s)"
        z, zw, w = self.dutch_roll
        return f"Dutch roll zeta >= {z:g}, zeta*omega >= {zw:g} rad/s, omega >= {w:g} rad/s"

    @property
    def statement(self) -> str:
        """What the map proves, in one sentence (the evidence text of the gate)."""
        n = self.counts
        if self.passed and n["inconclusive"] == 0:
            return (f"proved over the whole box ({len(self.cells)} certified cells): {self.requirement} at "
                    "every point, every structure the fuel can take and every scheduled gain")
        if n["violated"]:
            w = self.worst_witness
            assert w is not None and w.witness is not None
            return f"refuted: violated at {point_text(self.names, w.witness)} (value {w.witness_value:.4g})"
        a = self.area_fractions
        return (f"not proved: {n['inconclusive']} inconclusive cells ({100 * a['inconclusive']:.1f} % of the box); "
                f"{100 * a['certified']:.1f} % certified, no violation found")

    def summary(self) -> str:
        """One-line summary."""
        n = self.counts
        res = "PASS" if self.passed else "FAIL"
        ww = self.worst_witness
        wtxt = ""
        if ww is not None and ww.witness is not None:
            wtxt = f"; worst witness ({point_text(self.names, ww.witness)}) value {ww.witness_value:.4g}"
        return (f"{self.design_name} [{self.formulation}] {self.requirement}: {res} -- {n['certified']} certified, "
                f"{n['violated']} violated, {n['inconclusive']} inconclusive cells in {self.elapsed:.1f} s{wtxt}")


def point_text(names: Sequence[str], theta: Sequence[float]) -> str:
    """A parameter point as text in display units: the dihedral in deg (``dihedral=-1.183 deg``)."""
    return ", ".join(f"{k}={math.degrees(v):.4g} deg" if k == "dihedral" else f"{k}={v:.4g}"
                     for k, v in zip(names, theta, strict=True))


@dataclass(frozen=True)
class MapContext:
    family: ClosedLoopFamily | CustomFamily
    root: ParameterBox
    criterion: str
    sigma: float
    dutch_roll: tuple[float, float, float]
    max_depth: int
    n_samples: int
    solver: bool
    local_search: bool
    #: Point evaluations of this map by parameter values (:func:`_evaluate` is a function of the
    #: point alone): a child cell's witness grid shares its corners with its parent's, and in a
    #: serial map siblings share their common edge.  Each process of a parallel map has its own.
    samples: dict = field(default_factory=dict)


# -- point evaluations --------------------------------------------------------------------------
def _eig_tolerance(A: np.ndarray) -> float:
    """A bound on the rounding of the computed eigenvalues (absolute, generous)."""
    return 1e-10 * (1.0 + float(np.linalg.norm(A, 1)))


def _dr_margin(A: np.ndarray, states: tuple[str, ...], req: tuple[float, float, float]
               ) -> tuple[float, complex | None]:
    """Smallest normalized Dutch roll margin (negative: violated) and the Dutch roll eigenvalue."""
    n = A.shape[0]
    sys = ct.ss(A, np.zeros((n, 1)), np.eye(n), np.zeros((n, 1)), states=list(states))
    dr = mode_table(sys).get("dutch_roll")
    if dr is None:
        return math.nan, None
    lam = complex(dr.eigenvalue)
    z, zw, w = req
    om = abs(lam)
    zeta = -lam.real / om if om > 0 else -1.0
    m = min((zeta - z) / z, (-lam.real - zw) / zw, (om - w) / w)
    return float(m), lam


#: Largest number of point evaluations a map keeps (:attr:`MapContext.samples`).
MAX_SAMPLES_KEPT = 200_000


def _evaluate(ctx: MapContext, box: ParameterBox, z: Sequence[float] | np.ndarray
              ) -> tuple[float, complex | None, tuple]:
    """Criterion value at normalized point ``z``: largest real part, or the Dutch roll margin."""
    th = tuple(float(v) for v in box.point(z))
    done = ctx.samples.get(th)
    if done is not None:
        return done
    A, states = ctx.family.point(box.names, th)
    out: tuple[float, complex | None, tuple]
    if ctx.criterion == "dutch_roll":
        m, dr = _dr_margin(A, states, ctx.dutch_roll)
        out = (m, dr, th)
    else:
        ev = np.linalg.eigvals(A)
        i = int(np.argmax(ev.real))
        out = (float(ev[i].real), complex(ev[i]), th)
    if len(ctx.samples) < MAX_SAMPLES_KEPT:
        ctx.samples[th] = out
    return out


def _violates(ctx: MapContext, value: float) -> bool:
    if not math.isfinite(value):
        return False
    if ctx.criterion == "dutch_roll":
        return value < -1e-9
    return value > ctx.sigma + 1e-9


def _worse(ctx: MapContext, a: float, b: float) -> bool:
    """True if ``a`` is worse than ``b``."""
    if not math.isfinite(a):
        return False
    if not math.isfinite(b):
        return True
    return a < b if ctx.criterion == "dutch_roll" else a > b


def witness_search(ctx: MapContext, box: ParameterBox) -> tuple[float, complex | None, tuple, np.ndarray]:
    best: tuple[float, complex | None, tuple, np.ndarray] = (math.nan, None, (), np.zeros(len(box.names)))
    for z in box.grid(ctx.n_samples):
        v, lam, th = _evaluate(ctx, box, z)
        if _worse(ctx, v, best[0]):
            best = (v, lam, th, z)
            if _violates(ctx, v):
                break
    return best


def local_witness_search(ctx: MapContext, box: ParameterBox, z0: np.ndarray) -> tuple[float, complex | None, tuple]:
    """Bounded Nelder-Mead from ``z0`` for the worst point of the cell."""
    act = list(box.active)
    sign = 1.0 if ctx.criterion == "dutch_roll" else -1.0
    best: list = [math.nan, None, ()]

    def f(x: np.ndarray) -> float:
        z = np.array(z0, dtype=float)
        z[act] = np.clip(x, -1.0, 1.0)
        v, lam, th = _evaluate(ctx, box, z)
        if _worse(ctx, v, best[0]):
            best[:] = [v, lam, th]
        return sign * v if math.isfinite(v) else 1e3

    if not act:
        return math.nan, None, ()
    try:
        scipy.optimize.minimize(f, np.asarray(z0, dtype=float)[act], method="Nelder-Mead",
                                bounds=[(-1.0, 1.0)] * len(act),
                                options={"maxfev": 40 * len(act), "xatol": 1e-4, "fatol": 1e-7})
    except (ValueError, np.linalg.LinAlgError):
        pass
    return best[0], best[1], best[2]


# -- certificates on a cell ---------------------------------------------------------------------
#: The decay LMI is imposed at ``2^k`` vertices; beyond this many varying coordinates the ones with
#: the smallest slopes are folded into the enclosure's remainder (:meth:`MatrixEnclosure.folded`).
MAX_VERTEX_COORDINATES = 5


def _certify(ctx: MapContext, piece: CellPiece, hint: np.ndarray | None, depth: int
             ) -> tuple[LMICertificate, MatrixEnclosure]:
    """Enclose one structure and certify it.  Above the depth limit a decay cell whose
    enclosure holds a member breaking the bound (:func:`~.lmi.decay_refutation`) skips the
    SDP (which could only fail) and is split; at the depth limit the SDP is always solved."""
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
    if ctx.criterion == "dutch_roll":
        return _region(ctx, enc)
    enc = enc.folded(MAX_VERTEX_COORDINATES)
    cert = decay_certificate(enc, ctx.sigma, blocks=piece.blocks, solver=ctx.solver,
                             hints=() if hint is None else (hint,), refute=depth < ctx.max_depth)
    return cert, enc


def _region(ctx: MapContext, enc: MatrixEnclosure) -> tuple[LMICertificate, MatrixEnclosure]:
    """The Dutch roll region certificate of one structure (:func:`~.modal.modal_region_certificate`)."""
    _, lam = _dr_margin(enc.physical(enc.G0), enc.states, ctx.dutch_roll)
    if lam is None:
        return LMICertificate("region", False, "no_dutch_roll", "", -math.inf, enc.eps, math.nan, 0, 0.0), enc
    t0 = time.perf_counter()
    z, zw, w = ctx.dutch_roll
    mc = modal_region_certificate(enc, complex(lam.real, abs(lam.imag)), z, zw, w)
    return LMICertificate("region", mc.certified, mc.status, "modal", mc.margin, enc.eps, math.nan, 1,
                          time.perf_counter() - t0), enc


def split_axis(box: ParameterBox, root: ParameterBox, enc: MatrixEnclosure, piece: CellPiece) -> int:
    """Axis to split: the one contributing most to the enclosure (slopes and remainder).

    A coordinate that is not a box axis (a scheduled gain or washout) counts for the axes it
    varies along (:attr:`CellPiece.axis_weights`).  No side may shrink below 1/64 of the
    longest (relative to the root).
    """
    score = np.zeros(len(box.names))
    for j, c in enumerate(enc.coordinates):
        sc = float(enc.remainder_parts[j + 1]) + 0.25 * float(np.linalg.norm(enc.slopes[j], 2))
        w = piece.axis_weights.get(c.name)
        if w is not None:
            score += (sc if math.isfinite(sc) else 1e300) * np.asarray(w)
    widths = box.relative_widths(root)
    if score.max() > 0:
        cand = int(np.argmax(score))
        if widths[cand] > 0 and widths[cand] * 64 >= max(widths):
            return cand
    return box.longest_axis(root)


Hints = dict[Structure, np.ndarray]


def _process(args: tuple[MapContext, ParameterBox, int, Hints]) -> CellResult | tuple[int, Hints]:
    """Decide one cell; ``(axis, hints)`` asks to split it (with Lyapunov matrices for the children)."""
    ctx, box, depth, hints = args
    fam = ctx.family
    v, lam, th, z0 = witness_search(ctx, box)
    base: dict[str, Any] = dict(lower=box.lower, upper=box.upper, depth=depth, worst_value=v, worst_point=th or None)
    if _violates(ctx, v):
        return CellResult(status="violated", witness=th, witness_eigenvalue=lam, witness_value=v,
                          note="witness on the sample grid", **base)
    pieces = fam.pieces(box, small_fill=ctx.criterion != "dutch_roll" and ctx.sigma >= 0.0)
    certs, encs, methods = [], [], []
    new_hints: Hints = {}
    ok = True
    for piece in pieces:
        cert, enc = _certify(ctx, piece, hints.get(piece.structure), depth)
        certs.append(cert)
        encs.append(enc)
        methods.append(cert.method + (f"/{piece.note}" if piece.note else ""))
        if cert.P is not None:
            new_hints[piece.structure] = cert.P
        if not cert.certified:
            ok = False
            break
    grange = next(((c.centre - c.half_width, c.centre + c.half_width) for c in pieces[0].coords
                   if c.name == "gain"), None) if pieces else None
    common: dict[str, Any] = dict(structures=tuple(pc.structure for pc in pieces), n_states=tuple(e.n for e in encs),
                                  method="+".join(methods), margin=min((c.margin for c in certs), default=math.nan),
                                  eps=max((e.eps for e in encs), default=math.nan),
                                  solver_status="+".join(c.status for c in certs), gain_range=grange)
    if ok:
        return CellResult(status="certified", **base, **common)
    if depth < ctx.max_depth:
        return split_axis(box, ctx.root, encs[-1], pieces[len(encs) - 1]), {**hints, **new_hints}
    note = f"no certificate at the depth limit ({certs[-1].status})"
    if ctx.local_search:
        lv, llam, lth = local_witness_search(ctx, box, z0)
        if _worse(ctx, lv, v):
            base.update(worst_value=lv, worst_point=lth)
        if _violates(ctx, lv):
            return CellResult(status="violated", witness=lth, witness_eigenvalue=llam, witness_value=lv,
                              note="witness from the local search", **{**base, **common})
    return CellResult(status="inconclusive", note=note, **base, **common)


def initial_cells(root: ParameterBox, boundaries: Sequence[FixityBoundary]) -> list[ParameterBox]:
    """Split the root box at the outermost fixity boundaries in dihedral (outside them every
    point has the gravity-fixed structure, so those cells are one cheap certificate each)."""
    cuts: set[float] = set()
    if "dihedral" in root.names:
        for b in boundaries:
            for arr, pick in ((b.lower, np.nanmin), (b.upper, np.nanmax)):
                if np.any(np.isfinite(arr)):
                    cuts.add(float(pick(arr)))
    cells = [root]
    if not cuts:
        return cells
    ax = root.index("dihedral")
    for c in sorted(cuts):
        new = []
        for cell in cells:
            if cell.lower[ax] < c < cell.upper[ax]:
                up = list(cell.upper)
                up[ax] = c
                lo = list(cell.lower)
                lo[ax] = c
                new += [ParameterBox(cell.names, cell.lower, tuple(up)),
                        ParameterBox(cell.names, tuple(lo), cell.upper)]
            else:
                new.append(cell)
        cells = new
    return cells


@functools.lru_cache(maxsize=16)
def envelope_boundaries(plant: Plant, tanks: tuple[str, ...], rng: tuple[float, float]) -> tuple[FixityBoundary, ...]:
    """The fixity boundaries of a plant (cached: the maps of one design share them)."""
    try:
        return fixity_boundaries(plant, tanks, dihedral_range=rng)
    except InputError:
        return ()


def _design_name(design: DesignLike) -> str:
    """The design's name, with its flight condition when it is one condition of a multi-condition design."""
    name = str(getattr(design, "name", None) or type(design).__name__)
    cond = getattr(design, "condition", "")
    return f"{name} at {cond}" if cond else name


@one_blas_thread
def certificate_map(plant: Plant, design: DesignLike, box: ParameterBox | None = None, *,
                    criterion: Criterion = "spiral_decay", t2_min: float | None = None,
                    dutch_roll: tuple[float, float, float] | None = None,
                    formulation: str | None = None, tanks: tuple[str, ...] | None = None,
                    max_depth: int = 12, n_samples: int = 3, solver: bool = True, local_search: bool = True,
                    allow_inconclusive: bool = False, executor: Executor | None = None,
                    merge_pairs: bool = True, sigma: float | None = None,
                    progress: Progress | None = None) -> CertificateMap:
    """Branch-and-bound certificate map of a design over a parameter box.

    Parameters
    ----------
    plant : Plant
    design : Design or YawDamper
        A :class:`~yawdamper.design.schema.Design` also gives the formulation, the envelope
        (box and tanks) and its name.  A callable ``damper_fn(fill, dihedral)`` is refused
        (:meth:`~.family.ClosedLoopFamily.pieces`: only a Design's schedule tables are enclosed
        over a cell).
    box : ParameterBox, optional
        Default: the design's envelope, else fill 0..1 x dihedral -2..7 deg.
    criterion : {"stability", "spiral_decay", "dutch_roll"}
        See the module docstring.
    t2_min : float, optional
        Minimum spiral time to double [s] (``spiral_decay``; MIL-F-8785C Table VIII).  Default:
        the required level's of a :class:`~yawdamper.design.schema.Design`
        (:func:`yawdamper.design.requirements.design_requirements`), else Class III Level 1.
    dutch_roll : tuple of float, optional
        ``(zeta_min, zeta_omega_min, omega_min)`` of ``dutch_roll`` (MIL-F-8785C Table VI);
        default as ``t2_min`` (Class III, Category C, Level 1 without a design).
    formulation : {"consistent", "abzug1996"}, optional
        Default: the design's, else ``"consistent"``.
    tanks : tuple of str, optional
        Tanks whose fill (and uncertain tank parameters) the box spans.
    max_depth : int
        Splits allowed below the initial cells.
    n_samples : int
        Witness grid points per active axis (odd includes the centre).
    solver : bool
        Call the SDP solver where the candidate certificate fails.
    local_search : bool
        Search for the worst point of cells left undecided at the depth limit.
    allow_inconclusive : bool
        Let inconclusive cells pass (:attr:`CertificateMap.passed`).
    executor : concurrent.futures.Executor, optional
        Cells of one depth are mapped over it.  Give a process pool a ``"spawn"`` context
        if this process has already solved LMIs (a forked child can hang on the solver's
        inherited thread state).
    merge_pairs : bool
        Merge mirrored tank pairs.
    sigma : float, optional
        Decay bound [1/s] overriding the criterion's (``spiral_decay`` only).
    progress : Progress, optional
        A bar of the decided fraction of the box (per mille), updated after each depth.

    Returns
    -------
    CertificateMap
    """
    t0 = time.perf_counter()
    if criterion not in CRITERIA_NAMES:
        raise InputError(f"criterion must be one of {list(CRITERIA_NAMES)}", key="criterion", value=criterion)
    if not (isinstance(max_depth, int) and 0 <= max_depth <= 24):
        raise InputError("max_depth must be an integer 0..24", key="max_depth", value=max_depth)
    if not (isinstance(n_samples, int) and n_samples >= 2):
        raise InputError("n_samples must be an integer >= 2", key="n_samples", value=n_samples)
    if t2_min is None or dutch_roll is None:
        rq = design_requirements(design.criteria) if isinstance(design, Design) else _CLASS_III_C_L1
        t2_min = rq.t2_min if t2_min is None else t2_min
        dutch_roll = rq.dutch_roll_minimums if dutch_roll is None else dutch_roll
    z, zw, w = dutch_roll
    if not (0.0 < z < 1.0 and zw > 0 and w > 0):
        raise InputError("dutch_roll thresholds must be 0 < zeta < 1, zeta*omega > 0, omega > 0",
                         key="dutch_roll", value=dutch_roll)
    if criterion == "stability":
        sig, t2 = 0.0, math.inf
    elif sigma is not None:
        if not math.isfinite(sigma):
            raise InputError("sigma must be finite", key="sigma", value=sigma)
        sig, t2 = float(sigma), (math.log(2.0) / sigma if sigma > 0 else math.inf)
    else:
        sig, t2 = sigma_from_t2(t2_min), t2_min
    form = formulation or (design.formulation if isinstance(design, Design) else "consistent")
    env = design.envelope if isinstance(design, Design) else None
    if tanks is None:
        tanks = tuple(env.tanks) if env is not None else ("inboard_main",)
    if box is None:
        if env is not None:
            box = ParameterBox.fill_dihedral(env.fill_range, env.dihedral_range)
        else:
            box = ParameterBox.fill_dihedral()
    family = ClosedLoopFamily(plant, design, tanks=tuple(tanks), formulation=form,  # type: ignore[arg-type]
                              merge_pairs=merge_pairs)
    bnds: tuple[FixityBoundary, ...] = ()
    if "dihedral" in box.names:
        iD = box.index("dihedral")
        rng = (min(math.radians(-25.0), box.lower[iD]), max(math.radians(25.0), box.upper[iD]))
        bnds = envelope_boundaries(plant, tuple(tanks), rng)
    return map_family(family, box, criterion=criterion, sigma=sig, t2_min=t2, dutch_roll=(z, zw, w),
                      max_depth=max_depth, n_samples=n_samples, solver=solver, local_search=local_search,
                      allow_inconclusive=allow_inconclusive, executor=executor, boundaries=bnds,
                      design_name=_design_name(design), started=t0, progress=progress)


@one_blas_thread
def map_family(family: ClosedLoopFamily | CustomFamily, box: ParameterBox, *, criterion: Criterion = "spiral_decay",
               sigma: float = 0.0, t2_min: float = math.inf,
               dutch_roll: tuple[float, float, float] = DUTCH_ROLL_LEVEL1_CLASS_III_C, max_depth: int = 12,
               n_samples: int = 3, solver: bool = True, local_search: bool = True, allow_inconclusive: bool = False,
               executor: Executor | None = None, boundaries: tuple[FixityBoundary, ...] = (),
               design_name: str = "", started: float | None = None,
               progress: Progress | None = None) -> CertificateMap:
    """Branch and bound of any family (:class:`~.family.ClosedLoopFamily` or a hand-built
    :class:`~.family.CustomFamily`) over ``box``; see :func:`certificate_map`.

    ``sigma`` is the decay bound of ``spiral_decay`` [1/s] (``stability`` uses 0).

    Parameters
    ----------
    family : ClosedLoopFamily or CustomFamily
    box : ParameterBox
    criterion : {"stability", "spiral_decay", "dutch_roll"}
    sigma : float
        Decay bound [1/s].
    t2_min : float
        The time to double ``sigma`` stands for [s] (stored in the map).
    dutch_roll : tuple of float
        ``(zeta, zeta omega, omega)`` minimums of ``dutch_roll``.
    max_depth, n_samples : int
    solver, local_search, allow_inconclusive : bool
    executor : concurrent.futures.Executor, optional
    boundaries : tuple of FixityBoundary
        Gravity-fixity boundaries the initial cells are split along.
    design_name : str
    started : float, optional
        ``time.perf_counter()`` at the start of the run (default now).
    progress : Progress, optional
        See :func:`certificate_map`.
    """
    t0 = time.perf_counter() if started is None else started
    if criterion not in CRITERIA_NAMES:
        raise InputError(f"criterion must be one of {list(CRITERIA_NAMES)}", key="criterion", value=criterion)
    sig = 0.0 if criterion == "stability" else float(sigma)
    dz, dzw, dw = dutch_roll
    ctx = MapContext(family=family, root=box, criterion=criterion, sigma=sig, dutch_roll=(dz, dzw, dw),
                   max_depth=max_depth, n_samples=n_samples, solver=solver, local_search=local_search)
    frontier: list[tuple[ParameterBox, int, Hints]] = [(b, 0, {}) for b in initial_cells(box, boundaries)]
    done: list[CellResult] = []
    task = (progress or Progress(enabled=False)).task(1000, f"{design_name or 'map'}: {criterion} map")
    decided = 0.0
    while frontier:
        args = [(ctx, b, d, h) for b, d, h in frontier]
        results = list(executor.map(_process, args)) if executor is not None else [_process(a) for a in args]
        nxt: list[tuple[ParameterBox, int, Hints]] = []
        for (b, d, _), r in zip(frontier, results, strict=True):
            if isinstance(r, CellResult):
                done.append(r)
                decided += b.volume_fraction(box)
            else:
                axis, hints = r
                nxt += [(child, d + 1, hints) for child in b.split(axis)]
        frontier = nxt
        task.update(min(1000, round(1000 * decided)) - task.done)
    task.close()
    done.sort(key=lambda c: (c.lower, c.upper))
    return CertificateMap(names=box.names, box=box, criterion=criterion, sigma=sig, t2_min=t2_min,
                          dutch_roll=ctx.dutch_roll, formulation=family.formulation,
                          design_name=design_name or getattr(family, "name", ""), cells=tuple(done),
                          boundaries=boundaries, allow_inconclusive=allow_inconclusive, max_depth=max_depth,
                          elapsed=time.perf_counter() - t0)
