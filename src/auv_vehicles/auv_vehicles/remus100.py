"""REMUS 100 in six degrees of freedom: Fossen (2021) Sec. 8.4.2 on Prestero's (2001) vehicle.

ROS-free. Every step function is plain scalar Python over floats and ``math``, parameters and
states are NamedTuples and tuples of floats, so numba's ``njit`` compiles this same source and
computes the same bits (docs/engine.md, docs/extending.md). Only :func:`mass_matrices` and
:func:`remus_params` use NumPy; they run once, before the steps.

Frames and states (Fossen 2021 Ch. 2): NED position ``(x, y, z)`` [m], zyx Euler angles
``(phi, theta, psi)`` [rad], body FRD velocities ``(u, v, w, p, q, r)`` [m/s, rad/s] about the
body origin CO, which is the centre of buoyancy. The state is the 12-tuple
``(x, y, z, phi, theta, psi, u, v, w, p, q, r)``; the actuators are ``(delta_r, delta_s, n)``:
rudder and stern-plane angles [rad] (one angle for both planes of each pair, as REMUS commands
them; delta_r > 0 turns to starboard, delta_s > 0 pitches the nose down) and the propeller
speed n [rad/s]. The ocean current is a constant, irrotational NED 3-vector ``v_c`` [m/s].

Kinetics, with the relative velocity nu_r = nu - nu_c and nu_c = R^T v_c (Fossen 2021
Ch. 10, ocean currents; PythonVehicleSimulator remus100.py L253-259, L383-384):

    M nu_r' + C_RB(nu_r) nu_r + C_A(nu_r) nu_r + D(nu_r) nu_r + g(eta) = tau,
    nu' = nu_r' + nu_c',   nu_c' = (nu_c x omega, 0).

This is the rigid-body form M_RB nu' + C_RB(nu) nu for an irrotational constant current: with
nu_c' = -omega x nu_c, M_RB nu_c' + C_RB(nu) nu - C_RB(nu_r) nu_r = 0 for C_RB parametrized
independently of the linear velocity, and C(nu) nu is one vector whatever skew-symmetric
parametrization writes it. tau holds the hull lift and drag, the cross-flow drag, the fins and
the propeller; docs/remus100.md lists every term with its source.
"""

from __future__ import annotations

import math
from math import atan2, cos, exp, sin, sqrt
from typing import Mapping, NamedTuple

import numpy as np

from auv_common.numerics import clip

State = tuple[float, float, float, float, float, float, float, float, float, float, float, float]
Actuators = tuple[float, float, float]
Vec3 = tuple[float, float, float]
Vec6 = tuple[float, float, float, float, float, float]

_INV_TWO_PI = 0.5 / math.pi  # rev per rad: the propeller's K_T, K_Q are defined in rev/s


class RemusParams(NamedTuple):
    """Everything a step needs: coefficients and the quantities derived from them, all floats
    (``Minv`` 6 tuples of 6 floats, ``strips`` and ``substeps`` ints)."""

    rho: float  # kg/m^3
    W_minus_B: float  # N, net weight
    B: float  # N, buoyancy
    gx: float  # N m, x_g W - x_b B (restoring arms of g(eta))
    gy: float  # N m, y_g W - y_b B
    gz: float  # N m, z_g W - z_b B
    m: float  # kg
    x_g: float  # m, CG wrt CO
    y_g: float
    z_g: float
    I_x: float  # kg m^2, about the CO
    I_y: float
    I_z: float
    a11: float  # added mass M_A = -[X_udot, ...] (positive entries)
    a22: float
    a33: float
    a44: float
    a55: float
    a66: float
    a26: float  # -Y_rdot = -N_vdot
    a35: float  # -Z_qdot = -M_wdot
    munk_gain: float  # gain on the C_A entries coupling (u, v, w) with (q, r)
    Minv: tuple  # (M_RB + M_A)^-1 as 6 rows of 6 floats
    d1: float  # linear damping, diagonal [N s/m, N m s]
    d2: float
    d3: float
    d4: float
    d5: float
    d6: float
    fade_u: float  # s/m: d1 exp(-fade_u U_r), ...
    fade_v: float
    fade_w: float
    half_rho_S: float  # kg/m: 0.5 rho S, hull planform S
    CD_0: float  # hull parasitic drag on S
    CL_alpha: float  # hull lift slope [1/rad]
    k_induced: float  # 1 / (pi e AR)
    hull_lift_sway: float  # gain on the horizontal-plane hull lift
    cf_y: float  # kg/m^2: 0.5 rho D Cd_y dx per strip
    cf_z: float
    x_aft: float  # m
    dx: float  # m, strip length
    strips: int
    K_pp: float  # kg m^2/rad^2
    fin_k_r: float  # kg/m: 0.5 rho A_r CL_r
    fin_k_s: float
    x_r: float  # m
    x_s: float
    fin_flow_gain: float
    prop_kt: float  # kg/m: rho D^4 (n in rev/s)
    prop_kq: float  # kg: rho D^5
    KT_0: float
    KT_1: float  # dK_T/dJ of the linear fit
    KQ_0: float
    KQ_1: float
    adv: float  # 1/m: (1 - wake) / D_prop, V_a / D_prop = adv u_r
    one_minus_t: float
    roll_torque_gain: float
    T_delta: float  # s
    delta_max_r: float  # rad
    delta_max_s: float
    fin_rate_max: float  # rad/s
    T_n: float  # s
    n_max: float  # rad/s
    dt: float  # s, one control period
    substeps: int  # RK4 steps per period


