"""Which convention a frame id names, and conversion to the suite's NED / FRD. ROS-free.

The suite works in NED (world: x north, y east, z down) and FRD (body: x forward, y right,
z down), the frame of the paper and of marine vehicles. A ROS stack that follows the
conventions works in ENU / FLU instead: REP-103 (Standard Units of Measure and Coordinate
Conventions) makes the world ENU and a body FLU, and names the frames that keep another
convention by a suffix ("_ned"); REP-105 (Coordinate Frames for Mobile Platforms) names the
frames of a mobile platform, ``map``, ``odom``, ``earth`` and ``base_link``. A bag carries
no convention but its frame ids, so this module reads them:

- ``*_ned``, ``*_frd`` and exactly ``ned`` / ``frd``: NED / FRD (the suite's own frames,
  ``world_ned`` and ``base_link_frd``; PX4 and MAVROS use ``odom_ned``, ``base_link_frd``);
- the REP-105 names ``map``, ``odom``, ``earth``, ``base_link``, and ``world``,
  ``base_footprint``, ``*_enu``, ``*_flu``, exactly ``enu`` / ``flu``: ENU / FLU;
- anything else, the empty frame id included, is not placed: the caller has to be told the
  convention (:class:`FrameError`).

A tf prefix is ignored (``auv1/base_link`` is ``base_link``, ``/odom`` is ``odom``).

A convention here is the pair: ``"ned"`` is NED for a world frame and FRD for a body frame,
``"enu"`` is ENU / FLU. Conversions to NED / FRD (each its own inverse up to the
quaternion's sign):

- world positions and vectors, ENU -> NED: (x, y, z) -> (y, x, -z);
- body vectors (twist, wrench), FLU -> FRD: (x, y, z) -> (x, -y, -z);
- attitude (the rotation body -> world), both ends: q_ned_frd = q_P * q_enu_flu * q_D, with
  q_P the half turn about (1, 1, 0)/sqrt 2 (ENU <-> NED) and q_D the half turn about x
  (FLU <-> FRD); a converted quaternion is returned with w >= 0.

Quaternions are (x, y, z, w), the order of geometry_msgs/Quaternion.
"""

from __future__ import annotations

import math
from typing import Literal, MutableSequence, Sequence

Convention = Literal["ned", "enu"]
CONVENTIONS: tuple[Convention, ...] = ("ned", "enu")
NED: Convention = "ned"
ENU: Convention = "enu"

NED_SUFFIXES = ("_ned", "_frd")
ENU_SUFFIXES = ("_enu", "_flu")
NED_NAMES = frozenset({"ned", "frd"})
REP103_NAMES = frozenset({"map", "odom", "earth", "world", "base_link", "base_footprint",
                          "enu", "flu"})
PLACED = ("*_ned, *_frd: NED/FRD; map, odom, earth, world, base_link, base_footprint, "
          "*_enu, *_flu: ENU/FLU (REP-103/105)")

Vec3 = tuple[float, float, float]
Quat = tuple[float, float, float, float]  # (x, y, z, w)

_R2 = math.sqrt(0.5)
_Q_ENU_NED: Quat = (_R2, _R2, 0.0, 0.0)  # half turn about (1, 1, 0)/sqrt 2
_Q_FLU_FRD: Quat = (1.0, 0.0, 0.0, 0.0)  # half turn about x


class FrameError(ValueError):
    """A frame id whose convention cannot be told from its name."""

    def __init__(self, frame_id: str) -> None:
        self.frame_id = frame_id
        shown = repr(frame_id) if frame_id else "'' (empty)"
        super().__init__(f"frame id {shown} names no known convention ({PLACED})")


def convention_of(frame_id: str) -> Convention | None:
    """The convention a frame id names (the module's rules), None when it names none."""
    name = frame_id.rsplit("/", 1)[-1]
    if name in NED_NAMES or name.endswith(NED_SUFFIXES):
        return NED
    if name in REP103_NAMES or name.endswith(ENU_SUFFIXES):
        return ENU
    return None


def frame_convention(frame_id: str, stated: Convention | None = None) -> Convention:
    """``stated`` when given (the user's word overrides the name), else the convention the
    name gives; raises :class:`FrameError` for a name that gives none."""
    if stated is not None:
        if stated not in CONVENTIONS:
            raise ValueError(f"convention {stated!r}: allowed {', '.join(CONVENTIONS)}")
        return stated
    found = convention_of(frame_id)
    if found is None:
        raise FrameError(frame_id)
    return found


def position_to_ned(p: Sequence[float], world: Convention) -> Vec3:
    """A point or vector of a world frame in NED: ENU (x, y, z) -> (y, x, -z)."""
    if world == ENU:
        return (p[1], p[0], -p[2])
    return (p[0], p[1], p[2])


def body_vector_to_frd(v: Sequence[float], body: Convention) -> Vec3:
    """A vector of a body frame (velocity, rate, force, torque) in FRD: FLU (x, y, z) ->
    (x, -y, -z)."""
    if body == ENU:
        return (v[0], -v[1], -v[2])
    return (v[0], v[1], v[2])


