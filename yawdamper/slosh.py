"""Slosh parameters from tank geometry and fuel fraction.

Each partially filled tank is a point mass sliding along the tank's long axis with a
spring and a damper (Abzug 1996, "Fuel Slosh Model").  This module turns a
:class:`~yawdamper.plant.Tank` into :class:`SloshElement` records: axis, position,
sloshing mass, frequency, damping, steady fuel shift and travel range, and decides
whether gravity holds the fuel at a tank end (no slosh mode).

Sign convention: the slosh coordinate ``e`` of every tank is positive towards the
airplane's right (+y), as in Abzug (1996) eq. 3, so that a mirrored left/right pair
has identical lateral coupling terms.  The tank axis unit vector ``u`` therefore always
has ``u_y > 0``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .errors import InputError
from .interval import Interval, Real, absolute, cos, hull, sin, sqrt, square, tanhc
from .limits import Limit, check_int, check_real, check_type
from .plant import Plant, SloshOptions, Tank
from .units import g0

#: Tank lengths and fuel depths the slosh formulas accept [m]: a micrometre to 10 km covers every tank
#: (and a test rig); beyond, ``pi / a`` and ``tanh`` overflow or underflow to NaN.
_LENGTH = Limit(1e-6, 1e4, "m")
_DEPTH = Limit(0.0, 1e4, "m")


def frequency_per_sqrt_depth(length: Real, depth: Real, model: str = "exact", g: float = g0) -> Real:
    """``omega / sqrt(depth)`` of the first slosh mode for the shallow-water models [rad/s/sqrt(m)].

    ``"eq14"``: ``(pi / a) sqrt(g)`` (Abzug 1996 eq. 14); ``"exact"``:
    ``(pi / a) sqrt(g tanhc(pi d / a))`` with ``tanhc(x) = tanh(x)/x``, which is
    ``omega^2 = (pi g / a) tanh(pi d / a)`` (Graham & Rodriguez 1952) written so that it stays
    smooth as the depth goes to 0.  Works on floats and on intervals.
    """
    if model == "eq14":
        return math.pi * math.sqrt(g) / length  # Abzug (1996) eq. 14
    if model == "exact":
        return math.pi / length * sqrt(g * tanhc(math.pi * depth / length))
    raise InputError(f"frequency model {model!r} has no sqrt(depth) form; expected 'eq14' or 'exact'",
                     key="frequency_model", value=model)


def slosh_frequency(length: float, depth: float, model: str = "exact", g: float = g0) -> float:
    """First-mode slosh frequency of a rectangular tank [rad/s].

    Parameters
    ----------
    length : float
        Tank length ``a`` along the slosh direction [m].
    depth : float
        Fuel depth ``d`` [m].
    model : {"eq14", "eq15", "exact"}
        ``"eq14"``: Abzug (1996) eq. 14 (Lamb), ``omega = (pi / a) sqrt(g d)``, for
        ``d/a << 1``; ``"eq15"``: eq. 15, ``omega = sqrt(pi g / a)``, for ``d/a >> 1``;
        ``"exact"``: ``omega^2 = (pi g / a) tanh(pi d / a)`` (Graham & Rodriguez 1952),
        whose shallow and deep limits are eqs. 14 and 15.
    g : float
        Gravity [m/s^2].
    """
    check_real(length, "length", limit=_LENGTH)
    check_real(depth, "depth", limit=_DEPTH)
    check_real(g, "g", lo=0.0, lo_open=True, unit="m/s^2")
    if model == "eq15":
        return math.sqrt(math.pi * g / length)  # Abzug (1996) eq. 15
    if model not in ("eq14", "exact"):
        raise InputError("unknown frequency model; expected 'eq14', 'eq15' or 'exact'", key="frequency_model",
                         value=model)
    return float(frequency_per_sqrt_depth(length, depth, model, g)) * math.sqrt(depth)


def mass_fraction(length: Real, depth: Real, model: str = "graham_rodriguez") -> Real:
    """Fraction of the fuel mass that sloshes in the first mode (floats or intervals).

    ``"whole"``: 1 (Abzug 1996); ``"graham_rodriguez"``: ``m1 / mF = 8 tanh(pi d/a) / (pi^3 d/a)
    = (8 / pi^2) tanhc(pi d / a)`` (Graham & Rodriguez 1952; Abramson, NASA SP-106, ch. 6),
    which tends to ``8 / pi^2 = 0.81`` for shallow tanks.
    """
    if model == "whole":
        return 1.0
    if model != "graham_rodriguez":
        raise InputError("unknown mass model; expected 'whole' or 'graham_rodriguez'", key="mass_model",
                         value=model)
    return 8.0 / math.pi**2 * tanhc(math.pi * depth / length)


def slosh_mass_fraction(length: float, depth: float, model: str = "graham_rodriguez") -> float:
    """Fraction of the fuel mass that sloshes in the first mode (see :func:`mass_fraction`).

    Parameters
    ----------
    length : float
        Tank length ``a`` [m].
    depth : float
        Fuel depth ``d`` [m].
    model : {"graham_rodriguez", "whole"}
    """
    check_real(length, "length", limit=_LENGTH)
    check_real(depth, "depth", limit=_DEPTH)
    return float(mass_fraction(length, depth, model))


def linear_travel_range(length: Real, fill: Real) -> Real:
    """Largest fuel-centroid shift before the free surface meets the roof or floor [m].

    Parameters
    ----------
    length : float or Interval
        Tank length ``a`` [m].
    fill : float or Interval
        Fill fraction 0..1.

    Notes
    -----
    Box tank of length ``a``: a tilted plane free surface of slope ``s`` shifts the
    centroid by ``s a^2 / (12 d)``.  For ``fill >= 1/2`` the surface meets the roof
    first, at ``a (1 - f) / (6 f)``; below half full it meets the floor first, at
    ``a / 6``.  This is the solid line of Abzug (1996) Fig. 2 for a box (the paper's
    own tank, "a little over 10 %" at three-quarter full, is not a plain box; see
    ``docs/data-provenance.md``).  On an interval of fills the two branches are joined.
    """
    if isinstance(fill, Interval):
        if fill.lo < -1e-12 or fill.hi > 1.0 + 1e-12:
            raise InputError("fill must be within 0..1", key="fill", value=(fill.lo, fill.hi))
        fill = Interval(max(fill.lo, 0.0), min(fill.hi, 1.0))  # the rounding of sqrt(fill)^2
        parts: list[Real] = []
        if fill.lo < 0.5:
            parts.append(length / 6.0)
        if fill.hi >= 0.5:
            f = Interval(max(fill.lo, 0.5), fill.hi)
            parts.append(length * (1.0 - f) / (6.0 * f))
        if fill.lo <= 0.0 or fill.hi >= 1.0:
            parts.append(0.0)
        return hull(parts)
    if not isinstance(length, Interval):
        check_real(length, "length", limit=_LENGTH)
    check_real(fill, "fill", lo=0.0, hi=1.0)
    if fill == 0.0 or fill == 1.0:
        return 0.0
    if fill >= 0.5:
        return length * (1.0 - fill) / (6.0 * fill)
    return length / 6.0


def max_travel_range(length: float, fill: float) -> float:
    """Centroid shift with all fuel against one end (tank on its side) [m]: ``a (1 - f) / 2``.

    The dashed line of Abzug (1996) Fig. 2.

    Parameters
    ----------
    length : float
        Tank length ``a`` [m].
    fill : float
        Fill fraction 0..1.
    """
    check_real(length, "length", limit=_LENGTH)
    check_real(fill, "fill", lo=0.0, hi=1.0)
    return 0.5 * length * (1.0 - fill)


def axis_vector(sweep: Real, dihedral: Real, incidence: Real, side: int) -> tuple[Real, Real, Real]:
    """Unit vector of a tank's slosh axis in body axes, pointing to +y (floats or intervals).

    Abzug (1996) eq. 2 with exact trigonometry and the tank incidence added: the
    outboard direction of a wing panel swept by ``Lambda`` with dihedral ``Gamma`` is
    ``(-sin L cos G, side cos L cos G, -sin G)``; multiplying by ``side`` makes it point
    to +y; the incidence then rotates it nose-up about body y.  For the right wing this
    equals the paper's ``m = (sin Lp, cos Lp, Gp)`` with its signed angles
    ``Lp = -Lambda``, ``Gp = -Gamma``.  ``side = 0`` is a centreline tank (slosh along y).
    """
    if side == 0:
        v: tuple[Real, Real, Real] = (0.0, 1.0, 0.0)
    else:
        cg = cos(dihedral)
        v = (-side * sin(sweep) * cg, cos(sweep) * cg, -side * sin(dihedral))
    ci, si = cos(incidence), sin(incidence)
    return (v[0] * ci + v[2] * si, v[1], -v[0] * si + v[2] * ci)


def tank_axis(tank: Tank, side: int) -> np.ndarray:
    """:func:`axis_vector` of a tank (floats), as an array."""
    s = 0 if tank.placement == "center" else side
    return np.array(axis_vector(tank.sweep, tank.dihedral, tank.incidence, s), dtype=float)


def tank_length(tank: Tank, dihedral: Real | None = None) -> Real:
    """Tank length ``a`` along its axis [m] (``Tank.length``), at another dihedral if given."""
    if tank.placement == "center":
        return 2.0 * tank.outboard_station
    g = tank.dihedral if dihedral is None else dihedral
    return (tank.outboard_station - tank.inboard_station) / (math.cos(tank.sweep) * cos(g))


def gravity_body(theta: float, phi: float = 0.0, g: float = g0) -> np.ndarray:
    """Gravity in body axes for Euler angles ``theta``, ``phi`` [m/s^2]."""
    return g * np.array([-math.sin(theta), math.sin(phi) * math.cos(theta), math.cos(phi) * math.cos(theta)])


@dataclass(frozen=True, slots=True)
class SloshElement:
    """One sloshing mass (a physical tank, or a merged mirrored pair).

    Attributes
    ----------
    name : str
        State suffix: ``e_<name>``, ``edot_<name>``.
    tank : str
        Name of the tank in the plant file.
    side : int
        +1 right wing, -1 left wing, 0 centreline.
    symmetric_pair : bool
        True for a merged mirrored pair: one coordinate ``e = (e_left + e_right) / 2``,
        twice the mass, and no longitudinal coupling (it cancels between the sides).
    fuel_mass, mass : float
        Fuel mass and sloshing mass [kg] (both doubled for a merged pair).
    omega, zeta : float
        Slosh frequency [rad/s] and damping ratio.
    axis : ndarray
        Unit vector of the slosh direction in body axes (+y pointing).
    centre : ndarray
        Tank centre in body axes [m] (the spring's rest point).
    e_steady : float
        Steady fuel shift at the trim attitude, before travel limits [m]
        (Abzug 1996 eq. 16, generalized).
    e_trim : float
        Trim position: ``e_steady`` limited to the travel range [m].
    travel : float
        Half-range of the sloshing mass in which the linear model holds [m]
        (``linear_travel_range`` scaled by fuel mass / sloshing mass).
    travel_end : float
        Half-range to the tank ends (all fuel against a wall) [m].
    fixed : bool
        Gravity holds the fuel at a tank end at the trim attitude: no slosh mode.
    length, depth : float
        Tank length and fuel depth [m].
    dihedral : float
        Dihedral of the tank axis [rad] (the tank's).
    """

    name: str
    tank: str
    side: int
    symmetric_pair: bool
    fuel_mass: float
    mass: float
    omega: float
    zeta: float
    axis: np.ndarray
    centre: np.ndarray
    e_steady: float
    e_trim: float
    travel: float
    travel_end: float
    fixed: bool
    length: float
    depth: float
    dihedral: float = 0.0

    @property
    def position(self) -> np.ndarray:
        """Trim position of the sloshing mass in body axes [m]."""
        return self.centre + self.e_trim * self.axis

    @property
    def steady_shift_ratio(self) -> float:
        """Dimensionless steady shift ``omega^2 e / g`` (Abzug 1996 eq. 16, Fig. 3)."""
        return self.omega**2 * self.e_steady / g0

    @property
    def stiffness(self) -> float:
        """Spring term per unit mass ``omega^2`` [1/s^2]."""
        return self.omega**2

    @property
    def damping_coefficient(self) -> float:
        """Damper term per unit mass ``2 zeta omega`` [1/s]."""
        return 2.0 * self.zeta * self.omega

    @property
    def gravity_mass(self) -> float:
        """Mass whose shift makes the gravity moment (the sloshing mass) [kg]."""
        return self.mass


def steady_fuel_shift(tank: Tank, theta: float, side: int = 1, options: SloshOptions | None = None,
                      phi: float = 0.0) -> tuple[float, float]:
    """Steady-state fuel shift at attitude ``theta`` (Abzug 1996 eq. 16, Fig. 3).

    Generalizes ``omega^2 e / g = -sin(Lp) sin(Theta) + Gp cos(Theta)`` (eq. 16) to exact
    trigonometry, tank incidence and bank angle: ``omega^2 e = u . g_body``.

    Parameters
    ----------
    tank : Tank
    theta : float
        Pitch attitude of the body axes [rad] (the incidence is added by the axis).
    side : {-1, 0, 1}
        +1 right, -1 left wing tank; ignored for a centreline tank (which sloshes along y).
    options : SloshOptions, optional
        Frequency model (defaults to eq. 14).
    phi : float
        Bank angle [rad].

    Returns
    -------
    ratio : float
        ``omega^2 e / g`` [-].
    shift : float
        ``e`` [m], positive to the right.
    """
    check_type(tank, Tank, "tank")
    check_real(theta, "theta", lo=-math.pi, hi=math.pi, unit="rad")
    check_real(phi, "phi", lo=-math.pi, hi=math.pi, unit="rad")
    side = check_int(side, "side", lo=-1, hi=1)
    if options is not None:
        check_type(options, SloshOptions, "options")
    if tank.placement != "center" and side == 0:
        raise InputError("side of a wing tank is -1 (left) or +1 (right); 0 is a centreline tank", key="side",
                         value=side)
    opts = options or SloshOptions()
    u = tank_axis(tank, side)
    ratio = float(u @ gravity_body(theta, phi)) / g0
    if tank.depth <= 0:
        return ratio, 0.0
    core = _core(tank, TankValues.of(tank), side, theta, opts)
    return ratio, ratio * g0 / float(core.omega) ** 2


# -- the physics of one sloshing element, on floats or on intervals ---------------------------
@dataclass(frozen=True)
class TankValues:
    """The tank quantities an analysis may vary, as floats or intervals.

    ``sqrt_fill`` is the square root of the fill fraction: the slosh frequency of
    eqs. 14 and exact is proportional to it, and the sloshing mass to its square, so the
    element's coefficients are smooth in it down to an empty tank.

    Attributes
    ----------
    sqrt_fill, dihedral, damping, frequency_factor, mass_factor, x_centroid : float or Interval
        ``sqrt(fill)`` [-], dihedral [rad], slosh damping ratio [-], factors on frequency and
        sloshing mass [-], body x of the tank centre [m].
    stiffness_factor, damping_factor : float or Interval, optional
        ``frequency_factor**2`` and ``damping * frequency_factor``, given directly (both, or
        neither); they then replace ``frequency_factor`` and ``damping``, which are ignored.
        The element's stiffness ``omega^2`` and damping coefficient ``2 zeta omega`` are
        *affine* in them, which is why the robust proof takes them as its slosh coordinates
        (:meth:`yawdamper.robust.family.ClosedLoopFamily.pieces`).
    """

    sqrt_fill: Real
    dihedral: Real
    damping: Real
    frequency_factor: Real
    mass_factor: Real
    x_centroid: Real
    stiffness_factor: Real | None = None
    damping_factor: Real | None = None

    @classmethod
    def of(cls, tank: Tank) -> TankValues:
        """The tank's own values (floats)."""
        return cls(math.sqrt(tank.fill), tank.dihedral, tank.damping, tank.frequency_factor,
                   tank.mass_factor, tank.x_centroid)


class _Core(NamedTuple):
    length: Real
    fill: Real
    depth: Real
    omega: Real            # slosh frequency [rad/s]
    omega_per_sqrt_fill: Real | None  # omega / sqrt(fill) (None for eq. 15)
    fraction: Real         # sloshing mass / fuel mass
    fuel_mass: Real        # one tank [kg]
    mass: Real             # sloshing mass, one tank [kg]
    mass_per_fill: Real    # sloshing mass / fill [kg]
    axis: tuple[Real, Real, Real]
    centre: tuple[Real, Real, Real]
    u_dot_g: Real          # u . g_body [m/s^2] (Abzug 1996 eq. 16: omega^2 e_steady)
    linear_range: Real     # linear_travel_range of the fuel centroid [m]


def _core(tank: Tank, v: TankValues, side: int, theta: float, opts: SloshOptions) -> _Core:
    """Every slosh quantity of one side of a tank (the one implementation; floats or intervals)."""
    s = 0 if tank.placement == "center" else side
    a = tank_length(tank, v.dihedral)
    fill = square(v.sqrt_fill) if isinstance(v.sqrt_fill, Interval) else v.sqrt_fill * v.sqrt_fill
    depth = fill * tank.height
    # with the product coordinates given, omega here is the frequency at factor 1 (_coefficients)
    ff = 1.0 if v.stiffness_factor is not None else v.frequency_factor
    if opts.frequency_model == "eq15":
        omega = ff * math.sqrt(math.pi * g0) / sqrt(a)  # eq. 15
        per = None
    else:
        # omega = nu sqrt(depth) = nu sqrt(height) sqrt(fill)  (eq. 14, or the exact form)
        per = ff * frequency_per_sqrt_depth(a, depth, opts.frequency_model) * math.sqrt(
            tank.height)
        omega = per * v.sqrt_fill
    frac = v.mass_factor * mass_fraction(a, depth, opts.mass_model)
    per_fill = tank.capacity * tank.fuel_density * frac
    u = axis_vector(tank.sweep, v.dihedral, tank.incidence, s)
    yc = 0.0 if tank.placement == "center" else side * tank.y_centroid
    gb = gravity_body(theta)
    ug = u[0] * gb[0] + u[1] * gb[1] + u[2] * gb[2]
    return _Core(a, fill, depth, omega, per, frac, fill * tank.capacity * tank.fuel_density,
                 per_fill * fill, per_fill, u, (v.x_centroid, yc, tank.z_centroid), ug,
                 linear_travel_range(a, fill))


def _coefficients(v: TankValues, omega: Real) -> tuple[Real, Real]:
    """``(omega^2, 2 zeta omega)`` of ``_core``'s ``omega`` (or ``omega / sqrt(fill)``).

    With ``v.stiffness_factor`` ``S`` and ``v.damping_factor`` ``C`` given, ``omega`` is the
    frequency at factor 1 and the result is ``(S omega^2, 2 C omega)``: the same numbers in
    exact arithmetic (``S = f^2``, ``C = zeta f``), affine in ``S`` and ``C``.
    """
    if v.stiffness_factor is not None:
        if v.damping_factor is None:
            raise InputError("stiffness_factor needs damping_factor", key="damping_factor", value=None)
        return v.stiffness_factor * (omega * omega), 2.0 * v.damping_factor * omega
    return omega * omega, 2.0 * v.damping * omega


def _sides(tank: Tank) -> list[tuple[int, str]]:
    if tank.placement == "pair":
        return [(-1, tank.name + "_left"), (1, tank.name + "_right")]
    if tank.placement == "left":
        return [(-1, tank.name)]
    if tank.placement == "right":
        return [(1, tank.name)]
    return [(0, tank.name)]


def fixity_margin(tank: Tank, values: TankValues, theta: float, options: SloshOptions) -> Real:
    """``travel omega^2 - |u . g|`` [m/s^2], smallest over the tank's sides.

    The fuel sloshes where this is >= 0 (the steady shift ``u . g / omega^2``, Abzug 1996
    eq. 16, lies inside the linear travel range) and ``0 < fill < 1``; gravity holds it at a
    tank end where it is < 0.  Written without a division so that it stays finite for an
    empty tank.  On intervals, an enclosure.
    """
    out: list[Real] = []
    for side, _ in _sides(tank):
        c = _core(tank, values, side, theta, options)
        # travel = linear_range / fraction (the sloshing mass carries the fuel's moment)
        out.append(c.linear_range * _coefficients(values, c.omega)[0] / c.fraction - absolute(c.u_dot_g))
    if not any(isinstance(m, Interval) for m in out):
        return min(float(m) for m in out)
    lo = min(m.lo if isinstance(m, Interval) else m for m in out)
    hi = min(m.hi if isinstance(m, Interval) else m for m in out)
    return Interval(lo, hi)


@dataclass(frozen=True)
class ElementDynamics:
    """What the linear models need of one sloshing element, as floats or intervals.

    Built by :func:`element_dynamics` (and equal to the matching fields of
    :class:`SloshElement` for floats).  With ``small_fill=True`` the coefficients are those of
    the fill-scaled form used near an empty tank by :mod:`yawdamper.robust` (the slosh
    coordinates divided by powers of ``sqrt(fill)``): ``gravity_mass`` is the sloshing mass per
    unit fill and ``stiffness``, ``damping_coefficient`` are ``omega^2`` and ``2 zeta omega``
    divided by ``fill`` and ``sqrt(fill)``.

    Attributes
    ----------
    name, tank : str
    side : int
    symmetric_pair : bool
    mass : float or Interval
        Sloshing mass in the inertial coupling [kg].
    gravity_mass : float or Interval
        Mass whose shift makes the gravity moment [kg] (see above).
    stiffness, damping_coefficient : float or Interval
        ``omega^2`` [1/s^2] and ``2 zeta omega`` [1/s] (see above).
    axis, centre : tuple of 3
        Slosh axis (unit, +y) and tank centre [m] in body axes.
    dihedral : float or Interval
        Dihedral of the tank axis [rad] (Abzug's Gamma in the published eq. 13).
    """

    name: str
    tank: str
    side: int
    symmetric_pair: bool
    mass: Real
    gravity_mass: Real
    stiffness: Real
    damping_coefficient: Real
    axis: tuple[Real, Real, Real]
    centre: tuple[Real, Real, Real]
    dihedral: Real = 0.0


def element_dynamics(tank: Tank, values: TankValues, theta: float, options: SloshOptions, *,
                     merge_pairs: bool = True, small_fill: bool = False) -> tuple[ElementDynamics, ...]:
    """The sloshing elements of one tank at ``values`` (floats or intervals).

    A mirrored pair is one symmetric element with twice the mass (``merge_pairs``; Abzug
    1996, "Reduced Degrees of Freedom"), the right tank's axis and centre.  No fixity
    decision is made here (see :func:`fixity_margin`).

    Parameters
    ----------
    tank : Tank
    values : TankValues
    theta : float
        Pitch attitude [rad].
    options : SloshOptions
    merge_pairs : bool
    small_fill : bool
        Coefficients of the fill-scaled form (see :class:`ElementDynamics`); not for eq. 15.
    """
    if small_fill and options.frequency_model == "eq15":
        raise InputError("the small-fill form needs a frequency that vanishes with the depth (eq14 or exact)",
                         key="frequency_model", value=options.frequency_model)
    sides = _sides(tank)
    pair = merge_pairs and tank.placement == "pair"
    if pair:
        sides = [(1, tank.name)]
    out = []
    for side, name in sides:
        c = _core(tank, values, side, theta, options)
        k = 2.0 if pair else 1.0
        if small_fill:
            per = c.omega_per_sqrt_fill
            assert per is not None  # eq. 15 refused above
            gm, (st, dc) = k * c.mass_per_fill, _coefficients(values, per)
        else:
            gm, (st, dc) = k * c.mass, _coefficients(values, c.omega)
        out.append(ElementDynamics(name=name, tank=tank.name, side=side, symmetric_pair=pair, mass=k * c.mass,
                                   gravity_mass=gm, stiffness=st, damping_coefficient=dc, axis=c.axis,
                                   centre=c.centre, dihedral=values.dihedral))
    return tuple(out)


def slosh_elements(plant: Plant, merge_pairs: bool = True, include_fixed: bool = False,
                   theta: float | None = None) -> tuple[SloshElement, ...]:
    """Sloshing masses of ``plant`` at its trim attitude.

    Parameters
    ----------
    plant : Plant
    merge_pairs : bool
        Merge each mirrored pair (``placement = "pair"``) into one symmetric element
        with twice the mass (Abzug 1996, "Reduced Degrees of Freedom").  The merge is
        exact for the lateral dynamics: the antisymmetric combination does not couple
        with the lateral motion.
    include_fixed : bool
        Also return elements that gravity holds at a tank end (``fixed=True``).
    theta : float, optional
        Pitch attitude [rad]; defaults to ``plant.flight.theta0``.

    Returns
    -------
    tuple of SloshElement
        Empty tanks (fill 0) and full tanks (fill 1) never slosh and are omitted.
    """
    check_type(plant, Plant, "plant", "Plant (yawdamper.load_plant)")
    if theta is not None:
        check_real(theta, "theta", lo=-math.pi, hi=math.pi, unit="rad")
    opts = plant.slosh
    th = plant.flight.theta0 if theta is None else theta
    out: list[SloshElement] = []
    for tank in plant.tanks:
        if tank.fill <= 0.0:
            continue
        vals = TankValues.of(tank)
        elems = []
        for side, name in _sides(tank):
            c = _core(tank, vals, side, th, opts)
            omega, frac = float(c.omega), float(c.fraction)
            travel = float(c.linear_range) / frac
            e_ss = float(c.u_dot_g) / omega**2
            fixed = tank.fill >= 1.0 or abs(e_ss) > travel
            elems.append(SloshElement(name=name, tank=tank.name, side=side, symmetric_pair=False,
                                      fuel_mass=float(c.fuel_mass), mass=float(c.mass), omega=omega,
                                      zeta=tank.damping, axis=np.array(c.axis, dtype=float),
                                      centre=np.array(c.centre, dtype=float), e_steady=e_ss,
                                      e_trim=float(np.clip(e_ss, -travel, travel)), travel=travel,
                                      travel_end=max_travel_range(float(c.length), tank.fill) / frac,
                                      fixed=fixed, length=float(c.length), depth=float(c.depth),
                                      dihedral=tank.dihedral))
        if merge_pairs and tank.placement == "pair":
            left, right = elems
            # The steady shifts of a mirrored pair are mirror images (e_left = -e_right);
            # the symmetric coordinate's trim value is their mean, which is zero.
            elems = [SloshElement(name=tank.name, tank=tank.name, side=1, symmetric_pair=True,
                                  fuel_mass=2 * right.fuel_mass, mass=2 * right.mass, omega=right.omega,
                                  zeta=tank.damping, axis=right.axis, centre=right.centre,
                                  e_steady=right.e_steady, e_trim=right.e_trim, travel=right.travel,
                                  travel_end=right.travel_end, fixed=right.fixed or left.fixed,
                                  length=right.length, depth=right.depth, dihedral=tank.dihedral)]
        out.extend(e for e in elems if include_fixed or not e.fixed)
    return tuple(out)
