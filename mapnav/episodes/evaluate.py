"""Run a suite: one task per episode on a backend (mapnav.backends: local worker processes or Ray), each
result appended to DIR/episodes.jsonl at once by this process alone.

Workers are separate processes (each its own PyBullet client; torch limited to one thread when there
are several). Every row is written, flushed and fsynced as soon as its episode finishes, so an
interrupted run loses nothing, and a re-run with the same DIR skips the (grounder, id) pairs already
there when they were run with the same weights on the same episode content (mapnav.episodes.resume;
anything else stops the run, and `fresh` starts over). summary.json covers every grounder in the
results file. Results do not depend on the worker count or the backend: each episode's run depends only
on the episode. On Ray the model weights and the text encoder's files travel through the object store.
"""

from __future__ import annotations

import json
import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from mapnav.backends import LocalBackend, SharedFiles, TaskFailed, TasksFailed
from mapnav.episodes.suite import Episode, Suite
from mapnav.fileio import ensure_dir, write_text_atomic

RESULTS_FILE = "episodes.jsonl"
SUMMARY_FILE = "summary.json"
REPORT_FILE = "report.md"


@dataclass(frozen=True)
class _Task:
    episode: Episode
    grounder: str
    time_limit_s: float
    record_path: Path | None
    plot_path: Path | None
    weights: Path | None = None  # checkpoint for the learned grounders (None: the shipped one)
    nav: Any = None  # mapnav.nav.config.NavConfig (None: the defaults); the episode sets time limit and seed


_WORKER: dict = {}  # per worker process: grounder cache and torch thread count (set by _init_worker)
WEIGHTS_FILES = "weights"  # names of the shared file sets a learned grounder reads
TEXT_FILES = "text"
WORKER_DIED = ("an eval worker process died (killed or out of memory); the finished episodes are kept: "
               "run the same command again to resume")


def _init_worker(threads: int, learned: bool) -> None:
    if learned:  # torch costs seconds to import: only workers that run a learned grounder pay for it
        import torch

        torch.set_num_threads(threads)
    _WORKER.update(cache={}, threads=threads)


def _run_task(task: _Task, files: dict[str, Path]) -> dict:
    """One episode; `files` holds the folders of the shared weights and text encoder (see model_files)."""
    from mapnav.episodes.runner import run_episode

    weights = task.weights
    if weights is not None and WEIGHTS_FILES in files:
        weights = files[WEIGHTS_FILES] / weights.name
    return run_episode(task.episode, task.grounder, task.time_limit_s, cache=_WORKER.setdefault("cache", {}),
                       threads=_WORKER.get("threads", 2), record_path=task.record_path, plot_path=task.plot_path,
                       weights=weights, text_model_dir=files.get(TEXT_FILES), nav=task.nav)


def model_files(grounders: list[str], weights: Path | None) -> SharedFiles:
    """The files a learned grounder reads: the checkpoint (its .safetensors, .json and the pins beside
    them) and the text encoder's model folder; nothing for the oracle alone."""
    learned = [g for g in grounders if g != "oracle"]
    if not learned:
        return {}
    from mapnav.robomap.model import PINS_FILE, config_path_for
    from mapnav.robomap.text import default_model_dir, model_file_names

    w = _resolved_weights(learned[0], weights)
    names = [w.name, config_path_for(w).name] + ([PINS_FILE] if (w.parent / PINS_FILE).is_file() else [])
    return {WEIGHTS_FILES: (w.parent, names), TEXT_FILES: (default_model_dir(), model_file_names())}


def _resolved_weights(grounder: str, weights: Path | None) -> Path | None:
    """The checkpoint a learned grounder loads (the shipped one unless --weights); None for the oracle."""
    if grounder == "oracle":
        return None
    if weights is not None:
        return Path(weights)
    from mapnav.robomap.grounder import SHIPPED_WEIGHTS

    return SHIPPED_WEIGHTS


def read_results(path: Path) -> list[dict]:
    """Rows of a results file; a torn last line (a kill mid-write) is ignored."""
    rows = []
    if not path.is_file():
        return rows
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            rows.append(json.loads(line))
        except json.JSONDecodeError:
            continue
    return rows


def _append(fh, row: dict) -> None:
    fh.write(json.dumps(row, sort_keys=True) + "\n")
    fh.flush()
    os.fsync(fh.fileno())


def make_results_dir(path: Path) -> None:
    ensure_dir(path, "results directory")


class _Terminated(Exception):
    """SIGTERM arrived: stop the workers like Ctrl-C does."""


