"""rclpy glue shared by every node: parameters from the schema, and the main() lifecycle."""

from __future__ import annotations

import faulthandler
import gc
import os
import signal
import sys
import time
from typing import Any, Callable, Iterable, Mapping, NoReturn

import rclpy
from rcl_interfaces.msg import ParameterDescriptor, SetParametersResult
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter

from auv_common import events, health, ros_io
from auv_common.config import (
    SCHEMA,
    TUNABLE,
    ConfigError,
    ParamSpec,
    read_only_reason,
    schema_names,
    validate,
    validate_changes,
)
from auv_common.exits import Exit
from auv_common.fastdds import detach_participant_listener, use_suite_profile


def declare_and_validate(node: Node, prefixes: Iterable[str],
                         schema: Mapping[str, ParamSpec] = SCHEMA,
                         tunable: bool = False) -> dict[str, Any]:
    """Declare the schema parameters under ``prefixes`` on ``node`` and validate their values.

    ``schema``: the core one, or a package's own with it (auv_live.params). Raises
    ConfigError naming the first missing or bad parameter. With ``tunable`` (a node that
    applies changes: :meth:`SuiteNode.tunable`) the names in config.TUNABLE are declared
    writable; every other one is read-only with the reason in its description.
    """
    names = schema_names(prefixes, schema)
    for name in names:
        spec = schema[name]
        writable = tunable and name in TUNABLE
        description = spec.description if writable else (
            f"{spec.description} ({read_only_reason(name, applied_here=False)})")
        node.declare_parameter(name, None, ParameterDescriptor(
            description=description, additional_constraints=f"allowed {spec.range_text()}",
            dynamic_typing=True, read_only=not writable))
    values = {}
    for name in names:
        value = node.get_parameter(name).value
        if value is not None:
            values[name] = value
    return validate(values, names, schema)


def declare_3d(node: Node) -> dict[str, Any]:
    """A 3-D mission's parameters (auv_common.params3d), declared read-only on ``node`` and
    validated: {} where the params file has no path3d.type (a 2-D run); ConfigError naming
    the first missing or bad one."""
    from auv_common.params3d import SCHEMA3, validate3

    for name, spec in SCHEMA3.items():
        node.declare_parameter(name, None, ParameterDescriptor(
            description=f"{spec.description} (read-only: a 3-D mission's parameters are "
                        "fixed for the run)", additional_constraints=f"allowed "
                        f"{spec.range_text()}", dynamic_typing=True, read_only=True))
    values = {name: node.get_parameter(name).value for name in SCHEMA3}
    values = {k: v for k, v in values.items() if v is not None}
    if "path3d.type" not in values:
        return {}
    return validate3(values, f"node {node.get_name()}")


