"""Soundness of :func:`yawdamper.robust.robstab.robstab` and of its frequency-interval proofs.

A proof is never produced by a solver failure or a failed re-check; the Hamiltonian crossings
are the sign changes of ``Phi``; every witness is unstable by a direct eigenvalue computation.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from yawdamper.robust import realmu
from yawdamper.robust.robstab import lft_data, robstab
from yawdamper.robust.uncertain import UReal, block
from yawdamper.robust.worstcase import worst_decay


def kharitonov():
    a2, a1, a0 = UReal("a2", 2.0, plusminus=0.5), UReal("a1", 3.0, plusminus=0.5), UReal("a0", 4.0, plusminus=1.0)
    return block([[-a2, -a1, -a0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]])


def test_solver_failure_is_never_a_proof(monkeypatch):
    monkeypatch.setattr(realmu._Problem, "solve", lambda self, M, beta, ftol=None: None)
    m = robstab(kharitonov(), max_boxes=4, time_limit=10)
    assert m.lower == 0.0 and not m.robustly_stable
    assert m.upper == pytest.approx(7 - math.sqrt(41), rel=5e-3)  # the witness side still works


def test_failed_recheck_is_never_a_proof(monkeypatch):
    """A scaling whose recomputed ``Phi`` is not negative (here: forced) proves nothing."""
    monkeypatch.setattr(realmu, "phi", lambda M, D, G, beta: np.eye(M.shape[0]))
    m = robstab(kharitonov(), max_boxes=4, time_limit=10)
    assert m.lower == 0.0


def test_nominally_unstable_model_has_margin_zero():
    a = UReal("a", 1.0, percent=10)
    m = robstab(block([[a, 0.0], [0.0, -1.0]]))
    assert m.lower == 0.0 and m.upper == 0.0 and m.witness == {"a": 1.0}


def test_recentred_lft_is_the_same_family():
    sysd, _ = lft_data(kharitonov())
    rng = np.random.default_rng(11)
    c, h = np.array([0.2, -0.1, 0.3]), np.array([0.1, 0.2, 0.05])
    rec = sysd.recentred(c, h)
    for _ in range(10):
        d = rng.uniform(-1, 1, 3)
        np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(rec.state_matrix(d))),
                                   np.sort_complex(np.linalg.eigvals(sysd.state_matrix(c + h * d))), atol=1e-10)


def test_hamiltonian_crossings_are_the_sign_changes_of_phi():
    """The interval's ends are where ``Phi + eps I`` becomes singular (dense oracle grid)."""
    rng = np.random.default_rng(1)
    n, q = 4, 3
    A = rng.normal(size=(n, n)) - 3 * np.eye(n)
    sysd = realmu.LFTData(A, rng.normal(size=(n, q)), rng.normal(size=(q, n)), 0.2 * rng.normal(size=(q, q)),
                          ((0, 1), (2,)), ("a", "b"))
    Dm = np.diag([1.0, 1.0, 0.5]).astype(complex)
    Dm[0, 1], Dm[1, 0] = 0.2 + 0.1j, 0.2 - 0.1j
    Gm = np.zeros((3, 3), complex)
    Gm[0, 0], Gm[2, 2], Gm[0, 1], Gm[1, 0] = 0.3, -0.2, 0.1j, -0.1j
    w, _radii = realmu._crossings_arb(sysd.A, sysd.B, sysd.C, sysd.D, Dm, Gm, 1.5, 0.01)
    ws = np.linspace(0, 20, 20001)
    f = [np.linalg.eigvalsh(realmu.phi(realmu.frequency_response(sysd, x), Dm, Gm, 1.5) + 0.01 * np.eye(q)).max()
         for x in ws]
    changes = ws[np.nonzero(np.diff(np.sign(f)))[0]]
    for c in changes:  # every sign change is a crossing of the Hamiltonian
        assert np.min(np.abs(w - c)) < 2e-3


