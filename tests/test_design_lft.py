"""The yaw damper's closed loop as an LFT in its declared derivatives (:mod:`yawdamper.robust.design_lft`)."""

from __future__ import annotations

import math

import numpy as np
import pytest

import yawdamper as yd
from yawdamper.design.schema import load_design
from yawdamper.errors import InputError
from yawdamper.robust.design_lft import point_lft
from yawdamper.robust.family import ClosedLoopFamily
from yawdamper.robust.robstab import robstab

from .test_report_support import ROOT

NAMES = ["N_beta'", "N_r'", "L_beta'", "L_p'", "N_dr'", "Y_v"]


@pytest.fixture(scope="module")
def case():
    plant = yd.load_plant(ROOT / "plants/b747-100-fc2.toml")
    design = load_design(ROOT / "designs/scheduled.toml")
    return plant, design


def test_lft_equals_the_family_at_random_points(case):
    """Oracle: the family's own state matrix (the one closed-loop assembly) at the same values."""
    plant, design = case
    fill, dih = 0.5, math.radians(2.2)
    A = point_lft(plant, design, NAMES, fill=fill, dihedral=dih)
    fam = ClosedLoopFamily(plant, design, tanks=tuple(design.envelope.tanks), formulation=design.formulation)
    rng = np.random.default_rng(5)
    for _ in range(5):
        v = {n: float(rng.uniform(A.params[n].lower, A.params[n].upper)) for n in NAMES}
        ref, _ = fam.state_matrix({"fill": fill, "dihedral": dih, **v})
        np.testing.assert_allclose(A.at(v), ref, rtol=1e-9, atol=1e-9 * np.abs(ref).max())


def test_non_affine_parameter_is_refused_by_name(case):
    plant, design = case
    with pytest.raises(InputError, match="slosh_frequency_factor"):
        point_lft(plant, design, ["slosh_frequency_factor"], fill=0.5, dihedral=0.03)


def test_declared_derivative_box_is_proved_at_a_sloshing_point(case):
    """Fill 0.25, dihedral 2.2 deg (the tank sloshes): the six declared derivatives together."""
    plant, design = case
    A = point_lft(plant, design, NAMES, fill=0.25, dihedral=math.radians(2.2))
    m = robstab(A, tol=0.01)
    assert m.robustly_stable and m.lower <= m.upper <= m.lower * 1.02
    assert np.linalg.eigvals(A.at(dict(m.witness))).real.max() >= 0.0


def test_envelope_margin_covers_its_grid(case):
    from yawdamper.robust.design_lft import envelope_margin

    plant, design = case
    em = envelope_margin(plant, design, ["N_r'"], grid=(2, 2), time_limit=60)
    assert len(em.points) == 4
    assert em.lower == min(m.lower for _, _, m in em.points) and em.lower >= 1.0
    assert "evidence only" in em.statement


def test_yaw_damper_loop_of_a_user_model_matches_closed_loop():
    """The FPE / CR-2144 FC9 747 of the README with two user-named uncertain derivatives: the loop's
    eigenvalues equal :func:`yawdamper.loop.closed_loop`'s (the one assembly) at sampled values."""
    import control as ct

    from yawdamper.loop import YawDamper, closed_loop
    from yawdamper.robust.design_lft import yaw_damper_loop
    from yawdamper.robust.uncertain import UReal, block, uss

    nb = UReal("Nbeta_747", 0.598, percent=20)
    nr = UReal("Nr_747", -0.115, percent=30)

    def model(nb, nr):
        A = block([[-0.0558, -0.9968, 0.0802, 0.0415], [nb, nr, -0.0318, 0.0], [-3.05, 0.388, -0.465, 0.0],
                   [0.0, 0.0805, 1.0, 0.0]])
        return A

    B = np.array([[0, 0.00729], [0.00775, -0.475], [0.143, 0.153], [0, 0]])
    damper = YawDamper(3.98, 0.368)
    loop = yaw_damper_loop(uss(model(nb, nr), B, np.eye(4), np.zeros((4, 2))), damper, rudder_input=1,
                           yaw_rate_output=1)
    for v in ({}, {"Nbeta_747": 0.5, "Nr_747": -0.14}, {"Nbeta_747": 0.7, "Nr_747": -0.09}):
        vals = {"nb": v.get("Nbeta_747", 0.598), "nr": v.get("Nr_747", -0.115)}
        sys = ct.ss(model(**vals), B, np.eye(4), 0, states=["beta", "r", "p", "phi"], inputs=["delta_a", "delta_r"],
                    outputs=["beta", "r", "p", "phi"])
        ref = np.sort_complex(np.linalg.eigvals(np.asarray(closed_loop(sys, damper).A)))
        got = np.sort_complex(np.linalg.eigvals(loop.A.at(v)))
        np.testing.assert_allclose(got, ref, rtol=1e-9, atol=1e-9)
    m = robstab(loop)
    assert m.lower <= m.upper and set(m.names) == {"Nbeta_747", "Nr_747"}


def test_envelope_margin_retries_a_point_whose_share_ran_out(case, monkeypatch):
    """A point with nothing proved in its share is run again with the time left (a fake robstab that
    proves only when given more than its first share)."""
    from dataclasses import dataclass

    import yawdamper.robust.design_lft as dl

    @dataclass(frozen=True)
    class Fake:
        lower: float
        upper: float

    calls: list[float] = []

    def fake_robstab(A, *, time_limit, **kw):  # noqa: ANN001, ANN202
        calls.append(time_limit)
        first = len(calls) == 1
        return Fake(0.0 if first else 1.5, 1.6)

    monkeypatch.setattr(dl, "robstab", fake_robstab)
    plant, design = case
    em = dl.envelope_margin(plant, design, ["N_r'"], grid=(2, 2), time_limit=40)
    assert len(calls) == 5  # four points, the first again
    assert calls[-1] > calls[0]  # with the time the others left
    assert em.lower == 1.5