class SuiteNode(Node):
    """A node that can ask its main loop to stop with an exit code, and say what happened
    on /suite/events (``events`` False: a node that publishes nothing, e.g. the recorder).

    :meth:`start_diagnostics` publishes the node's :meth:`diagnose` on /diagnostics every
    ``diagnostics.period`` wall seconds; :meth:`tunable` takes parameter changes at runtime.
    """

    def __init__(self, name: str, events: bool = True) -> None:
        super().__init__(name)
        self.finished = False
        self.exit_code = Exit.OK
        self.last_activity = time.monotonic()  # nodes that drain on exit update it
        self.rejected_count = health.PeriodCounter()  # inputs or outputs rejected (reject)
        self.pub_events = (self.create_publisher(ros_io.String, ros_io.TOPIC_EVENTS,
                                                 ros_io.QOS_PUBLISH) if events else None)
        self.pub_diagnostics = None
        self.cfg: dict[str, Any] = {}  # tunable: the validated parameters, changes applied
        self.pending: dict[str, Any] = {}  # accepted changes the next step applies

    @property
    def rejected(self) -> int:
        """Inputs or outputs rejected so far."""
        return self.rejected_count.total

    def finish(self, code: Exit = Exit.OK) -> None:
        self.finished = True
        self.exit_code = code

    def event(self, text: str) -> None:
        """One line on /suite/events from this node: ``<node name>: <text>``."""
        if self.pub_events is not None:
            self.pub_events.publish(ros_io.String(data=events.line(self.get_name(), text)))

    def reject(self, text: str) -> None:
        """A rejected input or output: counted, on /suite/events, in the log (rate-limited)."""
        self.rejected_count.add()
        self.event(text)
        self.get_logger().warning(text, throttle_duration_sec=1.0)

    # -- /diagnostics ----------------------------------------------------------
    def start_diagnostics(self, cfg: Mapping[str, Any]) -> None:
        """Publish :meth:`diagnose` on /diagnostics now and every diagnostics.period (wall)."""
        self.limits = {what: health.thresholds(cfg, what) for what in health.MEASURES}
        self.pub_diagnostics = self.create_publisher(ros_io.DiagnosticArray,
                                                     ros_io.TOPIC_DIAGNOSTICS,
                                                     ros_io.QOS_PUBLISH)
        self.create_timer(cfg["diagnostics.period"], self.publish_diagnostics,
                          clock=Clock(clock_type=ClockType.STEADY_TIME))
        self.publish_diagnostics()

    def publish_diagnostics(self) -> None:
        report = health.Health()
        report.measure("rejected_in_period", float(self.rejected_count.take()),
                       self.limits["rejected"], "{v:.0f} inputs rejected (see /suite/events)")
        report.add(rejected=self.rejected)
        self.diagnose(report, time.monotonic())
        self.pub_diagnostics.publish(ros_io.diagnostics_msg(
            self.get_clock().now().nanoseconds, self.get_name(), report.level, report.message,
            report.values))

    def diagnose(self, report: health.Health, now: float) -> None:
        """Add this node's checks and values to ``report`` (``now``: time.monotonic())."""

    # -- parameters at runtime -------------------------------------------------
    def tunable(self, cfg: dict[str, Any]) -> None:
        """Take SetParameters on the declared TUNABLE parameters: validated against ``cfg``
        as at start (a bad value is refused with the start-up check's reason), kept in
        :attr:`pending` until the node's next step calls :meth:`take_changes` (its parameters
        declared with ``tunable``). An attempt on a read-only one is refused by rclpy; this
        node says why on /suite/events."""
        self.cfg = dict(cfg)
        self.add_pre_set_parameters_callback(self._on_pre_set)
        self.add_on_set_parameters_callback(self._on_set)

    def _on_pre_set(self, params: list[Parameter]) -> list[Parameter]:
        for p in params:
            if p.name in self.cfg and p.name not in TUNABLE:
                self.event(f"parameter set refused: {read_only_reason(p.name)}")
        return params

    def _on_set(self, params: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p.value for p in params}  # rclpy let through writable ones only
        try:
            checked = validate_changes({**self.cfg, **self.pending}, changes)
        except ConfigError as exc:
            self.event(f"parameter set refused: {exc}")
            return SetParametersResult(successful=False, reason=str(exc))
        self.pending.update({n: checked[n] for n in changes})
        return SetParametersResult(successful=True)

    def take_changes(self, t_ns: int) -> dict[str, Any] | None:
        """The config with the accepted changes applied from the step stamped ``t_ns`` (each
        a line on /suite/events), or None when there are none."""
        if not self.pending:
            return None
        for name, value in self.pending.items():
            self.event(events.parameter_change(t_ns, name, value, self.cfg[name]))
            self.get_logger().info(f"{name} = {value!r} (was {self.cfg[name]!r}) from the "
                                   f"step stamped {t_ns} ns")
        self.cfg.update(self.pending)
        self.pending = {}
        return self.cfg


# s of DDS teardown to a forced exit: a backstop for a stall (docs/reliability.md #9, #22). Under
# the suite's own load (3 pytest-xdist workers on 2 cores) 209 teardowns took median 0.06 s, at
# most 0.77 s; 0.6 s ended sound exits with code 1. Below run_nodes.sh's 3 s before a SIGKILL, so
# a stall still prints its stacks.
TEARDOWN_WATCHDOG = 2.5
SPIN_TIMEOUT = 0.05  # s: a signal is seen within this (its handler runs between spins)
WATCHDOG_ENV = "AUV_TEARDOWN_WATCHDOG"  # seconds, 0: off (to attach a debugger to a stall)
EXECUTOR_ENV = "AUV_EXECUTOR"
DEFAULT_EXECUTOR = "events"  # docs/benchmarks.md: 1.4-2.0x the lockstep rate of "single"


def make_executor(kind: str) -> Any:
    """The executor every suite node spins: ``events`` (rclpy.experimental.EventsExecutor,
    in Jazzy's rclpy) or ``single`` (SingleThreadedExecutor, the conservative fallback)."""
    if kind == "single":
        return SingleThreadedExecutor()
    if kind == "events":
        from rclpy.experimental import EventsExecutor

        return EventsExecutor()
    raise ConfigError(f"{EXECUTOR_ENV}={kind!r}: expected 'single' or 'events'")


