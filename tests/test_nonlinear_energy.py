"""Energy conservation of the nonlinear model (aero, thrust, damping off), stops included."""

from __future__ import annotations

import numpy as np

from yawdamper.nonlinear import NonlinearOptions, energy, nonlinear_model
from yawdamper.nonlinear._fast import integrate_single


def test_energy_conserved_with_stops(plant):
    opt = NonlinearOptions(aero=False, thrust=False, slosh_damping=False, stop_damping=0.0)
    model, trim = nonlinear_model(plant, None, opt)
    x0 = trim.x0.copy()
    N = model.n_elements
    x0[3], x0[4], x0[5] = 0.05, 0.02, -0.04  # body rates [rad/s]
    x0[12 + N:12 + 2 * N] = [1.0, -0.6]  # fuel velocities: both masses reach their stops
    t, X = integrate_single(model, 60.0, (), 0.01, x0)
    E = energy(model, X[0].T)
    e = X[0, 12:12 + N]
    assert np.any(np.abs(e) > model.travel[:, None])  # the stops are hit
    scale = 0.5 * model.aero["mass"] * np.sum(x0[0:3] ** 2)  # the energy of the flight speed
    drift = np.max(np.abs(E - E[0]))
    # tolerance: RK4 at dt = 0.01 s; relative to the kinetic energy of the flight speed,
    # and relative to the slosh energy (which is far smaller), so that neither hides the other
    assert drift < 1e-7 * scale
    slosh_e = 0.5 * np.sum(model.mk * x0[12 + N:12 + 2 * N] ** 2)
    assert drift < 1e-3 * slosh_e


def test_stop_damping_dissipates(plant):
    opt = NonlinearOptions(aero=False, thrust=False, slosh_damping=False, stop_damping=2.0)
    model, trim = nonlinear_model(plant, None, opt)
    x0 = trim.x0.copy()
    N = model.n_elements
    x0[12 + N:12 + 2 * N] = [1.0, -0.6]
    t, X = integrate_single(model, 20.0, (), 0.01, x0)
    E = energy(model, X[0].T)
    assert E[-1] < E[0] - 0.05 * 0.5 * np.sum(model.mk * x0[12 + N:12 + 2 * N] ** 2)
    assert np.all(np.diff(E) < 1e-6 * abs(E[0]))  # never creates energy
