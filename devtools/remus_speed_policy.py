"""The REMUS 100 campaign's draws under an oracle speed policy: what following currents need.

usage: .venv/bin/python devtools/remus_speed_policy.py [--seed S] [--trials N]
           [--gain F ...] [--bias B] [--set NAME=VALUE ...] [--workers W] [--law robust]

For each trial of ``examples/remus/robustness.yaml`` (its own draw: coefficients, current,
noise) runs the closed loop of auv-offline with ``guidance.U_d`` (and ``initial.u``) raised to
``U_d + F * max(0, c)``, c [m/s] the drawn current's component along the path (positive: with
the vehicle; the path runs north), and prints the success rate against the REMUS 100 targets
per gain and per band of c. F = 0 is the campaign as it is (its rate equals auv-campaign's of
the same seed); F = 1 holds the speed through the water at U_d in a following current; F > 1
flies faster through the water than U_d. ``--set`` overrides a parameter of every trial (e.g.
``guidance.delta_z=8``); ``--bias B`` [m/s] gives the policy c + B instead of c (a current
measured with a constant error).

The policy reads the **true** current of the draw: no node measures it (the suite's DVL gives
the speed over ground), so this is an upper bound on what a speed policy can give, not a
controller. docs/remus100.md, "Campaign".
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

from auv_campaign.runner import trial_record
from auv_campaign.sampling import Campaign, load_campaign, trial_config
from auv_evaluation.closed_loop import run_metrics

CAMPAIGN = Path(__file__).resolve().parents[1] / "examples" / "remus" / "robustness.yaml"
BANDS = ((-0.5, -0.3), (-0.3, -0.1), (-0.1, 0.1), (0.1, 0.2), (0.2, 0.3), (0.3, 0.5))


def along_path_current(cfg: dict) -> float:
    """m/s, the current's component toward north (the tanh path's direction)."""
    return float(cfg["current.speed"]) * math.cos(float(cfg["current.direction"]))


def one_trial(args: tuple[Campaign, int, float, float, str, dict[str, float]]
              ) -> tuple[int, float, bool]:
    """(trial, along-path current, success) of trial k under gain F, the policy's current
    off by ``bias`` [m/s]."""
    camp, k, gain, bias, law, sets = args
    draw = camp.draw(k)
    cfg = {**trial_config(camp.base, draw), **sets}
    c = along_path_current(cfg)
    cfg["guidance.U_d"] = float(cfg["guidance.U_d"]) + gain * max(0.0, c + bias)
    cfg["initial.u"] = cfg["guidance.U_d"]
    metrics, t_end, ending = run_metrics(cfg, law)
    rec = trial_record(k, law, draw, metrics, t_end, ending, str(cfg["plant.model"]))
    return k, c, bool(rec["success"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=None, help="the campaign file's by default")
    ap.add_argument("--trials", type=int, default=1000)
    ap.add_argument("--gain", type=float, nargs="+", default=[0.0, 1.0, 2.0, 3.0])
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--bias", type=float, default=0.0, help="m/s, the policy's current error")
    ap.add_argument("--law", default="robust")
    ap.add_argument("--set", nargs="+", default=[], metavar="NAME=VALUE")
    a = ap.parse_args()
    camp = load_campaign(CAMPAIGN, trials=a.trials, seed=a.seed)
    sets = {}
    for item in a.set:
        name, _, value = item.partition("=")
        if name not in camp.base:
            ap.error(f"--set {item}: no parameter {name!r}")
        sets[name] = float(value)
    print(f"{CAMPAIGN.name}, seed {camp.seed}, {a.trials} trials, law {a.law}, set {sets}, "
          f"bias {a.bias:g} m/s")
    with ProcessPoolExecutor(a.workers) as pool:
        for gain in a.gain:
            jobs = [(camp, k, gain, a.bias, a.law, sets) for k in range(a.trials)]
            res = list(pool.map(one_trial, jobs, chunksize=20))
            ok = sum(r[2] for r in res)
            bands = []
            for lo, hi in BANDS:
                sel = [r for r in res if lo <= r[1] < hi]
                bands.append(f"{lo:+.1f}..{hi:+.1f}: {sum(r[2] for r in sel)}/{len(sel)}")
            print(f"F = {gain:g}: {ok}/{a.trials} = {100.0 * ok / a.trials:.1f} %   "
                  + "   ".join(bands))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
