"""los_guidance_node: LOS guidance over DDS.

On every /auv/state it advances the virtual target and publishes /guidance/los
(nu_LOS, s_dot, nu_e - nu_LOS), /guidance/reference (u_d, q_d), /guidance/feedforward
(u_d_dot, q_d_dot, alpha_dot), /guidance/frenet_error and /guidance/virtual_target,
all stamped with the state's stamp. A repeated stamp re-sends the cached output; a
non-finite state or output holds the last good output; an older stamp is dropped.
"""

from __future__ import annotations

from auv_common import ros_io
from auv_common.paths import nearest_s, path_end
from auv_common.ros_runtime import SuiteNode, declare_and_validate, run_node
from auv_los_guidance.guidance import guidance_from_config

PARAMS = ("path", "guidance", "controller.law",  # controller.law: command_filter auto
          "plant.model")  # remus100: /auv/state is a 6-DOF state


class LosGuidanceNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__("los_guidance_node")
        cfg = declare_and_validate(self, PARAMS)
        self.guidance = guidance_from_config(cfg)
        self.six_dof = cfg["plant.model"] != "paper"
        self.U_d = cfg["guidance.U_d"]
        self.s_end = path_end(self.guidance.path)  # mission end (inf: none); sim_node stops
        self.pubs = {topic: self.create_publisher(ros_io.SUITE_TOPICS[topic], topic,
                                                  ros_io.QOS_PUBLISH)
                     for topic in (ros_io.TOPIC_LOS, ros_io.TOPIC_REFERENCE,
                                   ros_io.TOPIC_FEEDFORWARD, ros_io.TOPIC_FRENET_ERROR,
                                   ros_io.TOPIC_VIRTUAL_TARGET)}
        self.create_subscription(ros_io.Odometry, ros_io.TOPIC_STATE, self.on_state,
                                 ros_io.QOS_RELIABLE)
        self.out = ros_io.new_guidance_msgs()  # filled in place each step
        self.last_t_ns: int | None = None
        self.last_good = None  # last finite GuidanceOutput

    def publish(self, t_ns: int, g) -> None:
        for topic, msg in ros_io.fill_guidance(self.out, t_ns, g).items():
            self.pubs[topic].publish(msg)

    def resume(self, t_ns: int, state: tuple[float, ...]) -> None:
        """Joining a run under way (a restart): put the virtual target nearest the vehicle."""
        s0, t = self.guidance.s, t_ns * 1e-9
        self.guidance.s = nearest_s(self.guidance.path, state[0], state[1],
                                    s0 - 10.0, s0 + 2.0 * self.U_d * t + 50.0)  # to the end
        self.get_logger().warning(f"joined at t = {t:.2f} s: virtual target resumed at "
                                  f"s = {self.guidance.s:.3f}")

    def on_state(self, msg: ros_io.Odometry) -> None:
        t_ns = ros_io.stamp_ns(msg.header.stamp)
        if self.last_t_ns is not None and t_ns <= self.last_t_ns:
            if t_ns == self.last_t_ns and self.last_good is not None:
                self.publish(t_ns, self.last_good)  # re-published state: same answer
            else:
                self.reject(f"state stamp {t_ns} ns older than {self.last_t_ns} ns: dropped")
            return
        state = ros_io.vertical_from_msg(msg, self.six_dof)
        g = None
        if ros_io.all_finite(state):
            if self.last_t_ns is None and t_ns > 0:
                self.resume(t_ns, state)
            g = self.guidance.update(t_ns * 1e-9, state)
            if not ros_io.all_finite(g):
                self.reject(f"non-finite guidance output at t_ns={t_ns}: holding last output")
                g = None
        else:
            self.reject(f"non-finite state at t_ns={t_ns}: holding last output")
        if g is None:  # rejected: answer with the held output, keep the stamp order as it was
            if self.last_good is not None:
                self.publish(t_ns, self.last_good)
            return
        if g.s >= self.s_end and (self.last_good is None or self.last_good.s < self.s_end):
            self.get_logger().info(f"mission complete at t = {t_ns * 1e-9:.2f} s: virtual "
                                   f"target at the last waypoint (s = {g.s:.3f})")
        self.last_good = g
        self.last_t_ns = t_ns
        self.publish(t_ns, g)


def main(args: list[str] | None = None) -> int:
    return run_node(LosGuidanceNode, args)
