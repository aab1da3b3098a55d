"""sim_node: the true plant over DDS. Publishes /clock and /auv/state, applies /cmd/wrench.

plant.model remus100 (docs/remus100.md): /auv/state is the measured 6-DOF state, the true one
goes to /auv/state_true, the DVL's water track to /auv/water_velocity and the actuators' to
/auv/actuators; the sim applies /cmd/actuators
(a wrench is what the controller's law asked, not a command this vehicle takes).

lockstep: publish state k, wait for the wrench (actuator command) stamped k, integrate to k+1.
realtime: a wall timer advances the plant at ``sim.real_time_factor`` holding the last wrench.
The run ends at ``scenario.duration`` (status "done") or on an envelope breach. A mission
(a path with an end: waypoints, from the params file or /mission/path) ends when
/guidance/progress says the virtual target reached its end: in lockstep the sim advances from
step k only once it has both the wrench and the progress stamped k (where the path is a
mission, or a guidance publishes progress), so the last step does not depend on DDS timing
(status "done: mission complete at waypoint N ...").

A params file with path3d.* (a 3-D mission, docs/guidance3d.md): the vehicle starts at
path3d.initial.y and .psi as well, and the mission's end is the 3-D path's.
"""

from __future__ import annotations

import math
import os
import time

from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from std_msgs.msg import String

from auv_common import events, health, ros_io
from auv_common.config import ConfigError
from auv_common.exits import Exit
from auv_common.fastdds import discovery_environment
from auv_common.params3d import path3_from_config
from auv_common.paths import last_waypoint, path_end, path_from_config
from auv_common.paths3d import path3_params
from auv_common.ros_runtime import SuiteNode, declare_3d, declare_and_validate, run_node
from auv_sim_node.pacing import WallPacer
from auv_sim_node.plant import plant_from_config
from auv_sim_node.remus_sim import remus_plant_from_config

PARAMS = ("scenario", "sim", "plant", "disturbance", "initial", "path", "remus", "current",
          "noise", "controller.tau_u_max", "controller.tau_q_max", "diagnostics")
PLANTS = {"paper": plant_from_config, "remus100": remus_plant_from_config}  # by plant.model
MATCH_SETTLE = 0.5  # s wall between "subscribers matched" and the first state
FIRST_RESEND = 0.1  # s wall: the first state is re-sent this often until it is answered
STATUS_ACK_WAIT = 0.3  # s wall at most, for the acknowledgement of the last messages on exit
WAIT_REPORT = 3.0  # s wall waiting for subscribers before the sim says how many it has


