"""`mapnav bench`: benchmarks. `mapnav bench grounding` scores RoboMAP on the held-out grounding set.

  mapnav bench grounding [--data DIR] [--weights FILE] [--ablation RUNS_DIR] [--json] [--max-samples N]
                         [--wording train] [--ground robomap,robomap-image,point,composed]

Without --data the held-out set (unseen world seeds x unseen phrasings, the settings of
data/grounding-bench) is generated once into $MAPNAV_CACHE or ~/.cache/mapnav/bench-grounding-v1.
Without --weights the shipped model is scored. --ablation scores every run under RUNS_DIR
(final.safetensors, else last.safetensors with a note). --json prints every figure as one JSON
object on the last line of stdout. --ground adds the ground benchmark (mapnav.benchmarks.ground): where
on the floor each named grounder's ground heatmap peaks, scored against the spec's whole region, per
relation, with the oracle's projected image region beside it. Other benchmarks join the same `bench` sub-app.
"""

from __future__ import annotations

import math
from pathlib import Path

import typer

bench_app = typer.Typer(help="Benchmarks: plain `mapnav bench` times the navigation loop per stage (ratios and "
                             "targets); `mapnav bench grounding` scores the RoboMAP model on held-out data.",
                        add_completion=False, invoke_without_command=True)


@bench_app.callback()
def _bench(
    ctx: typer.Context,
    json_out: bool = typer.Option(False, "--json", help="print all figures as one JSON object on the last line"),
    frames: int = typer.Option(10, "--frames", min=1, help="timed decisions per world (after one warm-up)"),
    worlds: str = typer.Option(None, "--worlds", help="comma list of worlds (default: sweepers,office,park,plaza)"),
    eval_episodes: int = typer.Option(4, "--eval-episodes", min=0,
                                      help="standard-suite episodes for the 1 vs 2 worker eval (0 skips it)"),
    goto: bool = typer.Option(True, "--goto/--no-goto", help="measure the peak RSS of a `mapnav goto` subprocess"),
    goto_max_time: float = typer.Option(20.0, "--goto-max-time", help="simulated seconds for that goto run"),
    planners: str = typer.Option(None, "--planners", help="comma list of planners to compare (default: all)"),
) -> None:
    """Time every stage of the navigation loop on the standard worlds and check the target ratios."""
    if ctx.invoked_subcommand is not None:
        return
    import json
    import sys

    from rich.console import Console

    from mapnav.benchmarks import loop

    names = tuple(w.strip() for w in worlds.split(",") if w.strip()) if worlds else loop.STANDARD_WORLDS
    planner_names = [p.strip() for p in planners.split(",") if p.strip()] if planners else None
    console = Console(stderr=json_out)
    result = loop.run_loop_benchmark(frames=frames, worlds=names, eval_episodes=eval_episodes, goto=goto,
                                     goto_max_time_s=goto_max_time, planner_names=planner_names,
                                     log=lambda m: print(m, file=sys.stderr))
    for table in _loop_tables(result):
        console.print(table)
    if json_out:
        typer.echo(json.dumps(_finite(result), allow_nan=False, default=str))


_STAGES = (("render", "camera render (env.observe, 224 x 224)"), ("grounding", "grounding (predict, batch 1)"),
           ("projection", "projection to the ground (vectorised)"), ("costmap_update", "map update (costmap, named objects)"),
           ("candidates", "goal candidates"), ("reachable", "reachability check"),
           ("grid_build", "planner grid build (GridCostmap)"), ("planning", "planning (navigator: grid + plan)"),
           ("control_step", "control step (follower + env.step)"), ("decision", "decision (frame -> plan)"))


def _ms(x) -> str:
    return "-" if x is None else f"{x:.2f}"


