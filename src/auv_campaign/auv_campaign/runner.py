"""Campaign execution: trials split into chunks, run in-process, on local processes or Dask.

A chunk is (laws, trial indices, their draws, the base config); :func:`run_chunk` builds each
trial's config once and runs it under every law with the one closed loop of auv-offline
(auv_evaluation.closed_loop, compiled), or of auv-mission3d for a 3-D mission
(auv_campaign.scoring). Every trial's result depends only on its own config,
so results are identical for any split.
"""

from __future__ import annotations

import math
import multiprocessing as mp
import queue
import sys
import time
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Sequence, TextIO

from auv_campaign.sampling import Campaign, CampaignError, trial_config
from auv_campaign.scoring import Scoring, scoring
from auv_common.config import ConfigError
from auv_evaluation.closed_loop import COMPLETE, DIVERGED, ENDINGS
from auv_evaluation.metrics import spec_failures

MAX_CHUNK = 500  # trials per chunk: small enough to spread over the workers and report often


def auto_chunk_size(n_trials: int, workers: int = 1) -> int:
    """Trials per chunk: at most MAX_CHUNK, and at least four chunks per worker."""
    return max(1, min(MAX_CHUNK, math.ceil(n_trials / max(1, 4 * workers))))


@dataclass(frozen=True)
class Chunk:
    """Trials run under each of ``laws``; picklable (sent to processes and Dask workers)."""

    laws: tuple[str, ...]
    trials: tuple[int, ...]
    draws: tuple[dict[str, float], ...]
    base: dict[str, Any]


def trial_record(trial: int, law: str, draw: dict[str, float], metrics: dict[str, Any],
                 t_end: float, ending: str, sc: Scoring | None = None) -> dict[str, Any]:
    """One trial's record: its metrics, how it ended and its verdict against the bounds of
    its scoring (default: the paper's vehicle)."""
    sc = sc or scoring({"plant.model": "paper"})
    rec: dict[str, Any] = {"trial": trial, "law": law}
    rec.update({key: metrics[key] for key in sc.metrics})
    diverged = ending == ENDINGS[DIVERGED]
    rec["diverged"] = diverged
    rec["t_end"] = t_end
    rec["ending"] = ending
    fails = spec_failures(metrics, sc.bounds, sc.inclusive) \
        if all(math.isfinite(metrics[b]) for b in sc.bounds) \
        else [f"{b} = {metrics[b]}" for b in sc.bounds if not math.isfinite(metrics[b])]
    if diverged:
        fails = [f"diverged at t = {t_end:.2f} s", *fails]
    elif sc.must_complete and ending != ENDINGS[COMPLETE]:
        fails = [f"mission not ended at t = {t_end:.2f} s ({ending})", *fails]
    rec["spec_failures"] = fails
    rec["success"] = not fails
    rec["draw"] = dict(draw)
    return rec


def run_chunk(chunk: Chunk, progress: Callable[[int], None] | None = None
              ) -> list[dict[str, Any]]:
    """Run one chunk; one record per trial and law (trial, law, draw, metrics, verdict)."""
    steps = _steps_per_run(chunk.base)
    sc = scoring(chunk.base)
    out = []
    for k, draw in zip(chunk.trials, chunk.draws):
        try:
            cfg = trial_config(chunk.base, draw)
        except ConfigError as exc:
            raise CampaignError(f"trial {k}: {exc}") from None
        for law in chunk.laws:
            metrics, t_end, ending = sc.run(cfg, law)
            out.append(trial_record(k, law, draw, metrics, t_end, ending, sc))
        if progress is not None:
            progress(steps * len(chunk.laws))
    return out


def plan_chunks(campaign: Campaign, chunk_size: int | None = None,
                trials: Sequence[int] | None = None) -> list[Chunk]:
    """Chunks of at most ``chunk_size`` (default :func:`auto_chunk_size`) trials."""
    if chunk_size is None:
        chunk_size = auto_chunk_size(campaign.n_trials)
    if chunk_size < 1:
        raise CampaignError(f"--chunk-size must be >= 1, got {chunk_size}")
    idx = list(range(campaign.n_trials)) if trials is None else list(trials)
    draws = {k: campaign.draw(k) for k in idx}
    for k in idx[:1]:
        campaign.config(k, draws[k])
    return [Chunk(campaign.laws, part, tuple(draws[k] for k in part), campaign.base)
            for part in (tuple(idx[lo:lo + chunk_size])
                         for lo in range(0, len(idx), chunk_size))]


