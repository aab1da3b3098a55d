"""Message conversions of ros_io that the nodes rely on: 6-DOF odometry and actuator states."""

from __future__ import annotations

import math

import pytest

from auv_common import ros_io

STATE = (1.0, -2.0, 3.0, 0.1, -0.2, 2.9, 1.5, 0.1, -0.05, 0.01, 0.02, -0.03)


def test_a_6dof_state_survives_its_odometry_to_rounding():
    m = ros_io.state6_msg(123, STATE)
    assert (m.header.frame_id, m.child_frame_id) == (ros_io.FRAME_WORLD, ros_io.FRAME_BODY)
    back = ros_io.state6_from_msg(m)
    assert max(abs(a - b) for a, b in zip(back, STATE)) < 1e-15
    o = m.pose.pose.orientation
    assert math.isclose(o.w ** 2 + o.x ** 2 + o.y ** 2 + o.z ** 2, 1.0, rel_tol=1e-15)
    vertical = ros_io.vertical_from_msg(m, six_dof=True)
    assert vertical == (back[0], back[2], back[4], back[6], back[8], back[10])


def test_the_paper_state_keeps_its_own_decoding():
    s = (1.0, 2.0, 0.3, 1.2, 0.1, -0.02)
    m = ros_io.state_msg(0, s)
    assert ros_io.vertical_from_msg(m, six_dof=False) == ros_io.state_from_msg(m)


def test_actuators_by_name_in_any_order():
    m = ros_io.actuators_msg(7, (0.1, -0.2, 120.0), rates=(0.5, -0.6))
    assert list(m.name) == ["rudder", "stern_plane", "propeller"]
    assert ros_io.actuators_from_msg(m) == (0.1, -0.2, 120.0)
    assert list(m.velocity[:2]) == [0.5, -0.6]
    m.name = ["propeller", "rudder", "stern_plane"]
    m.position, m.velocity = [0.0, 0.3, 0.4], [99.0, 0.0, 0.0]
    assert ros_io.actuators_from_msg(m) == (0.3, 0.4, 99.0)


@pytest.mark.parametrize("change, culprit", [
    (lambda m: setattr(m, "name", ["rudder", "propeller"]), "stern_plane"),
    (lambda m: setattr(m, "velocity", [0.0]), "velocity"),
    (lambda m: setattr(m, "position", []), "position"),
])
def test_a_bad_joint_state_names_the_culprit(change, culprit):
    m = ros_io.actuators_msg(0, (0.0, 0.0, 10.0))
    change(m)
    with pytest.raises(ValueError, match=culprit):
        ros_io.actuators_from_msg(m)


def test_a_mission_line_is_read_back_as_written():
    from auv_common import events

    text = events.line("los_guidance_node",
                       events.mission_taken(2, 2_010_000_000, 4, 56.41649, 3.2))
    assert events.parse_mission_taken(text) == events.MissionTaken(
        "los_guidance_node", 2, 2_010_000_000, 4, 56.416)
    assert events.parse_mission_taken("los_guidance_node: mission rejected (0 poses)") is None
    taken = events.parse_mission_taken(text)
    assert taken.describes(4, 56.41649) and not taken.describes(4, 56.4175)
    assert not taken.describes(5, 56.41649)


def test_a_mission_message_becomes_the_path_the_guidance_follows():
    """ros_io.mission_path: the waypoints of the message joined by arcs of the radius; a
    negative depth is refused as a params file's waypoints are, naming the parameter."""
    from auv_common.config import ConfigError
    from auv_common.paths import WaypointPath

    path = ros_io.mission_path(ros_io.mission_msg(0, [0.0, 20.0, 40.0], [5.0, 5.0, 9.0]), 10.0)
    want = WaypointPath([0.0, 20.0, 40.0], [5.0, 5.0, 9.0], 10.0)
    assert path.length == want.length and path.point(17.0) == want.point(17.0)
    with pytest.raises(ConfigError, match="path.waypoints.z"):
        ros_io.mission_path(ros_io.mission_msg(0, [0.0, 20.0], [5.0, -1.0]), 10.0)