def _loop_tables(r: dict):
    from rich.table import Table

    worlds = r["worlds"]
    t = Table(title=f"loop stages, median ms per decision ({r['frames']} frames per world; model: {r['model']}; "
                    f"load avg {r['load_avg_1m'][0]}-{r['load_avg_1m'][1]} on {r['cpu_count']} CPUs)")
    t.add_column("stage")
    t.add_column("all worlds", justify="right")
    for w in worlds:
        t.add_column(w["world"], justify="right")
    f = r["figures"]
    for key, label in _STAGES:
        t.add_row(label, _ms(f.get(f"{key}_ms")), *[_ms(w["stages_ms"][key]) for w in worlds])
    t.add_row("projection, per-pixel Python loop (reference)", _ms(f["projection_loop_ms"]),
              *[_ms(w["projection_loop_ms"]) for w in worlds])
    tm = r["timing"]
    t.add_row("model forward (timing(), interleaved with render)", _ms(tm["forward_ms"]), style="dim")
    if "stream_ms" in tm:
        t.add_row("ground stream forward (same rounds)", _ms(tm["stream_ms"]), style="dim")
    t.add_row("AHD decoder / bilinear decoder (same features)",
              f"{_ms(tm['ahd_decoder_ms'])} / {_ms(tm['bilinear_decoder_ms'])}", style="dim")
    t.add_row("AHD decoder share of the model forward", f"{100 * tm['ahd_share_of_forward']:.1f} %", style="dim")
    p = Table(title="planners on the navigator's costmap after the decisions (goal: best candidate)")
    for col in ("world", "planner", "success", "length m", "/ A*", "ms"):
        p.add_column(col, justify="left" if col in ("world", "planner") else "right")
    for w in worlds:
        for row in w["planners"]:
            ratio = row["length_over_astar"]
            p.add_row(w["world"], row["planner"], "yes" if row["success"] else "no", _ms(row["length_m"]),
                      "-" if ratio is None else f"{ratio:.3f}", f"{row['planning_ms']:.1f}")
    g = Table(title="targets (ratios measured side by side in this run)")
    for col in ("target", "value", "limit", "status"):
        g.add_column(col, justify="left" if col == "target" else "right")
    for row in r["targets"]:
        style = {"pass": "green", "miss": "red"}.get(row["status"], "yellow")
        g.add_row(row["what"], "-" if row["value"] is None else f"{row['value']:.3f}", f"{row['op']} {row['limit']:g}",
                  f"[{style}]{row['status']}[/{style}]")
    extra = []
    if r["goto"] is not None:
        g = r["goto"]
        rtf = "-" if g["real_time_factor"] is None else f"{g['real_time_factor']:.2f}x real time"
        extra.append(f"goto peak RSS {g['peak_rss_bytes'] / 1e9:.3f} GB ({g['weights']}, outcome "
                     f"{g['outcome']}, {g['wall_s']} s wall; {g['sim_time_s']} s simulated in "
                     f"{g['episode_wall_s']} s of episode wall: {rtf})")
    if r["eval"] is not None:
        e = r["eval"]
        extra.append(f"eval of {len(e['episodes'])} episode(s) with {e['grounder']}: {e['wall_1_worker_s']} s on 1 "
                     f"worker, {e['wall_2_workers_s']} s on 2 ({e['speedup']:.2f}x); "
                     f"{e['episodes_per_min_1_worker']:.1f} / {e['episodes_per_min_2_workers']:.1f} episodes per "
                     f"minute; peak RSS {e['peak_rss_1_worker_bytes'] / 1e9:.2f} / "
                     f"{e['peak_rss_2_workers_bytes'] / 1e9:.2f} GB (process tree)")
    return [t, p, g, *extra]


def _finite(obj):
    """NaN (an empty group) -> None, so --json prints strict JSON."""
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _finite(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_finite(v) for v in obj]
    return obj


def _pct(x: float) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.1f}"


def _relation_table(m: dict, title: str):
    from rich.table import Table

    t = Table(title=title)
    for col in ("relation", "n", "peak in region %", "mass in region %", "false refusals %", "refusal acc %"):
        t.add_column(col, justify="left" if col == "relation" else "right", no_wrap=col == "relation")
    for rel, r in m["per_relation"].items():
        t.add_row(rel, str(r["n"]), _pct(r["peak_in_region"]), _pct(r["mass_in_region"]), _pct(r["false_refusal"]), "")
    o, a = m["overall"], m["absent"]
    t.add_row("absent", str(a["n"]), "", "", "", _pct(a["refusal_acc"]), style="italic")
    t.add_row("overall (present)", str(o["n"]), _pct(o["peak_in_region"]), _pct(o["mass_in_region"]),
              _pct(o["false_refusal"]), "", style="bold")
    return t


def _ground_table(gm: dict, title: str):
    from rich.table import Table

    t = Table(title=title)
    names = list(gm["grounders"])
    t.add_column("relation", no_wrap=True)
    for n in names:
        t.add_column(f"{n} %", justify="right")
    rels = sorted({r for g in gm["grounders"].values() for r in g["per_relation"]})
    for rel in rels:
        t.add_row(rel, *[_pct(gm["grounders"][n]["per_relation"].get(rel, {}).get("peak_in_region")) for n in names])
    t.add_row("overall (present)", *[_pct(gm["grounders"][n]["overall"]["peak_in_region"]) for n in names],
              style="bold")
    t.add_row("refusal acc (absent)", *[_pct(gm["grounders"][n]["absent"]["refusal_acc"]) for n in names],
              style="italic")
    t.add_row("false refusals (present)", *[_pct(gm["grounders"][n]["overall"]["false_refusal"]) for n in names],
              style="italic")
    return t


