"""Campaign files: distributions over config parameters -> per-trial draws.

A campaign file is YAML::

    name: robustness
    base: paper            # the paper's params file, or a path relative to this file
    seed: 2024
    trials: 1000
    law: both              # smc | fsmc | smc_bl | robust | both (= smc and fsmc) | all (+ robust)
                           # a 3-D base (path3d.*): robust | pid_los | smc | fsmc | all
    duration: 100.0        # optional, overrides scenario.duration
    overrides:             # optional, fixed dotted parameters for every trial
      controller.tau_q_max: 10000.0
    parameters:            # dotted names of auv_common.config.SCHEMA, or fnmatch patterns
      "plant.*":           {dist: uniform, rel: 0.2}          # base * U(0.8, 1.2), each
      disturbance.tau_Ex:  {dist: fixed, factor: 2.0}         # base * 2
      disturbance.phase:   {dist: uniform, low: -3.14159, high: 3.14159}
      initial.z:           {dist: normal, std: 0.3, clip: [9.0, 13.0]}   # base + N(0, 0.3)
      "path.waypoints.z[2]": {dist: uniform, offset: [-3.0, 3.0]}  # one waypoint's depth

An array parameter (``path.waypoints.x`` / ``.z``) is sampled per element: ``NAME[i]`` for
element i, ``NAME[*]`` for every element (each its own draw, in index order).

Distributions: ``uniform`` with ``low``/``high`` (absolute), ``rel: r`` (base x U(1-r, 1+r)),
``factor: [a, b]`` (base x U(a, b)) or ``offset: [a, b]`` (base + U(a, b)); ``normal`` with
``mean``/``std`` (absolute), ``std`` alone (base + N(0, std)) or ``rel_std`` (base x
(1 + N(0, r))); ``fixed`` with ``value``, ``factor`` or ``offset``; a bare number is a fixed
value. Optional ``clip: [lo, hi]`` and ``shared: tag`` (entries with one tag use one
standard variate per trial, e.g. one common scale on several loads).

Trial k's draw uses ``numpy.random.default_rng(SeedSequence([seed, k]))`` and consumes one
standard variate per random entry in file order, so it depends only on (file, seed, k),
not on the number of trials or on how they are batched.
"""

from __future__ import annotations

import fnmatch
import math
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from auv_campaign.scoring import scoring
from auv_common.config import (
    SCHEMA,
    ConfigError,
    default_config_path,
    load_params_file,
    read_params_file,
    read_yaml_mapping,
    validate_changes,
)
from auv_common.params3d import NAMESPACES3, is_3d, load_config3
from auv_common.paths import path_from_config
from auv_evaluation.metrics import steady_window

# Parameters every trial of a campaign shares: its time grid (the report's per-step figures
# and t_ss) and the path type.
COMMON = ("scenario.duration", "scenario.t_ss", "sim.dt", "sim.substeps", "path.type")
# Parameters a campaign may sample: the float parameters that the closed loop reads,
# except those every trial shares, and the seeds of the random inputs (an integer draw is
# rounded down: a seed per trial from {dist: uniform, low, high}).
SAMPLEABLE = tuple(name for name, spec in SCHEMA.items()
                   if (spec.kind is float or name.endswith(".seed")) and name not in COMMON
                   and name.split(".")[0] in ("plant", "nominal", "disturbance", "initial",
                                              "path", "guidance", "controller", "fuzzy",
                                              "current", "noise", "allocation"))
KEYS = {"name", "base", "seed", "trials", "law", "duration", "overrides", "parameters"}


class CampaignError(ConfigError):
    """A campaign file or one of its draws is invalid."""


INDEXED = re.compile(r"^(?P<name>[A-Za-z_][\w.]*)\[(?P<index>\d+|\*)\]$")  # NAME[i], NAME[*]


def indexed_names(pattern: str, base: Mapping[str, Any]) -> list[str] | None:
    """``NAME[i]`` / ``NAME[*]`` of an array parameter -> its element names; None otherwise."""
    m = INDEXED.match(pattern)
    if m is None:
        return None
    name = m["name"]
    if name not in SCHEMA or SCHEMA[name].kind is not list:
        raise CampaignError(f"parameters: '{pattern}': '{name}' is not an array parameter")
    n = len(base[name])
    if m["index"] == "*":
        return [f"{name}[{i}]" for i in range(n)]
    if int(m["index"]) >= n:
        raise CampaignError(f"parameters: '{pattern}': '{name}' has {n} elements "
                            f"(indices 0 to {n - 1})")
    return [f"{name}[{int(m['index'])}]"]


