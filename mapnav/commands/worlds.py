"""`mapnav worlds`: list the worlds (shipped files and seeded generators)."""

from __future__ import annotations

import typer


def register(app: typer.Typer) -> None:
    @app.command("worlds")
    def worlds_cmd() -> None:
        """List the worlds: hand-made files (name, kind, objects) and the seeded generators."""
        from rich.console import Console
        from rich.table import Table

        from mapnav.sim.generators import GENERATORS
        from mapnav.sim.catalogue import DEFAULT_WORLD, world_files
        from mapnav.sim.world import load_world_file

        table = Table(title="mapnav worlds")
        for col in ("name", "kind", "objects", "description"):
            table.add_column(col)
        for name, path in world_files().items():
            w = load_world_file(path)
            label = f"{name} (default)" if name == DEFAULT_WORLD else name
            table.add_row(label, w.kind, str(len(w.objects)), w.description)
        for name, gen in sorted(GENERATORS.items()):
            table.add_row(name, "generated", "--seed N", (gen.__doc__ or "").strip().splitlines()[0])
        Console().print(table)