def test_every_witness_is_unstable_and_inside_its_box():
    A = kharitonov()
    m = robstab(A)
    assert m.witness is not None
    assert np.linalg.eigvals(A.at(dict(m.witness))).real.max() >= 0.0
    for name, v in m.witness.items():
        p = A.params[name]
        lo, hi = p.scaled(m.upper * (1 + 1e-9))
        assert lo <= v <= hi


def test_worst_decay_brackets_the_closed_form():
    """``eig = -a, -2`` with ``a = 1 +- 0.5``: the worst decay is ``-0.5`` (exact)."""
    a = UReal("a", 1.0, plusminus=0.5)
    proved, witnessed, w = worst_decay(block([[-a, 1.0], [0.0, -2.0]]), rtol=2e-3)
    assert witnessed == pytest.approx(-0.5, abs=1e-9) and w["a"] == pytest.approx(0.5)
    assert -0.5 <= proved <= -0.5 + 2e-3


def test_damping_cone_margin_of_an_oscillator_is_exact():
    """``s^2 + 2 z w s + w^2`` with ``z = 0.3 +- 0.2``: damping above 0.15 is lost at ``z = 0.15``,
    ``k = 0.15 / 0.2 = 0.75`` (closed form: the damping ratio of the pair is ``z`` itself)."""
    from yawdamper.robust.worstcase import damping_cone

    z = UReal("z", 0.3, plusminus=0.2)
    A = block([[0.0, 1.0], [-4.0, -4.0 * z]])
    m = robstab(damping_cone(A, 0.15))
    assert m.lower <= 0.75 <= m.upper <= 0.75 * 1.005
    assert m.lower >= 0.75 * 0.99


def test_accepted_intervals_hold_densely_on_a_stiff_loop(monkeypatch):
    """Review finding (robust, 1): on the two-cart loop with its lead poles at 3.33e3 rad/s the
    crossing test once missed a sign change of ``Phi + eps I`` near 1.39 rad/s (a 32-digit
    eigenvalue ``-7.7e-15 + 1.396j`` against a tolerance of 1.4e-16, ``||H|| = 8.7e12``) and only
    a sample caught it.  Every interval accepted now (crossings counted with their error bounds)
    must hold on a dense grid, the samples being a diagnostic only.

    Tolerance: ``max eig Phi < 0`` at 600 log-spaced frequencies inside each interval (an oracle
    grid: evidence, and a regression check of the crossing computation).
    """
    import math

    import control

    from yawdamper.robust.robstab import lft_data
    from yawdamper.robust.uncertain import UReal, block, feedback, series, uss

    k, m1, m2 = (UReal(n, 1.0, percent=20) for n in ("k", "m1", "m2"))
    A = block([[0, 1, 0, 0], [-k / m1, 0, k / m1, 0], [0, 0, 0, 1], [k / m2, 0, -k / m2, 0]])
    P = uss(A, block([[0], [1 / m1], [0], [0]]), np.array([[0.0, 0, 1, 0]]), 0.0)
    s = control.tf("s")
    sysd = lft_data(feedback(series(uss(100 * ((s + 1) / (3e-4 * s + 1)) ** 3), P), 1.0))[0].balanced()
    seen = []
    orig = realmu.dg_scaling

    def spy(*a, **kw):
        r = orig(*a, **kw)
        seen.append(r)
        return r

    monkeypatch.setattr(realmu, "dg_scaling", spy)
    checked = 0
    for w0 in (0.49, 1.0, 30.0):
        iv, _why = realmu._interval_at(sysd, w0, 0.3, sysd.blocks)
        if iv is None:
            continue
        Dm, Gm, _lam = seen[-1]
        # the interval is in the channel scaling of _interval_at: rebuild it the same way
        S = np.exp2(np.round(np.log2(realmu._osborne(realmu.frequency_response(sysd, w0)))))
        sc = realmu.LFTData(sysd.A, sysd.B / S[None, :], S[:, None] * sysd.C, S[:, None] * sysd.D / S[None, :],
                            sysd.blocks, sysd.names)
        hi = iv.hi if math.isfinite(iv.hi) else 1e7
        ws = np.geomspace(max(iv.lo, 1e-6), hi, 602)[1:-1]
        worst = max(float(np.linalg.eigvalsh(realmu.phi(realmu.frequency_response(sc, w), Dm, Gm, 0.3)).max())
                    for w in ws)
        assert worst < 0.0, (w0, iv, worst)
        checked += 1
    assert checked >= 2


