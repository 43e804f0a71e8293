"""`mapnav show WORLD [--seed N] --out view.png`: the start camera view and a top-down map of a world."""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command("show")
    def show_cmd(
        world: str = typer.Argument(..., help="World name (see `mapnav worlds`) or path to a world YAML file."),
        seed: int = typer.Option(0, "--seed", help="Seed for generated worlds (random-indoor, random-outdoor)."),
        out: Path = typer.Option(Path("view.png"), "--out", "-o", help="PNG file to write."),
    ) -> None:
        """Render the robot's start view beside a top-down map (walls, paths, objects, start, camera FOV)."""
        from mapnav.errors import MapnavError
        from mapnav.sim.show import save_show_png
        from mapnav.sim.catalogue import load_world

        if out.suffix.lower() != ".png":
            raise MapnavError(f"--out {out} must be a .png file")
        w = load_world(world, seed)
        path = save_show_png(w, out)
        typer.echo(f"wrote {path} ({w.name}: {len(w.objects)} objects)")
