"""The benchmark script runs end to end at tiny sizes (no timings are asserted here)."""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from bench.common import write_section  # noqa: E402


def test_write_section_replaces_only_its_own_section(tmp_path):
    md = tmp_path / "b.md"
    md.write_text("# Benchmarks\n\n## A\n\nold a\n\n## B\n\nkeep b\n")
    write_section(md, "## A", "## A\n\nnew a\n")
    write_section(md, "## C", "## C\n\nadded c\n")
    text = md.read_text()
    assert "old a" not in text and "new a" in text and "keep b" in text
    assert text.index("## A") < text.index("## B") < text.index("## C")


@pytest.mark.processes
def test_bench_quick_runs_every_section(tmp_path):
    md, raw = tmp_path / "bench.md", tmp_path / "bench.json"
    md.write_text("# Benchmarks\n\n## Campaign engine (issue 7)\n\nuntouched\n")
    proc = subprocess.run([str(ROOT / "scripts" / "bench.sh"), "--quick", "--md", str(md),
                           "--json", str(raw)], capture_output=True, text=True, timeout=600,
                          cwd=ROOT)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    text = md.read_text()
    assert "untouched" in text and "## Suite (issue 6)" in text
    for section in ("1. In-process step cost", "2. DDS floor and lockstep",
                    "3. Scaling with run length", "4. Bags"):
        assert f"### {section}" in text, section
    figures = {f["label"]: f for f in json.loads(raw.read_text())["figures"]}
    for label in ("closed-loop step, fsmc (RK4 + guidance + controller + log row)",
                  "floor: bare 3-process ring, same topics / types / QoS / executor",
                  "lockstep suite, 100 Hz control (sim + guidance + FSMC)",
                  "ratio lockstep step / floor", "lockstep real-time factor",
                  "recorder: highest rate with no loss at it or below (EventsExecutor)"):
        value = figures[label]["value"]
        assert value is not None and math.isfinite(value) and value > 0, (label, value)
    assert all(f["passed"] is None for f in figures.values()), "--quick must not judge targets"
    assert "targets missed" in proc.stdout
