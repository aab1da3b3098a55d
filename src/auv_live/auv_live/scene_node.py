"""scene_node: the scene topics for viewers (Foxglove), off the lockstep critical path.

Publishes /scene/path (nav_msgs/Path, transient local) once at start, and, at
``scene.rate`` Hz of sim time, /scene/markers (visualization_msgs/MarkerArray: hull-sized
vehicle along its pitch, virtual target, LOS line to the aim point) and /scene/errors
(s_e, nu_e, U_e), all in world_ned, from /auv/state and /guidance/virtual_target of one
stamp. Nothing in the loop waits for it.
"""

from __future__ import annotations

from auv_common.ros_runtime import SuiteNode, declare_and_validate, run_node

from auv_common import ros_io
from auv_live.scene import path_from_run, sampler_from_config

PARAMS = ("scene", "path", "guidance.s0", "guidance.U_d", "guidance.delta_z",
          "scenario.duration")


class SceneNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__("scene_node")
        cfg = declare_and_validate(self, PARAMS)
        self.sampler = sampler_from_config(cfg)
        pubs = {topic: self.create_publisher(msg_type, topic, ros_io.qos_for(topic, "publish"))
                for topic, msg_type in ros_io.SCENE_TOPICS.items()}
        self.pub_markers = pubs[ros_io.TOPIC_SCENE_MARKERS]
        self.pub_errors = pubs[ros_io.TOPIC_SCENE_ERRORS]
        self.markers = ros_io.new_scene_markers(cfg["scene.hull_length"],
                                                cfg["scene.hull_diameter"])
        self.errors = ros_io.scene_errors_msg()
        samples = path_from_run(cfg)
        pubs[ros_io.TOPIC_SCENE_PATH].publish(ros_io.path_msg(0, samples))
        self.create_subscription(ros_io.Odometry, ros_io.TOPIC_STATE, self.on_state,
                                 ros_io.QOS_RELIABLE)
        self.create_subscription(ros_io.PointStamped, ros_io.TOPIC_VIRTUAL_TARGET,
                                 self.on_target, ros_io.QOS_RELIABLE)
        self.get_logger().info(f"path: {len(samples)} poses; scene at "
                               f"{cfg['scene.rate']:g} Hz sim time")

    def on_state(self, msg: ros_io.Odometry) -> None:
        t_ns = ros_io.stamp_ns(msg.header.stamp)
        self.publish(t_ns, self.sampler.add_state(t_ns, ros_io.state_from_msg(msg)))

    def on_target(self, msg: ros_io.PointStamped) -> None:
        t_ns, p = ros_io.stamp_ns(msg.header.stamp), msg.point
        self.publish(t_ns, self.sampler.add_target(t_ns, p.y, p.x, p.z))

    def publish(self, t_ns: int, scene) -> None:
        if scene is None or not ros_io.all_finite(scene):
            return
        self.pub_markers.publish(ros_io.fill_scene_markers(self.markers, t_ns, scene))
        self.pub_errors.publish(ros_io.fill_scene_errors(self.errors, t_ns, scene))


def main(args: list[str] | None = None) -> int:
    return run_node(SceneNode, args)
