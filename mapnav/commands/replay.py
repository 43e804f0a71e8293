"""`mapnav replay FILE.rrd [--web]`: open a recording in the rerun viewer, or serve the web viewer.

Without --web the native viewer is spawned (it needs a display). With --web the recording is served
on loopback and the address printed; Ctrl-C stops the server. A missing or corrupt file: exit 2.
"""

from __future__ import annotations

from pathlib import Path

import typer


def register(app: typer.Typer) -> None:
    @app.command("replay")
    def replay_cmd(
        file: Path = typer.Argument(..., help="a .rrd recording (from `mapnav goto --record` or `mapnav eval --record`)"),
        web: bool = typer.Option(False, "--web", help="serve the web viewer on 127.0.0.1 instead of a window"),
        port: int = typer.Option(9090, help="web viewer HTTP port (--web); the data port is the next one"),
    ) -> None:
        """Open a recording: exit 0 when the viewer closes, 2 for a missing/corrupt file or no display."""
        from mapnav.replay import open_replay

        raise typer.Exit(open_replay(file, web=web, web_port=port, log=lambda m: print(m, flush=True)))
