"""`mapnav datagen OUT_DIR`: render grounding training (or benchmark) data from generated worlds."""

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
        seed_base: int = typer.Option(0, min=0, help="first world seed"),
        heldout: bool = typer.Option(False, "--heldout", help="val data: held-out world seeds, VAL phrasings, "
                                     "val split (the benchmark's TEST set is made by `mapnav bench grounding`)"),
        workers: int = typer.Option(2, min=1, help="worker processes"),
    ) -> None:
        """Make (image, instruction, heatmap label) shards; deterministic per seed, resumable."""
        from rich.console import Console

        from mapnav.robomap.datagen import HELDOUT_SEED_BASE, DatagenConfig, generate

        cfg = DatagenConfig(
            worlds=worlds, views_per_world=views, samples_per_view=samples_per_view,
            seed_base=seed_base + (HELDOUT_SEED_BASE if heldout else 0),
            phrasing_split="val" if heldout else "train", split="val" if heldout else "train",
        )
        counts = generate(out_dir, cfg, workers=workers)
        Console().print(
            f"datagen: {counts['shards']} shards ({counts['skipped']} already there), {counts['frames']} frames, "
            f"{counts['samples']} samples in {counts['seconds']} s -> {out_dir}"
        )
