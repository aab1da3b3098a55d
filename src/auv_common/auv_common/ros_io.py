"""The one place that knows topic names, frames, QoS and message field mappings.

Imports ROS message packages (not rclpy's runtime); the ROS-free cores never
import this module. Field mapping (also in the README interface table):

| topic | type | fields |
|---|---|---|
| /auv/state | nav_msgs/Odometry | pose.position (x, 0, z); orientation = pitch theta;
  twist.linear (u, 0, w); twist.angular (0, q, 0) |
| /cmd/wrench | geometry_msgs/WrenchStamped | force.x = tau_u [N], torque.y = tau_q [N m] |
| /guidance/los | geometry_msgs/Vector3Stamped | x = nu_LOS, y = s_dot, z = nu_e - nu_LOS |
| /guidance/reference | geometry_msgs/TwistStamped | linear.x = u_d, angular.y = q_d |
| /guidance/feedforward | geometry_msgs/AccelStamped | linear.x = u_d_dot, angular.y = q_d_dot,
  angular.x = alpha_dot |
| /guidance/frenet_error | geometry_msgs/PointStamped | x = x_e, y = nu_e, z = z_e |
| /guidance/virtual_target | geometry_msgs/PointStamped | x = x_F, y = s, z = z_F |
| /controller/gains | geometry_msgs/Vector3Stamped | x = kappa_u, y = kappa_q,
  z = saturation bits (1: tau_u, 2: tau_q) |
| /sim/status | std_msgs/String | "running", "done", "envelope: ..." (transient local) |
| /suite/events | std_msgs/String | rejected inputs and other faults, one line each |
"""

from __future__ import annotations

import math
from typing import Sequence

from builtin_interfaces.msg import Time
from geometry_msgs.msg import (
    AccelStamped,
    PointStamped,
    TwistStamped,
    Vector3Stamped,
    WrenchStamped,
)
from nav_msgs.msg import Odometry
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from std_msgs.msg import String

FRAME_WORLD = "world_ned"
FRAME_BODY = "base_link_frd"
FRAME_FRENET = "frenet"

TOPIC_STATE = "/auv/state"
TOPIC_WRENCH = "/cmd/wrench"
TOPIC_CLOCK = "/clock"
TOPIC_LOS = "/guidance/los"
TOPIC_REFERENCE = "/guidance/reference"
TOPIC_FEEDFORWARD = "/guidance/feedforward"
TOPIC_FRENET_ERROR = "/guidance/frenet_error"
TOPIC_VIRTUAL_TARGET = "/guidance/virtual_target"
TOPIC_GAINS = "/controller/gains"
TOPIC_STATUS = "/sim/status"
TOPIC_EVENTS = "/suite/events"

# Every suite topic with its type, for the recorder and replay.
SUITE_TOPICS: dict[str, type] = {
    TOPIC_CLOCK: Clock,
    TOPIC_STATE: Odometry,
    TOPIC_WRENCH: WrenchStamped,
    TOPIC_LOS: Vector3Stamped,
    TOPIC_REFERENCE: TwistStamped,
    TOPIC_FEEDFORWARD: AccelStamped,
    TOPIC_FRENET_ERROR: PointStamped,
    TOPIC_VIRTUAL_TARGET: PointStamped,
    TOPIC_GAINS: Vector3Stamped,
    TOPIC_STATUS: String,
    TOPIC_EVENTS: String,
}

# Lockstep needs every message: reliable, and deep enough (writer and reader history) that
# a slow reader (the recorder during a chunk flush) catches up instead of losing samples.
QOS_RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)
# Status is latched so late joiners (scripts, recorder) still see the last word.
QOS_LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)

STATUS_RUNNING = "running"
STATUS_DONE = "done"


def qos_for(topic: str) -> QoSProfile:
    return QOS_LATCHED if topic == TOPIC_STATUS else QOS_RELIABLE


def time_msg(t_ns: int) -> Time:
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def clock_msg(t_ns: int) -> Clock:
    return Clock(clock=time_msg(t_ns))


