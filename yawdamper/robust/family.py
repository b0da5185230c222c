"""The closed-loop family of a design over a parameter box, as a descriptor pencil.

At every parameter point the closed loop is ``E x' = A x``: the consistent lateral model
in descriptor form (:func:`yawdamper.lateral.consistent_descriptor`) or Abzug's published
eq. 13 (``A_d x' = B x``, :func:`yawdamper.lateral.abzug1996_matrices`), with the rudder servo,
the washout and the yaw damper gain assembled by :func:`yawdamper.loop.assemble`.  The same
code runs on floats (a point) and on :class:`yawdamper.interval.Interval` numbers (a whole
cell, with gradient enclosures), so the enclosures of :mod:`.enclosure` are enclosures of
exactly the matrices :func:`yawdamper.loop.closed_loop` builds (tested).

Heading
-------
``psi`` is a pure integrator: in the consistent model nothing depends on it (its column of
``A`` is zero), so its row and column are deleted, which removes exactly the eigenvalue 0.
In the published formulation with a sloshing tank its column is not zero (``B(7,4) =
g sin(Theta0) cos(Lambda)``, Abzug 1996 eq. 13) and ``psi`` is kept: its root is the paper's
"unstable real root".

Structures
----------
Where gravity holds the fuel at a tank end the tank adds no states.  Which structures occur
in a cell is decided rigorously (:meth:`ClosedLoopFamily.candidate_structures`): with the
interval enclosure of :func:`yawdamper.slosh.fixity_margin` a tank is *possibly sloshing* if
the margin can be >= 0 and the fill can be strictly between 0 and 1, and *possibly fixed* if
the margin can be < 0 or the fill can be 0 or 1.  Every possible structure is then
certified on the whole cell (each family extended smoothly across its boundary), which is
sufficient.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

import numpy as np

from ..derivatives import DERIVATIVE_NAMES, scaled_derivatives
from ..design.schema import Design
from ..design.schema.envelope import plant_at as envelope_plant_at
from ..errors import InputError
from ..interval import Interval, Real, solve
from ..lateral import Formulation, abzug1996_matrices, consistent_descriptor
from ..loop import RudderServo, YawDamper, assemble, second_order_block, washout_block
from ..plant import Plant, with_tank
from ..slosh import ElementDynamics, TankValues, element_dynamics, fixity_margin
from .box import ParameterBox, check_plant_parameters
from .enclosure import Coordinate, balance_scale

Structure = tuple[str, ...]
DamperFn = Callable[[float, float], YawDamper]
MatrixFn = Callable[[Mapping[str, Real]], tuple[np.ndarray, tuple[str, ...]]]


@dataclass(frozen=True)
class CellPiece:
    """What the branch and bound needs to enclose one structure of a family on a cell.

    Attributes
    ----------
    structure : tuple of str
        The state structure (names of the sloshing elements).
    fn : callable
        ``values -> (state matrix, states)`` for :func:`~.enclosure.enclose` (floats or intervals).
    coords : tuple of Coordinate
        The cell's coordinates of non-zero width (in the smooth coordinates).
    fixed : dict
        Values of the other parameters.
    blocks : tuple of tuple of int or None
        State blocks of a block-diagonal Lyapunov matrix (the fill-scaled form), else None.
    axis_weights : dict
        Per coordinate name, its weight on each box axis (for choosing a split axis).
    scales : tuple of ndarray
        Candidate state scalings besides the centre's balancing.
    note : str
        Short tag of the form used (``"small-fill"`` or empty).
    """

    structure: Structure
    fn: MatrixFn
    coords: tuple[Coordinate, ...]
    fixed: dict[str, Real]
    blocks: tuple[tuple[int, ...], ...] | None = None
    axis_weights: dict[str, tuple[float, ...]] = field(default_factory=dict)
    scales: tuple[np.ndarray, ...] = ()
    note: str = ""


def box_coordinates(box: ParameterBox) -> tuple[list[Coordinate], dict[str, Real], dict[str, tuple[float, ...]]]:
    """Coordinates of a box (``sqrt_fill`` for fill), the fixed values and their axis weights."""
    coords: list[Coordinate] = []
    fixed: dict[str, Real] = {}
    weights: dict[str, tuple[float, ...]] = {}
    for i, n in enumerate(box.names):
        lo, hi = box.coordinate_bounds(i)
        key = "sqrt_fill" if n == "fill" else n
        if hi > lo:
            coords.append(Coordinate.covering(key, lo, hi))
            weights[key] = tuple(1.0 if j == i else 0.0 for j in range(len(box.names)))
        else:
            fixed[key] = lo
    return coords, fixed, weights


#: The element coordinates' name prefixes (:meth:`ClosedLoopFamily._element_coordinates`): sloshing
#: mass [kg], ``omega^2`` [1/s^2] and ``2 zeta omega`` [1/s] of the element named after the colon.
ELEMENT_KEYS = ("slosh_mass:", "slosh_stiffness:", "slosh_damping_coefficient:")
#: Whether sloshing pieces away from an empty tank take the element coordinates.
ELEMENT_COORDINATES = True


def _down(x: float) -> float:
    return math.nextafter(x, -math.inf)


def _up(x: float) -> float:
    return math.nextafter(x, math.inf)


def _product_coordinate(name: str, a: Coordinate, b: Coordinate | None) -> tuple[Coordinate, float, float]:
    """The coordinate ``a * b`` (``a**2`` for ``b=None``) over the cell, its range rounded outward.

    ``[c - h, c + h]`` of a coordinate is its exact range (:func:`box_coordinates`), so its ends
    are rounded outward first; each product is correctly rounded and then stepped outward one
    ulp.  Returns the coordinate and the shares of its half-width due to ``a`` and to ``b``.
    """
    alo, ahi = _down(a.centre - a.half_width), _up(a.centre + a.half_width)
    if b is None:
        ends = [alo * alo, ahi * ahi] + ([0.0] if alo < 0.0 < ahi else [])
        sa, sb = 2.0 * a.half_width * abs(a.centre), 0.0
    else:
        blo, bhi = _down(b.centre - b.half_width), _up(b.centre + b.half_width)
        ends = [alo * blo, alo * bhi, ahi * blo, ahi * bhi]
        sa, sb = a.half_width * abs(b.centre), b.half_width * abs(a.centre)
    return Coordinate.covering(name, _down(min(ends)), _up(max(ends))), sa, sb


def _spread_weights(shares: Sequence[tuple[str, float]], weights: Mapping[str, tuple[float, ...]]
                    ) -> tuple[float, ...]:
    """Split weights of a coordinate made of others: theirs, by their shares of its width."""
    tot = sum(v for _, v in shares) or 1.0
    n_ax = len(next(iter(weights.values()))) if weights else 0
    w = [0.0] * n_ax
    for src, v in shares:
        for j, x in enumerate(weights.get(src, ())):
            w[j] += x * v / tot
    return tuple(w)


def product_coordinates(coords: list[Coordinate], weights: dict[str, tuple[float, ...]]) -> list[Coordinate]:
    """The enclosure's coordinates of a cell, with products that make the model affine.

    The closed loop depends on the slosh frequency factor ``f`` and damping ``zeta`` only
    through the element's ``omega^2 = f^2 omega_1^2`` and ``2 zeta omega = 2 (zeta f)
    omega_1`` (:func:`yawdamper.slosh.element_dynamics`), and on the scheduled gain ``g`` and
    the gain scatter ``k_g`` only through ``g k_g`` (:class:`_StructureFn`).  Where both
    factors of a pair vary over the cell, the cell's coordinates ``(f, zeta)`` become ``S =
    f^2`` and ``C = zeta f`` (``slosh_stiffness_factor``, ``slosh_damping_factor``), and ``(g,
    k_g)`` becomes the one loop gain ``g k_g`` (``gain``), each over the range of its product,
    rounded outward.  The image of the cell lies in the box of these ranges, so a proof over
    that box covers the cell; the state matrix is affine in the new coordinates, so their
    interactions leave the mean value form's remainder (the largest two shares on the scheduled
    design's cells, where they fell on the lightly damped slosh mode) and become real
    parameters of the LFT.  The price is the box's corners that are no image of the cell
    (``zeta`` down to ``zeta_lo f_lo / f_hi``), which shrink with the cell.  ``weights`` (the
    split axes) are updated in place: each product spreads over its factors' axes by their
    shares of its half-width.
    """
    by = {c.name: c for c in coords}
    out = list(coords)

    def replace_pair(new: dict[str, tuple[Coordinate, tuple[tuple[str, float], ...]]], drop: tuple[str, ...]) -> None:
        nonlocal out
        out = [c for c in out if c.name not in drop]
        for key, (co, shares) in new.items():
            out.append(co)
            weights[key] = _spread_weights(shares, weights)
        for d in drop:
            weights.pop(d, None)

    f, z = by.get("slosh_frequency_factor"), by.get("slosh_damping")
    if f is not None and z is not None:
        S, sf, _ = _product_coordinate("slosh_stiffness_factor", f, None)
        C, cz, cf = _product_coordinate("slosh_damping_factor", z, f)
        replace_pair({"slosh_stiffness_factor": (S, (("slosh_frequency_factor", sf),)),
                      "slosh_damping_factor": (C, (("slosh_damping", cz), ("slosh_frequency_factor", cf)))},
                     ("slosh_frequency_factor", "slosh_damping"))
    g, k = by.get("gain"), by.get("gain_factor")
    if g is not None and k is not None:
        G, sg, sk = _product_coordinate("gain", g, k)
        replace_pair({"gain": (G, (("gain", sg), ("gain_factor", sk)))}, ("gain", "gain_factor"))
    return out


def _model_values(values: Mapping[str, float]) -> dict[str, Real]:
    """A point's parameter values as the model code takes them: ``sqrt_fill`` for the fill, and no
    gain factor (the damper of :meth:`ClosedLoopFamily.damper_point` carries it)."""
    vals: dict[str, Real] = {k: v for k, v in values.items() if k not in ("fill", "gain_factor")}
    vals["sqrt_fill"] = math.sqrt(values["fill"])
    return vals


class _ConstantDamper:
    """Picklable ``damper_fn`` for a fixed yaw damper."""

    def __init__(self, damper: YawDamper) -> None:
        self.damper = damper

    def __call__(self, fill: float, dihedral: float) -> YawDamper:
        return self.damper


DesignLike = Design | YawDamper | DamperFn


def resolve_damper(design: DesignLike) -> DamperFn:
    """``damper_fn(fill, dihedral) -> YawDamper`` (dihedral in rad) of a design, damper or callable.

    Parameters
    ----------
    design : Design, YawDamper or callable
    """
    if isinstance(design, YawDamper):
        return _ConstantDamper(design)
    if isinstance(design, Design):
        return design.damper_at
    if callable(design) and not isinstance(design, type) and not hasattr(design, "dt"):  # a system is callable too
        return design
    raise InputError("design must be a Design, a YawDamper or a callable damper_fn(fill, dihedral)",
                     key="design", value=type(design).__name__)


@dataclass(frozen=True)
class GainRange:
    """Range of a scheduled quantity (the gain, CR-2144 [s], or the washout [1/s]) over a cell.

    Attributes
    ----------
    lower, upper : float
        Smallest and largest value on the cell (exact for bilinear interpolation, widened by
        a rounding margin).
    variation : tuple of float
        Per box axis, half the largest change along that axis alone (0 for axes the schedule
        does not depend on); used to choose a split axis.
    """

    lower: float
    upper: float
    variation: tuple[float, ...]

    @property
    def centre(self) -> float:
        """Mid-range value."""
        return 0.5 * (self.lower + self.upper)

    @property
    def half_width(self) -> float:
        """Half the range."""
        return 0.5 * (self.upper - self.lower)


def _table_range(table: np.ndarray, fills: np.ndarray, dihedrals: np.ndarray, box: ParameterBox,
                 interp: Callable[[np.ndarray, np.ndarray], np.ndarray],
                 nominal: tuple[float, float]) -> GainRange:
    """Exact range of a bilinearly interpolated table over a cell.

    Bilinear interpolation is bilinear on every rectangle between breakpoints (and constant
    along an axis where the inputs are clamped to the table), so its extremes over the cell
    are among its values at the cell corners, at the breakpoints inside the cell and where
    breakpoint lines cross the cell's edges; all of these are evaluated.
    """
    def axis_points(name: str, bps: np.ndarray, nom: float) -> np.ndarray:
        if name not in box.names:
            return np.array([nom])
        i = box.index(name)
        lo, hi = box.lower[i], box.upper[i]
        inside = [float(b) for b in np.atleast_1d(bps) if lo < b < hi]
        return np.unique(np.array([lo, hi] + inside))

    F = axis_points("fill", fills, nominal[0])
    D = axis_points("dihedral", dihedrals, nominal[1])
    ff, dd = np.meshgrid(F, D, indexing="ij")
    V = np.asarray(interp(ff, dd), dtype=float).reshape(ff.shape)
    var = [0.0] * len(box.names)
    if "fill" in box.names:
        var[box.index("fill")] = 0.5 * float(np.max(V.max(axis=0) - V.min(axis=0)))
    if "dihedral" in box.names:
        var[box.index("dihedral")] = 0.5 * float(np.max(V.max(axis=1) - V.min(axis=1)))
    lo, hi = float(V.min()), float(V.max())
    pad = 1e-12 * max(abs(lo), abs(hi), 1.0)  # rounding of the interpolation itself
    return GainRange(lower=lo - pad, upper=hi + pad, variation=tuple(var))


@dataclass(frozen=True)
class ClosedLoopFamily:
    """Closed-loop pencils of a design over parameter boxes.

    Parameters
    ----------
    plant : Plant
        Nominal plant.
    design : Design, YawDamper or callable
        The yaw damper, possibly scheduled on ``(fill, dihedral)``.  A callable
        ``damper_fn(fill, dihedral)`` serves the point model (:meth:`point`,
        :meth:`state_matrix`) only: :meth:`pieces` refuses it, since only a Design's schedule
        tables can be enclosed over a cell.
    tanks : tuple of str
        Tanks whose fill, damping, factors and axis offset are the box parameters (default
        the design envelope's, else the inboard main pair).
    formulation : {"consistent", "abzug1996"}
    merge_pairs : bool
        Passed to :func:`yawdamper.slosh.element_dynamics`.
    """

    plant: Plant
    design: DesignLike
    tanks: tuple[str, ...] = ("inboard_main",)
    formulation: Formulation = "consistent"
    merge_pairs: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(self, "tanks", tuple(self.tanks))
        for t in self.tanks:
            try:
                self.plant.tank(t)
            except KeyError as exc:
                raise InputError(str(exc), key="tanks", value=t) from None
        if self.formulation not in ("consistent", "abzug1996"):
            raise InputError("formulation must be 'consistent' or 'abzug1996'", key="formulation",
                             value=self.formulation)
        resolve_damper(self.design)

    @property
    def damper_fn(self) -> DamperFn:
        """``damper_fn(fill, dihedral)``."""
        return resolve_damper(self.design)

    # -- nominal values and points ------------------------------------------------------------
    def nominal(self, name: str) -> float:
        """Nominal value of parameter ``name`` (SI)."""
        if name in DERIVATIVE_NAMES:
            return 1.0
        table = self._nominals
        if name == "servo_natural_frequency":
            return _second_order_servo(self.damper_fn(table["fill"], table["dihedral"])).natural_frequency
        if name not in table:
            raise InputError("unknown parameter", key="box.names", value=name)
        return table[name]

    @property
    def _nominals(self) -> dict[str, float]:
        cached = self.__dict__.get("_nominal_table")
        if cached is None:
            t = self.plant.tank(self.tanks[0])
            dih = table_dih(self.plant)
            cached = {"fill": t.fill, "dihedral": dih, "slosh_damping": t.damping,
                      "slosh_frequency_factor": t.frequency_factor, "slosh_mass_factor": t.mass_factor,
                      "tank_axis_offset": 0.0, "gain_factor": 1.0}
            object.__setattr__(self, "_nominal_table", cached)
        return cached

    def values(self, names: Sequence[str], theta: Sequence[float]) -> dict[str, float]:
        """Every parameter at ``theta`` (nominal where ``names`` does not give it)."""
        check_plant_parameters(names)
        vals = dict(zip(names, (float(v) for v in theta), strict=True))
        for n in ("fill", "dihedral"):
            vals.setdefault(n, self.nominal(n))
        return vals

    def plant_point(self, values: Mapping[str, float]) -> Plant:
        """The plant at parameter values (floats): envelope point and plant uncertainties.

        Derivative factors are not applied here (they change only the aerodynamic rows; see
        :meth:`pencil`); servo and gain parameters belong to the damper (:meth:`damper_point`).
        """
        p = envelope_plant_at(self.plant, float(values["fill"]), float(values["dihedral"]), self.tanks)
        ch: dict[str, float] = {}
        if "slosh_damping" in values:
            ch["damping"] = values["slosh_damping"]
        if "slosh_frequency_factor" in values:
            ch["frequency_factor"] = values["slosh_frequency_factor"]
        if "slosh_mass_factor" in values:
            ch["mass_factor"] = values["slosh_mass_factor"]
        for name in self.tanks:
            t = p.tank(name)
            c = dict(ch)
            if "tank_axis_offset" in values:
                c["x_centroid"] = t.x_centroid + values["tank_axis_offset"] / math.cos(t.sweep)
            if c:
                p = with_tank(p, name, **c)
        return p

    def damper_point(self, values: Mapping[str, float]) -> YawDamper:
        """The design's damper at parameter values (scheduled gain, gain factor, servo)."""
        d = self.damper_fn(float(values["fill"]), float(values["dihedral"]))
        if "gain_factor" in values:
            d = replace(d, gain=d.gain * values["gain_factor"])
        if "servo_natural_frequency" in values:
            d = replace(d, servo=replace(_second_order_servo(d), natural_frequency=values["servo_natural_frequency"]))
        return d

    def structure_at(self, values: Mapping[str, float]) -> Structure:
        """Names of the sloshing elements at a point (the state structure).

        The decision of :func:`yawdamper.slosh_elements` (empty or full tanks never slosh;
        gravity holds the fuel where :func:`yawdamper.slosh.fixity_margin` is negative), taken
        on the tank values directly (tested equal to ``slosh_elements`` of :meth:`plant_point`).
        """
        vals: dict[str, Real] = dict(values)
        vals["sqrt_fill"] = math.sqrt(values["fill"])
        th = self.plant.flight.theta0
        out: list[str] = []
        for t in self.plant.tanks:
            tv = self._tank_values(vals, t.name)
            fill = float(tv.sqrt_fill) ** 2 if t.name in self.tanks else t.fill
            if fill <= 0.0 or fill >= 1.0:
                continue
            if float(fixity_margin(t, tv, th, self.plant.slosh)) < 0.0:
                continue
            out += [e.name for e in element_dynamics(t, tv, th, self.plant.slosh, merge_pairs=self.merge_pairs)]
        return tuple(out)

    # -- the pencil -----------------------------------------------------------------------------
    def _tank_values(self, values: Mapping[str, Real], tank_name: str) -> TankValues:
        t = self.plant.tank(tank_name)
        base = TankValues.of(t)
        dih = values.get("dihedral", base.dihedral) if t.placement != "center" else base.dihedral
        if tank_name not in self.tanks:
            return replace(base, dihedral=dih)
        x = base.x_centroid
        if "tank_axis_offset" in values:
            x = x + values["tank_axis_offset"] / math.cos(t.sweep)
        return TankValues(sqrt_fill=values.get("sqrt_fill", base.sqrt_fill), dihedral=dih,
                          damping=values.get("slosh_damping", base.damping),
                          frequency_factor=values.get("slosh_frequency_factor", base.frequency_factor),
                          mass_factor=values.get("slosh_mass_factor", base.mass_factor), x_centroid=x,
                          stiffness_factor=values.get("slosh_stiffness_factor"),
                          damping_factor=values.get("slosh_damping_factor"))

    def elements(self, values: Mapping[str, Real], structure: Structure,
                 small_fill: bool = False) -> tuple[ElementDynamics, ...]:
        """The sloshing elements of ``structure`` at ``values`` (floats or intervals)."""
        th = self.plant.flight.theta0
        out = []
        for t in self.plant.tanks:
            for el in element_dynamics(t, self._tank_values(values, t.name), th, self.plant.slosh,
                                       merge_pairs=self.merge_pairs,
                                       small_fill=small_fill and t.name in self.tanks):
                if el.name in structure:
                    key = ELEMENT_KEYS[0] + el.name
                    if key in values:  # the element coordinates of pieces(): mass, omega^2, 2 zeta omega
                        mk = values[key]
                        el = replace(el, mass=mk, gravity_mass=mk, stiffness=values[ELEMENT_KEYS[1] + el.name],
                                     damping_coefficient=values[ELEMENT_KEYS[2] + el.name])
                    out.append(el)
        if len(out) != len(structure):
            raise InputError("structure names an element the plant does not have", key="structure",
                             value=structure)
        return tuple(out)

    def pencil(self, values: Mapping[str, Real], structure: Structure, *, gain: Real, washout: Real,
               servo_damping: float, small_fill: bool = False
               ) -> tuple[np.ndarray, np.ndarray, tuple[str, ...], frozenset[str]]:
        """Closed-loop ``(E, A)`` at ``values`` (floats or intervals), heading removed if decoupled.

        Parameters
        ----------
        values : mapping
            ``sqrt_fill``, ``dihedral``, and any uncertain parameters of :data:`.box.PARAMETERS`
            (but ``fill`` and ``gain_factor``: the fill enters as ``sqrt_fill`` and the gain as
            ``gain``).
        structure : tuple of str
            Sloshing elements to model.
        gain : float or Interval
            Yaw damper gain, CR-2144 convention [s] (scheduled value times any gain factor).
        washout : float or Interval
            Washout frequency [1/s].
        servo_damping : float
            Damping ratio of the second-order servo (unused for another actuator, whose own block
            is taken, as are the damper's delay and sensor blocks).
        small_fill : bool
            The fill-scaled form of the envelope tanks' elements (see
            :class:`yawdamper.slosh.ElementDynamics`).

        Returns
        -------
        E, A : ndarray (float, or object arrays of intervals)
        states : tuple of str
        fuel_states : frozenset of str
            States of fill-scaled elements (empty unless ``small_fill``).
        """
        els = self.elements(values, structure, small_fill)
        factors = {k: v for k, v in values.items() if k in DERIVATIVE_NAMES}
        if self.formulation == "consistent":
            derivs = scaled_derivatives(self.plant, factors) if factors else None
            Ep, Ap, Bp = consistent_descriptor(self.plant, els, derivs)
        else:
            if factors:
                raise InputError("derivative uncertainty is not available for the published (abzug1996) model",
                                 key="box.names", value=sorted(factors))
            Ep, Ap, Bp = abzug1996_matrices(self.plant, els)
        states = ["beta", "phi", "p", "psi", "r"] + [s for el in els for s in (f"e_{el.name}", f"edot_{el.name}")]
        ipsi = 3
        col = [Ap[i, ipsi] for i in range(Ap.shape[0]) if i != ipsi]
        ecol = [Ep[i, ipsi] for i in range(Ep.shape[0]) if i != ipsi] + [Ep[ipsi, j] for j in range(Ep.shape[1])
                                                                       if j != ipsi]
        if all(_is_zero(v) for v in col + ecol):
            keep = [i for i in range(len(states)) if i != ipsi]
            Ep, Ap, Bp = Ep[np.ix_(keep, keep)], Ap[np.ix_(keep, keep)], Bp[keep]
            states = [states[i] for i in keep]
        ir = states.index("r")
        n = len(states)
        Cr = np.zeros(n)
        Cr[ir] = 1.0
        wn = values.get("servo_natural_frequency", None)
        damper = self.damper_fn(self.nominal("fill"), self.nominal("dihedral"))
        # the damper's own chains (delay, any actuator, sensor: yawdamper.loop), with the second-order
        # servo's block and the washout rebuilt from the values (floats or intervals)
        servo = None
        if isinstance(damper.servo, RudderServo) or wn is not None:
            sv = _second_order_servo(damper)  # an uncertain frequency needs the second-order servo
            wn = sv.natural_frequency if wn is None else wn
            servo = (second_order_block(wn, servo_damping), ("delta_r", "delta_r_rate"))  # type: ignore[arg-type]
        cmd = damper.command_blocks(servo=servo)
        meas = damper.measurement_blocks(washout=washout_block(washout))  # type: ignore[arg-type]
        parts = assemble(Ap, Bp[:, 1], Cr, damper, Ep=Ep, plant_states=states, command=cmd, measurement=meas)
        A = parts.A0 + np.outer(parts.b, parts.c) * gain
        E = parts.E
        assert E is not None
        fuel = frozenset(s for el in els if small_fill and el.tank in self.tanks
                         for s in (f"e_{el.name}", f"edot_{el.name}"))
        return E, A, tuple(parts.states), fuel

    def state_space(self, values: Mapping[str, Real], structure: Structure, *, gain: Real, washout: Real,
                    servo_damping: float, small_fill: bool = False
                    ) -> tuple[np.ndarray, tuple[str, ...], frozenset[str]]:
        """The closed-loop state matrix ``E^-1 A`` of :meth:`pencil` (floats or intervals).

        Rows of ``E`` that are unit vectors (kinematics, servo, washout) are taken as they
        are; the coupled block of the dynamic rows (side force, moments, fuel) is eliminated
        with :func:`yawdamper.interval.solve` (a fixed pivot order, so that on intervals the
        result encloses ``E^-1 A`` for every pencil of the enclosure).
        """
        E, A, states, fuel = self.pencil(values, structure, gain=gain, washout=washout,
                                         servo_damping=servo_damping, small_fill=small_fill)
        if E.dtype != object and np.asarray(A).dtype != object:
            return np.linalg.solve(np.asarray(E, dtype=float), np.asarray(A, dtype=float)), states, fuel
        unit, dyn = unit_rows(E)
        out = np.array(A, dtype=object)
        if dyn:
            out[dyn] = solve(E[np.ix_(dyn, dyn)], dynamic_rhs(E, A, unit, dyn))
        return out, states, fuel

    def state_matrix(self, values: Mapping[str, float], structure: Structure | None = None
                     ) -> tuple[np.ndarray, tuple[str, ...]]:
        """The closed-loop state matrix ``E^-1 A`` at a point (floats; the actual structure by default)."""
        s = self.structure_at(values) if structure is None else structure
        d = self.damper_point(values)
        vals = _model_values(values)
        A, states, _ = self.state_space(vals, s, gain=d.gain, washout=d.washout, servo_damping=_servo_damping(d))
        return np.asarray(A, dtype=float), states

    # -- what the branch and bound encloses -------------------------------------------------------
    def point(self, names: Sequence[str], theta: Sequence[float]) -> tuple[np.ndarray, tuple[str, ...]]:
        """The state matrix at a point (actual structure, the schedule's gain)."""
        return self.state_matrix(self.values(names, theta))

    def coordinate_values(self, names: Sequence[str], theta: Sequence[float], structure: Structure
                          ) -> dict[str, float]:
        """Where a point of a box lies in the coordinates of :meth:`pieces` (its image, by name).

        ``sqrt_fill``, the dihedral and the other parameters, the loop gain ``gain`` (scheduled
        gain times any gain factor) and ``washout``, the product coordinates and the element
        coordinates of ``structure``: every name a piece's enclosure may use.  For tests and
        users checking an enclosure against the point model (the oracle of
        ``tests/test_element_coordinates.py``).
        """
        vals = self.values(names, theta)
        d = self.damper_point(vals)
        plain = _model_values(vals)
        out = {k: float(v) for k, v in plain.items()}
        if "gain_factor" in vals:
            out["gain_factor"] = float(vals["gain_factor"])
        out["gain"], out["washout"] = float(d.gain), float(d.washout)
        f = vals.get("slosh_frequency_factor")
        z = vals.get("slosh_damping")
        if f is not None and z is not None:
            out["slosh_stiffness_factor"], out["slosh_damping_factor"] = f * f, z * f
        for el in self.elements(plain, structure):
            out[ELEMENT_KEYS[0] + el.name] = float(el.mass)
            out[ELEMENT_KEYS[1] + el.name] = float(el.stiffness)
            out[ELEMENT_KEYS[2] + el.name] = float(el.damping_coefficient)
        return out

    def pieces(self, box: ParameterBox, small_fill: bool = False, fill_scaled: bool = False,
               structures: Sequence[Structure] | None = None, element_coordinates: bool = False) -> list[CellPiece]:
        """One :class:`CellPiece` per structure that can occur in ``box``.

        Parameters
        ----------
        box : ParameterBox
        small_fill : bool
            The criterion is a decay bound ``Re < sigma`` with ``sigma >= 0``: cells that touch
            an empty envelope tank use the fill-scaled form with a block-diagonal Lyapunov
            matrix (see :mod:`.bnb`).
        fill_scaled : bool
            Every sloshing structure in the fill-scaled form, wherever the cell lies (for the
            determinant test of :mod:`.aperiodic`).  The form is a congruence of the state
            matrix, ``S^-1 H S^-1`` with ``H`` similar to it and ``S = diag(I, fill^(1/4) I)``
            on the fuel states (:mod:`.bnb`): it keeps the sign of the determinant, not the
            eigenvalues.
        structures : sequence of tuple of str, optional
            These structures instead of :meth:`candidate_structures` (each family extended
            smoothly over the box).
        element_coordinates : bool
            Sloshing pieces away from an empty tank in the element coordinates
            (:meth:`_element_coordinates`; the mu route of :mod:`.envelope_mu` takes them); else
            in the box's own (the certificate maps).
        """
        check_plant_parameters(box.names)
        if not isinstance(self.design, Design | YawDamper):
            # the damper would be frozen at the box's centre: no enclosure of the cell's family
            raise InputError("a callable damper schedule cannot be enclosed over a cell; give a Design (its "
                             "[schedule] tables are) or a fixed YawDamper", key="design",
                             value=type(self.design).__name__)
        coords, fixed, weights = box_coordinates(box)
        gain, washout = self.schedule_ranges(box)
        for key, rng in (("gain", gain), ("washout", washout)):
            if rng is None:
                continue
            if rng.half_width > 0:
                coords.append(Coordinate(key, rng.centre, rng.half_width))
                weights[key] = tuple(v / rng.half_width for v in rng.variation)
            else:
                fixed[key] = rng.centre
        base, base_weights = list(coords), dict(weights)
        coords = product_coordinates(coords, weights)
        centre = self.values(box.names, tuple(box.point(np.zeros(len(box.names)))))
        d0 = self.damper_fn(centre["fill"], centre["dihedral"])  # the unscheduled part
        lo_fill = box.value("fill", self.nominal("fill"))[0]
        out = []
        for s in (self.candidate_structures(box) if structures is None else structures):
            els = self.elements({"sqrt_fill": 0.5, "dihedral": centre["dihedral"]}, s)
            fuel = {x for el in els if el.tank in self.tanks for x in (f"e_{el.name}", f"edot_{el.name}")}
            small = (((small_fill and lo_fill <= 0.0) or fill_scaled) and bool(fuel)
                     and self.plant.slosh.frequency_model != "eq15" and self.formulation == "consistent")
            ec = None
            if not small and fuel and element_coordinates and ELEMENT_COORDINATES and self.formulation == "consistent":
                ec = self._element_coordinates(s, base, fixed, base_weights)
            if ec is not None:
                pc, pw = ec
                fn = _StructureFn(self, s, False, d0.gain, d0.washout, _servo_damping(d0))
                out.append(CellPiece(s, fn, tuple(pc), dict(fixed), None, pw, (self.reference_scale(s),), "element"))
                continue
            fn = _StructureFn(self, s, small, d0.gain, d0.washout, _servo_damping(d0))
            blocks = None
            if small:
                _, states = fn({**fixed, **{c.name: c.centre for c in coords}})
                blocks = (tuple(i for i, x in enumerate(states) if x not in fuel),
                          tuple(i for i, x in enumerate(states) if x in fuel))
            out.append(CellPiece(s, fn, tuple(coords), dict(fixed), blocks, dict(weights),
                                 (self.reference_scale(s, small),), "small-fill" if small else ""))
        return out

    def _element_coordinates(self, structure: Structure, coords: list[Coordinate], fixed: Mapping[str, Real],
                             weights: dict[str, tuple[float, ...]]
                             ) -> tuple[list[Coordinate], dict[str, tuple[float, ...]]] | None:
        """The element coordinates of a sloshing piece (None where a sloshing mass can be 0).

        In the consistent model the fill and the slosh frequency, damping and mass factors reach
        the closed loop only through each envelope element's sloshing mass ``m``, ``omega^2`` and
        ``2 zeta omega`` (:func:`yawdamper.slosh.element_dynamics`; the axis and the centre depend
        on the dihedral and the tank offset, which stay coordinates).  These three become the
        cell's coordinates, over their interval enclosures on the cell: a superset of the cell's
        image, so a proof over it covers the cell.  The pencil ``(E, A)`` is affine in them
        (:func:`yawdamper.lateral.consistent_descriptor`); what remains of the mean value form's
        remainder is the elimination of ``E`` (products ``m omega^2``, ``m zeta omega`` in the
        airframe rows).  The fill's curvature and its interactions with the factors, the largest
        shares at the lightly damped slosh resonance, become real parameters of the LFT instead
        (on the scheduled design's cell fill 0.375..0.5, dihedral -2..-1.18 deg at ``k = 1``: a
        remainder norm of 0.045 against 0.072 with :func:`product_coordinates` alone and 0.38 with
        the factors themselves).  The superset forgets how ``m`` and ``omega^2`` move together
        with the fill, which the spiral's ``det(-A)`` feels; the low band's determinant cover
        (:mod:`.envelope_mu`) therefore tests ``det`` on the cell itself.  Each new coordinate's
        split weights are those of the coordinates it came from, by their shares of its width
        (interval gradients).
        """
        k = len(coords)
        # fixed values as point intervals (as enclose() takes them): what depends on them alone is
        # then enclosed too, not computed in floats
        vals: dict[str, Real] = {key: Interval(v, v) if isinstance(v, float | int) else v for key, v in fixed.items()}
        for i, c in enumerate(coords):
            vals[c.name] = Interval.variable(_down(c.centre - c.half_width), _up(c.centre + c.half_width), i, k)
        for key in ("sqrt_fill", "dihedral"):
            if key not in vals:
                nom = math.sqrt(self.nominal("fill")) if key == "sqrt_fill" else self.nominal("dihedral")
                vals[key] = Interval(nom, nom)
        drop = {"sqrt_fill", "slosh_frequency_factor", "slosh_damping", "slosh_mass_factor"}
        out = [c for c in coords if c.name not in drop]
        w_out = {key: v for key, v in weights.items() if key not in drop}
        for el in self.elements(vals, structure):
            if el.tank not in self.tanks:
                continue
            for key, v in zip(ELEMENT_KEYS, (el.mass, el.stiffness, el.damping_coefficient), strict=True):
                lo, hi = (v.lo, v.hi) if isinstance(v, Interval) else (float(v), float(v))
                if key == ELEMENT_KEYS[0] and not lo > 0.0:
                    return None
                if not (math.isfinite(lo) and math.isfinite(hi)):
                    return None
                out.append(Coordinate.covering(key + el.name, _down(lo), _up(hi)))
                shares = [(coords[i].name, max(abs(a), abs(b)) * coords[i].half_width)
                          for i, (a, b) in enumerate(v.grad)] if isinstance(v, Interval) and v.grad else []
                w_out[key + el.name] = _spread_weights(shares, weights)
        return product_coordinates(out, w_out), w_out

    def reference_scale(self, structure: Structure, small_fill: bool = False) -> np.ndarray:
        """State balancing of ``structure`` at the nominal point with the envelope tanks half full.

        Balancing each cell at its own centre would blow up the weakly coupled slosh states of
        a near-empty tank (and with them the remainder's norm); any fixed diagonal similarity
        is valid, so :func:`~.enclosure.enclose` takes the better of this and the centre's.
        """
        d0 = self.damper_fn(self.nominal("fill"), self.nominal("dihedral"))
        fn = _StructureFn(self, structure, small_fill, d0.gain, d0.washout, _servo_damping(d0))
        A, _ = fn({"sqrt_fill": math.sqrt(0.5), "dihedral": self.nominal("dihedral")})
        return balance_scale(np.asarray(A, dtype=float))

    # -- ranges over a cell ----------------------------------------------------------------------
    def schedule_ranges(self, box: ParameterBox) -> tuple[GainRange | None, GainRange | None]:
        """Ranges of the scheduled gain and washout over ``box`` (None: not scheduled)."""
        d = self.design
        nom = (self.nominal("fill"), self.nominal("dihedral"))
        if not isinstance(d, Design) or d.schedule is None:
            return None, None
        s = d.schedule
        g = _table_range(s.gain, s.fill, s.dihedral, box, s.gain_at, nom)
        w = None
        if s.washout is not None:
            w = _table_range(s.washout, s.fill, s.dihedral, box, s.washout_at, nom)
        return g, w

    def candidate_structures(self, box: ParameterBox) -> tuple[Structure, ...]:
        """Every state structure that can occur in ``box`` (rigorous; see the module docstring)."""
        vals = self._interval_values(box)
        th = self.plant.flight.theta0
        per_tank: list[list[tuple[str, ...]]] = []
        for t in self.plant.tanks:
            tv = self._tank_values(vals, t.name)
            sf = tv.sqrt_fill
            flo, fhi = (sf.lo ** 2, sf.hi ** 2) if isinstance(sf, Interval) else (sf * sf, sf * sf)
            if fhi <= 0.0:
                continue  # always empty
            names = tuple(e.name for e in element_dynamics(t, TankValues.of(t), th, self.plant.slosh,
                                                           merge_pairs=self.merge_pairs))
            m = fixity_margin(t, tv, th, self.plant.slosh)
            mlo, mhi = (m.lo, m.hi) if isinstance(m, Interval) else (m, m)
            can_slosh = fhi > 0.0 and flo < 1.0 and mhi >= 0.0
            can_fix = flo <= 0.0 or fhi >= 1.0 or mlo < 0.0
            opts = ([names] if can_slosh else []) + ([()] if can_fix else [])
            per_tank.append(opts)
        out = {tuple(n for part in combo for n in part) for combo in itertools.product(*per_tank)}
        return tuple(sorted(out, key=lambda s: (len(s), s)))

    def _interval_values(self, box: ParameterBox) -> dict[str, Real]:
        vals: dict[str, Real] = {}
        for i, n in enumerate(box.names):
            lo, hi = box.coordinate_bounds(i)
            key = "sqrt_fill" if n == "fill" else n
            vals[key] = Interval(lo, hi) if hi > lo else lo
        if "sqrt_fill" not in vals:
            vals["sqrt_fill"] = math.sqrt(self.nominal("fill"))
        return vals


def _second_order_servo(d: YawDamper) -> RudderServo:
    """The damper's second-order servo (the one ``servo_natural_frequency`` applies to)."""
    if not isinstance(d.servo, RudderServo):
        raise InputError(f"servo_natural_frequency is a parameter of the second-order servo; this design's "
                         f"actuator is {d.servo.kind.replace('_', '-')}", key="servo_natural_frequency",
                         value=d.servo.describe())
    return d.servo


def _servo_damping(d: YawDamper) -> float:
    """Damping of the second-order servo (NaN for another actuator: :meth:`ClosedLoopFamily.pencil`
    then takes the damper's own actuator block)."""
    return d.servo.damping if isinstance(d.servo, RudderServo) else math.nan


class _StructureFn:
    """``values -> (state matrix, states)`` of one structure (picklable)."""

    def __init__(self, family: ClosedLoopFamily, structure: Structure, small_fill: bool, gain: float,
                 washout: float, servo_damping: float) -> None:
        self.family, self.structure, self.small_fill = family, structure, small_fill
        self.gain, self.washout, self.servo_damping = gain, washout, servo_damping

    def _arguments(self, values: Mapping[str, Real]) -> tuple[dict[str, Real], Real, Real]:
        vals = dict(values)
        g = vals.pop("gain", self.gain)
        w = vals.pop("washout", self.washout)
        gf = vals.pop("gain_factor", None)
        if gf is not None:
            g = g * gf
        vals.setdefault("sqrt_fill", math.sqrt(self.family.nominal("fill")))
        vals.setdefault("dihedral", self.family.nominal("dihedral"))
        return vals, g, w

    def __call__(self, values: Mapping[str, Real]) -> tuple[np.ndarray, tuple[str, ...]]:
        vals, g, w = self._arguments(values)
        A, states, _ = self.family.state_space(vals, self.structure, gain=g, washout=w,
                                               servo_damping=self.servo_damping, small_fill=self.small_fill)
        return A, states

    def pencil(self, values: Mapping[str, Real]) -> tuple[np.ndarray, np.ndarray, tuple[str, ...]]:
        """The closed-loop ``(E, A)`` of :meth:`ClosedLoopFamily.pencil` at ``values``."""
        vals, g, w = self._arguments(values)
        E, A, states, _ = self.family.pencil(vals, self.structure, gain=g, washout=w,
                                             servo_damping=self.servo_damping, small_fill=self.small_fill)
        return E, A, states


class DescriptorFn:
    """``values -> ([X E; X A] with the unit rows eliminated, states)``: a pencil premultiplied by a fixed matrix.

    With the unit rows of ``E`` (kinematics, servo, washout: ``xdot_u = A_u x``) and the dynamic
    rows ``E_du xdot_u + E_dd xdot_d = A_d x``, the closed loop is ``Et xdot = At x`` with
    ``Et = [I 0; 0 X E_dd]`` and ``At = [A_u; X (A_d - E_du A_u)]`` for any invertible ``X``
    (here the float inverse of ``E_dd`` at the cell's centre, so ``Et`` is near the identity).
    The state matrix is ``Et^-1 At`` as :meth:`ClosedLoopFamily.state_space` eliminates it, but
    ``Et`` and ``At`` are enclosed apart, without the division: in the element coordinates both
    are affine in ``m``, ``omega^2`` and ``2 zeta omega``, so the mean value form of the pair has
    no remainder from them (:func:`~.cell_lft.descriptor_lft` builds the LFT of the pair).
    Returns the ``2n x n`` stack ``[Et; At]`` (picklable).
    """

    def __init__(self, fn: _StructureFn, centre: Mapping[str, float]) -> None:
        self.fn = fn
        E, _A, _ = fn.pencil(centre)
        E = np.asarray(E, dtype=float)
        self.unit, self.dyn = unit_rows(E)
        self.X = np.linalg.inv(E[np.ix_(self.dyn, self.dyn)]) if self.dyn else np.zeros((0, 0))

    def __call__(self, values: Mapping[str, Real]) -> tuple[np.ndarray, tuple[str, ...]]:
        E, A, states = self.fn.pencil(values)
        E, A = np.array(E, dtype=object), np.array(A, dtype=object)
        unit, dyn = unit_rows(E)
        if unit != self.unit:
            raise RuntimeError("the pencil's unit rows over the cell are not those of its centre")
        n = E.shape[0]
        Et = np.zeros((n, n), dtype=object)
        At = A.copy()
        for i in unit:
            Et[i, i] = 1.0
        if dyn:
            Et[np.ix_(dyn, dyn)] = self.X @ E[np.ix_(dyn, dyn)]
            At[dyn] = self.X @ dynamic_rhs(E, A, unit, dyn)
        return np.vstack([Et, At]), states


def unit_rows(E: np.ndarray) -> tuple[list[int], list[int]]:
    """The rows of a pencil's ``E`` that are unit vectors (kinematics, servo, washout), and the others.

    Floats or intervals: a row counts as unit only where its diagonal is exactly one and the
    rest exactly zero (over every point of an interval).
    """
    n = E.shape[0]
    unit = [i for i in range(n) if _is_one(E[i, i]) and all(_is_zero(E[i, j]) for j in range(n) if j != i)]
    return unit, [i for i in range(n) if i not in unit]


def dynamic_rhs(E: np.ndarray, A: np.ndarray, unit: Sequence[int], dyn: Sequence[int]) -> np.ndarray:
    """``A_d - E_du A_u``: the dynamic rows' right-hand side once ``xdot_u = A_u x`` (the unit rows) is substituted.

    ``E_dd xdot_d + E_du xdot_u = A_d x`` becomes ``E_dd xdot_d = (A_d - E_du A_u) x``.
    """
    rhs = A[list(dyn)]
    if any(not _is_zero(E[i, j]) for i in dyn for j in unit):
        rhs = rhs - E[np.ix_(list(dyn), list(unit))] @ A[list(unit)]
    return rhs


@dataclass(frozen=True)
class CustomFamily:
    """A hand-built family ``A(values)`` over a box (tests, oracles, user models).

    Parameters
    ----------
    fn : callable
        ``values -> state matrix``, where ``values`` maps the box's parameter names (``fill``
        as ``sqrt_fill``) to floats or :class:`yawdamper.interval.Interval` numbers; written
        with operators and the functions of :mod:`yawdamper.interval` so that it runs on both.
    states : tuple of str
    name : str
    """

    fn: Callable[[Mapping[str, Real]], np.ndarray]
    states: tuple[str, ...]
    name: str = "custom"
    formulation: str = "custom"

    def _call(self, values: Mapping[str, Real]) -> tuple[np.ndarray, tuple[str, ...]]:
        return np.asarray(self.fn(values)), self.states

    def point(self, names: Sequence[str], theta: Sequence[float]) -> tuple[np.ndarray, tuple[str, ...]]:
        """The matrix at a point (floats)."""
        vals: dict[str, Real] = {}
        for n, v in zip(names, theta, strict=True):
            vals["sqrt_fill" if n == "fill" else n] = math.sqrt(v) if n == "fill" else float(v)
        return np.asarray(self.fn(vals), dtype=float), self.states

    def pieces(self, box: ParameterBox, small_fill: bool = False, fill_scaled: bool = False) -> list[CellPiece]:
        """One piece: the whole family (``small_fill`` and ``fill_scaled`` have no meaning here)."""
        coords, fixed, weights = box_coordinates(box)
        return [CellPiece((), self._call, tuple(coords), fixed, None, weights)]


def table_dih(plant: Plant) -> float:
    """The dihedral of the plant's first wing tank [rad] (0 without wing tanks)."""
    wing = [t for t in plant.tanks if t.placement != "center"]
    return wing[0].dihedral if wing else 0.0


def _is_one(v: object) -> bool:
    if isinstance(v, Interval):
        return v.lo == 1.0 and v.hi == 1.0
    return float(v) == 1.0  # type: ignore[arg-type]


def _is_zero(v: object) -> bool:
    if isinstance(v, Interval):
        return v.is_zero()
    return float(v) == 0.0  # type: ignore[arg-type]
