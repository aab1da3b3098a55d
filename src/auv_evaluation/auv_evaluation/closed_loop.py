"""In-process closed loop: plant, LOS guidance and dynamics controller from one config.

The same cores the ROS nodes wrap, called in the lockstep order the DDS suite
uses: state k -> guidance -> controller -> plant step to k+1.
"""

from __future__ import annotations

import math
from typing import Mapping

import numpy as np
from auv_fsmc_controller.controller import controller_from_config
from auv_los_guidance.guidance import guidance_from_config
from auv_sim_node.plant import plant_from_config

COLUMNS = ("t", "x", "z", "theta", "u", "w", "q", "s", "s_dot", "x_F", "z_F", "nu_F", "kappa",
           "x_e", "z_e", "nu_e", "nu_los", "U", "alpha", "alpha_dot", "u_d", "u_d_dot", "q_d",
           "q_d_dot", "tau_u", "tau_q", "kappa_u", "kappa_q", "sat_u", "sat_q")


def run_closed_loop(cfg: Mapping[str, object], law: str | None = None,
                    duration: float | None = None) -> dict[str, np.ndarray]:
    """Simulate the scenario of a validated flat config; return the trajectory columns."""
    plant = plant_from_config(cfg)
    guidance = guidance_from_config(cfg)
    controller = controller_from_config(cfg, law)
    dt = float(cfg["sim.dt"])
    T = float(cfg["scenario.duration"] if duration is None else duration)
    n = int(round(T / dt)) + 1
    log = np.empty((n, len(COLUMNS)))
    for k in range(n):
        t = k * dt
        y = plant.state
        g = guidance.update(t, y)
        c = controller.update(t, y, g)
        log[k] = (t, *y, g.s, g.s_dot, g.x_F, g.z_F, g.nu_F, g.kappa, g.x_e, g.z_e, g.nu_e,
                  g.nu_los, g.U, g.alpha, g.alpha_dot, g.u_d, g.u_d_dot, g.q_d, g.q_d_dot,
                  c.tau_u, c.tau_q, c.kappa_u, c.kappa_q, c.saturated_u, c.saturated_q)
        if k < n - 1:
            plant.step(c.tau_u, c.tau_q)
            if not all(math.isfinite(v) for v in plant.state):
                log = log[:k + 1]
                break
    return {name: log[:, i] for i, name in enumerate(COLUMNS)}
