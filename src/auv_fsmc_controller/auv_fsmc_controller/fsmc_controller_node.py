"""fsmc_controller_node: dynamics law (24) over DDS, law ``controller.law`` (smc, fsmc,
smc_bl, robust: auv_fsmc_controller.laws).

Waits for /auv/state and the guidance messages (/guidance/los, /guidance/reference,
/guidance/feedforward) of one stamp, then publishes /cmd/wrench with that stamp and
/controller/gains. Non-finite inputs or outputs give a zero wrench, never a NaN.
In realtime mode, no state for ``controller.state_timeout`` wall seconds gives a
warning and zero wrenches at 20 Hz until states come again.
"""

from __future__ import annotations

import time

from rclpy.clock import Clock, ClockType

from auv_common import ros_io
from auv_common.ros_runtime import SuiteNode, declare_and_validate, run_node
from auv_fsmc_controller import inputs
from auv_fsmc_controller.controller import controller_from_config

PARAMS = ("controller", "fuzzy", "nominal", "guidance.gamma", "sim.mode")
PARTS = (ros_io.TOPIC_STATE, ros_io.TOPIC_LOS, ros_io.TOPIC_REFERENCE, ros_io.TOPIC_FEEDFORWARD)


class FsmcControllerNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__("fsmc_controller_node")
        cfg = declare_and_validate(self, PARAMS)
        self.controller = controller_from_config(cfg)
        self.pub_wrench = self.create_publisher(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH,
                                                ros_io.QOS_PUBLISH)
        self.pub_gains = self.create_publisher(ros_io.Vector3Stamped, ros_io.TOPIC_GAINS,
                                               ros_io.QOS_PUBLISH)
        self.inputs = inputs.StampedInputs(PARTS, ros_io.TOPIC_STATE)
        self.last_wrench: ros_io.WrenchStamped | None = None
        self.wrench_out = ros_io.wrench_msg(0, 0.0, 0.0)  # filled in place each step
        self.gains_out = ros_io.gains_msg(0, 0.0, 0.0, False, False)
        for topic in PARTS:
            self.create_subscription(ros_io.SUITE_TOPICS[topic], topic,
                                     lambda msg, topic=topic: self.on_part(topic, msg),
                                     ros_io.QOS_RELIABLE)
        self.state_timeout = cfg["controller.state_timeout"]
        self.last_state_wall = time.monotonic()
        self.stale = False
        if cfg["sim.mode"] == "realtime":
            self.create_timer(0.05, self.on_watchdog, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.get_logger().info(f"law {self.controller.law}")

    def publish_zero(self, t_ns: int) -> None:
        """A zero wrench stamped t_ns, remembered as the answer to that stamp."""
        self.last_wrench = ros_io.fill_wrench(self.wrench_out, t_ns, 0.0, 0.0)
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
            self.pub_wrench.publish(self.last_wrench)  # re-published state: same answer
        elif offer.kind == inputs.DUPLICATE and offer.kept != msg:
            self.reject(f"{topic} stamped {t_ns} ns came again with other values: the first "
                        "kept")

    def compute(self, t_ns: int, parts: dict[str, object]) -> None:
        state = ros_io.state_from_msg(parts[ros_io.TOPIC_STATE])
        ref = ros_io.ControllerReference(parts[ros_io.TOPIC_LOS], parts[ros_io.TOPIC_REFERENCE],
                                         parts[ros_io.TOPIC_FEEDFORWARD])
        if not (ros_io.all_finite(state) and ros_io.all_finite(ref.values())):
            self.reject(f"non-finite input at t_ns={t_ns}: zero wrench")
            self.publish_zero(t_ns)
            return
        c = self.controller.update(t_ns * 1e-9, state, ref)
        if not ros_io.all_finite((c.tau_u, c.tau_q)):
            self.reject(f"non-finite wrench computed at t_ns={t_ns}: zero wrench")
            self.publish_zero(t_ns)
            return
        self.last_wrench = ros_io.fill_wrench(self.wrench_out, t_ns, c.tau_u, c.tau_q)
        self.pub_wrench.publish(self.last_wrench)
        self.pub_gains.publish(ros_io.fill_gains(self.gains_out, t_ns, c.kappa_u, c.kappa_q,
                                                 c.saturated_u, c.saturated_q))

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
