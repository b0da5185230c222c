"""Actuator types, the yaw-rate sensor and the Pade delay in the linear loop (issue 12, item 3).

Oracles: a first-order actuator is the limit of a second-order servo whose second pole goes to
infinity; a pure-delay loop's delay margin is PM / omega_c and the Pade model's converges to it;
the loop with a Pade delay is the loop without it times the Pade transfer function; the Pade
block is python-control's ``pade``; the robust family is the closed loop.
"""

from __future__ import annotations

import math

import control as ct
import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design import loop_margins
from yawdamper.design.schema import design_from_dict
from yawdamper.design.schema.envelope import plant_at
from yawdamper.loop import (
    FirstOrderActuator,
    LinearActuator,
    RudderServo,
    TimeDelay,
    YawDamper,
    YawRateSensor,
    augmented_plant,
    closed_loop,
    loop_transfer,
    pade_block,
    pade_delay,
    rudder_servo,
    second_order_with_poles,
    yaw_rate_sensor,
)
from yawdamper.modes import mode_table

DEG = math.pi / 180.0
W = np.logspace(-2, 2.5, 80)  # rad/s


def _fr(sys, w=W):
    return np.asarray(sys(1j * w)).reshape(-1)


@pytest.fixture(scope="module")
def fc2(plant):
    return yd.lateral_model(plant)


# -- blocks ---------------------------------------------------------------------------------------
def test_actuator_and_sensor_transfer_functions():
    """Each block is its transfer function (1e-12: the same rational function, two realizations)."""
    s = 1j * W
    np.testing.assert_allclose(_fr(rudder_servo(FirstOrderActuator(0.08))), 1 / (0.08 * s + 1), rtol=1e-12)
    act = LinearActuator.from_transfer_function([400.0], [1.0, 28.0, 400.0], 0.005)
    assert act.states == ("delta_r_act1", "delta_r_act2", "delta_r")
    np.testing.assert_allclose(_fr(rudder_servo(act)), 400 / (s * s + 28 * s + 400) / (0.005 * s + 1), rtol=1e-12)
    assert LinearActuator.from_system(ct.tf([400.0], [1.0, 28.0, 400.0]), 0.005) == act
    ss = ct.ss(ct.tf([400.0], [1.0, 28.0, 400.0]))
    np.testing.assert_allclose(_fr(rudder_servo(LinearActuator.from_system(ss, 0.005))), _fr(rudder_servo(act)),
                               rtol=1e-12)
    s1, s2 = YawRateSensor.first_order(0.02), YawRateSensor.second_order(60.0, 0.7)
    assert s1.states == ("r_sensor",) and s2.states == ("r_sensor", "r_sensor_rate")
    np.testing.assert_allclose(_fr(yaw_rate_sensor(s1)), 1 / (0.02 * s + 1), rtol=1e-12)
    np.testing.assert_allclose(_fr(yaw_rate_sensor(s2)), 3600 / (s * s + 84 * s + 3600), rtol=1e-12)
    lead = YawRateSensor.from_transfer_function([0.01, 1.0], [0.002, 1.0])
    assert lead.states == ("r_sensor1",)
    np.testing.assert_allclose(_fr(yaw_rate_sensor(lead)), (0.01 * s + 1) / (0.002 * s + 1), rtol=1e-12)


@pytest.mark.parametrize("order", [1, 2, 3, 5, 8, 12])
def test_pade_block_is_control_pade_and_all_pass(order):
    """Same transfer function as ``control.pade`` (1e-12 absolute: both are unimodular) and
    all-pass by construction, |P| = 1 to round-off; DC gain 1."""
    T = 0.3
    num, den = ct.pade(T, order)
    P = pade_delay(TimeDelay(T, order))
    assert P.nstates == order and P.state_labels[0] == "delta_r_delay1"
    np.testing.assert_allclose(_fr(P), _fr(ct.tf(num, den)), rtol=0, atol=1e-12)
    np.testing.assert_allclose(np.abs(_fr(P, np.logspace(-3, 4, 200))), 1.0, rtol=0, atol=1e-13)
    assert float(np.real(P(0))) == pytest.approx(1.0, abs=1e-14)


