"""Dynamics controller, eq. (24): hand evaluation, laws, sgn(0), boundary layer, saturation."""

from __future__ import annotations

import math
from typing import NamedTuple

import pytest
from auv_common.config import section
from auv_common.vehicle import Coefficients
from auv_fsmc_controller.controller import (
    ControllerGains,
    DynamicsController,
    FuzzyTuning,
    controller_from_config,
    sat,
    sgn,
)
from auv_fsmc_controller.fuzzy import infer

NOMINAL = Coefficients(m11=892.8, m22=1706.4, m33=3654.9, d11=22.95, d22=138.0, d33=340.0,
                       du2=3.0, du3=2.0, dw2=920.1, dw3=750.0, dq2=40.0, dq3=30.0,
                       B=10690.9, l_cb=0.00455)
GAINS = ControllerGains(k3=10.0, k4=4.0, kappa_u=0.5, kappa_q=0.3, gamma=0.15,
                        tau_u_max=math.inf, tau_q_max=math.inf,
                        boundary_layer_u=0.01, boundary_layer_q=0.005)
FUZZY = FuzzyTuning(kappa_u_min=0.0, kappa_u_max=2.0, kappa_q_min=0.0, kappa_q_max=2.0,
                    input_scale_u=0.01, input_scale_q=0.01, rate_u=0.5, rate_q=0.5, width=0.25)


class Ref(NamedTuple):
    alpha: float = 0.05
    alpha_dot: float = 0.02
    u_d: float = 1.9975
    u_d_dot: float = -0.002
    q_d: float = 0.01
    q_d_dot: float = 0.003
    sigma: float = 0.004


STATE = (10.0, 11.0, 0.08, 1.8, 0.1, 0.02)  # x, z, theta, u, w, q


def test_sgn():
    assert sgn(0.0) == 0
    assert sgn(-0.0) == 0
    assert sgn(3.2) == 1 and sgn(1e-300) == 1
    assert sgn(-3.2) == -1 and sgn(-1e-300) == -1


def test_sat():
    assert (sat(-5.0), sat(-0.3), sat(0.0), sat(0.7), sat(2.0)) == (-1.0, -0.3, 0.0, 0.7, 1.0)


def test_eq24_hand_evaluation():
    """tau_u, tau_q of eq. (24) written out with numbers for one state and reference."""
    c = DynamicsController(NOMINAL, GAINS, "smc")
    out = c.update(0.0, STATE, Ref())
    theta, u, w, q = 0.08, 1.8, 0.1, 0.02
    u_e = 1.8 - 1.9975  # < 0: sgn = -1
    q_e = 0.02 - 0.01  # > 0: sgn = +1
    tau_u = (1706.4 * w * q + (22.95 + 3.0 * abs(u) + 2.0 * u * u) * u
             + 892.8 * (-0.002 - (10.0 + 0.02 * math.tan(0.05)) * u_e - 0.5 * -1.0))
    tau_q = (-(1706.4 - 892.8) * u * w + 10690.9 * 0.00455 * math.sin(theta)
             + (340.0 + 40.0 * abs(q) + 30.0 * q * q) * q
             + 3654.9 * (0.003 - 4.0 * q_e - 0.004 / 0.15 - 0.3 * 1.0))
    assert out.u_e == pytest.approx(u_e) and out.q_e == pytest.approx(q_e)
    assert out.tau_u == pytest.approx(tau_u, rel=1e-13)
    assert out.tau_q == pytest.approx(tau_q, rel=1e-13)
    assert (out.kappa_u, out.kappa_q) == (0.5, 0.3)
    assert (out.delta_kappa_u, out.delta_kappa_q) == (0.0, 0.0)
    assert not out.saturated_u and not out.saturated_q


