"""Benchmark: 60-s right-rudder-pulse case, two sloshing tanks, servo and washout.

Prints single-run wall time (scalar RK4 fast path), a batch of 1000 runs with
perturbed slosh frequency, slosh damping and yaw damper gain (vectorized RK4), and a
baseline (scipy ``solve_ivp`` RK45 on the same RHS), with ratios.  No asserts.

Run: ``.venv/bin/python benchmarks/bench_nonlinear.py [--batch 1000] [--dt 0.02]``
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np
import scipy.integrate

import yawdamper as yd
from yawdamper.nonlinear import nonlinear_model, with_batch
from yawdamper.nonlinear._fast import integrate_single, make_rhs
from yawdamper.nonlinear.cases import PAPER_DAMPER, RIGHT_RUDDER_PULSE
from yawdamper.nonlinear.simulate import integrate

PLANT = Path(__file__).resolve().parents[1] / "plants" / "b747-100-fc2.toml"


def main() -> None:
    """Run the benchmark and print the figures."""
    ap = argparse.ArgumentParser()
    ap.add_argument("--batch", type=int, default=1000)
    ap.add_argument("--dt", type=float, default=0.02)
    ap.add_argument("--batch-dt", type=float, default=0.05)
    a = ap.parse_args()
    plant = yd.load_plant(PLANT)
    model, trim = nonlinear_model(plant, PAPER_DAMPER)
    sch = (RIGHT_RUDDER_PULSE,)
    for dt in (a.dt, 0.05):
        integrate_single(model, 1.0, sch, dt, trim.x0)  # warm-up
        t0 = time.perf_counter()
        _, X = integrate_single(model, 60.0, sch, dt, trim.x0)
        single = time.perf_counter() - t0
        print(f"single run, scalar RK4 dt={dt:g} s: {single:.3f} s wall "
              f"(target 0.15 s); final phi {math.degrees(X[0, 6, -1]):.3f} deg")
    f = make_rhs(model)

    def fun(t, x):
        return f(list(x), 0.0, float(RIGHT_RUDDER_PULSE(t)))

    t0 = time.perf_counter()
    sol = scipy.integrate.solve_ivp(fun, (0.0, 60.0), trim.x0, rtol=1e-6, atol=1e-9, max_step=0.5,
                                    t_eval=[60.0])
    base = time.perf_counter() - t0
    print(f"baseline scipy solve_ivp RK45 (same scalar RHS, rtol 1e-6): {base:.3f} s, {sol.nfev} RHS "
          f"evaluations; ratio baseline/single = {base / single:.1f}")
    rng = np.random.default_rng(0)
    B = a.batch
    mb = with_batch(model, omega_scale=rng.uniform(0.8, 1.2, B), zeta_scale=rng.uniform(0.5, 1.5, B),
                    gain=PAPER_DAMPER.gain * rng.uniform(0.5, 1.5, B))
    t0 = time.perf_counter()
    _, XB = integrate(mb, 60.0, sch, dt=a.batch_dt, every=int(round(1.0 / a.batch_dt)))
    batch = time.perf_counter() - t0
    print(f"batch of {B} runs, vectorized RK4 dt={a.batch_dt:g} s: {batch:.2f} s wall (target 10 s); "
          f"{batch / B * 1e3:.2f} ms per run; looping single runs would take about {B * single:.0f} s")
    print(f"  spread of final bank over the batch: {np.degrees(XB[:, 6, -1]).min():.3f} .. "
          f"{np.degrees(XB[:, 6, -1]).max():.3f} deg")


if __name__ == "__main__":
    main()