def _ablation_table(rows: list[dict]):
    from rich.table import Table

    t = Table(title="ablation: peak in region, mass in region, refusal acc (absent), false refusals (present)")
    for col in ("run", "decoder", "loss", "fusion", "peak %", "mass %", "refuse %", "false ref %", "fwd ms",
                "checkpoint"):
        t.add_column(col, justify="right" if "%" in col or "ms" in col else "left", no_wrap=col == "run")
    for r in rows:
        if r.get("checkpoint") is None:
            t.add_row(r["run"], *[""] * 8, r["note"])
            continue
        t.add_row(r["run"], r["decoder"], r["loss"], r["fusion"], _pct(r["peak_in_region"]), _pct(r["mass_in_region"]),
                  _pct(r["refusal_acc"]), _pct(r["false_refusal"]), f"{r['forward_ms']:.1f}", r["label"])
    return t


def _timing_table(tm: dict):
    from rich.table import Table

    t = Table(title=f"timing (batch 1, 224 x 224, {tm['threads']} threads, {tm['repeats']} interleaved rounds)")
    t.add_column("what")
    t.add_column("median ms", justify="right")
    t.add_column("min ms", justify="right")
    t.add_row("model forward (whole model + sigmoid)", f"{tm['forward_ms']:.2f}", f"{tm['forward_min_ms']:.2f}")
    t.add_row(f"PyBullet render of one frame ({tm['world']})", f"{tm['render_ms']:.2f}", f"{tm['render_min_ms']:.2f}")
    t.add_row("forward / render", f"{tm['forward_over_render']:.2f}x", "")
    if "stream_ms" in tm:
        t.add_row("ground stream forward (one view's grid)", f"{tm['stream_ms']:.2f}", f"{tm['stream_min_ms']:.2f}")
        t.add_row("(forward + ground stream) / render", f"{tm['forward_with_stream_over_render']:.2f}x", "")
    t.add_row("backbone only", f"{tm['backbone_ms']:.2f}", "")
    t.add_row("AHD decoder", f"{tm['ahd_decoder_ms']:.3f}", f"{tm['ahd_decoder_min_ms']:.3f}")
    t.add_row("bilinear decoder (same features)", f"{tm['bilinear_decoder_ms']:.3f}",
              f"{tm['bilinear_decoder_min_ms']:.3f}")
    t.add_row("AHD / bilinear (decoder only)", f"{tm['ahd_over_bilinear']:.2f}x", "")
    precision = "bf16" if tm["image_bf16"] else "fp32"
    if tm["stream_bf16"] is not None:
        precision += f", ground stream {'bf16' if tm['stream_bf16'] else 'fp32'}"
    t.caption = f"image model {precision}; OpenMP wait: {tm['openmp_wait']}"
    return t


def _understanding_table(m: dict, title: str):
    from rich.table import Table

    t = Table(title=title)
    for c in ("relation", "n", "relation %", "referent %"):
        t.add_column(c, justify="left" if c == "relation" else "right")
    for rel, v in m["per_relation"].items():
        t.add_row(rel, str(v["samples"]), _pct(v["relation"]), _pct(v["referent"]))
    t.add_row("overall", str(m["samples"]), _pct(m["relation"]), _pct(m["referent"]))
    return t


