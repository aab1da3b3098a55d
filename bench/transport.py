"""Fast DDS over shared memory and UDP (the default) against UDP only.

usage: .venv/bin/python -m bench.transport [--pairs N] [--duration S] [--config F --law L]
                                           [--no-record]

Interleaved recorded lockstep runs (recorder, guidance, controller, sim): Fast DDS's default
builtin transports, and ``FASTDDS_BUILTIN_TRANSPORTS=UDPv4``, the setting docs/reliability.md
#18 gives for deployments where a node may be killed. Prints each run's real-time factor, then
the ratio UDP only / default of the median factors.
"""

from __future__ import annotations

from bench.dds_lockstep import ab_benchmark

TRANSPORTS_ENV = "FASTDDS_BUILTIN_TRANSPORTS"


def main(argv: list[str] | None = None) -> int:
    return ab_benchmark(
        argv, __doc__.splitlines()[0], "auv_transport_",
        lambda work: {"default": {TRANSPORTS_ENV: None}, "UDPv4": {TRANSPORTS_ENV: "UDPv4"}},
        {"default": "default (SHM + UDP)", "UDPv4": "UDP only"}, ("UDPv4", "default"))


if __name__ == "__main__":
    raise SystemExit(main())