def test_eq24_gamma_one_is_the_papers_law():
    """With gamma = 1 the feedback term is exactly the paper's -(nu_e - nu_LOS)."""
    g1 = ControllerGains(**{**GAINS.__dict__, "gamma": 1.0})
    a = DynamicsController(NOMINAL, g1, "smc").update(0.0, STATE, Ref(sigma=0.004))
    b = DynamicsController(NOMINAL, g1, "smc").update(0.0, STATE, Ref(sigma=0.0))
    assert a.tau_q - b.tau_q == pytest.approx(-3654.9 * 0.004, rel=1e-9)


def test_sgn_zero_in_the_law():
    """u_e = 0 and q_e = 0 exactly: the switching terms vanish (sgn(0) = 0)."""
    ref = Ref(u_d=STATE[3], q_d=STATE[5])
    smc = DynamicsController(NOMINAL, GAINS, "smc").update(0.0, STATE, ref)
    no_switch = ControllerGains(**{**GAINS.__dict__, "kappa_u": 1e-300, "kappa_q": 1e-300})
    base = DynamicsController(NOMINAL, no_switch, "smc").update(0.0, STATE, ref)
    assert smc.tau_u == base.tau_u and smc.tau_q == base.tau_q


def test_unknown_law_raises_naming_parameter():
    with pytest.raises(ValueError, match="controller.law") as err:
        DynamicsController(NOMINAL, GAINS, "pid")
    assert "pid" in str(err.value)
    with pytest.raises(ValueError, match="controller.law"):
        DynamicsController(NOMINAL, GAINS, "fsmc", fuzzy=None)


def _tau_at_errors(law, u_e, q_e):
    ref = Ref(u_d=STATE[3] - u_e, q_d=STATE[5] - q_e)
    return DynamicsController(NOMINAL, GAINS, law, FUZZY).update(0.0, STATE, ref)


def test_smc_bl_continuous_smc_discontinuous_across_zero():
    eps = 1e-9
    bl_p, bl_m = _tau_at_errors("smc_bl", eps, eps), _tau_at_errors("smc_bl", -eps, -eps)
    sm_p, sm_m = _tau_at_errors("smc", eps, eps), _tau_at_errors("smc", -eps, -eps)
    # boundary layer: change ~ m11 (k3 + kappa_u / phi) 2 eps, i.e. ~1e-4 N
    assert abs(bl_p.tau_u - bl_m.tau_u) < 1e-3
    assert abs(bl_p.tau_q - bl_m.tau_q) < 1e-2
    # discontinuous sgn: jump of 2 m11 kappa_u and 2 m33 kappa_q
    assert sm_m.tau_u - sm_p.tau_u == pytest.approx(2 * 892.8 * 0.5, rel=1e-6)
    assert sm_m.tau_q - sm_p.tau_q == pytest.approx(2 * 3654.9 * 0.3, rel=1e-6)


def test_smc_bl_equals_smc_outside_layer():
    for u_e, q_e in ((0.05, -0.02), (-0.3, 0.01)):
        bl, sm = _tau_at_errors("smc_bl", u_e, q_e), _tau_at_errors("smc", u_e, q_e)
        assert bl.tau_u == pytest.approx(sm.tau_u, rel=1e-14)
        assert bl.tau_q == pytest.approx(sm.tau_q, rel=1e-14)
    # inside the layer the switching term is linear: half-way -> half the gain
    bl = _tau_at_errors("smc_bl", 0.005, 0.0025)
    sm0 = _tau_at_errors("smc", 0.005, 0.0025)
    assert sm0.tau_u - bl.tau_u == pytest.approx(-892.8 * 0.5 * 0.5, rel=1e-9)
    assert sm0.tau_q - bl.tau_q == pytest.approx(-3654.9 * 0.3 * 0.5, rel=1e-9)


