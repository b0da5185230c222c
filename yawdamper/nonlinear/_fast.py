"""Scalar fast path of the closed-loop RHS for a single run (pure-Python floats).

The same equations as :func:`yawdamper.nonlinear.model.airframe_rhs` and
:func:`yawdamper.nonlinear.simulate.closed_loop_rhs`, written with ``math`` on floats:
for one run the cost of a numpy call (about 1 us each, some 200 per evaluation)
dominates, while this version needs one small ``numpy.linalg.solve``.  Tested equal
to the batched RHS to round-off.
"""

from __future__ import annotations

import math

import numpy as np

from ..units import g0
from .model import NonlinearModel


def make_rhs(model: NonlinearModel):
    """Return ``f(x, delta_a, delta_r_pilot) -> list`` for run 0 of ``model``.

    Parameters
    ----------
    model : NonlinearModel

    Returns
    -------
    callable
        ``f(x, da, drp)`` with ``x`` a sequence of floats (full closed-loop state).
    """
    A, opt = model.aero, model.options
    N = model.n_elements
    na = 12 + 2 * N
    m = A["mass"]
    mk = [float(v) for v in model.mk]
    U = [tuple(float(c) for c in u) for u in model.axis]
    C = [tuple(float(c) for c in c_) for c_ in model.centre]
    om2 = [float(w) ** 2 for w in model.omega[0]]
    c2 = [2.0 * float(z) * float(w) if opt.slosh_damping else 0.0 for z, w in zip(model.zeta[0], model.omega[0])]
    e0 = [float(v) for v in model.e0[0]]
    trav = [float(v) for v in model.travel]
    ks = [float(v) for v in model.k_stop[0]]
    lam = opt.stop_damping
    stops = opt.stops != "none"
    Jr = model.J_r[0]
    J11, J12, J13, J22, J23, J33 = (float(Jr[0, 0]), float(Jr[0, 1]), float(Jr[0, 2]), float(Jr[1, 1]),
                                    float(Jr[1, 2]), float(Jr[2, 2]))
    aero, thrust_on = opt.aero, opt.thrust
    rho, S, b, c = A["rho"], A["S"], A["b"], A["c"]
    alpha0, stab = A["alpha0"], A["stability"]
    a_s, M0 = A["a_sound"], A["mach0"]
    mach = math.isfinite(a_s)
    CL0, CD0, Cm0, CLa, CDa, Cma = A["CL0"], A["CD0"], A["Cm0"], A["CLa"], A["CDa"], A["Cma"]
    CLad, Cmad, CLq, Cmq, CLM, CDM, CmM = A["CLad"], A["Cmad"], A["CLq"], A["Cmq"], A["CLM"], A["CDM"], A["CmM"]
    CLde_de = A["CLde"] * model.elevator
    Cmde_de = A["Cmde"] * model.elevator
    CYb, CYp, CYr, CYda, CYdr = A["CYb"], A["CYp"], A["CYr"], A["CYda"], A["CYdr"]
    Clb, Clp, Clr, Clda, Cldr = A["Clb"], A["Clp"], A["Clr"], A["Clda"], A["Cldr"]
    Cnb, Cnp, Cnr, Cnda, Cndr = A["Cnb"], A["Cnp"], A["Cnr"], A["Cnda"], A["Cndr"]
    T = model.thrust if thrust_on else 0.0
    Tx, Tz, TM = T * math.cos(A["iT"]), -T * math.sin(A["iT"]), A["zT"] * T * math.cos(A["iT"])
    K, wo = float(model.gain[0]), float(model.washout[0])
    wn, zs, P, R = model.servo_wn, model.servo_zeta, model.position_limit, model.rate_limit
    n = 6 + N
    solve = np.linalg.solve
    rng = range(N)

    def f(x, da, drp):
        u, v, w, p, q, r, phi, th, psi = x[0], x[1], x[2], x[3], x[4], x[5], x[6], x[7], x[8]
        dr, rate, xwo = x[na], x[na + 1], x[na + 2]
        r_wo = r - wo * xwo
        cmd = K * r_wo + drp
        dr_dot = R if rate > R else (-R if rate < -R else rate)
        if (dr >= P and dr_dot > 0) or (dr <= -P and dr_dot < 0):
            dr_dot = 0.0
        dr_in = P if dr > P else (-P if dr < -P else dr)
        sph, cph, sth, cth = math.sin(phi), math.cos(phi), math.sin(th), math.cos(th)
        gx, gy, gz = -g0 * sth, g0 * sph * cth, g0 * cph * cth
        M = [[0.0] * n for _ in range(n)]
        Fx = Fy = Fz = Lm = Mm = Nm = 0.0
        if aero:
            uw2 = u * u + w * w
            Vt = math.sqrt(uw2 + v * v)
            al = math.atan2(w, u)
            be = math.asin(v / Vt)
            sa, ca = math.sin(al), math.cos(al)
            qS = 0.5 * rho * Vt * Vt * S
            kq = c / (2.0 * Vt)
            dM = Vt / a_s - M0 if mach else 0.0
            dal = al - alpha0
            CL = CL0 + CLa * dal + CLq * q * kq + CLde_de + CLM * dM
            CD = CD0 + CDa * dal + CDM * dM
            Cm = Cm0 + Cma * dal + Cmq * q * kq + Cmde_de + CmM * dM
            kb = b / (2.0 * Vt)
            if stab:
                ps, rs = p * ca + r * sa, -p * sa + r * ca
            else:
                ps, rs = p, r
            CY = CYb * be + (CYp * ps + CYr * rs) * kb + CYda * da + CYdr * dr_in
            Cls = Clb * be + (Clp * ps + Clr * rs) * kb + Clda * da + Cldr * dr_in
            Cns = Cnb * be + (Cnp * ps + Cnr * rs) * kb + Cnda * da + Cndr * dr_in
            if stab:
                Cl, Cn = Cls * ca - Cns * sa, Cns * ca + Cls * sa
            else:
                Cl, Cn = Cls, Cns
            Fx, Fy, Fz = qS * (CL * sa - CD * ca), qS * CY, qS * (-CL * ca - CD * sa)
            Lm, Mm, Nm = qS * b * Cl, qS * c * Cm, qS * b * Cn
            kL = qS * CLad * kq
            kM = qS * c * Cmad * kq
            dud, dwd = -w / uw2, u / uw2
            M[0][0] -= kL * sa * dud
            M[0][2] -= kL * sa * dwd
            M[2][0] += kL * ca * dud
            M[2][2] += kL * ca * dwd
            M[4][0] -= kM * dud
            M[4][2] -= kM * dwd
        Fx += Tx
        Fz += Tz
        Mm += TM
        # first moment, inertia J(e)
        cx = cy = cz = 0.0
        j11, j12, j13, j22, j23, j33 = J11, J12, J13, J22, J23, J33
        wxv = (q * w - r * v, r * u - p * w, p * v - q * u)
        fk = [0.0] * N
        tx = ty = tz = 0.0  # -2 sum m edot (w x u)
        sx = sy = sz = 0.0  # -2 sum m edot r x (w x u)
        for k in rng:
            e, ed = x[12 + k], x[12 + N + k]
            ux, uy, uz = U[k]
            mkk = mk[k]
            rx, ry, rz = C[k][0] + e * ux, C[k][1] + e * uy, C[k][2] + e * uz
            de_ = mkk * (e - e0[k])
            cx += de_ * ux
            cy += de_ * uy
            cz += de_ * uz
            rr = rx * rx + ry * ry + rz * rz
            j11 += mkk * (rr - rx * rx)
            j22 += mkk * (rr - ry * ry)
            j33 += mkk * (rr - rz * rz)
            j12 -= mkk * rx * ry
            j13 -= mkk * rx * rz
            j23 -= mkk * ry * rz
            ax_, ay_, az_ = ry * uz - rz * uy, rz * ux - rx * uz, rx * uy - ry * ux  # r x u
            j = 6 + k
            M[0][j] = M[j][0] = mkk * ux
            M[1][j] = M[j][1] = mkk * uy
            M[2][j] = M[j][2] = mkk * uz
            M[3][j] = M[j][3] = mkk * ax_
            M[4][j] = M[j][4] = mkk * ay_
            M[5][j] = M[j][5] = mkk * az_
            M[j][j] = mkk
            wux, wuy, wuz = q * uz - r * uy, r * ux - p * uz, p * uy - q * ux
            k2 = -2.0 * mkk * ed
            tx += k2 * wux
            ty += k2 * wuy
            tz += k2 * wuz
            sx += k2 * (ry * wuz - rz * wuy)
            sy += k2 * (rz * wux - rx * wuz)
            sz += k2 * (rx * wuy - ry * wux)
            wrx, wry, wrz = q * rz - r * ry, r * rx - p * rz, p * ry - q * rx
            wwx, wwy, wwz = q * wrz - r * wry, r * wrx - p * wrz, p * wry - q * wrx
            fs = 0.0
            if stops:
                ae = abs(e)
                if ae > trav[k]:
                    s = 1.0 if e > 0 else -1.0
                    mag = ks[k] * (ae - trav[k]) * (1.0 + lam * s * ed)
                    fs = -s * mag if mag > 0 else 0.0
            fk[k] = mkk * (ux * gx + uy * gy + uz * gz - om2[k] * e - c2[k] * ed + fs
                           - (ux * wxv[0] + uy * wxv[1] + uz * wxv[2]) - (ux * wwx + uy * wwy + uz * wwz))
        M[0][0] += m
        M[1][1] += m
        M[2][2] += m
        # wdot x c = -S(c) wdot in the translation rows; S(c) vdot in the rotation rows
        M[0][4] += cz
        M[0][5] -= cy
        M[1][3] -= cz
        M[1][5] += cx
        M[2][3] += cy
        M[2][4] -= cx
        M[3][1] -= cz
        M[3][2] += cy
        M[4][0] += cz
        M[4][2] -= cx
        M[5][0] -= cy
        M[5][1] += cx
        M[3][3] += j11
        M[3][4] += j12
        M[3][5] += j13
        M[4][3] += j12
        M[4][4] += j22
        M[4][5] += j23
        M[5][3] += j13
        M[5][4] += j23
        M[5][5] += j33
        wcx, wcy, wcz = q * cz - r * cy, r * cx - p * cz, p * cy - q * cx
        wwcx, wwcy, wwcz = q * wcz - r * wcy, r * wcx - p * wcz, p * wcy - q * wcx
        Jwx = j11 * p + j12 * q + j13 * r
        Jwy = j12 * p + j22 * q + j23 * r
        Jwz = j13 * p + j23 * q + j33 * r
        rhs = [Fx + m * gx - m * wxv[0] - wwcx + tx,
               Fy + m * gy - m * wxv[1] - wwcy + ty,
               Fz + m * gz - m * wxv[2] - wwcz + tz,
               Lm + (cy * gz - cz * gy) - (q * Jwz - r * Jwy) - (cy * wxv[2] - cz * wxv[1]) + sx,
               Mm + (cz * gx - cx * gz) - (r * Jwx - p * Jwz) - (cz * wxv[0] - cx * wxv[2]) + sy,
               Nm + (cx * gy - cy * gx) - (p * Jwy - q * Jwx) - (cx * wxv[1] - cy * wxv[0]) + sz] + fk
        nu = solve(M, rhs).tolist()
        tth = sth / cth
        qs_rc = q * sph + r * cph
        sps, cps = math.sin(psi), math.cos(psi)
        out = nu[0:6] + [p + qs_rc * tth, q * cph - r * sph, qs_rc / cth,
                         cth * cps * u + (sph * sth * cps - cph * sps) * v + (cph * sth * cps + sph * sps) * w,
                         cth * sps * u + (sph * sth * sps + cph * cps) * v + (cph * sth * sps - sph * cps) * w,
                         -sth * u + sph * cth * v + cph * cth * w]
        out += x[12 + N:12 + 2 * N]
        out += nu[6:]
        out += [dr_dot, wn * wn * (cmd - dr) - 2.0 * zs * wn * rate, r_wo if wo > 0 else 0.0]
        return out

    return f


