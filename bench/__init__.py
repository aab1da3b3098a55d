"""Benchmarks of the suite (issue 6): run with ``scripts/bench.sh`` (``python -m bench``)."""
