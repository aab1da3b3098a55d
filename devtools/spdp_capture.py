"""Participant discovery on the wire: the answers to a newcomer's first announcement it lost.

usage (as root; Fast DDS over UDP only, so that discovery is on the wire):
    .venv/bin/python devtools/spdp_capture.py capture DOMAIN OUT.jsonl   # until SIGINT
    .venv/bin/python devtools/spdp_capture.py lost OUT.jsonl RUNS.json   # RUNS: back_to_back --json

``capture`` reads every UDP datagram to the domain's ports (7400 + 250·DOMAIN + 0..249) from an
``AF_PACKET`` socket, so nothing is added to the run, and writes one JSON line per RTPS message:
time, source and destination, the sender's GUID prefix (bytes 4-5: its process id), and each
submessage with its entity ids; for a participant announcement (DATA(p), writer 0x000100c2) the
metatraffic unicast port it announces. Beside it, the suite's processes it sees in /proc.

``lost`` takes, per run of ``devtools/back_to_back.py --json``, every participant's first
multicast DATA(p) and the peers' unicast DATA(p) to it within 50 ms (their answer on
discovering it). A newcomer that took such an answer sends its own DATA(p) to that peer at once;
an answer it never took is one after which the newcomer first writes to that peer over 0.2 s
later: printed with when it did (docs/reliability.md #37).
"""

from __future__ import annotations

import json
import os
import signal
import socket
import struct
import sys
import threading
import time

SPDP_WRITER = "000100c2"
KINDS = {0x15: "DATA", 0x07: "HB", 0x06: "ACKNACK", 0x08: "GAP", 0x16: "DATA_FRAG"}
ETH_P_ALL, ETH_P_IP = 0x0003, 0x0800


def _spdp_port(body: bytes, flags: int, le: str) -> int | None:
    """The first metatraffic unicast locator's port of a DATA(p) submessage body."""
    try:
        (to_qos,) = struct.unpack(le + "H", body[2:4])
        j = 4 + to_qos
        if flags & 0x02:  # inline QoS first: skip to its sentinel
            while True:
                pid, plen = struct.unpack(le + "HH", body[j:j + 4])
                j += 4 + plen
                if pid == 1:
                    break
        ple = "<" if body[j:j + 2] in (b"\x00\x03", b"\x00\x01") else ">"
        j += 4
        while j + 4 <= len(body):
            pid, plen = struct.unpack(ple + "HH", body[j:j + 4])
            if pid == 1:
                return None
            if pid == 0x32:  # PID_METATRAFFIC_UNICAST_LOCATOR: kind, port, address
                return struct.unpack(ple + "iI", body[j + 4:j + 12])[1]
            j += 4 + plen
    except struct.error:
        return None
    return None


def _submessages(rtps: bytes) -> list[list]:
    subs, i, dst = [], 20, None
    while i + 4 <= len(rtps):
        sid, flags = rtps[i], rtps[i + 1]
        le = "<" if flags & 1 else ">"
        (length,) = struct.unpack(le + "H", rtps[i + 2:i + 4])
        body = rtps[i + 4:i + 4 + length] if length else rtps[i + 4:]
        if sid == 0x0E:  # INFO_DST
            dst = body[:12].hex()
        elif sid in KINDS:
            off = 4 if sid in (0x15, 0x16) else 0
            reader, writer = body[off:off + 4].hex(), body[off + 4:off + 8].hex()
            port = _spdp_port(body, flags, le) if sid == 0x15 and writer == SPDP_WRITER else None
            subs.append([KINDS[sid], reader, writer, dst, port])
        if length == 0:
            break
        i += 4 + length
    return subs


