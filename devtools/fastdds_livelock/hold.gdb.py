"""gdb script (repro.sh): stop the victim's main thread at rmw's DomainParticipant::set_listener,
let a peer join so a receive thread enters rmw's participant-discovery callback, hold it there,
resume the main thread, then release the callback. Fixed Fast DDS: the victim exits. 2.14.5
wheels without the workaround: the main thread spins in set_listener holding the mutex the
callback needs to leave; its stacks are printed and the victim is killed."""

import os
import subprocess
import threading
import time

import gdb

for cmd in ("set pagination off", "set non-stop on", "set confirm off",
            "set breakpoint pending on"):
    gdb.execute(cmd)
SET_LISTENER = ("_ZN8eprosima7fastdds3dds17DomainParticipant12set_listenerEPNS1_25"
                "DomainParticipantListenerERKNS1_10StatusMaskENSt6chrono8durationIlSt5ratioILl1"
                "ELl1EEEE")
bp_set = gdb.Breakpoint(SET_LISTENER)
bp_cb = gdb.Breakpoint("ParticipantListener::on_participant_discovery")
bp_cb.enabled = False
state = {"main": None, "rx": None, "seen": False, "done": False}
T0 = time.monotonic()


def log(msg):
    print(f"GDB[{time.monotonic() - T0:.2f}]: {msg}", flush=True)


def post(cmds):
    def run():
        for c in cmds:
            try:
                gdb.execute(c)
            except gdb.error as exc:
                log(f"{c!r} failed: {exc}")
    gdb.post_event(run)


def choreography():
    subprocess.Popen([os.environ["PY"], os.environ["VICTIM"], "peer"])
    time.sleep(4.0)
    log(f"resuming the main thread (a callback is held: {state['rx'] is not None})")
    post([f"thread {state['main']}", "continue &"])
    time.sleep(3.0)
    if state["rx"] is not None:
        log("releasing the callback")
        post([f"thread {state['rx']}", "continue &"])
    time.sleep(6.0)
    if not state["done"]:
        log("HUNG: the victim has not exited 6 s after the callback was released")
        post([f"thread {state['main']}", "interrupt"])
        time.sleep(0.5)
        post([f"thread {state['main']}", "bt 6", f"thread {state['rx']}", "interrupt"])
        time.sleep(0.5)
        post([f"thread {state['rx']}", "bt 6", "kill", "quit"])


def on_stop(ev):
    if not isinstance(ev, gdb.BreakpointEvent):
        return
    th = gdb.selected_thread()
    if bp_set in ev.breakpoints and not state["seen"]:
        state["seen"], state["main"] = True, th.num
        log("main thread at the first DomainParticipant::set_listener")
        bp_cb.enabled = True
        threading.Thread(target=choreography, daemon=True).start()
    elif bp_cb in ev.breakpoints and state["rx"] is None and th.name.startswith("dds."):
        state["rx"] = th.num
        log(f"holding {th.name} inside rmw's on_participant_discovery")
    else:
        post([f"thread {th.num}", "continue &"])


def on_exit(ev):
    state["done"] = True
    log("victim exited")


gdb.events.stop.connect(on_stop)
gdb.events.exited.connect(on_exit)
gdb.execute("run &")
