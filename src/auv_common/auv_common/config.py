"""One parameter schema and a ROS 2 params-file loader shared by every node and tool.

ROS-free. The schema lists every parameter with its type, allowed range and
description; it holds no scenario numbers (those live only in the YAML).
:func:`load_params_file` reads a ROS 2 params file (``/**:`` or per-node
sections with ``ros__parameters``), flattens nested keys with dots and
validates them with :func:`validate`.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml


class ConfigError(ValueError):
    """A parameter or config file is missing, of the wrong type, or out of range.

    ``param`` names the offending parameter when there is one.
    """

    def __init__(self, message: str, param: str | None = None) -> None:
        super().__init__(message)
        self.param = param


@dataclass(frozen=True)
class ParamSpec:
    name: str
    kind: type  # float, int, str, bool, or list (an array of floats, each in the range)
    description: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False  # True: value must be > lo
    choices: tuple[str, ...] = ()
    item: str = "element"  # list: what one entry is, for error messages
    model: str = ""  # required only where plant.model is this vehicle ("": always)
    default: float | None = None  # where it is required: the value when a file leaves it out

    def range_text(self) -> str:
        if self.choices:
            return "one of " + ", ".join(repr(c) for c in self.choices)
        left = "(" if self.lo_open else "["
        return f"{left}{self.lo:g}, {self.hi:g}]"

    def check(self, value: Any) -> Any:
        """Return the value coerced to the spec's type, or raise ConfigError naming it."""
        where = f"parameter '{self.name}' = {value!r}"
        if self.kind is str:
            if not isinstance(value, str) or (self.choices and value not in self.choices):
                raise ConfigError(f"{where}: allowed {self.range_text()}")
            return value
        if self.kind is bool:
            if not isinstance(value, bool):
                raise ConfigError(f"{where}: must be true or false")
            return value
        if self.kind is list:
            if isinstance(value, (str, bytes)) or not hasattr(value, "__iter__"):
                raise ConfigError(f"{where}: must be an array of numbers in {self.range_text()}")
            return [self._number(f"parameter '{self.name}' {self.item} {i} = {v!r}", v)
                    for i, v in enumerate(value)]
        return self._number(where, value)

    def _number(self, where: str, value: Any) -> Any:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ConfigError(f"{where}: must be a number in {self.range_text()}")
        if self.kind is int and not float(value).is_integer():
            raise ConfigError(f"{where}: must be an integer in {self.range_text()}")
        v = float(value) if self.kind is list else self.kind(value)
        if not math.isfinite(v) and not (v == math.inf and self.hi == math.inf
                                         and self.kind is not list):
            raise ConfigError(f"{where}: must be finite, in {self.range_text()}")
        if v < self.lo or v > self.hi or (self.lo_open and v <= self.lo):
            raise ConfigError(f"{where}: out of range, allowed {self.range_text()}")
        return v


def _coeffs(prefix: str, what: str, model: str = "") -> list[ParamSpec]:
    pos = dict(lo=0.0, lo_open=True, model=model)
    nonneg = dict(lo=0.0, model=model)
    return [
        ParamSpec(f"{prefix}.m11", float, f"{what} surge inertia m11 [kg]", **pos),
        ParamSpec(f"{prefix}.m22", float, f"{what} heave inertia m22 [kg]", **pos),
        ParamSpec(f"{prefix}.m33", float, f"{what} pitch inertia m33 [kg m^2]", **pos),
        ParamSpec(f"{prefix}.d11", float, f"{what} linear surge damping d11 [kg/s]", **nonneg),
        ParamSpec(f"{prefix}.d22", float, f"{what} linear heave damping d22 [kg/s]", **nonneg),
        ParamSpec(f"{prefix}.d33", float, f"{what} linear pitch damping d33 [kg m^2/s]", **nonneg),
        ParamSpec(f"{prefix}.du2", float, f"{what} quadratic surge damping du2 [kg/m]", **nonneg),
        ParamSpec(f"{prefix}.du3", float, f"{what} cubic surge damping du3 [kg s/m^2]", **nonneg),
        ParamSpec(f"{prefix}.dw2", float, f"{what} quadratic heave damping dw2 [kg/m]", **nonneg),
        ParamSpec(f"{prefix}.dw3", float, f"{what} cubic heave damping dw3 [kg s/m^2]", **nonneg),
        ParamSpec(f"{prefix}.dq2", float, f"{what} quadratic pitch damping dq2 [kg m^2]", **nonneg),
        ParamSpec(f"{prefix}.dq3", float, f"{what} cubic pitch damping dq3 [kg m^2 s]", **nonneg),
        ParamSpec(f"{prefix}.B", float, f"{what} buoyancy B [N]", **nonneg),
        ParamSpec(f"{prefix}.l_cb", float, f"{what} metacentric height l_cb [m]", **nonneg),
    ]


