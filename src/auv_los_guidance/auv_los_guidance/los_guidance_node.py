"""los_guidance_node: LOS guidance over DDS.

On every /auv/state it advances the virtual target and publishes /guidance/los
(nu_LOS, s_dot, nu_e - nu_LOS), /guidance/reference (u_d, q_d), /guidance/feedforward
(u_d_dot, q_d_dot, alpha_dot), /guidance/frenet_error, /guidance/virtual_target and
/guidance/progress, all stamped with the state's stamp. A repeated stamp re-sends the cached
output; a non-finite state or output holds the last good output; an older stamp is dropped.

A nav_msgs/Path on /mission/path replaces the path from the next state on (docs/missions.md):
its waypoints joined by arcs of path.waypoints.radius, the virtual target restarted at the
point nearest the vehicle; one that cannot be joined is rejected on /suite/events and the
path kept. Gains set at runtime (docs/parameters.md) act from the next state on.

A params file with path3d.* (a 3-D mission, docs/guidance3d.md) runs the 3-D guidance
(auv_los_guidance.guidance3d) on the measured 6-DOF state: the topics above carry its
vertical plane (and r_d, r_d_dot), /guidance/los_horizontal, /guidance/horizontal_error,
/guidance/heading, /guidance/pitch and /guidance/target_pose its horizontal plane and ALOS;
/guidance/progress its path's end. A 3-D mission takes no /mission/path (rejected, path kept).

guidance.current_gain > 0 on plant.model remus100 (the speed policy, docs/remus100.md): each
/auv/state is taken with the /auv/water_velocity of its stamp, in either order.
"""

from __future__ import annotations

import time

from auv_common import events, health, inputs, ros_io
from auv_common.config import ConfigError
from auv_common.paths import WaypointPath, last_waypoint, nearest_s, path_end
from auv_common.ros_runtime import SuiteNode, declare_3d, declare_and_validate, run_node
from auv_los_guidance.guidance import guidance_from_config
from auv_los_guidance.guidance3d import guidance3_from_config

PARAMS = ("path", "guidance", "controller.law",  # controller.law: command_filter auto
          "plant.model",  # remus100: /auv/state is a 6-DOF state
          "diagnostics")


class LosGuidanceNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__("los_guidance_node")
        cfg = declare_and_validate(self, PARAMS, tunable=True)
        self.cfg3 = declare_3d(self)  # {}: a 2-D run
        self.six_dof = cfg["plant.model"] != "paper"
        if self.cfg3 and not self.six_dof:
            raise ConfigError(f"parameter 'plant.model' = {cfg['plant.model']!r}: a 3-D "
                              "mission (path3d.*) needs 'remus100'", "plant.model")
        if self.cfg3 and cfg["guidance.current_gain"] > 0.0:
            raise ConfigError("parameter 'guidance.current_gain' = "
                              f"{cfg['guidance.current_gain']}: the speed policy is the 2-D "
                              "guidance's; a 3-D mission (path3d.*) takes 0",
                              "guidance.current_gain")
        self.guidance = (guidance3_from_config({**cfg, **self.cfg3}) if self.cfg3
                         else guidance_from_config(cfg))
        # the speed policy's current estimate: state and water track of one stamp
        self.paired = (inputs.StampedInputs((ros_io.TOPIC_STATE, ros_io.TOPIC_WATER),
                                            ros_io.TOPIC_STATE)
                       if self.six_dof and cfg["guidance.current_gain"] > 0.0 else None)
        self.radius = cfg["path.waypoints.radius"]  # m: a mission's arcs
        # mission end (inf: none; sim_node stops there) and its last waypoint
        self.s_end = self.guidance.s_end if self.cfg3 else path_end(self.guidance.path)
        self.last_waypoint = last_waypoint(self.guidance.path)
        self.mission_no = 0  # 0: the params file's path; 1, 2, ...: /mission/path
        self.mission: WaypointPath | None = None  # received, taken at the next state
        self.pubs = {topic: self.create_publisher(ros_io.SUITE_TOPICS[topic], topic,
                                                  ros_io.QOS_PUBLISH)
                     for topic in (ros_io.TOPIC_LOS, ros_io.TOPIC_REFERENCE,
                                   ros_io.TOPIC_FEEDFORWARD, ros_io.TOPIC_FRENET_ERROR,
                                   ros_io.TOPIC_VIRTUAL_TARGET, ros_io.TOPIC_PROGRESS,
                                   *(ros_io.GUIDANCE3_TOPICS if self.cfg3 else ()))}
        if self.paired is None:
            self.create_subscription(ros_io.Odometry, ros_io.TOPIC_STATE, self.on_state,
                                     ros_io.QOS_RELIABLE)
        else:
            for topic in self.paired.topics:
                self.create_subscription(ros_io.SUITE_TOPICS[topic], topic,
                                         lambda msg, topic=topic: self.on_part(topic, msg),
                                         ros_io.QOS_RELIABLE)
        self.create_subscription(ros_io.PathMsg, ros_io.TOPIC_MISSION, self.on_mission,
                                 ros_io.qos_for(ros_io.TOPIC_MISSION, "subscribe"))
        self.out = ros_io.new_guidance_msgs(three_d=bool(self.cfg3))
        self.fill = ros_io.fill_guidance3 if self.cfg3 else ros_io.fill_guidance
        self.progress_out = ros_io.progress_msg(0, 0.0, self.s_end, self.last_waypoint)
        self.last_t_ns: int | None = None
        self.last_good = None  # last finite GuidanceOutput
        self.meter = health.StepMeter(time.monotonic())
        self.tunable(cfg)
        self.start_diagnostics(cfg)

    def publish(self, t_ns: int, g) -> None:
        """The outputs stamped t_ns: what the controller waits for first (the guidance
        messages' order), the progress the sim reads at a mission's end after them."""
        for topic, msg in self.fill(self.out, t_ns, g).items():
            self.pubs[topic].publish(msg)
        self.pubs[ros_io.TOPIC_PROGRESS].publish(ros_io.fill_progress(
            self.progress_out, t_ns, g.s, self.s_end, self.last_waypoint))

    def on_mission(self, msg: ros_io.PathMsg) -> None:
        """A mission: checked now, followed from the next state on (one not taken yet is
        replaced)."""
        if self.cfg3:
            self.reject(f"mission rejected ({len(msg.poses)} poses): a 3-D mission (path3d.*) "
                        "takes no /mission/path; the current path is kept")
            return
        try:
            path = ros_io.mission_path(msg, self.radius)
        except (ValueError, ConfigError) as exc:  # ConfigError: the waypoint, the radius
            self.reject(f"mission rejected ({len(msg.poses)} poses): {exc}; the current "
                        "path is kept")
            return
        self.mission = path

    def take_mission(self, t_ns: int, state: tuple[float, ...]) -> None:
        """Follow the received mission from the step stamped t_ns."""
        path, self.mission = self.mission, None
        s = nearest_s(path, state[0], state[1], 0.0, path.length)
        self.guidance.follow(path, s)
        self.s_end, self.last_waypoint = path.length, last_waypoint(path)
        self.mission_no += 1
        self.event(events.mission_taken(self.mission_no, t_ns, len(path.x), path.length, s))
        self.get_logger().info(f"mission {self.mission_no}: {len(path.x)} waypoints from "
                               f"t = {t_ns * 1e-9:.2f} s, virtual target at s = {s:.3f}")

    def diagnose(self, report: health.Health, now: float) -> None:
        _, rate = self.meter.take(now)
        report.add(steps=self.meter.steps.total, step_rate=rate, mission=self.mission_no,
                   s_end=self.s_end)
        if self.meter.last_step is not None:
            report.measure("idle_s", self.meter.idle(now), self.limits["stall"],
                           "no state for {v:.1f} s")
        g = self.last_good
        if g is not None:
            report.add(s=g.s, x_e=g.x_e, z_e=g.z_e, nu_e=g.nu_e)
            if self.cfg3:
                report.add(y_e=g.y_e, chi_e=g.chi_e)
            if g.s >= self.s_end:
                report.add(mission_complete="true")

    def resume(self, t_ns: int, state: tuple[float, ...]) -> None:
        """Joining a run under way (a restart): put the virtual target nearest the vehicle."""
        if self.cfg3:
            self.get_logger().warning(f"joined at t = {t_ns * 1e-9:.2f} s: a 3-D mission's "
                                      "virtual target starts at guidance.s0")
            return
        s0, t, U_d = self.guidance.s, t_ns * 1e-9, self.guidance.g.U_d
        self.guidance.s = nearest_s(self.guidance.path, state[0], state[1],
                                    s0 - 10.0, s0 + 2.0 * U_d * t + 50.0)  # to the end
        self.get_logger().warning(f"joined at t = {t:.2f} s: virtual target resumed at "
                                  f"s = {self.guidance.s:.3f}")

    def on_part(self, topic: str, msg) -> None:
        """The speed policy's inputs: a state goes on with the water track of its stamp;
        a re-published or stale state goes on alone (answered as on_state answers it)."""
        offer = self.paired.offer(topic, ros_io.stamp_ns(msg.header.stamp), msg)
        if offer.kind == inputs.COMPLETE:
            self.on_state(offer.parts[ros_io.TOPIC_STATE], offer.parts[ros_io.TOPIC_WATER])
        elif topic == ros_io.TOPIC_STATE and offer.kind in (inputs.REPEAT, inputs.STALE):
            self.on_state(msg)

    def on_state(self, msg: ros_io.Odometry, water_msg: ros_io.TwistStamped | None = None
                 ) -> None:
        t_ns = ros_io.stamp_ns(msg.header.stamp)
        if self.last_t_ns is not None and t_ns <= self.last_t_ns:
            if t_ns == self.last_t_ns and self.last_good is not None:
                self.publish(t_ns, self.last_good)  # re-published state: same answer
            else:
                self.reject(f"state stamp {t_ns} ns older than {self.last_t_ns} ns: dropped")
            return
        try:
            ros_io.state_in_suite_frames(msg)  # REP-103 frames converted; others not flown
        except ValueError as exc:
            self.reject(f"{ros_io.TOPIC_STATE} at t_ns={t_ns}: {exc}: state rejected, "
                        "holding last output")
            if self.last_good is not None:
                self.publish(t_ns, self.last_good)
            return
        state = ros_io.state6_from_msg(msg) if self.cfg3 else \
            ros_io.vertical_from_msg(msg, self.six_dof)
        self.meter.step(time.monotonic())
        changed = self.take_changes(t_ns)
        if changed is not None:  # gains set at runtime act from this step
            self.guidance.retune({**changed, **self.cfg3})
        water = None
        if water_msg is not None:
            try:
                u_r, _, w_r = ros_io.water_from_msg(water_msg)
                water = (u_r, w_r)
            except ValueError as exc:
                water = (float("nan"),) * 2
                self.reject(f"{ros_io.TOPIC_WATER} at t_ns={t_ns}: {exc}")
        g = None
        if ros_io.all_finite(state) and (water is None or ros_io.all_finite(water)):
            if self.last_t_ns is None and t_ns > 0:
                self.resume(t_ns, state)
            if self.mission is not None:
                self.take_mission(t_ns, state)
            g = (self.guidance.update(t_ns * 1e-9, state) if water is None
                 else self.guidance.update(t_ns * 1e-9, state, water))
            if not ros_io.all_finite(g):
                self.reject(f"non-finite guidance output at t_ns={t_ns}: holding last output")
                g = None
        elif not ros_io.all_finite(state):
            self.reject(f"non-finite state at t_ns={t_ns}: holding last output")
        else:
            self.reject(f"non-finite water track at t_ns={t_ns}: holding last output")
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
