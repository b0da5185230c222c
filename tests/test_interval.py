"""Interval arithmetic: every enclosure contains the true values and gradients (random oracles)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from yawdamper.interval import Interval, cos, exp, sin, solve, sqrt, square, tanh, tanhc


def _dtanhc(x: float) -> float:
    if abs(x) < 1e-4:
        return -2.0 * x / 3.0 + 8.0 * x**3 / 15.0
    return (x / math.cosh(x) ** 2 - math.tanh(x)) / x**2


#: name: (float function, its derivative (analytic, the oracle), the interval version)
FUNCS = {
    "poly": (lambda x: x**3 - 2 * x + 1, lambda x: 3 * x**2 - 2, lambda X: X**3 - 2 * X + 1),
    "rational": (lambda x: (x + 2) / (x * x + 1), lambda x: (x * x + 1 - 2 * x * (x + 2)) / (x * x + 1) ** 2,
                 lambda X: (X + 2) / (square(X) + 1)),
    "sqrt": (lambda x: math.sqrt(x + 3), lambda x: 0.5 / math.sqrt(x + 3), lambda X: sqrt(X + 3)),
    "sin": (lambda x: math.sin(3 * x) * x, lambda x: 3 * math.cos(3 * x) * x + math.sin(3 * x),
            lambda X: sin(3 * X) * X),
    "cos": (lambda x: math.cos(x) ** 2, lambda x: -2 * math.cos(x) * math.sin(x), lambda X: square(cos(X))),
    "tanh": (lambda x: math.tanh(x) * math.exp(-x), lambda x: math.exp(-x) * (1 - math.tanh(x) ** 2 - math.tanh(x)),
             lambda X: tanh(X) * exp(-X)),
    "tanhc": (lambda x: math.tanh(x) / x if x else 1.0, _dtanhc, lambda X: tanhc(X)),
}


@pytest.mark.parametrize("name", sorted(FUNCS))
@pytest.mark.parametrize("lo, hi", [(-2.0, -1.5), (-0.3, 0.4), (0.1, 2.5), (1e-6, 2e-6)])
def test_value_and_gradient_enclosures_contain_the_truth(name, lo, hi):
    """Oracle: the float value and the analytic derivative at random points of the interval
    (tolerance: the rounding of the oracle's own float evaluation, 1e-12 relative)."""
    f, df, F = FUNCS[name]
    Y = F(Interval.variable(lo, hi, 0, 1))
    rng = np.random.default_rng(0)
    for x in rng.uniform(lo, hi, 200):
        v, d = f(x), df(x)
        tv, td = 1e-12 * (1 + abs(v)), 1e-12 * (1 + abs(d))
        assert Y.lo - tv <= v <= Y.hi + tv
        g = Y.grad[0]
        assert g[0] - td <= d <= g[1] + td


def test_outward_rounding_and_exact_arithmetic():
    x = Interval(0.1, 0.1)
    y = x + x + x
    assert y.lo < 0.30000000000000004 <= y.hi and y.lo <= 0.3  # the real 0.3 is inside
    assert (Interval(1.0, 2.0) * Interval(-3.0, 4.0)).lo == pytest.approx(-6.0)
    z = Interval(-1.0, 2.0).reciprocal()
    assert math.isinf(z.lo) and math.isinf(z.hi)  # contains 0: unbounded, never a wrong finite bound
    assert square(Interval(-2.0, 1.0)).lo == 0.0


def test_trig_ranges_include_interior_extrema():
    s = sin(Interval(1.0, 2.0))  # pi/2 inside
    assert s.hi == 1.0 and s.lo <= math.sin(1.0)
    c = cos(Interval(-0.5, 3.5))  # 0 and pi inside
    assert c.hi == 1.0 and c.lo == -1.0


def test_solve_keeps_the_block_triangular_structure():
    """The published model's pencil: the fuel row couples to the airframe rows, not the other
    way.  Its large coupling (4.63 on r-dot) must not become a pivot: the airframe unknowns
    then do not depend on the fuel row's intervals, and their enclosure is as narrow as the
    2 x 2 airframe solve's (a row exchange widened it about 85-fold on a map cell)."""
    c = Interval.variable(-0.108, 0.0576, 0, 1)
    M = np.array([[1.0, -0.0613, 0.0], [-0.0192, 1.0, 0.0], [c, 4.63, 1.0]], dtype=object)
    B = np.array([[Interval(1.0, 1.1)], [Interval(2.0, 2.1)], [Interval(-67.0, -66.0)]], dtype=object)
    X = solve(M, B)
    corners = [np.linalg.solve(np.array([[1.0, -0.0613], [-0.0192, 1.0]]), [b0, b1])
               for b0 in (1.0, 1.1) for b1 in (2.0, 2.1)]
    for i in (0, 1):
        lo, hi = min(x[i] for x in corners), max(x[i] for x in corners)
        assert X[i, 0].lo <= lo + 1e-12 and X[i, 0].hi >= hi - 1e-12  # float solves are not exact
        assert X[i, 0].hi - X[i, 0].lo <= 1.01 * (hi - lo)
    for cv in np.linspace(-0.108, 0.0576, 5):  # and the fuel row still encloses every member
        Mf = np.array([[1.0, -0.0613, 0.0], [-0.0192, 1.0, 0.0], [cv, 4.63, 1.0]])
        for b in ((1.0, 2.0, -67.0), (1.1, 2.1, -66.0), (1.0, 2.1, -66.5)):
            x = np.linalg.solve(Mf, b)
            assert all(X[i, 0].lo - 1e-12 <= x[i] <= X[i, 0].hi + 1e-12 for i in range(3))


def test_solve_encloses_the_inverse_over_the_box():
    M = np.array([[4.0, 1.0, 0.0], [1.0, 3.0, 1.0], [0.0, 1.0, 2.0]])
    Mi = np.array(M, dtype=object)
    Mi[0, 0] = Interval.variable(3.9, 4.1, 0, 1)
    X = solve(Mi, np.eye(3))
    for a in np.linspace(3.9, 4.1, 9):
        M2 = M.copy()
        M2[0, 0] = a
        inv = np.linalg.inv(M2)
        for idx, v in np.ndenumerate(inv):
            assert X[idx].lo <= v <= X[idx].hi
    np.testing.assert_allclose(np.asarray(solve(M, np.eye(3)), dtype=float), np.linalg.inv(M), atol=1e-15)


def test_adding_an_exact_zero_and_multiplying_by_one_are_exact():
    """``x + 0 = x`` and ``x * (+-1) = +-x`` in IEEE arithmetic: no outward rounding (a kinematic row of
    the enclosure stays an exact unit row, which the zero-frequency test of robust.lowband reads)."""
    from yawdamper.interval import Interval

    x = Interval(0.1, 0.3)
    for y in (x + 0.0, 0.0 + x, x + Interval(0.0, 0.0), x * 1.0, 1.0 * x):
        assert (y.lo, y.hi) == (0.1, 0.3)
    z = x * -1.0
    assert (z.lo, z.hi) == (-0.3, -0.1)
    w = Interval(0.1, 0.3) + Interval(0.2, 0.2)  # a general sum is still rounded outward
    assert w.lo < 0.1 + 0.2 <= w.hi or w.lo <= 0.30000000000000004 <= w.hi
