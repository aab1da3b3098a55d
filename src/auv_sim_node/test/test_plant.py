"""Plant: eq. (1) + eq. (3) right-hand side, RK4 with zero-order-hold inputs, saturation.

Reference solution: scipy's DOP853 (an independent 8th-order adaptive integrator) run
segment by segment with the same piecewise-constant inputs.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import solve_ivp

from auv_common.config import paper_config, section
from auv_common.vehicle import Coefficients
from auv_sim_node.plant import (
    Plant,
    derivative,
    disturbance,
    plant_from_config,
    plant_params,
    rk4_step,
)

PAPER_PLANT = Coefficients(m11=1116.0, m22=2133.0, m33=4061.0, d11=25.5, d22=138.0, d33=490.0,
                           du2=0.0, du3=0.0, dw2=920.1, dw3=750.0, dq2=0.0, dq3=0.0,
                           B=10690.9, l_cb=0.0065)
PAPER_LOADS = (-223.2, 213.3, -406.1)  # eq. (31)
PAPER_INITIAL = (2.0, 11.0, 0.0, 1.5, 0.0, 0.0)


def paper_plant(dt: float = 0.01, substeps: int = 1, **limits: float):
    """The paper's true plant and disturbance (eq. 31) with the given step and limits."""
    return plant_params(PAPER_PLANT, PAPER_LOADS, 0.1, 2.0, 0.0, dt, substeps, **limits)


def rhs(p, t, s, tau_u, tau_q):
    """d/dt state of eq. (1) + (3) at time t: what the reference integrators integrate."""
    return derivative(p.c, s[2], s[3], s[4], s[5], tau_u, tau_q, disturbance(p, t))


@pytest.fixture()
def paper_cfg() -> dict:
    return paper_config()


def _inputs(k: int) -> tuple[float, float]:
    """Piecewise-constant open-loop inputs of segment k (non-zero, varying)."""
    return 400.0 + 300.0 * math.sin(0.35 * k), 150.0 * math.cos(0.15 * k) + 50.0


def _reference(p, y0, seg_len, n_seg):
    """DOP853 solution with the inputs of _inputs held over each segment."""
    y = np.array(y0, dtype=float)
    for k in range(n_seg):
        tu, tq = _inputs(k)
        sol = solve_ivp(lambda t, s, tu=tu, tq=tq: rhs(p, t, tuple(s), tu, tq),
                        (k * seg_len, (k + 1) * seg_len), y, method="DOP853",
                        rtol=1e-10, atol=1e-12)
        assert sol.success
        y = sol.y[:, -1]
    return y


def _run_plant(y0, dt, substeps, seg_len, n_seg):
    plant = Plant(paper_plant(dt, substeps), y0)
    steps = int(round(seg_len / dt))
    for k in range(n_seg):
        tu, tq = _inputs(k)
        for _ in range(steps):
            plant.step(tu, tq)
    assert plant.t == pytest.approx(seg_len * n_seg, abs=1e-12)
    assert plant.k == steps * n_seg
    return np.array(plant.state)


def _rel_err(y, ref):
    # component-wise error relative to max(|ref_i|, 1): theta ~ 0.02 rad, q ~ 0.3 rad/s.
    return float(np.max(np.abs(y - ref) / np.maximum(np.abs(ref), 1.0)))


def test_rk4_plant_matches_dop853_reference():
    """6 s open loop, 600 RK4 steps at dt = 0.01 with inputs changing every 0.5 s.

    Tolerance: RK4 global error ~ C h^4. The fastest dynamics are the disturbance ripple
    (2 rad/s) and the input steps, so (omega h)^5/120 ~ 3e-11 local error per step,
    ~1e-8 at most after 600 steps; measured ~1e-10. 1e-8 leaves ~100x margin over the
    measurement while the DOP853 reference (rtol 1e-10) is accurate to ~1e-11. A wrong
    coefficient, sign, ZOH or time argument in any RK4 stage shows up at >= 1e-6.
    """
    ref = _reference(paper_plant(), PAPER_INITIAL, 0.5, 12)
    y = _run_plant(PAPER_INITIAL, 0.01, 1, 0.5, 12)
    # the run actually goes somewhere: the vehicle moved and pitched
    assert ref[0] > 10.0 and abs(ref[2]) > 1e-3 and abs(ref[5]) > 1e-2
    assert _rel_err(y, ref) < 1e-8


