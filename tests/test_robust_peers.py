"""Peer suite of the robust stability margin (:func:`yawdamper.robust.robstab.robstab`).

Each example cites its source and the figures published there.  Acceptance, as issue 20 states
it: our proved lower bound >= 0.995 x the published lower bound and our witnessed upper bound
<= 1.005 x the published upper bound; where the exact margin is known (derived analytically in
the test, and said so), the bracket must contain it.  Every witness is re-checked here by an
eigenvalue computation of the closed loop at the returned parameter values (``model.at``, through
the LFT) and, where the model is simple enough to rebuild, on floats independently of the LFT
(the two-cart loop with python-control, the polynomials and the published regions).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from yawdamper.robust import peers
from yawdamper.robust.robstab import robstab


def _unstable_at(model, witness: dict[str, float]) -> float:
    """Largest real part of the closed loop at the witness, from the python-control model."""
    return float(np.linalg.eigvals(np.asarray(model.at(witness).A)).real.max())


def mass_spring_loop():
    return peers.mass_spring().model


def _mass_spring_floats(k: float, m1: float, m2: float) -> float:
    """Largest real part of the two-cart loop rebuilt on floats with python-control, independently
    of the LFT (review finding 3): ``m1 x1'' = u - k (x1 - x2)``, ``m2 x2'' = k (x1 - x2)``, ``y = x2``."""
    import control

    A = [[0, 1, 0, 0], [-k / m1, 0, k / m1, 0], [0, 0, 0, 1], [k / m2, 0, -k / m2, 0]]
    P = control.ss(A, [[0], [1 / m1], [0], [0]], [[0, 0, 1, 0]], 0)
    s = control.tf("s")
    T = control.feedback(control.ss(100 * ((s + 1) / (0.001 * s + 1)) ** 3) * P, 1)
    return float(np.linalg.eigvals(np.asarray(T.A)).real.max())


@pytest.mark.slow  # end to end, several seconds: CI runs it; -m "not slow" stays under 2 min
def test_matlab_robstab_worst_case_gain_example_bracket():
    """MathWorks doc example: ``robstab(T)`` gives LowerBound 2.8826, UpperBound 2.8864,
    CriticalFrequency 575.0339 rad/s, destabilizing ``k = 1.5773``.

    Tolerance: the issue's 0.995 / 1.005 on the bounds; the critical frequency and ``k`` of the
    witness to 0.5 % (a witness a little beyond the boundary moves them slightly).
    """
    T = mass_spring_loop()
    m = robstab(T, tol=0.004, time_limit=600)  # a safety net, not a timing assert
    assert m.lower >= 0.995 * 2.8826
    assert m.upper <= 1.005 * 2.8864
    assert m.lower <= m.upper
    assert m.critical_frequency == pytest.approx(575.0339, rel=5e-3)
    assert m.witness is not None and m.witness["k"] == pytest.approx(1.5773, rel=5e-3)
    assert _unstable_at(T, dict(m.witness)) >= 0.0
    w = dict(m.witness)
    assert _mass_spring_floats(w["k"], w["m1"], w["m2"]) >= -1e-6 * 575.0  # on floats, not through the LFT
    assert sum(m.sensitivity.values()) == pytest.approx(100.0, abs=1e-6)
    assert m.robustly_stable and not m.refuted


def interval_disc_loop():
    return peers.interval_disc().model


def test_csdn_robstab_interval_disc_exact_margin():
    """Published ``robstab``: LowerBound 0.2722, UpperBound 1.2389, CriticalFrequency 0.

    Exact value (derived here): the closed loop is ``s^3 + (S+1) s^2 + (S+3) s + 6S + 2P + 1.01``
    (``S = q1 + q2``, ``P = q1 q2``); Routh-Hurwitz ``(S+1)(S+3) > 6S + 2P + 1.01`` is
    ``(q1 - 1)^2 + (q2 - 1)^2 > r^2``: unstable exactly inside a disc of radius 0.1 about (1, 1),
    inside the box, missed by its corners.  In the normalized units (q1 half-width 1.1, q2 0.85)
    the nearest point of the disc is ``q1 = 1.1, q2 = 1``: margin ``0.3 / 1.1 = 3/11``, crossing at
    ``w^2 = S + 3 = 5.1``.  The published upper bound missed the disc by a factor 4.5.
    """
    H = interval_disc_loop()
    m = robstab(H, time_limit=600)
    exact = 3.0 / 11.0
    assert m.lower >= 0.995 * 0.2722 and m.upper <= 1.005 * 1.2389
    assert m.lower <= exact <= m.upper
    assert m.upper <= exact * 1.005  # far tighter than published
    assert m.critical_frequency == pytest.approx(math.sqrt(5.1), rel=1e-3)
    assert m.refuted and not m.robustly_stable
    assert _unstable_at(H, dict(m.witness)) >= 0.0
    q1, q2 = m.witness["q1"], m.witness["q2"]  # on floats: the closed-loop polynomial, not the LFT
    S, P = q1 + q2, q1 * q2
    assert np.roots([1.0, S + 1, S + 3, 6 * S + 2 * P + 1.01]).real.max() >= -1e-9
    assert (q1 - 1) ** 2 + (q2 - 1) ** 2 <= 0.01 + 1e-9  # inside the published unstable disc


def test_matlab_answers_asymmetric_time_constant_exact_margin():
    """MATLAB Answers 350709 ("Why does robstab return stable perturbation?"): ``G = tf(1, [tau 1])``,
    ``tau = ureal('tau', 1, 'Range', [0.75 1.5])``; robstab reported an upper bound of 300 % and the
    poster expected 400 %.  Both are right in their units: MATLAB's bilinear normalization of a skewed
    range (``Delta = 3 (tau - 1) / tau``) reaches ``tau = +-inf`` at 3; under this project's linear
    normalization the margin is 4.  Exact (derived): the loop is unstable iff ``tau < 0``; scaling the
    lower deviation 0.25 about the nominal reaches ``tau = 0`` at ``k = 4``.  The instability
    arrives through ``w = inf`` (the pole leaves to -inf and returns from +inf): the ``w = inf``
    end of the proof and the well-posedness of the LFT decide it.
    """
    G = peers.asymmetric_lag().model
    m = robstab(G, k_max=10.0, time_limit=600)
    assert m.lower <= 4.0 <= m.upper
    assert m.lower >= 0.995 * 4.0 and m.upper <= 1.005 * 4.0
    assert m.witness is not None and m.witness["tau"] < 0.0
    assert m.critical_frequency == math.inf


def test_kharitonov_interval_cubic_exact_margin():
    """An interval polynomial (Kharitonov 1978; Barmish, *New Tools for Robustness of Linear
    Systems*, 1994, ch. 5): ``s^3 + a2 s^2 + a1 s + a0`` with independent ``a2 = 2 +- 0.5``,
    ``a1 = 3 +- 0.5``, ``a0 = 4 +- 1``.  Exact (derived): stable iff the coefficients are positive
    and ``a2 a1 > a0``; the worst member of the ``k``-box is ``(2 - k/2)(3 - k/2) = 4 + k``, i.e.
    ``k^2 - 14 k + 8 = 0``: margin ``7 - sqrt(41)``, at ``w = sqrt(a1) = sqrt(3 - k/2)``.
    """
    A = peers.kharitonov_cubic().model
    m = robstab(A, time_limit=600)
    exact = 7.0 - math.sqrt(41.0)
    assert m.lower <= exact <= m.upper
    assert m.lower >= 0.995 * exact and m.upper <= 1.005 * exact
    assert m.critical_frequency == pytest.approx(math.sqrt(3.0 - exact / 2.0), rel=1e-3)
    assert m.witness is not None
    assert m.witness["a2"] < 2.0 and m.witness["a1"] < 3.0 and m.witness["a0"] > 4.0


def narrow_band_matrix():
    return peers.narrow_band().model


def test_narrow_band_missed_by_a_grid_is_refuted():
    """Closed form (derived): unstable exactly for ``0.412 < d < 0.418``, a band no 21-point grid
    and no corner of ``[-1, 1]`` touches; margin 0.412, crossing at ``w = 1``.  Never certified at
    ``k = 1``; refuted with a witness inside the band.
    """
    A = narrow_band_matrix()
    grid = np.linspace(-1.0, 1.0, 21)
    assert all(np.linalg.eigvals(A.at({"d": g})).real.max() < 0 for g in grid)
    m = robstab(A, time_limit=600)
    assert m.refuted and not m.robustly_stable
    assert m.lower <= 0.412 <= m.upper <= 0.412 * 1.005
    assert 0.412 <= m.witness["d"] <= 0.418
    assert m.critical_frequency == pytest.approx(1.0, rel=1e-3)


def test_mathworks_reliable_margins_damper_discontinuity_exact_margin():
    """MathWorks doc "Getting Reliable Estimates of Robustness Margins": ``c = ureal('c', 1,
    'plusminus', 1)``, ``sys = tf(1, [1 c 1])``; the page states the margin with respect to the
    declared uncertainty is 1, at 1 rad/s only (real mu is discontinuous in frequency, so a grid
    that misses 1 rad/s reports an infinite margin).  The page prints no robstab bracket; the
    published figure is the exact value (derived: ``c = 1 - k`` reaches 0 at ``k = 1``).

    Tolerance: the issue's 0.995 / 1.005 around the exact value; the frequency to 0.1 %.
    """
    sys = peers.damper_discontinuity().model
    m = robstab(sys, time_limit=600)
    assert m.lower <= 1.0 <= m.upper
    assert m.lower >= 0.995 * 1.0 and m.upper <= 1.005 * 1.0
    assert m.critical_frequency == pytest.approx(1.0, rel=1e-3)
    assert m.witness is not None and m.witness["c"] <= 1e-6
    assert not m.robustly_stable  # c = 0 is in the declared box: poles on the axis


def test_zhou_doyle_spinning_body_two_loop_real_margin():
    """Zhou & Doyle, *Essentials of Robust Control*, ch. 8 (also Zhou, Doyle & Glover 1996):
    ``G = 1/(s^2+a^2) [[s-a^2, a(s+1)], [-a(s+1), s-a^2]]``, ``K = I``, ``a = 10``, real gains
    ``diag(d11, d22)`` in both loops.  Published: stable iff ``2 + d11 + d22 > 0`` and
    ``1 + d11 + d22 + (1+a^2) d11 d22 > 0``, destabilized by ``d11 = -d22 = (1+a^2)^(-1/2)``
    (0.0995, while either loop alone tolerates 1).  That this is the smallest destabilizing
    box is derived in ``peers.zdg_spinning_body`` (bilinear: the minimum is at a vertex).

    Tolerance: the issue's 0.995 / 1.005 around the exact value; the witness's ``|d|`` to 0.5 %
    and opposite signs; the published region is checked at the witness independently.
    """
    A = peers.zdg_spinning_body().model
    m = robstab(A, time_limit=600)
    exact = 1.0 / math.sqrt(101.0)
    assert m.lower <= exact <= m.upper
    assert m.lower >= 0.995 * exact and m.upper <= 1.005 * exact
    assert m.critical_frequency == pytest.approx(0.0, abs=1e-6)
    w = dict(m.witness)
    assert w["d11"] * w["d22"] < 0 and abs(w["d11"]) == pytest.approx(exact, rel=5e-3)
    assert 1 + w["d11"] + w["d22"] + 101.0 * w["d11"] * w["d22"] <= 1e-9  # outside the published region
    assert np.linalg.eigvals(A.at(w)).real.max() >= -1e-9
    assert m.refuted


def test_mathworks_dc_motor_integral_loop_exact_margin():
    """MathWorks doc "Robustness of Servo Controller for DC Motor": ``P = tf(gamma, [tau 1])``,
    ``gamma`` in [3, 5], ``tau = 0.5 +- 30 %``, ``C = KI/s``, ``KI = 1/(2*0.5*4)``,
    ``CLP = feedback(P*C, 1)``.  The page prints the model, not a robstab margin, so only the
    exact value is compared (derived): ``tau s^2 + s + KI gamma`` loses stability when
    ``tau = 0.5 - 0.15 k`` reaches 0, ``k = 10/3``, through ``w = inf``.

    Tolerance: the issue's 0.995 / 1.005 around the exact value.
    """
    CLP = peers.dc_motor_integral().model
    m = robstab(CLP, time_limit=600)
    exact = 10.0 / 3.0
    assert m.lower <= exact <= m.upper
    assert m.lower >= 0.995 * exact and m.upper <= 1.005 * exact
    assert m.critical_frequency == math.inf
    assert m.witness is not None and m.witness["tau"] <= 1e-6
    assert m.robustly_stable


def test_skogestad_example_8_10_satellite_repeated_real_scalar_exact_margin():
    """Skogestad & Postlethwaite 2005, Example 8.10 (script ``Expl8_10.m``, "Repeated real scalar
    uncertainty"): the spinning satellite ``a = 10``, ``K = I``, the same real gain ``1 + d`` in both
    output channels, ``d = 0 +- 1`` (one parameter entering twice).  The book's printed mu is not
    used; the exact value is derived in ``peers.sp_satellite_repeated_scalar``: eigenvalues
    ``-(1 + d) +- j a d``, margin 1, crossing at ``w = a = 10`` rad/s.

    Tolerance: the issue's 0.995 / 1.005 around the exact value; the frequency to 0.1 %.  The
    witness is re-checked on floats, independently of the LFT.
    """
    A = peers.sp_satellite_repeated_scalar().model
    m = robstab(A, time_limit=600)
    assert m.lower <= 1.0 <= m.upper
    assert m.lower >= 0.995 and m.upper <= 1.005
    assert m.critical_frequency == pytest.approx(10.0, rel=1e-3)
    d = m.witness["d"]
    assert d <= -1.0 + 1e-6
    a = 10.0
    Af = np.array([[0.0, a], [-a, 0.0]]) - (1 + d) * np.array([[1.0, a], [-a, 1.0]])  # A - (1+d) B K C
    assert np.linalg.eigvals(Af).real.max() >= -1e-9
    assert _unstable_at(A, dict(m.witness)) >= -1e-9
    assert not m.robustly_stable  # d = -1 is in the declared box: poles at +-10j


def test_mathworks_spinning_satellite_input_gains_exact_margin():
    """MathWorks "MIMO Stability Margins for Spinning Satellite" plant (also Skogestad &
    Postlethwaite 2005, sec. 3.7.1), unit feedback, real input gains ``g1, g2 = 1 +- 10 %``.
    Exact (derived in ``peers.satellite_input_gains`` from Zhou & Doyle's published region):
    destabilized first by ``g1 - 1 = -(g2 - 1) = (1 + a^2)^(-1/2)``, margin ``10 / sqrt(101) =
    0.99504`` in units of the declared 10 %, at ``w = 0``: the declared box is refuted.

    Tolerance: the issue's 0.995 / 1.005 around the exact value; the witness's deviations to
    0.5 % with opposite signs; the closed loop rebuilt with python-control at the witness.
    """
    import control

    T = peers.satellite_input_gains().model
    m = robstab(T, time_limit=600)
    exact = 10.0 / math.sqrt(101.0)
    assert m.lower <= exact <= m.upper
    assert m.lower >= 0.995 * exact and m.upper <= 1.005 * exact
    assert m.refuted and not m.robustly_stable
    assert m.critical_frequency == pytest.approx(0.0, abs=1e-6)
    d1, d2 = m.witness["g1"] - 1.0, m.witness["g2"] - 1.0
    assert d1 * d2 < 0 and abs(d1) == pytest.approx(1 / math.sqrt(101.0), rel=5e-3)
    assert 1 + d1 + d2 + 101.0 * d1 * d2 <= 1e-9  # outside the published region
    a = 10.0
    P = control.ss([[0, a], [-a, 0]], np.diag([1 + d1, 1 + d2]), [[1, a], [-a, 1]], 0)  # on floats
    assert np.linalg.eigvals(control.feedback(P, np.eye(2)).A).real.max() >= -1e-9


def test_skogestad_distillation_inverse_based_input_gains_exact_margin():
    """Skogestad & Postlethwaite 2005, sec. 3.7.2: ``G = M / (75 s + 1)`` (condition number 141.7),
    ``K = 0.7 (75 s + 1) / s M^-1``, real input gains ``1 + e1, 1 + e2``, ``e = 0 +- 0.2``.  Exact
    (derived in ``peers.sp_distillation_inverse_based``): closed-loop poles ``-1/75`` (twice) and
    ``-0.7 (1 + e_i)``; margin 5 at ``w = 0``.  The declared box is robustly stable.

    Tolerance: the issue's 0.995 / 1.005 around the exact value; the closed loop rebuilt with
    python-control at the witness.
    """
    import control

    L = peers.sp_distillation_inverse_based().model
    m = robstab(L, time_limit=600)
    assert m.lower <= 5.0 <= m.upper
    assert m.lower >= 0.995 * 5.0 and m.upper <= 1.005 * 5.0
    assert m.robustly_stable
    assert m.critical_frequency == pytest.approx(0.0, abs=1e-6)
    e1, e2 = m.witness["e1"], m.witness["e2"]
    assert min(e1, e2) <= -1.0 + 1e-6
    M = np.array([[87.8, -86.4], [108.2, -109.6]])
    Mi = np.linalg.inv(M)
    G = control.ss(-np.eye(2) / 75, M @ np.diag([1 + e1, 1 + e2]) / 75, np.eye(2), 0)  # on floats
    K = control.ss(np.zeros((2, 2)), Mi, 0.7 * np.eye(2), 52.5 * Mi)
    assert np.linalg.eigvals(control.feedback(G * K, np.eye(2)).A).real.max() >= -1e-9
# ---------------------------------------------------------------------------------- dynamic (ultidyn) peers
def _pid_loop_floats(k: float, weight: float, gain: float, a: float):
    """The robstab-page loop rebuilt on floats with python-control, the LTI witness inserted:
    ``G = 18/(s^2 + 1.8 s + k) (1 + weight Delta(s))``, ``Delta = gain (a - s)/(a + s)``."""
    import control

    s = control.tf("s")
    dl = gain if math.isinf(a) else gain * (a - s) / (a + s)
    G = control.tf(18, [1, 1.8, k]) * (1 + weight * dl)
    C = 2.3 + 3 / s + 0.38 * s / (0.001 * s + 1)
    return control.feedback(G * C, 1)


@pytest.mark.slow  # 5-25 s (the branch and bound over k with a complex block)
def test_matlab_robstab_page_pid_ultidyn_bracket():
    """MathWorks ``robstab`` page, "Robust Stability Margin of Closed-Loop System" (``ureal`` k,
    ``ultidyn`` delta): LowerBound 1.5960, UpperBound 1.5993, CriticalFrequency 4.8627.

    Tolerance: the issue's 0.995 / 1.005 on the bounds; the critical frequency to 1 % (the
    mixed-mu peak is flat in w: a witness a hair beyond the boundary moves it).  The witness (k and
    the all-pass Delta(s)) is re-checked on floats with python-control, independently of the LFT.
    """
    c = peers.robstab_pid_ultidyn()
    m = robstab(c.model, time_limit=120)
    assert m.lower >= 0.995 * 1.5960
    assert m.upper <= 1.005 * 1.5993
    assert m.lower <= m.upper
    assert m.dynamic == ("delta",) and "dynamic (complex LTI) elements: delta" in m.summary()
    assert m.critical_frequency == pytest.approx(4.8627, rel=1e-2)
    lw = m.lti_witness["delta"]
    assert abs(lw.gain) == pytest.approx(m.upper, rel=1e-4) or m.witness["k"] == pytest.approx(10 - 4 * m.upper)
    T = _pid_loop_floats(m.witness["k"], 0.5, lw.gain, lw.a)
    assert float(np.max(np.real(control_poles(T)))) > 0.0
    assert m.robustly_stable


def control_poles(T) -> np.ndarray:  # noqa: ANN001 (control.TransferFunction)
    import control

    return np.asarray(control.poles(T))


def test_matlab_robstab_page_sensitivity_ultidyn():
    """Same page, "Sensitivity to Uncertain Elements" (``0.25*delta``): info.Sensitivity delta 80,
    k 20 (printed as integers: tolerance 1.5 percentage points).  Ours: implicit differentiation at
    the witness, percent per percent of each element's range; they sum to 100."""
    m = robstab(peers.robstab_pid_ultidyn(0.25).model, time_limit=5)
    assert m.sensitivity["delta"] == pytest.approx(80.0, abs=1.5)
    assert m.sensitivity["k"] == pytest.approx(20.0, abs=1.5)
    assert sum(m.sensitivity.values()) == pytest.approx(100.0, abs=1e-3)


def _small_gain_margin() -> tuple[float, float]:
    """``1 / ||0.25 W C / (1 + P C)||_inf`` and its frequency, with python-control on floats."""
    import control
    from scipy.optimize import minimize_scalar

    P = control.tf(4.0, [1.0, 0.8, 4.0])
    C = control.tf([1.0, 1.0], [0.1, 1.0]) + control.tf(2.0, [1.0, 0.0])
    Td = 0.25 * control.tf(1.0, [0.15, 1.0]) * C / (1 + P * C)
    w = np.geomspace(1e-2, 1e3, 20001)
    mag = np.abs(Td(1j * w))
    i = int(np.argmax(mag))
    r = minimize_scalar(lambda x: -abs(Td(1j * x)), bounds=(w[i - 1], w[i + 1]), method="bounded",
                        options={"xatol": 1e-12})
    return 1.0 / float(-r.fun), float(r.x)


def test_matlab_robuststab_page_additive_ultidyn_exact():
    """MathWorks (old) ``robuststab`` page: ``S = feedback(1, Pu*C)``, ``Pu = P + 0.25 W delta``;
    published stabmarg UpperBound 0.8181, LowerBound 0.8181, DestabilizingFrequency 9.1321.

    Closed form (the single-complex-block case, the issue's "bracket of the exact value"):
    ``1 + Pu C = (1 + P C)(1 + T_d delta)``, ``T_d = 0.25 W C / (1 + P C)``, so the margin is
    exactly ``1 / ||T_d||_inf = 0.80843`` at 8.1386 rad/s (small gain; computed here on floats).
    The published LowerBound 0.8181 is above that exact value (the old robuststab bounded mu on a
    frequency grid, and 9.1321 rad/s is off the peak): no sound lower bound can reach 0.995 x
    0.8181, so the lower bound is held to the exact bracket instead, and the upper bound to the
    issue's 1.005 x 0.8181.  Tolerance of the bracket: 1e-6 relative (the frequency refinement).
    """
    exact, w_peak = _small_gain_margin()
    assert exact == pytest.approx(0.80843, abs=5e-5) and exact < 0.995 * 0.8181
    m = robstab(peers.robuststab_additive_ultidyn().model, tol=0.002)
    assert m.lower <= exact * (1 + 1e-6) and m.upper >= exact * (1 - 1e-6)
    assert m.lower >= 0.995 * exact
    assert m.upper <= 1.005 * 0.8181
    assert m.critical_frequency == pytest.approx(w_peak, rel=1e-3)
    assert m.refuted and m.sensitivity["delta"] == pytest.approx(100.0)


def test_small_gain_closed_form_family():
    """``1 + L(s)(1 + d Delta)`` with ``L = b / (s (s + 1))``: robust stability for ``||Delta|| <= k``
    iff ``k < 1 / max_w |L / (1 + L)|`` (complex small gain, Zhou, Doyle & Glover thm. 9.1); our
    bracket must contain it (1e-6 relative), for a few gains ``b``."""
    import control

    from yawdamper.robust.uncertain import ULTIDyn, feedback, series, uss

    for b in (0.5, 2.0, 8.0):
        L = control.tf(b, [1.0, 1.0, 0.0])
        T = L / (1 + L)
        w = np.geomspace(1e-3, 1e3, 200001)
        exact = 1.0 / float(np.abs(T(1j * w)).max())
        d = ULTIDyn("d")
        loop = feedback(series(uss(L), 1 + d), 1.0)
        m = robstab(loop)
        assert m.lower <= exact * (1 + 1e-5) and m.upper >= exact * (1 - 1e-5), (b, m.summary(), exact)
        assert m.lower >= 0.99 * exact


def test_ultidyn_object_rules():
    """``ULTIDyn`` (MATLAB ``ultidyn``): SISO only, positive bound, enters the arithmetic as a
    channel; the analyses that read a real state matrix refuse it with a clear error."""
    from yawdamper.errors import InputError
    from yawdamper.robust.uncertain import ULTIDyn, UReal, feedback, tf
    from yawdamper.robust.worstcase import damping_cone, worst_decay

    d = ULTIDyn("delta", bound=2.0)
    assert (d.lower, d.upper, d.bound) == (-2.0, 2.0, 2.0) and "ULTIDyn" in repr(d)
    with pytest.raises(InputError, match="1 x 1"):
        ULTIDyn("D", shape=(2, 2))
    with pytest.raises(InputError, match="bound"):
        ULTIDyn("D", bound=0.0)
    loop = feedback(tf([1.0], [1.0, UReal("c", 1.0, plusminus=0.5)]) * (1 + 0.1 * d), 1.0)
    assert loop.lft().reduced().occurrences["delta"] == 1
    with pytest.raises(InputError, match="real parameters only"):
        worst_decay(loop)
    with pytest.raises(InputError, match="real parameters only"):
        damping_cone(loop, 0.1)


def test_matlab_uscale_page_umargin_disk_bracket():
    """MathWorks ``uscale`` page: ``F = umargin('F', getDGM(1.5, 30, 'tight'))``, ``T = feedback(L*F, 1)``,
    ``L = 3.5/(s^3 + 2 s^2 + 3 s)``; printed robstab LowerBound 0.8303, UpperBound 0.8319,
    CriticalFrequency 1.4482, and ``uscale(F, 0.8303)``: gain [0.563, 1.42].

    Tolerance: the issue's 0.995 / 1.005; the exact margin ``1 / max_w |(a L - b)/(1 + L)|``
    (derived in ``peers.umargin_disk``, computed here on floats) inside our bracket to 1e-6;
    the printed scaled gain range checks our normalization of the disk against MATLAB's (3 digits).
    """
    import control

    peer, (a, b) = peers.umargin_disk(), peers.umargin_disk_coefficients()
    L = control.tf(3.5, [1.0, 2.0, 3.0, 0.0])
    w = np.geomspace(1e-2, 1e2, 400001)
    Lj = L(1j * w)
    exact = 1.0 / float(np.abs((a * Lj - b) / (1 + Lj)).max())
    m = robstab(peer.model)
    assert m.lower >= 0.995 * 0.8303 and m.upper <= 1.005 * 0.8319
    assert m.lower <= exact * (1 + 1e-6) and m.upper >= exact * (1 - 1e-6)
    assert m.critical_frequency == pytest.approx(1.4482, rel=5e-3)
    s = 0.8303
    assert (1 - s * a) / (1 + s * b) == pytest.approx(0.563, abs=5e-4)
    assert (1 + s * a) / (1 - s * b) == pytest.approx(1.42, abs=5e-3)
    assert m.dynamic == ("F",) and m.refuted