class SimNode(SuiteNode):
    def __init__(self) -> None:
        super().__init__(events.SIM)  # the name its /suite/events lines are parsed by
        cfg = declare_and_validate(self, PARAMS)
        cfg3 = declare_3d(self)  # a 3-D mission (path3d.*): its path and initial y, psi
        self.model = cfg["plant.model"]
        self.actuated = self.model != "paper"  # the vehicle takes actuator commands
        if cfg3 and not self.actuated:
            raise ConfigError(f"parameter 'plant.model' = {self.model!r}: a 3-D mission "
                              "(path3d.*) needs 'remus100'", "plant.model")
        cfg.update(cfg3)
        self.plant = PLANTS[self.model](cfg)
        path = path_from_config(cfg)  # a bad waypoint list stops the node here (exit 2)
        self.s_end = path_end(path)
        if cfg3:
            path = path3_from_config(cfg)
            self.s_end = path3_params(path).s_end
        self.mission = math.isfinite(self.s_end)
        self.pending: tuple[float, ...] | None = None  # lockstep mission: command k, held
        self.target_s: float | None = None  # s of the virtual target stamped k
        # (s_end, last waypoint) of target_s: the file's path until a progress message says
        self.target_end: tuple[float, int] = (self.s_end, last_waypoint(path))
        self.mode = cfg["sim.mode"]
        self.dt_ns = int(round(cfg["sim.dt"] * 1e9))
        self.n_steps = int(round(cfg["scenario.duration"] / cfg["sim.dt"]))
        self.wait_subscribers = cfg["sim.wait_subscribers"]
        self.wrench_timeout = cfg["sim.wrench_timeout"]
        self.abort_on_timeout = cfg["sim.on_wrench_timeout"] == "abort"
        self.max_depth = cfg["sim.max_depth"]
        self.max_pitch = cfg["sim.max_pitch"]
        self.pub_clock = self.create_publisher(ros_io.Clock, ros_io.TOPIC_CLOCK,
                                               ros_io.QOS_PUBLISH)
        self.clock_out = ros_io.clock_msg(0)  # filled in place each step
        self.pub_state = self.create_publisher(ros_io.Odometry, ros_io.TOPIC_STATE,
                                               ros_io.QOS_PUBLISH)
        self.pub_status = self.create_publisher(String, ros_io.TOPIC_STATUS, ros_io.QOS_LATCHED)
        sub_wrench = self.create_subscription(ros_io.WrenchStamped, ros_io.TOPIC_WRENCH,
                                              self.on_wrench, ros_io.QOS_RELIABLE)
        sub_actuators = self.create_subscription(ros_io.JointState, ros_io.TOPIC_ACTUATOR_CMD,
                                                 self.on_actuators, ros_io.QOS_RELIABLE)
        # the other kind's command topic: read until a command of this vehicle's kind comes
        # (a REMUS 100 controller publishes both: its wrench would cost a take every step)
        self.sub_other = sub_actuators if not self.actuated else sub_wrench
        if self.actuated:
            self.state_out = ros_io.state6_msg(0, (0.0,) * 12)
            self.state_true_out = ros_io.state6_msg(0, (0.0,) * 12)
            self.actuators_out = ros_io.actuators_msg(0, (0.0,) * 3)
            self.water_out = ros_io.water_msg(0, (0.0,) * 3)
            self.pub_water = self.create_publisher(ros_io.TwistStamped, ros_io.TOPIC_WATER,
                                                   ros_io.QOS_PUBLISH)
            self.pub_state_true = self.create_publisher(ros_io.Odometry, ros_io.TOPIC_STATE_TRUE,
                                                        ros_io.QOS_PUBLISH)
            self.pub_actuators = self.create_publisher(ros_io.JointState, ros_io.TOPIC_ACTUATORS,
                                                       ros_io.QOS_PUBLISH)
            self.command_topic, self.other_topic = ros_io.TOPIC_ACTUATOR_CMD, ros_io.TOPIC_WRENCH
            self.command_name, self.commands_name = "actuator command", "actuator commands"
        else:
            self.state_out = ros_io.state_msg(0, (0.0,) * 6)
            self.command_topic, self.other_topic = ros_io.TOPIC_WRENCH, ros_io.TOPIC_ACTUATOR_CMD
            self.command_name, self.commands_name = "wrench", "wrenches"
        self.other_seen = False  # a message on the command topic of the other kind of vehicle
        self.command_seen = False  # a command of this vehicle's kind
        self.mismatch_said = False
        self.sub_progress = self.create_subscription(
            ros_io.Vector3Stamped, ros_io.TOPIC_PROGRESS, self.on_progress, ros_io.QOS_RELIABLE)
        self.started = False
        self.started_wall = 0.0  # time.monotonic() of the first state
        self.matched_at: float | None = None
        # the held command (realtime; a non-finite one): the paper's wrench (N, N m) at zero,
        # a REMUS 100's actuators (rad, rad, rad/s) where they are
        self.held: tuple[float, ...] = tuple(self.plant.act) if self.actuated else (0.0, 0.0)
        self.wait_since = time.monotonic()
        self.warned = False
        self.answered = False  # lockstep: the loop has answered a state once
        self.resends = 0  # of the first state, before its wrench came
        self.sent_t_ns, self.step_since = -1, time.monotonic()  # the step's first publish
        steady = Clock(clock_type=ClockType.STEADY_TIME)
        if self.mode == "lockstep":
            self.create_timer(0.02, self.on_watchdog, clock=steady)
        else:
            self.pacer = WallPacer(cfg["sim.dt"], cfg["sim.real_time_factor"])
            self.create_timer(self.pacer.period, self.on_tick, clock=steady)
        self.meter = health.StepMeter(time.monotonic())
        self.wrench_waits = 0  # waits for a command the sim warned about
        self.longest_wait = health.PeakMeter()  # s wall, a step's wait for its answer
        self.wait_since_start = time.monotonic()
        self.discovery_said = False
        self.start_diagnostics(cfg)
        self.status(ros_io.STATUS_RUNNING)
        self.get_logger().info(
            f"{self.mode}: {self.n_steps} steps of {cfg['sim.dt']} s; "
            f"waiting for {self.wait_subscribers} state subscribers")

    # -- helpers -------------------------------------------------------------
    def ready(self) -> bool:
        """True once /auv/state has its subscribers and discovery had time to settle."""
        if not self.started:
            if self.matched_at is None:
                have = self.pub_state.get_subscription_count()
                if have >= self.wait_subscribers:
                    self.matched_at = time.monotonic()
                elif (not self.discovery_said
                      and time.monotonic() - self.wait_since_start > WAIT_REPORT):
                    self.discovery_said = True
                    text = (f"after {WAIT_REPORT:.0f} s {ros_io.TOPIC_STATE} has {have} of "
                            f"{self.wait_subscribers} subscribers (sim.wait_subscribers): "
                            "nodes still starting, or not discovered; discovery depends on "
                            f"{discovery_environment(os.environ)}")
                    self.get_logger().warning(text)
                    self.event(text)
            elif time.monotonic() - self.matched_at >= MATCH_SETTLE:
                self.started = True  # discovery is asymmetric: the readers have matched us too
                self.started_wall = time.monotonic()
                if self.mode == "realtime":
                    self.pacer.begin(self.started_wall)  # step 0 is due now
                self.get_logger().info("subscribers matched; starting")
        return self.started

    def status(self, text: str) -> None:
        self.pub_status.publish(String(data=text))

    def t_ns(self) -> int:
        """Stamp of the plant's current state (its step counter k times dt)."""
        return self.plant.k * self.dt_ns

    def publish_state(self) -> None:
        t_ns = self.t_ns()
        if t_ns != self.sent_t_ns:  # a new step (not a re-publish): its wait starts here
            self.sent_t_ns, self.step_since = t_ns, time.monotonic()
        if self.actuated:  # what the guidance waits for first; the rest while it computes
            self.pub_clock.publish(ros_io.fill_clock(self.clock_out, t_ns))
            self.pub_water.publish(ros_io.fill_water(self.water_out, t_ns, self.plant.water()))
            self.pub_state.publish(ros_io.fill_state6(self.state_out, t_ns,
                                                      self.plant.measured()))
            self.pub_actuators.publish(ros_io.fill_actuators(self.actuators_out, t_ns,
                                                             self.plant.act, self.plant.rates))
            self.pub_state_true.publish(ros_io.fill_state6(self.state_true_out, t_ns,
                                                           self.plant.state))
        else:
            self.pub_clock.publish(ros_io.fill_clock(self.clock_out, t_ns))
            self.pub_state.publish(ros_io.fill_state(self.state_out, t_ns, self.plant.state))
        self.wait_since = time.monotonic()

    def envelope_breach(self) -> str | None:
        _, z, theta, *_ = self.plant.vertical()
        if not self.plant.finite():
            return "state is not finite"
        if z < 0.0:
            return f"surface breached (depth {z:.3f} m < 0)"
        if z > self.max_depth:
            return f"depth {z:.3f} m beyond sim.max_depth {self.max_depth} m"
        if abs(theta) > self.max_pitch:
            return f"|pitch| {abs(theta):.3f} rad beyond sim.max_pitch {self.max_pitch} rad"
        return None

    def advance(self, command: tuple[float, ...]) -> None:
        """Integrate one period with ``command`` (the paper's (tau_u, tau_q), a REMUS 100's
        actuators); end the run at the duration or on an envelope breach."""
        if not self.answered and self.mode == "lockstep":
            self.answered = True
            if self.resends:
                self.get_logger().info(
                    f"first step answered after {time.monotonic() - self.step_since:.2f} s and "
                    f"{self.resends} re-sends of its state (the loop was still matching)")
        self.meter.step(time.monotonic())
        if self.actuated:
            self.plant.step(command)
        else:
            self.plant.step(*command)
        breach = self.envelope_breach()
        if breach is not None:
            self.get_logger().error(f"run aborted at t = {self.t_ns() * 1e-9:.2f} s: {breach}")
            self.status(f"envelope: {breach}")
            self.publish_state()
            self.finish(Exit.ENVELOPE)
        elif self.plant.k >= self.n_steps:
            self.publish_state()
            t, wall = self.t_ns() * 1e-9, time.monotonic() - self.started_wall
            late = (f"; {self.pacer.caught_up} late steps caught up, "
                    f"{self.pacer.lag(time.monotonic()):.3f} s behind the wall clock"
                    if self.mode == "realtime" else "")
            self.get_logger().info(f"scenario done at t = {t:.2f} s in {wall:.2f} s wall "
                                   f"({t / wall:.2f}x real time; "
                                   f"{self.rejected} {self.commands_name} rejected{late})")
            self.status(ros_io.STATUS_DONE)
            self.finish(Exit.OK)

    def complete(self, s: float) -> None:
        """The virtual target reached the end of the mission: end the run (exit 0)."""
        x, z = self.plant.vertical()[:2]
        t, wall = self.t_ns() * 1e-9, time.monotonic() - self.started_wall
        s_end, last = self.target_end
        text = (f"mission complete at waypoint {last} at t = {t:.2f} s "
                f"(s = {s:.3f} of {s_end:.3f}; vehicle at x = {x:.2f} m, z = {z:.2f} m)")
        self.get_logger().info(f"{text}, {wall:.2f} s wall; {self.rejected} "
                               f"{self.commands_name} rejected")
        self.status(f"{ros_io.STATUS_DONE}: {text}")
        self.finish(Exit.OK)

    def waits_for_progress(self) -> bool:
        """Lockstep: whether step k waits for /guidance/progress stamped k (a mission, or a
        guidance that publishes it: a mission may come on /mission/path)."""
        return self.mission or self.sub_progress.get_publisher_count() > 0

    def try_advance(self) -> None:
        """Lockstep: step once the wrench and (waits_for_progress) the progress of step k
        are in."""
        if self.pending is None:
            return
        if self.target_s is None:
            if self.waits_for_progress():
                return
            self.target_s = -math.inf
        tau, s = self.pending, self.target_s
        self.pending = self.target_s = None
        if s >= self.target_end[0]:
            self.complete(s)
            return
        self.advance(tau)
        if not self.finished:
            self.publish_state()

    def close(self) -> None:
        """Let the final status and the last states be acknowledged before the writers go.

        With the suite's 50 ms writer heartbeat (auv_common/fastdds.py) that takes about 50 ms;
        the wait is capped at STATUS_ACK_WAIT in all (a reader that died is not waited for
        longer), and the recorder also ends the run when this node's writers disappear.
        """
        if not self.context.ok():
            return
        self.publish_diagnostics()  # the run's last word on /diagnostics
        deadline = time.monotonic() + STATUS_ACK_WAIT
        for pub in (self.pub_status, self.pub_state, self.pub_clock, self.pub_events,
                    self.pub_diagnostics):
            left = deadline - time.monotonic()
            if left <= 0.0 or not pub.wait_for_all_acked(Duration(nanoseconds=int(left * 1e9))):
                break

    def say_mismatch(self) -> None:
        """Where only the other kind of command came, name both topics (once)."""
        if self.other_seen and not self.command_seen and not self.mismatch_said:
            self.mismatch_said = True
            takes = "actuator commands" if self.actuated else "wrenches"
            text = (f"plant.model {self.model} takes {takes} on {self.command_topic}, but only "
                    f"{self.other_topic} came: is the controller run for another plant.model?")
            self.get_logger().error(text)
            self.event(text)

    # -- callbacks -----------------------------------------------------------
    def on_watchdog(self) -> None:
        if self.finished:
            return
        if self.command_seen and self.sub_other is not None:  # no mismatch to say any more
            self.destroy_subscription(self.sub_other)
            self.sub_other = None
        if not self.started:
            if self.ready():
                self.publish_state()
            return
        now = time.monotonic()
        waited = now - self.step_since
        if waited > self.wrench_timeout:
            if self.abort_on_timeout:
                self.say_mismatch()
                text = (f"no {self.command_name} for t = {self.t_ns() * 1e-9:.2f} s within "
                        f"sim.wrench_timeout = {self.wrench_timeout} s")
                self.get_logger().error(f"run aborted: {text}")
                self.event(text)
                self.status(f"aborted: {text}")
                self.finish(Exit.WRENCH_TIMEOUT)
                return
            if not self.warned:
                self.get_logger().warning(
                    f"no {self.command_name} for t = {self.t_ns() * 1e-9:.2f} s after "
                    f"{waited:.1f} s (wall); re-publishing the state and waiting")
                self.event(f"wrench timeout at t_ns={self.t_ns()}")
                self.warned = True
                self.wrench_waits += 1
                self.say_mismatch()
        # Until the loop has answered once, a writer or reader that matched after the first
        # state lost it (discovery is asymmetric, and slow on a loaded machine): re-send it
        # soon. Later a re-send follows a timeout only; guidance and controller answer a
        # repeated stamp with the answer they gave.
        if now - self.wait_since > (self.wrench_timeout if self.answered else FIRST_RESEND):
            self.resends += not self.answered
            self.publish_state()

    def on_wrench(self, msg: ros_io.WrenchStamped) -> None:
        if self.actuated:  # the law's ask, published beside the actuator command
            self.other_seen = True
            return
        try:
            tau = ros_io.wrench_from_msg(ros_io.wrench_in_suite_frame(msg))
        except ValueError as exc:  # a frame it cannot place: never applied
            self.reject(f"{ros_io.TOPIC_WRENCH} at t_ns={ros_io.stamp_ns(msg.header.stamp)}: "
                        f"{exc}: held at zero")
            tau = (0.0, 0.0)
        if not ros_io.all_finite(tau):
            self.reject(f"non-finite wrench at t_ns={ros_io.stamp_ns(msg.header.stamp)}: "
                        "held at zero")
            tau = (0.0, 0.0)
        self.on_command(ros_io.stamp_ns(msg.header.stamp), tau)

    def on_actuators(self, msg: ros_io.JointState) -> None:
        if not self.actuated:
            self.other_seen = True
            return
        t_ns = ros_io.stamp_ns(msg.header.stamp)
        try:
            cmd = ros_io.actuators_from_msg(msg)
        except ValueError as exc:
            self.reject(f"{ros_io.TOPIC_ACTUATOR_CMD} at t_ns={t_ns}: {exc}; command held")
            cmd = self.held
        if not ros_io.all_finite(cmd):
            self.reject(f"non-finite actuator command at t_ns={t_ns}: the last finite one held")
            cmd = self.held
        self.on_command(t_ns, cmd)

    def on_command(self, t_ns: int, command: tuple[float, ...]) -> None:
        """A finite command (the paper's wrench, a REMUS 100's actuators) stamped t_ns."""
        self.command_seen = True
        if self.finished:
            return
        if self.actuated:
            self.held = command  # a non-finite command later holds this one
        if self.mode == "realtime":
            self.held = command
            return
        if t_ns != self.t_ns() or not self.started:
            return  # an answer to an older state (e.g. a re-published one): ignore
        self.longest_wait.add(time.monotonic() - self.step_since)
        if self.warned:
            waited = time.monotonic() - self.step_since
            self.get_logger().info(f"{self.command_name} received again after {waited:.2f} s; "
                                   "resuming")
            # the sim's own account of the stall: a recorder's receipt times can be late
            self.pub_events.publish(String(data=events.wrench_wait(self.t_ns(), waited)))
            self.warned = False
        self.pending = command
        self.try_advance()

    def on_progress(self, msg: ros_io.Vector3Stamped) -> None:
        if self.finished:
            return
        s, s_end, last = ros_io.progress_from_msg(msg)
        if self.mode == "realtime":
            if s >= s_end and self.target_s is None:
                self.target_s, self.target_end = s, (s_end, last)  # on_tick ends the run
            return
        if ros_io.stamp_ns(msg.header.stamp) == self.t_ns() and self.started:
            self.target_s, self.target_end = s, (s_end, last)
            self.try_advance()

    def diagnose(self, report: health.Health, now: float) -> None:
        _, rate = self.meter.take(now)
        report.add(mode=self.mode, step=self.plant.k, of=self.n_steps,
                   t=self.t_ns() * 1e-9, step_rate=rate, wrench_waits=self.wrench_waits)
        if not self.started:
            have = self.pub_state.get_subscription_count()
            late = have < self.wait_subscribers and now - self.wait_since_start > WAIT_REPORT
            report.check(health.WARN if late else health.OK,
                         f"waiting for state subscribers: {have} of {self.wait_subscribers}")
            return
        waiting = now - self.step_since if self.mode == "lockstep" and not self.finished else 0.0
        report.measure("longest_wait_s", max(self.longest_wait.take(), waiting),
                       self.limits["wrench_wait"], "waited {v:.2f} s for the controller")
        x, z, theta = self.plant.vertical()[:3]
        report.add(depth=z, pitch=theta, depth_margin=self.max_depth - z,
                   pitch_margin=self.max_pitch - abs(theta))
        used = max(z / self.max_depth, abs(theta) / self.max_pitch)
        report.measure("envelope_used", used, self.limits["envelope"],
                       "{v:.0%} of the envelope (sim.max_depth, sim.max_pitch) used")

    def on_tick(self) -> None:
        """Realtime: take the steps the wall clock says are due (a late tick catches up)."""
        if self.finished or not self.ready():
            return
        for _ in range(self.pacer.due(time.monotonic())):
            if self.finished:
                return
            if self.target_s is not None:  # realtime mission: the target reached the end
                self.complete(self.target_s)
                return
            self.publish_state()
            self.advance(self.held)


def main(args: list[str] | None = None) -> int:
    return run_node(SimNode, args)