def fold_indexed(values: Mapping[str, Any]) -> dict[str, Any]:
    """``values`` with every ``NAME[i]`` entry written into a copy of array NAME."""
    out = dict(values)
    for key in [k for k in values if "[" in k]:
        m = INDEXED.match(key)
        if m is not None and m["index"] != "*":
            arr = list(out[m["name"]])
            arr[int(m["index"])] = values[key]
            out[m["name"]] = arr
            del out[key]
    return out


@dataclass(frozen=True)
class Distribution:
    """One parameter's distribution: value = apply(mode, base, a + (b - a) p | mean + std n)."""

    name: str
    kind: str  # uniform | normal | fixed
    mode: str  # abs | factor | offset
    a: float  # uniform: low; normal: mean; fixed: value
    b: float  # uniform: high; normal: std
    clip: tuple[float, float] | None = None
    shared: str | None = None

    def describe(self) -> str:
        """Short human-readable form for reports."""
        if self.kind == "fixed":
            core = {"abs": f"= {self.a:g}", "factor": f"× {self.a:g}",
                    "offset": f"+ {self.a:g}"}[self.mode]
        elif self.kind == "uniform":
            rng = f"U({self.a:g}, {self.b:g})"
            core = {"abs": rng, "factor": f"× {rng}", "offset": f"+ {rng}"}[self.mode]
        else:
            rng = f"N({self.a:g}, {self.b:g}²)"
            core = {"abs": rng, "factor": f"× {rng}", "offset": f"+ {rng}"}[self.mode]
        if self.clip:
            core += f", clipped to [{self.clip[0]:g}, {self.clip[1]:g}]"
        if self.shared:
            core += f" (shared '{self.shared}')"
        return core


def _num(where: str, v: Any) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise CampaignError(f"{where}: expected a finite number, got {v!r}")
    return float(v)


def _pair(where: str, v: Any) -> tuple[float, float]:
    if not isinstance(v, (list, tuple)) or len(v) != 2:
        raise CampaignError(f"{where}: expected [low, high], got {v!r}")
    lo, hi = _num(where, v[0]), _num(where, v[1])
    if lo > hi:
        raise CampaignError(f"{where}: low {lo} > high {hi}")
    return lo, hi


def parse_distribution(name: str, spec: Any) -> Distribution:
    """A Distribution from one ``parameters`` entry (see the module docstring)."""
    where = f"parameters.{name}"
    if not isinstance(spec, Mapping):
        return Distribution(name, "fixed", "abs", _num(where, spec), 0.0)
    spec = dict(spec)
    kind = spec.pop("dist", None)
    clip = _pair(f"{where}.clip", spec.pop("clip")) if "clip" in spec else None
    shared = spec.pop("shared", None)
    if shared is not None:
        shared = str(shared)
    keys = set(spec)

    def only(*allowed: str) -> None:
        extra = keys - set(allowed)
        if extra:
            raise CampaignError(f"{where}: unexpected key '{sorted(extra)[0]}' for dist "
                                f"{kind!r} (allowed: {', '.join(allowed)}, clip, shared)")

    if kind == "uniform":
        if keys == {"low", "high"}:
            lo, hi = _pair(where, [spec["low"], spec["high"]])
            return Distribution(name, kind, "abs", lo, hi, clip, shared)
        if keys == {"rel"}:
            r = _num(f"{where}.rel", spec["rel"])
            if r < 0:
                raise CampaignError(f"{where}.rel: must be >= 0")
            return Distribution(name, kind, "factor", 1.0 - r, 1.0 + r, clip, shared)
        if keys == {"factor"}:
            return Distribution(name, kind, "factor", *_pair(f"{where}.factor", spec["factor"]),
                                clip, shared)
        if keys == {"offset"}:
            return Distribution(name, kind, "offset", *_pair(f"{where}.offset", spec["offset"]),
                                clip, shared)
        only("low", "high", "rel", "factor", "offset")
        raise CampaignError(f"{where}: uniform needs low + high, rel, factor or offset")
    if kind == "normal":
        only("mean", "std", "rel_std")
        if keys == {"mean", "std"}:
            mode, a, b = "abs", _num(f"{where}.mean", spec["mean"]), spec["std"]
        elif keys == {"std"}:
            mode, a, b = "offset", 0.0, spec["std"]
        elif keys == {"rel_std"}:
            mode, a, b = "factor", 1.0, spec["rel_std"]
        else:
            raise CampaignError(f"{where}: normal needs mean + std, std or rel_std")
        b = _num(f"{where}.std", b)
        if b < 0:
            raise CampaignError(f"{where}: std must be >= 0")
        return Distribution(name, kind, mode, a, b, clip, shared)
    if kind == "fixed":
        only("value", "factor", "offset")
        if len(keys) != 1:
            raise CampaignError(f"{where}: fixed needs exactly one of value, factor, offset")
        key = keys.pop()
        mode = {"value": "abs", "factor": "factor", "offset": "offset"}[key]
        return Distribution(name, kind, mode, _num(f"{where}.{key}", spec[key]), 0.0, clip)
    raise CampaignError(f"{where}: dist must be uniform, normal or fixed, got {kind!r}")


