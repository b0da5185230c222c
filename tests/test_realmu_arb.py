"""The verified Hamiltonian crossings of yawdamper.robust.realmu (``_crossings_arb``, Arb balls)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from yawdamper.robust import realmu
from yawdamper.robust.realmu import LFTData


def test_crossing_of_a_first_order_lag_is_enclosed():
    """Closed form: ``M(s) = 1 / (s + 1)`` with ``D = 1``, ``G = 0``: ``Phi(w) + eps = 1 / (1 + w^2) -
    beta^2 + eps`` vanishes at ``w* = sqrt(1 / (beta^2 - eps) - 1)``; the Hamiltonian's eigenvalues
    are ``+-j w*``, and both enclosures hold it (radius at most 1e-9: the balls are ~1e-30 wide,
    plus the 1e-12 relative slack)."""
    A, B, C, D = (np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)))
    beta, eps = 0.6, 0.01
    cen, rad = realmu._crossings_arb(A, B, C, D, np.eye(1), np.zeros((1, 1)), beta, eps)
    w = math.sqrt(1.0 / (beta ** 2 - eps) - 1.0)
    assert cen.size == 2 and np.all(np.abs(cen - w) <= rad) and np.all(rad <= 1e-9)


@pytest.mark.parametrize("seed", range(6))
def test_verified_crossings_are_the_imaginary_eigenvalues_of_the_float_hamiltonian(seed):
    """Oracle: on random stable LFTs (with and without feedthrough) the verified crossings are the
    eigenvalues on the imaginary axis of the Hamiltonian formed and solved in floating point
    (``realmu.hamiltonian``, ``numpy.linalg.eigvals``; tolerance 1e-7 of the largest modulus, the
    float eigenvalues' own error on these well-conditioned matrices)."""
    rng = np.random.default_rng(seed)
    n, q = 6, 4
    A = rng.standard_normal((n, n)) - 3.0 * np.eye(n)
    B, C = rng.standard_normal((n, q)), rng.standard_normal((q, n))
    D = np.zeros((q, q)) if seed < 3 else 0.1 * rng.standard_normal((q, q))
    Dm, Gm = np.diag(rng.uniform(0.5, 2.0, q)), np.diag(rng.uniform(-0.5, 0.5, q))
    beta, eps = 0.3 + 0.3 * seed, 1e-3
    got = realmu._crossings_arb(A, B, C, D, Dm, Gm, beta, eps)
    H = realmu.hamiltonian(LFTData(A, B, C, D, tuple((i,) for i in range(q)), tuple("abcd"), ()), Dm, Gm, beta, eps)
    ev = np.linalg.eigvals(H)
    tol = 1e-7 * float(np.abs(ev).max())
    ref = np.sort(np.abs(ev.imag[np.abs(ev.real) <= tol]))
    assert got is not None and ref.size > 0
    cen, rad = got
    assert cen.size == ref.size and np.all(rad <= 1e-9 * max(1.0, float(cen.max())))
    assert np.allclose(np.sort(cen), ref, rtol=0, atol=tol)


def test_a_singular_r_gives_no_crossings_never_a_guess():
    """``R = -beta^2 D + eps I`` singular (``eps = beta^2``, no feedthrough): not proved invertible
    at any precision, so None (no interval), not a list of crossings."""
    A, B, C, D = (np.array([[-1.0]]), np.array([[1.0]]), np.array([[1.0]]), np.zeros((1, 1)))
    assert realmu._crossings_arb(A, B, C, D, np.eye(1), np.zeros((1, 1)), 0.5, 0.25) is None


def test_eigenvalue_balls_refuse_a_jordan_block_and_hold_the_float_eigenvalues():
    """Verified discs: an exact 3 x 3 Jordan block (a defective eigenvalue, where first-order
    bounds say nothing) is refused, None, never a guess; perturbed by 1e-6 in its corner (three
    eigenvalues about 0.01 apart) and on a random matrix, every float eigenvalue lies in a disc
    (tolerance 1e-9 relative: the float eigenvalues' own error)."""
    J = np.array([[-0.5, 1.0, 0.0], [0.0, -0.5, 1.0], [0.0, 0.0, -0.5]])
    assert realmu.eigenvalue_balls(J) is None
    J[2, 0] = 1e-6
    for X in (J, np.random.default_rng(5).standard_normal((7, 7))):
        got = realmu.eigenvalue_balls(X)
        assert got is not None
        c, r = got
        assert c.size == X.shape[0]
        for lam in np.linalg.eigvals(X):
            assert np.min(np.abs(c - lam) - r) <= 1e-9 * max(1.0, abs(lam))


def test_crossings_are_those_of_the_hermitian_parts_and_of_the_exact_beta():
    """Review finding (2026-12-25): a scaling returned through a non-power-of-two balancing is
    Hermitian only to rounding, and ``Phi`` (``realmu.phi``) is that of its Hermitian parts; the
    enclosure must be the same for ``D`` and for ``D`` with an antihermitian part of 1e-3 added
    (the Hermitian parts agree), and for a ``beta`` whose square is not a float (0.6)."""
    rng = np.random.default_rng(2)
    n, q = 5, 3
    A = rng.standard_normal((n, n)) - 3.0 * np.eye(n)
    B, C = rng.standard_normal((n, q)), rng.standard_normal((q, n))
    D = 0.1 * rng.standard_normal((q, q))
    Dm = np.diag([1.0, 0.7, 1.3]).astype(complex)
    Gm = np.diag([0.2, -0.1, 0.05]).astype(complex)
    skew = np.zeros((q, q), dtype=complex)
    skew[0, 1], skew[1, 0] = 1e-3, -1e-3
    a = realmu._crossings_arb(A, B, C, D, Dm, Gm, 0.6, 1e-3)
    b = realmu._crossings_arb(A, B, C, D, Dm + skew, Gm + skew, 0.6, 1e-3)
    assert a is not None and b is not None and a[0].size == b[0].size > 0
    assert np.allclose(np.sort(a[0]), np.sort(b[0]), rtol=0, atol=1e-12)