def test_saturation_flags_and_limits():
    lim = ControllerGains(**{**GAINS.__dict__, "tau_u_max": 100.0, "tau_q_max": 50.0})
    c = DynamicsController(NOMINAL, lim, "smc")
    # u_e = u - u_d << 0 -> tau_u >> 0; q_e = q - q_d >> 0 -> tau_q << 0
    hi = c.update(0.0, STATE, Ref(u_d=20.0, q_d=-5.0))
    assert hi.tau_u == 100.0 and hi.saturated_u
    assert hi.tau_q == -50.0 and hi.saturated_q
    lo = DynamicsController(NOMINAL, lim, "smc").update(0.0, STATE, Ref(u_d=-20.0, q_d=5.0))
    assert lo.tau_u == -100.0 and lo.saturated_u
    assert lo.tau_q == 50.0 and lo.saturated_q
    # the unclipped law would be far beyond the limits (so the clip did the work)
    free = DynamicsController(NOMINAL, GAINS, "smc").update(0.0, STATE, Ref(u_d=20.0, q_d=-5.0))
    assert free.tau_u > 1e4 and free.tau_q < -1e4
    assert not free.saturated_u and not free.saturated_q  # infinite limits never clip
    # inside the limits: no flag, value untouched
    big = ControllerGains(**{**GAINS.__dict__, "tau_u_max": 1e5, "tau_q_max": 1e5})
    ok = DynamicsController(NOMINAL, big, "smc").update(0.0, STATE, Ref())
    ref = DynamicsController(NOMINAL, GAINS, "smc").update(0.0, STATE, Ref())
    assert not ok.saturated_u and not ok.saturated_q
    assert (ok.tau_u, ok.tau_q) == (ref.tau_u, ref.tau_q)


def test_fsmc_tunes_kappa_by_eq29():
    c = DynamicsController(NOMINAL, GAINS, "fsmc", FUZZY)
    h = 0.01
    first = c.update(0.0, STATE, Ref(u_d=STATE[3] - 0.02, q_d=STATE[5] - 0.01))
    assert (first.kappa_u, first.kappa_q) == (0.5, 0.3)  # first step: kappa0
    second = c.update(h, STATE, Ref(u_d=STATE[3] + 0.02, q_d=STATE[5] + 0.01))
    # u_e: 0.02 -> -0.02, x = 0.02 * (-0.04) / 0.01 = -0.08 -> normalised -8 -> clipped -1
    d_u = 0.5 * infer(-1.0, 0.25)
    d_q = 0.5 * infer(0.01 * -0.02 / h / 0.01, 0.25)
    assert second.delta_kappa_u == pytest.approx(d_u)
    assert second.delta_kappa_q == pytest.approx(d_q)
    assert second.kappa_u == pytest.approx(0.5 + h * d_u)
    assert second.kappa_q == pytest.approx(0.3 + h * d_q)
    # and the new gain is the one used in the law at this step
    smc_ref = DynamicsController(NOMINAL, ControllerGains(
        **{**GAINS.__dict__, "kappa_u": second.kappa_u, "kappa_q": second.kappa_q}), "smc")
    same = smc_ref.update(0.0, STATE, Ref(u_d=STATE[3] + 0.02, q_d=STATE[5] + 0.01))
    assert same.tau_u == pytest.approx(second.tau_u, rel=1e-14)
    assert same.tau_q == pytest.approx(second.tau_q, rel=1e-14)


def test_smc_kappa_fixed():
    c = DynamicsController(NOMINAL, GAINS, "smc", FUZZY)
    for k in range(5):
        out = c.update(0.01 * k, STATE, Ref(u_d=STATE[3] + 0.01 * (-1) ** k))
        assert (out.kappa_u, out.kappa_q) == (0.5, 0.3)


def test_controller_from_config(paper_cfg):
    c = controller_from_config(paper_cfg)
    assert c.law == paper_cfg["controller.law"]
    assert c.n == Coefficients.from_mapping(section(paper_cfg, "nominal"))
    assert c.n.m11 == 892.8 and c.n.l_cb == 0.00455 and c.n.d33 == 340.0
    assert c.g.gamma == paper_cfg["guidance.gamma"]
    assert controller_from_config(paper_cfg, "smc").law == "smc"
    paper_cfg["controller.law"] = "smc_bl"
    assert controller_from_config(paper_cfg).law == "smc_bl"
