"""The process gdb drives (see repro.sh): one node, then its teardown, with or without the
suite's workaround; a peer (``peer`` argument) only joins and leaves the domain."""

import sys
import time

import rclpy

if sys.argv[1] == "peer":
    rclpy.init()
    peer = rclpy.create_node("livelock_peer")
    time.sleep(1.0)
    peer.destroy_node()
    rclpy.shutdown()
    sys.exit(0)

rclpy.init()
node = rclpy.create_node("livelock_victim")
print("victim ready", flush=True)
time.sleep(1.0)
if sys.argv[1] == "workaround":
    from auv_common.fastdds import detach_participant_listener

    t = time.monotonic()
    print(f"detach: {detach_participant_listener(node, timeout=10.0)} "
          f"after {time.monotonic() - t:.3f} s", flush=True)
t = time.monotonic()
node.destroy_node()
print(f"destroy_node took {time.monotonic() - t:.3f} s", flush=True)
rclpy.shutdown()
