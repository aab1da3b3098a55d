"""The one place that knows topic names, frames, QoS and message field mappings.

Imports ROS message packages (not rclpy's runtime); the ROS-free cores never
import this module. Field mapping (also in the README interface table):

| topic | type | fields |
|---|---|---|
| /auv/state | nav_msgs/Odometry | pose.position (x, 0, z); orientation = pitch theta;
  twist.linear (u, 0, w); twist.angular (0, q, 0). plant.model remus100: the measured 6-DOF
  state, pose.position (x, y, z); orientation of (phi, theta, psi) (ZYX); twist.linear
  (u, v, w); twist.angular (p, q, r) |
| /auv/state_true | nav_msgs/Odometry | remus100: the true state, as /auv/state (recorded) |
| /auv/water_velocity | geometry_msgs/TwistStamped | remus100: the DVL's water track,
  linear (u_r, v_r, w_r) [m/s]: the body's velocity through the water, in base_link_frd |
| /cmd/actuators | sensor_msgs/JointState | remus100: name (rudder, stern_plane, propeller);
  position (delta_r, delta_s, 0) [rad]; velocity (0, 0, n) [rad/s] commanded |
| /auv/actuators | sensor_msgs/JointState | remus100: the sim's actuators, as /cmd/actuators;
  velocity (fin rates over the last period [rad/s], n) |
| /cmd/wrench | geometry_msgs/WrenchStamped | force.x = tau_u [N], torque.y = tau_q [N m];
  a 3-D mission: torque.z = tau_r [N m] |
| /guidance/los | geometry_msgs/Vector3Stamped | x = nu_LOS, y = s_dot, z = nu_e - nu_LOS |
| /guidance/reference | geometry_msgs/TwistStamped | linear.x = u_d, angular.y = q_d;
  a 3-D mission: angular.z = r_d |
| /guidance/feedforward | geometry_msgs/AccelStamped | linear.x = u_d_dot, angular.y = q_d_dot,
  angular.x = alpha_dot; a 3-D mission: angular.z = r_d_dot |
| /guidance/los_horizontal | geometry_msgs/Vector3Stamped | 3-D: x = chi_LOS, y = psi_LOS
  (the heading LOS asks), z = sigma_h = chi_e - chi_LOS (frenet) |
| /guidance/horizontal_error | geometry_msgs/PointStamped | 3-D: x = y_e, y = chi_e, z = beta |
| /guidance/heading | geometry_msgs/Vector3Stamped | 3-D: x = psi_d, y = psi_d_rate (ALOS's
  heading reference, filtered), z = beta_hat |
| /guidance/pitch | geometry_msgs/Vector3Stamped | 3-D: x = theta_d, y = theta_d_rate (ALOS's
  pitch reference, filtered), z = alpha_hat |
| /guidance/target_pose | geometry_msgs/PoseStamped | 3-D: the virtual target, position
  (x_F, y_F, z_F) in world_ned, orientation of (0, nu_F, chi_F) (ZYX) |
| /guidance/frenet_error | geometry_msgs/PointStamped | x = x_e, y = nu_e, z = z_e |
| /guidance/virtual_target | geometry_msgs/PointStamped | x = x_F, y = s, z = z_F |
| /guidance/progress | geometry_msgs/Vector3Stamped | x = s, y = s_end (inf: no end),
  z = the last waypoint's index (-1: not a waypoint path); the sim ends a mission by it |
| /controller/gains | geometry_msgs/Vector3Stamped | x = kappa_u, y = kappa_q,
  z = saturation bits (1: tau_u, 2: tau_q, 4: tau_r); a 3-D mission: x = kappa_r, y = r_e |
| /sim/status | std_msgs/String | "running", "done", "envelope: ..." (transient local) |
| /suite/events | std_msgs/String | rejected inputs and other faults, one line each |
| /diagnostics | diagnostic_msgs/DiagnosticArray | each node's health at diagnostics.period
  (wall): one status named after the node, level OK / WARN / ERROR, key-values |
| /parameter_events | rcl_interfaces/ParameterEvent | rclpy's: every accepted parameter set
  (recorded) |
| /mission/path | nav_msgs/Path | a mission for the guidance: poses' positions in world_ned
  (x, y ignored, z down) |
| /scene/path | nav_msgs/Path | the reference path in world_ned, once per run (transient local) |
| /scene/markers | visualization_msgs/MarkerArray | vehicle body, virtual target, LOS line |
| /scene/errors | geometry_msgs/Vector3Stamped | x = s_e [m], y = nu_e [rad], z = U_e [m/s] |
"""

from __future__ import annotations

import functools
import math
import struct
from typing import Sequence

from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import (
    AccelStamped,
    Point,
    PointStamped,
    PoseStamped,
    TwistStamped,
    Vector3Stamped,
    WrenchStamped,
)
from nav_msgs.msg import Odometry
from nav_msgs.msg import Path as PathMsg
from rcl_interfaces.msg import ParameterEvent
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSProfile,
    ReliabilityPolicy,
    qos_profile_parameter_events,
)
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
from visualization_msgs.msg import Marker, MarkerArray

