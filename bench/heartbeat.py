"""The suite's Fast DDS writer profile (50 ms heartbeat) against Fast DDS's defaults (3 s).

usage: .venv/bin/python -m bench.heartbeat [--pairs N] [--duration S]

Interleaved recorded lockstep runs (recorder, guidance, controller, sim): the suite's profile
(``FASTRTPS_DEFAULT_PROFILES_FILE`` unset, so every node loads auv_common/fastdds_profile.xml)
and a profile file with no settings (Fast DDS's defaults). Prints each run's real-time factor
and the sim's process wall time, then the ratio suite / defaults of the median factors.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

from auv_common.fastdds import PROFILE_ENV

from bench.dds_lockstep import run_suite

EMPTY = ('<?xml version="1.0" encoding="UTF-8" ?>\n'
         '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"/>\n')


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="sim time per run [s]")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="auv_heartbeat_"))
    empty = work / "fastdds_defaults.xml"
    empty.write_text(EMPTY)
    saved = os.environ.pop(PROFILE_ENV, None)
    rtfs: dict[str, list[float]] = {"suite": [], "defaults": []}
    try:
        for i in range(args.pairs):
            for kind in ("suite", "defaults"):
                if kind == "defaults":
                    os.environ[PROFILE_ENV] = str(empty)
                else:
                    os.environ.pop(PROFILE_ENV, None)
                run = run_suite(work / f"{kind}{i}", args.duration, record=work / f"bag_{kind}{i}")
                if not run.ok:
                    print(f"{kind} run {i} failed: {run.error[:2000]}")
                    return 1
                rtfs[kind].append(run.rtf)
                print(f"{kind:8s} run {i}: real-time factor {run.rtf:.2f}, sim process wall "
                      f"{run.process_wall:.2f} s", flush=True)
    finally:
        os.environ.pop(PROFILE_ENV, None)
        if saved is not None:
            os.environ[PROFILE_ENV] = saved
    med = {k: statistics.median(v) for k, v in rtfs.items()}
    print(f"median real-time factor: suite profile {med['suite']:.2f}, Fast DDS defaults "
          f"{med['defaults']:.2f}; ratio {med['suite'] / med['defaults']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