# ---------------------------------------------------------------------------------------------
# Set-up (NumPy allowed: runs once)


def mass_matrices(c: Mapping[str, float]) -> tuple[np.ndarray, np.ndarray]:
    """(M_RB, M_A), 6x6, about the CO: M_RB of Fossen 2021 Ch. 3 with the CG at r_g and the
    inertia about the CO (no products of inertia), M_A of Prestero 2001 Table C.5 with its
    (v, r) and (w, q) couplings. Raises ValueError for an asymmetric M_A."""
    m = c["W"] / c["g"]
    rg = np.array([c["x_g"], c["y_g"], c["z_g"]])
    S = np.array([[0.0, -rg[2], rg[1]], [rg[2], 0.0, -rg[0]], [-rg[1], rg[0], 0.0]])
    M_RB = np.zeros((6, 6))
    M_RB[:3, :3] = m * np.eye(3)
    M_RB[:3, 3:] = -m * S
    M_RB[3:, :3] = m * S
    M_RB[3:, 3:] = np.diag([c["I_x"], c["I_y"], c["I_z"]])
    for a, b in (("Y_rdot", "N_vdot"), ("Z_qdot", "M_wdot")):
        if c[a] != c[b]:
            raise ValueError(f"added mass must be symmetric: {a} = {c[a]} but {b} = {c[b]}")
    M_A = -np.array([
        [c["X_udot"], 0.0, 0.0, 0.0, 0.0, 0.0],
        [0.0, c["Y_vdot"], 0.0, 0.0, 0.0, c["Y_rdot"]],
        [0.0, 0.0, c["Z_wdot"], 0.0, c["Z_qdot"], 0.0],
        [0.0, 0.0, 0.0, c["K_pdot"], 0.0, 0.0],
        [0.0, 0.0, c["M_wdot"], 0.0, c["M_qdot"], 0.0],
        [0.0, c["N_vdot"], 0.0, 0.0, 0.0, c["N_rdot"]],
    ])
    return M_RB, M_A