def integrate_single(model: NonlinearModel, t_end: float, schedules, dt: float, x0, every: int = 1):
    """Fixed-step RK4 of one run with the scalar RHS (see :func:`make_rhs`).

    Parameters
    ----------
    model : NonlinearModel
    t_end, dt : float
        [s].
    schedules : tuple of InputSchedule
    x0 : sequence of float
        Initial state.
    every : int
        Keep every ``every``-th step.

    Returns
    -------
    t : ndarray (nt,)
    X : ndarray (1, nstates, nt)
    """
    f = make_rhs(model)
    nsteps = int(round(t_end / dt))
    x = [float(v) for v in x0]
    keep = [x]
    h2, h6 = 0.5 * dt, dt / 6.0
    da_s = [s for s in schedules if s.channel == "delta_a"]
    dr_s = [s for s in schedules if s.channel == "delta_r"]

    def inp(t):
        return (sum(float(s(t)) for s in da_s) if da_s else 0.0,
                sum(float(s(t)) for s in dr_s) if dr_s else 0.0)

    t = 0.0
    ua = inp(0.0)
    for i in range(nsteps):
        t = i * dt
        um = inp(t + h2)
        ub = inp(t + dt)
        k1 = f(x, *ua)
        k2 = f([a + h2 * b for a, b in zip(x, k1)], *um)
        k3 = f([a + h2 * b for a, b in zip(x, k2)], *um)
        k4 = f([a + dt * b for a, b in zip(x, k3)], *ub)
        x = [a + h6 * (b1 + 2.0 * (b2 + b3) + b4) for a, b1, b2, b3, b4 in zip(x, k1, k2, k3, k4)]
        ua = ub
        if (i + 1) % every == 0:
            keep.append(x)
    X = np.array(keep).T[None]
    return np.arange(X.shape[2]) * dt * every, X
