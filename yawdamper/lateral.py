"""Linear lateral-directional models, airframe-only and slosh-augmented.

Two formulations of the slosh-augmented model are provided:

``"abzug1996"``
    Abzug (1996) eq. 13 exactly as published, ``A xdot = B x + C u``, extended to any
    number of tanks by repeating the fuel rows and columns.  It keeps the total mass
    and inertias in the airframe rows *and* adds the spring and damper forces of the
    sloshing fuel (the fuel is counted twice; notes section 4), and it has the heading
    term ``B(7,4) = g sin(Theta0) cos(Lambda)`` that no heading-invariant model can have
    (notes section 3).

``"consistent"`` (default)
    A multibody derivation: a rigid part carrying the mass and inertia less the
    sloshing masses, plus point masses constrained to slide along each tank axis with
    a spring and a damper.  Its linearization about steady flight gives the symmetric
    generalized mass matrix ``M`` and right-hand side ``K`` built in
    :func:`consistent_matrices`.  The lateral model is the lateral block of
    ``M^-1 K``: longitudinal states frozen at trim, their accelerations free (the
    longitudinal reaction to fore-and-aft fuel motion is kept; it cancels exactly for a
    merged mirrored pair).  This is by construction the lateral block of the numerical
    linearization of the nonlinear simulation.  It is heading-invariant and reduces to
    the airframe-only model for empty tanks and in the rigid limit.

States are ``beta, phi, p, psi, r`` then ``e_<tank>, edot_<tank>`` per sloshing tank;
inputs are ``delta_a, delta_r`` (CR-2144 signs); outputs are the states.
"""

from __future__ import annotations

import math
from typing import Literal

import control as ct
import numpy as np

from .derivatives import dimensional_lateral
from .errors import InputError
from .plant import Plant, without_fuel
from .slosh import SloshElement, gravity_body, slosh_elements
from .units import g0

Formulation = Literal["consistent", "abzug1996"]

AIRFRAME_STATES = ("beta", "phi", "p", "psi", "r")
INPUTS = ("delta_a", "delta_r")


def state_names(elements: tuple[SloshElement, ...]) -> list[str]:
    """State names of a lateral model with ``elements``."""
    names = list(AIRFRAME_STATES)
    for el in elements:
        names += [f"e_{el.name}", f"edot_{el.name}"]
    return names


def _effective_coupling(el: SloshElement) -> tuple[np.ndarray, np.ndarray]:
    """Axis ``u`` and moment arm ``r x u`` of an element; longitudinal parts cancel for a pair."""
    u = el.axis.copy()
    rxu = np.cross(el.position, el.axis)
    if el.symmetric_pair:
        u[[0, 2]] = 0.0
        rxu[1] = 0.0
    return u, rxu


def alphadot_mass_terms(plant: Plant) -> np.ndarray:
    """Added-mass terms of the alpha-dot derivatives, a 6x3 block on (udot, vdot, wdot).

    The aerodynamic force and moment proportional to ``alphadot`` are moved to the
    left-hand side of the equations of motion.  With ``alpha = atan(w/u)``,
    ``alphadot = (u wdot - w udot) / V^2``; lift acts along ``(sin a, 0, -cos a)`` in body
    axes.  Returns the block to *subtract* from the generalized mass matrix rows
    (X, Y, Z, L, M, N) and columns (udot, vdot, wdot), evaluated at trim.
    """
    fc, geo, lon = plant.flight, plant.geometry, plant.longitudinal
    V, a, q = fc.airspeed, fc.alpha, fc.dynamic_pressure
    k = geo.cbar / (2 * V)
    dL = q * geo.S * lon.CL_alphadot * k  # lift per unit alphadot [N s]
    dM = q * geo.S * geo.cbar * lon.Cm_alphadot * k  # pitching moment per alphadot [N m s]
    force_dir = np.array([math.sin(a), 0.0, -math.cos(a)])
    dalpha = np.array([-fc.w0, 0.0, fc.u0]) / V**2  # d alphadot / d (udot, vdot, wdot)
    out = np.zeros((6, 3))
    out[0:3, :] = np.outer(force_dir * dL, dalpha)
    out[4, :] = dM * dalpha
    return out