def state_msg(t_ns: int, state: Sequence[float]) -> Odometry:
    """Odometry of state (x, z, theta, u, w, q) per SPEC §2."""
    x, z, theta, u, w, q = state
    m = Odometry()
    m.header.stamp = time_msg(t_ns)
    m.header.frame_id = FRAME_WORLD
    m.child_frame_id = FRAME_BODY
    m.pose.pose.position.x = float(x)
    m.pose.pose.position.z = float(z)
    m.pose.pose.orientation.w = math.cos(0.5 * theta)
    m.pose.pose.orientation.y = math.sin(0.5 * theta)
    m.twist.twist.linear.x = float(u)
    m.twist.twist.linear.z = float(w)
    m.twist.twist.angular.y = float(q)
    return m


def state_from_msg(m: Odometry) -> tuple[float, float, float, float, float, float]:
    """(x, z, theta, u, w, q) of an Odometry; theta from the pitch-only quaternion."""
    p, o = m.pose.pose.position, m.pose.pose.orientation
    tw = m.twist.twist
    theta = 2.0 * math.atan2(o.y, o.w)
    return (p.x, p.z, theta, tw.linear.x, tw.linear.z, tw.angular.y)


def wrench_msg(t_ns: int, tau_u: float, tau_q: float) -> WrenchStamped:
    m = WrenchStamped()
    m.header.stamp = time_msg(t_ns)
    m.header.frame_id = FRAME_BODY
    m.wrench.force.x = float(tau_u)
    m.wrench.torque.y = float(tau_q)
    return m


def wrench_from_msg(m: WrenchStamped) -> tuple[float, float]:
    return m.wrench.force.x, m.wrench.torque.y


def _stamped(msg_type: type, t_ns: int, frame: str):
    m = msg_type()
    m.header.stamp = time_msg(t_ns)
    m.header.frame_id = frame
    return m


def guidance_msgs(t_ns: int, g) -> dict[str, object]:
    """Messages of one guidance output (auv_los_guidance GuidanceOutput), keyed by topic."""
    los = _stamped(Vector3Stamped, t_ns, FRAME_FRENET)
    los.vector.x, los.vector.y, los.vector.z = g.nu_los, g.s_dot, g.sigma
    ref = _stamped(TwistStamped, t_ns, FRAME_BODY)
    ref.twist.linear.x, ref.twist.angular.y = g.u_d, g.q_d
    ff = _stamped(AccelStamped, t_ns, FRAME_BODY)
    ff.accel.linear.x, ff.accel.angular.y, ff.accel.angular.x = g.u_d_dot, g.q_d_dot, g.alpha_dot
    err = _stamped(PointStamped, t_ns, FRAME_FRENET)
    err.point.x, err.point.y, err.point.z = g.x_e, g.nu_e, g.z_e
    target = _stamped(PointStamped, t_ns, FRAME_WORLD)
    target.point.x, target.point.y, target.point.z = g.x_F, g.s, g.z_F
    return {TOPIC_LOS: los, TOPIC_REFERENCE: ref, TOPIC_FEEDFORWARD: ff,
            TOPIC_FRENET_ERROR: err, TOPIC_VIRTUAL_TARGET: target}


class ControllerReference:
    """What eq. (24) needs, decoded from the guidance messages of one stamp."""

    __slots__ = ("alpha", "alpha_dot", "u_d", "u_d_dot", "q_d", "q_d_dot", "sigma")

    def __init__(self, alpha: float, los: Vector3Stamped, ref: TwistStamped,
                 ff: AccelStamped) -> None:
        self.alpha = alpha
        self.sigma = los.vector.z
        self.u_d = ref.twist.linear.x
        self.q_d = ref.twist.angular.y
        self.u_d_dot = ff.accel.linear.x
        self.q_d_dot = ff.accel.angular.y
        self.alpha_dot = ff.accel.angular.x

    def values(self) -> tuple[float, ...]:
        return tuple(getattr(self, k) for k in self.__slots__)


def gains_msg(t_ns: int, kappa_u: float, kappa_q: float, sat_u: bool, sat_q: bool
              ) -> Vector3Stamped:
    m = _stamped(Vector3Stamped, t_ns, FRAME_BODY)
    m.vector.x, m.vector.y, m.vector.z = kappa_u, kappa_q, float(sat_u + 2 * sat_q)
    return m


def all_finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)
