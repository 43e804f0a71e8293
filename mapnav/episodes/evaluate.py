"""Run a suite: episodes across worker processes, each result appended to DIR/episodes.jsonl at once.

Workers are spawned processes (each its own PyBullet client; torch limited to one thread when there
are several). Every row is written, flushed and fsynced as soon as its episode finishes, so an
interrupted run loses nothing, and a re-run with the same DIR skips the (grounder, id) pairs already
there when they were run with the same weights on the same episode content (mapnav.episodes.resume;
anything else stops the run, and `fresh` starts over). summary.json covers every grounder in the
results file. Results do not depend on the worker count: each episode's run depends only on the episode.
"""

from __future__ import annotations

import json
import os
import signal
import time
from dataclasses import dataclass
from pathlib import Path

from mapnav.episodes.suite import Episode, Suite
from mapnav.errors import MapnavError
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


_WORKER: dict = {}  # per worker process: grounder cache and torch thread count (set by _init_worker)


def _init_worker(threads: int, learned: bool) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # the parent handles Ctrl-C and terminates the pool
    if learned:  # torch costs seconds to import: only workers that run a learned grounder pay for it
        import torch

        torch.set_num_threads(threads)
    _WORKER.update(cache={}, threads=threads)


def _run_task(task: _Task) -> dict:
    from mapnav.episodes.runner import run_episode

    return run_episode(task.episode, task.grounder, task.time_limit_s, cache=_WORKER.setdefault("cache", {}),
                       threads=_WORKER.get("threads", 2), record_path=task.record_path, plot_path=task.plot_path,
                       weights=task.weights)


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


class WorkerDied(MapnavError):
    """A worker process ended without finishing its episode: one line on stderr, exit 1 (not bad input)."""

    exit_code = 1


class _Terminated(Exception):
    """SIGTERM arrived: stop the workers like Ctrl-C does."""


def run_suite(suite: Suite, grounders: list[str], out: Path, workers: int = 1, record: bool = False,
              progress: bool = True, log=print, weights: Path | None = None, fresh: bool = False) -> dict:
    """Run every (grounder, episode) not yet in out/episodes.jsonl (with these weights and this episode
    content; `fresh` first removes what an earlier run wrote); write summary, report, plots."""
    from mapnav.episodes.plots import plot_success_by_relation
    from mapnav.episodes.report import summarise, write_report
    from mapnav.episodes.resume import episode_sha256, finished_keys, weights_sha256

    make_results_dir(out)
    results = out / RESULTS_FILE
    if fresh:
        clear_results(out)
    weights_by_grounder = {g: weights_sha256(g, weights) for g in grounders}
    episode_hashes = {ep.id: episode_sha256(ep, suite.time_limit(ep)) for ep in suite.episodes}
    done_rows = read_results(results)
    done = finished_keys(done_rows, suite, weights_by_grounder, results)  # a mismatch stops here, nothing written
    # A torn last line from a killed run would corrupt the next append: rewrite the good rows first.
    if results.is_file() and len(done_rows) != len(results.read_text(encoding="utf-8").splitlines()):
        write_text_atomic(results, "".join(json.dumps(r, sort_keys=True) + "\n" for r in done_rows))
    log(f"eval: {len(suite.episodes)} episode(s) from {suite.path} with {', '.join(grounders)}; {workers} worker(s); "
        f"results in {out}")

    def fingerprinted(row: dict) -> dict:
        return {**row, "weights_sha256": weights_by_grounder[row["grounder"]],
                "episode_sha256": episode_hashes[row["id"]]}
    tasks = []
    for g in grounders:
        for ep in suite.episodes:
            if (g, ep.id) in done:
                continue
            rec = out / "rrd" / g / f"{ep.id}.rrd" if record else None
            if rec is not None:
                make_results_dir(rec.parent)
            tasks.append(_Task(ep, g, suite.time_limit(ep), rec, out / "plots" / g / f"{ep.id}.png", weights))
    skipped = len(grounders) * len(suite.episodes) - len(tasks)
    if skipped:
        log(f"eval: {skipped} episode(s) already in {results}, {len(tasks)} to run")
    t0 = time.perf_counter()
    previous = signal.getsignal(signal.SIGTERM)

    def on_term(signum, frame):
        raise _Terminated()

    signal.signal(signal.SIGTERM, on_term)
    try:
        with results.open("a", encoding="utf-8") as fh:
            _run_tasks(tasks, workers, lambda row: _append(fh, fingerprinted(row)), progress, suite.name)
    except _Terminated:
        raise KeyboardInterrupt from None
    finally:
        signal.signal(signal.SIGTERM, previous)
    wall = time.perf_counter() - t0
    rows = read_results(results)  # every grounder in the file (all checked against this suite above)
    summary = summarise(rows, suite.name, wall_s=wall if tasks else None, workers=workers)
    summary["ran"] = len(tasks)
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


def _run_tasks(tasks: list[_Task], workers: int, emit, progress: bool, label: str) -> None:
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, \
        TimeRemainingColumn

    bar = Progress(TextColumn(f"eval {label}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                   TextColumn("ETA"), TimeRemainingColumn(), TextColumn("{task.description}"),
                   disable=not progress, transient=False)
    with bar:
        job = bar.add_task("", total=len(tasks))

        def finished(row: dict) -> None:
            emit(row)
            mark = "ok" if row["success"] else "FAIL"
            bar.update(job, advance=1, description=f"{row['grounder']}/{row['id']} {mark}")

        if not tasks:
            return
        if workers <= 1:
            _init_threads_in_process()
            for t in tasks:
                finished(_run_task(t))
            return
        import multiprocessing as mp
        from concurrent.futures import ProcessPoolExecutor, as_completed
        from concurrent.futures.process import BrokenProcessPool

        # concurrent.futures, not multiprocessing.Pool: a worker that dies (killed, out of memory) breaks
        # the executor and is reported, where Pool would wait forever for the lost task.
        ex = ProcessPoolExecutor(max_workers=min(workers, len(tasks)), mp_context=mp.get_context("spawn"),
                                 initializer=_init_worker,
                                 initargs=(1, any(t.grounder != "oracle" for t in tasks)))
        try:
            for fut in as_completed([ex.submit(_run_task, t) for t in tasks]):
                finished(fut.result())
        except BrokenProcessPool:
            _stop_executor(ex)
            raise WorkerDied("an eval worker process died (killed or out of memory); the finished episodes "
                             "are kept: run the same command again to resume") from None
        except BaseException:
            _stop_executor(ex)
            raise
        ex.shutdown(wait=True)


def _stop_executor(ex) -> None:
    """Cancel what has not started and end the workers now (Ctrl-C must not wait for running episodes)."""
    procs = list((getattr(ex, "_processes", None) or {}).values())
    ex.shutdown(wait=False, cancel_futures=True)
    for proc in procs:
        if proc.is_alive():
            proc.terminate()
    for proc in procs:
        proc.join(timeout=5)


def _init_threads_in_process() -> None:
    _WORKER.setdefault("cache", {})
    _WORKER.setdefault("threads", 2)