def remus_params(coeffs: Mapping[str, float], dt: float = 0.01, substeps: int = 1) -> RemusParams:
    """RemusParams of a coefficient mapping (:func:`auv_vehicles.load_coefficients`), control
    period dt [s] and RK4 steps per period. Derived here, once: M^-1, the linear damping from
    its time constants (PythonVehicleSimulator remus100.py L184-188, L339-346), the hull lift
    slope of the planform's aspect ratio (gnc.py L300-311), the strips, the propeller fit's
    slopes. Raises ValueError for a model that is not one (M not positive definite, ...)."""
    c = {k: float(v) for k, v in coeffs.items()}
    M_RB, M_A = mass_matrices(c)
    M = M_RB + M_A
    try:
        np.linalg.cholesky(M)
    except np.linalg.LinAlgError:
        raise ValueError("M_RB + M_A is not positive definite") from None
    Minv = np.linalg.inv(M)
    positive = ("T_surge", "T_sway", "T_heave", "T_yaw", "L", "D", "planform_ratio",
                "oswald", "D_prop", "J_max", "T_n", "n_max", "fin_rate_max",
                "delta_max_r", "delta_max_s")
    for k in positive:
        if not c[k] > 0.0:
            raise ValueError(f"coefficient {k} must be > 0, not {c[k]}")
    if c["T_delta"] < 0.0:
        raise ValueError(f"coefficient T_delta must be >= 0, not {c['T_delta']}")
    strips = int(c["strips"])
    if strips != c["strips"] or strips < 1:
        raise ValueError(f"coefficient strips must be a whole number >= 1, not {c['strips']}")
    if not c["x_aft"] < c["x_fore"]:
        raise ValueError("coefficient x_aft must lie aft of x_fore")
    if int(substeps) != substeps or substeps < 1 or not dt > 0.0:
        raise ValueError(f"need dt > 0 and whole substeps >= 1, not {dt}, {substeps}")

    W, B, rho = c["W"], c["B"], c["rho"]
    bg = c["z_g"] * W - c["z_b"] * B  # roll and pitch restoring stiffness [N m]
    if bg < 0.0:
        raise ValueError("the centre of gravity lies above the centre of buoyancy")
    m11, m22, m33, m44, m55, m66 = (float(x) for x in np.diag(M))
    omega_roll = math.sqrt(bg / m44)
    omega_pitch = math.sqrt(bg / m55)
    S = c["planform_ratio"] * c["L"] * c["D"]  # planform area
    AR = c["D"] * c["D"] / S  # aspect ratio b^2 / S with span b = D
    dx = (c["x_fore"] - c["x_aft"]) / strips
    kt_0, kq_0 = c["KT_0"], c["KQ_0"]
    dp = c["D_prop"]
    return RemusParams(
        rho=rho, W_minus_B=W - B, B=B, gx=c["x_g"] * W - c["x_b"] * B,
        gy=c["y_g"] * W - c["y_b"] * B, gz=bg, m=W / c["g"], x_g=c["x_g"], y_g=c["y_g"],
        z_g=c["z_g"], I_x=c["I_x"], I_y=c["I_y"], I_z=c["I_z"],
        a11=-c["X_udot"], a22=-c["Y_vdot"], a33=-c["Z_wdot"], a44=-c["K_pdot"],
        a55=-c["M_qdot"], a66=-c["N_rdot"], a26=-c["Y_rdot"], a35=-c["Z_qdot"],
        munk_gain=c["munk_gain"],
        Minv=tuple(tuple(float(x) for x in row) for row in Minv),
        d1=m11 / c["T_surge"], d2=m22 / c["T_sway"], d3=m33 / c["T_heave"],
        d4=m44 * 2.0 * c["zeta_roll"] * omega_roll, d5=m55 * 2.0 * c["zeta_pitch"] * omega_pitch,
        d6=m66 / c["T_yaw"],
        fade_u=c["fade_surge"], fade_v=c["fade_sway"], fade_w=c["fade_heave"],
        half_rho_S=0.5 * rho * S,
        CD_0=c["Cd_axial"] * math.pi * 0.5 * c["D"] * 0.5 * c["D"] / S,
        CL_alpha=math.pi * AR / (1.0 + math.sqrt(1.0 + 0.5 * AR * 0.5 * AR)),
        k_induced=1.0 / (math.pi * c["oswald"] * AR),
        hull_lift_sway=c["hull_lift_sway"],
        cf_y=0.5 * rho * c["D"] * c["Cd_crossflow_y"] * dx,
        cf_z=0.5 * rho * c["D"] * c["Cd_crossflow_z"] * dx,
        x_aft=c["x_aft"], dx=dx, strips=strips, K_pp=c["K_pp"],
        fin_k_r=0.5 * rho * c["A_r"] * c["CL_delta_r"],
        fin_k_s=0.5 * rho * c["A_s"] * c["CL_delta_s"],
        x_r=c["x_r"], x_s=c["x_s"], fin_flow_gain=c["fin_flow_gain"],
        prop_kt=rho * dp * dp * dp * dp, prop_kq=rho * dp * dp * dp * dp * dp,
        KT_0=kt_0, KT_1=(c["KT_max"] - kt_0) / c["J_max"],
        KQ_0=kq_0, KQ_1=(c["KQ_max"] - kq_0) / c["J_max"],
        adv=(1.0 - c["wake"]) / c["D_prop"], one_minus_t=1.0 - c["t_prop"],
        roll_torque_gain=c["roll_torque_gain"], T_delta=c["T_delta"],
        delta_max_r=c["delta_max_r"], delta_max_s=c["delta_max_s"],
        fin_rate_max=c["fin_rate_max"], T_n=c["T_n"], n_max=c["n_max"],
        dt=float(dt), substeps=int(substeps))


# ---------------------------------------------------------------------------------------------
# Kinematics: Fossen 2021 eqs. (2.18)-(2.29), J(eta) for zyx Euler angles


def rotation_sc(sphi: float, cphi: float, sth: float, cth: float, spsi: float,
                cpsi: float) -> tuple[float, float, float, float, float, float, float, float,
                                      float]:
    """R_b^n = R_z(psi) R_y(theta) R_x(phi) (body to NED), row by row, from the angles' sines
    and cosines (Fossen 2021 eq. 2.18)."""
    return (cpsi * cth, -spsi * cphi + cpsi * sth * sphi, spsi * sphi + cpsi * cphi * sth,
            spsi * cth, cpsi * cphi + sphi * sth * spsi, -cpsi * sphi + sth * spsi * cphi,
            -sth, cth * sphi, cth * cphi)


def rotation(phi: float, theta: float, psi: float) -> tuple[float, float, float, float, float,
                                                             float, float, float, float]:
    """R_b^n(phi, theta, psi), row by row (Fossen 2021 eq. 2.18)."""
    return rotation_sc(sin(phi), cos(phi), sin(theta), cos(theta), sin(psi), cos(psi))


def current_in_body(R: tuple[float, float, float, float, float, float, float, float, float],
                    v_c: Vec3) -> Vec3:
    """nu_c = R^T v_c: the NED current v_c [m/s] in the body axes of R = R_b^n (row by row)."""
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = R
    vn, ve, vd = v_c
    return (r11 * vn + r21 * ve + r31 * vd, r12 * vn + r22 * ve + r32 * vd,
            r13 * vn + r23 * ve + r33 * vd)


def water_velocity(s: State, v_c: Vec3) -> Vec3:
    """(u_r, v_r, w_r) [m/s]: the body's velocity through the water, nu - nu_c, in the current
    v_c [m/s, NED] (what a DVL's water track measures)."""
    uc, vc, wc = current_in_body(rotation(s[3], s[4], s[5]), v_c)
    return s[6] - uc, s[7] - vc, s[8] - wc


