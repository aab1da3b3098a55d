"""What a viewer draws, computed from the suite's messages. ROS-free (plain Python).

The reference path is sampled densely once per run; the vehicle, its virtual target and
the LOS aim point are computed from a state and the virtual target of the same stamp, at
a fixed rate in sim time (one sample per ``1 / rate`` s of stamps, not per control step).

Frames: the live view takes the suite's own topics only (/auv/state of the sim and
/guidance/virtual_target of its guidance, world_ned -> base_link_frd), so it reads them as
NED / FRD without looking at frame ids. Another stack's states never reach it directly: a
bag of one is played by auv-replay, which converts ENU / FLU (REP-103) to NED / FRD on read
(auv_common.frames).
"""

from __future__ import annotations

import math
from typing import Any, Callable, Mapping, NamedTuple, Sequence

from auv_common.numerics import wrap_angle
from auv_common.paths import Path, frenet_errors, path_from_config
from auv_common.paths3d import track_errors


class Scene(NamedTuple):
    x: float  # m, vehicle position (world_ned)
    z: float  # m, depth
    theta: float  # rad, pitch (nose-up positive)
    x_F: float  # m, virtual target P_F(s)
    z_F: float  # m
    x_aim: float  # m, LOS aim point: Delta_z ahead of the vehicle's projection on the tangent
    z_aim: float  # m
    s_e: float  # m, |P - P_F| = sqrt(x_e^2 + z_e^2)
    nu_e: float  # rad, theta - alpha - nu_F, wrapped
    U_e: float  # m/s, U - U_d
    y: float = 0.0  # m, east: a 3-D mission's (scene3_of); 0 in the vertical plane
    phi: float = 0.0  # rad, roll
    psi: float = 0.0  # rad, heading
    y_F: float = 0.0  # m
    y_aim: float = 0.0  # m


def sample_s(s_lo: float, s_hi: float, step: float) -> list[float]:
    """s = s_lo, s_lo + step, ... up to and including s_hi."""
    n = max(1, int(math.floor((s_hi - s_lo) / step + 1e-9))) + 1
    return [min(s_lo + i * step, s_hi) for i in range(n)]


def path_samples(path: Path, s_lo: float, s_hi: float, step: float
                 ) -> list[tuple[float, float, float]]:
    """(x_F, z_F, nu_F) at the :func:`sample_s` points."""
    return [(p.x_F, p.z_F, p.nu_F) for p in map(path.point, sample_s(s_lo, s_hi, step))]


def path_span(s0: float, U_d: float, duration: float) -> tuple[float, float]:
    """The s interval a run can reach: from s0 to 1.2x the distance at U_d (ds/dt ~ U_d/|r'|
    <= U_d for |r'| >= 1, as on every path here), plus 10 m."""
    return s0, s0 + 1.2 * U_d * duration + 10.0


def scene_of(path: Path, state: Sequence[float], s: float, x_F: float, z_F: float,
             delta_z: float, U_d: float) -> Scene:
    """The scene of one stamp from its state (x, z, theta, u, w, q) and virtual target.

    Aim point: eq. (11) steers towards the point Delta_z ahead of the vehicle along the
    path tangent at P_F, i.e. P_F + (x_e + Delta_z) t with x_e from eq. (9).
    """
    x, z, theta, u, w, _ = state
    p = path.point(s)._replace(x_F=x_F, z_F=z_F)  # the tangent at s, the target as sent
    x_e, _ = frenet_errors(p, x, z)  # eq. (9)
    ahead = x_e + delta_z
    dx, dz = x - x_F, z - z_F
    return Scene(x, z, theta, x_F, z_F, x_F + ahead * p.c_F, z_F - ahead * p.s_F,
                 math.sqrt(dx * dx + dz * dz), wrap_angle(theta - math.atan2(w, u) - p.nu_F),
                 math.sqrt(u * u + w * w) - U_d)


def scene3_of(path: Any, state: Sequence[float], s: float, x_F: float, z_F: float,
              delta: float, U_d: float) -> Scene:
    """The scene of one stamp of a 3-D mission from its 6-DOF state (x, y, z, phi, theta,
    psi, u, v, w, p, q, r) and virtual target: the aim point Delta ahead of the vehicle's
    projection on the path tangent at P_F (the horizontal LOS look-ahead), s_e the 3-D
    distance to P_F, nu_e in the vertical plane, U_e of the speed through the water."""
    x, y, z, phi, theta, psi, u, v, w = state[:9]
    p = path.point(s)._replace(x_F=x_F, z_F=z_F)  # the tangent at s, the target as sent
    x_e = track_errors(p, x, y, z)[0]
    ahead = x_e + delta
    tx, ty, tz = p.c_nu * p.c_chi, p.c_nu * p.s_chi, -p.s_nu  # unit tangent, NED
    dx, dy, dz = x - x_F, y - p.y_F, z - z_F
    return Scene(x, z, theta, x_F, z_F, x_F + ahead * tx, z_F + ahead * tz,
                 math.sqrt(dx * dx + dy * dy + dz * dz),
                 wrap_angle(theta - math.atan2(w, u) - p.nu_F),
                 math.sqrt(u * u + v * v + w * w) - U_d, y, phi, psi, p.y_F,
                 p.y_F + ahead * ty)


