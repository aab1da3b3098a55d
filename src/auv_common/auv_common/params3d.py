"""The 3-D mission's own parameters: ``path3d.*``, ``guidance3d.*``, ``control3d.*``.

A 3-D params file is a REMUS 100 file of the core schema (auv_common.config) with these
namespaces beside it (OWNED_ELSEWHERE leaves them to this schema): the path, the horizontal
plane's guidance and ALOS, and the 3-D laws' gains (docs/guidance3d.md). The vertical plane
keeps the core ``guidance.*`` and ``controller.*`` keys.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any, Mapping

from auv_common.config import ConfigError, ParamSpec, load_params_file, read_params_file, validate

_pos = dict(lo=0.0, lo_open=True)
_nonneg = dict(lo=0.0)

LAWS3 = ("robust", "pid_los", "smc", "fsmc")
PATHS3 = ("lawnmower", "helix", "waypoints")

SCHEMA3: dict[str, ParamSpec] = {spec.name: spec for spec in (
    ParamSpec("path3d.type", str, "3-D path shape", choices=PATHS3),
    ParamSpec("path3d.lawnmower.leg_length", float, "lawnmower: leg length [m]", **_pos),
    ParamSpec("path3d.lawnmower.spacing", float, "lawnmower: distance between legs [m]", **_pos),
    ParamSpec("path3d.lawnmower.legs", int, "lawnmower: number of legs", lo=1, hi=1000),
    ParamSpec("path3d.lawnmower.depths", list, "lawnmower: depth per leg, cycled [m]", lo=0.0,
              item="depth"),
    ParamSpec("path3d.lawnmower.turn_radius", float, "lawnmower: turn radius [m]", **_pos),
    ParamSpec("path3d.lawnmower.heading", float, "lawnmower: first leg's direction, from "
              "north toward east [rad]", lo=-math.pi, hi=math.pi),
    ParamSpec("path3d.helix.radius", float, "helix: radius [m]", **_pos),
    ParamSpec("path3d.helix.gamma", float, "helix: climb angle, rising positive [rad]",
              lo=-1.5, hi=1.5),
    ParamSpec("path3d.helix.z0", float, "helix: depth at s = 0 [m]", lo=0.0),
    ParamSpec("path3d.helix.x_c", float, "helix: centre north [m]"),
    ParamSpec("path3d.helix.y_c", float, "helix: centre east [m]"),
    ParamSpec("path3d.helix.theta0", float, "helix: start angle about the centre [rad]"),
    ParamSpec("path3d.helix.clockwise", bool, "helix: clockwise seen from above"),
    ParamSpec("path3d.waypoints.x", list, "3-D waypoints: north [m]", item="waypoint"),
    ParamSpec("path3d.waypoints.y", list, "3-D waypoints: east [m]", item="waypoint"),
    ParamSpec("path3d.waypoints.z", list, "3-D waypoints: depth [m]", item="waypoint"),
    ParamSpec("path3d.waypoints.radius", float, "3-D waypoints: arc radius [m]", **_pos),
    ParamSpec("path3d.initial.y", float, "initial east position [m]"),
    ParamSpec("path3d.initial.psi", float, "initial heading [rad]", lo=-math.pi, hi=math.pi),
    ParamSpec("guidance3d.k2", float, "horizontal plane: course-error gain of eq. (18) [1/s]",
              **_pos),
    ParamSpec("guidance3d.delta_h", float, "horizontal plane: LOS look-ahead Delta_h [m]",
              **_pos),
    ParamSpec("guidance3d.gamma", float, "horizontal plane: cross-term weight of eq. (18)",
              **_nonneg),
    ParamSpec("guidance3d.command_filter", bool, "horizontal plane: r_d through the command "
              "filter"),
    ParamSpec("guidance3d.cf_omega", float, "horizontal command filter: frequency [rad/s]",
              **_pos),
    ParamSpec("guidance3d.cf_r_max", float, "horizontal command filter: |r_d| limit [rad/s]",
              **_pos),
    ParamSpec("guidance3d.cf_rate_max", float, "horizontal command filter: |r_d'| limit "
              "[rad/s^2]", **_pos),
    ParamSpec("guidance3d.alos_delta_h", float, "ALOS: horizontal look-ahead [m]", **_pos),
    ParamSpec("guidance3d.alos_delta_v", float, "ALOS: vertical look-ahead [m]", **_pos),
    ParamSpec("guidance3d.alos_gamma_h", float, "ALOS: crab-angle adaptation gain "
              "[rad/(m s)]", **_nonneg),
    ParamSpec("guidance3d.alos_gamma_v", float, "ALOS: angle-of-attack adaptation gain "
              "[rad/(m s)]", **_nonneg),
    ParamSpec("guidance3d.alos_bound", float, "ALOS: projection bound on the estimates [rad]",
              **_pos),
    ParamSpec("guidance3d.alos_omega", float, "ALOS: bandwidth of the filter giving the "
              "autopilots' angles and rates [rad/s]", **_pos),
    ParamSpec("control3d.law", str, "3-D law", choices=LAWS3),
    ParamSpec("control3d.k5", float, "robust, smc, fsmc: yaw-rate gain [1/s]", **_pos),
    ParamSpec("control3d.kappa_r", float, "smc: yaw switching gain; fsmc: its initial value "
              "[rad/s^2]", **_nonneg),
    ParamSpec("control3d.sigma_gain_h", float, "robust: gain on sigma_h [1/s^2]", **_nonneg),
    ParamSpec("control3d.dob_omega_r", float, "robust: yaw observer bandwidth [rad/s]",
              **_nonneg),
    ParamSpec("control3d.tau_r_max", float, "robust: yaw moment limit [N m]", **_pos),
    ParamSpec("control3d.pitch_omega", float, "pid_los: pitch loop frequency [rad/s]", **_pos),
    ParamSpec("control3d.pitch_zeta", float, "pid_los: pitch loop damping", **_pos),
    ParamSpec("control3d.heading_omega", float, "pid_los: heading loop frequency [rad/s]",
              **_pos),
    ParamSpec("control3d.heading_zeta", float, "pid_los: heading loop damping", **_pos),
    ParamSpec("control3d.nomoto_T", float, "pid_los: Nomoto time constant of the heading "
              "model [s]", **_pos),
    ParamSpec("control3d.nomoto_K", float, "pid_los: Nomoto gain [1/s]", **_pos),
    ParamSpec("control3d.integral_ratio", float, "pid_los: Ki = Kp omega x this", **_nonneg),
    ParamSpec("mission3d.leg_settle", float, "metrics: a leg is scored from this long after "
              "its turn [s]", **_nonneg),
)}

NAMESPACES3 = tuple(sorted({name.split(".")[0] for name in SCHEMA3}))  # handed off by config

_BY_TYPE = {"lawnmower": "path3d.lawnmower.", "helix": "path3d.helix.",
            "waypoints": "path3d.waypoints."}


def is_3d(cfg: Mapping[str, Any]) -> bool:
    """Whether flat parameters (validated or read from a file) hold a 3-D mission."""
    return "path3d.type" in cfg


def load_config3(path: str | Path, overrides: Mapping[str, Any] | None = None
                 ) -> dict[str, Any]:
    """The core config of a 3-D params file (auv_common.config.load_params_file) with its
    3-D parameters validated by :data:`SCHEMA3` (only the chosen path type's are needed);
    an unknown 3-D name, or a core file that is not a REMUS 100 one, is an error naming it."""
    overrides = dict(overrides or {})
    core = load_params_file(path, {k: v for k, v in overrides.items()
                                   if k.split(".")[0] not in NAMESPACES3})
    if core["plant.model"] != "remus100":
        raise ConfigError(f"config file '{path}': parameter 'plant.model' = "
                          f"{core['plant.model']!r}: a 3-D mission needs 'remus100'",
                          "plant.model")
    raw = read_params_file(path)
    raw.update(overrides)
    mine = {k: v for k, v in raw.items() if k.split(".")[0] in NAMESPACES3}
    core.update(validate3(mine, f"config file '{path}'"))
    return core


def validate3(values: Mapping[str, Any], source: str) -> dict[str, Any]:
    """The 3-D parameters of ``values`` validated: every one a 3-D path of its path3d.type
    needs (and no other of the 3-D namespaces); ConfigError naming ``source`` and the
    parameter."""
    unknown = sorted(k for k in values if k not in SCHEMA3)
    if unknown:
        raise ConfigError(f"{source}: unknown parameter '{unknown[0]}'", unknown[0])
    ptype = values.get("path3d.type")
    names = [n for n in SCHEMA3 if not n.startswith("path3d.")
             or n == "path3d.type" or n.startswith("path3d.initial.")
             or (isinstance(ptype, str) and n.startswith(_BY_TYPE.get(ptype, "\0")))]
    missing = [n for n in names if n not in values]
    if missing:
        raise ConfigError(f"{source}: parameter '{missing[0]}' is missing", missing[0])
    try:
        return validate(dict(values), names, SCHEMA3)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}", exc.param) from None


def path3_from_config(cfg: Mapping[str, Any]):  # noqa: ANN201 (HelixPath | WaypointPath3)
    """The 3-D path of a config of :func:`load_config3`."""
    from auv_common.paths3d import HelixPath, WaypointPath3, lawnmower_path

    kind = cfg["path3d.type"]
    if kind == "lawnmower":
        p = "path3d.lawnmower."
        return lawnmower_path(cfg[p + "leg_length"], cfg[p + "spacing"], cfg[p + "legs"],
                              cfg[p + "depths"], cfg[p + "turn_radius"],
                              heading=cfg[p + "heading"])
    if kind == "helix":
        p = "path3d.helix."
        return HelixPath(cfg[p + "radius"], cfg[p + "gamma"], cfg[p + "z0"], cfg[p + "x_c"],
                         cfg[p + "y_c"], cfg[p + "theta0"], cfg[p + "clockwise"])
    p = "path3d.waypoints."
    return WaypointPath3(cfg[p + "x"], cfg[p + "y"], cfg[p + "z"], cfg[p + "radius"])