from auv_common import frames
from auv_common.config import SCHEMA
from auv_common.numerics import euler_zyx, quaternion_zyx
from auv_common.paths import WaypointPath

FRAME_WORLD = "world_ned"
FRAME_BODY = "base_link_frd"
FRAME_FRENET = "frenet"

TOPIC_STATE = "/auv/state"
TOPIC_STATE_TRUE = "/auv/state_true"  # a vehicle with sensors: the true state (recorded only)
TOPIC_WATER = "/auv/water_velocity"  # ... and its water track: the velocity through the water
TOPIC_ACTUATOR_CMD = "/cmd/actuators"  # a vehicle with actuators: what the controller commands
TOPIC_ACTUATORS = "/auv/actuators"  # ... and what the sim's actuators do
ACTUATOR_NAMES = ("rudder", "stern_plane", "propeller")  # JointState names, in Actuators order
TOPIC_WRENCH = "/cmd/wrench"
TOPIC_CLOCK = "/clock"
TOPIC_LOS = "/guidance/los"
TOPIC_REFERENCE = "/guidance/reference"
TOPIC_FEEDFORWARD = "/guidance/feedforward"
TOPIC_FRENET_ERROR = "/guidance/frenet_error"
TOPIC_VIRTUAL_TARGET = "/guidance/virtual_target"
TOPIC_PROGRESS = "/guidance/progress"  # the mission the guidance follows, and how far along
TOPIC_LOS_HORIZONTAL = "/guidance/los_horizontal"  # a 3-D mission's horizontal plane
TOPIC_HORIZONTAL_ERROR = "/guidance/horizontal_error"
TOPIC_HEADING = "/guidance/heading"
TOPIC_PITCH = "/guidance/pitch"
TOPIC_TARGET_POSE = "/guidance/target_pose"
TOPIC_GAINS = "/controller/gains"
TOPIC_STATUS = "/sim/status"
TOPIC_EVENTS = "/suite/events"
TOPIC_DIAGNOSTICS = "/diagnostics"  # REP-107's topic (rqt_robot_monitor, Foxglove)
TOPIC_PARAMETER_EVENTS = "/parameter_events"  # rclpy's own, recorded (never replayed)
TOPIC_MISSION = "/mission/path"  # a planner's mission for the guidance
# Scene for viewers (auv_live scene_node), sampled at scene.rate in sim time, in FRAME_WORLD.
TOPIC_SCENE_PATH = "/scene/path"
TOPIC_SCENE_MARKERS = "/scene/markers"
TOPIC_SCENE_ERRORS = "/scene/errors"
SCENE_TOPICS: dict[str, type] = {
    TOPIC_SCENE_PATH: PathMsg,
    TOPIC_SCENE_MARKERS: MarkerArray,
    TOPIC_SCENE_ERRORS: Vector3Stamped,
}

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
    TOPIC_PROGRESS: Vector3Stamped,
    TOPIC_LOS_HORIZONTAL: Vector3Stamped,
    TOPIC_HORIZONTAL_ERROR: PointStamped,
    TOPIC_HEADING: Vector3Stamped,
    TOPIC_PITCH: Vector3Stamped,
    TOPIC_TARGET_POSE: PoseStamped,
    TOPIC_GAINS: Vector3Stamped,
    TOPIC_STATUS: String,
    TOPIC_EVENTS: String,
    TOPIC_STATE_TRUE: Odometry,
    TOPIC_WATER: TwistStamped,
    TOPIC_ACTUATOR_CMD: JointState,
    TOPIC_ACTUATORS: JointState,
    TOPIC_DIAGNOSTICS: DiagnosticArray,
    TOPIC_PARAMETER_EVENTS: ParameterEvent,
    TOPIC_MISSION: PathMsg,
    **SCENE_TOPICS,
}
# Recorded, but not published again by auv-replay: rclpy's parameter events, and missions
# (a replayed mission would be followed by a guidance node listening).
NOT_REPLAYED = (TOPIC_PARAMETER_EVENTS, TOPIC_MISSION)

# What sim_node, los_guidance_node and fsmc_controller_node publish (a recorder's --wait-for).
LOOP_TOPICS = (TOPIC_CLOCK, TOPIC_STATUS, TOPIC_WRENCH, TOPIC_GAINS, TOPIC_LOS, TOPIC_REFERENCE,
               TOPIC_FEEDFORWARD, TOPIC_FRENET_ERROR, TOPIC_VIRTUAL_TARGET, TOPIC_PROGRESS)
