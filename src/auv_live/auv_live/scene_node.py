"""scene_node: the scene topics for viewers (Foxglove), off the lockstep critical path.

Publishes /scene/path (nav_msgs/Path, transient local) once at start, and, at
``scene.rate`` Hz of sim time, /scene/markers (visualization_msgs/MarkerArray: hull-sized
vehicle along its pitch, virtual target, LOS line to the aim point) and /scene/errors
(s_e, nu_e, U_e), all in world_ned, from /auv/state and /guidance/virtual_target of one
stamp. On a 3-D mission (path3d.*) the path, the vehicle (its full attitude), its target and
the LOS aim point are drawn in 3-D (auv_live.scene.scene3_of). Nothing in the loop waits for
it. To keep its CPU off the loop's shared cores
(docs/benchmarks.md, live view) it takes both inputs as raw CDR in batches every
``POLL_PERIOD`` s of wall time (auv_live.readers: no executor dispatch per message), merges
them in stamp order, reads each stamp off the bytes and decodes only the messages a sample
needs (one per period).

A mission (/mission/path, docs/missions.md) is checked as the guidance checks it and kept; when
the guidance's line on /suite/events says it took one, the node publishes that mission's
/scene/path and samples on it from the stamp the line names. Both are polled too, after the
batch of states and targets: the guidance writes the line before its target of that stamp, so
a batch that holds the target has the line beside it.
"""

from __future__ import annotations

from rclpy.clock import Clock, ClockType
from rclpy.serialization import deserialize_message
from rclpy.subscription import Subscription

from auv_common import events, ros_io
from auv_common.config import ConfigError
from auv_common.paths import WaypointPath
from auv_common.ros_runtime import SuiteNode, declare_3d, declare_and_validate, run_node
from auv_live.params import SCHEMA_WITH_LIVE
from auv_live.readers import PolledReaders, by_stamp, on_wall_time, take_all
from auv_live.scene import (
    path3_from_run,
    path_from_run,
    path_samples,
    sampler3_from_config,
    sampler_from_config,
)

PARAMS = ("scene", "path", "guidance.s0", "guidance.U_d", "guidance.delta_z",
          "scenario.duration", "plant.model", "diagnostics")
POLL_PERIOD = 0.05  # s wall between batches (the readers keep 1000 messages each)
MISSIONS_KEPT = 10  # received missions kept for the guidance's line (its queue's depth)


class SceneNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__("scene_node")
        on_wall_time(self)  # sim time comes in the stamps; its timer is wall time
        cfg = declare_and_validate(self, PARAMS, SCHEMA_WITH_LIVE)
        cfg3 = declare_3d(self)  # a 3-D mission: its path, the 6-DOF vehicle and target
        cfg.update(cfg3)
        self.three_d = bool(cfg3)
        self.sampler = (sampler3_from_config if cfg3 else sampler_from_config)(
            cfg, ros_io.QOS_PUBLISH.depth)
        self.six_dof = cfg["plant.model"] != "paper"
        pubs = {topic: self.create_publisher(msg_type, topic, ros_io.qos_for(topic, "publish"))
                for topic, msg_type in ros_io.SCENE_TOPICS.items()}
        self.pub_markers = pubs[ros_io.TOPIC_SCENE_MARKERS]
        self.pub_errors = pubs[ros_io.TOPIC_SCENE_ERRORS]
        self.markers = ros_io.new_scene_markers(cfg["scene.hull_length"],
                                                cfg["scene.hull_diameter"])
        self.errors = ros_io.scene_errors_msg()
        samples = path3_from_run(cfg) if cfg3 else path_from_run(cfg)
        self.pub_path = pubs[ros_io.TOPIC_SCENE_PATH]
        self.pub_path.publish((ros_io.path3_msg if cfg3 else ros_io.path_msg)(0, samples))
        self.radius, self.path_step = cfg["path.waypoints.radius"], cfg["scene.path_step"]
        self.missions: list[WaypointPath] = []  # received and valid, newest last
        self.taken: list[events.MissionTaken] = []  # the guidance's lines not matched yet
        self.readers = PolledReaders("scene_node_reader")
        self.mission_in = self.readers.subscribe(
            ros_io.PathMsg, ros_io.TOPIC_MISSION, ros_io.qos_for(ros_io.TOPIC_MISSION,
                                                                 "subscribe"))
        self.events_in = self.readers.subscribe(
            ros_io.String, ros_io.TOPIC_EVENTS, ros_io.qos_for(ros_io.TOPIC_EVENTS, "subscribe"))
        # transient local, like the recorder: a reader matched late under load still gets the
        # writer's history, so no marker of the run's start is missing. The state is read only
        # once the target reader has matched a writer: a lockstep sim counts this node among its
        # state subscribers, so the run cannot start (and the guidance cannot leave) before the
        # targets can reach it (docs/reliability.md #34).
        self.target_in = self.readers.subscribe(ros_io.PointStamped,
                                                ros_io.TOPIC_VIRTUAL_TARGET, ros_io.QOS_RECORD)
        self.state_in: Subscription | None = None
        self.create_timer(POLL_PERIOD, self.poll, clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.start_diagnostics(cfg)
        self.get_logger().info(f"path: {len(samples)} poses; scene at "
                               f"{cfg['scene.rate']:g} Hz sim time")

    def take_missions(self) -> None:
        """Missions received (kept where the guidance would take them: it says why of one it
        rejects) and the guidance's lines of those it took: each taken one is drawn and
        sampled on from its stamp."""
        for data in take_all(self.mission_in):
            try:
                path = ros_io.mission_path(deserialize_message(data, ros_io.PathMsg),
                                           self.radius)
            except (ValueError, ConfigError):
                continue
            self.missions = [*self.missions[1 - MISSIONS_KEPT:], path]
        for data in take_all(self.events_in):
            taken = events.parse_mission_taken(deserialize_message(data, ros_io.String).data)
            if taken is not None:
                self.taken.append(taken)
        while self.taken:  # in order; one whose mission has not arrived yet waits for it
            taken = self.taken[0]
            path = next((p for p in reversed(self.missions)
                         if taken.describes(len(p.x), p.length)), None)
            if path is None:
                return
            self.taken.pop(0)
            self.sampler.follow(path, taken.t_ns)
            samples = path_samples(path, 0.0, path.length, self.path_step)
            self.pub_path.publish(ros_io.path_msg(taken.t_ns, samples))
            self.get_logger().info(f"mission {taken.no}: {len(samples)} poses from "
                                   f"t = {taken.t_ns * 1e-9:.2f} s")

    def join_state(self) -> None:
        """Subscribe to the state once the virtual-target reader has a matched writer."""
        if self.state_in is None and self.target_in.get_publisher_count() > 0:
            self.state_in = self.readers.subscribe(ros_io.Odometry, ros_io.TOPIC_STATE,
                                                   ros_io.QOS_RECORD)
            self.get_logger().info(f"{ros_io.TOPIC_VIRTUAL_TARGET} writer matched; "
                                   f"subscribing to {ros_io.TOPIC_STATE}")

    def poll(self) -> None:
        """Every state and virtual target received since the last poll, in stamp order."""
        self.join_state()
        states = list(take_all(self.state_in)) if self.state_in is not None else []
        batches = [states, list(take_all(self.target_in))]
        self.take_missions()  # after the batch: a line written before its targets is here
        for t_ns, kind, data in by_stamp(batches):
            if not self.sampler.wants(t_ns):
                continue
            if kind == 0:  # batches[0]: /auv/state
                msg = deserialize_message(data, ros_io.Odometry)
                try:
                    ros_io.state_in_suite_frames(msg)
                except ValueError:
                    continue  # the guidance and controller reject it and say so
                scene = self.sampler.add_state(t_ns, ros_io.state6_from_msg(msg) if self.three_d
                                               else ros_io.vertical_from_msg(msg, self.six_dof))
            else:
                p = deserialize_message(data, ros_io.PointStamped).point
                scene = self.sampler.add_target(t_ns, p.y, p.x, p.z)
            self.publish(t_ns, scene)

    def close(self) -> None:
        self.readers.close()

    def publish(self, t_ns: int, scene) -> None:
        if scene is None or not ros_io.all_finite(scene):
            return
        self.pub_markers.publish(ros_io.fill_scene_markers(self.markers, t_ns, scene))
        self.pub_errors.publish(ros_io.fill_scene_errors(self.errors, t_ns, scene))


def main(args: list[str] | None = None) -> int:
    return run_node(SceneNode, args)