class ProgressBar:
    """A plain stderr progress bar over trial-steps; line updates when stderr is no TTY."""

    def __init__(self, total: int, label: str, stream: TextIO | None = None,
                 enabled: bool = True) -> None:
        self.total = max(1, total)
        self.done = 0
        self.label = label
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.t0 = time.perf_counter()
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self._last_draw = 0.0
        self._last_decile = -1

    def update(self, n: int) -> None:
        self.done = min(self.total, self.done + n)
        self.draw()

    def draw(self, final: bool = False) -> None:
        if not self.enabled:
            return
        now = time.perf_counter()
        frac = self.done / self.total
        if self.tty:
            if not final and now - self._last_draw < 0.2:
                return
            width = 30
            fill = int(width * frac)
            el = now - self.t0
            eta = el * (1 - frac) / frac if frac > 0 else float("nan")
            self.stream.write(f"\r{self.label} [{'#' * fill}{'.' * (width - fill)}] "
                              f"{100 * frac:5.1f}%  {el:6.1f} s  ETA {eta:6.1f} s ")
            if final:
                self.stream.write("\n")
        else:
            decile = int(10 * frac)
            if decile == self._last_decile:
                return
            self._last_decile = decile
            self.stream.write(f"{self.label}: {100 * frac:5.1f}% ({now - self.t0:.1f} s)\n")
        self._last_draw = now
        self.stream.flush()

    def close(self) -> None:
        self.done = self.total
        self.draw(final=True)


_QUEUE: Any = None


def _init_worker(q: Any) -> None:
    global _QUEUE
    _QUEUE = q


def _run_chunk_reporting(chunk: Chunk) -> list[dict[str, Any]]:
    return run_chunk(chunk, progress=lambda n: _QUEUE.put(n))


def _steps_per_run(base: dict[str, Any]) -> int:
    return int(round(float(base["scenario.duration"]) / float(base["sim.dt"])))


def _steps(chunk: Chunk) -> int:
    return _steps_per_run(chunk.base) * len(chunk.trials) * len(chunk.laws)


def execute(chunks: Sequence[Chunk], workers: int = 1, scheduler: str | None = None,
            progress: bool = True, stream: TextIO | None = None) -> list[dict[str, Any]]:
    """Run chunks in-process (workers=1), on local processes, or on a Dask scheduler.

    Returns the trial records sorted by (law order, trial).
    """
    total = sum(_steps(c) for c in chunks)
    where = (f"dask {scheduler}" if scheduler else
             "in-process" if workers <= 1 else f"{workers} processes")
    bar = ProgressBar(total, f"auv-campaign ({where})", stream, progress)
    results: list[list[dict[str, Any]]] = []
    if scheduler:
        results = _execute_dask(chunks, scheduler, bar)
    elif workers <= 1:
        for c in chunks:
            results.append(run_chunk(c, progress=bar.update))
    else:
        ctx = mp.get_context("spawn")
        q = ctx.Queue()
        with ProcessPoolExecutor(max_workers=workers, mp_context=ctx, initializer=_init_worker,
                                 initargs=(q,)) as pool:
            pending = {pool.submit(_run_chunk_reporting, c) for c in chunks}
            futures = list(pending)
            while pending:
                _, pending = wait(pending, timeout=0.2, return_when=FIRST_COMPLETED)
                _drain(q, bar)
            results = [f.result() for f in futures]
            _drain(q, bar)
    bar.close()
    order = {law: i for i, law in enumerate(dict.fromkeys(law for c in chunks
                                                          for law in c.laws))}
    records = [r for part in results for r in part]
    records.sort(key=lambda r: (order[r["law"]], r["trial"]))
    return records


def _drain(q: Any, bar: ProgressBar) -> None:
    while True:
        try:
            bar.update(q.get_nowait())
        except queue.Empty:
            return


def _execute_dask(chunks: Iterable[Chunk], scheduler: str, bar: ProgressBar
                  ) -> list[list[dict[str, Any]]]:
    try:
        from dask.distributed import Client, as_completed
    except ImportError:
        raise CampaignError("--scheduler needs dask.distributed, which is not installed: "
                            "pip install 'dask[distributed]' (and install auv_campaign on "
                            "the workers)") from None
    chunks = list(chunks)
    try:
        client = Client(scheduler, timeout=30)
    except (OSError, TimeoutError) as exc:
        raise CampaignError(f"--scheduler {scheduler}: cannot connect ({exc})") from None
    try:
        futures = client.map(run_chunk, chunks, pure=False)
        index = {f.key: i for i, f in enumerate(futures)}
        out: list[list[dict[str, Any]] | None] = [None] * len(chunks)
        for fut in as_completed(futures):
            i = index[fut.key]
            out[i] = fut.result()
            bar.update(_steps(chunks[i]))
        return [o for o in out if o is not None]
    finally:
        client.close()
