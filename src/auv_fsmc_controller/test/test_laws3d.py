"""3-D laws: pid_los's pole placement and fin angles, robust's yaw channel, allocate3."""

import math

import numpy as np
import pytest

from auv_fsmc_controller.actuation import (
    AllocationParams,
    allocate,
    allocate3,
    heading_hold,
)
from auv_fsmc_controller.laws3d import LAW3_NAMES, fsmc, law3_module, pid_los, robust, smc
from auv_fsmc_controller.laws3d.yaw import yaw_terms
from auv_vehicles import load_coefficients
from auv_vehicles.remus100 import remus_params, rudder_yaw_moment, stern_pitch_moment

MODEL = remus_params(load_coefficients(), 0.01, 1)
ALLOC = AllocationParams(MODEL, 2.0, 2.0, 0.0, 0.3)


class Ref:
    """A guidance output with only what the laws read."""

    def __init__(self, **kw: float) -> None:
        base = dict(alpha_dot=0.0, u_d=1.5, u_d_dot=0.0, q_d=0.0, q_d_dot=0.0, sigma=0.0,
                    r_d=0.0, r_d_dot=0.0, sigma_h=0.0, theta_d=0.0, theta_d_rate=0.0,
                    psi_d=0.0, psi_d_rate=0.0)
        base.update(kw)
        self.__dict__.update(base)


@pytest.mark.parametrize("zeta", [0.8, 1.0])
def test_pid_gains_place_the_closed_loop_poles(zeta):
    m, d, omega = 4.0, 4.0, 1.0
    kp, kd, ki = pid_los.pid_gains(m, d, omega, zeta, 0.1)
    poles = np.roots([m, d + kd, kp])  # m s^2 + (d + Kd) s + Kp, without the integral
    assert np.allclose(np.abs(poles), omega) and np.allclose(-poles.real / omega, zeta)
    assert ki == pytest.approx(kp * omega * 0.1)


def test_pid_los_fin_angles_come_out_of_the_allocation_unchanged():
    cfg = {"control3d.integral_ratio": 0.1, "control3d.pitch_omega": 0.8,
           "control3d.pitch_zeta": 0.8, "control3d.nomoto_T": 1.0, "control3d.nomoto_K": 0.25,
           "control3d.heading_omega": 1.0, "control3d.heading_zeta": 1.0,
           "guidance.U_d": 1.5, "allocation.u_min": 0.3}
    p = pid_los.params_from_config(cfg, MODEL)
    y = (0.0, 0.0, 10.0, 0.0, 0.02, 0.05, 1.5, 0.0, 0.0, 0.0, 0.01, -0.01)
    st, c = pid_los.step(p, pid_los.start(p), 0.0, y, Ref(theta_d=0.0, psi_d=0.0))
    nose_up = -p.kp_theta * 0.02 - p.kd_theta * 0.01
    rudder = -p.kp_psi * 0.05 - p.kd_psi * -0.01
    a = allocate3(ALLOC, y, y[6], (rudder, -nose_up, p.n_d), c.tau_u, c.tau_q, c.tau_r, 0.01)
    assert a.cmd[1] == pytest.approx(-nose_up, rel=1e-12)  # REMUS: nose-down positive
    assert a.cmd[0] == pytest.approx(rudder, rel=1e-12)
    assert a.cmd[2] == pytest.approx(p.n_d, rel=1e-12)
    assert not (a.sat_u or a.sat_q or a.sat_r)
    # the integrals accumulate the errors over the next step
    st, _ = pid_los.step(p, st, 0.1, y, Ref())
    assert st.int_theta == pytest.approx(0.1 * 0.02) and st.int_psi == pytest.approx(0.1 * 0.05)


def test_robust_yaw_pushes_against_sigma_h_and_the_yaw_rate_error():
    cfg = {"guidance.U_d": 1.5, "control3d.k5": 2.0, "control3d.sigma_gain_h": 1.0,
           "control3d.dob_omega_r": 0.0, "control3d.tau_r_max": 3.5}
    from auv_common.config import paper_config

    p = robust.params_from_config({**paper_config(), **cfg}, MODEL)
    y = (0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.05)
    _, c = robust.step(p, robust.start(p), 0.0, y, Ref(r_d=0.02, sigma_h=0.1))
    expected = yaw_terms(p.yaw, 0.05) + p.yaw.m66 * (-2.0 * 0.03 - 1.0 * 0.1)
    assert c.tau_r == pytest.approx(expected, rel=1e-12) and c.tau_r < 0.0
    assert c.r_e == pytest.approx(0.03) and c.kappa_r == 0.0
    _, big = robust.step(p, robust.start(p), 0.0, y, Ref(sigma_h=100.0))
    assert big.tau_r == -3.5 and big.saturated_r