class SceneSampler:
    """Joins states and virtual targets by stamp; yields a Scene once per sample period.

    A stamp is due when it reaches the next multiple of the period (stamps are sim time,
    so the rate holds in lockstep and realtime alike). A stamp before the last sample
    starts over (a new run on the same domain), on the run's own path.
    """

    def __init__(self, path: Path, rate: float, delta_z: float, U_d: float,
                 pending_max: int, scene: Callable[..., Scene] = scene_of) -> None:
        self.path = path
        self.scene = scene  # scene_of, or scene3_of on a 3-D mission
        self.run_path = path  # the params file's: what a new run starts on
        self.switch: tuple[int, Path] | None = None  # a mission, from the stamp it was taken
        # stamps of one stream held for their partner, at most: the history the writers keep
        # for a late-matched reader, so a partner that can still come is never dropped
        self.pending_max = pending_max
        self.period_ns = max(1, round(1e9 / rate))
        self.delta_z = delta_z
        self.U_d = U_d
        self.next_ns = 0
        self.last_ns = -1
        self.states: dict[int, tuple[float, ...]] = {}
        self.targets: dict[int, tuple[float, float, float]] = {}

    def follow(self, path: Path, t_ns: int) -> None:
        """Sample on ``path`` from stamp ``t_ns`` on: the step a guidance took it from."""
        self.switch = (t_ns, path)

    def _due(self, t_ns: int) -> bool:
        if t_ns < self.last_ns:  # the sim started again
            self.next_ns, self.last_ns = 0, -1
            self.states, self.targets = {}, {}
            self.path, self.switch = self.run_path, None
        return t_ns >= self.next_ns

    def wants(self, t_ns: int) -> bool:
        """Whether a message of stamp ``t_ns`` can take part in a sample (the others need
        not be decoded: add_state / add_target would ignore them)."""
        return self._due(t_ns)

    def add_state(self, t_ns: int, state: Sequence[float]) -> Scene | None:
        if self._due(t_ns):
            self.states[t_ns] = tuple(state)
        return self._join(t_ns)

    def add_target(self, t_ns: int, s: float, x_F: float, z_F: float) -> Scene | None:
        if self._due(t_ns):
            self.targets[t_ns] = (s, x_F, z_F)
        return self._join(t_ns)

    def _join(self, t_ns: int) -> Scene | None:
        if t_ns not in self.states or t_ns not in self.targets:
            if len(self.states) > self.pending_max or len(self.targets) > self.pending_max:
                self._drop_before(t_ns)  # a partner that never came (docs/reliability.md #33)
            return None
        state, (s, x_F, z_F) = self.states[t_ns], self.targets[t_ns]
        if self.switch is not None and t_ns >= self.switch[0]:
            self.path, self.switch = self.switch[1], None
        self.last_ns = t_ns
        self.next_ns = (t_ns // self.period_ns + 1) * self.period_ns
        self._drop_before(self.next_ns)
        return self.scene(self.path, state, s, x_F, z_F, self.delta_z, self.U_d)

    def _drop_before(self, t_ns: int) -> None:
        self.states = {k: v for k, v in self.states.items() if k >= t_ns}
        self.targets = {k: v for k, v in self.targets.items() if k >= t_ns}


def sampler_from_config(cfg: Mapping[str, object], pending_max: int) -> SceneSampler:
    """A SceneSampler for the path, gains and scene rate of a validated flat config;
    ``pending_max``: the writers' history depth (auv_common.ros_io.QOS_PUBLISH)."""
    return SceneSampler(path_from_config(cfg), float(cfg["scene.rate"]),
                        float(cfg["guidance.delta_z"]), float(cfg["guidance.U_d"]),
                        pending_max)


def sampler3_from_config(cfg: Mapping[str, object], pending_max: int) -> SceneSampler:
    """A SceneSampler on the 3-D path of a config with path3d.* (scene3_of, the horizontal
    look-ahead guidance3d.delta_h)."""
    from auv_common.params3d import path3_from_config

    return SceneSampler(path3_from_config(cfg), float(cfg["scene.rate"]),
                        float(cfg["guidance3d.delta_h"]), float(cfg["guidance.U_d"]),
                        pending_max, scene3_of)


def path3_from_run(cfg: Mapping[str, object]) -> list[tuple[float, float, float, float, float]]:
    """(x_F, y_F, z_F, chi_F, nu_F) samples of a 3-D mission's path over the span a run
    reaches (up to the path's end)."""
    from auv_common.params3d import path3_from_config

    path = path3_from_config(cfg)
    s_lo, s_hi = path_span(float(cfg["guidance.s0"]), float(cfg["guidance.U_d"]),
                           float(cfg["scenario.duration"]))
    s_hi = min(s_hi, getattr(path, "length", math.inf))
    return [(p.x_F, p.y_F, p.z_F, p.chi_F, p.nu_F)
            for p in map(path.point, sample_s(s_lo, s_hi, float(cfg["scene.path_step"])))]


def path_from_run(cfg: Mapping[str, object]) -> list[tuple[float, float, float]]:
    """The reference path samples of a validated flat config, over the span a run reaches."""
    s_lo, s_hi = path_span(float(cfg["guidance.s0"]), float(cfg["guidance.U_d"]),
                           float(cfg["scenario.duration"]))
    return path_samples(path_from_config(cfg), s_lo, s_hi, float(cfg["scene.path_step"]))