# The REMUS 100's hydrodynamic coefficients that the true plant may scale (plant.scale.<name>:
# the coefficient file's value times this; the controller's allocation keeps the file's). Added
# mass, hull lift and drag, cross-flow drag, linear damping, fin lift and the propeller; not the
# mass properties, geometry, actuator limits or modelling switches (docs/remus100.md). Y_rdot
# scales N_vdot and Z_qdot scales M_wdot with it (M_A stays symmetric).
REMUS_SCALED = ("X_udot", "Y_vdot", "Z_wdot", "K_pdot", "M_qdot", "N_rdot", "Y_rdot", "Z_qdot",
                "planform_ratio", "Cd_axial", "oswald", "Cd_crossflow_y", "Cd_crossflow_z",
                "K_pp", "T_surge", "T_sway", "T_heave", "zeta_roll", "zeta_pitch", "T_yaw",
                "fade_surge", "fade_sway", "fade_heave", "CL_delta_r", "CL_delta_s", "t_prop",
                "wake", "KT_0", "KQ_0", "KT_max", "KQ_max", "roll_torque_gain")


def _remus_specs() -> list[ParamSpec]:
    """The parameters of plant.model 'remus100' (docs/remus100.md), required only for it."""
    r = dict(model="remus100")
    nonneg = dict(lo=0.0, **r)
    specs = [
        ParamSpec("remus.coefficients", str, "REMUS 100 coefficient file ('': the packaged "
                  "auv_vehicles/remus100.yaml)", **r),
        ParamSpec("current.speed", float, "ocean current: horizontal speed [m/s]", **nonneg),
        ParamSpec("current.direction", float, "ocean current: direction it flows toward, "
                  "clockwise from north [rad]", lo=-2 * math.pi, hi=2 * math.pi, **r),
        ParamSpec("current.vertical", float, "ocean current: vertical speed, down positive "
                  "[m/s]", lo=-1.0, hi=1.0, **r),
        ParamSpec("current.gm_mu", float, "Gauss-Markov variation of the speed: 1 / time "
                  "constant [1/s]", **nonneg),
        ParamSpec("current.gm_sigma", float, "Gauss-Markov variation: intensity "
                  "[m/s^1.5] (0: constant current)", **nonneg),
        ParamSpec("current.seed", int, "seed of the current's variation", lo=0, hi=2**63 - 1,
                  **r),
        ParamSpec("noise.seed", int, "seed of the sensor noise", lo=0, hi=2**63 - 1, **r),
        ParamSpec("allocation.k_psi", float, "heading hold: yaw moment per rad of heading "
                  "error [N m/rad]", **nonneg),
        ParamSpec("allocation.k_r", float, "heading hold: yaw moment per rad/s of yaw rate "
                  "[N m s/rad]", **nonneg),
        ParamSpec("allocation.u_min", float, "below this surge speed the fins are reported "
                  "without authority [m/s]", lo=0.0, lo_open=True, **r),
    ]
    for what, unit in (("position", "m"), ("depth", "m"), ("attitude", "rad"),
                       ("rate", "rad/s"), ("speed", "m/s")):
        specs.append(ParamSpec(f"noise.{what}_std", float,
                               f"sensor noise: white noise std of {what} [{unit}]", **nonneg))
        specs.append(ParamSpec(f"noise.{what}_bias", float,
                               f"sensor noise: constant bias of {what} [{unit}]", **r))
    specs.append(ParamSpec("noise.water_speed_std", float, "sensor noise: white noise std of "
                           "the water track (u_r, v_r, w_r: the velocity through the water) "
                           "[m/s]", **nonneg))
    specs.append(ParamSpec("noise.water_speed_bias", float, "sensor noise: constant bias of "
                           "the water track [m/s]", **r))
    specs.extend(ParamSpec(f"plant.scale.{name}", float, f"true plant: coefficient {name} of "
                           "remus.coefficients times this (default 1; the allocation keeps "
                           "the file's)", lo=0.0, lo_open=True, hi=10.0, default=1.0, **r)
                 for name in REMUS_SCALED)
    return specs


