"""Rudder servo, washout filter and the yaw damper loop.

Signal flow (all names are python-control signal names)::

    r --> [washout s/(s+a)] --> r_wo --> [gain K_cr2144] --> yd_cmd
    delta_r_cmd = yd_cmd + delta_r_pilot
    delta_r_cmd --> [servo wn^2/(s^2 + 2 zeta wn s + wn^2)] --> delta_r --> airframe

Sign convention: the law is written in CR-2144 rudder convention (+delta_r gives +Y
and -N), ``delta_r_cmd = +K * s/(s+a) * r``, which damps the Dutch roll for ``K > 0``
(notes section 2).  A design stated in the opposite convention (``"te_right_positive"``,
Abzug's ``-3.98``) is converted on construction.

The loop is broken at the servo input for margins: :func:`loop_transfer` returns
``L(s)`` such that the closed loop is the negative-feedback loop ``1 / (1 + L)``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Literal

import control as ct
import numpy as np

from .errors import InputError

Convention = Literal["cr2144", "te_right_positive"]


@dataclass(frozen=True, slots=True)
class RudderServo:
    """Second-order rudder servo ``wn^2 / (s^2 + 2 zeta wn s + wn^2)``.

    Parameters
    ----------
    natural_frequency : float
        [rad/s].
    damping : float
        [-].
    rate_limit : float
        Rudder rate limit [rad/s] (nonlinear simulation only).
    position_limit : float
        Rudder deflection limit [rad] (nonlinear simulation only).
    """

    natural_frequency: float = 20.0
    damping: float = 0.7
    rate_limit: float = math.radians(40.0)
    position_limit: float = math.radians(25.0)

    def __post_init__(self) -> None:
        for k in ("natural_frequency", "damping", "rate_limit", "position_limit"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v > 0):
                raise InputError(f"servo {k} must be a positive finite number", key=k, value=v)


@dataclass(frozen=True, slots=True)
class YawDamper:
    """A yaw damper law: washout plus gain, with its rudder servo.

    Parameters
    ----------
    gain : float
        Rudder per yaw rate [rad/(rad/s)] = [s], as written in ``convention``.
    washout : float
        Washout break frequency ``a`` of ``s/(s+a)`` [1/s]; 0 means no washout.
    convention : {"cr2144", "te_right_positive"}
        Rudder sign convention in which ``gain`` is written.
    servo : RudderServo
    """

    gain: float
    washout: float
    convention: Convention = "cr2144"
    servo: RudderServo = field(default_factory=RudderServo)

    def __post_init__(self) -> None:
        if not math.isfinite(self.gain):
            raise InputError("gain must be finite", key="gain", value=self.gain)
        if not (math.isfinite(self.washout) and self.washout >= 0):
            raise InputError("washout must be a finite frequency >= 0", key="washout", value=self.washout)
        if self.convention not in ("cr2144", "te_right_positive"):
            raise InputError("convention must be 'cr2144' or 'te_right_positive'", key="convention",
                             value=self.convention)

    @property
    def gain_cr2144(self) -> float:
        """The gain in CR-2144 rudder convention [s]."""
        return self.gain if self.convention == "cr2144" else -self.gain


def rudder_servo(servo: RudderServo, name: str = "servo") -> ct.StateSpace:
    """State-space rudder servo: input ``delta_r_cmd``, output ``delta_r``.

    States ``delta_r`` and ``delta_r_rate``.
    """
    wn, z = servo.natural_frequency, servo.damping
    A = np.array([[0.0, 1.0], [-wn * wn, -2 * z * wn]])
    B = np.array([[0.0], [wn * wn]])
    C = np.array([[1.0, 0.0]])
    return ct.ss(A, B, C, 0.0, states=["delta_r", "delta_r_rate"], inputs=["delta_r_cmd"],
                 outputs=["delta_r"], name=name)


def washout_filter(a: float, name: str = "washout") -> ct.StateSpace:
    """Washout ``s / (s + a)``: input ``r``, output ``r_wo``, state ``x_wo``.

    ``xdot = -a x + r``, ``r_wo = r - a x``.  With ``a = 0`` it is a pass-through
    (a static gain of 1 with no state).
    """
    if a == 0:
        return ct.ss([], [], [], [[1.0]], inputs=["r"], outputs=["r_wo"], name=name)
    return ct.ss([[-a]], [[1.0]], [[-a]], [[1.0]], states=["x_wo"], inputs=["r"], outputs=["r_wo"],
                 name=name)


def _gain_block(k: float, name: str = "yd_gain") -> ct.StateSpace:
    return ct.ss([], [], [], [[k]], inputs=["r_wo"], outputs=["yd_cmd"], name=name)


def augmented_plant(plant_sys: ct.StateSpace, damper: YawDamper, name: str = "open_loop") -> ct.StateSpace:
    """Airframe + servo + washout with the yaw damper loop *open*.

    Inputs ``delta_a, delta_r_cmd``; outputs the airframe outputs, ``delta_r`` and
    ``r_wo`` (the washed-out yaw rate fed to the gain).
    """
    servo = rudder_servo(damper.servo)
    wo = washout_filter(damper.washout)
    outs = list(plant_sys.output_labels) + ["delta_r", "r_wo"]
    parts = [plant_sys, servo, wo]
    sys = ct.interconnect(parts, inputs=["delta_a", "delta_r_cmd"], outputs=outs, name=name)
    return _as_ss(sys, parts, name)


def _as_ss(sys: ct.InterconnectedSystem, parts: list[ct.StateSpace], name: str) -> ct.StateSpace:
    """Flatten a linear interconnection into a StateSpace keeping the parts' state names."""
    states = [s for p in parts for s in p.state_labels]
    if len(states) != len(set(states)) or len(states) != sys.nstates:
        states = list(sys.state_labels)
    return ct.ss(sys.A, sys.B, sys.C, sys.D, states=states, inputs=list(sys.input_labels),
                 outputs=list(sys.output_labels), name=name)


