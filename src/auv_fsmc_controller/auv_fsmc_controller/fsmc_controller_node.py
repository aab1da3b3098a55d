"""fsmc_controller_node: dynamics law (24) over DDS, law ``controller.law`` (smc, fsmc,
smc_bl, robust: auv_fsmc_controller.laws).

Waits for /auv/state and the guidance messages (/guidance/los, /guidance/reference,
/guidance/feedforward) of one stamp, then publishes /cmd/wrench with that stamp and
/controller/gains. Non-finite inputs or outputs give a zero wrench, never a NaN.
In realtime mode, no state for ``controller.state_timeout`` wall seconds gives a
warning and zero wrenches at 20 Hz until states come again.

plant.model remus100 (docs/remus100.md): the state is the measured 6-DOF one, and the sim's
/auv/actuators and /auv/water_velocity of the stamp are a fifth and sixth input; the law's
wrench is allocated to propeller and fins (auv_fsmc_controller.actuation) at the water track's
speed through the water (a 3-D mission: at the DVL's over ground, as its laws were tuned, and
no water track gathered) and published on /cmd/actuators, the wrench itself on /cmd/wrench
(what the law asked), the saturation bits of /controller/gains set where the law or the
allocation could not deliver. Where a wrench would be zero, the command is all stop (fins at
zero, propeller stopped).

A params file with path3d.* (a 3-D mission, docs/guidance3d.md) runs the 3-D law
``control3d.law`` (auv_fsmc_controller.laws3d) on the measured 6-DOF state and the 3-D
guidance's messages (/guidance/los_horizontal, /guidance/heading and /guidance/pitch as
well), allocated to propeller, stern planes and rudder (actuation.allocate3); /cmd/wrench
carries tau_r in torque.z, /controller/gains kappa_r and r_e.
"""

from __future__ import annotations

import copy
import math
import time

from rclpy.clock import Clock, ClockType

from auv_common import health, inputs, ros_io
from auv_common.config import ConfigError
from auv_common.ros_runtime import SuiteNode, declare_3d, declare_and_validate, run_node
from auv_fsmc_controller.actuation import allocate, allocate3, allocation_from_config
from auv_fsmc_controller.controller import controller_from_config
from auv_fsmc_controller.laws3d import law3_module

PARAMS = ("controller", "fuzzy", "nominal", "guidance.gamma", "guidance.U_d", "sim.mode",
          "sim.dt", "sim.substeps", "plant.model", "remus", "allocation", "diagnostics")
PARTS = (ros_io.TOPIC_STATE, ros_io.TOPIC_LOS, ros_io.TOPIC_REFERENCE, ros_io.TOPIC_FEEDFORWARD)
PARTS3 = (ros_io.TOPIC_LOS_HORIZONTAL, ros_io.TOPIC_HEADING, ros_io.TOPIC_PITCH)  # 3-D, more
ALL_STOP = (0.0, 0.0, 0.0)  # rad, rad, rad/s: the actuated vehicle's zero command


class FsmcControllerNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__("fsmc_controller_node")
        cfg = declare_and_validate(self, PARAMS, tunable=True)
        self.cfg3 = declare_3d(self)  # {}: a 2-D run
        self.controller = controller_from_config(cfg)
        self.actuated = cfg["plant.model"] != "paper"
        self.dt = cfg["sim.dt"]
        parts = PARTS
        self.law3 = None  # a 3-D mission's law module, its parameters and state
        if self.cfg3 and not self.actuated:
            raise ConfigError(f"parameter 'plant.model' = {cfg['plant.model']!r}: a 3-D "
                              "mission (path3d.*) needs 'remus100'", "plant.model")
        if self.actuated:
            self.alloc = allocation_from_config(cfg)
            # 2-D: allocated at the water track's speed; 3-D: at the DVL's over ground (as
            # its laws were tuned, docs/guidance3d.md)
            parts = (*PARTS, ros_io.TOPIC_ACTUATORS,
                     *(PARTS3 if self.cfg3 else (ros_io.TOPIC_WATER,)))
            self.pub_actuators = self.create_publisher(ros_io.JointState,
                                                       ros_io.TOPIC_ACTUATOR_CMD,
                                                       ros_io.QOS_PUBLISH)
            self.actuators_out = ros_io.actuators_msg(0, ALL_STOP)
        if self.cfg3:
            self.law3 = law3_module(self.cfg3["control3d.law"])
            self.law3_params = self.law3.params_from_config({**cfg, **self.cfg3},
                                                            self.alloc.model)
            self.law3_state = self.law3.start(self.law3_params)
        self.pub_wrench = self.create_publisher(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH,
                                                ros_io.QOS_PUBLISH)
        self.pub_gains = self.create_publisher(ros_io.Vector3Stamped, ros_io.TOPIC_GAINS,
                                               ros_io.QOS_PUBLISH)
        self.inputs = inputs.StampedInputs(parts, ros_io.TOPIC_STATE)
        self.last_command: tuple[float, ...] = ALL_STOP  # actuated: the answer to last_wrench
        self.last_wrench: ros_io.WrenchStamped | None = None
        self.wrench_out = ros_io.wrench_msg(0, 0.0, 0.0)  # filled in place each step
        self.gains_out = ros_io.gains_msg(0, 0.0, 0.0, False, False)
        for topic in parts:
            self.create_subscription(ros_io.SUITE_TOPICS[topic], topic,
                                     lambda msg, topic=topic: self.on_part(topic, msg),
                                     ros_io.QOS_RELIABLE)
        self.state_timeout = cfg["controller.state_timeout"]
        self.last_state_wall = time.monotonic()
        self.stale = False
        if cfg["sim.mode"] == "realtime":
            self.create_timer(0.05, self.on_watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.meter = health.StepMeter(time.monotonic())
        self.saturated = health.PeriodCounter()  # steps with a saturation bit
        self.shortfall = health.PeakMeter()  # actuated: |asked - achieved| / limit
        self.last_out = None  # the law's last ControlOutput
        self.tunable(cfg)
        self.start_diagnostics(cfg)
        self.get_logger().info(f"law {self.law_name}")

    @property
    def law_name(self) -> str:
        return f"{self.cfg3['control3d.law']} (3-D)" if self.cfg3 else self.controller.law

    def publish_zero(self, t_ns: int) -> None:
        """A zero wrench (all stop) stamped t_ns, remembered as the answer to that stamp."""
        self.publish_answer(t_ns, 0.0, 0.0, ALL_STOP)

    def publish_answer(self, t_ns: int, tau_u: float, tau_q: float,
                       command: tuple[float, ...], tau_r: float = 0.0) -> None:
        """The wrench (and, actuated, the actuator command) stamped t_ns, remembered."""
        self.last_wrench = ros_io.fill_wrench(self.wrench_out, t_ns, tau_u, tau_q, tau_r)
        self.last_command = command
        self.publish_last()

    def publish_last(self) -> None:
        if self.actuated:
            t_ns = ros_io.stamp_ns(self.last_wrench.header.stamp)
            self.pub_actuators.publish(ros_io.fill_actuators(self.actuators_out, t_ns,
                                                             self.last_command))
        self.pub_wrench.publish(self.last_wrench)

    def on_part(self, topic: str, msg) -> None:
        t_ns = ros_io.stamp_ns(msg.header.stamp)
        if topic == ros_io.TOPIC_STATE:
            self.last_state_wall = time.monotonic()
            self.stale = False
        offer = self.inputs.offer(topic, t_ns, msg)
        if offer.kind == inputs.COMPLETE:
            self.compute(t_ns, offer.parts)
        elif offer.kind == inputs.REPEAT and self.last_wrench:
            self.publish_last()  # re-published state: same answer
        elif offer.kind == inputs.DUPLICATE and offer.kept != msg:
            self.reject(f"{topic} stamped {t_ns} ns came again with other values: the first "
                        "kept")

    def compute(self, t_ns: int, parts: dict[str, object]) -> None:
        changed = self.take_changes(t_ns)
        if changed is not None:  # gains set at runtime act from this step
            self.controller.retune(changed)
            if self.law3 is not None:
                self.law3_params = self.law3.params_from_config({**changed, **self.cfg3},
                                                                self.alloc.model)
        self.meter.step(time.monotonic())
        msg = parts[ros_io.TOPIC_STATE]
        if msg.header.frame_id != ros_io.FRAME_WORLD or msg.child_frame_id != ros_io.FRAME_BODY:
            msg = copy.deepcopy(msg)  # converted; the one kept for duplicates stays as received
            try:
                ros_io.state_in_suite_frames(msg)
            except ValueError as exc:
                self.reject(f"{ros_io.TOPIC_STATE} at t_ns={t_ns}: {exc}: state rejected, "
                            "zero wrench")
                self.publish_zero(t_ns)
                return
        full = ros_io.state6_from_msg(msg) if self.actuated else ros_io.state_from_msg(msg)
        state = ros_io.vertical_part(full) if self.actuated else full
        ref = ros_io.ControllerReference3(*(parts[k] for k in (
            ros_io.TOPIC_LOS, ros_io.TOPIC_REFERENCE, ros_io.TOPIC_FEEDFORWARD, *PARTS3))) \
            if self.law3 is not None else ros_io.ControllerReference(
                parts[ros_io.TOPIC_LOS], parts[ros_io.TOPIC_REFERENCE],
                parts[ros_io.TOPIC_FEEDFORWARD])
        act, u_r = ALL_STOP, 0.0
        if self.actuated:
            try:
                act = ros_io.actuators_from_msg(parts[ros_io.TOPIC_ACTUATORS])
            except ValueError as exc:
                act = (math.nan,) * 3
                self.reject(f"{ros_io.TOPIC_ACTUATORS} at t_ns={t_ns}: {exc}")
            try:
                u_r = (full[6] if self.cfg3
                       else ros_io.water_from_msg(parts[ros_io.TOPIC_WATER])[0])
            except ValueError as exc:
                u_r = math.nan
                self.reject(f"{ros_io.TOPIC_WATER} at t_ns={t_ns}: {exc}")
        if not (ros_io.all_finite(full) and ros_io.all_finite(ref.values())
                and ros_io.all_finite(act) and math.isfinite(u_r)):
            self.reject(f"non-finite input at t_ns={t_ns}: zero wrench")
            self.publish_zero(t_ns)
            return
        if self.law3 is not None:
            self.compute3(t_ns, full, u_r, ref, act)
            return
        c = self.controller.update(t_ns * 1e-9, state, ref)
        sat_u, sat_q, command = c.saturated_u, c.saturated_q, ALL_STOP
        if self.actuated and ros_io.all_finite((c.tau_u, c.tau_q)):
            a = allocate(self.alloc, full, u_r, act, c.tau_u, c.tau_q, self.dt)
            sat_u, sat_q, command = sat_u or a.sat_u, sat_q or a.sat_q, a.cmd
            self.shortfall.add(max(abs(c.tau_u - a.tau_u) / self.cfg["controller.tau_u_max"],
                                   abs(c.tau_q - a.tau_q) / self.cfg["controller.tau_q_max"]))
            self.controller.applied(a.tau_u, a.tau_q)  # what the observers integrate
        if not ros_io.all_finite((c.tau_u, c.tau_q, *command)):
            self.reject(f"non-finite wrench computed at t_ns={t_ns}: zero wrench")
            self.publish_zero(t_ns)
            return
        self.publish_answer(t_ns, c.tau_u, c.tau_q, command)
        self.last_out = c
        if sat_u or sat_q:
            self.saturated.add()
        self.pub_gains.publish(ros_io.fill_gains(self.gains_out, t_ns, c.kappa_u, c.kappa_q,
                                                 sat_u, sat_q))

    def compute3(self, t_ns: int, y: tuple[float, ...], u_r: float,
                 ref: ros_io.ControllerReference3, act: tuple[float, ...]) -> None:
        """A 3-D law's step on finite inputs: its wrench allocated (allocate3), the observers
        given what the actuators achieve, the answer published."""
        self.law3_state, c = self.law3.step(self.law3_params, self.law3_state, t_ns * 1e-9, y,
                                            ref)
        if not ros_io.all_finite((c.tau_u, c.tau_q, c.tau_r)):
            self.reject(f"non-finite wrench computed at t_ns={t_ns}: zero wrench")
            self.publish_zero(t_ns)
            return
        a = allocate3(self.alloc, y, u_r, act, c.tau_u, c.tau_q, c.tau_r, self.dt)
        if not ros_io.all_finite(a.cmd):
            self.reject(f"non-finite actuator command computed at t_ns={t_ns}: all stop")
            self.publish_zero(t_ns)
            return
        self.law3_state = self.law3.applied(self.law3_params, self.law3_state, a.tau_u,
                                            a.tau_q, a.tau_r)
        sat_u, sat_q, sat_r = (c.saturated_u or a.sat_u, c.saturated_q or a.sat_q,
                               c.saturated_r or a.sat_r)
        limits = (self.cfg["controller.tau_u_max"], self.cfg["controller.tau_q_max"],
                  self.cfg3["control3d.tau_r_max"])
        self.shortfall.add(max(abs(asked - got) / lim for asked, got, lim in zip(
            (c.tau_u, c.tau_q, c.tau_r), (a.tau_u, a.tau_q, a.tau_r), limits)))
        self.publish_answer(t_ns, c.tau_u, c.tau_q, a.cmd, c.tau_r)
        self.last_out = c
        if sat_u or sat_q or sat_r:
            self.saturated.add()
        self.pub_gains.publish(ros_io.fill_gains(self.gains_out, t_ns, c.kappa_r, c.r_e,
                                                 sat_u, sat_q, sat_r))

    def diagnose(self, report: health.Health, now: float) -> None:
        steps, rate = self.meter.take(now)
        report.add(law=self.law_name, steps=self.meter.steps.total, step_rate=rate)
        if self.meter.last_step is not None and not self.finished:
            report.measure("idle_s", self.meter.idle(now), self.limits["stall"],
                           "no control step for {v:.1f} s")
        if steps:
            report.measure("saturated_fraction", self.saturated.take() / steps,
                           self.limits["saturation"], "wrench saturated in {v:.0%} of steps")
        if self.actuated:
            report.measure("allocation_shortfall", self.shortfall.take(),
                           self.limits["shortfall"],
                           "actuators short of the wrench by {v:.0%} of the limit")
        c = self.last_out
        if c is not None and self.law3 is not None:
            report.add(kappa_r=c.kappa_r, r_e=c.r_e, tau_u_N=c.tau_u, tau_q_Nm=c.tau_q,
                       tau_r_Nm=c.tau_r)
        elif c is not None:  # kappa fields: the law's gain, or robust's observed d_hat / m_bar
            what = "d_hat/m" if self.controller.law == "robust" else "kappa"
            report.add(**{f"{what}_u": c.kappa_u, f"{what}_q": c.kappa_q,
                          "tau_u_N": c.tau_u, "tau_q_Nm": c.tau_q})
        if self.stale:
            report.check(health.ERROR, f"no state for {self.state_timeout} s: zero wrench")

    def on_watchdog(self) -> None:
        """Realtime: while no state comes, command a zero wrench at 20 Hz (warn once)."""
        if time.monotonic() - self.last_state_wall <= self.state_timeout:
            return
        if not self.stale:
            self.stale = True
            self.reject(f"no state for {self.state_timeout} s: zero wrench")
        self.publish_zero(max(self.inputs.last_t_ns, 0))


def main(args: list[str] | None = None) -> int:
    return run_node(FsmcControllerNode, args)
