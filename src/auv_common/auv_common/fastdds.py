"""Fast DDS specifics: the suite's writer profile, and a workaround for a teardown livelock.

The profile (``fastdds_profile.xml``): a 50 ms writer heartbeat instead of Fast DDS's 3 s, so
what a starved reader missed is repaired, and acknowledged, within ~50 ms (docs/reliability.md
#15); participants announce themselves every 0.5 s instead of 3 s, so one that missed a peer's
reply while it started finds it within 0.5 s (#37).

The livelock (docs/reliability.md #9):

rmw_fastrtps destroys a participant with ``DomainParticipant::set_listener(nullptr)``, whose
default timeout is infinite. In the PyPI wheels (manylinux_2_28: glibc 2.28, no
``pthread_cond_clockwait``) libstdc++ turns that infinite steady-clock deadline into an
overflowing system-clock ``timespec``; ``pthread_cond_timedwait`` then fails with EINVAL
without releasing the participant's listener mutex, and the predicate loop spins holding it.
When a discovery callback is in flight at that moment (a peer leaving at the same time), the
callback can never leave, and the process never exits.

:func:`detach_participant_listener` makes the same call first with a zero timeout, which
does release the mutex, and repeats it until no callback is in flight; the listener is then
detached, and rmw's own call returns at once. It reaches the participant through the rcl /
rmw C APIs with ctypes (which releases the GIL) and does nothing on any other RMW or library
version.
"""

from __future__ import annotations

import ctypes
import os
import time
from pathlib import Path
from typing import Mapping, MutableMapping

from rclpy.node import Node
from rclpy.utilities import get_rmw_implementation_identifier

RMW_ID = "rmw_fastrtps_cpp"
LIBS = {"rcl": "librcl.so", "rmw": "librmw_fastrtps_cpp.so", "fastdds": "libfastrtps.so.2.14"}
GET_PARTICIPANT = "_ZN16rmw_fastrtps_cpp22get_domain_participantEP10rmw_node_s"
# DomainParticipant::set_listener(DomainParticipantListener*, std::chrono::seconds)
SET_LISTENER = ("_ZN8eprosima7fastdds3dds17DomainParticipant12set_listenerEPNS1_25"
                "DomainParticipantListenerENSt6chrono8durationIlSt5ratioILl1ELl1EEEE")
RETCODE_OK = 0  # ReturnCode_t; set_listener gives RETCODE_ERROR (1) while a callback runs
PROFILE_ENV = "FASTRTPS_DEFAULT_PROFILES_FILE"
PROFILE = Path(__file__).with_name("fastdds_profile.xml")


def use_suite_profile(environ: MutableMapping[str, str]) -> str:
    """Point Fast DDS at the suite's profile unless the user chose one; what is in use.

    Call before the first participant exists (Fast DDS reads the variable then).
    """
    chosen = environ.get(PROFILE_ENV)
    if chosen == str(PROFILE):  # set by a parent (the run scripts' or the tests' runner)
        return f"{PROFILE_ENV}={PROFILE}"
    if chosen:
        return (f"{PROFILE_ENV}={chosen} (the user's; the suite's writer heartbeat and "
                "announcement period are not set)")
    environ[PROFILE_ENV] = str(PROFILE)
    return f"{PROFILE_ENV}={PROFILE}"


def _loaded(soname: str) -> ctypes.CDLL:
    """A library rclpy has already loaded (never loads a second copy)."""
    return ctypes.CDLL(soname, mode=os.RTLD_NOLOAD | os.RTLD_GLOBAL)


def detach_participant_listener(node: Node, timeout: float = 0.5) -> str:
    """Detach the Fast DDS participant listener of ``node``'s context; what was done.

    Call it after the node left its executor and right before destroying the context's last
    node; ``timeout`` [s] bounds the wait for a discovery callback in flight. Returns
    ``"detached"``, ``"timed out ..."``, or ``"skipped: <why>"``.
    """
    rmw = get_rmw_implementation_identifier()
    if rmw != RMW_ID:
        return f"skipped: RMW is {rmw}"
    try:
        rcl, rmw_lib, fastdds = (_loaded(LIBS[k]) for k in ("rcl", "rmw", "fastdds"))
        get_rmw_handle = rcl.rcl_node_get_rmw_handle
        get_participant = getattr(rmw_lib, GET_PARTICIPANT)
        set_listener = getattr(fastdds, SET_LISTENER)
    except (OSError, AttributeError) as exc:
        return f"skipped: {exc}"
    get_rmw_handle.restype, get_rmw_handle.argtypes = ctypes.c_void_p, [ctypes.c_void_p]
    get_participant.restype, get_participant.argtypes = ctypes.c_void_p, [ctypes.c_void_p]
    set_listener.restype = ctypes.c_uint32  # ReturnCode_t: one uint32, returned in a register
    set_listener.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int64]
    with node.handle:
        rcl_node = node.handle.pointer
    rmw_node = get_rmw_handle(rcl_node)
    participant = get_participant(rmw_node) if rmw_node else None
    if not participant:
        return "skipped: no participant"
    deadline = time.monotonic() + timeout
    while True:
        rc = set_listener(participant, None, 0)  # 0 s: check, release the mutex, return
        if rc == RETCODE_OK:
            return "detached"
        if time.monotonic() >= deadline:
            return f"timed out after {timeout:.3g} s (ReturnCode_t {rc})"
        time.sleep(0.001)  # the callback in flight takes the mutex to leave


# What in the environment decides which participants meet (ROS 2 Jazzy's variables, then
# Fast DDS's): printed where discovery seems not to happen.
DISCOVERY_VARIABLES = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE", "ROS_STATIC_PEERS",
                       "ROS_LOCALHOST_ONLY", "FASTDDS_BUILTIN_TRANSPORTS", PROFILE_ENV,
                       "ROS_DISCOVERY_SERVER")


def discovery_environment(environ: Mapping[str, str]) -> str:
    """The discovery settings of ``environ`` in one line, with what each one blocks."""
    parts = []
    for name in DISCOVERY_VARIABLES:
        value = environ.get(name)
        if name == "ROS_DOMAIN_ID":
            parts.append(f"ROS_DOMAIN_ID={value or 0} (every node of the run needs the same)")
        elif value is None:
            continue
        elif name == "ROS_AUTOMATIC_DISCOVERY_RANGE" and value == "OFF":
            parts.append(f"{name}=OFF (no discovery at all: static peers are not used either)")
        elif name == "ROS_AUTOMATIC_DISCOVERY_RANGE" and value == "LOCALHOST":
            parts.append(f"{name}=LOCALHOST (this host only)")
        elif name == "ROS_AUTOMATIC_DISCOVERY_RANGE" and value != "SUBNET":
            parts.append(f"{name}={value} (not a value rcl knows: taken as LOCALHOST)")
        elif name == "ROS_LOCALHOST_ONLY" and value == "1":
            parts.append(f"{name}=1 (this host only; ROS_STATIC_PEERS dropped)")
        else:
            parts.append(f"{name}={value}")
    if "ROS_AUTOMATIC_DISCOVERY_RANGE" not in environ:
        parts.append("ROS_AUTOMATIC_DISCOVERY_RANGE unset (SUBNET)")
    return "; ".join(parts)