def _build_schema() -> dict[str, ParamSpec]:
    gain = dict(lo=0.0, lo_open=True)
    specs = [
        ParamSpec("scenario.duration", float, "scenario length [s]", lo=0.0, lo_open=True, hi=1e6),
        ParamSpec("scenario.t_ss", float, "start of the steady-state window for metrics [s]",
                  lo=0.0),
        ParamSpec("sim.dt", float, "control period = sim publish period [s]", lo=1e-4, hi=1.0),
        ParamSpec("sim.substeps", int, "RK4 substeps per control period", lo=1, hi=1000),
        ParamSpec("sim.mode", str, "lockstep or realtime", choices=("lockstep", "realtime")),
        ParamSpec("sim.real_time_factor", float, "realtime mode: sim seconds per wall second",
                  lo=0.0, lo_open=True, hi=1000.0),
        ParamSpec("sim.wrench_timeout", float,
                  "lockstep: wall seconds to wait for a wrench before warning [s]",
                  lo=0.0, lo_open=True, hi=3600.0),
        ParamSpec("sim.on_wrench_timeout", str,
                  "lockstep: after sim.wrench_timeout, 'wait' (warn, re-send the state) or 'abort'",
                  choices=("wait", "abort")),
        ParamSpec("sim.wait_subscribers", int,
                  "lockstep: start once /auv/state has this many subscribers", lo=0, hi=100),
        ParamSpec("sim.max_depth", float, "envelope: the run ends below this depth [m]",
                  lo=0.0, lo_open=True),
        ParamSpec("sim.max_pitch", float, "envelope: the run ends beyond this |theta| [rad]",
                  lo=0.0, lo_open=True, hi=math.pi),
        *_coeffs("plant", "true", model="paper"),
        *_coeffs("nominal", "nominal"),
        ParamSpec("plant.model", str, "the vehicle's equations of motion: 'paper' (eqs. 1, 3, "
                  "31) or 'remus100' (6-DOF, fins and propeller, docs/remus100.md)",
                  choices=("paper", "remus100")),
        *_remus_specs(),
        ParamSpec("disturbance.tau_Ex", float, "inertial x disturbance amplitude, eq. (31) [N]",
                  model="paper"),
        ParamSpec("disturbance.tau_Ez", float, "inertial z disturbance amplitude [N]",
                  model="paper"),
        ParamSpec("disturbance.tau_Eq", float, "pitch disturbance amplitude [N m]",
                  model="paper"),
        ParamSpec("disturbance.amplitude", float, "relative ripple a of f(t) = 1 + a sin(wt + phi)",
                  lo=0.0, model="paper"),
        ParamSpec("disturbance.omega", float, "ripple frequency w [rad/s]", lo=0.0,
                  model="paper"),
        ParamSpec("disturbance.phase", float, "ripple phase phi [rad]", model="paper"),
        ParamSpec("initial.x", float, "initial x [m]"),
        ParamSpec("initial.z", float, "initial depth z [m]"),
        ParamSpec("initial.theta", float, "initial pitch [rad]", lo=-math.pi / 2, hi=math.pi / 2),
        ParamSpec("initial.u", float, "initial surge speed [m/s]", lo=0.0, lo_open=True),
        ParamSpec("initial.w", float, "initial heave speed [m/s]"),
        ParamSpec("initial.q", float, "initial pitch rate [rad/s]"),
        ParamSpec("path.type", str, "path shape", choices=("tanh", "line", "sine", "waypoints")),
        ParamSpec("path.tanh.z0", float, "tanh path: mean depth z0 [m]"),
        ParamSpec("path.tanh.a", float, "tanh path: relative depth step a"),
        ParamSpec("path.tanh.s_c", float, "tanh path: centre of the step [m]"),
        ParamSpec("path.tanh.width", float, "tanh path: step width [m]", **gain),
        ParamSpec("path.line.x0", float, "line path: start x [m]"),
        ParamSpec("path.line.z0", float, "line path: start depth [m]"),
        ParamSpec("path.line.gamma", float, "line path: elevation angle, rising positive [rad]",
                  lo=-1.4, hi=1.4),
        ParamSpec("path.sine.z0", float, "sine path: mean depth [m]"),
        ParamSpec("path.sine.amplitude", float, "sine path: amplitude [m]", lo=0.0),
        ParamSpec("path.sine.wavelength", float, "sine path: wavelength [m]", **gain),
        ParamSpec("path.sine.phase", float, "sine path: phase [rad]"),
        ParamSpec("path.waypoints.x", list, "waypoint path: x of each waypoint [m]",
                  item="waypoint"),
        ParamSpec("path.waypoints.z", list, "waypoint path: depth of each waypoint [m]",
                  lo=0.0, item="waypoint"),
        ParamSpec("path.waypoints.radius", float,
                  "waypoint path: radius of the arcs joining the legs [m]", **gain),
        ParamSpec("guidance.k1", float, "along-track gain k1 of eq. (14) [1/s]", **gain),
        ParamSpec("guidance.k2", float, "elevation gain k2 of eq. (14) [1/s]", **gain),
        ParamSpec("guidance.delta_z", float, "LOS look-ahead delta_z of eq. (11) [m]", **gain),
        ParamSpec("guidance.gamma", float,
                  "cross-term weight of V1 (1 = paper's eq. (12)) [rad^2/m^2]", **gain),
        ParamSpec("guidance.U_d", float, "desired resultant speed U_d [m/s]", **gain),
        ParamSpec("guidance.diff_omega", float,
                  "bandwidth of the alpha_dot / q_d_dot differentiators [rad/s]", **gain),
        ParamSpec("guidance.current_gain", float, "speed policy: U_d raised by this times "
                  "the estimated current along the path where it follows (0: off)",
                  lo=0.0, hi=10.0),
        ParamSpec("guidance.current_omega", float, "speed policy: bandwidth of the current "
                  "estimate [rad/s]", lo=0.0, lo_open=True, hi=10.0),
        ParamSpec("guidance.s0", float, "initial virtual-target parameter s(0)"),
        ParamSpec("guidance.command_filter", str,
                  "magnitude/rate-limited q_d command filter: on, off, or auto (on for the "
                  "law 'robust' only)", choices=("auto", "on", "off")),
        ParamSpec("guidance.cf_omega", float, "command filter natural frequency [rad/s]",
                  lo=0.0, lo_open=True, hi=100.0),
        ParamSpec("guidance.cf_q_max", float, "command filter limit on |q_c| [rad/s]", **gain),
        ParamSpec("guidance.cf_rate_max", float, "command filter limit on |dq_c/dt| [rad/s^2]",
                  **gain),
        ParamSpec("controller.law", str, "dynamics law",
                  choices=("smc", "fsmc", "smc_bl", "robust")),
        ParamSpec("controller.k3", float, "surge-speed gain k3 of eq. (23) [1/s]", **gain),
        ParamSpec("controller.k4", float, "pitch-rate gain k4 of eq. (23) [1/s]", **gain),
        ParamSpec("controller.kappa_u", float, "SMC surge gain (fsmc: kappa_u0) [m/s^2]", **gain),
        ParamSpec("controller.kappa_q", float, "SMC pitch gain (fsmc: kappa_q0) [rad/s^2]", **gain),
        ParamSpec("controller.tau_u_max", float, "surge force limit [N]", **gain),
        ParamSpec("controller.tau_q_max", float, "pitch torque limit [N m]", **gain),
        ParamSpec("controller.boundary_layer_u", float, "smc_bl: boundary layer on u_e [m/s]",
                  **gain),
        ParamSpec("controller.boundary_layer_q", float, "smc_bl: boundary layer on q_e [rad/s]",
                  **gain),
        ParamSpec("controller.dob_omega_u", float,
                  "robust: surge disturbance-observer bandwidth [rad/s]", lo=0.0, lo_open=True,
                  hi=50.0),
        ParamSpec("controller.dob_omega_q", float,
                  "robust: pitch disturbance-observer bandwidth [rad/s]", lo=0.0, lo_open=True,
                  hi=50.0),
        ParamSpec("controller.sigma_gain", float,
                  "robust: weight lambda of nu_e - nu_LOS in the pitch law (the paper's law: "
                  "1/gamma) [1/s^2]", lo=0.0, hi=1000.0),
        ParamSpec("controller.state_timeout", float,
                  "realtime: wall seconds without state before a zero wrench [s]", **gain),
        ParamSpec("fuzzy.kappa_u_min", float, "lower bound of kappa_u [m/s^2]", lo=0.0),
        ParamSpec("fuzzy.kappa_u_max", float, "upper bound of kappa_u [m/s^2]", **gain),
        ParamSpec("fuzzy.kappa_q_min", float, "lower bound of kappa_q [rad/s^2]", lo=0.0),
        ParamSpec("fuzzy.kappa_q_max", float, "upper bound of kappa_q [rad/s^2]", **gain),
        ParamSpec("fuzzy.input_scale_u", float, "u_e u_e_dot mapped to 1 [m^2/s^3]", **gain),
        ParamSpec("fuzzy.input_scale_q", float, "q_e q_e_dot mapped to 1 [rad^2/s^3]", **gain),
        ParamSpec("fuzzy.rate_u", float, "kappa_u rate at full fuzzy output [m/s^3]", **gain),
        ParamSpec("fuzzy.rate_q", float, "kappa_q rate at full fuzzy output [rad/s^3]", **gain),
        ParamSpec("fuzzy.width", float, "Gaussian set width on the normalised input (narrower "
                  "sets than 0.05 make a step function, and overflow the inference)",
                  lo=0.05, hi=2.0),
        *_diagnostics_specs(),
    ]
    return {s.name: s for s in specs}


