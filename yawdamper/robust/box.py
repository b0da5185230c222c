"""Parameter boxes of the LMI maps: the envelope and the declared uncertain parameters.

A box spans fill fraction and dihedral (the design envelope) and, optionally, the uncertain
parameters a design declares (:mod:`yawdamper.design.schema.uncertainty`).  Every parameter has a
name (API), SI bounds and a *coordinate* in which the closed loop is smooth: fill enters
through ``sqrt(fill)`` (the slosh frequency of Abzug 1996 eq. 14 is proportional to it, the
sloshing mass to its square), every other parameter as itself.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from fractions import Fraction

import numpy as np

from ..derivatives import DERIVATIVE_NAMES
from ..errors import InputError

#: Parameters a box may span (SI): fill [-], dihedral [rad], the slosh damping ratio [-],
#: factors on slosh frequency and sloshing mass [-], tank axis offset (change of Abzug's l0) [m],
#: servo natural frequency [rad/s], a factor on the yaw damper gain [-], and factors on the
#: body-axis primed derivatives of CR-2144 Table IX-8 (``"N_beta'"`` ...).
PLANT_PARAMETERS = ("fill", "dihedral", "slosh_damping", "slosh_frequency_factor", "slosh_mass_factor",
                    "tank_axis_offset")
LOOP_PARAMETERS = ("servo_natural_frequency", "gain_factor")
PARAMETERS = PLANT_PARAMETERS + LOOP_PARAMETERS + tuple(DERIVATIVE_NAMES)
POSITIVE_PARAMETERS = ("slosh_frequency_factor", "slosh_mass_factor", "servo_natural_frequency",
             *DERIVATIVE_NAMES)


def _check_name(name: str) -> None:
    """A box parameter is one of the project's (:data:`PARAMETERS`, each with its meaning in the
    plant) or a name of the user's own model (a Python identifier, for :class:`~.family.CustomFamily`)."""
    if name in PARAMETERS or (isinstance(name, str) and name.isidentifier()):
        return
    raise InputError(f"a box parameter is one of {list(PARAMETERS)} or a name of your own model "
                     "(a Python identifier)", key="box.names", value=name)


def check_plant_parameters(names: Sequence[str]) -> None:
    """Refuse names that have no meaning in the 747 closed loop (:class:`~.family.ClosedLoopFamily`).

    A user's own names are for :class:`~.family.CustomFamily` models; in the project's closed
    loop an unknown name would be a coordinate nothing depends on, so a proof over it would be
    about nothing.
    """
    unknown = [n for n in names if n not in PARAMETERS]
    if unknown:
        raise InputError(f"parameters without a meaning in the plant's closed loop; expected one of "
                         f"{list(PARAMETERS)} (names of your own go with a CustomFamily model)",
                         key="box.names", value=unknown[0] if len(unknown) == 1 else unknown)