def euler_rates(phi: float, theta: float, p: float, q: float, r: float) -> Vec3:
    """(phi', theta', psi') = T(Theta) (p, q, r) (Fossen 2021 eqs. 2.28-2.29); singular at
    theta = +-pi/2, where zyx Euler angles are not defined."""
    return euler_rates_sc(sin(phi), cos(phi), sin(theta), cos(theta), p, q, r)


def euler_rates_sc(sphi: float, cphi: float, sth: float, cth: float, p: float, q: float,
                   r: float) -> Vec3:
    """:func:`euler_rates` from the sines and cosines of roll and pitch."""
    a = sphi * q + cphi * r
    return p + a * sth / cth, cphi * q - sphi * r, a / cth


# ---------------------------------------------------------------------------------------------
# Loads: each term of tau, of C(nu_r) nu_r, D(nu_r) nu_r and g(eta)


def coriolis(p: RemusParams, u: float, v: float, w: float, pr: float, q: float,
             r: float) -> Vec6:
    """C_RB(nu) nu + C_A(nu) nu in the m2c form of Fossen 2021 Ch. 3 (PythonVehicleSimulator
    gnc.py L139-177): C nu = (omega x a, v x a + omega x b) with (a, b) = M nu.
    ``munk_gain`` multiplies the C_A entries that couple (u, v, w) with (q, r), the ones
    PythonVehicleSimulator zeroes (remus100.py L325-334); the matrix stays skew-symmetric,
    so nu^T C nu = 0 for every gain."""
    m = p.m
    # rigid body: a = m (v + omega x r_g), b = m r_g x v + I_o omega
    ar1 = m * (u + q * p.z_g - r * p.y_g)
    ar2 = m * (v + r * p.x_g - pr * p.z_g)
    ar3 = m * (w + pr * p.y_g - q * p.x_g)
    br1 = m * (p.y_g * w - p.z_g * v) + p.I_x * pr
    br2 = m * (p.z_g * u - p.x_g * w) + p.I_y * q
    br3 = m * (p.x_g * v - p.y_g * u) + p.I_z * r
    # added mass: a = M_A11 nu1 + M_A12 nu2, b = M_A21 nu1 + M_A22 nu2
    aa1 = p.a11 * u
    aa2 = p.a22 * v + p.a26 * r
    aa3 = p.a33 * w + p.a35 * q
    ba1 = p.a44 * pr
    ba2 = p.a35 * w + p.a55 * q
    ba3 = p.a26 * v + p.a66 * r
    g = p.munk_gain
    return (q * ar3 - r * ar2 + g * (q * aa3 - r * aa2),
            r * ar1 - pr * ar3 + g * r * aa1 - pr * aa3,
            pr * ar2 - q * ar1 + pr * aa2 - g * q * aa1,
            v * ar3 - w * ar2 + q * br3 - r * br2 + v * aa3 - w * aa2 + q * ba3 - r * ba2,
            w * ar1 - u * ar3 + r * br1 - pr * br3 + g * (w * aa1 - u * aa3) + r * ba1
            - pr * ba3,
            u * ar2 - v * ar1 + pr * br2 - q * br1 + g * (u * aa2 - v * aa1) + pr * ba2
            - q * ba1)


def restoring(p: RemusParams, sphi: float, cphi: float, sth: float, cth: float) -> Vec6:
    """g(eta) of weight and buoyancy about the CO (Fossen 2021 Ch. 4, submerged vehicle;
    PythonVehicleSimulator gnc.py L342-372)."""
    wb = p.W_minus_B
    return (wb * sth, -wb * cth * sphi, -wb * cth * cphi,
            -p.gy * cth * cphi + p.gz * cth * sphi,
            p.gz * sth + p.gx * cth * cphi,
            -p.gx * cth * sphi - p.gy * sth)


def hull_lift_drag(p: RemusParams, u: float, v: float, w: float) -> Vec3:
    """(X, Y, Z) of the hull as a low-aspect-ratio wing (Beard and McLain 2012, Fossen 2021
    Sec. 8.4.2; gnc.py L236-340): in the vertical plane C_L = CL_alpha alpha, C_D = CD_0 +
    C_L^2 / (pi e AR), alpha = atan2(w, u), turned from flow to body axes; the same lift and
    induced drag of the sideslip beta = atan2(v, u) times ``hull_lift_sway``. Relative
    velocities; forces at the CO (no moment), as the source."""
    qS = p.half_rho_S * (u * u + v * v + w * w)
    Uv = sqrt(u * u + w * w)
    ca, sa = (u / Uv, w / Uv) if Uv > 0.0 else (1.0, 0.0)
    CL = p.CL_alpha * atan2(w, u)
    CD = p.CD_0 + p.k_induced * CL * CL
    Uh = sqrt(u * u + v * v)
    cb, sb = (u / Uh, v / Uh) if Uh > 0.0 else (1.0, 0.0)
    CLh = p.CL_alpha * atan2(v, u)
    CDh = p.k_induced * CLh * CLh
    g = p.hull_lift_sway * qS
    return (qS * (sa * CL - ca * CD) + g * (sb * CLh - cb * CDh),
            -g * (sb * CDh + cb * CLh),
            -qS * (sa * CD + ca * CL))


