"""Fast DDS over shared memory and UDP (the default) against UDP only.

usage: .venv/bin/python -m bench.transport [--pairs N] [--duration S]

Interleaved recorded lockstep runs (recorder, guidance, controller, sim): Fast DDS's default
builtin transports, and ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``, the setting docs/reliability.md
#18 gives for deployments where a node may be killed. Prints each run's real-time factor, then
the ratio UDP only / default of the median factors.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
from pathlib import Path

from bench.dds_lockstep import run_suite

TRANSPORTS_ENV = "FASTDDS_BUILTIN_TRANSPORTS"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--pairs", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="sim time per run [s]")
    args = ap.parse_args(argv)
    work = Path(tempfile.mkdtemp(prefix="auv_transport_"))
    saved = os.environ.pop(TRANSPORTS_ENV, None)
    rtfs: dict[str, list[float]] = {"default": [], "UDPv4": []}
    try:
        for i in range(args.pairs):
            for kind in rtfs:
                if kind == "UDPv4":
                    os.environ[TRANSPORTS_ENV] = kind
                else:
                    os.environ.pop(TRANSPORTS_ENV, None)
                run = run_suite(work / f"{kind}{i}", args.duration, record=work / f"bag_{kind}{i}")
                if not run.ok:
                    print(f"{kind} run {i} failed: {run.error[:2000]}")
                    return 1
                rtfs[kind].append(run.rtf)
                print(f"{kind:8s} run {i}: real-time factor {run.rtf:.2f}", flush=True)
    finally:
        os.environ.pop(TRANSPORTS_ENV, None)
        if saved is not None:
            os.environ[TRANSPORTS_ENV] = saved
    med = {k: statistics.median(v) for k, v in rtfs.items()}
    print(f"median real-time factor: default (SHM + UDP) {med['default']:.2f}, UDP only "
          f"{med['UDPv4']:.2f}; ratio {med['UDPv4'] / med['default']:.2f}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