def expand_names(pattern: str, base: Mapping[str, Any] | None = None) -> list[str]:
    """Sampleable parameter names matching an exact name or an fnmatch pattern; with ``base``
    (a validated config), only those of its vehicle (plant.model)."""
    model = f" of plant.model '{base['plant.model']}'" if base is not None else ""
    if pattern in SCHEMA:
        if pattern not in SAMPLEABLE:
            raise CampaignError(f"parameters: '{pattern}' cannot vary per trial (the time grid, "
                                "path type and integer/string parameters are per campaign; "
                                "put it under overrides)")
        if base is not None and pattern not in base:
            raise CampaignError(f"parameters: '{pattern}' is not a parameter{model}")
        return [pattern]
    names = [n for n in SAMPLEABLE if fnmatch.fnmatchcase(n, pattern)
             and (base is None or n in base)]
    if not names:
        raise CampaignError(f"parameters: '{pattern}' matches no sampleable parameter of the "
                            f"config schema{model}")
    return names


@dataclass(frozen=True)
class Campaign:
    """A parsed campaign: base config, laws, trial count and parameter distributions."""

    name: str
    source: str  # the campaign file as given (for printed commands)
    base_path: str
    base: dict[str, Any]  # validated base config with the campaign's overrides
    seed: int
    n_trials: int
    laws: tuple[str, ...]
    parameters: tuple[Distribution, ...]
    overrides: dict[str, Any] = field(default_factory=dict)
    notes: tuple[str, ...] = ()  # what the campaign changed of its base (a clamped t_ss)

    @property
    def random_names(self) -> list[str]:
        """Parameters that actually vary between trials."""
        return [d.name for d in self.parameters if d.kind != "fixed"]

    def draw(self, trial: int) -> dict[str, float]:
        """Trial ``trial``'s overrides (every entry of ``parameters``), reproducibly."""
        if trial < 0:
            raise CampaignError(f"trial index must be >= 0, got {trial}")
        rng = np.random.default_rng(np.random.SeedSequence([self.seed, trial]))
        variates: dict[str, float] = {}
        out: dict[str, float] = {}
        for d in self.parameters:
            base = float(self.base[d.name])
            if d.kind == "fixed":
                x = d.a
            else:
                if d.shared is not None and d.shared in variates:
                    v = variates[d.shared]
                else:
                    v = float(rng.random()) if d.kind == "uniform" else float(
                        rng.standard_normal())
                    if d.shared is not None:
                        variates[d.shared] = v
                x = d.a + (d.b - d.a) * v if d.kind == "uniform" else d.a + d.b * v
            value = {"abs": x, "factor": base * x, "offset": base + x}[d.mode]
            if d.clip is not None:
                value = min(d.clip[1], max(d.clip[0], value))
            integer = d.name in SCHEMA and SCHEMA[d.name].kind is int
            out[d.name] = float(math.floor(value)) if integer else value
        return out

    def config(self, trial: int, draw: Mapping[str, float] | None = None) -> dict[str, Any]:
        """The validated flat config of one trial (base + overrides + draw).

        A waypoint path is built too, so a draw that cannot be joined is named here.
        """
        try:
            return trial_config(self.base, self.draw(trial) if draw is None else draw)
        except ConfigError as exc:
            raise CampaignError(f"trial {trial}: {exc}") from None


def trial_config(base: Mapping[str, Any], draw: Mapping[str, float]) -> dict[str, Any]:
    """The validated flat config of a campaign's (validated) base with one trial's draw;
    ConfigError naming the parameter (a waypoint list that cannot be joined included)."""
    values = dict(base)
    values.update(draw)
    folded = fold_indexed(values)
    changed = {INDEXED.match(k)["name"] if "[" in k else k for k in draw}
    cfg = validate_changes(base, {k: folded[k] for k in changed})
    cfg.update({k: v for k, v in base.items() if k.split(".")[0] in NAMESPACES3})
    if cfg["path.type"] == "waypoints":
        path_from_config(cfg)
    return cfg