def test_pade_phase_converges_to_the_delay():
    """At omega T = 1 the phase error of the (n, n) approximant falls fast with n (measured: 1e-4 at n = 2,
    below 1e-12 at n = 6); the 20th order is still all-pass."""
    T = 0.3
    w = np.array([1.0 / T])
    err = [abs(np.angle(_fr(ct.ss(*pade_block(T, n)), w)[0] * np.exp(1j * w[0] * T))) for n in (1, 2, 4, 6)]
    assert all(b < a for a, b in zip(err, err[1:], strict=False)) and err[-1] < 1e-12
    np.testing.assert_allclose(np.abs(_fr(ct.ss(*pade_block(T, 20)))), 1.0, atol=1e-12)


# -- the one assembly ------------------------------------------------------------------------------
def test_loop_with_hardware_is_the_loop_times_the_blocks(fc2):
    """``L`` with delay and sensor = ``L`` without them x Pade x sensor (1e-10: one rational function)."""
    base = YawDamper(3.98, 0.368)
    delay, sensor = TimeDelay(0.12, 6), YawRateSensor.second_order(50.0, 0.6)
    full = YawDamper(3.98, 0.368, delay=delay, sensor=sensor)
    ratio = _fr(loop_transfer(fc2, full)) / _fr(loop_transfer(fc2, base))
    np.testing.assert_allclose(ratio, _fr(pade_delay(delay)) * _fr(yaw_rate_sensor(sensor)), rtol=1e-10)
    cl = closed_loop(fc2, full)
    assert list(cl.state_labels)[-11:] == [f"delta_r_delay{i}" for i in range(1, 7)] + [
        "delta_r", "delta_r_rate", "r_sensor", "r_sensor_rate", "x_wo"]
    # the loop transfer closes to the assembled closed loop
    L = loop_transfer(fc2, full)
    Acl = L.A - L.B @ L.C / (1.0 + L.D[0, 0])
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(Acl)), np.sort_complex(np.linalg.eigvals(cl.A)),
                               atol=1e-8)
    names = [m.name for m in mode_table(cl)]
    assert names.count("sensor") == 1 and "dutch_roll" in names  # the sensor pair is named, not taken for airframe
    # the open loop from delta_r_cmd to delta_r is delay x servo (the command passes the delay)
    op = augmented_plant(fc2, full)
    g = op[list(op.output_labels).index("delta_r"), list(op.input_labels).index("delta_r_cmd")]
    np.testing.assert_allclose(_fr(g), _fr(pade_delay(delay)) * _fr(rudder_servo(RudderServo())), rtol=1e-10)


def test_first_order_is_the_limit_of_the_second_order(fc2):
    """A second-order servo with poles 1/tau and p tends to the first-order actuator as p -> inf: the
    closed-loop roots (less the fast pole) and the loop's delay margin converge as 1/p (measured: largest
    root error 0.125, 0.0114, 0.00113 and delay-margin error 9.9e-3, 1.0e-3, 1.0e-4 s at p = 100, 1000,
    10000 rad/s)."""
    tau = 0.1
    first = YawDamper(3.98, 0.368, servo=FirstOrderActuator(tau))
    ref = np.sort_complex(np.linalg.eigvals(closed_loop(fc2, first).A))
    m1 = loop_margins(loop_transfer(fc2, first))
    errs, dm_errs = [], []
    for p in (100.0, 1000.0, 10000.0):
        sv = second_order_with_poles(tau, p)
        np.testing.assert_allclose(np.sort(rudder_servo(sv).poles().real), [-p, -1 / tau], rtol=1e-9)
        d = YawDamper(3.98, 0.368, servo=sv)
        ev = np.linalg.eigvals(closed_loop(fc2, d).A)
        ev = np.sort_complex(ev[np.abs(ev) < 0.5 * p])  # drop the fast pole
        errs.append(np.max(np.abs(ev - ref)))
        dm_errs.append(abs(loop_margins(loop_transfer(fc2, d)).delay_margin - m1.delay_margin))
    for e in (errs, dm_errs):  # first-order convergence in 1/p (10 per decade, within 15 %)
        assert e[0] / e[1] == pytest.approx(10.0, rel=0.15) and e[1] / e[2] == pytest.approx(10.0, rel=0.15)
    assert errs[-1] < 2e-3 and dm_errs[-1] < 2e-4


