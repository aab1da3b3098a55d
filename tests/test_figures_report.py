"""Figures and Markdown report of a short SMC-vs-FSMC study."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

from auv_common.config import default_config_path, load_params_file
from auv_evaluation.closed_loop import run_closed_loop
from auv_evaluation.figures import make_figures
from auv_evaluation.metrics import METRIC_KEYS, compute_metrics
from auv_evaluation.report import ROWS, format_metrics_table, write_report

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
EXPECTED = ("fig5_path.png", "fig6_errors.png", "fig7_speeds.png", "fig8_alpha.png",
            "fig9_inputs.png", "fig10_gains.png")


@pytest.fixture(scope="module")
def study() -> tuple[dict, list[dict], float]:
    cfg = load_params_file(default_config_path(), {"scenario.duration": 70.0})
    U_d, t_ss = float(cfg["guidance.U_d"]), float(cfg["scenario.t_ss"])
    runs = {law: run_closed_loop(cfg, law) for law in ("smc", "fsmc")}
    metrics = [compute_metrics(tr, law, t_ss, U_d) for law, tr in runs.items()]
    return runs, metrics, U_d


@pytest.fixture(scope="module")
def figures(study: tuple, tmp_path_factory: pytest.TempPathFactory) -> list[Path]:
    runs, _, U_d = study
    return make_figures(runs, tmp_path_factory.mktemp("study") / "figs", U_d)


def test_figures_are_png_files(figures: list[Path]) -> None:
    paths = figures
    assert [p.name for p in paths] == list(EXPECTED)
    for p in paths:
        assert p.is_file()
        data = p.read_bytes()
        assert data[:8] == PNG_MAGIC, p
        assert 10_000 < len(data) < 2_000_000, (p, len(data))


def test_figures_single_and_extra_runs(study: tuple, tmp_path: Path) -> None:
    runs, _, U_d = study
    short = {k: v[:500] for k, v in runs["fsmc"].items()}  # ends before the zoom start
    paths = make_figures({"fsmc": runs["fsmc"], "smc_bl": short}, tmp_path, U_d)
    assert all(p.read_bytes()[:8] == PNG_MAGIC for p in paths)
    with pytest.raises(ValueError):
        make_figures({}, tmp_path, U_d)


def test_report_contents_and_links(study: tuple, figures: list[Path]) -> None:
    _, metrics, _ = study
    report = figures[0].parent.parent / "report.md"
    out = write_report(metrics, figures, report, "Short study",
                       notes=["duration shortened to 70 s"])
    assert out == report
    text = out.read_text(encoding="utf-8")
    assert text.startswith("# Short study\n")
    assert "- duration shortened to 70 s" in text
    assert "| metric | smc | fsmc |" in text
    for key in METRIC_KEYS[1:]:
        assert f"| {ROWS[key][0]} |" in text, key
    assert re.search(r"\| the paper\'s bounds \| \*\*(pass|FAIL)\*\*", text)
    assert "## SMC versus FSMC" in text
    for label in ("tv_tau_u_ss", "tv_tau_q_ss", "energy_tau_q"):
        assert re.search(re.escape(ROWS[label][0]) + r" \|.*\| (yes|\*\*no\*\*) \|", text)
    links = re.findall(r"!\[Fig (\d+)\]\(([^)]+)\)", text)
    assert [n for n, _ in links] == ["5", "6", "7", "8", "9", "10"]
    for _, rel in links:
        assert not Path(rel).is_absolute()
        assert (out.parent / rel).is_file(), rel


def test_comparison_verdict_on_this_scenario(study: tuple, tmp_path: Path) -> None:
    _, metrics, _ = study
    text = write_report(metrics, [], tmp_path / "r.md", "t").read_text(encoding="utf-8")
    by = {m["law"]: m for m in metrics}
    ok = (by["smc"]["tv_tau_u_ss"] >= 10 * by["fsmc"]["tv_tau_u_ss"]
          and by["smc"]["tv_tau_q_ss"] >= 10 * by["fsmc"]["tv_tau_q_ss"]
          and by["smc"]["energy_tau_q"] > by["fsmc"]["energy_tau_q"])
    assert ("All of the paper's comparison criteria hold." in text) == ok
    assert "## Figures" not in text


def test_format_metrics_table_shape() -> None:
    m = {k: 0.5 for k in METRIC_KEYS if k != "law"}
    m["law"] = "fsmc"
    table = format_metrics_table([m], spec_row=False)
    lines = table.splitlines()
    assert len(lines) == 2 + len(METRIC_KEYS) - 1
    assert all(line.count("|") - line.count("\\|") == 3 for line in lines)
    assert "| samples with τ_u or τ_q saturated [%] | 50.00 |" in table
    bad = dict(m, s_e_max_ss=np.float64(1.0))
    assert "**FAIL**" in format_metrics_table([bad])


def test_parallel_figures_equal_sequential(study: tuple, tmp_path: Path) -> None:
    runs, _, U_d = study
    one = make_figures(runs, tmp_path / "one", U_d, workers=1)
    two = make_figures(runs, tmp_path / "two", U_d, workers=2)
    assert [p.name for p in one] == [p.name for p in two]
    for a, b in zip(one, two):
        assert a.read_bytes() == b.read_bytes(), a.name