def run_suite(suite: Suite, grounders: list[str], out: Path, workers: int = 1, record: bool = False,
              progress: bool = True, log=print, weights: Path | None = None, fresh: bool = False,
              backend=None, nav=None) -> dict:
    """Run every (grounder, episode) not yet in out/episodes.jsonl (with these weights and this episode
    content; `fresh` first removes what an earlier run wrote); write summary, report, plots.

    backend: a mapnav.backends backend (default: local, `workers` processes). Episodes whose task failed
    after its retry (Ray) are listed in the summary's "task_failures" and not written: a re-run retries them."""
    from mapnav.episodes.plots import plot_success_by_relation
    from mapnav.episodes.report import summarise, write_report
    from mapnav.episodes.resume import episode_sha256, finished_keys, nav_sha256, weights_sha256

    make_results_dir(out)
    results = out / RESULTS_FILE
    if fresh:
        clear_results(out)
    weights_by_grounder = {g: weights_sha256(g, weights) for g in grounders}
    episode_hashes = {ep.id: episode_sha256(ep, suite.time_limit(ep)) for ep in suite.episodes}
    done_rows = read_results(results)
    nav_hash = nav_sha256(nav)
    done = finished_keys(done_rows, suite, weights_by_grounder, results, nav_hash)  # a mismatch stops here, nothing written
    # A torn last line from a killed run would corrupt the next append: rewrite the good rows first.
    if results.is_file() and len(done_rows) != len(results.read_text(encoding="utf-8").splitlines()):
        write_text_atomic(results, "".join(json.dumps(r, sort_keys=True) + "\n" for r in done_rows))
    backend = backend if backend is not None else LocalBackend(workers, WORKER_DIED)
    log(f"eval: {len(suite.episodes)} episode(s) from {suite.path} with {', '.join(grounders)}; "
        f"{backend.describe()}; results in {out}")

    def fingerprinted(row: dict) -> dict:
        return {**row, "weights_sha256": weights_by_grounder[row["grounder"]],
                "episode_sha256": episode_hashes[row["id"]], **({"nav_sha256": nav_hash} if nav_hash else {})}
    tasks = []
    for g in grounders:
        for ep in suite.episodes:
            if (g, ep.id) in done:
                continue
            rec = out / "rrd" / g / f"{ep.id}.rrd" if record else None
            if rec is not None:
                make_results_dir(rec.parent)
            tasks.append(_Task(ep, g, suite.time_limit(ep), rec, out / "plots" / g / f"{ep.id}.png",
                               _resolved_weights(g, weights), nav))
    skipped = len(grounders) * len(suite.episodes) - len(tasks)
    if skipped:
        log(f"eval: {skipped} episode(s) already in {results}, {len(tasks)} to run")
    t0 = time.perf_counter()
    previous = signal.getsignal(signal.SIGTERM)

    def on_term(signum, frame):
        raise _Terminated()

    signal.signal(signal.SIGTERM, on_term)
    failed: list[dict] = []
    try:
        with results.open("a", encoding="utf-8") as fh:
            _run_tasks(tasks, backend, lambda row: _append(fh, fingerprinted(row)), progress, suite.name, weights,
                       failed.append)
    except _Terminated:
        raise KeyboardInterrupt from None
    finally:
        signal.signal(signal.SIGTERM, previous)
    wall = time.perf_counter() - t0
    rows = read_results(results)  # every grounder in the file (all checked against this suite above)
    summary = summarise(rows, suite.name, wall_s=wall if tasks else None, workers=workers)
    summary["ran"] = len(tasks) - len(failed)
    summary["backend"] = backend.name
    summary["task_failures"] = failed
    summary["weights_sha256"] = {r["grounder"]: r["weights_sha256"] for r in rows}
    write_text_atomic(out / SUMMARY_FILE, json.dumps(summary, indent=2) + "\n")
    write_report(out / REPORT_FILE, summary)
    plot_success_by_relation(out / "plots" / "success_by_relation.png",
                             {g: s["by_relation"] for g, s in summary["grounders"].items()})
    return summary


def clear_results(out: Path) -> None:
    """Remove what a run writes into `out` (results, summary, report, plots, recordings); nothing else."""
    import shutil

    for name in (RESULTS_FILE, SUMMARY_FILE, REPORT_FILE):
        (out / name).unlink(missing_ok=True)
    for name in ("plots", "rrd"):
        if (out / name).is_dir():
            shutil.rmtree(out / name)


def _run_tasks(tasks: list[_Task], backend, emit, progress: bool, label: str, weights: Path | None,
               on_failed) -> None:
    from contextlib import closing

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
        TimeRemainingColumn

    bar = Progress(TextColumn(f"eval {label}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("ETA"), TimeRemainingColumn(), TextColumn("{task.description}"),
                   disable=not progress, transient=False)
    with bar:
        job = bar.add_task("", total=len(tasks))
        if not tasks:
            return
        learned = any(t.grounder != "oracle" for t in tasks)
        results = backend.map(_run_task, tasks, shared=model_files([t.grounder for t in tasks], weights),
                              worker_init=(_init_worker, (1, learned)))
        with closing(results):
            for i, row in results:
                t = tasks[i]
                if isinstance(row, TaskFailed):
                    on_failed({"grounder": t.grounder, "id": t.episode.id, "error": row.error})
                    bar.update(job, advance=1, description=f"{t.grounder}/{t.episode.id} TASK FAILED")
                    continue
                emit(row)
                mark = "ok" if row["success"] else "FAIL"
                bar.update(job, advance=1, description=f"{row['grounder']}/{row['id']} {mark}")


def raise_if_failed(summary: dict) -> None:
    """Exit 1 naming the episodes whose task failed after its retry (the rest are written)."""
    failed = summary.get("task_failures") or []
    if failed:
        first = failed[0]
        raise TasksFailed(f"{len(failed)} episode task(s) failed after a retry (first: {first['grounder']}/"
                          f"{first['id']}: {first['error']}); the others are written: run the same command "
                          "again to retry them")