@pytest.mark.parametrize("k", [0.5, 2.0])
def test_pure_delay_loop_with_a_pade_block(k):
    """``k e^{-sT}/s`` with the Pade block: the crossover is exactly ``k`` (the block is all-pass), the
    delay margin is ``PM / omega_c`` and converges to the exact ``pi/(2k) - T`` (relative errors measured
    for k = 2: 4.4e-3, 1.2e-5, 1.4e-8, 1.5e-13 at orders 1, 2, 3, 6).  At order 10 and k = 0.5 the
    crossover lies below every non-zero pole and zero of the loop: the frequency grid must follow the
    integrator's asymptote to find it."""
    T = 0.2
    exact = math.pi / (2 * k) - T
    errs = []
    for n in (1, 2, 3, 6, 10):
        L = ct.series(ct.ss(*pade_block(T, n)), ct.ss(ct.tf([k], [1, 0])))
        m = loop_margins(L)
        (pm,) = m.phase_margins
        assert pm.frequency == pytest.approx(k, rel=1e-10)
        assert m.delay_margin == pytest.approx(math.radians(pm.degrees) / pm.frequency, rel=1e-12)
        errs.append(abs(m.delay_margin / exact - 1))
    assert all(b < a for a, b in zip(errs[:3], errs[1:4], strict=True)) and max(errs[3:]) < 1e-9


def test_delay_margin_of_the_damper_with_a_pade_delay(fc2):
    """The FC2 loop with a delay T through the assembly (``loop_margins(loop_transfer(...))``): its delay
    margin converges to the delay-free loop's less T (1.615 s - 0.5 s = 1.115 s); relative errors measured
    1.3e-2, 8.3e-5, 2.2e-7, 3e-13 at orders 1, 2, 3, 5 (round-off from order 5).  Closed loops built by
    ``closed_loop`` with a 10th-order Pade delay are stable 1 % below the delay margin and unstable 1 %
    above."""
    dm0 = loop_margins(loop_transfer(fc2, YawDamper(3.98, 0.368))).delay_margin
    T = 0.5
    exact = dm0 - T
    errs = [abs(loop_margins(loop_transfer(fc2, YawDamper(3.98, 0.368, delay=TimeDelay(T, n)))).delay_margin
                / exact - 1) for n in (1, 2, 3, 5, 8)]
    assert all(b < a for a, b in zip(errs[:3], errs[1:4], strict=True)) and max(errs[3:]) < 1e-11

    def stable(tau: float) -> bool:
        ev = np.linalg.eigvals(closed_loop(fc2, YawDamper(3.98, 0.368, delay=TimeDelay(tau, 10))).A)
        return bool(np.all(ev.real <= 1e-9))  # the heading integrator stays at 0

    assert stable(0.99 * dm0) and not stable(1.01 * dm0)


def test_bad_hardware_input():
    with pytest.raises(yd.InputError, match="pade_order"):
        TimeDelay(0.1, 0)
    with pytest.raises(yd.InputError, match="pade_order"):
        TimeDelay(0.1, 21)
    with pytest.raises(yd.InputError, match="seconds"):
        TimeDelay(-0.1, 2)
    with pytest.raises(yd.InputError, match="time_constant"):
        FirstOrderActuator(0.0)
    with pytest.raises(yd.InputError, match="stable"):
        LinearActuator.from_transfer_function([1.0], [1.0, -1.0], 0.01)
    with pytest.raises(yd.InputError, match="proper"):
        LinearActuator.from_transfer_function([1.0, 0.0], [1.0], 0.01)
    with pytest.raises(yd.InputError, match="single-input"):
        YawRateSensor.from_system(ct.ss(np.eye(2) * -1, np.eye(2), np.eye(2), 0))
    with pytest.raises(yd.InputError, match="servo must be"):
        YawDamper(1.0, 0.3, servo="fast")  # type: ignore[arg-type]
    with pytest.raises(yd.InputError, match="2 states"):
        YawRateSensor(((-1.0,),), (1.0,), (1.0,), 0.0, kind="second_order")


# -- design files ---------------------------------------------------------------------------------
def _q(v, unit):
    return {"value": v, "unit": unit, "source": "test", "basis": "assumption"}


def _design(damper_extra: dict, **top) -> dict:
    d = {"name": "hw", "expected": "pass",
         "damper": {"convention": "cr2144", "gain": _q(3.98, "s"), "washout": _q(0.368, "1/s"), **damper_extra}}
    d.update(top)
    return d


