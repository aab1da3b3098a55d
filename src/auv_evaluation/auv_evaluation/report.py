"""GitHub-flavoured Markdown report of a study: metrics table, verdicts against the paper
(docs/paper_notes.md), figures."""

from __future__ import annotations

import math
import os
import re
from pathlib import Path
from typing import Mapping, Sequence

from auv_evaluation.metrics import METRIC_KEYS, PAPER_BOUNDS, spec_failures

# metric key -> (row label with unit, format, scale applied before formatting)
ROWS = {
    "t_ss": ("steady-state window start t_ss [s]", "{:.1f}", 1.0),
    "s_e_max_ss": ("max s_e, t ≥ t_ss [m]", "{:.3g}", 1.0),
    "nu_e_max_ss": ("max \\|ν_e\\|, t ≥ t_ss [rad]", "{:.3g}", 1.0),
    "U_e_max_ss": ("max \\|U_e\\|, t ≥ t_ss [m/s]", "{:.3g}", 1.0),
    "final_depth_error": ("final depth error \\|z − z_F\\| [m]", "{:.3g}", 1.0),
    "min_depth": ("min depth [m]", "{:.3f}", 1.0),
    "max_depth": ("max depth [m]", "{:.3f}", 1.0),
    "tv_tau_u_ss": ("total variation rate of τ_u, t ≥ t_ss [N/s]", "{:.4g}", 1.0),
    "tv_tau_q_ss": ("total variation rate of τ_q, t ≥ t_ss [N·m/s]", "{:.4g}", 1.0),
    "energy_tau_u": ("∫τ_u² dt [N²·s]", "{:.4g}", 1.0),
    "energy_tau_q": ("∫τ_q² dt [N²·m²·s]", "{:.4g}", 1.0),
    "iae_s_e": ("∫s_e dt [m·s]", "{:.4g}", 1.0),
    "saturated_fraction": ("samples with τ_u or τ_q saturated [%]", "{:.2f}", 100.0),
}
# The paper's SMC / FSMC comparison (docs/paper_notes.md): (metric key, criterion text,
# minimum SMC/FSMC ratio, strict)
COMPARISON = (
    ("tv_tau_u_ss", "≥ 10 (FSMC 10× smoother)", 10.0, False),
    ("tv_tau_q_ss", "≥ 10 (FSMC 10× smoother)", 10.0, False),
    ("energy_tau_q", "> 1 (FSMC lower)", 1.0, True),
)
CAPTIONS = {
    "fig5_path.png": "Spatial convergence: depth z against x for each law with the reference "
                     "path (black); depth increases downwards. Inset: the last 20 m.",
    "fig6_errors.png": "Path-following errors: position s_e = √(x_e² + z_e²), orientation ν_e "
                       "and speed U_e = U − U_d; right column zooms on the steady state.",
    "fig7_speeds.png": "Surge speed u, heave speed w and pitch rate q.",
    "fig8_alpha.png": "Angle of attack α and its derivative α̇.",
    "fig9_inputs.png": "Control inputs τ_u and τ_q; shaded where actuator saturation is active.",
    "fig10_gains.png": "Switching gains κ_u and κ_q: fixed for SMC, fuzzy-tuned (eq. 29) for "
                       "FSMC (not in the paper).",
    "fig11_actuators.png": "A vehicle with actuators (REMUS 100): the law's pitch moment τ_q "
                           "beside the stern plane δ_s, the rudder δ_r and the propeller "
                           "speed n that the allocation commanded and the sim's actuators "
                           "reached (not in the paper).",
}


def _law(m: Mapping, i: int) -> str:
    return str(m.get("law", f"run {i + 1}"))


def _fmt(key: str, value: object) -> str:
    if value is None:
        return "—"
    if isinstance(value, str):
        return value
    v = float(value)
    if not math.isfinite(v):
        return str(v)
    _, fmt, scale = ROWS.get(key, (key, "{:.4g}", 1.0))
    v *= scale
    if fmt == "{:.4g}" and abs(v) >= 1e4:
        fmt = "{:.3e}"  # same digits in every cell of a row, no bare "3.38e+08"
    return fmt.format(v)


def _unit(key: str) -> str:
    m = re.search(r"\[([^\]]+)\]$", ROWS.get(key, ("",))[0])
    return f" {m.group(1)}" if m else ""