@bench_app.command("grounding")
def grounding_cmd(
    data: Path = typer.Option(None, "--data", help="shard directory to score (default: the cached held-out set)"),
    weights: Path = typer.Option(None, "--weights", help="checkpoint .safetensors (default: the shipped model)"),
    ablation: Path = typer.Option(None, "--ablation", help="directory of training runs to compare"),
    json_out: bool = typer.Option(False, "--json", help="print all figures as one JSON object on the last line"),
    max_samples: int = typer.Option(None, "--max-samples", min=1, help="score an evenly spaced subset"),
    split: str = typer.Option("val", help="the manifest split to score"),
    repeats: int = typer.Option(20, min=1, help="timing repeats (median)"),
    wording: str = typer.Option("as_is", help="as_is, or train: re-word every instruction with a TRAIN "
                                "template of its spec (what held-out wording costs)"),
    as_worded: bool = typer.Option(False, "--as-worded", help="give the image model the words as said, not the "
                                   "text side's understanding (the conditioning calibrated on val)"),
    text_samples: int = typer.Option(2000, "--text-samples", min=1, help="TEST-worded sentences for the "
                                     "text-only understanding table"),
    text_only: bool = typer.Option(False, "--text-only", help="print only the text side's understanding of "
                                   "TEST-worded sentences (seconds; no images are scored)"),
    threads: int = typer.Option(2, min=1, help="torch threads for scoring (1 is faster on a crowded CPU)"),
    ground: str = typer.Option("", "--ground", help="comma list of grounders for the ground benchmark (e.g. "
                               "robomap,robomap-image,point,composed; the oracle row is always added); "
                               "'' skips it"),
) -> None:
    """Peak-in-region, heatmap mass and refusal accuracy per relation, ablation rows, and timing."""
    import contextlib
    import json
    import sys

    from rich.console import Console

    from mapnav.errors import MapnavError
    from mapnav.robomap import benchmark as bm
    from mapnav.robomap.grounder import SHIPPED_WEIGHTS

    console = Console()
    if text_only:
        from mapnav.robomap.understanding import TextUnderstanding, score, template_texts

        understanding = TextUnderstanding()
        test_texts = template_texts("test", text_samples, seed=0)
        understood = score(lambda pairs: understanding.understand_many([t for t, _ in pairs]), test_texts)
        console.print(_understanding_table(understood, f"Text-only understanding on {len(test_texts)} TEST-worded "
                                                       "sentences"))
        if json_out:
            typer.echo(json.dumps({"text_side": str(understanding.weights), "understanding": understood}))
        return
    if data is None:
        with contextlib.redirect_stdout(sys.stderr):  # the datagen progress bar must not mix with --json
            data = bm.heldout_data_dir(progress=True)
    elif not Path(data).is_dir():
        raise MapnavError(f"benchmark data directory not found: {data}")
    result: dict = {"data": str(data), "split": split}

    from mapnav.robomap.text import TextEncoder

    encoder = TextEncoder()
    weights_path = Path(weights) if weights is not None else SHIPPED_WEIGHTS
    if weights is None and not SHIPPED_WEIGHTS.is_file() and ablation is not None:
        result["model"] = None
        console.print(f"[yellow]no shipped weights at {SHIPPED_WEIGHTS}: scoring the ablation runs only[/yellow]")
    else:
        if not weights_path.is_file():
            hint = " (train and ship it: mapnav train configs/train/sim-small.yaml)" if weights is None else ""
            raise MapnavError(f"RoboMAP weights not found at {weights_path}{hint}")
        from mapnav.robomap.grounder import RobomapGrounder
        from mapnav.robomap.understanding import score, template_texts

        grounder = RobomapGrounder(weights=weights_path, text_encoder=encoder, conditioning=not as_worded)
        model = grounder.model
        test_texts = template_texts("test", text_samples, seed=0)
        understood = score(lambda pairs: grounder.understanding.understand_many([t for t, _ in pairs]), test_texts)
        console.print(_understanding_table(understood, f"Text-only understanding on {len(test_texts)} TEST-worded "
                                                       "sentences"))
        metrics = bm.evaluate_grounding(grounder, data, split=split, max_samples=max_samples, progress=True,
                                        wording=wording, threads=threads)
        threshold, source = metrics["threshold"], metrics["threshold_source"]
        metrics["conditioning"] = grounder.conditioning
        tm = bm.timing(model, repeats=repeats, stream=grounder.stream)
        result.update({"weights": str(weights_path), "metrics": metrics, "timing": tm, "understanding": understood})
        words = "" if wording == "as_is" else f", {wording} wording"
        console.print(_relation_table(metrics, f"RoboMAP grounding: {weights_path.name} on {data} ({split}{words})"))
        console.print(f"refusal threshold {threshold:.2f} ({source}); accuracy (present peak hits + absent "
                      f"refusals) {_pct(metrics['accuracy'])} % of {metrics['samples']} samples")
        console.print(_timing_table(tm))
    if ground:
        from mapnav.benchmarks.ground import ROBOMAP_ROWS, evaluate_ground, projected, robomap_rows
        from mapnav.grounding import make_grounder

        names = [n.strip() for n in ground.split(",") if n.strip()]
        kw = {} if weights is None else {"weights": weights_path}
        fns = {}
        if set(names) <= set(ROBOMAP_ROWS):  # one image model, each heatmap computed once for every row
            base = make_grounder("robomap", **kw)
            composed = make_grounder("composed", **kw, text_encoder=base.text) if "composed" in names else None
            rows = robomap_rows(base, composed)
            fns = {n: rows[n] for n in names}
        else:
            for name in names:
                g = make_grounder(name, **kw)
                fns[name] = (projected(g), g.refuse_threshold)
        gm = evaluate_ground(fns, data, split=split, max_samples=max_samples, progress=True)
        result["ground"] = gm
        console.print(_ground_table(gm, f"ground benchmark: argmax of the ground heatmap in the spec's region "
                                        f"({gm['samples']} samples, {gm['views']} views of {data})"))
    if ablation is not None:
        rows = bm.ablation_table(bm.run_dirs_under(ablation), data_dir=data, max_samples=max_samples,
                                 text_encoder=encoder, repeats=max(5, repeats // 2), progress=True)
        result["ablation"] = rows
        console.print(_ablation_table(rows))
    if json_out:
        typer.echo(json.dumps(_finite(result), allow_nan=False, default=str))


def register(app: typer.Typer) -> None:
    app.add_typer(bench_app, name="bench")
