"""Dynamics controller, eq. (24): hand evaluation, the laws, sgn(0), boundary layer,
saturation, the disturbance observer."""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pytest

from auv_common.config import paper_config, section
from auv_common.vehicle import Coefficients
from auv_fsmc_controller.controller import DynamicsController, controller_from_config
from auv_fsmc_controller.fuzzy import FuzzyTuning, infer
from auv_fsmc_controller.laws import fsmc, law_module, robust, smc, smc_bl
from auv_fsmc_controller.nominal import Eq24, Limits
from auv_fsmc_controller.observer import observer_start, observer_step

NOMINAL = Coefficients(m11=892.8, m22=1706.4, m33=3654.9, d11=22.95, d22=138.0, d33=340.0,
                       du2=3.0, du3=2.0, dw2=920.1, dw3=750.0, dq2=40.0, dq3=30.0,
                       B=10690.9, l_cb=0.00455)
GAINS = dict(k3=10.0, k4=4.0, kappa_u=0.5, kappa_q=0.3, gamma=0.15, tau_u_max=math.inf,
             tau_q_max=math.inf, boundary_layer_u=0.01, boundary_layer_q=0.005)
FUZZY_U = FuzzyTuning(kappa_min=0.0, kappa_max=2.0, input_scale=0.01, rate=0.5, width=0.25)
FUZZY_Q = FUZZY_U


def make(law: str, **changes: float) -> DynamicsController:
    """The law ``law`` on NOMINAL with GAINS (``changes`` applied)."""
    g = dict(GAINS, **changes)
    common = (Eq24(NOMINAL, Limits(g["tau_u_max"], g["tau_q_max"]), g["k3"], g["k4"]),
              g["kappa_u"], g["kappa_q"], g["gamma"])
    params = {"smc": lambda: smc.Params(*common),
              "smc_bl": lambda: smc_bl.Params(*common, g["boundary_layer_u"],
                                              g["boundary_layer_q"]),
              "fsmc": lambda: fsmc.Params(*common, FUZZY_U, FUZZY_Q)}[law]()
    return DynamicsController(law, params)


@pytest.fixture()
def paper_cfg() -> dict:
    return paper_config()


class Ref(NamedTuple):
    alpha_dot: float = 0.02
    u_d: float = 1.9975
    u_d_dot: float = -0.002
    q_d: float = 0.01
    q_d_dot: float = 0.003
    sigma: float = 0.004


STATE = (10.0, 11.0, 0.08, 1.8, 0.1, 0.02)  # x, z, theta, u, w, q


def test_eq24_hand_evaluation():
    """tau_u, tau_q of eq. (24) written out with numbers for one state and reference."""
    c = make("smc")
    out = c.update(0.0, STATE, Ref())
    theta, u, w, q = 0.08, 1.8, 0.1, 0.02
    u_e = 1.8 - 1.9975  # < 0: sgn = -1
    q_e = 0.02 - 0.01  # > 0: sgn = +1
    tan_alpha = math.tan(math.atan2(w, u))
    tau_u = (1706.4 * w * q + (22.95 + 3.0 * abs(u) + 2.0 * u * u) * u
             + 892.8 * (-0.002 - (10.0 + 0.02 * tan_alpha) * u_e - 0.5 * -1.0))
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
    a = make("smc", gamma=1.0).update(0.0, STATE, Ref(sigma=0.004))
    b = make("smc", gamma=1.0).update(0.0, STATE, Ref(sigma=0.0))
    assert a.tau_q - b.tau_q == pytest.approx(-3654.9 * 0.004, rel=1e-9)


def test_sgn_zero_in_the_law():
    """u_e = 0 and q_e = 0 exactly: the switching terms vanish (sgn(0) = 0)."""
    ref = Ref(u_d=STATE[3], q_d=STATE[5])
    with_switch = make("smc").update(0.0, STATE, ref)
    base = make("smc", kappa_u=1e-300, kappa_q=1e-300).update(0.0, STATE, ref)
    assert with_switch.tau_u == base.tau_u and with_switch.tau_q == base.tau_q


def test_unknown_law_raises_naming_parameter():
    with pytest.raises(ValueError, match="controller.law") as err:
        law_module("pid")
    assert "pid" in str(err.value)
    with pytest.raises(TypeError, match="fsmc.*smc.Params|Params"):
        DynamicsController("fsmc", make("smc").p)  # another law's parameters


def _tau_at_errors(law, u_e, q_e):
    ref = Ref(u_d=STATE[3] - u_e, q_d=STATE[5] - q_e)
    return make(law).update(0.0, STATE, ref)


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
    lim = dict(tau_u_max=100.0, tau_q_max=50.0)
    c = make("smc", **lim)
    # u_e = u - u_d << 0 -> tau_u >> 0; q_e = q - q_d >> 0 -> tau_q << 0
    hi = c.update(0.0, STATE, Ref(u_d=20.0, q_d=-5.0))
    assert hi.tau_u == 100.0 and hi.saturated_u
    assert hi.tau_q == -50.0 and hi.saturated_q
    lo = make("smc", **lim).update(0.0, STATE, Ref(u_d=-20.0, q_d=5.0))
    assert lo.tau_u == -100.0 and lo.saturated_u
    assert lo.tau_q == 50.0 and lo.saturated_q
    # the unclipped law would be far beyond the limits (so the clip did the work)
    free = make("smc").update(0.0, STATE, Ref(u_d=20.0, q_d=-5.0))
    assert free.tau_u > 1e4 and free.tau_q < -1e4
    assert not free.saturated_u and not free.saturated_q  # infinite limits never clip
    # inside the limits: no flag, value untouched
    ok = make("smc", tau_u_max=1e5, tau_q_max=1e5).update(0.0, STATE, Ref())
    ref = make("smc").update(0.0, STATE, Ref())
    assert not ok.saturated_u and not ok.saturated_q
    assert (ok.tau_u, ok.tau_q) == (ref.tau_u, ref.tau_q)