def _verdict(m: Mapping) -> str:
    """pass / FAIL against the run's bounds (auv-evaluate's spec_failures; else the paper's)."""
    try:
        fails = m["spec_failures"] if "spec_failures" in m else spec_failures(m)
    except KeyError as exc:
        return f"n/a (missing {exc})"
    return "**pass**" if not fails else "**FAIL**: " + "; ".join(fails)


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], align: str = "") -> str:
    """GFM table; align holds one 'l' or 'r' per column (default: first left, rest right)."""
    align = align or "l" + "r" * (len(header) - 1)
    lines = ["| " + " | ".join(header) + " |",
             "|" + "|".join(":---" if a == "l" else "---:" for a in align) + "|"]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return "\n".join(lines)


def format_metrics_table(metrics: Sequence[Mapping], spec_row: bool = True) -> str:
    """Markdown table: one column per law, one row per key of METRIC_KEYS (law is the header)."""
    header = ["metric"] + [_law(m, i) for i, m in enumerate(metrics)]
    rows = [[ROWS.get(k, (k,))[0]] + [_fmt(k, m.get(k)) for m in metrics]
            for k in METRIC_KEYS if k != "law"]
    if spec_row:
        rows.append([_spec(metrics)["name"]] + [_verdict(m) for m in metrics])
    return _table(header, rows)


def _spec(metrics: Sequence[Mapping]) -> Mapping:
    """The bounds the runs are judged by (auv-evaluate's ``spec``; default the paper's)."""
    default = {"name": "the paper's bounds", "bounds": PAPER_BOUNDS, "inclusive": False}
    return next((m["spec"] for m in metrics if "spec" in m), default)


def _ratio(a: float, b: float) -> float:
    if b == 0.0:
        return math.inf if a > 0.0 else math.nan
    return a / b


def _comparison(smc: Mapping, fsmc: Mapping) -> tuple[str, bool]:
    """Markdown table of the SMC/FSMC ratios the paper asks for and whether all criteria hold."""
    rows, ok = [], True
    for key, text, minimum, strict in COMPARISON:
        r = _ratio(float(smc[key]), float(fsmc[key]))
        holds = r > minimum if strict else r >= minimum
        ok = ok and holds
        rows.append([ROWS[key][0], _fmt(key, smc[key]), _fmt(key, fsmc[key]),
                     "∞" if math.isinf(r) else f"{r:.4g}", text, "yes" if holds else "**no**"])
    table = _table(["quantity", "SMC", "FSMC", "SMC / FSMC", "criterion", "holds"], rows,
                   "lrrrll")
    return table, ok


def _figure_alt(path: Path) -> str:
    m = re.match(r"fig(\d+)", path.stem)
    return f"Fig {m.group(1)}" if m else path.stem


def write_report(metrics: Sequence[Mapping], figures: Sequence[Path], out_path: Path,
                 title: str, notes: Sequence[str] = ()) -> Path:
    """Write the Markdown report (metrics, verdicts, comparison, figures); return it."""
    out_path = Path(out_path)
    out_path.parent.mkdir(parents=True, exist_ok=True)
    spec = _spec(metrics)
    op = " ≤ " if spec["inclusive"] else " < "
    bounds = ", ".join(f"{k}{op}{v:g}{_unit(k)}" for k, v in spec["bounds"].items())
    parts = [f"# {title}", ""]
    if notes:
        parts += ["## Notes", ""] + [f"- {n}" for n in notes] + [""]
    parts += ["## Metrics", "", f"{spec['name'][0].upper()}{spec['name'][1:]} (t ≥ t_ss): "
              f"{bounds}.", "",
              format_metrics_table(metrics), ""]
    by_law = {str(m.get("law", "")).lower(): m for m in metrics}
    if "smc" in by_law and "fsmc" in by_law:
        table, ok = _comparison(by_law["smc"], by_law["fsmc"])
        verdict = ("All of the paper's comparison criteria hold." if ok
                   else "Some of the paper's comparison criteria do NOT hold.")
        parts += ["## SMC versus FSMC (the paper's comparison)", "",
                  "Ratios SMC / FSMC; total variation over t ≥ t_ss, energy over the whole "
                  "run.", "", table, "",
                  f"**{verdict}**", ""]
    if figures:
        parts += ["## Figures", ""]
        for fig in figures:
            fig = Path(fig)
            rel = Path(os.path.relpath(fig.resolve(), out_path.parent.resolve())).as_posix()
            alt = _figure_alt(fig)
            caption = CAPTIONS.get(fig.name, fig.stem)
            parts += [f"![{alt}]({rel})", "", f"*{alt} — {caption}*", ""]
    out_path.write_text("\n".join(parts).rstrip() + "\n", encoding="utf-8")
    return out_path