# ... and in addition where the vehicle has sensors and actuators (plant.model remus100).
ACTUATED_TOPICS = (TOPIC_STATE_TRUE, TOPIC_WATER, TOPIC_ACTUATOR_CMD, TOPIC_ACTUATORS)
# ... and in addition on a 3-D mission (path3d.*): the guidance's horizontal plane and ALOS.
GUIDANCE3_TOPICS = (TOPIC_LOS_HORIZONTAL, TOPIC_HORIZONTAL_ERROR, TOPIC_HEADING, TOPIC_PITCH,
                    TOPIC_TARGET_POSE)

# Rare topics whose every message is a distinct fact for a viewer: the live bridge's rate
# cap (live.max_rate) never drops them.
UNCAPPED_TOPICS = (TOPIC_STATUS, TOPIC_EVENTS, TOPIC_SCENE_PATH, TOPIC_DIAGNOSTICS,
                   TOPIC_MISSION)

# Lockstep needs every message: reliable, and deep enough (writer and reader history) that
# a slow reader (the recorder during a chunk flush) catches up instead of losing samples.
# Publishers keep their last 1000 samples for late joiners (TRANSIENT_LOCAL): the recorder
# subscribes the same way, so a node that restarts mid-run loses nothing to it while the
# two discover each other. The nodes' own subscriptions are VOLATILE: they act on new data
# only (a VOLATILE reader matches a TRANSIENT_LOCAL writer).
QOS_RELIABLE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                          reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE)  # node subscriptions
QOS_PUBLISH = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1000,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)  # every data publisher
QOS_RECORD = QOS_PUBLISH  # the recorder's subscriptions: history from late-matched writers
# Status is latched so late joiners (scripts, recorder) still see the last word.
QOS_LATCHED = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL)
# A viewer's rate-capped reader (live_bridge): the newest sample only, best effort, so the
# writers never wait or resend for it and samples over the cap are dropped inside DDS.
QOS_VIEWER = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                        reliability=ReliabilityPolicy.BEST_EFFORT,
                        durability=DurabilityPolicy.VOLATILE)
# Missions: reliable, volatile (a planner's default QoS matches), and deep enough that a burst
# of them is taken one by one, each accepted or rejected on /suite/events (depth 1 lost all but
# the last of three sent within a step of a loaded run).
QOS_MISSION = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                         reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.VOLATILE)
# The reference path is published once per run: latched, the last sample only.
QOS_SCENE_PATH = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                            reliability=ReliabilityPolicy.RELIABLE,
                            durability=DurabilityPolicy.TRANSIENT_LOCAL)

STATUS_RUNNING = "running"
STATUS_DONE = "done"


def qos_for(topic: str, role: str) -> QoSProfile:
    """QoS of a suite topic for ``role`` 'publish', 'record' or 'subscribe'."""
    if topic == TOPIC_STATUS:
        return QOS_LATCHED
    if topic == TOPIC_SCENE_PATH:
        return QOS_SCENE_PATH
    if topic == TOPIC_PARAMETER_EVENTS:
        return qos_profile_parameter_events  # rclpy's writers are volatile
    if topic == TOPIC_MISSION:
        return QOS_MISSION
    return {"publish": QOS_PUBLISH, "record": QOS_RECORD, "subscribe": QOS_RELIABLE}[role]