def _diagnostics_specs() -> list[ParamSpec]:
    """/diagnostics: the period and the WARN / ERROR thresholds every node reads
    (docs/diagnostics.md). Defaults: a params file from before /diagnostics still runs."""
    frac = dict(lo=0.0, hi=1.0)
    specs = [ParamSpec("diagnostics.period", float, "wall seconds between /diagnostics "
                       "messages [s]", lo=0.05, hi=60.0, default=1.0)]
    for what, desc, unit, kw, warn, error in (
            ("rejected", "inputs or outputs rejected within one period", "", dict(lo=0.0),
             1.0, 100.0),
            ("stall", "wall seconds without a step while a run is under way", " [s]",
             dict(lo=0.0, lo_open=True), 2.0, 10.0),
            ("wrench_wait", "sim: longest wait for the controller's answer within one "
             "period", " [s]", dict(lo=0.0, lo_open=True), 1.0, 5.0),
            ("envelope", "sim: fraction of the envelope used (depth / sim.max_depth, "
             "|theta| / sim.max_pitch)", "", frac, 0.8, 0.95),
            ("saturation", "controller: fraction of one period's steps with a saturation "
             "bit", "", frac, 0.5, 0.95),
            ("shortfall", "controller, actuated vehicle: largest |asked - achieved| wrench "
             "within one period, as a fraction of the law's limit", "", dict(lo=0.0),
             0.25, 0.75),
            ("dropped", "recorder: messages DDS reports lost, in all", "", dict(lo=0.0),
             1.0, 100.0)):
        for level, value in (("warn", warn), ("error", error)):
            specs.append(ParamSpec(f"diagnostics.{what}_{level}", float,
                                   f"/diagnostics {level.upper()} at this {desc}{unit}",
                                   default=value, **kw))
    return specs