def _stop_on_signals() -> list[bool]:
    """SIGINT / SIGTERM set the returned flag; the main loop sees it within one spin."""
    stop = [False]

    def handler(signum: int, frame: object) -> None:
        stop[0] = True

    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, handler)
    return stop


def end_process(code: int) -> NoReturn:
    """Leave at once with ``code``: for a process whose node is torn down, its files closed
    and rclpy's logging finalized. Skips interpreter finalization (module teardown: 0.13 s of
    CPU per exit here, three times that in wall time with both cores busy)."""
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)


def run_node(factory: Callable[[], SuiteNode], args: list[str] | None = None,
             drain: float = 0.0) -> int:
    """Init rclpy, build the node, spin until it finishes or a signal arrives; exit code.

    SIGINT / SIGTERM never shut rclpy down under a running callback: they set a flag, the
    loop ends at its next turn (<= SPIN_TIMEOUT) and the node is torn down from the main
    thread; the process then ends via :func:`end_process` with the node's exit code. Returns
    Exit.BAD_CONFIG only when the configuration is bad, before any node exists.
    ``drain`` > 0 (the recorder): after a signal keep taking messages until none came for
    0.1 s, for at most ``drain`` s, so what was in flight when the signal came is kept.
    """
    args = args if args is not None else sys.argv
    profile = use_suite_profile(os.environ)
    rclpy.init(args=args, signal_handler_options=rclpy.SignalHandlerOptions.NO)
    stop = _stop_on_signals()
    node = None
    kind = os.environ.get(EXECUTOR_ENV, DEFAULT_EXECUTOR)
    try:
        executor = make_executor(kind)
        node = factory()
    except ConfigError as exc:
        name = os.path.basename(sys.argv[0]) or "auv"
        rclpy.logging.get_logger(name).fatal(f"bad configuration: {exc}")
        rclpy.try_shutdown()
        return Exit.BAD_CONFIG
    executor.add_node(node)
    faulthandler.register(signal.SIGUSR1, all_threads=True)  # a hung node shows its stacks
    node.get_logger().debug(profile)
    node.get_logger().info(f"ready ({kind} executor)")
    try:
        while rclpy.ok() and not node.finished and not stop[0]:
            executor.spin_once(timeout_sec=SPIN_TIMEOUT)
        if stop[0] and drain > 0.0:
            deadline = time.monotonic() + drain
            while (rclpy.ok() and time.monotonic() < deadline
                   and time.monotonic() - node.last_activity < 0.1):
                executor.spin_once(timeout_sec=0.02)
    except ExternalShutdownException:
        pass  # another part of this process shut the context down: a stop, not a crash
    finally:
        code = node.exit_code
        close = getattr(node, "close", None)
        if close is not None:
            close()
        # DDS teardown is left; should it stall, the watchdog below prints the stacks.
        _arm_teardown_watchdog()
        # The executor lets go of the node (its DDS callbacks included) and is gone before the
        # node's entities are destroyed; then the node, its context and the participant.
        executor.remove_node(node)
        executor.shutdown()
        executor = close = None
        gc.collect()
        close_node(node)
        node = None
        faulthandler.cancel_dump_traceback_later()
    end_process(code)


def _arm_teardown_watchdog() -> None:
    """Should DDS teardown stall (the GIL is held there, so no Python thread could act), a
    C thread prints every thread's stack and exits 1."""
    watchdog = float(os.environ.get(WATCHDOG_ENV, TEARDOWN_WATCHDOG))
    if watchdog > 0:
        faulthandler.dump_traceback_later(watchdog, exit=True)


def close_node(node: Node) -> str:
    """Destroy ``node`` (off any executor) and its context, and with it the DDS participant;
    what the listener detach gave (``"detached"``, ``"skipped: ..."``, ``"timed out ..."``).

    Every process that made its own rclpy node ends through this (the nodes through
    :func:`run_node`, under its teardown watchdog; test and bench helpers call it themselves):
    a participant left to interpreter exit meets the Fast DDS teardown livelock when a peer
    leaves at the same time (docs/reliability.md #9, #32).
    """
    detached = detach_participant_listener(node)
    if detached != "detached":
        log = node.get_logger()
        (log.debug if detached.startswith("skipped") else log.warning)(
            f"participant listener: {detached}")
    context = node.context
    node.destroy_node()
    rclpy.try_shutdown(context=context)
    context.destroy()
    return detached