def crossflow(p: RemusParams, v: float, w: float, q: float, r: float) -> tuple[float, float,
                                                                               float, float]:
    """(Y, Z, M, N) of the cross-flow drag by strip theory (Fossen 2021 Ch. 6, the cross-flow
    drag principle; PythonVehicleSimulator gnc.py L204-233): the strip at x sees the local
    sway v + x r and heave w - x q and adds -0.5 rho D Cd dx (.)|.| there, at its midpoint;
    relative velocities."""
    Y = 0.0
    Z = 0.0
    M = 0.0
    N = 0.0
    for j in range(p.strips):
        x = p.x_aft + (j + 0.5) * p.dx
        vy = v + x * r
        fy = vy * abs(vy)
        vz = w - x * q
        fz = vz * abs(vz)
        Y -= fy
        N -= x * fy
        Z -= fz
        M += x * fz
    return p.cf_y * Y, p.cf_z * Z, p.cf_z * M, p.cf_y * N


def fin_force(k: float, U2: float, delta: float, u_r: float, v_fin: float,
              flow_gain: float) -> float:
    """Normal force of a fin pair [N]: k (U2 delta + flow_gain |u_r| v_fin) = 0.5 rho A C_L
    u_r^2 alpha with the angle of attack alpha = delta + v_fin / u_r, the flow angle of the
    fin's local cross velocity v_fin in Prestero's (2001, Table C.10: Y_uvf, Y_urf, ...)
    small-angle form, written without the division; U2 the in-plane speed squared as
    PythonVehicleSimulator remus100.py L359-370."""
    return k * (U2 * delta + flow_gain * abs(u_r) * v_fin)


def fin_lift_coefficient(p: RemusParams) -> tuple[float, float]:
    """(k_r, k_s) = 0.5 rho A C_L of the rudder and the stern planes [N/(rad (m/s)^2)]: the
    normal force per radian of deflection per (m/s)^2 at zero flow angle."""
    return p.fin_k_r, p.fin_k_s


def rudder_yaw_moment(p: RemusParams, delta_r: float, u_r: float) -> float:
    """Yaw moment N [N m] of the rudder at angle delta_r [rad] in straight flow of relative
    surge speed u_r [m/s] (no sway, no yaw rate): -x_r k_r u_r^2 delta_r."""
    return -p.x_r * fin_force(p.fin_k_r, u_r * u_r, delta_r, u_r, 0.0, 0.0)


def stern_pitch_moment(p: RemusParams, delta_s: float, u_r: float) -> float:
    """Pitch moment M [N m] of the stern planes at delta_s [rad] in straight flow of relative
    surge speed u_r [m/s]: x_s k_s u_r^2 delta_s (negative for delta_s > 0: nose down)."""
    return p.x_s * fin_force(p.fin_k_s, u_r * u_r, delta_s, u_r, 0.0, 0.0)


def _open_water(k0: float, k1: float, ns: float, adv: float) -> float:
    """K(J) |ns| ns with K(J) = k0 + k1 J and J = adv / ns, adv = V_a / D [1/s], for ns > 0
    [rev/s]; k0 |ns| ns for ns <= 0 (braking), as PythonVehicleSimulator remus100.py L307-319.
    Written as k0 |ns| ns + k1 adv |ns|: no division, so ns -> 0 is exact (it gives 0)."""
    if ns > 0.0:
        return k0 * ns * ns + k1 * adv * ns
    return k0 * ns * abs(ns)


def propeller_thrust(p: RemusParams, n: float, u_r: float) -> float:
    """Surge force on the hull [N]: (1 - t) rho D^4 K_T(J) |n| n at propeller speed n [rad/s]
    and relative surge speed u_r [m/s], J = V_a / (n D), V_a = (1 - wake) u_r, n in rev/s in
    the coefficients (Fossen 2021 Sec. 8.4.2, Allen et al. 2000, PythonVehicleSimulator
    remus100.py L283-319, L374)."""
    return p.one_minus_t * p.prop_kt * _open_water(p.KT_0, p.KT_1, n * _INV_TWO_PI,
                                                   p.adv * u_r)


def propeller_roll_moment(p: RemusParams, n: float, u_r: float) -> float:
    """Roll moment on the hull [N m]: roll_torque_gain rho D^5 K_Q(J) |n| n (remus100.py
    L312-319, L377)."""
    return p.roll_torque_gain * p.prop_kq * _open_water(p.KQ_0, p.KQ_1, n * _INV_TWO_PI,
                                                        p.adv * u_r)


def propeller_for_thrust(p: RemusParams, X: float, u_r: float) -> float:
    """Propeller speed [rad/s] whose surge force :func:`propeller_thrust` is X [N] at the
    relative surge speed u_r [m/s]: for X >= 0 the larger root of the quadratic K_T0 ns^2 +
    K_T1 adv u_r ns = X / ((1 - t) rho D^4) (each of its two forms where it does not cancel);
    for X < 0 the braking branch ns = -sqrt(-c / K_T0)."""
    c = X / (p.one_minus_t * p.prop_kt)
    if c < 0.0:
        return -sqrt(-c / p.KT_0) / _INV_TWO_PI
    hb = 0.5 * p.KT_1 * p.adv * u_r
    root = sqrt(hb * hb + p.KT_0 * c)
    ns = (root - hb) / p.KT_0 if hb <= 0.0 else c / (root + hb)
    return ns / _INV_TWO_PI