def test_ill_posed_feedthrough_goes_through_infinity():
    """Review finding 6: ``feedback(uss(-1, 1, 1, q), 1)``, ``q = 0 +- 0.5``: the loop's pole is
    ``-1 - 1/(1 + q)``, which leaves to -inf and returns from +inf where ``1 + q`` changes sign,
    ``k = 2`` (derived).  The critical frequency is infinite, and an exactly ill-posed witness does
    not crash the sensitivity step.  Tolerance: the issue's 0.995 / 1.005 around 2.
    """
    import math

    from yawdamper.robust.uncertain import UReal, feedback, uss

    q = UReal("q", 0.0, plusminus=0.5)
    m = robstab(feedback(uss(-1.0, 1.0, 1.0, q), 1.0), time_limit=120)
    assert 0.995 * 2.0 <= m.lower <= 2.0 <= m.upper <= 1.005 * 2.0
    assert m.critical_frequency == math.inf


@pytest.mark.slow  # end to end, several seconds: CI runs it; -m "not slow" stays under 2 min
def test_worst_mode_damping_of_one_mode_closed_form():
    """A Dutch-roll-like oscillator ``s^2 + c s + 1`` (``c`` in [0.4, 0.8]) beside two real modes:
    its damping ratio is ``c / 2``, worst 0.2 at ``c = 0.4`` (derived).  The witness is that, and
    the proved bound (every mode together) lies below it within the bisection's ``rtol``.
    With a less damped second oscillator (``zeta = 0.1``) the witness still tracks the first mode,
    and the proof is that other mode's: the note says so.
    """
    from yawdamper.robust.uncertain import UReal, block
    from yawdamper.robust.worstcase import worst_mode_damping

    c = UReal("c", 0.6, range=(0.4, 0.8))
    A = block([[0.0, 1.0, 0, 0], [-1.0, -c, 0, 0], [0, 0, -3.0, 0.5], [0, 0, 0, -2.0]])
    r = worst_mode_damping(A, -0.3 + 0.95j, rtol=0.05, time_limit=120)
    assert r.witnessed == pytest.approx(0.2, rel=1e-6) and r.witness["c"] == pytest.approx(0.4)
    assert 0.95 * 0.2 <= r.proved <= 0.2 and r.note == ""
    B = block([[0.0, 1.0, 0, 0], [-1.0, -c, 0, 0], [0, 0, 0.0, 1.0], [0, 0, -4.0, -0.4]])
    r2 = worst_mode_damping(B, -0.3 + 0.95j, rtol=0.05, time_limit=120)
    assert r2.witnessed == pytest.approx(0.2, rel=1e-6)
    assert r2.proved <= 0.1 and "less damped" in r2.note


def test_a_solver_panic_is_inconclusive_not_a_crash(monkeypatch):
    """Clarabel can panic (pyo3's PanicException, a BaseException: "Eigval error: Eigen(1)" was seen
    on an envelope cell); a panicking solve proves nothing and ends nothing: no proof, the witness
    still found, and an interrupt is never swallowed."""
    import cvxpy as cp

    from yawdamper.robust import UReal, block, robstab
    from yawdamper.robust.solver import is_solver_failure

    class PanicException(BaseException):  # the name pyo3 gives it
        pass

    def panic(self, *a, **k):
        raise PanicException("Eigval error: Eigen(1)")

    monkeypatch.setattr(cp.Problem, "solve", panic)
    loss = UReal("loss", 0.3, plusminus=0.1)
    m = robstab(block([[0.0, 1.0], [-2.0, -(0.6 - loss) / 2.0]]), k_max=4.0, time_limit=10.0)
    assert m.lower == 0.0 and m.upper == pytest.approx(3.0, rel=1e-3)
    assert is_solver_failure(PanicException()) and not is_solver_failure(KeyboardInterrupt())
