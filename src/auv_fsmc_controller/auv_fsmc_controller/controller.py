"""Dynamics controller of eq. (24) on the nominal model, with SMC, FSMC or boundary-layer SMC.

ROS-free. ``law``:
- ``smc``: fixed kappa_u, kappa_q and the discontinuous sgn of eq. (24);
- ``fsmc``: kappa_u, kappa_q tuned by fuzzy logic, eq. (29); still sgn;
- ``smc_bl``: fixed gains, sgn replaced by sat(e / phi) (a boundary layer; not in the paper);
- ``robust``: no switching term; the lumped disturbance and model error are cancelled by a
  disturbance observer fed with the applied (saturated) wrench (not in the paper; with the
  guidance's command filter, docs/robust_law.md).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Mapping, NamedTuple, Protocol, Sequence

from auv_common.config import section
from auv_common.vehicle import Coefficients

from auv_fsmc_controller.fuzzy import FuzzyGain

LAWS = ("smc", "fsmc", "smc_bl", "robust")


class NominalModel(Protocol):
    """The coefficient fields eq. (24) reads (auv_common.vehicle.Coefficients fits)."""

    m11: float
    m22: float
    m33: float
    d11: float
    d33: float
    du2: float
    du3: float
    dq2: float
    dq3: float
    B: float
    l_cb: float


class Reference(Protocol):
    """What eq. (24) needs from the guidance (auv_los_guidance GuidanceOutput fits)."""

    alpha: float
    alpha_dot: float
    u_d: float
    u_d_dot: float
    q_d: float
    q_d_dot: float
    sigma: float  # nu_e - nu_los


def sgn(x: float) -> float:
    """Sign with sgn(0) = 0."""
    return (x > 0.0) - (x < 0.0)


def sat(x: float) -> float:
    return max(-1.0, min(1.0, x))


@dataclass(frozen=True)
class ControllerGains:
    k3: float  # 1/s, surge-speed gain of eq. (23)
    k4: float  # 1/s, pitch-rate gain of eq. (23)
    kappa_u: float  # m/s^2, SMC gain (fsmc: initial value kappa_u0)
    kappa_q: float  # rad/s^2, SMC gain (fsmc: initial value kappa_q0)
    gamma: float  # cross-term weight of V1 (guidance.gamma); eq. (24) feeds back sigma / gamma
    tau_u_max: float  # N, actuator limit (inf: none)
    tau_q_max: float  # N m
    boundary_layer_u: float = 0.01  # m/s, smc_bl only
    boundary_layer_q: float = 0.005  # rad/s, smc_bl only
    dob_omega_u: float = 5.0  # rad/s, robust only: surge observer bandwidth
    dob_omega_q: float = 5.0  # rad/s, robust only: pitch observer bandwidth
    sigma_gain: float = 1.0  # 1/s^2, robust only: lambda on sigma (the paper's law: 1/gamma)


@dataclass(frozen=True)
class FuzzyTuning:
    kappa_u_min: float
    kappa_u_max: float
    kappa_q_min: float
    kappa_q_max: float
    input_scale_u: float  # m^2/s^3
    input_scale_q: float  # rad^2/s^3
    rate_u: float  # m/s^3
    rate_q: float  # rad/s^3
    width: float  # Gaussian width on the normalised input


class ControlOutput(NamedTuple):
    tau_u: float  # N, after saturation
    tau_q: float  # N m, after saturation
    u_e: float  # m/s
    q_e: float  # rad/s
    kappa_u: float  # m/s^2 (robust: the disturbance estimate d_u_hat / m11_bar)
    kappa_q: float  # rad/s^2 (robust: d_q_hat / m33_bar)
    delta_kappa_u: float
    delta_kappa_q: float
    saturated_u: bool
    saturated_q: bool


class DisturbanceObserver:
    """First-order observer of the lumped input disturbance d of m v' = tau + F(x) + d.

    d_hat = p + L m v, p' = -L (tau + F + d_hat), so d_hat' = L (d - d_hat) without
    differentiating v (Chen 2000). tau is the wrench actually applied (after the actuator
    limit), so the estimate follows the true d through saturation: it cannot wind up.
    Explicit Euler at the control rate; d_hat(0) = 0.
    """

    def __init__(self, bandwidth: float, inertia: float) -> None:
        self.L = bandwidth  # rad/s
        self.Lm = bandwidth * inertia
        self.p: float | None = None
        self.d_hat = 0.0
        self._last = 0.0  # tau + F of the last step

    def update(self, h: float, v: float) -> float:
        """d_hat at the new velocity v, after a step of h [s]."""
        if self.p is None:
            self.p = -self.Lm * v
        elif h > 0.0:
            self.p -= h * self.L * (self._last + self.d_hat)
        self.d_hat = self.p + self.Lm * v
        return self.d_hat

    def applied(self, tau: float, f: float) -> None:
        """Record the applied input tau and the model term F(x) of this step."""
        self._last = tau + f


def _clip(value: float, limit: float) -> tuple[float, bool]:
    if value > limit:
        return limit, True
    if value < -limit:
        return -limit, True
    return value, False


class DynamicsController:
    """Eq. (24). Call :meth:`update` once per control step."""

    def __init__(self, nominal: NominalModel, gains: ControllerGains, law: str,
                 fuzzy: FuzzyTuning | None = None) -> None:
        if law not in LAWS:
            raise ValueError(f"controller.law: unknown law {law!r}; allowed: {list(LAWS)}")
        if law == "fsmc" and fuzzy is None:
            raise ValueError("controller.law: 'fsmc' needs the fuzzy tuning parameters")
        self.n = nominal
        self.g = gains
        self.law = law
        self._t: float | None = None
        self.kappa_u = gains.kappa_u
        self.kappa_q = gains.kappa_q
        self._boundary_layer = law == "smc_bl"
        # constant products of eq. (24), formed as its left-to-right evaluation forms them
        self._neg_m22_minus_m11 = -(nominal.m22 - nominal.m11)
        self._B_l_cb = nominal.B * nominal.l_cb
        self._fuzzy_u = self._fuzzy_q = None
        self._dob_u = self._dob_q = None
        if law == "robust":
            self._dob_u = DisturbanceObserver(gains.dob_omega_u, nominal.m11)
            self._dob_q = DisturbanceObserver(gains.dob_omega_q, nominal.m33)
        if law == "fsmc":
            f = fuzzy
            self._fuzzy_u = FuzzyGain(gains.kappa_u, f.kappa_u_min, f.kappa_u_max,
                                      f.input_scale_u, f.rate_u, f.width)
            self._fuzzy_q = FuzzyGain(gains.kappa_q, f.kappa_q_min, f.kappa_q_max,
                                      f.input_scale_q, f.rate_q, f.width)

    def update(self, t: float, state: Sequence[float], ref: Reference) -> ControlOutput:
        """Wrench (tau_u, tau_q) for the state (x, z, theta, u, w, q) at time t [s]."""
        n, g = self.n, self.g
        h = 0.0 if self._t is None else t - self._t
        self._t = t
        _, _, theta, u, w, q = state
        u_e = u - ref.u_d
        q_e = q - ref.q_d
        d_ku = d_kq = 0.0
        fuzzy_u, fuzzy_q = self._fuzzy_u, self._fuzzy_q
        if fuzzy_u is not None:
            self.kappa_u = kappa_u = fuzzy_u.update(h, u_e)  # eq. (29)
            self.kappa_q = kappa_q = fuzzy_q.update(h, q_e)
            d_ku, d_kq = fuzzy_u.delta, fuzzy_q.delta
        else:
            kappa_u, kappa_q = self.kappa_u, self.kappa_q
        if self._dob_u is not None:
            return self._robust(h, theta, u, w, q, u_e, q_e, ref)
        if self._boundary_layer:  # smc_bl: sat(e / phi) instead of sgn(e)
            switch_u, switch_q = sat(u_e / g.boundary_layer_u), sat(q_e / g.boundary_layer_q)
        else:
            switch_u, switch_q = sgn(u_e), sgn(q_e)
        tau_u = (n.m22 * w * q + (n.d11 + n.du2 * abs(u) + n.du3 * u * u) * u
                 + n.m11 * (ref.u_d_dot - (g.k3 + ref.alpha_dot * math.tan(ref.alpha)) * u_e
                            - kappa_u * switch_u))  # eq. (24)
        tau_q = (self._neg_m22_minus_m11 * u * w + self._B_l_cb * math.sin(theta)
                 + (n.d33 + n.dq2 * abs(q) + n.dq3 * q * q) * q
                 + n.m33 * (ref.q_d_dot - g.k4 * q_e - ref.sigma / g.gamma
                            - kappa_q * switch_q))
        tau_u, sat_u = _clip(tau_u, g.tau_u_max)
        tau_q, sat_q = _clip(tau_q, g.tau_q_max)
        return ControlOutput(tau_u, tau_q, u_e, q_e, kappa_u, kappa_q,
                             d_ku, d_kq, sat_u, sat_q)


    def _robust(self, h: float, theta: float, u: float, w: float, q: float, u_e: float,
                q_e: float, ref: Reference) -> ControlOutput:
        """Eq. (24) with kappa sgn(e) replaced by the observed disturbance d_hat / m_bar."""
        n, g = self.n, self.g
        d_u = self._dob_u.update(h, u)
        d_q = self._dob_q.update(h, q)
        f_u = -(n.m22 * w * q + (n.d11 + n.du2 * abs(u) + n.du3 * u * u) * u)  # F_u(x)
        f_q = -(self._neg_m22_minus_m11 * u * w + self._B_l_cb * math.sin(theta)
                + (n.d33 + n.dq2 * abs(q) + n.dq3 * q * q) * q)  # F_q(x)
        tau_u = -f_u + n.m11 * (ref.u_d_dot - (g.k3 + ref.alpha_dot * math.tan(ref.alpha))
                                * u_e) - d_u
        tau_q = -f_q + n.m33 * (ref.q_d_dot - g.k4 * q_e - g.sigma_gain * ref.sigma) - d_q
        tau_u, sat_u = _clip(tau_u, g.tau_u_max)
        tau_q, sat_q = _clip(tau_q, g.tau_q_max)
        self._dob_u.applied(tau_u, f_u)
        self._dob_q.applied(tau_q, f_q)
        ku, kq = d_u / n.m11, d_q / n.m33
        self.kappa_u, self.kappa_q = ku, kq
        return ControlOutput(tau_u, tau_q, u_e, q_e, ku, kq, 0.0, 0.0, sat_u, sat_q)


def controller_from_config(cfg: Mapping[str, object], law: str | None = None
                           ) -> DynamicsController:
    """Eq. (24) on the nominal model of a validated flat config; ``law`` overrides the file."""
    c = section(cfg, "controller")
    gains = ControllerGains(c["k3"], c["k4"], c["kappa_u"], c["kappa_q"],
                            float(cfg["guidance.gamma"]), c["tau_u_max"], c["tau_q_max"],
                            c["boundary_layer_u"], c["boundary_layer_q"], c["dob_omega_u"],
                            c["dob_omega_q"], c["sigma_gain"])
    fuzzy = FuzzyTuning(**section(cfg, "fuzzy"))
    return DynamicsController(Coefficients.from_mapping(section(cfg, "nominal")), gains,
                              law or str(c["law"]), fuzzy)
