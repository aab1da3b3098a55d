"""The REMUS 100 in the closed loop of auv-offline and the campaign (plant.model 'remus100'):
the one source compiled and interpreted, its random numbers, the allocation, the example."""

from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pytest

from auv_common.config import ConfigError, load_params_file, validate_changes
from auv_evaluation.closed_loop import COLUMNS, run_closed_loop, run_metrics
from auv_fsmc_controller.actuation import AllocationParams, allocate
from auv_sim_node.remus_sim import DRAW_COLUMNS, RemusDraws, remus_draws
from auv_vehicles import load_coefficients
from auv_vehicles.remus100 import (
    propeller_for_thrust,
    propeller_thrust,
    remus_params,
    stern_pitch_moment,
    vertical_nominal,
)

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "remus" / "variable_depth.yaml"


@pytest.fixture(scope="module")
def cfg() -> dict:
    return load_params_file(EXAMPLE)


@pytest.fixture(scope="module")
def model():
    return remus_params(load_coefficients())


def test_compiled_equals_the_interpreted_source_bit_for_bit(cfg):
    """3 s of the REMUS loop, noise and current on: the same floats in every column."""
    py = run_closed_loop(cfg, "robust", duration=3.0, mode="python")
    nb = run_closed_loop(cfg, "robust", duration=3.0, mode="compiled")
    assert len(py["t"]) == len(nb["t"]) == 301
    for c in COLUMNS:
        assert np.array_equal(py[c], nb[c]), (c, np.max(np.abs(py[c] - nb[c])))


def test_one_seed_gives_the_same_draws_step_by_step_and_at_once(cfg):
    """What the sim node draws each step is the row auv-offline drew before the run."""
    at_once = remus_draws(cfg, 50)
    step = RemusDraws(cfg)
    assert at_once.shape == (50, DRAW_COLUMNS)
    for k in range(50):
        assert np.array_equal(step.next(), at_once[k]), k
    other = remus_draws(validate_changes(cfg, {"noise.seed": cfg["noise.seed"] + 1}), 50)
    assert not np.array_equal(other[:, :12], at_once[:, :12])
    assert np.array_equal(other[:, 12], at_once[:, 12])  # the current's own seed


def test_noise_and_current_change_the_run_and_a_seed_repeats_it(cfg):
    a = run_closed_loop(cfg, "robust", duration=5.0)
    b = run_closed_loop(cfg, "robust", duration=5.0)
    assert all(np.array_equal(a[c], b[c]) for c in COLUMNS)
    quiet = validate_changes(cfg, {f"noise.{g}_std": 0.0 for g in
                                   ("position", "depth", "attitude", "speed", "rate")})
    c = run_closed_loop(quiet, "robust", duration=5.0)
    assert not np.array_equal(a["tau_q"], c["tau_q"])
    still = validate_changes(quiet, {"current.speed": 0.0})
    d = run_closed_loop(still, "robust", duration=5.0)
    assert d["x"][-1] - d["x"][0] > c["x"][-1] - c["x"][0]  # a head current slows the vehicle


def _alloc(model, u_min: float = 0.3) -> AllocationParams:
    return AllocationParams(model, 2.0, 2.0, 0.0, u_min)


def _state(u: float, psi: float = 0.0, r: float = 0.0) -> tuple:
    return (0.0, 0.0, 10.0, 0.0, 0.0, psi, u, 0.0, 0.0, 0.0, 0.0, r)


def test_propeller_inverse_gives_the_force_asked(model):
    for u in (0.0, 0.5, 1.5, 2.5):
        for X in (-20.0, -1.0, 0.0, 1.0, 14.0, 40.0):
            n = propeller_for_thrust(model, X, u)
            assert math.isclose(propeller_thrust(model, n, u), X, rel_tol=1e-12, abs_tol=1e-12)


def test_allocation_delivers_what_it_can_and_says_what_it_cannot(model):
    dt = 0.01
    act = (0.0, 0.0, 90.0)
    a = allocate(_alloc(model), _state(1.5), 1.5, act, 14.0, 0.5, dt)
    assert math.isclose(a.tau_u, 14.0, rel_tol=1e-12)
    assert math.isclose(a.tau_q, 0.5, rel_tol=1e-12)
    assert not (a.sat_u or a.sat_q or a.sat_r)
    assert math.isclose(stern_pitch_moment(model, a.cmd[1], 1.5), 0.5, rel_tol=1e-12)
    # beyond the angle limit: the limit, and the moment it gives, flagged
    big = allocate(_alloc(model), _state(1.5), 1.5, (0.0, -model.delta_max_s, 90.0), 0.0, 50.0,
                   dt)
    assert abs(big.cmd[1]) == model.delta_max_s and big.sat_q and abs(big.tau_q) < 50.0
    # one step of the rate limit from the present angle
    slow = model._replace(fin_rate_max=0.1)
    r = allocate(_alloc(slow), _state(1.5), 1.5, (0.0, 0.0, 90.0), 0.0, 2.0, dt)
    assert math.isclose(abs(r.cmd[1]), 0.1 * dt) and r.sat_q
    # below u_min the fins have no authority: reported even when the angle is within limits
    low = allocate(_alloc(model), _state(0.1), 0.1, act, 0.0, 0.001, dt)
    assert low.sat_q
    # beyond the propeller's speed
    fast = allocate(_alloc(model), _state(1.5), 1.5, act, 1e4, 0.0, dt)
    assert fast.cmd[2] == model.n_max and fast.sat_u and fast.tau_u < 1e4