def closed_loop(plant_sys: ct.StateSpace, damper: YawDamper, gain: float | None = None,
                name: str = "closed_loop") -> ct.StateSpace:
    """Airframe, servo, washout and yaw damper, loop closed by signal name.

    Parameters
    ----------
    plant_sys : control.StateSpace
        A lateral model from :func:`yawdamper.lateral_model` (inputs ``delta_a, delta_r``,
        an output ``r``).
    damper : YawDamper
    gain : float, optional
        Override the damper gain (CR-2144 convention) [s].
    name : str

    Returns
    -------
    control.StateSpace
        Inputs ``delta_a, delta_r_pilot``; outputs the airframe outputs plus
        ``delta_r`` and ``delta_r_cmd``.  States: airframe, ``delta_r, delta_r_rate``,
        ``x_wo``.
    """
    k = damper.gain_cr2144 if gain is None else gain
    servo = rudder_servo(damper.servo)
    wo = washout_filter(damper.washout)
    kb = _gain_block(k)
    summ = ct.summing_junction(inputs=["yd_cmd", "delta_r_pilot"], output="delta_r_cmd", name="sum")
    outs = list(plant_sys.output_labels) + ["delta_r", "delta_r_cmd"]
    parts = [plant_sys, servo, wo, kb, summ]
    sys = ct.interconnect(parts, inputs=["delta_a", "delta_r_pilot"], outputs=outs, name=name)
    return _as_ss(sys, parts, name)


def loop_transfer(plant_sys: ct.StateSpace, damper: YawDamper, gain: float | None = None,
                  name: str = "L") -> ct.StateSpace:
    """Loop transfer broken at the servo input, negative-feedback convention.

    ``L(s) = -K * washout(s) * [r/delta_r](s) * servo(s)``, so that the yaw damper
    closed loop is ``1 / (1 + L)``.  Input ``delta_r_cmd``, output ``yd_fb``.

    Parameters
    ----------
    plant_sys : control.StateSpace
        A lateral model (inputs ``delta_a, delta_r``, an output ``r``).
    damper : YawDamper
    gain : float, optional
        Override the damper gain (CR-2144 convention) [s]; ``gain=1`` gives the loop whose
        root locus gain is the yaw damper gain.
    name : str
    """
    k = damper.gain_cr2144 if gain is None else gain
    ol = augmented_plant(plant_sys, damper)
    i_in = list(ol.input_labels).index("delta_r_cmd")
    i_out = list(ol.output_labels).index("r_wo")
    return ct.ss(ol.A, ol.B[:, [i_in]], -k * ol.C[[i_out], :], -k * ol.D[[i_out]][:, [i_in]],
                 states=list(ol.state_labels), inputs=["delta_r_cmd"], outputs=["yd_fb"], name=name)