def test_design_file_actuators_sensors_delay():
    lim = {"rate_limit": _q(30.0, "deg/s"), "position_limit": _q(20.0, "deg")}
    d = design_from_dict(_design({"servo": {"type": "first_order", "time_constant": _q(0.08, "s"), **lim},
                                  "sensor": {"type": "second_order", "natural_frequency": _q(60.0, "rad/s"),
                                             "damping": _q(0.7, "1")},
                                  "delay": _q(0.1, "s"), "pade_order": 6})).damper
    assert d.servo == FirstOrderActuator(0.08, math.radians(30.0), math.radians(20.0))
    assert d.sensor == YawRateSensor.second_order(60.0, 0.7) and d.delay == TimeDelay(0.1, 6)
    tf = design_from_dict(_design({"servo": {"type": "transfer_function", "numerator_si": [400.0],
                                             "denominator_si": [1.0, 28.0, 400.0], "source": "vendor data",
                                             "basis": "printed", "output_time_constant": _q(0.005, "s"), **lim},
                                   "sensor": {"type": "first_order", "time_constant": _q(0.02, "s")}})).damper
    assert tf.servo == LinearActuator.from_transfer_function([400.0], [1.0, 28.0, 400.0], 0.005,
                                                             rate_limit=math.radians(30.0),
                                                             position_limit=math.radians(20.0),
                                                             source="vendor data")
    ss = design_from_dict(_design({"servo": {"type": "state_space", "a_si": [[-28.0, -400.0], [1.0, 0.0]],
                                             "b_si": [1.0, 0.0], "c_si": [0.0, 400.0], "source": "vendor data",
                                             "basis": "printed", "output_time_constant": _q(0.005, "s"), **lim},
                                   "sensor": {"type": "transfer_function", "numerator_si": [1.0],
                                              "denominator_si": [0.02, 1.0], "source": "gyro", "basis": "estimate"}}
                                  )).damper
    assert ss.servo.block()[0].tolist() == tf.servo.block()[0].tolist()
    np.testing.assert_allclose(_fr(yaw_rate_sensor(ss.sensor)), _fr(yaw_rate_sensor(tf.sensor)), rtol=1e-12)
    default = design_from_dict(_design({})).damper
    assert default.servo == RudderServo() and default.sensor is None and default.delay is None


@pytest.mark.parametrize("extra, key, match", [
    ({"delay": _q(0.1, "s")}, "damper.pade_order", "Pade order"),
    ({"pade_order": 4}, "damper.pade_order", "without a delay"),
    ({"delay": _q(0.1, "s"), "pade_order": 40}, "damper.pade_order", "1 to 20"),
    ({"delay": _q(100.0, "deg"), "pade_order": 4}, "damper.delay.unit", "wrong unit"),
    ({"delay": _q(20.0, "s"), "pade_order": 4}, "damper.delay", "out of range"),
    ({"servo": {"type": "third_order"}}, "damper.servo.type", "expected one of"),
    ({"servo": {"type": "first_order", "time_constant": _q(0.1, "s")}}, "damper.servo.rate_limit", "missing"),
    ({"servo": {"type": "first_order", "natural_frequency": _q(20.0, "rad/s")}}, "damper.servo.natural_frequency",
     "unknown key"),
    ({"servo": {"type": "transfer_function", "numerator_si": [1.0], "denominator_si": [1.0, -2.0],
                "source": "x", "basis": "printed", "output_time_constant": _q(0.01, "s"),
                "rate_limit": _q(30.0, "deg/s"), "position_limit": _q(20.0, "deg")}},
     "damper.servo.denominator_si", "stable"),
    ({"servo": {"type": "state_space", "a_si": [[-1.0]], "b_si": [1.0, 2.0], "c_si": [1.0], "source": "x",
                "basis": "printed", "output_time_constant": _q(0.01, "s"), "rate_limit": _q(30.0, "deg/s"),
                "position_limit": _q(20.0, "deg")}}, "damper.servo.b_si", "expected 1 numbers"),
    ({"sensor": {"time_constant": _q(0.02, "s")}}, "damper.sensor.type", "missing"),
    ({"sensor": {"type": "transfer_function", "numerator_si": [1.0], "denominator_si": [0.02, 1.0]}},
     "damper.sensor.source", "missing"),
])
def test_design_file_hardware_errors(extra, key, match):
    with pytest.raises(yd.InputError, match=match) as e:
        design_from_dict(_design(extra), file="d.toml")
    assert e.value.key == key and e.value.file == "d.toml"