def capture(domain: int, out_path: str) -> int:
    lo, hi = 7400 + 250 * domain, 7400 + 250 * domain + 249
    stop = threading.Event()
    for sig in (signal.SIGINT, signal.SIGTERM):
        signal.signal(sig, lambda *_: stop.set())
    lock = threading.Lock()
    out = open(out_path, "w")

    def emit(rec: dict) -> None:
        with lock:
            out.write(json.dumps(rec) + "\n")

    def watch_processes() -> None:  # pid -> executable of the suite's processes
        seen: set[int] = set()
        while not stop.is_set():
            for entry in os.listdir("/proc"):
                if not entry.isdigit() or int(entry) in seen:
                    continue
                try:
                    argv = open(f"/proc/{entry}/cmdline", "rb").read().split(b"\0")[:3]
                except OSError:
                    continue
                exe = next((a.decode().rsplit("/", 1)[-1] for a in argv
                            if b"/.venv/bin/" in a and not a.endswith(b"python")), None)
                if exe:
                    seen.add(int(entry))
                    emit({"t": time.time(), "proc": int(entry), "name": exe})
            time.sleep(0.01)

    threading.Thread(target=watch_processes, daemon=True).start()
    sock = socket.socket(socket.AF_PACKET, socket.SOCK_RAW, socket.ntohs(ETH_P_ALL))
    sock.settimeout(0.2)
    while not stop.is_set():
        try:
            frame, addr = sock.recvfrom(70000)
        except (TimeoutError, InterruptedError):
            continue
        t = time.time()
        ifname, proto, pkttype = addr[0], addr[1], addr[2]
        if proto != ETH_P_IP or (ifname == "lo" and pkttype == socket.PACKET_OUTGOING):
            continue  # lo shows each datagram twice
        ip = frame[14:]
        if len(ip) < 28 or ip[9] != 17:
            continue
        ihl = (ip[0] & 0xF) * 4
        sport, dport = struct.unpack("!HH", ip[ihl:ihl + 4])
        rtps = ip[ihl + 8:]
        if not lo <= dport <= hi or rtps[:4] != b"RTPS":
            continue
        emit({"t": t, "if": ifname, "src": f"{socket.inet_ntoa(ip[12:16])}:{sport}",
              "dst": f"{socket.inet_ntoa(ip[16:20])}:{dport}", "prefix": rtps[8:20].hex(),
              "pid": rtps[12] | (rtps[13] << 8), "subs": _submessages(rtps)})
    out.close()
    return 0


def lost(capture_path: str, runs_path: str) -> int:
    recs = [json.loads(line) for line in open(capture_path)]
    rows = json.load(open(runs_path))["rows"]
    names = {r["proc"] & 0xFFFF: r["name"] for r in recs if "proc" in r}
    spdp = [r for r in recs if "subs" in r and any(s[2] == SPDP_WRITER for s in r["subs"])]

    def name(prefix: str) -> str:
        return names.get(int(prefix[8:10], 16) | (int(prefix[10:12], 16) << 8), prefix[8:12])

    totals: dict[str, list[int]] = {}
    for run in rows:
        msgs = [r for r in spdp if run["start"] <= r["t"] <= run["end"]]
        port, first = {}, {}
        for r in msgs:
            for s in r["subs"]:
                if s[2] == SPDP_WRITER and s[4] and r["prefix"] not in port:
                    port[r["prefix"]] = s[4]
            if r["dst"].startswith("239.") and r["prefix"] not in first:
                first[r["prefix"]] = r["t"]
        owner = {v: k for k, v in port.items()}
        to_peer: dict[tuple[str, str], float] = {}  # (from, to) -> first unicast DATA(p)
        for r in msgs:
            peer = owner.get(int(r["dst"].rsplit(":", 1)[1]))
            if peer and not r["dst"].startswith("239."):
                to_peer.setdefault((r["prefix"], peer), r["t"])
        taken, missed = 0, []
        for new, t_new in first.items():
            for r in msgs:
                peer = r["prefix"]
                if (r["dst"].startswith("239.") or not t_new <= r["t"] <= t_new + 0.05
                        or owner.get(int(r["dst"].rsplit(":", 1)[1])) != new):
                    continue
                knew = to_peer.get((new, peer))
                if knew is not None and knew < r["t"]:
                    continue  # the newcomer had found this peer already
                if knew is None or knew - r["t"] > 0.2:
                    found = "never" if knew is None else f"+{knew - t_new:.2f} s"
                    missed.append(f"{name(peer)} -> {name(new)} answered at "
                                  f"+{(r['t'] - t_new) * 1e3:.1f} ms, found at {found}")
                else:
                    taken += 1
        tally = totals.setdefault(run.get("variant", "-"), [0, 0])
        tally[0] += taken
        tally[1] += len(missed)
        print(f"run {run['run']:3d} {run.get('variant', '-'):8s} "
              f"sim {run['sim_node'] or 0:5.2f} s: answers taken {taken}, lost {len(missed)}"
              + "".join(f"\n    {m}" for m in missed))
    for variant, (taken, missed) in totals.items():
        print(f"{variant}: answers to a first announcement taken {taken}, lost {missed}")
    return 0


if __name__ == "__main__":
    if len(sys.argv) == 4 and sys.argv[1] == "capture":
        sys.exit(capture(int(sys.argv[2]), sys.argv[3]))
    if len(sys.argv) == 4 and sys.argv[1] == "lost":
        sys.exit(lost(sys.argv[2], sys.argv[3]))
    sys.exit(__doc__)