def quaternion_multiply(a: Sequence[float], b: Sequence[float]) -> Quat:
    """The Hamilton product a * b of (x, y, z, w) quaternions (b's rotation first)."""
    ax, ay, az, aw = a
    bx, by, bz, bw = b
    return (aw * bx + ax * bw + ay * bz - az * by,
            aw * by - ax * bz + ay * bw + az * bx,
            aw * bz + ax * by - ay * bx + az * bw,
            aw * bw - ax * bx - ay * by - az * bz)


def quaternion_to_ned_frd(q: Sequence[float], world: Convention, body: Convention) -> Quat:
    """The attitude (body -> world rotation, (x, y, z, w)) of a body frame in ``body``'s
    convention relative to a world frame in ``world``'s, as FRD relative to NED. Unchanged
    when both are NED / FRD; a converted one has w >= 0 (q and -q are one rotation, and the
    suite's pitch-only decoding 2 atan2(y, w) needs the one with w >= 0)."""
    out: Quat = (q[0], q[1], q[2], q[3])
    if world == NED and body == NED:
        return out
    if body == ENU:
        out = quaternion_multiply(out, _Q_FLU_FRD)
    if world == ENU:
        out = quaternion_multiply(_Q_ENU_NED, out)
    return out if out[3] >= 0.0 else (-out[0], -out[1], -out[2], -out[3])


def _signed_permutation(convention: Convention, world: bool) -> tuple[tuple[int, ...],
                                                                        tuple[float, ...]]:
    """(source index, sign) per row of a 6-vector of two triples (x, y, z, rx, ry, rz) when
    converted to NED (``world``) or FRD."""
    if convention == NED:
        return (0, 1, 2, 3, 4, 5), (1.0,) * 6
    if world:
        return (1, 0, 2, 4, 3, 5), (1.0, 1.0, -1.0, 1.0, 1.0, -1.0)
    return (0, 1, 2, 3, 4, 5), (1.0, -1.0, -1.0, 1.0, -1.0, -1.0)


def covariance_to_ned(cov: Sequence[float], convention: Convention, world: bool) -> list[float]:
    """A 6x6 row-major covariance of (x, y, z, rotation about x, y, z) converted like its
    vectors: a pose's (``world``: the axes of the world frame) to NED, a twist's to FRD.
    C' = T C T^T for the signed permutation T of the conversion."""
    src, sign = _signed_permutation(convention, world)
    return [sign[i] * sign[j] * cov[6 * src[i] + src[j]] for i in range(6) for j in range(6)]


def _set3(target, values: Sequence[float]) -> None:
    target.x, target.y, target.z = values[0], values[1], values[2]


def _get3(source) -> Vec3:
    return (source.x, source.y, source.z)


def _converted_covariance(cov: MutableSequence[float], convention: Convention,
                          world: bool) -> MutableSequence[float]:
    """A converted copy of the same type (a decoded message's array may be read-only)."""
    if convention == NED:
        return cov
    out = cov.copy() if hasattr(cov, "copy") else list(cov)  # numpy (rclpy, rosbags), list
    out[:] = covariance_to_ned(list(cov), convention, world)
    return out


def odometry_to_ned(m, world: Convention, body: Convention) -> None:
    """Convert a nav_msgs/Odometry (rosbags or rclpy, duck-typed) in place: the pose
    (position, attitude, covariance) of ``header.frame_id`` in ``world``'s convention to NED /
    FRD, the twist (of ``child_frame_id``, in ``body``'s) to FRD. Frame ids are left as
    they are."""
    pose, twist = m.pose, m.twist
    p, o = pose.pose.position, pose.pose.orientation
    _set3(p, position_to_ned(_get3(p), world))
    o.x, o.y, o.z, o.w = quaternion_to_ned_frd((o.x, o.y, o.z, o.w), world, body)
    # the orientation rows of a pose covariance are rotations about the world's axes
    pose.covariance = _converted_covariance(pose.covariance, world, True)
    _set3(twist.twist.linear, body_vector_to_frd(_get3(twist.twist.linear), body))
    _set3(twist.twist.angular, body_vector_to_frd(_get3(twist.twist.angular), body))
    twist.covariance = _converted_covariance(twist.covariance, body, False)


def wrench_to_frd(m, body: Convention) -> None:
    """Convert a geometry_msgs/WrenchStamped (duck-typed) in ``body``'s convention to FRD in
    place (force and torque; the frame id is left as it is)."""
    w = m.wrench
    _set3(w.force, body_vector_to_frd(_get3(w.force), body))
    _set3(w.torque, body_vector_to_frd(_get3(w.torque), body))


def cdr_header_frame_ids(raw: bytes, n: int) -> tuple[str, ...] | None:
    """The first ``n`` strings after the header stamp of a little-endian CDR message (a
    stamped message's frame_id; Odometry's child_frame_id next), read without decoding the
    rest; None for another encapsulation or a message too short."""
    if len(raw) < 12 or raw[0] != 0 or raw[1] != 1:
        return None
    pos, out = 12, []  # 4-byte encapsulation header, then the stamp (int32 sec, uint32 nsec)
    for _ in range(n):
        pos += (-(pos - 4)) % 4  # CDR aligns from the end of the encapsulation header
        if pos + 4 > len(raw):
            return None
        size = int.from_bytes(raw[pos:pos + 4], "little")
        pos += 4
        if size < 1 or pos + size > len(raw):
            return None
        out.append(raw[pos:pos + size - 1].decode("utf-8", "replace"))  # less the NUL
        pos += size
    return tuple(out)
