"""In-process closed loop: plant, LOS guidance and dynamics controller from one config.

The same cores the ROS nodes wrap, called in the lockstep order the DDS suite
uses: state k -> guidance -> controller -> plant step to k+1.
"""

from __future__ import annotations

import math
import struct
from typing import Mapping

import numpy as np
from auv_fsmc_controller.controller import ControlOutput, controller_from_config
from auv_los_guidance.guidance import GuidanceOutput, guidance_from_config
from auv_los_guidance.paths import path_end
from auv_sim_node.plant import plant_from_config

COLUMNS = ("t", "x", "z", "theta", "u", "w", "q", "s", "s_dot", "x_F", "z_F", "nu_F", "kappa",
           "x_e", "z_e", "nu_e", "nu_los", "U", "alpha", "alpha_dot", "u_d", "u_d_dot", "q_d",
           "q_d_dot", "tau_u", "tau_q", "kappa_u", "kappa_q", "sat_u", "sat_q")


# A log row is the raw concatenation (t, state, GuidanceOutput, ControlOutput): packed
# straight into the preallocated array as native doubles (bools as 0.0 / 1.0), which is
# cheaper than numpy converting a tuple per step; COLUMNS are picked out by name at the end.
_ROW_FIELDS = ("t", "x", "z", "theta", "u", "w", "q", *GuidanceOutput._fields,
               *ControlOutput._fields)
_ROW = struct.Struct(f"{len(_ROW_FIELDS)}d")
_ALIASES = {"sat_u": "saturated_u", "sat_q": "saturated_q"}
_COLUMN_INDEX = tuple(_ROW_FIELDS.index(_ALIASES.get(name, name)) for name in COLUMNS)


def run_closed_loop(cfg: Mapping[str, object], law: str | None = None,
                    duration: float | None = None) -> dict[str, np.ndarray]:
    """Simulate the scenario of a validated flat config; return the trajectory columns.

    A mission (a path with an end) stops at the first step whose virtual target has
    reached the end, as sim_node does.
    """
    plant = plant_from_config(cfg)
    guidance = guidance_from_config(cfg, law)
    controller = controller_from_config(cfg, law)
    dt = float(cfg["sim.dt"])
    T = float(cfg["scenario.duration"] if duration is None else duration)
    n = int(round(T / dt)) + 1
    log = np.empty((n, len(_ROW_FIELDS)))
    buf, row_size, pack_row = log.data, _ROW.size, _ROW.pack_into
    guide, control, step, isfinite = guidance.update, controller.update, plant.step, math.isfinite
    y = plant.state
    s_end = path_end(guidance.path)
    for k in range(n):
        t = k * dt
        g = guide(t, y)
        c = control(t, y, g)
        pack_row(buf, k * row_size, t, *y, *g, *c)
        if k < n - 1:
            if g.s >= s_end:  # mission complete at its last waypoint
                log = log[:k + 1]
                break
            y = step(c.tau_u, c.tau_q)
            if not all(map(isfinite, y)):
                log = log[:k + 1]
                break
    return {name: log[:, i] for name, i in zip(COLUMNS, _COLUMN_INDEX)}