def test_design_file_servo_frequency_uncertainty_needs_the_second_order_servo():
    unc = {"servo_natural_frequency": {"nominal": 10.0, "lower": 8.0, "upper": 12.0, "unit": "rad/s",
                                       "source": "x", "basis": "assumption"}}
    servo = {"type": "first_order", "time_constant": _q(0.1, "s"), "rate_limit": _q(30.0, "deg/s"),
             "position_limit": _q(20.0, "deg")}
    with pytest.raises(yd.InputError, match="second-order servo"):
        design_from_dict(_design({"servo": servo}, uncertainty=unc), file="d.toml")


# -- the robust family gets the hardware through the same assembly --------------------------------
def test_family_with_hardware_equals_closed_loop(plant):
    """The LMI family of a damper with a first-order actuator, a sensor and a delay is the closed loop
    (1e-12 relative, as for the second-order servo in test_lmi_map), on floats and inside its interval
    enclosure on a cell."""
    from yawdamper.robust import ParameterBox
    from yawdamper.robust.enclosure import enclose
    from yawdamper.robust.family import ClosedLoopFamily

    d = YawDamper(3.98, 0.368, servo=FirstOrderActuator(0.08), sensor=YawRateSensor.first_order(0.03),
                  delay=TimeDelay(0.1, 3))
    fam = ClosedLoopFamily(plant, d)
    for f, dih in [(0.75, 2.2), (0.0, 3.0)]:
        A, states = fam.point(("fill", "dihedral"), (f, dih * DEG))
        cl = closed_loop(yd.lateral_model(plant_at(plant, f, dih * DEG)), d)
        keep = [i for i, s in enumerate(cl.state_labels) if s in states]
        assert tuple(cl.state_labels[i] for i in keep) == states and "r_sensor" in states
        ref = np.asarray(cl.A)[np.ix_(keep, keep)]
        np.testing.assert_allclose(A, ref, rtol=1e-12, atol=1e-12 * np.abs(ref).max())
    box = ParameterBox.fill_dihedral((0.6, 0.8), (1.5 * DEG, 3.0 * DEG))
    piece = [pc for pc in fam.pieces(box) if pc.structure][0]
    enc = enclose(piece.fn, piece.coords, piece.fixed, scales=piece.scales)
    for u in np.random.default_rng(1).uniform(-1, 1, (20, 2)):
        th = box.point(u)
        A, _ = fam.state_matrix(fam.values(box.names, th), piece.structure)
        q = fam.coordinate_values(box.names, th, piece.structure)  # the point in the piece's coordinates
        z = np.array([(q[c.name] - c.centre) / c.half_width for c in enc.coordinates])
        assert np.all(np.abs(z) <= 1.0)
        As = A * enc.scale[None, :] / enc.scale[:, None]
        assert np.all(np.abs(As - enc.at(z)) <= enc.remainder * (1 + 1e-9) + 1e-15)
    with pytest.raises(yd.InputError, match="second-order servo"):
        fam.point(("fill", "dihedral", "servo_natural_frequency"), (0.7, 2.0 * DEG, 15.0))


def test_schedule_sweep_sees_the_hardware(fc2):
    """The gain sweep's per-candidate Dutch roll damping and roll time constant (its own mode tracking,
    yawdamper.design.schedule) equal the mode table's with a slow sensor, a Pade delay and a first-order
    actuator in the loop (1e-12: the same eigenvalues, picked by two codes)."""
    from yawdamper.design.schedule import ObjectiveSettings, candidate_scores
    from yawdamper.loop import loop_parts

    thr = (0.19, 0.35, 0.4, 1.4, 20.0, 0.4)
    for d in (YawDamper(3.98, 0.368, sensor=YawRateSensor.first_order(0.5)),
              YawDamper(3.98, 0.368, servo=FirstOrderActuator(0.15), sensor=YawRateSensor.second_order(8.0, 0.5),
                        delay=TimeDelay(0.2, 6))):
        p = loop_parts(fc2, d)
        _, m = candidate_scores(p.A0, p.b, p.c, list(p.states), np.array([d.gain]), ObjectiveSettings(thr))
        t = mode_table(closed_loop(fc2, d))
        assert m[0, 0] * thr[0] + thr[0] == pytest.approx(t.get("dutch_roll").zeta, rel=1e-12)
        assert thr[3] - m[0, 3] * thr[3] == pytest.approx(t.get("roll").time_constant, rel=1e-12)