def time_msg(t_ns: int) -> Time:
    return Time(sec=t_ns // 1_000_000_000, nanosec=t_ns % 1_000_000_000)


def stamp_ns(stamp: Time) -> int:
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def clock_msg(t_ns: int) -> Clock:
    return Clock(clock=time_msg(t_ns))


def fill_clock(m: Clock, t_ns: int) -> Clock:
    set_stamp(m.clock, t_ns)
    return m


def cdr_header_stamp_ns(data: bytes) -> int:
    """header.stamp [ns] of a serialized message whose first field is a std_msgs/Header,
    read off the CDR bytes without deserializing: a 4-byte encapsulation header (byte 1
    odd: little-endian), then int32 sec and uint32 nanosec."""
    sec, nanosec = struct.unpack_from("<iI" if data[1] & 1 else ">iI", data, 4)
    return sec * 1_000_000_000 + nanosec


def set_stamp(stamp: Time, t_ns: int) -> None:
    """Write ``t_ns`` into an existing builtin_interfaces/Time in place."""
    stamp.sec, stamp.nanosec = divmod(t_ns, 1_000_000_000)


def fill_state(m: Odometry, t_ns: int, state: Sequence[float]) -> Odometry:
    """Write state (x, z, theta, u, w, q) into an Odometry in place (README: the topic table).

    Filling one message per publisher instead of building a new one each step saves
    ~10 µs per message (docs/benchmarks.md); publish() copies, so reuse is safe.
    """
    x, z, theta, u, w, q = state
    set_stamp(m.header.stamp, t_ns)
    pose, twist = m.pose.pose, m.twist.twist
    pose.position.x = float(x)
    pose.position.z = float(z)
    pose.orientation.w = math.cos(0.5 * theta)
    pose.orientation.y = math.sin(0.5 * theta)
    twist.linear.x = float(u)
    twist.linear.z = float(w)
    twist.angular.y = float(q)
    return m


def _odometry() -> Odometry:
    """An Odometry of the vehicle: world_ned -> base_link_frd."""
    m = Odometry()
    m.header.frame_id = FRAME_WORLD
    m.child_frame_id = FRAME_BODY
    return m


def state_msg(t_ns: int, state: Sequence[float]) -> Odometry:
    """A new Odometry of state (x, z, theta, u, w, q) (README: the topic table)."""
    return fill_state(_odometry(), t_ns, state)


def state_from_msg(m: Odometry) -> tuple[float, float, float, float, float, float]:
    """(x, z, theta, u, w, q) of an Odometry; theta from the pitch-only quaternion."""
    p, o = m.pose.pose.position, m.pose.pose.orientation
    tw = m.twist.twist
    theta = 2.0 * math.atan2(o.y, o.w)
    return (p.x, p.z, theta, tw.linear.x, tw.linear.z, tw.angular.y)


def fill_state6(m: Odometry, t_ns: int, s: Sequence[float]) -> Odometry:
    """Write a 6-DOF state (x, y, z, phi, theta, psi, u, v, w, p, q, r) into an Odometry in
    place (the topic table: plant.model remus100)."""
    set_stamp(m.header.stamp, t_ns)
    pose, twist = m.pose.pose, m.twist.twist
    pose.position.x, pose.position.y, pose.position.z = float(s[0]), float(s[1]), float(s[2])
    o = pose.orientation
    o.w, o.x, o.y, o.z = quaternion_zyx(s[3], s[4], s[5])
    twist.linear.x, twist.linear.y, twist.linear.z = float(s[6]), float(s[7]), float(s[8])
    twist.angular.x, twist.angular.y, twist.angular.z = float(s[9]), float(s[10]), float(s[11])
    return m


def state6_msg(t_ns: int, s: Sequence[float]) -> Odometry:
    """A new Odometry of a 6-DOF state."""
    return fill_state6(_odometry(), t_ns, s)


def state6_from_msg(m: Odometry) -> tuple[float, ...]:
    """(x, y, z, phi, theta, psi, u, v, w, p, q, r) of an Odometry."""
    p, o = m.pose.pose.position, m.pose.pose.orientation
    lin, ang = m.twist.twist.linear, m.twist.twist.angular
    return (p.x, p.y, p.z, *euler_zyx(o.w, o.x, o.y, o.z), lin.x, lin.y, lin.z,
            ang.x, ang.y, ang.z)


def vertical_from_msg(m: Odometry, six_dof: bool) -> tuple[float, float, float, float, float,
                                                             float]:
    """(x, z, theta, u, w, q) of an /auv/state message: the paper's (:func:`state_from_msg`)
    or, ``six_dof``, the vertical-plane part of a 6-DOF state."""
    return vertical_part(state6_from_msg(m)) if six_dof else state_from_msg(m)


def vertical_part(s: Sequence[float]) -> tuple[float, float, float, float, float, float]:
    """(x, z, theta, u, w, q) of a 6-DOF state (x, y, z, phi, theta, psi, u, v, w, p, q, r)."""
    return s[0], s[2], s[4], s[6], s[8], s[10]


def fill_water(m: TwistStamped, t_ns: int, v_r: Sequence[float]) -> TwistStamped:
    """Write the water track (u_r, v_r, w_r) [m/s] into a TwistStamped in place."""
    set_stamp(m.header.stamp, t_ns)
    m.twist.linear.x, m.twist.linear.y, m.twist.linear.z = (float(v_r[0]), float(v_r[1]),
                                                            float(v_r[2]))
    return m


def water_msg(t_ns: int, v_r: Sequence[float]) -> TwistStamped:
    """A new /auv/water_velocity message (frame base_link_frd)."""
    return fill_water(_stamped(TwistStamped, 0, FRAME_BODY), t_ns, v_r)


def water_from_msg(m: TwistStamped) -> tuple[float, float, float]:
    """(u_r, v_r, w_r) [m/s] of a water-track message; ValueError unless it is in the body
    frame (base_link_frd)."""
    if m.header.frame_id != FRAME_BODY:
        raise ValueError(f"header.frame_id {m.header.frame_id!r}: the water track is taken in "
                         f"{FRAME_BODY!r} only")
    v = m.twist.linear
    return v.x, v.y, v.z


def fill_actuators(m: JointState, t_ns: int, act: Sequence[float],
                   rates: Sequence[float] = (0.0, 0.0)) -> JointState:
    """Write actuators (delta_r [rad], delta_s [rad], n [rad/s]) into a JointState of
    :data:`ACTUATOR_NAMES` in place; ``rates``: the fins' (delta_r_dot, delta_s_dot) [rad/s]."""
    set_stamp(m.header.stamp, t_ns)
    m.position = [float(act[0]), float(act[1]), 0.0]
    m.velocity = [float(rates[0]), float(rates[1]), float(act[2])]
    return m


def actuators_msg(t_ns: int, act: Sequence[float],
                  rates: Sequence[float] = (0.0, 0.0)) -> JointState:
    m = JointState()
    m.header.frame_id = FRAME_BODY
    m.name = list(ACTUATOR_NAMES)
    return fill_actuators(m, t_ns, act, rates)


def actuators_from_msg(m: JointState) -> tuple[float, float, float]:
    """(delta_r, delta_s, n) of a JointState naming :data:`ACTUATOR_NAMES` in any order;
    ValueError naming the field that is missing or short."""
    index = {name: i for i, name in enumerate(m.name)}
    missing = [n for n in ACTUATOR_NAMES if n not in index]
    if missing:
        raise ValueError(f"JointState.name lacks {', '.join(missing)} (has {list(m.name)})")
    for field, name in (("position", "rudder"), ("position", "stern_plane"),
                        ("velocity", "propeller")):
        if len(getattr(m, field)) <= index[name]:
            raise ValueError(f"JointState.{field} has no entry for {name!r}")
    return (m.position[index["rudder"]], m.position[index["stern_plane"]],
            m.velocity[index["propeller"]])


def fill_wrench(m: WrenchStamped, t_ns: int, tau_u: float, tau_q: float,
                tau_r: float = 0.0) -> WrenchStamped:
    set_stamp(m.header.stamp, t_ns)
    m.wrench.force.x = float(tau_u)
    m.wrench.torque.y = float(tau_q)
    m.wrench.torque.z = float(tau_r)
    return m


def wrench_msg(t_ns: int, tau_u: float, tau_q: float) -> WrenchStamped:
    m = WrenchStamped()
    m.header.frame_id = FRAME_BODY
    return fill_wrench(m, t_ns, tau_u, tau_q)


def wrench_from_msg(m: WrenchStamped) -> tuple[float, float]:
    return m.wrench.force.x, m.wrench.torque.y


def target_s_from_msg(m: PointStamped) -> float:
    """The path parameter s of a /guidance/virtual_target message (point.y)."""
    return m.point.y


def _stamped(msg_type: type, t_ns: int, frame: str):
    m = msg_type()
    set_stamp(m.header.stamp, t_ns)
    m.header.frame_id = frame
    return m


GUIDANCE_FRAMES = {TOPIC_LOS: FRAME_FRENET, TOPIC_REFERENCE: FRAME_BODY,
                   TOPIC_FEEDFORWARD: FRAME_BODY, TOPIC_FRENET_ERROR: FRAME_FRENET,
                   TOPIC_VIRTUAL_TARGET: FRAME_WORLD}


GUIDANCE3_FRAMES = {**GUIDANCE_FRAMES, TOPIC_LOS_HORIZONTAL: FRAME_FRENET,
                    TOPIC_HORIZONTAL_ERROR: FRAME_FRENET, TOPIC_HEADING: FRAME_WORLD,
                    TOPIC_PITCH: FRAME_WORLD, TOPIC_TARGET_POSE: FRAME_WORLD}


def new_guidance_msgs(three_d: bool = False) -> dict[str, object]:
    """One empty message per guidance topic (frames set), for :func:`fill_guidance`; with
    ``three_d`` the 3-D guidance's too, for :func:`fill_guidance3`."""
    return {topic: _stamped(SUITE_TOPICS[topic], 0, frame)
            for topic, frame in (GUIDANCE3_FRAMES if three_d else GUIDANCE_FRAMES).items()}


def fill_guidance(msgs: dict[str, object], t_ns: int, g) -> dict[str, object]:
    """Write one guidance output (auv_los_guidance GuidanceOutput) into ``msgs`` in place."""
    los, ref = msgs[TOPIC_LOS], msgs[TOPIC_REFERENCE]
    ff, err, target = msgs[TOPIC_FEEDFORWARD], msgs[TOPIC_FRENET_ERROR], msgs[TOPIC_VIRTUAL_TARGET]
    for m in (los, ref, ff, err, target):
        set_stamp(m.header.stamp, t_ns)
    v = los.vector
    v.x, v.y, v.z = g.nu_los, g.s_dot, g.sigma
    ref.twist.linear.x, ref.twist.angular.y = g.u_d, g.q_d
    ff.accel.linear.x, ff.accel.angular.y, ff.accel.angular.x = g.u_d_dot, g.q_d_dot, g.alpha_dot
    p = err.point
    p.x, p.y, p.z = g.x_e, g.nu_e, g.z_e
    p = target.point
    p.x, p.y, p.z = g.x_F, g.s, g.z_F
    return msgs


def fill_guidance3(msgs: dict[str, object], t_ns: int, g) -> dict[str, object]:
    """Write one 3-D guidance output (auv_los_guidance.guidance3d Guidance3Output) into
    ``msgs`` in place: the 2-D topics with the vertical plane, r_d and r_d_dot, and the
    horizontal plane's and ALOS's own topics (the topic table)."""
    fill_guidance(msgs, t_ns, g)
    msgs[TOPIC_REFERENCE].twist.angular.z = g.r_d
    msgs[TOPIC_FEEDFORWARD].accel.angular.z = g.r_d_dot
    los, err = msgs[TOPIC_LOS_HORIZONTAL], msgs[TOPIC_HORIZONTAL_ERROR]
    heading, pitch, pose = msgs[TOPIC_HEADING], msgs[TOPIC_PITCH], msgs[TOPIC_TARGET_POSE]
    for m in (los, err, heading, pitch, pose):
        set_stamp(m.header.stamp, t_ns)
    v = los.vector
    v.x, v.y, v.z = g.chi_los, g.psi_los, g.sigma_h
    p = err.point
    p.x, p.y, p.z = g.y_e, g.chi_e, g.beta
    v = heading.vector
    v.x, v.y, v.z = g.psi_d, g.psi_d_rate, g.beta_hat
    v = pitch.vector
    v.x, v.y, v.z = g.theta_d, g.theta_d_rate, g.alpha_hat
    pos, o = pose.pose.position, pose.pose.orientation
    pos.x, pos.y, pos.z = g.x_F, g.y_F, g.z_F
    o.w, o.x, o.y, o.z = quaternion_zyx(0.0, g.nu_F, g.chi_F)
    return msgs


def guidance_msgs(t_ns: int, g) -> dict[str, object]:
    """New messages of one guidance output, keyed by topic."""
    return fill_guidance(new_guidance_msgs(), t_ns, g)


class ControllerReference:
    """What eq. (24) needs, decoded from the guidance messages of one stamp
    (auv_fsmc_controller.nominal.Reference)."""

    __slots__ = ("alpha_dot", "u_d", "u_d_dot", "q_d", "q_d_dot", "sigma")

    def __init__(self, los: Vector3Stamped, ref: TwistStamped, ff: AccelStamped) -> None:
        self.sigma = los.vector.z
        self.u_d = ref.twist.linear.x
        self.q_d = ref.twist.angular.y
        self.u_d_dot = ff.accel.linear.x
        self.q_d_dot = ff.accel.angular.y
        self.alpha_dot = ff.accel.angular.x

    def values(self) -> tuple[float, ...]:
        return tuple(getattr(self, k) for k in self.__slots__)


class ControllerReference3(ControllerReference):
    """What a 3-D law needs (auv_fsmc_controller.laws3d), decoded from the 3-D guidance's
    messages of one stamp: the vertical plane's, r_d, r_d_dot, sigma_h and the autopilots'
    references."""

    __slots__ = ("r_d", "r_d_dot", "sigma_h", "psi_d", "psi_d_rate", "theta_d",
                 "theta_d_rate")

    def __init__(self, los: Vector3Stamped, ref: TwistStamped, ff: AccelStamped,
                 los_h: Vector3Stamped, heading: Vector3Stamped, pitch: Vector3Stamped
                 ) -> None:
        super().__init__(los, ref, ff)
        self.r_d = ref.twist.angular.z
        self.r_d_dot = ff.accel.angular.z
        self.sigma_h = los_h.vector.z
        self.psi_d, self.psi_d_rate = heading.vector.x, heading.vector.y
        self.theta_d, self.theta_d_rate = pitch.vector.x, pitch.vector.y

    def values(self) -> tuple[float, ...]:
        return (*super().values(), *(getattr(self, k) for k in ControllerReference3.__slots__))


def fill_gains(m: Vector3Stamped, t_ns: int, kappa_u: float, kappa_q: float, sat_u: bool,
               sat_q: bool, sat_r: bool = False) -> Vector3Stamped:
    set_stamp(m.header.stamp, t_ns)
    v = m.vector
    v.x, v.y, v.z = kappa_u, kappa_q, float(sat_u + 2 * sat_q + 4 * sat_r)
    return m


def gains_msg(t_ns: int, kappa_u: float, kappa_q: float, sat_u: bool, sat_q: bool
              ) -> Vector3Stamped:
    return fill_gains(_stamped(Vector3Stamped, 0, FRAME_BODY), t_ns, kappa_u, kappa_q,
                      sat_u, sat_q)


def all_finite(values: Sequence[float]) -> bool:
    return all(math.isfinite(v) for v in values)


# ------------------------------------------------------------------ scene (auv_live)


def _pitch_quaternion(q, angle: float) -> None:
    """Rotation by ``angle`` about the y axis (pitch, nose-up positive in NED/FRD), in place."""
    q.w, q.x, q.y, q.z = math.cos(0.5 * angle), 0.0, math.sin(0.5 * angle), 0.0


def path_msg(t_ns: int, points: Sequence[tuple[float, float, float]]) -> PathMsg:
    """nav_msgs/Path in FRAME_WORLD of (x_F, z_F, nu_F) samples, poses along the tangent."""
    m = PathMsg()
    m.header.frame_id = FRAME_WORLD
    set_stamp(m.header.stamp, t_ns)
    for x_F, z_F, nu_F in points:
        pose = _stamped(PoseStamped, t_ns, FRAME_WORLD)
        pose.pose.position.x, pose.pose.position.z = float(x_F), float(z_F)
        _pitch_quaternion(pose.pose.orientation, nu_F)
        m.poses.append(pose)
    return m


def path3_msg(t_ns: int, points: Sequence[tuple[float, float, float, float, float]]
              ) -> PathMsg:
    """nav_msgs/Path in FRAME_WORLD of a 3-D path's (x_F, y_F, z_F, chi_F, nu_F) samples,
    poses along the tangent."""
    m = PathMsg()
    m.header.frame_id = FRAME_WORLD
    set_stamp(m.header.stamp, t_ns)
    for x_F, y_F, z_F, chi_F, nu_F in points:
        pose = _stamped(PoseStamped, t_ns, FRAME_WORLD)
        p, o = pose.pose.position, pose.pose.orientation
        p.x, p.y, p.z = float(x_F), float(y_F), float(z_F)
        o.w, o.x, o.y, o.z = quaternion_zyx(0.0, nu_F, chi_F)
        m.poses.append(pose)
    return m


def _hull_quaternion(q, phi: float, theta: float, psi: float) -> None:
    """The body attitude (ZYX) followed by a quarter turn about y, in place: a cylinder's
    axis (its z) onto the body x axis. In the vertical plane (phi = psi = 0) the pitch
    alone, theta + pi/2."""
    if phi == 0.0 and psi == 0.0:
        _pitch_quaternion(q, theta + 0.5 * math.pi)
        return
    aw, ax, ay, az = quaternion_zyx(phi, theta, psi)
    c = s = math.sqrt(0.5)  # quarter turn about y: (c, 0, s, 0)
    q.w, q.x, q.y, q.z = aw * c - ay * s, ax * c - az * s, aw * s + ay * c, ax * s + az * c


_SCENE_COLOURS = {"vehicle": (1.0, 0.8, 0.1), "target": (0.9, 0.2, 0.2),
                  "los": (0.2, 0.9, 0.3), "aim": (0.2, 0.9, 0.3)}
SCENE_MARKER_IDS = {"vehicle": 0, "target": 1, "los": 2, "aim": 3}


def new_scene_markers(hull_length: float, hull_diameter: float) -> MarkerArray:
    """The scene's markers (vehicle cylinder, target and aim spheres, LOS line), for
    :func:`fill_scene_markers`; sizes in metres."""
    shapes = {"vehicle": (Marker.CYLINDER, (hull_diameter, hull_diameter, hull_length)),
              "target": (Marker.SPHERE, (hull_diameter,) * 3),
              "los": (Marker.LINE_STRIP, (0.25 * hull_diameter, 0.0, 0.0)),
              "aim": (Marker.SPHERE, (0.5 * hull_diameter,) * 3)}
    out = MarkerArray()
    for ns, marker_id in SCENE_MARKER_IDS.items():
        m = _stamped(Marker, 0, FRAME_WORLD)
        m.ns, m.id, m.action = ns, marker_id, Marker.ADD
        m.type, (m.scale.x, m.scale.y, m.scale.z) = shapes[ns][0], shapes[ns][1]
        (m.color.r, m.color.g, m.color.b), m.color.a = _SCENE_COLOURS[ns], 1.0
        m.pose.orientation.w = 1.0
        if ns == "los":
            m.points = [Point(), Point()]
        out.markers.append(m)
    return out


def fill_scene_markers(msg: MarkerArray, t_ns: int, scene) -> MarkerArray:
    """Write one auv_live.scene.Scene into the markers of :func:`new_scene_markers`.

    The cylinder's axis (its z) is turned onto the body x axis: pitch theta + pi/2 about y.
    """
    vehicle, target, los, aim = msg.markers
    for m in msg.markers:
        set_stamp(m.header.stamp, t_ns)
    vehicle.pose.position.x, vehicle.pose.position.z = scene.x, scene.z
    _hull_quaternion(vehicle.pose.orientation, scene.phi, scene.theta, scene.psi)
    target.pose.position.x, target.pose.position.z = scene.x_F, scene.z_F
    aim.pose.position.x, aim.pose.position.z = scene.x_aim, scene.z_aim
    start, end = los.points
    start.x, start.z, end.x, end.z = scene.x, scene.z, scene.x_aim, scene.z_aim
    vehicle.pose.position.y, target.pose.position.y = scene.y, scene.y_F  # 0: vertical plane
    aim.pose.position.y, start.y, end.y = scene.y_aim, scene.y, scene.y_aim
    return msg


def fill_scene_errors(m: Vector3Stamped, t_ns: int, scene) -> Vector3Stamped:
    set_stamp(m.header.stamp, t_ns)
    v = m.vector
    v.x, v.y, v.z = scene.s_e, scene.nu_e, scene.U_e
    return m


def scene_errors_msg() -> Vector3Stamped:
    return _stamped(Vector3Stamped, 0, FRAME_FRENET)


def diagnostics_msg(t_ns: int, name: str, level: int, message: str,
                    values: dict[str, str]) -> DiagnosticArray:
    """One node's /diagnostics message: a single status named ``name`` (the node)."""
    status = DiagnosticStatus(level=bytes([level]), name=name, message=message,
                              hardware_id="auv_suite",
                              values=[KeyValue(key=k, value=v) for k, v in values.items()])
    m = DiagnosticArray(status=[status])
    set_stamp(m.header.stamp, t_ns)
    return m


def fill_progress(m: Vector3Stamped, t_ns: int, s: float, s_end: float,
                  last_waypoint: int) -> Vector3Stamped:
    """Write /guidance/progress (the virtual target's s against the mission's end s_end)
    into ``m`` in place."""
    set_stamp(m.header.stamp, t_ns)
    m.vector.x, m.vector.y, m.vector.z = float(s), float(s_end), float(last_waypoint)
    return m


def progress_msg(t_ns: int, s: float, s_end: float, last_waypoint: int) -> Vector3Stamped:
    return fill_progress(_stamped(Vector3Stamped, 0, FRAME_FRENET), t_ns, s, s_end,
                         last_waypoint)


def progress_from_msg(m: Vector3Stamped) -> tuple[float, float, int]:
    """(s, s_end, last waypoint index) of a /guidance/progress message."""
    return m.vector.x, m.vector.y, int(m.vector.z)


def mission_from_msg(m: PathMsg) -> tuple[list[float], list[float]]:
    """The waypoints (x, z) [m] of a /mission/path message: the poses' positions in
    FRAME_WORLD (y is ignored: the guidance follows the vertical plane). ValueError naming
    the field for an empty path, another frame or a non-finite position."""
    if m.header.frame_id != FRAME_WORLD:
        raise ValueError(f"header.frame_id {m.header.frame_id!r}: a mission must be given in "
                         f"{FRAME_WORLD!r}")
    if not m.poses:
        raise ValueError("poses: the path is empty")
    xs, zs = [], []
    for i, pose in enumerate(m.poses):
        frame = pose.header.frame_id
        if frame not in ("", FRAME_WORLD):
            raise ValueError(f"poses[{i}].header.frame_id {frame!r}: a mission must be given "
                             f"in {FRAME_WORLD!r}")
        x, z = pose.pose.position.x, pose.pose.position.z
        if not (math.isfinite(x) and math.isfinite(z)):
            raise ValueError(f"poses[{i}].pose.position ({x}, {z}): not finite")
        xs.append(x)
        zs.append(z)
    return xs, zs


def mission_path(m: PathMsg, radius: float) -> WaypointPath:
    """The path a /mission/path message asks for: its waypoints (:func:`mission_from_msg`)
    checked as a params file's (depths) and joined by arcs of ``radius`` [m]. ValueError or
    ConfigError naming the field, the waypoint or the radius."""
    xs, zs = mission_from_msg(m)
    SCHEMA["path.waypoints.z"].check(zs)  # depths, as a params file's waypoints
    return WaypointPath(xs, zs, radius)


def mission_msg(t_ns: int, xs: Sequence[float], zs: Sequence[float]) -> PathMsg:
    """A /mission/path message through waypoints (x, z) in FRAME_WORLD, as a planner sends."""
    m = _stamped(PathMsg, t_ns, FRAME_WORLD)
    for x, z in zip(xs, zs):
        pose = PoseStamped()
        pose.header.frame_id = FRAME_WORLD
        pose.pose.position.x, pose.pose.position.z = float(x), float(z)
        pose.pose.orientation.w = 1.0
        m.poses.append(pose)
    return m


@functools.lru_cache(maxsize=64)
def _conventions(*frame_ids: str) -> tuple[frames.Convention, ...]:
    return tuple(frames.frame_convention(f) for f in frame_ids)  # FrameError: not cached


def state_in_suite_frames(m: Odometry) -> Odometry:
    """``m`` with its pose in NED and its twist in FRD: the suite's own frames as they are,
    REP-103's ENU / FLU (``odom``, ``base_link``, ...) converted in place (auv_common.frames).
    FrameError (a ValueError) naming the frame id that names neither."""
    if m.header.frame_id == FRAME_WORLD and m.child_frame_id == FRAME_BODY:
        return m
    world, body = _conventions(m.header.frame_id, m.child_frame_id)
    if world != frames.NED or body != frames.NED:
        frames.odometry_to_ned(m, world, body)
    return m


def wrench_in_suite_frame(m: WrenchStamped) -> WrenchStamped:
    """``m`` in FRD: FLU converted in place; FrameError for a frame id that names neither."""
    if m.header.frame_id == FRAME_BODY:
        return m
    (body,) = _conventions(m.header.frame_id)
    if body != frames.NED:
        frames.wrench_to_frd(m, body)
    return m