def consistent_matrices(plant: Plant, elements: tuple[SloshElement, ...]
                        ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Generalized mass matrix and lateral right-hand side of the consistent model.

    Generalized velocities are ``(u, v, w, p, q, r, edot_1..edot_N)``; the columns of
    ``K`` are the lateral states (``beta, phi, p, psi, r, e_1, edot_1, ...``) and those of
    ``Ku`` the inputs ``(delta_a, delta_r)``.  The linearized equations (summarized in
    the README, "Published versus consistent formulation") are

    * translation: ``m (vdot + w x V0) + sum_k m_k u_k eddot_k = dF_aero + m dg``;
    * rotation: ``I omegadot + sum_k m_k (r_k x u_k) eddot_k = dM_aero + sum_k m_k e_k (u_k x g0)``;
    * fuel k: ``m_k [u_k . (vdot + w x V0) + (r_k x u_k) . omegadot + eddot_k]
      = m_k [u_k . dg - omega_k^2 e_k - 2 zeta_k omega_k edot_k]``

    where ``I`` is the total inertia about the c.g. (rigid part plus the point masses
    at their trim positions).  The fuel equation is Abzug (1996) eq. 5 linearized
    (without ``B(7,4)``: gravity in body axes does not depend on heading); the
    gravity moment is eq. 7's second term; the mass coupling replaces eqs. 6-8's
    spring force, which is what removes the double counting.

    Parameters
    ----------
    plant : Plant
    elements : tuple of SloshElement
        Sloshing masses (from :func:`yawdamper.slosh_elements`).

    Returns
    -------
    M : ndarray, shape (6 + N, 6 + N)
    K : ndarray, shape (6 + N, 5 + 2 N)
    Ku : ndarray, shape (6 + N, 2)
    """
    fc, mp = plant.flight, plant.mass
    V, U0, W0, th = fc.airspeed, fc.u0, fc.w0, fc.theta0
    m = mp.mass
    d = dimensional_lateral(plant, "body", primed=False)
    N = len(elements)
    n = 6 + N
    nx = 5 + 2 * N
    M = np.zeros((n, n))
    M[0:3, 0:3] = m * np.eye(3)
    M[3:6, 3:6] = mp.inertia_matrix
    M[0:6, 0:3] -= alphadot_mass_terms(plant)
    K = np.zeros((n, nx))
    Ku = np.zeros((n, 2))
    iB, iPHI, iP, iPSI, iR = range(5)
    # side force (body y), per unit mass: V (Yv beta + Y*p p + Y*r r + Y*d delta)
    K[1, iB] = m * V * d.Yv
    K[1, iP] = m * (V * d.Yp + W0)
    K[1, iR] = m * (V * d.Yr - U0)
    K[1, iPHI] = m * g0 * math.cos(th)
    Ku[1] = m * V * np.array([d.Yda, d.Ydr])
    # rolling and yawing moments (unprimed derivatives times the inertias)
    K[3, [iB, iP, iR]] = mp.Ix * np.array([d.Lb, d.Lp, d.Lr])
    K[5, [iB, iP, iR]] = mp.Iz * np.array([d.Nb, d.Np, d.Nr])
    Ku[3] = mp.Ix * np.array([d.Lda, d.Ldr])
    Ku[5] = mp.Iz * np.array([d.Nda, d.Ndr])
    gb = gravity_body(th)
    for k, el in enumerate(elements):
        mk = el.mass
        u, rxu = _effective_coupling(el)
        j = 6 + k
        ie, ied = 5 + 2 * k, 6 + 2 * k
        M[0:3, j] = M[j, 0:3] = mk * u
        M[3:6, j] = M[j, 3:6] = mk * rxu
        M[j, j] = mk
        ug = np.cross(u, gb)  # gravity moment of a fuel shift, Abzug eq. 7 second term
        K[3:6, ie] = mk * ug
        K[j, iPHI] = mk * u[1] * g0 * math.cos(th)
        K[j, iP] = mk * u[1] * W0
        K[j, iR] = -mk * u[1] * U0
        K[j, ie] = -mk * el.omega**2
        K[j, ied] = -mk * 2 * el.zeta * el.omega
    return M, K, Ku


def _consistent_ab(plant: Plant, elements: tuple[SloshElement, ...]) -> tuple[np.ndarray, np.ndarray]:
    M, K, Ku = consistent_matrices(plant, elements)
    acc = np.linalg.solve(M, np.hstack([K, Ku]))
    nx = K.shape[1]
    th = plant.flight.theta0
    V = plant.flight.airspeed
    F = np.zeros((nx, nx + 2))
    F[0] = acc[1] / V
    F[1, 2] = 1.0
    F[1, 4] = math.tan(th)
    F[2] = acc[3]
    F[3, 4] = 1.0 / math.cos(th)
    F[4] = acc[5]
    for k in range(len(elements)):
        F[5 + 2 * k, 6 + 2 * k] = 1.0
        F[6 + 2 * k] = acc[6 + k]
    return F[:, :nx], F[:, nx:]


def abzug_angles(el: SloshElement, plant: Plant) -> tuple[float, float, float]:
    """The paper's signed sweep, dihedral and ``l0`` of an element (Abzug 1996 eq. 5 text).

    For a right-wing tank the paper's ``Lambda`` and ``Gamma`` are negative; for a
    left-wing tank positive; for a centreline tank zero.  ``l0`` is the fore-and-aft
    coordinate of the fuel c.g. along the ``l`` axis (eq. 3, eq. 10): the distance by
    which the tank axis passes ahead of the c.g.
    """
    tank = plant.tank(el.tank)
    s = 0 if tank.placement == "center" else el.side
    lam = -s * tank.sweep
    gam = -s * tank.dihedral
    # l axis = (cos L, -sin L, 0) in the paper's signs (eq. 2)
    lvec = np.array([math.cos(lam), -math.sin(lam), 0.0])
    l0 = float(lvec @ el.centre)
    return lam, gam, l0


def abzug1996_matrices(plant: Plant, elements: tuple[SloshElement, ...]
                       ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The matrices of Abzug (1996) eq. 13, ``A xdot = B x + C u``, as published.

    Upper-left 5x5 block and ``C`` are the standard small-perturbation forms with
    unprimed body-axis derivatives; each tank adds the published fuel rows and
    columns (``A(7,1), A(7,3), A(7,5)``; ``B(1,6) ... B(7,7)``), ``B(7,4)`` included.

    Parameters
    ----------
    plant : Plant
    elements : tuple of SloshElement
        Sloshing masses (from :func:`yawdamper.slosh_elements`).

    Returns
    -------
    A, B, C : ndarray
        Shapes ``(5+2N, 5+2N)``, ``(5+2N, 5+2N)``, ``(5+2N, 2)``.
    """
    fc, mp = plant.flight, plant.mass
    V, U0, W0, th = fc.airspeed, fc.u0, fc.w0, fc.theta0
    m, Ix, Iz, Ixz = mp.mass, mp.Ix, mp.Iz, mp.Ixz
    d = dimensional_lateral(plant, "body", primed=False)
    g = g0
    N = len(elements)
    nx = 5 + 2 * N
    A = np.eye(nx)
    B = np.zeros((nx, nx))
    C = np.zeros((nx, 2))
    # 1-based indices as printed, shifted on use
    A[2, 4] = -Ixz / Ix  # A(3,5)
    A[4, 2] = -Ixz / Iz  # A(5,3)
    B[0, 0] = d.Yv  # B(1,1)
    B[0, 1] = g * math.cos(th) / V  # B(1,2)
    B[0, 2] = W0 / V + d.Yp  # B(1,3); Y*p = 0 in the paper's data
    B[0, 4] = d.Yr - U0 / V  # B(1,5)
    B[1, 2] = 1.0  # B(2,3)
    B[1, 4] = math.tan(th)  # B(2,5)
    B[2, 0], B[2, 2], B[2, 4] = d.Lb, d.Lp, d.Lr  # B(3,1), B(3,3), B(3,5)
    B[3, 4] = 1.0 / math.cos(th)  # B(4,5)
    B[4, 0], B[4, 2], B[4, 4] = d.Nb, d.Np, d.Nr  # B(5,1), B(5,3), B(5,5)
    C[0] = [d.Yda, d.Ydr]
    C[2] = [d.Lda, d.Ldr]
    C[4] = [d.Nda, d.Ndr]
    for k, el in enumerate(elements):
        lam, gam, l0 = abzug_angles(el, plant)
        cL, sL = math.cos(lam), math.sin(lam)
        mf, w, z = el.mass, el.omega, el.zeta
        i6, i7 = 5 + 2 * k, 6 + 2 * k
        A[i7, 0] = V * cL  # A(7,1)
        A[i7, 2] = -l0 * gam * sL  # A(7,3)
        A[i7, 4] = l0  # A(7,5)
        B[0, i6] = mf / (m * V) * w**2 * cL  # B(1,6)
        B[0, i7] = mf / (m * V) * 2 * z * w * cL  # B(1,7)
        B[2, i6] = mf / Ix * (-l0 * gam * w**2 * sL + g * cL * math.cos(th))  # B(3,6)
        B[2, i7] = -mf / Ix * l0 * gam * 2 * z * w * sL  # B(3,7)
        B[4, i6] = mf / Iz * (l0 * w**2 + g * cL * math.sin(th))  # B(5,6)
        B[4, i7] = mf / Iz * l0 * 2 * z * w  # B(5,7)
        B[i6, i7] = 1.0  # B(6,7)
        B[i7, 1] = g * math.cos(th) * cL  # B(7,2)
        B[i7, 2] = W0 * cL  # B(7,3)
        B[i7, 3] = g * math.sin(th) * cL  # B(7,4): the heading term
        B[i7, 4] = -U0 * cL  # B(7,5)
        B[i7, i6] = -w**2  # B(7,6)
        B[i7, i7] = -2 * z * w  # B(7,7)
    return A, B, C


def lateral_model(plant: Plant, formulation: Formulation = "consistent", *, merge_pairs: bool = True,
                  elements: tuple[SloshElement, ...] | None = None, name: str | None = None
                  ) -> ct.StateSpace:
    """Linear lateral-directional model of ``plant``, with its sloshing tanks.

    Parameters
    ----------
    plant : Plant
        Airframe, flight condition and tanks.  Tanks that are empty, full or held at a
        tank end by gravity (see :func:`yawdamper.slosh_elements`) add no states.
    formulation : {"consistent", "abzug1996"}
        See the module docstring.
    merge_pairs : bool
        Model each mirrored left/right pair by one symmetric slosh coordinate with twice
        the mass (Abzug 1996, "Reduced Degrees of Freedom").  ``False`` gives each tank
        its own states.
    elements : tuple of SloshElement, optional
        Use these sloshing masses instead of computing them from the tanks (for loci
        against fuel mass, frequency, position).
    name : str, optional
        System name.

    Returns
    -------
    control.StateSpace
        States ``beta, phi, p, psi, r, e_<tank>, edot_<tank>...``; inputs
        ``delta_a, delta_r`` [rad]; outputs equal to the states.  Units: rad, rad/s, m,
        m/s.

    References
    ----------
    Abzug, M. J., "Fuel Slosh in Skewed Tanks", J. Guidance, Control, and Dynamics
    19(5), 1996, eqs. 5-13.
    """
    if formulation not in ("consistent", "abzug1996"):
        raise InputError("formulation must be 'consistent' or 'abzug1996'", key="formulation",
                         value=formulation)
    els = slosh_elements(plant, merge_pairs=merge_pairs) if elements is None else tuple(elements)
    if formulation == "consistent":
        A, B = _consistent_ab(plant, els)
    else:
        Ad, Bd, Cd = abzug1996_matrices(plant, els)
        A = np.linalg.solve(Ad, Bd)
        B = np.linalg.solve(Ad, Cd)
    names = state_names(els)
    n = len(names)
    return ct.ss(A, B, np.eye(n), np.zeros((n, 2)), states=names, inputs=list(INPUTS),
                 outputs=names, name=name or f"lateral_{formulation}")


def airframe_model(plant: Plant, name: str = "airframe") -> ct.StateSpace:
    """Airframe-only lateral model (all fuel frozen): states ``beta, phi, p, psi, r``.

    Parameters
    ----------
    plant : Plant
    name : str
        System name.
    """
    return lateral_model(without_fuel(plant), "consistent", name=name)