def test_robust_yaw_observer_finds_a_constant_yaw_disturbance():
    """m66 r' = tau_r - F_r + d: the observer's estimate converges to d."""
    from auv_common.config import paper_config

    cfg = {**paper_config(), "guidance.U_d": 1.5, "control3d.k5": 2.0,
           "control3d.sigma_gain_h": 1.0, "control3d.dob_omega_r": 1.0,
           "control3d.tau_r_max": 1e9}
    p = robust.params_from_config(cfg, MODEL)
    st, r, d, h = robust.start(p), 0.0, 0.4, 0.01
    for k in range(3000):
        st, c = robust.step(p, st, k * h, (0.0,) * 11 + (r,), Ref())
        st = robust.applied(p, st, c.tau_u, c.tau_q, c.tau_r)
        r += h * (c.tau_r - yaw_terms(p.yaw, r) + d) / p.yaw.m66
    assert st.d_r == pytest.approx(d, rel=1e-3) and abs(r) < 1e-3


def test_allocate_is_allocate3_with_the_heading_hold():
    y = (0.0, 0.0, 10.0, 0.01, 0.02, 0.1, 1.4, 0.01, 0.0, 0.0, 0.01, 0.02)
    act = (0.01, -0.02, 90.0)
    assert allocate(ALLOC, y, 1.3, act, 20.0, 0.5, 0.01) == allocate3(
        ALLOC, y, 1.3, act, 20.0, 0.5, heading_hold(ALLOC, y), 0.01)


def test_allocate3_gives_the_yaw_moment_asked_within_the_rudders_reach():
    y = (0.0,) * 6 + (1.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    a = allocate3(ALLOC, y, 1.5, (0.0, 0.0, 90.0), 0.0, 0.0, 0.5, 10.0)
    assert a.tau_r == pytest.approx(0.5, rel=1e-12) and not a.sat_r
    assert a.cmd[0] == pytest.approx(0.5 / rudder_yaw_moment(MODEL, 1.0, 1.5))
    assert a.cmd[0] > 0.0  # starboard
    big = allocate3(ALLOC, y, 1.5, (0.0, 0.0, 90.0), 0.0, 0.0, 50.0, 10.0)
    assert big.cmd[0] == MODEL.delta_max_r and big.sat_r
    assert big.tau_r == pytest.approx(rudder_yaw_moment(MODEL, MODEL.delta_max_r, 1.5))
    slow = allocate3(ALLOC, (0.0,) * 6 + (1.5, 0.0, 0.0, 0.0, 0.0, 0.0), 0.1, (0.0, 0.0, 0.0),
                     0.0, 0.0, 0.1, 10.0)  # 1.5 m/s over ground, 0.1 through the water
    assert slow.sat_r and slow.sat_q
    assert stern_pitch_moment(MODEL, 1.0, 1.5) < 0.0 < rudder_yaw_moment(MODEL, 1.0, 1.5)


def test_every_3d_law_is_a_module_with_the_interface():
    for name in LAW3_NAMES:
        m = law3_module(name)
        for fn in ("params_from_config", "start", "step", "applied"):
            assert callable(getattr(m, fn)), (name, fn)
    with pytest.raises(ValueError, match="control3d.law: unknown law 'pid'"):
        law3_module("pid")
    assert math.isfinite(pid_los.steady_propeller(MODEL, 1.5))


def _cfg3(**kw: float) -> dict:
    from auv_common.config import paper_config

    return {**paper_config(), "guidance.U_d": 1.5, "control3d.k5": 2.0,
            "control3d.kappa_r": 0.1, "control3d.tau_r_max": 3.5, "guidance3d.gamma": 0.05,
            **kw}


def test_smc_yaw_is_eq24s_structure_with_sgn():
    p = smc.params_from_config(_cfg3(), MODEL)
    y = (0.0, 0.0, 10.0, 0.0, 0.0, 0.0, 1.5, 0.0, 0.0, 0.0, 0.0, 0.05)
    for r_d, sign in ((0.02, 1.0), (0.08, -1.0)):
        _, c = smc.step(p, smc.start(p), 0.0, y, Ref(r_d=r_d, r_d_dot=0.01, sigma_h=0.001))
        r_e = 0.05 - r_d
        expected = yaw_terms(p.yaw, 0.05) + p.yaw.m66 * (
            0.01 - 2.0 * r_e - 0.001 / 0.05 - 0.1 * sign)
        assert c.tau_r == pytest.approx(expected, rel=1e-12) and c.r_e == pytest.approx(r_e)
        assert c.kappa_r == 0.1 and not c.saturated_r


def test_fsmc_tunes_kappa_r_as_the_pitch_axis_tunes_kappa_q():
    """The same error sequence on r_e (3-D yaw) and on q_e (the 2-D law's pitch axis) gives
    the same gain history: one fuzzy rule, eq. (29), the pitch axis's tuning."""
    from auv_fsmc_controller.laws import fsmc as fsmc2

    cfg = _cfg3(**{"controller.kappa_q": 0.1})
    p3, p2 = fsmc.params_from_config(cfg, MODEL), fsmc2.params_from_config(cfg)
    s3, s2 = fsmc.start(p3), fsmc2.start(p2)
    errors = 0.02 * np.sin(np.arange(60) * 0.3)
    for k, e in enumerate(errors):
        t = 0.01 * k
        s3, c = fsmc.step(p3, s3, t, (0.0,) * 11 + (float(e),), Ref())
        s2, _ = fsmc2.step(p2, s2, t, (0.0, 10.0, 0.0, 1.5, 0.0, float(e)), Ref())
        assert c.kappa_r == s2.kappa_q, k
    assert s3.kappa_r != 0.1  # it moved