SCHEMA: dict[str, ParamSpec] = _build_schema()

# Parameters a running node takes through SetParameters (``ros2 param set``): gains and limits.
# Validated as at start; applied from the node's next control step (docs/parameters.md). Every
# other parameter is read-only once the node runs; STRUCTURAL says why for the ones a user
# most often tries.
TUNABLE: frozenset[str] = frozenset(
    [f"guidance.{k}" for k in ("k1", "k2", "delta_z", "gamma", "U_d", "diff_omega", "cf_omega",
                               "cf_q_max", "cf_rate_max")]
    + [f"controller.{k}" for k in ("k3", "k4", "kappa_u", "kappa_q", "tau_u_max", "tau_q_max",
                                   "boundary_layer_u", "boundary_layer_q", "dob_omega_u",
                                   "dob_omega_q", "sigma_gain")]
    + [name for name in SCHEMA if name.startswith("fuzzy.")])
STRUCTURAL: dict[str, str] = {
    "plant.model": "the vehicle's equations of motion are chosen when the node starts",
    "controller.law": "the law (its state and its inputs) is chosen when the node starts",
    "sim.dt": "the control period fixes every node's step stamps and the plant's "
              "integration",
    "path.type": "the path's shape is chosen at start; send a new mission on /mission/path "
                 "instead",
    "sim.mode": "lockstep or realtime is chosen when the node starts",
    "guidance.current_gain": "the speed policy's inputs (the water track beside each state) are "
                             "chosen when the node starts",
}