def steady_propeller(p: RemusParams, U: float) -> float:
    """Propeller speed [rad/s] that holds the surge speed U >= 0 [m/s] in straight, level
    motion in still water (v = w = p = q = r = 0, fins at zero): (1 - t) T(n, U) equals the
    hull drag 0.5 rho S CD_0 U^2 plus the low-speed damping d1 exp(-fade U) U, solved in
    closed form by :func:`propeller_for_thrust`."""
    drag = p.half_rho_S * p.CD_0 * U * U + p.d1 * exp(-p.fade_u * U) * U
    return propeller_for_thrust(p, drag, U)


def net_force(p: RemusParams, sphi: float, cphi: float, sth: float, cth: float, u: float,
              v: float, w: float, pr: float, q: float, r: float, act: Actuators) -> Vec6:
    """tau - C(nu_r) nu_r - D(nu_r) nu_r - g(eta) for the relative velocity (u, ..., r) and
    the actuators ``act``: the right-hand side of M nu_r' (module docstring)."""
    delta_r, delta_s, n = act
    Cx, Cy, Cz, Ck, Cm, Cn = coriolis(p, u, v, w, pr, q, r)
    gx, gy, gz, gk, gm, gn = restoring(p, sphi, cphi, sth, cth)
    hx, hy, hz = hull_lift_drag(p, u, v, w)
    cy, cz, cm, cn = crossflow(p, v, w, q, r)
    U_r = sqrt(u * u + v * v + w * w)
    F_r = fin_force(p.fin_k_r, u * u + v * v, delta_r, u, v + p.x_r * r, p.fin_flow_gain)
    F_s = fin_force(p.fin_k_s, u * u + w * w, delta_s, u, w - p.x_s * q, p.fin_flow_gain)
    X = (propeller_thrust(p, n, u) - F_r * delta_r - F_s * delta_s + hx
         - p.d1 * exp(-p.fade_u * U_r) * u)
    Y = -F_r + hy + cy - p.d2 * exp(-p.fade_v * U_r) * v
    Z = -F_s + hz + cz - p.d3 * exp(-p.fade_w * U_r) * w
    K = propeller_roll_moment(p, n, u) + p.K_pp * pr * abs(pr) - p.d4 * pr
    M = p.x_s * F_s + cm - p.d5 * q
    N = -p.x_r * F_r + cn - p.d6 * r
    return X - Cx - gx, Y - Cy - gy, Z - Cz - gz, K - Ck - gk, M - Cm - gm, N - Cn - gn


def _row(mi: Vec6, f0: float, f1: float, f2: float, f3: float, f4: float, f5: float) -> float:
    """One row of M^-1 times the force vector."""
    return mi[0] * f0 + mi[1] * f1 + mi[2] * f2 + mi[3] * f3 + mi[4] * f4 + mi[5] * f5


def derivative(p: RemusParams, s: State, act: Actuators, v_c: Vec3) -> State:
    """d/dt of the state s for the actuators ``act`` and the NED current v_c [m/s]:
    kinematics J(eta) nu (Fossen 2021 eqs. 2.18-2.29) with the absolute velocity, kinetics
    with the relative one (module docstring)."""
    x, y, z, phi, theta, psi, u, v, w, pr, q, r = s
    sphi, cphi = sin(phi), cos(phi)
    sth, cth = sin(theta), cos(theta)
    spsi, cpsi = sin(psi), cos(psi)
    R = rotation_sc(sphi, cphi, sth, cth, spsi, cpsi)
    r11, r12, r13, r21, r22, r23, r31, r32, r33 = R
    uc, vc, wc = current_in_body(R, v_c)
    f0, f1, f2, f3, f4, f5 = net_force(p, sphi, cphi, sth, cth, u - uc, v - vc, w - wc, pr, q,
                                       r, act)
    m0, m1, m2, m3, m4, m5 = p.Minv
    phi_d, theta_d, psi_d = euler_rates_sc(sphi, cphi, sth, cth, pr, q, r)
    return (r11 * u + r12 * v + r13 * w, r21 * u + r22 * v + r23 * w, r31 * u + r32 * v + r33 * w,
            phi_d, theta_d, psi_d,
            _row(m0, f0, f1, f2, f3, f4, f5) + vc * r - wc * q,  # nu_c' = nu_c x omega
            _row(m1, f0, f1, f2, f3, f4, f5) + wc * pr - uc * r,
            _row(m2, f0, f1, f2, f3, f4, f5) + uc * q - vc * pr,
            _row(m3, f0, f1, f2, f3, f4, f5),
            _row(m4, f0, f1, f2, f3, f4, f5),
            _row(m5, f0, f1, f2, f3, f4, f5))


derivative.compile_inline = False  # 4 calls per RK4 step: inlined, 3x the compile time


# ---------------------------------------------------------------------------------------------
# Integration


