"""The robust configuration (law 'robust' + the guidance's command filter), docs/robust_law.md.

The pitch law against the plant's own equations (a Lyapunov function that must decrease),
the command filter's modes, and the paper-scenario targets. (The observer and the filter
under forced saturation are unit tests of their packages.)
"""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from auv_common.config import ConfigError, validate
from auv_common.vehicle import Coefficients
from auv_evaluation.closed_loop import run_metrics
from auv_evaluation.metrics import PAPER_BOUNDS
from auv_fsmc_controller.controller import DynamicsController
from auv_fsmc_controller.laws import robust
from auv_fsmc_controller.nominal import Eq24, Limits
from auv_los_guidance.guidance import guidance_from_config
from auv_sim_node.plant import derivative

ROOT = Path(__file__).resolve().parents[1]
STATES = ("x", "z", "theta", "u", "w", "q")


def _metrics(cfg, law):
    return run_metrics(cfg, law)[0]


def test_filter_mode_auto_is_off_for_the_paper_laws(paper_cfg):
    assert not guidance_from_config(paper_cfg, "fsmc").g.command_filter
    assert guidance_from_config(paper_cfg, "robust").g.command_filter
    paper_cfg["guidance.command_filter"] = "on"
    assert guidance_from_config(paper_cfg, "smc").g.command_filter
    paper_cfg["guidance.command_filter"] = "sometimes"
    with pytest.raises(ConfigError, match="guidance.command_filter"):
        validate(paper_cfg)


class _Ref:
    def __init__(self, q_d: float, sigma: float) -> None:
        self.alpha_dot = self.u_d_dot = self.q_d_dot = 0.0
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
    gains = robust.Params(Eq24(c, Limits(math.inf, math.inf), 10.0, 4.0), 5.0, 5.0,
                          sigma_gain=1.0)
    ctl = DynamicsController("robust", gains)
    out = ctl.update(0.0, (0.0, 10.0, theta, u, w, q), _Ref(q_d, sigma))
    q_dot = derivative(c, theta, u, w, q, out.tau_u, out.tau_q, (0.0, 0.0, 0.0))[5]
    q_e, lam, k2, k4 = q - q_d, gains.sigma_gain, 6.0, gains.eq.k4
    assert q_dot == pytest.approx(-k4 * q_e - lam * sigma, abs=1e-9)
    sigma_dot = -k2 * sigma + q_e
    v_dot = sigma * sigma_dot + q_e * q_dot / lam
    assert v_dot <= 1e-12
    assert v_dot == pytest.approx(-k2 * sigma ** 2 - k4 * q_e ** 2 / lam, abs=1e-9)


def test_paper_scenario_target(paper_cfg):
    smc, rob = _metrics(paper_cfg, "smc"), _metrics(paper_cfg, "robust")
    assert rob["s_e_max_ss"] <= 0.005
    for key, bound in PAPER_BOUNDS.items():
        assert rob[key] < bound, key
    assert smc["tv_tau_q_ss"] >= 100.0 * rob["tv_tau_q_ss"]
    assert smc["tv_tau_u_ss"] >= 100.0 * rob["tv_tau_u_ss"]


def test_halved_torque_limit_paper_scenario(paper_cfg):
    paper_cfg["controller.tau_q_max"] = 5000.0
    rob = _metrics(paper_cfg, "robust")
    for key, bound in PAPER_BOUNDS.items():
        assert rob[key] < bound, key