def test_fsmc_tunes_kappa_by_eq29():
    c = make("fsmc")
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
    smc_ref = make("smc", kappa_u=second.kappa_u, kappa_q=second.kappa_q)
    same = smc_ref.update(0.0, STATE, Ref(u_d=STATE[3] + 0.02, q_d=STATE[5] + 0.01))
    assert same.tau_u == pytest.approx(second.tau_u, rel=1e-14)
    assert same.tau_q == pytest.approx(second.tau_q, rel=1e-14)


def test_smc_kappa_fixed():
    c = make("smc")
    for k in range(5):
        out = c.update(0.01 * k, STATE, Ref(u_d=STATE[3] + 0.01 * (-1) ** k))
        assert (out.kappa_u, out.kappa_q) == (0.5, 0.3)


def test_controller_from_config(paper_cfg):
    c = controller_from_config(paper_cfg)
    assert c.law == paper_cfg["controller.law"]
    assert c.p.eq.n == Coefficients.from_mapping(section(paper_cfg, "nominal"))
    assert c.p.eq.n.m11 == 892.8 and c.p.eq.n.l_cb == 0.00455 and c.p.eq.n.d33 == 340.0
    assert c.p.gamma == paper_cfg["guidance.gamma"]
    assert controller_from_config(paper_cfg, "smc").law == "smc"
    paper_cfg["controller.law"] = "smc_bl"
    assert controller_from_config(paper_cfg).law == "smc_bl"
    rob = controller_from_config(paper_cfg, "robust")
    assert isinstance(rob.p, robust.Params) and rob.p.sigma_gain == paper_cfg[
        "controller.sigma_gain"]


# ---------------------------------------------------------------- disturbance observer


def test_disturbance_observer_does_not_wind_up_under_saturation():
    """m v' = sat(tau) + d: 30 s of a demand 10x the limit, then recovery at the limit's pace."""
    m, d, limit, h, L = 4000.0, -800.0, 1000.0, 0.01, 5.0
    v, est, vs = 0.0, [], []
    p, d_hat, applied = observer_start(L, m, v), 0.0, 0.0
    for k in range(6000):
        if k:
            p, d_hat = observer_step(L, m, h, p, d_hat, applied, v)
        demand = 10_000.0 if k < 3000 else -d_hat - 4.0 * m * v  # saturated, then tracking
        tau = max(-limit, min(limit, demand))
        applied = tau  # tau + F(x), F = 0 here
        v += h * (tau + d) / m
        est.append(d_hat)
        vs.append(v)
    est = np.array(est)
    assert np.all(np.abs(est) <= abs(d) * 1.01)  # never beyond the true disturbance
    assert abs(est[2999] - d) < 1.0  # it estimates d while saturated: nothing wound up
    # v = 1.5 at the end of the saturation; the limit allows |v'| <= 0.45: back within 5 s
    assert vs[2999] == pytest.approx(1.5, rel=1e-6)
    assert np.max(np.abs(vs[3500:])) < 0.01 and abs(est[-1] - d) < 1.0


def test_robust_observer_integrates_what_the_actuators_achieved():
    """Pitch only, m33 q' = tau_achieved - pitch_terms + d with the actuator clipping at
    1000 N m below the law's (infinite) limit and d = -5000 N m: told what was achieved
    (DynamicsController.applied), the observer estimates d, not d minus the shortfall; left
    with the law's own output it would take the shortfall for disturbance and grow without
    bound (the law asks ever more)."""
    from auv_fsmc_controller.nominal import pitch_terms

    p = robust.Params(Eq24(NOMINAL, Limits(math.inf, math.inf), 10.0, 4.0), 5.0, 5.0, 1.0)
    ref, h, d, limit = Ref(sigma=0.0), 0.01, -5000.0, 1000.0
    estimates = {}
    for told in (True, False):
        ctl = DynamicsController("robust", p)
        x, th, u, w, q = list(STATE), STATE[2], STATE[3], STATE[4], STATE[5]
        for k in range(2000):
            c = ctl.update(k * h, tuple(x), ref)
            tau_q = max(-limit, min(limit, c.tau_q))
            if told:
                ctl.applied(c.tau_u, tau_q)
            q += h * (tau_q - pitch_terms(NOMINAL, th, u, w, q) + d) / NOMINAL.m33
            x[5] = q
        estimates[told] = ctl.state.d_q
        assert c.tau_q > limit or c.tau_q < -limit  # saturated all along
    assert estimates[True] == pytest.approx(d, rel=1e-3)
    assert abs(estimates[False]) > 10 * abs(d)