def _axpy(s: State, a: float, k: State) -> State:
    """s + a k for 12-tuples."""
    return (s[0] + a * k[0], s[1] + a * k[1], s[2] + a * k[2], s[3] + a * k[3],
            s[4] + a * k[4], s[5] + a * k[5], s[6] + a * k[6], s[7] + a * k[7],
            s[8] + a * k[8], s[9] + a * k[9], s[10] + a * k[10], s[11] + a * k[11])


def _rk4_sum(k1: State, k2: State, k3: State, k4: State) -> State:
    """k1 + 2 k2 + 2 k3 + k4 for 12-tuples."""
    return (k1[0] + 2.0 * (k2[0] + k3[0]) + k4[0], k1[1] + 2.0 * (k2[1] + k3[1]) + k4[1],
            k1[2] + 2.0 * (k2[2] + k3[2]) + k4[2], k1[3] + 2.0 * (k2[3] + k3[3]) + k4[3],
            k1[4] + 2.0 * (k2[4] + k3[4]) + k4[4], k1[5] + 2.0 * (k2[5] + k3[5]) + k4[5],
            k1[6] + 2.0 * (k2[6] + k3[6]) + k4[6], k1[7] + 2.0 * (k2[7] + k3[7]) + k4[7],
            k1[8] + 2.0 * (k2[8] + k3[8]) + k4[8], k1[9] + 2.0 * (k2[9] + k3[9]) + k4[9],
            k1[10] + 2.0 * (k2[10] + k3[10]) + k4[10],
            k1[11] + 2.0 * (k2[11] + k3[11]) + k4[11])


def rk4_step(p: RemusParams, s: State, act: Actuators, v_c: Vec3, h: float) -> State:
    """One classical RK4 step of length h [s], actuators and current held over it."""
    h2 = 0.5 * h
    k1 = derivative(p, s, act, v_c)
    k2 = derivative(p, _axpy(s, h2, k1), act, v_c)
    k3 = derivative(p, _axpy(s, h2, k2), act, v_c)
    k4 = derivative(p, _axpy(s, h, k3), act, v_c)
    return _axpy(s, h / 6.0, _rk4_sum(k1, k2, k3, k4))  # RK4 weights (1, 2, 2, 1) / 6


def fin_step(delta: float, cmd: float, decay: float, max_change: float, limit: float) -> float:
    """One fin over a step: the exact first-order response to the held command, cmd + (delta
    - cmd) decay with decay = exp(-h / T_delta); its change limited to max_change (rate limit
    times h); the angle limited to +-limit."""
    change = clip((cmd - delta) * (1.0 - decay), -max_change, max_change)
    return clip(delta + change, -limit, limit)


def actuator_step(p: RemusParams, act: Actuators, cmd: Actuators, h: float) -> Actuators:
    """Actuators after h [s] of the command ``cmd`` (delta_r, delta_s [rad], n [rad/s]): each
    fin first order with T_delta, then its rate limit, then its angle limit (:func:`fin_step`);
    the propeller first order with T_n, then its speed limit +-n_max. Exact for the held
    command while no limit acts."""
    delta_r, delta_s, n = act
    cr, cs, cn = cmd
    decay = exp(-h / p.T_delta) if p.T_delta > 0.0 else 0.0
    max_change = p.fin_rate_max * h
    n_decay = exp(-h / p.T_n)
    return (fin_step(delta_r, cr, decay, max_change, p.delta_max_r),
            fin_step(delta_s, cs, decay, max_change, p.delta_max_s),
            clip(cn + (n - cn) * n_decay, -p.n_max, p.n_max))


def remus_step(p: RemusParams, t: float, s: State, act: Actuators, cmd: Actuators,
               v_c: Vec3) -> tuple[State, Actuators]:
    """One control period p.dt from time t [s]: p.substeps RK4 steps, each with the
    actuators held (:func:`rk4_step`) and then advanced toward ``cmd`` (:func:`actuator_step`);
    the current v_c [m/s, NED] held. Returns (state, actuators)."""
    h = p.dt / p.substeps
    for _ in range(p.substeps):
        s = rk4_step(p, s, act, v_c, h)
        act = actuator_step(p, act, cmd, h)
    return s, act


# ---------------------------------------------------------------------------------------------
# Environment and sensors


def current_ned(speed: float, direction: float, vertical: float) -> Vec3:
    """NED current (v_n, v_e, v_d) [m/s] of a horizontal speed [m/s] flowing TOWARD
    ``direction`` [rad] from north, clockwise (east = pi/2; the oceanographic convention,
    PythonVehicleSimulator's beta_c), and a vertical speed, down positive."""
    return speed * cos(direction), speed * sin(direction), vertical


def gauss_markov_step(x: float, mu: float, sigma: float, w: float, h: float) -> float:
    """First-order Gauss-Markov process x' = -mu x + sigma n(t), n unit white noise, over h
    [s], exactly: x e^(-mu h) + sigma sqrt((1 - e^(-2 mu h)) / (2 mu)) w for a pre-drawn
    standard normal w (Fossen 2021 Ch. 10, ocean currents; mu >= 0 [1/s], stationary variance
    sigma^2 / (2 mu)). mu = 0 is the random walk x + sigma sqrt(h) w, its limit."""
    if mu == 0.0:
        return x + sigma * sqrt(h) * w
    return x * exp(-mu * h) + sigma * sqrt(-math.expm1(-2.0 * mu * h) / (2.0 * mu)) * w