def test_rk4_is_fourth_order():
    """Halving dt divides the global error by ~16 (classical RK4)."""
    ref = _reference(paper_plant(), PAPER_INITIAL, 0.5, 12)
    e_coarse = np.max(np.abs(_run_plant(PAPER_INITIAL, 0.05, 1, 0.5, 12) - ref))
    e_fine = np.max(np.abs(_run_plant(PAPER_INITIAL, 0.025, 1, 0.5, 12) - ref))
    assert 12.0 < e_coarse / e_fine < 20.0


def test_substeps_equal_smaller_steps():
    """dt = 0.02 with 2 substeps is the same computation as dt = 0.01 with 1 substep."""
    a = Plant(paper_plant(0.02, substeps=2), PAPER_INITIAL)
    b = Plant(paper_plant(0.01, substeps=1), PAPER_INITIAL)
    for _ in range(50):
        a.step(500.0, -80.0)
        b.step(500.0, -80.0)
        b.step(500.0, -80.0)
    np.testing.assert_allclose(a.state, b.state, rtol=1e-13, atol=1e-13)


def test_rk4_step_uses_stage_times_of_the_disturbance():
    """A purely time-dependent forcing is integrated by Simpson's rule (RK4 on u_dot = g(t)).

    With no damping, theta = w = q = 0 and only tau_Ex acting, eq. (3) reduces to
    u_dot = tau_Ex f(t) / m11, so one RK4 step must equal Simpson's rule on [t, t+h]
    (error ~h^5/2880 max|g^(4)|, relative ~1.2e-8 here). Evaluating the disturbance at the
    wrong stage times (e.g. all at t) makes a ~1e-2 relative error.
    """
    c = Coefficients(m11=1116.0, m22=2133.0, m33=4061.0, d11=0.0, d22=0.0, d33=0.0,
                     du2=0.0, du3=0.0, dw2=0.0, dw3=0.0, dq2=0.0, dq3=0.0, B=0.0, l_cb=0.0)
    d = plant_params(c, (-223.2, 0.0, 0.0), amplitude=0.5, omega=2.0, phase=0.4)
    t0, h = 0.3, 0.05
    s = rk4_step(d, t0, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0), 0.0, 0.0, h)
    a0, a1 = d.omega * t0 + d.phase, d.omega * (t0 + h) + d.phase
    exact = d.tau_Ex / c.m11 * (h - d.amplitude / d.omega * (math.cos(a1) - math.cos(a0)))
    assert s[3] == pytest.approx(exact, rel=5e-8)
    assert s[4] == 0.0 and s[5] == 0.0 and s[2] == 0.0


def test_disturbance_eq31():
    d = paper_plant()
    t = 0.7
    f = 1.0 + 0.1 * math.sin(2.0 * t)
    assert disturbance(d, t) == pytest.approx((-223.2 * f, 213.3 * f, -406.1 * f), rel=1e-15)
    assert disturbance(d, 0.0) == (-223.2, 213.3, -406.1)
    assert disturbance(plant_params(PAPER_PLANT), 12.0) == (0.0, 0.0, 0.0)  # no loads


@settings(max_examples=200, deadline=None)
@given(theta=st.floats(-1.4, 1.4), u=st.floats(0.05, 3.0), w=st.floats(-1.0, 1.0),
       q=st.floats(-0.5, 0.5))