def test_heading_hold_turns_back_toward_the_heading(model):
    """A heading to starboard (psi > 0) gets a yaw moment to port, mirror-imaged."""
    from auv_vehicles.remus100 import rudder_yaw_moment

    right = allocate(_alloc(model), _state(1.5, psi=0.1), 1.5, (0.0, 0.0, 90.0), 0.0, 0.0,
                     0.01)
    left = allocate(_alloc(model), _state(1.5, psi=-0.1), 1.5, (0.0, 0.0, 90.0), 0.0, 0.0,
                    0.01)
    assert rudder_yaw_moment(model, right.cmd[0], 1.5) < 0.0
    assert right.cmd[0] == -left.cmd[0]


def test_the_examples_nominal_model_is_the_vertical_reduction(cfg, model):
    """nominal.* of the example: vertical_nominal at U_d (u within +-50 %, w within +-20 % of
    U_d, q within +-0.3 rad/s, 41 points each), to the 4 digits the file gives."""
    want = vertical_nominal(model, cfg["guidance.U_d"], 0.5, 0.2, 0.3, 41)
    for name, value in want.items():
        got = cfg[f"nominal.{name}"]
        assert got == float(f"{value:.4g}"), (name, got, value)
    text = EXAMPLE.read_text()
    assert re.search(r"vertical_nominal", text)


def test_robust_law_follows_the_remus_path_within_its_target(cfg):
    """The issue's target for law robust after the transient: max s_e <= 0.05 m (true
    errors, noise and the 0.3 m/s head current on); smc and fsmc are reported, not bound:
    here they only have to run its first 20 s, interpreted (each compiled REMUS loop costs
    minutes of compile on this machine; docs/remus100.md has their figures)."""
    m, t_end, ending = run_metrics(cfg, "robust")
    assert ending == "ran" and t_end == pytest.approx(cfg["scenario.duration"])
    assert m["s_e_max_ss"] <= 0.05, m["s_e_max_ss"]
    assert abs(m["final_depth_error"]) <= 0.05
    for law in ("smc", "fsmc"):
        _, t_end, ending = run_metrics(cfg, law, duration=20.0, mode="python")
        assert ending == "ran" and t_end == pytest.approx(20.0), law


def test_a_remus_file_names_a_missing_remus_parameter(tmp_path):
    bad = tmp_path / "no_current.yaml"
    bad.write_text(EXAMPLE.read_text().replace("      speed: 0.3 ", "      spead: 0.3 ", 1))
    with pytest.raises(ConfigError, match="spead"):
        load_params_file(bad)
    gone = tmp_path / "gone.yaml"
    gone.write_text(re.sub(r"\n      speed: 0\.3[^\n]*", "", EXAMPLE.read_text(), count=1))
    with pytest.raises(ConfigError, match="parameter 'current.speed' is missing"):
        load_params_file(gone)


def test_the_speed_policy_estimates_a_following_current_from_the_water_track(cfg):
    """The sim's REMUS 100 in a 0.4 m/s current along the path, its propeller held, seen by
    the guidance through the noisy DVL (over ground and water track): within 15 s the along-
    path current estimate is within 0.01 m/s of the truth and U_d = U_d + F c_hat."""
    from auv_los_guidance.guidance import guidance_from_config
    from auv_sim_node.remus_sim import remus_plant_from_config, vertical

    run = validate_changes(cfg, {"current.speed": 0.4, "current.direction": 0.0})
    assert run["guidance.current_gain"] > 0.0 and run["noise.water_speed_std"] > 0.0
    plant = remus_plant_from_config(run)
    guidance = guidance_from_config(run)
    cmd = (0.0, 0.0, plant.act[2])
    for _ in range(1500):
        water = plant.water()
        g = guidance.update(plant.t, vertical(plant.measured()), (water[0], water[2]))
        plant.step(cmd)
    truth = 0.4 * math.cos(g.nu_F)  # the current flows north, the path's tangent at nu_F
    assert abs(g.c_hat - truth) < 0.01, (g.c_hat, truth)
    assert g.U_d == run["guidance.U_d"] + run["guidance.current_gain"] * g.c_hat
