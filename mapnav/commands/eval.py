"""`mapnav eval SUITE`: run a suite of scripted episodes and report success, SPL, refusals.

SUITE is a path to an episode YAML file or a shipped suite name in configs/eval (smoke, standard,
fallback). Results go to --out (default runs/eval/<suite>): episodes.jsonl (one row per finished
episode, written at once; a re-run skips finished ones when they ran with the same weights on the same
episode content, exits 2 naming a row that did not, and --fresh starts over), summary.json (every
grounder in episodes.jsonl), report.md, plots/, and with
--record one .rrd per episode in rrd/. Exit 0 when the suite ran (whatever the success rate), 2 on
bad input, 1 when an episode's task failed after its retry (--backend ray; the summary lists them).
--backend ray runs one Ray task per episode (on a cluster at --address or RAY_ADDRESS, else on a Ray
started here with --workers CPUs); this process alone writes the results.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import typer


def parse_grounders(text: str) -> list[str]:
    from mapnav.errors import MapnavError
    from mapnav.grounding import grounder_names

    names = [n.strip() for n in text.split(",") if n.strip()]
    if not names:
        raise MapnavError("--grounder needs at least one name (robomap, point, oracle or a comma list)")
    valid = grounder_names()
    for n in names:
        if n not in valid:
            raise MapnavError(f"unknown grounder {n!r}; valid grounders: {', '.join(valid)}")
    if len(set(names)) != len(names):
        raise MapnavError(f"--grounder lists a grounder twice: {text!r}")
    return names


def run_eval(suite: str, grounder: str = "robomap", workers: int = 1, out: Path | None = None,
             record: bool = False, progress: bool = True, log=print, weights: Path | None = None,
             fresh: bool = False, backend: str = "local", address: str | None = None,
             config: Path | None = None) -> dict:
    """The whole command as a function tests can call: returns the summary."""
    from mapnav.backends import BACKENDS, make_backend
    from mapnav.episodes.evaluate import WORKER_DIED, make_results_dir, run_suite
    from mapnav.episodes.suite import load_suite
    from mapnav.errors import MapnavError

    if workers < 1:
        raise MapnavError(f"--workers must be at least 1, got {workers}")
    if backend not in BACKENDS:
        raise MapnavError(f"unknown backend {backend!r}; valid backends: {', '.join(BACKENDS)}")
    names = parse_grounders(grounder)
    if weights is not None and all(n == "oracle" for n in names):
        raise MapnavError("--weights is for the learned grounders (robomap, point), not the oracle")
    nav = None
    if config is not None:
        from mapnav.nav.config import load_nav_config

        nav = load_nav_config(config)  # a bad file fails before the suite loads (exit 2, file:line)
    s = load_suite(suite)
    out = out if out is not None else Path("runs") / "eval" / s.name
    if out.exists() and not out.is_dir():
        raise MapnavError(f"--out {out} exists and is not a directory")
    if any(n != "oracle" for n in names):
        from mapnav.grounding import make_grounder

        for n in names:  # fail fast (exit 2, one line) when the weights are missing, before any worker starts
            if n != "oracle":
                make_grounder(n, threads=1, **({"weights": weights} if weights is not None else {}))
    make_results_dir(out)  # an unwritable --out fails before anything is printed
    with make_backend(backend, workers, address, WORKER_DIED) as engine:  # a bad --address fails here
        return run_suite(s, names, out, workers=workers, record=record, progress=progress, log=log,
                         weights=weights, fresh=fresh, backend=engine, nav=nav)


def register(app: typer.Typer) -> None:
    @app.command("eval")
    def eval_cmd(
        suite: str = typer.Argument(..., help="episode YAML file, or a shipped suite: smoke, standard, fallback"),
        grounder: str = typer.Option("robomap", help="robomap | point | oracle, or a comma list to compare"),
        workers: int = typer.Option(1, help="worker processes (each its own simulator); with --backend ray and no address, the CPUs of the Ray started here"),
        out: Path = typer.Option(None, help="results directory (default runs/eval/<suite>); re-runs resume "
                                 "when the weights and episodes match, else exit 2"),
        fresh: bool = typer.Option(False, "--fresh", help="remove OUT's earlier results and start over"),
        record: bool = typer.Option(False, "--record", help="write one rerun .rrd per episode to OUT/rrd/"),
        config: Path = typer.Option(None, "--config", help="navigation settings YAML (see configs/nav/default.yaml); "
                                    "each episode's time limit and seed apply on top"),
        weights: Path = typer.Option(None, "--weights", help="RoboMAP checkpoint for robomap/point (default: the shipped model)"),
        as_json: bool = typer.Option(False, "--json", help="print the summary as one JSON object on the last line"),
        backend: str = typer.Option("local", help="local (worker processes) | ray (one Ray task per episode)"),
        address: str = typer.Option(None, help="Ray cluster HOST:PORT (default: RAY_ADDRESS, else a Ray started "
                                               "here with --workers CPUs)"),
    ) -> None:
        """Run a suite of episodes; exit 0 when it ran, 2 on bad input, 1 when episode tasks failed."""
        from mapnav.episodes.evaluate import raise_if_failed
        from mapnav.episodes.report import comparison_table

        log = (lambda m: print(m, file=sys.stderr))
        summary = run_eval(suite, grounder, workers, out, record, progress=sys.stderr.isatty() or not as_json,
                           log=log, weights=weights, fresh=fresh, backend=backend, address=address, config=config)
        if as_json:
            print(json.dumps(summary))
        else:
            print("\n".join(comparison_table(summary)))
        raise_if_failed(summary)