def measure(s: State, white: State, bias: State, std: State) -> State:
    """Measured = true + bias + std * white, quantity by quantity, for 12-tuples (white
    pre-drawn standard normals)."""
    return (s[0] + bias[0] + std[0] * white[0], s[1] + bias[1] + std[1] * white[1],
            s[2] + bias[2] + std[2] * white[2], s[3] + bias[3] + std[3] * white[3],
            s[4] + bias[4] + std[4] * white[4], s[5] + bias[5] + std[5] * white[5],
            s[6] + bias[6] + std[6] * white[6], s[7] + bias[7] + std[7] * white[7],
            s[8] + bias[8] + std[8] * white[8], s[9] + bias[9] + std[9] * white[9],
            s[10] + bias[10] + std[10] * white[10], s[11] + bias[11] + std[11] * white[11])


measure.compile_inline = False  # docs/engine.md: compiled as a function of its own



# ---------------------------------------------------------------------------------------------
# The laws' nominal models: fits of this one (NumPy allowed: runs once)


def mass_diagonal(p: RemusParams) -> tuple[float, float, float, float, float, float]:
    """M's diagonal (m11 ... m66, rigid body and added mass) [kg, kg m^2]."""
    return tuple(float(x) for x in np.diag(np.linalg.inv(np.array(p.Minv))))  # type: ignore


def hydrodynamic_load(p: RemusParams, u: float, w: float, q: float, r: float) -> Vec6:
    """The hydrodynamic force of :func:`net_force` at (u, 0, w, 0, q, r) in level attitude
    with Coriolis and restoring taken out, propeller and fins at zero."""
    f = net_force(p, 0.0, 1.0, 0.0, 1.0, u, 0.0, w, 0.0, q, r, (0.0, 0.0, 0.0))
    c = coriolis(p, u, 0.0, w, 0.0, q, r)
    return tuple(fi + ci for fi, ci in zip(f, c))  # type: ignore[return-value]


def damping_fit(xs: np.ndarray, forces: np.ndarray) -> tuple[float, float]:
    """(d, d2): the least-squares fit of d x + d2 |x| x to -forces at xs."""
    a = np.column_stack((xs, np.abs(xs) * xs))
    d, d2 = np.linalg.lstsq(a, -forces, rcond=None)[0]
    return float(d), float(d2)


def vertical_nominal(p: RemusParams, U: float, u_span: float, w_span: float, q_span: float,
                     points: int) -> dict[str, float]:
    """The coefficients of the laws' vertical-plane model (the paper's eq. 5: m11, m22, m33,
    d11, d22, d33, du2, dw2, dq2, B, l_cb; the cubic terms zero) that best fit this model near
    straight, level motion at speed U [m/s]: the inertias are M's diagonal; each damping pair
    is the :func:`damping_fit` of the :func:`hydrodynamic_load` at ``points`` values of u in
    U (1 -+ u_span) (surge), of w in +-w_span U (heave) and of q in +-q_span rad/s (pitch), the
    others at (U, 0, 0); buoyancy and metacentric height from the restoring pitch moment."""
    us = np.linspace(U - u_span * U, U + u_span * U, points)
    ws = np.linspace(-w_span * U, w_span * U, points)
    qs = np.linspace(-q_span, q_span, points)
    d11, du2 = damping_fit(us, np.array([hydrodynamic_load(p, u, 0.0, 0.0, 0.0)[0]
                                         for u in us]))
    d22, dw2 = damping_fit(ws, np.array([hydrodynamic_load(p, U, w, 0.0, 0.0)[2] for w in ws]))
    d33, dq2 = damping_fit(qs, np.array([hydrodynamic_load(p, U, 0.0, q, 0.0)[4] for q in qs]))
    m11, _, m22, _, m33, _ = mass_diagonal(p)
    return {"m11": m11, "m22": m22, "m33": m33,
            "d11": d11, "d22": d22, "d33": d33, "du2": du2, "du3": 0.0, "dw2": dw2,
            "dw3": 0.0, "dq2": dq2, "dq3": 0.0, "B": p.B, "l_cb": p.gz / p.B}


def yaw_nominal(p: RemusParams, U: float, r_span: float, points: int) -> tuple[float, float,
                                                                               float]:
    """(m66, d66, dr2): the yaw inertia (M's diagonal) and the :func:`damping_fit` of the
    :func:`hydrodynamic_load`'s yaw moment at ``points`` yaw rates in +-r_span rad/s, at surge
    speed U [m/s] with no sway: the yaw channel's nominal model, as :func:`vertical_nominal`
    fits the pitch channel's."""
    rs = np.linspace(-r_span, r_span, points)
    d66, dr2 = damping_fit(rs, np.array([hydrodynamic_load(p, U, 0.0, 0.0, float(r))[5]
                                         for r in rs]))
    return mass_diagonal(p)[5], d66, dr2
