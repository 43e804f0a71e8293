"""The `mapnav` command line: a thin layer over library calls.

Each command lives in `mapnav/commands/<name>.py` and registers itself on the Typer app. Bad input
raises `MapnavError`, which becomes one line on stderr and exit code 2 (no traceback).
"""

from __future__ import annotations

import importlib
import os
import sys

import typer

from mapnav.errors import MapnavError

COMMANDS = ("worlds", "show", "goto", "ground", "datagen", "train", "bench", "eval", "replay")

app = typer.Typer(
    name="mapnav",
    help="Language-guided navigation: RoboMAP heatmaps -> costmap -> OMPL -> a diff-drive robot in PyBullet.",
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_enable=False,
)


def _register_commands() -> None:
    for name in COMMANDS:
        try:
            module = importlib.import_module(f"mapnav.commands.{name}")
        except ModuleNotFoundError as exc:
            if exc.name == f"mapnav.commands.{name}":
                continue  # command not built yet
            raise
        module.register(app)


_register_commands()


def _print_version(value: bool) -> None:
    """`mapnav --version`: the installed distribution's version (what pip installed, not the tree's)."""
    if not value:
        return
    from importlib.metadata import PackageNotFoundError, version

    try:
        print(f"mapnav {version('mapnav')}")
    except PackageNotFoundError:
        raise MapnavError("mapnav is not installed (running from a source tree): pip install -e . or a wheel") from None
    raise typer.Exit(0)


@app.callback()
def _root(
    show_version: bool = typer.Option(False, "--version", is_eager=True, callback=_print_version,
                                      help="print the installed mapnav version and exit"),
) -> None:
    """Language-guided navigation: RoboMAP heatmaps -> costmap -> OMPL -> a diff-drive robot in PyBullet."""


def fail(message: str, code: int = 2) -> None:
    """Print one line to stderr and exit."""
    print(f"mapnav: error: {' '.join(str(message).split())}", file=sys.stderr)
    raise SystemExit(code)


def _click_types(name: str) -> tuple[type, ...]:
    """click's exception class `name` from click itself and from typer's bundled copy, where present."""
    import click

    modules = [click.exceptions]
    try:
        from typer._click import exceptions as bundled

        modules.append(bundled)
    except ImportError:
        pass
    return tuple(t for t in (getattr(m, name, None) for m in modules) if isinstance(t, type))


# torch's OpenMP threads sleep between parallel regions instead of spinning (libgomp reads this when
# torch loads, so it is set before any command imports torch; a value the user set is kept): on a CPU
# shared with other processes a spinning thread holds the core its sibling in the same forward needs.
OMP_WAIT_POLICY = "PASSIVE"


def main(argv: list[str] | None = None) -> None:
    os.environ.setdefault("OMP_WAIT_POLICY", OMP_WAIT_POLICY)
    try:
        rv = app(args=argv, standalone_mode=False)
        if rv == 130:  # typer turns KeyboardInterrupt into Exit(130): say so on stderr, once
            print("mapnav: interrupted", file=sys.stderr)
        if isinstance(rv, int) and rv != 0:  # typer.Exit(code) returns its code in this mode
            raise SystemExit(rv)
    except MapnavError as exc:
        fail(str(exc), exc.exit_code)
    except SystemExit:
        raise
    except KeyboardInterrupt:
        print("mapnav: interrupted", file=sys.stderr)
        raise SystemExit(130) from None
    except Exception as exc:  # click's usage errors carry their own exit code
        # typer bundles its own copy of click (typer._click); recognise both.
        if isinstance(exc, _click_types("Abort")):
            print("mapnav: interrupted", file=sys.stderr)
            raise SystemExit(130) from None
        if isinstance(exc, _click_types("NoArgsIsHelpError")):
            app(args=["--help"], standalone_mode=False)
            raise SystemExit(0) from None
        if isinstance(exc, _click_types("ClickException")):
            fail(exc.format_message(), 2)
        raise
    else:
        return None


if __name__ == "__main__":
    main()