@dataclass(frozen=True)
class ParameterBox:
    """An axis-aligned box of parameters (SI units, radians).

    Parameters
    ----------
    names : tuple of str
        Parameter names: the project's :data:`PARAMETERS` (the plant's closed loop gives them
        their meaning) or, for a :class:`~.family.CustomFamily` model, names of your own
        (Python identifiers; ``fill`` keeps its ``sqrt`` coordinate).
    lower, upper : tuple of float
        Bounds; ``lower == upper`` fixes a parameter.
    """

    names: tuple[str, ...]
    lower: tuple[float, ...]
    upper: tuple[float, ...]

    def __post_init__(self) -> None:
        object.__setattr__(self, "names", tuple(self.names))
        object.__setattr__(self, "lower", tuple(float(v) for v in self.lower))
        object.__setattr__(self, "upper", tuple(float(v) for v in self.upper))
        if not (len(self.names) == len(self.lower) == len(self.upper)) or not self.names:
            raise InputError("box names, lower and upper must have the same non-zero length",
                             key="box", value=(self.names, self.lower, self.upper))
        if len(set(self.names)) != len(self.names):
            raise InputError("box parameter names must be unique", key="box.names", value=self.names)
        for n, lo, hi in zip(self.names, self.lower, self.upper, strict=True):
            _check_name(n)
            if not (math.isfinite(lo) and math.isfinite(hi)) or lo > hi:
                raise InputError(f"bounds of {n!r} must be finite with lower <= upper", key=f"box.{n}",
                                 value=(lo, hi))
            if n == "fill" and not (0.0 <= lo and hi <= 1.0):
                raise InputError("fill bounds must lie within 0..1", key="box.fill", value=(lo, hi))
            if n == "dihedral" and not (-math.radians(30) < lo and hi < math.radians(30)):
                raise InputError("dihedral bounds [rad] must lie within +-30 deg", key="box.dihedral",
                                 value=(lo, hi))
            if n == "slosh_damping" and lo < 0:
                raise InputError("slosh damping must be >= 0", key="box.slosh_damping", value=(lo, hi))
            if n in POSITIVE_PARAMETERS and lo <= 0:
                raise InputError(f"{n} must be > 0", key=f"box.{n}", value=(lo, hi))

    @classmethod
    def fill_dihedral(cls, fill: tuple[float, float] = (0.0, 1.0),
                      dihedral: tuple[float, float] = (math.radians(-2.0), math.radians(7.0))) -> ParameterBox:
        """The fuel-fraction x dihedral box (dihedral in radians)."""
        return cls(("fill", "dihedral"), (fill[0], dihedral[0]), (fill[1], dihedral[1]))

    def with_parameters(self, ranges: dict[str, tuple[float, float]]) -> ParameterBox:
        """This box with more parameters (``{name: (lower, upper)}``, SI)."""
        names = list(self.names)
        lo, hi = list(self.lower), list(self.upper)
        for n, (a, b) in ranges.items():
            if n in names:
                i = names.index(n)
                lo[i], hi[i] = a, b
            else:
                names.append(n)
                lo.append(a)
                hi.append(b)
        return ParameterBox(tuple(names), tuple(lo), tuple(hi))

    @property
    def centre(self) -> np.ndarray:
        """Centre of the box (in the parameters, not the coordinates)."""
        return 0.5 * (np.array(self.lower) + np.array(self.upper))

    @property
    def half_widths(self) -> np.ndarray:
        """Half-widths of the box."""
        return 0.5 * (np.array(self.upper) - np.array(self.lower))

    @property
    def active(self) -> tuple[int, ...]:
        """Indices of the parameters with non-zero width."""
        return tuple(i for i, h in enumerate(self.half_widths) if h > 0)

    def index(self, name: str) -> int:
        """Position of parameter ``name``."""
        return self.names.index(name)

    def value(self, name: str, default: float) -> tuple[float, float]:
        """``(lower, upper)`` of ``name``, or ``(default, default)`` if the box does not span it."""
        if name not in self.names:
            return default, default
        i = self.names.index(name)
        return self.lower[i], self.upper[i]

    # -- coordinates: sqrt(fill) for fill, the parameter itself otherwise ----------------------
    def coordinate_bounds(self, i: int) -> tuple[float, float]:
        """Bounds of the smooth coordinate of parameter ``i`` (``sqrt`` of the fill bounds)."""
        lo, hi = self.lower[i], self.upper[i]
        if self.names[i] == "fill":
            # rounded outward: sqrt is correctly rounded, so one step covers the exact root
            a, b = math.sqrt(lo), math.sqrt(hi)
            if Fraction(a) ** 2 > Fraction(lo):
                a = math.nextafter(a, 0.0)
            if Fraction(b) ** 2 < Fraction(hi):
                b = math.nextafter(b, math.inf)
            return a, b
        return lo, hi

    def point(self, z: Sequence[float] | np.ndarray) -> np.ndarray:
        """Parameter values at normalized coordinates ``z`` in ``[-1, 1]^n`` (uniform in the coordinates)."""
        out = np.empty(len(self.names))
        for i, zi in enumerate(z):
            a, b = self.coordinate_bounds(i)
            c = a + 0.5 * (float(zi) + 1.0) * (b - a)
            c = min(max(c, a), b)
            out[i] = c * c if self.names[i] == "fill" else c
        return np.clip(out, self.lower, self.upper)  # the corners exactly on the bounds

    def contains(self, theta: Sequence[float], tol: float = 1e-12) -> bool:
        """True if ``theta`` lies in the box."""
        t = np.asarray(theta, dtype=float)
        return bool(np.all(t >= np.array(self.lower) - tol) and np.all(t <= np.array(self.upper) + tol))

    def split(self, axis: int) -> tuple[ParameterBox, ParameterBox]:
        """Two halves of the box along ``axis`` (halved in the parameter itself)."""
        mid = 0.5 * (self.lower[axis] + self.upper[axis])
        up1 = list(self.upper)
        up1[axis] = mid
        lo2 = list(self.lower)
        lo2[axis] = mid
        return (replace(self, upper=tuple(up1)), replace(self, lower=tuple(lo2)))

    def relative_widths(self, reference: ParameterBox | None = None) -> list[float]:
        """Each side's length relative to ``reference``'s (default: self); 0 where that has none."""
        ref = reference or self
        return [(u - lo) / (ru - rl) if ru > rl else 0.0
                for lo, u, rl, ru in zip(self.lower, self.upper, ref.lower, ref.upper, strict=True)]

    def longest_axis(self, reference: ParameterBox | None = None) -> int:
        """Index of the longest side, measured relative to ``reference`` (default: self)."""
        return int(np.argmax(self.relative_widths(reference)))

    def grid(self, n: int, max_points: int = 81) -> np.ndarray:
        """Sample points of the box in normalized coordinates (for witness searches).

        A tensor grid with ``n`` points per active axis (corners included) when it has at most
        ``max_points`` points; beyond that (many uncertain parameters), the centre, the ``2 d``
        face centres, every corner up to ``max_points`` (all when ``2^d <= max_points``) and a
        scrambled Sobol' sequence (fixed seed) filling the rest, so the cost grows linearly, not
        as ``n^d``.  Witnesses need no density: a proof never rests on them.
        """
        act = list(self.active)
        d = len(self.names)
        if n ** len(act) <= max_points:
            axes = [np.linspace(-1.0, 1.0, n) if i in act else np.zeros(1) for i in range(d)]
            return np.array(list(itertools.product(*axes)), dtype=float)
        pts = [np.zeros(d)]
        for i in act:
            for s in (-1.0, 1.0):
                z = np.zeros(d)
                z[i] = s
                pts.append(z)
        for corner in itertools.islice(itertools.product((-1.0, 1.0), repeat=len(act)), max(0, max_points // 2)):
            z = np.zeros(d)
            z[act] = corner
            pts.append(z)
        rest = max(0, max_points - len(pts))
        if rest:
            from scipy.stats import qmc

            sob = qmc.Sobol(len(act), scramble=True, seed=20261215).random(1 << max(1, (rest - 1).bit_length()))
            for q in sob[:rest]:
                z = np.zeros(d)
                z[act] = 2.0 * q - 1.0
                pts.append(z)
        return np.array(pts, dtype=float)

    def volume_fraction(self, root: ParameterBox) -> float:
        """Volume of this box relative to ``root`` over the root's active axes."""
        act = root.active
        if not act:
            return 1.0
        return float(np.prod([(self.upper[i] - self.lower[i]) / (root.upper[i] - root.lower[i]) for i in act]))
