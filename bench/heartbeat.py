"""The suite's Fast DDS writer profile (50 ms heartbeat) against Fast DDS's defaults (3 s).

usage: .venv/bin/python -m bench.heartbeat [--pairs N] [--duration S] [--config F --law L]
                                           [--no-record]

Interleaved recorded lockstep runs (recorder, guidance, controller, sim): the suite's profile
(``FASTRTPS_DEFAULT_PROFILES_FILE`` unset, so every node loads auv_common/fastdds_profile.xml)
and a profile file with no settings (Fast DDS's defaults). Prints each run's real-time factor
and the sim's process wall time, then the ratio suite / defaults of the median factors.
"""

from __future__ import annotations

from pathlib import Path

from auv_common.fastdds import PROFILE_ENV
from bench.dds_lockstep import ab_benchmark

EMPTY = ('<?xml version="1.0" encoding="UTF-8" ?>\n'
         '<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles"/>\n')


def main(argv: list[str] | None = None) -> int:
    return ab_benchmark(
        argv, __doc__.splitlines()[0], "auv_heartbeat_", _variants,
        {"suite": "suite profile", "defaults": "Fast DDS defaults"}, ("suite", "defaults"),
        lambda run: f"sim process wall {run.process_wall:.2f} s")


def _variants(work: Path) -> dict[str, dict[str, str | None]]:
    """The suite's profile (no profile file set) and an empty one (Fast DDS's defaults)."""
    empty = work / "fastdds_defaults.xml"
    empty.write_text(EMPTY)
    return {"suite": {PROFILE_ENV: None}, "defaults": {PROFILE_ENV: str(empty)}}


if __name__ == "__main__":
    raise SystemExit(main())
