"""`mapnav datagen OUT_DIR`: render grounding training (or val / benchmark / regression) data from generated worlds.

  mapnav datagen DIR --worlds 300 --views 24                 # train: world seeds 0 ..
  mapnav datagen DIR --worlds 20 --views 10 --use val        # val split: seeds 1,000,000 .., VAL phrasings
  mapnav datagen DIR --worlds 40 --views 10 --use benchmark  # the benchmark set: seeds 1,001,000 .., TEST phrasings

--seed-base counts from the start of the use's seed range (mapnav.tasks.seeds); worlds that would reach
into another use's range are an error. --heldout is --use val.

--backend ray renders one Ray task per shard (on a cluster at --address or RAY_ADDRESS, else on a Ray
started here with --workers CPUs); this process alone writes the shards and the manifest, in order.
Exit 1 when a shard's task failed after its retry (the others are written).
"""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command("datagen")
    def datagen_cmd(
        out_dir: Path = typer.Argument(..., help="directory for manifest.json and shard_NNNNN.npz"),
        worlds: int = typer.Option(200, min=1, help="worlds per generator (random-indoor, random-outdoor)"),
        views: int = typer.Option(24, min=1, help="camera views per world"),
        samples_per_view: int = typer.Option(4, min=1, help="instructions per view"),
        seed_base: int = typer.Option(0, min=0, help="first world seed, counted from the start of the use's range"),
        use: str = typer.Option(None, "--use", help="whose world seeds: train (default), val, benchmark, regression"),
        heldout: bool = typer.Option(False, "--heldout", help="the same as --use val (the benchmark's TEST set is "
                                     "made by `mapnav bench grounding`)"),
        flat_at: bool = typer.Option(False, "--flat-at", help="\"at\" instructions for flat areas too (\"at the lawn\"), "
                                     "as well as for solid objects"),
        far_views: float = typer.Option(0.0, min=0.0, max=1.0, help="share of views facing an object from far "
                                        "(4 m indoors, 8 m outdoors, or more): far, small instances"),
        min_object_pixels: int = typer.Option(None, min=1, help="pixels an object needs in a view to be named "
                                              "there (default 150)"),
        workers: int = typer.Option(2, min=1, help="worker processes; with --backend ray and no address, the "
                                                    "CPUs of the Ray started here"),
        backend: str = typer.Option("local", help="local (worker processes) | ray (one Ray task per shard)"),
        address: str = typer.Option(None, help="Ray cluster HOST:PORT (default: RAY_ADDRESS, else a Ray started "
                                               "here with --workers CPUs)"),
    ) -> None:
        """Make (image, instruction, heatmap label) shards; deterministic per seed, resumable."""
        from rich.console import Console

        from mapnav.backends import TasksFailed, make_backend
        from mapnav.errors import MapnavError
        from mapnav.robomap.datagen import MIN_OBJECT_PIXELS, PHRASINGS_OF_USE, DatagenConfig, generate
        from mapnav.tasks.seeds import seed_range

        if heldout and use not in (None, "val"):
            raise MapnavError(f"--heldout means --use val; it cannot be combined with --use {use}")
        use = use or ("val" if heldout else "train")
        if use not in PHRASINGS_OF_USE:
            raise MapnavError(f"--use must be one of train, val, benchmark, regression; got {use!r}")
        cfg = DatagenConfig(
            worlds=worlds, views_per_world=views, samples_per_view=samples_per_view,
            seed_base=seed_range(use).start + seed_base, use=use, phrasing_split=PHRASINGS_OF_USE[use],
            split="train" if use == "train" else "val", flat_at=flat_at,
            far_views=far_views, min_object_pixels=min_object_pixels or MIN_OBJECT_PIXELS,
        )
        with make_backend(backend, workers, address) as engine:
            counts = generate(out_dir, cfg, workers=workers, backend=engine)
        Console().print(
            f"datagen: {counts['shards']} shards ({counts['skipped']} already there), {counts['frames']} frames, "
            f"{counts['samples']} samples in {counts['seconds']} s -> {out_dir}"
        )
        if counts["failed"]:
            f = counts["failed"][0]
            raise TasksFailed(f"{len(counts['failed'])} shard task(s) failed after a retry (first: shard "
                              f"{f['shard']}: {f['error']}); the other shards are written: run the same command "
                              "again to make the missing ones")
