"""The robust configuration (law 'robust' + the guidance's command filter), docs/robust_law.md.

Batched engine against the scalar loop, the pitch law against the plant's own equations
(a Lyapunov function that must decrease), both integrators (disturbance observer, filter
compensation) under forced saturation, and the paper-scenario target.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from auv_campaign.batch import run_batch
from auv_campaign.sampling import load_campaign
from auv_common.config import ConfigError, validate
from auv_common.vehicle import Coefficients
from auv_evaluation.closed_loop import run_closed_loop
from auv_evaluation.metrics import SPEC_BOUNDS, compute_metrics
from auv_fsmc_controller.controller import ControllerGains, DisturbanceObserver, DynamicsController
from auv_los_guidance.guidance import CommandFilter, guidance_from_config
from auv_sim_node.plant import derivative_of
from hypothesis import given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[1]
STATES = ("x", "z", "theta", "u", "w", "q")


def _metrics(cfg, law):
    traj = run_closed_loop(cfg, law)
    return compute_metrics(traj, law, float(cfg["scenario.t_ss"]), float(cfg["guidance.U_d"]))


@pytest.mark.parametrize("law,filter_mode", [("robust", "auto"), ("smc", "on")])
def test_batch_matches_scalar_loop_over_100_s(law, filter_mode):
    camp = load_campaign(ROOT / "examples" / "robustness.yaml", trials=3)
    cfgs = []
    for k in range(3):
        c = camp.config(k)
        c["guidance.command_filter"] = filter_mode
        cfgs.append(validate(c))
    assert cfgs[0]["scenario.duration"] == 100.0
    res = run_batch(cfgs, law, capture=True)
    for i, cfg in enumerate(cfgs):
        ref = run_closed_loop(cfg, law)
        got = res.trial_trajectory(i)
        assert len(got["t"]) == len(ref["t"]) == 10001
        for name in STATES + ("q_d", "q_d_dot", "tau_u", "tau_q", "kappa_q"):
            assert np.max(np.abs(got[name] - ref[name])) < 1e-6, (i, name)


def test_filter_mode_auto_is_off_for_the_paper_laws(paper_cfg):
    assert guidance_from_config(paper_cfg, "fsmc")._filter is None
    assert guidance_from_config(paper_cfg, "robust")._filter is not None
    paper_cfg["guidance.command_filter"] = "on"
    assert guidance_from_config(paper_cfg, "smc")._filter is not None
    paper_cfg["guidance.command_filter"] = "sometimes"
    with pytest.raises(ConfigError, match="guidance.command_filter"):
        validate(paper_cfg)


class _Ref:
    def __init__(self, q_d: float, sigma: float) -> None:
        self.alpha = self.alpha_dot = self.u_d_dot = self.q_d_dot = 0.0
        self.u_d, self.q_d, self.sigma = 1.5, q_d, sigma


@settings(max_examples=200, deadline=None)
@given(theta=st.floats(-1.0, 1.0), u=st.floats(0.5, 2.5), w=st.floats(-0.5, 0.5),
       q=st.floats(-0.5, 0.5), q_d=st.floats(-0.5, 0.5), sigma=st.floats(-0.3, 0.3))
def test_lyapunov_function_decreases_along_the_true_dynamics(_paper_cfg_master, theta, u, w,
                                                             q, q_d, sigma):
    """V = sigma^2 / 2 + q_e^2 / 2 with the exact model, unsaturated: V' = -k4 q_e^2 - ... <= 0.

    The pitch law gives q_e' = -k4 q_e - lambda sigma; with sigma' = -k2 sigma + q_e (eq. 18
    with z_e = 0), V = sigma^2 / 2 + q_e^2 / (2 lambda) has V' = -k2 sigma^2 - k4 q_e^2 /
    lambda. q_e' is taken from the plant's own right-hand side (an independent code path).
    """
    c = Coefficients.from_mapping({k[len("plant."):]: v for k, v in _paper_cfg_master.items()
                                   if k.startswith("plant.")})
    gains = ControllerGains(10.0, 4.0, 0.5, 0.3, 0.15, math.inf, math.inf, sigma_gain=1.0)
    ctl = DynamicsController(c, gains, "robust")
    out = ctl.update(0.0, (0.0, 10.0, theta, u, w, q), _Ref(q_d, sigma))
    q_dot = derivative_of(c)(theta, u, w, q, out.tau_u, out.tau_q, (0.0, 0.0, 0.0))[5]
    q_e, lam, k2, k4 = q - q_d, gains.sigma_gain, 6.0, gains.k4
    assert q_dot == pytest.approx(-k4 * q_e - lam * sigma, abs=1e-9)
    sigma_dot = -k2 * sigma + q_e
    v_dot = sigma * sigma_dot + q_e * q_dot / lam
    assert v_dot <= 1e-12
    assert v_dot == pytest.approx(-k2 * sigma ** 2 - k4 * q_e ** 2 / lam, abs=1e-9)


def test_disturbance_observer_does_not_wind_up_under_saturation():
    """m v' = sat(tau) + d: 30 s of a demand 10x the limit, then recovery at the limit's pace."""
    m, d, limit, h, L = 4000.0, -800.0, 1000.0, 0.01, 5.0
    dob = DisturbanceObserver(L, m)
    v, est, vs = 0.0, [], []
    for k in range(6000):
        d_hat = dob.update(h, v)
        demand = 10_000.0 if k < 3000 else -d_hat - 4.0 * m * v  # saturated, then tracking
        tau = max(-limit, min(limit, demand))
        dob.applied(tau, 0.0)
        v += h * (tau + d) / m
        est.append(d_hat)
        vs.append(v)
    est = np.array(est)
    assert np.all(np.abs(est) <= abs(d) * 1.01)  # never beyond the true disturbance
    assert abs(est[2999] - d) < 1.0  # it estimates d while saturated: nothing wound up
    # v = 1.5 at the end of the saturation; the limit allows |v'| <= 0.45: back within 5 s
    assert vs[2999] == pytest.approx(1.5, rel=1e-6)
    assert np.max(np.abs(vs[3500:])) < 0.01 and abs(est[-1] - d) < 1.0


def test_command_filter_compensation_is_bounded_and_decays():
    """A raw command 10x the magnitude limit for 30 s, then inside: xi bounded, then -> 0."""
    k2, q_max = 6.0, 0.3
    cf = CommandFilter(40.0, q_max, 1.0, k2)
    xis, qcs = [], []
    for k in range(4000):
        q_d = 3.0 if k < 3000 else 0.1
        q_c, q_c_dot, xi = cf.update(0.01, q_d)
        assert abs(q_c) <= q_max + 1e-12 and abs(q_c_dot) <= 1.0 + 1e-12
        xis.append(xi)
        qcs.append(q_c)
    xis = np.array(xis)
    assert np.max(np.abs(xis)) <= 3.3 / k2  # |xi| <= max|q_c - q_d| / k2
    assert abs(xis[3999]) < 1e-3 and abs(qcs[-1] - 0.1) < 1e-6  # recovered in 10 s


def test_paper_scenario_target(paper_cfg):
    smc, rob = _metrics(paper_cfg, "smc"), _metrics(paper_cfg, "robust")
    assert rob["s_e_max_ss"] <= 0.005
    for key, bound in SPEC_BOUNDS.items():
        assert rob[key] < bound, key
    assert smc["tv_tau_q_ss"] >= 100.0 * rob["tv_tau_q_ss"]
    assert smc["tv_tau_u_ss"] >= 100.0 * rob["tv_tau_u_ss"]


def test_halved_torque_limit_paper_scenario(paper_cfg):
    paper_cfg["controller.tau_q_max"] = 5000.0
    rob = _metrics(paper_cfg, "robust")
    for key, bound in SPEC_BOUNDS.items():
        assert rob[key] < bound, key
