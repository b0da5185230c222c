"""The scalar fast-path RHS equals the vectorized RHS; batches reproduce single runs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from yawdamper.loop import YawDamper
from yawdamper.nonlinear import NonlinearOptions, nonlinear_model, with_batch
from yawdamper.nonlinear._fast import integrate_single, make_rhs
from yawdamper.nonlinear.simulate import InputSchedule, closed_loop_rhs, integrate


@pytest.mark.parametrize("opt", [NonlinearOptions(), NonlinearOptions(stop_damping=1.0, stops="ends")])
def test_fast_rhs_equals_batched(plant, opt):
    model, trim = nonlinear_model(plant, YawDamper(3.98, 0.368), opt)
    f = make_rhs(model)
    rng = np.random.default_rng(1)
    for _ in range(5):
        x = trim.x0 + 0.1 * rng.normal(size=trim.x0.size)
        x[12:14] = 0.8 * rng.normal(size=2)  # beyond the stops too
        a = closed_loop_rhs(model, x[None], 0.01, -0.02)[0]
        b = np.array(f(list(x), 0.01, -0.02))
        np.testing.assert_allclose(b, a, rtol=1e-12, atol=1e-12 * np.abs(a).max())  # round-off only


def test_batch_reproduces_single_runs(plant):
    model, trim = nonlinear_model(plant, YawDamper(3.98, 0.368))
    sch = (InputSchedule("delta_r", "pulse", math.radians(-5.0), 1.0, 3.0),)
    mb = with_batch(model, omega_scale=[1.0, 1.1], gain=[3.98, 2.0])
    t, XB = integrate(mb, 8.0, sch, dt=0.04)
    _, X0 = integrate_single(model, 8.0, sch, 0.04, trim.x0)
    np.testing.assert_allclose(XB[0], X0[0], rtol=1e-9, atol=1e-9)
    assert np.max(np.abs(XB[1, 6] - XB[0, 6])) > 1e-4  # the perturbed run differs
    # each perturbed run starts in its own equilibrium
    assert np.max(np.abs(closed_loop_rhs(mb, XB[:, :, 0], 0.0, 0.0)[:, [0, 1, 2, 3, 4, 5, 12, 13, 14, 15]])) < 1e-8