def test_rhs_kinematics_eq2_form(theta, u, w, q):
    """x_dot = U cos(nu), z_dot = -U sin(nu), nu = theta - atan2(w, u) (eq. 2); theta_dot = q."""
    x_dot, z_dot, theta_dot, *_ = rhs(paper_plant(), 1.0, (3.0, 10.0, theta, u, w, q), 100.0,
                                      10.0)
    U = math.hypot(u, w)
    nu = theta - math.atan2(w, u)
    assert x_dot == pytest.approx(U * math.cos(nu), abs=1e-12)
    assert z_dot == pytest.approx(-U * math.sin(nu), abs=1e-12)
    assert theta_dot == q


def test_rhs_dynamics_hand_evaluation():
    """Eq. (3) written out by hand for one state, including every damping term."""
    c = Coefficients(m11=1000.0, m22=2000.0, m33=4000.0, d11=20.0, d22=100.0, d33=500.0,
                     du2=3.0, du3=4.0, dw2=900.0, dw3=700.0, dq2=50.0, dq3=60.0,
                     B=10000.0, l_cb=0.01)
    theta, u, w, q = 0.2, 1.5, -0.1, 0.05
    tau_u, tau_q = 300.0, -40.0
    ex, ez, eq = -200.0, 210.0, -400.0
    _, _, _, u_dot, w_dot, q_dot = derivative(c, theta, u, w, q, tau_u, tau_q, (ex, ez, eq))
    st_, ct = math.sin(theta), math.cos(theta)
    exp_u = (-2000 * w * q - (20 + 3 * 1.5 + 4 * 1.5 ** 2) * u + tau_u
             + ex * ct - ez * st_) / 1000
    exp_w = (1000 * u * q - (100 + 900 * 0.1 + 700 * 0.01) * w + ex * st_ + ez * ct) / 2000
    exp_q = ((2000 - 1000) * u * w - (500 + 50 * 0.05 + 60 * 0.0025) * q
             - 10000 * 0.01 * st_ + tau_q + eq) / 4000
    assert (u_dot, w_dot, q_dot) == pytest.approx((exp_u, exp_w, exp_q), rel=1e-14)


def test_step_saturates_inputs():
    limits = dict(tau_u_max=100.0, tau_q_max=50.0)
    clipped = Plant(paper_plant(**limits), PAPER_INITIAL)
    at_limit = Plant(paper_plant(**limits), PAPER_INITIAL)
    unlimited = Plant(paper_plant(), PAPER_INITIAL)
    for _ in range(20):
        clipped.step(1e6, -1e6)
        at_limit.step(100.0, -50.0)
        unlimited.step(1e6, -1e6)
    assert clipped.state == at_limit.state
    # without limits the huge force really acts (the clip is what made the difference)
    assert unlimited.state[3] - clipped.state[3] > 1.0
    # inside the limits nothing is clipped
    inside = Plant(paper_plant(**limits), PAPER_INITIAL)
    free = Plant(paper_plant(), PAPER_INITIAL)
    assert inside.step(99.0, -49.0) == free.step(99.0, -49.0)


def test_plant_from_config(paper_cfg):
    plant = plant_from_config(paper_cfg)
    p = plant.p
    assert p.c == Coefficients.from_mapping(section(paper_cfg, "plant"))
    assert p.c.m11 == 1116.0 and p.c.l_cb == 0.0065 and p.c.dw2 == 920.1
    assert plant.state == PAPER_INITIAL and plant.k == 0 and plant.t == 0.0
    assert p.dt == 0.01 and p.substeps == paper_cfg["sim.substeps"]
    assert disturbance(p, 0.25) == pytest.approx(disturbance(paper_plant(), 0.25), rel=1e-15)
    assert p.tau_u_max == paper_cfg["controller.tau_u_max"]
    assert p.tau_q_max == paper_cfg["controller.tau_q_max"]
    assert all(isinstance(v, float) for v in (*p.c, *p[1:10]))  # typed once for the engine
