"""gdb: for every thread waiting in a pthread mutex lock, print the mutex and its owner's TID."""

import gdb

for thread in gdb.selected_inferior().threads():
    thread.switch()
    frame = gdb.newest_frame()
    while frame is not None:
        name = frame.name() or ""
        if "pthread_mutex" in name and "lock" in name:
            try:
                mutex = frame.read_var("mutex")
                data = mutex.dereference()["__data"]
                print(f"MUTEX {int(mutex):#x} owner TID {int(data['__owner'])} "
                      f"waiter {thread.ptid[1]} ({thread.name})")
            except (gdb.error, ValueError) as exc:
                print(f"MUTEX ? in {name}: {exc}")
            break
        frame = frame.older()
