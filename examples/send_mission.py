#!/usr/bin/env python3
"""Send a mission to a running suite as a planner would: a nav_msgs/Path on /mission/path.

usage: .venv/bin/python examples/send_mission.py --x 5 25 45 60 --z 11 11 14 14
       (with ROS sourced: python3 examples/send_mission.py ...; same ROS_DOMAIN_ID as the run)

Waypoints (x, depth z) in world_ned [m]. The guidance joins them with arcs of its
path.waypoints.radius and follows them from its next state, the virtual target restarted at
the point nearest the vehicle; the run ends at the last waypoint. This script waits for the
guidance to take or reject the mission (its line on /suite/events), prints that line and
exits 0 (taken), 1 (rejected: the reason is in the line) or 2 (no guidance answered within
--timeout seconds). docs/missions.md: missions at runtime.
"""

from __future__ import annotations

import argparse
import sys
import time

import rclpy
from rclpy.utilities import remove_ros_args

from auv_common import ros_io
from auv_common.ros_runtime import close_node

GUIDANCE = "los_guidance_node: "


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv if argv is None else argv
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--x", type=float, nargs="+", required=True, help="waypoints' x [m]")
    ap.add_argument("--z", type=float, nargs="+", required=True, help="waypoints' depth [m]")
    ap.add_argument("--timeout", type=float, default=30.0, help="wall seconds to wait")
    opts = ap.parse_args(remove_ros_args(argv)[1:])
    rclpy.init(args=argv)
    node = rclpy.create_node("mission_sender")
    answers: list[str] = []

    def on_event(msg: ros_io.String) -> None:
        if msg.data.startswith(GUIDANCE) and ("mission rejected" in msg.data
                                              or " mission " in msg.data):
            answers.append(msg.data)

    node.create_subscription(ros_io.String, ros_io.TOPIC_EVENTS, on_event, ros_io.QOS_RELIABLE)
    pub = node.create_publisher(ros_io.PathMsg, ros_io.TOPIC_MISSION,
                                ros_io.qos_for(ros_io.TOPIC_MISSION, "publish"))
    end = time.monotonic() + opts.timeout
    code = 2
    try:
        while time.monotonic() < end and pub.get_subscription_count() == 0:
            rclpy.spin_once(node, timeout_sec=0.05)
        if pub.get_subscription_count() == 0:
            print(f"no subscriber on {ros_io.TOPIC_MISSION} within {opts.timeout} s (is the "
                  "run up, on this ROS_DOMAIN_ID?)", file=sys.stderr)
            return code
        time.sleep(0.2)  # let the guidance's event reader match ours too
        pub.publish(ros_io.mission_msg(0, opts.x, opts.z))
        while time.monotonic() < end and not answers:
            rclpy.spin_once(node, timeout_sec=0.05)
        if answers:
            print(answers[0])
            code = 1 if "mission rejected" in answers[0] else 0
        else:
            print(f"no answer from the guidance within {opts.timeout} s", file=sys.stderr)
    finally:
        close_node(node)
    return code


if __name__ == "__main__":
    sys.exit(main())