def read_only_reason(name: str, applied_here: bool = True) -> str:
    """Why ``name`` cannot be set on a running node (``applied_here`` False: a TUNABLE name
    on a node that only reads it at start, e.g. the sim's actuator limits)."""
    if name in TUNABLE and not applied_here:
        why = ("this node reads it at start only; the node that applies it takes it at "
               "runtime (docs/parameters.md)")
    else:
        why = STRUCTURAL.get(name, "it is read at start only; the tunable ones are the gains "
                                   "and limits (docs/parameters.md)")
    return f"parameter '{name}' is read-only: {why}; restart the node to change it"
# Parameter namespaces another package owns and validates (its nodes' own schema): a params
# file may hold them beside the core ones.
# str parameters that name a file: free text, not a choice (a relative path is taken from the
# params file's folder when the file is loaded)
FILE_PARAMS = ("remus.coefficients",)
OWNED_ELSEWHERE = {"live": "auv_live", "scene": "auv_live", "path3d": "auv_common.params3d",
                   "guidance3d": "auv_common.params3d", "control3d": "auv_common.params3d",
                   "mission3d": "auv_common.params3d"}


def flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Flatten nested mappings into dotted keys, as ROS 2 does for params files."""
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten(value, name + "."))
        else:
            out[name] = value
    return out


def validate(values: Mapping[str, Any], names: Iterable[str] | None = None,
             schema: Mapping[str, ParamSpec] = SCHEMA) -> dict[str, Any]:
    """Check ``names`` (default: the whole schema) in ``values``; return them coerced.

    Cross-parameter rules (bounds ordering) are checked too. ``schema``: the suite's core
    one, or a package's own with it (auv_live.params).
    """
    wanted = list(schema) if names is None else list(names)
    out: dict[str, Any] = {}
    for name in wanted:
        if name not in values and not required(schema[name], values):
            continue
        if name not in values and schema[name].default is not None:
            out[name] = schema[name].default
            continue
        if name not in values:
            raise ConfigError(f"parameter '{name}' is missing ({schema[name].description})",
                              name)
        try:
            out[name] = schema[name].check(values[name])
        except ConfigError as exc:
            raise ConfigError(str(exc), name) from None
    check_rules(out)
    return out


def required(spec: ParamSpec, values: Mapping[str, Any]) -> bool:
    """Whether ``spec`` must be given: always, or where ``values`` choose its vehicle."""
    return not spec.model or values.get("plant.model") == spec.model


def schema_names(prefixes: Iterable[str], schema: Mapping[str, ParamSpec] = SCHEMA
                 ) -> list[str]:
    """Schema parameters equal to or under any of the prefixes."""
    prefixes = tuple(prefixes)
    return [n for n in schema if any(n == p or n.startswith(p + ".") for p in prefixes)]


def node_config(path: str | Path, node: str, prefixes: Iterable[str],
                schema: Mapping[str, ParamSpec] = SCHEMA,
                overrides: Mapping[str, Any] | None = None) -> dict[str, Any]:
    """The parameters under ``prefixes`` that node ``node`` reads from a params file (``/**``
    and its own section), validated as the node validates them at start."""
    values = read_params_file(path, node)
    values.update(overrides or {})
    return validate(values, schema_names(prefixes, schema), schema)


def check_rules(values: Mapping[str, Any]) -> None:
    """The cross-parameter rules (bounds ordering) among the names present in ``values``."""
    for lo, hi in (("fuzzy.kappa_u_min", "fuzzy.kappa_u_max"),
                   ("fuzzy.kappa_q_min", "fuzzy.kappa_q_max")):
        if lo in values and hi in values and values[lo] > values[hi]:
            raise ConfigError(f"parameter '{lo}' = {values[lo]!r} exceeds '{hi}' = "
                              f"{values[hi]!r}", lo)


def validate_changes(valid: Mapping[str, Any], changes: Mapping[str, Any]) -> dict[str, Any]:
    """A validated config with ``changes`` applied: what :func:`validate` gives for the
    merged values, checking only the changed names (and the cross-parameter rules)."""
    out = {name: valid[name] for name in SCHEMA if name in valid}
    for name, value in changes.items():
        if name not in SCHEMA:
            raise ConfigError(f"unknown parameter '{name}'", name)
        try:
            out[name] = SCHEMA[name].check(value)
        except ConfigError as exc:
            raise ConfigError(str(exc), name) from None
    check_rules(out)
    return out


def read_yaml_mapping(path: Path, what: str, expected: str = "a mapping",
                      error: type[ConfigError] = ConfigError) -> dict[str, Any]:
    """The YAML mapping in ``path``; ``error`` naming the file when unreadable or not one."""
    try:
        doc = yaml.safe_load(path.read_text())
    except OSError as exc:
        raise error(f"{what} '{path}': {exc.strerror}") from None
    except yaml.YAMLError as exc:
        raise error(f"{what} '{path}': not valid YAML ({exc})") from None
    if not isinstance(doc, dict):
        raise error(f"{what} '{path}': expected {expected}")
    return doc


def read_params_file(path: str | Path, node_name: str | None = None) -> dict[str, Any]:
    """Flattened parameters of a ROS 2 params file: ``/**`` then the node's own section.

    With ``node_name=None`` every section is merged in file order.
    """
    path = Path(path)
    doc = read_yaml_mapping(path, "config file", "a ROS 2 params file mapping")
    merged: dict[str, Any] = {}
    for section, body in doc.items():
        if node_name is not None and section not in ("/**", node_name, f"/{node_name}"):
            continue
        if not isinstance(body, dict) or "ros__parameters" not in body:
            raise ConfigError(f"config file '{path}': section '{section}' has no ros__parameters")
        merged.update(flatten(body["ros__parameters"]))
    return merged


def load_params_file(path: str | Path, overrides: Mapping[str, Any] | None = None,
                     overrides_from: str | Mapping[str, str] = "override"
                     ) -> dict[str, Any]:
    """Read, apply ``overrides`` (dotted keys) and validate the core schema.

    Parameters under a namespace of :data:`OWNED_ELSEWHERE` belong to that package's nodes,
    which validate them, and are left out; any other name the schema does not know is an
    error. An error names where the offending value came from: the file, or for a name given
    in ``overrides`` its ``overrides_from`` label (one for all, e.g. ``--set``, or per name).
    """
    values = read_params_file(path)
    overrides = dict(overrides or {})
    values.update(overrides)

    def origin(name: str) -> str:
        if name not in overrides:
            return f"config file '{path}'"
        if isinstance(overrides_from, str):
            return overrides_from
        return overrides_from.get(name, "override")

    unknown = sorted(k for k in values if k not in SCHEMA and k != "use_sim_time"
                     and k.split(".")[0] not in OWNED_ELSEWHERE)
    if unknown:
        raise ConfigError(f"{origin(unknown[0])}: unknown parameter '{unknown[0]}'")
    try:
        return validate(values)
    except ConfigError as exc:
        if exc.param is None:
            raise
        raise ConfigError(f"{origin(exc.param)}: {exc}", exc.param) from None


def section(values: Mapping[str, Any], prefix: str) -> dict[str, Any]:
    """The parameters under ``prefix.`` with the prefix stripped (the schema's names under
    it, where ``values`` has them; others only when the schema has none there)."""
    names = _schema_names_under(prefix)
    if not names:
        p = prefix + "."
        return {k[len(p):]: v for k, v in values.items() if k.startswith(p)}
    n = len(prefix) + 1
    return {name[n:]: values[name] for name in names if name in values}


@functools.cache
def _schema_names_under(prefix: str) -> tuple[str, ...]:
    return tuple(name for name in SCHEMA if name.startswith(prefix + "."))


def default_config_path() -> Path:
    """The paper's scenario file: the source tree's copy, else the installed auv_bringup share."""
    for parent in Path(__file__).resolve().parents:
        candidate = parent / "auv_bringup" / "config" / "paper_scenario.yaml"
        if candidate.is_file():
            return candidate
    try:
        from ament_index_python.packages import get_package_share_directory

        share = Path(get_package_share_directory("auv_bringup"))
    except Exception as exc:  # noqa: BLE001 - PackageNotFoundError, or no ament index at all
        raise ConfigError(f"no default config: auv_bringup not found ({exc}); "
                          "pass --config FILE") from None
    return share / "config" / "paper_scenario.yaml"


@functools.cache
def _paper_config() -> dict[str, Any]:
    return load_params_file(default_config_path())


def paper_config() -> dict[str, Any]:
    """A fresh copy of the paper's scenario (the default params file), validated."""
    return dict(_paper_config())