def _resolve_base(base: Any, campaign_dir: Path) -> Path:
    if base in (None, "paper", "default"):
        return default_config_path()
    p = Path(str(base)).expanduser()
    if not p.is_absolute():
        for root in (campaign_dir, Path.cwd()):
            if (root / p).is_file():
                return (root / p).resolve()
    if not p.is_file():
        raise CampaignError(f"base: params file '{base}' not found (relative paths are taken "
                            f"from {campaign_dir}; use 'paper' for the paper's scenario)")
    return p.resolve()


def load_campaign(path: str | Path, *, trials: int | None = None, seed: int | None = None,
                  law: str | None = None, duration: float | None = None,
                  t_ss: float | None = None) -> Campaign:
    """Parse and check a campaign file; keyword arguments override the file's values."""
    path = Path(path)
    doc = read_yaml_mapping(path, "campaign file", error=CampaignError)
    unknown = sorted(set(doc) - KEYS)
    if unknown:
        raise CampaignError(f"campaign file '{path}': unknown key '{unknown[0]}' "
                            f"(allowed: {', '.join(sorted(KEYS))})")
    base_path = _resolve_base(doc.get("base"), path.resolve().parent)
    overrides = dict(doc.get("overrides") or {})
    origins = {k: f"campaign file '{path}': overrides" for k in overrides}
    dur = duration if duration is not None else doc.get("duration")
    if dur is not None:
        overrides["scenario.duration"] = dur
        origins["scenario.duration"] = ("--duration" if duration is not None
                                        else f"campaign file '{path}': duration")
    if t_ss is not None:
        overrides["scenario.t_ss"] = t_ss
        origins["scenario.t_ss"] = "--t-ss"
    if is_3d(read_params_file(base_path)):
        base = load_config3(base_path, overrides)
    else:
        base = load_params_file(base_path, overrides, origins)
    sc = scoring(base)
    base["scenario.t_ss"], clamped = steady_window(base["scenario.t_ss"],
                                                   base["scenario.duration"])
    seed_v = doc.get("seed", 0) if seed is None else seed
    n = doc.get("trials", 100) if trials is None else trials
    for key, v in (("seed", seed_v), ("trials", n)):
        if isinstance(v, bool) or not isinstance(v, int) or v < (0 if key == "seed" else 1):
            raise CampaignError(f"{key}: expected an integer >= {0 if key == 'seed' else 1}, "
                                f"got {v!r}")
    law_v = str(doc.get("law", "both" if sc.kind == "2d" else "all") if law is None else law)
    if law_v not in sc.law_sets:
        raise CampaignError(f"law: expected one of {', '.join(sc.law_sets)} for a "
                            f"{sc.kind.upper()} base, got {law_v!r}")
    params = doc.get("parameters") or {}
    if not isinstance(params, Mapping):
        raise CampaignError("parameters: expected a mapping of parameter name -> distribution")
    dists: list[Distribution] = []
    seen: dict[str, str] = {}
    for pattern, spec in params.items():
        elements = indexed_names(str(pattern), base)
        for name in elements if elements is not None else expand_names(str(pattern), base):
            if elements is not None:  # the element's base value, for draws and reports
                m = INDEXED.match(name)
                base[name] = float(base[m["name"]][int(m["index"])])
            if name in seen:
                raise CampaignError(f"parameters: '{name}' is set by both '{seen[name]}' "
                                    f"and '{pattern}'")
            seen[name] = str(pattern)
            dists.append(parse_distribution(name, spec))
    kinds: dict[str, str] = {}
    for d in dists:
        if d.shared is not None and kinds.setdefault(d.shared, d.kind) != d.kind:
            raise CampaignError(f"parameters.{d.name}: shared tag '{d.shared}' mixes "
                                "uniform and normal")
    camp = Campaign(name=str(doc.get("name", path.stem)), source=str(path),
                    base_path=str(base_path), base=base, seed=int(seed_v), n_trials=int(n),
                    laws=sc.law_sets[law_v], parameters=tuple(dists), overrides=overrides,
                    notes=(clamped,) if clamped else ())
    camp.config(0)  # fail early on a draw the schema rejects
    return camp
