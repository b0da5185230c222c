"""The fast RHS paths (scalar and batched) against the reference RHS; the batch integrator.

Oracle: :func:`yawdamper.nonlinear.simulate.closed_loop_rhs`, the reference RHS that
solves the full mass matrix with ``numpy.linalg.solve`` (the one the linearization
test checks against the linear consistent model).  The fast paths rearrange the same
equations (Schur complement, precomputed inertia, unrolled solve), so they may differ
only by round-off: tolerance 1e-10 relative to the largest derivative of the state
(about 85 m/s, the NED position rate) and 1e-10 relative per component.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.errors import InputError
from yawdamper.loop import YawDamper
from yawdamper.nonlinear import NonlinearOptions, nonlinear_model, with_batch
from yawdamper.nonlinear._batch import integrate_batch, select_run
from yawdamper.nonlinear._fast import integrate_single, make_batch_rhs, make_rhs, solve6, unrolled_solver
from yawdamper.nonlinear.simulate import InputSchedule, closed_loop_rhs, integrate, simulate_batch

RTOL = 1e-10  # brief: fast path equals the reference RHS to 1e-10 (round-off only)
DAMPER = YawDamper(3.98, 0.368)
PULSE = (InputSchedule("delta_r", "pulse", math.radians(-5.0), 1.0, 3.0),)

OPTIONS = {
    "default": NonlinearOptions(),
    "hunt_crossley_ends": NonlinearOptions(stop_damping=1.0, stops="ends"),
    "no_stops": NonlinearOptions(stops="none"),
    "no_aero_thrust_damping": NonlinearOptions(aero=False, thrust=False, slosh_damping=False),
}


def _random_states(model, x0, rng, n=20):
    N = model.n_elements
    X = x0 + 0.1 * rng.normal(size=(n, x0.size))
    X[:, 12:12 + N] = 0.8 * rng.normal(size=(n, N))  # beyond the stops too
    X[:, 6:8] += rng.uniform(-0.6, 0.6, size=(n, 2))  # large bank and pitch
    X[:, 12 + 2 * N] = rng.uniform(-0.6, 0.6, size=n)  # rudder beyond its position limit
    X[:, 13 + 2 * N] = rng.uniform(-2.0, 2.0, size=n)  # servo rate beyond its rate limit
    return X


def _close(a, b):
    np.testing.assert_allclose(b, a, rtol=RTOL, atol=RTOL * np.abs(a).max())


@pytest.mark.parametrize("name", list(OPTIONS))
def test_scalar_fast_rhs_equals_reference(plant, name):
    model, trim = nonlinear_model(plant, DAMPER, OPTIONS[name])
    f = make_rhs(model)
    rng = np.random.default_rng(7)
    for x in _random_states(model, trim.x0, rng):
        a = closed_loop_rhs(model, x[None], 0.013, -0.021)[0]
        _close(a, np.array(f(x.tolist(), 0.013, -0.021)))


@pytest.mark.parametrize("variant", ["one_tank", "centreline", "no_fuel"])
def test_scalar_fast_rhs_other_tank_layouts(plant, variant):
    p = {"one_tank": yd.with_tank(plant, "inboard_main", placement="right"),
         "centreline": yd.with_tank(yd.with_tank(plant, "inboard_main", fill=0.0), "center", fill=0.74),
         "no_fuel": yd.with_tank(plant, "inboard_main", fill=0.0)}[variant]
    model, trim = nonlinear_model(p, DAMPER)
    assert model.n_elements == {"one_tank": 1, "centreline": 1, "no_fuel": 0}[variant]
    f = make_rhs(model)
    for x in _random_states(model, trim.x0, np.random.default_rng(3), 10):
        _close(closed_loop_rhs(model, x[None], 0.0, 0.01)[0], np.array(f(x.tolist(), 0.0, 0.01)))


@pytest.fixture(scope="module")
def batch(plant):
    model, trim = nonlinear_model(plant, DAMPER)
    rng = np.random.default_rng(11)
    B = 6
    mb = with_batch(model, omega_scale=rng.uniform(0.8, 1.2, B), zeta_scale=rng.uniform(0.5, 1.5, (B, 2)),
                    gain=rng.uniform(2.0, 6.0, B), washout=rng.uniform(0.2, 0.5, B))
    return model, trim, mb


def test_batch_rhs_equals_reference_and_single_runs(batch):
    model, trim, mb = batch
    rng = np.random.default_rng(5)
    X = _random_states(mb, trim.x0, rng, mb.batch)
    da = rng.normal(scale=0.02, size=mb.batch)
    ref = closed_loop_rhs(mb, X, da, -0.03)
    fast = np.array(np.broadcast_arrays(*make_batch_rhs(mb)(np.ascontiguousarray(X.T), da, -0.03))).T
    for i in range(mb.batch):
        _close(ref[i], fast[i])
        single = np.array(make_rhs(select_run(mb, i))(X[i].tolist(), float(da[i]), -0.03))
        _close(ref[i], single)


def test_batch_integration_equals_reference_and_single_runs(batch):
    model, trim, mb = batch
    amp = np.linspace(0.5, 1.5, mb.batch)
    t, XF = integrate(mb, 8.0, PULSE, dt=0.04, amp_scale=amp, every=5)
    t2, XR = integrate(mb, 8.0, PULSE, dt=0.04, amp_scale=amp, every=5, rhs="reference")
    np.testing.assert_array_equal(t, t2)
    assert XF.shape == XR.shape == (mb.batch, mb.nstates, 41)
    # the two RK4 loops differ in the order of their stage sums only: round-off, grown
    # over 200 steps of a well-damped closed loop
    np.testing.assert_allclose(XF, XR, rtol=1e-9, atol=1e-9)
    sch = (InputSchedule("delta_r", "pulse", math.radians(-5.0) * amp[4], 1.0, 3.0),)
    _, XS = integrate_single(select_run(mb, 4), 8.0, sch, 0.04, XF[4, :, 0], every=5)
    np.testing.assert_allclose(XS[0], XF[4], rtol=1e-10, atol=1e-10)
    assert np.max(np.abs(XF[0, 6] - XF[1, 6])) > 1e-4  # the runs do differ


def test_simulate_batch_labels_and_shapes(batch):
    _, _, mb = batch
    res = simulate_batch(mb, 2.0, PULSE, dt=0.05, every=10)
    assert np.asarray(res.outputs).shape == (mb.nstates + 4, mb.batch, 5)
    assert list(res.state_labels) == mb.state_names


def test_unrolled_solver_equals_numpy():
    rng = np.random.default_rng(2)
    for n in (1, 3, 6):
        solve = unrolled_solver(n)
        for _ in range(20):
            A = rng.normal(size=(n, n)) + 2 * n * np.eye(n)  # pivoting not needed
            b = rng.normal(size=n)
            np.testing.assert_allclose(solve(A.ravel().tolist(), b.tolist()), np.linalg.solve(A, b),
                                       rtol=1e-12, atol=1e-13)
    # the generated code is generic: one system per array element (a batch)
    A = rng.normal(size=(50, 6, 6)) + 12 * np.eye(6)
    b = rng.normal(size=(50, 6))
    x = solve6([A[:, i, j] for i in range(6) for j in range(6)], [b[:, i] for i in range(6)])
    np.testing.assert_allclose(np.array(x).T, np.linalg.solve(A, b[..., None])[..., 0],
                               rtol=1e-12, atol=1e-13)


def test_select_run_and_input_errors(batch):
    model, trim, mb = batch
    one = select_run(mb, -1)
    assert one.batch == 1 and one.gain[0] == mb.gain[-1] and np.array_equal(one.J_r[0], mb.J_r[-1])
    with pytest.raises(InputError, match="index"):
        select_run(mb, mb.batch)
    with pytest.raises(InputError, match="rhs"):
        integrate(model, 1.0, rhs="numba")
    with pytest.raises(InputError, match="every"):
        integrate(model, 1.0, every=0)
    # a single-run model through the batch integrator is the single run
    t, X = integrate_batch(model, 1.0, PULSE, 0.05, trim.x0[None])
    assert X.shape == (1, model.nstates, 21)
