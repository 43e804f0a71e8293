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


# torch's OpenMP threads wait for the next parallel region by spinning briefly (GOMP_SPINCOUNT spins, tens
# of microseconds: the gaps between the ops of one forward), then sleep. libgomp's default (300,000
# spins) holds a core its sibling in the same forward needs when the CPU is shared: 1,203 ms for one
# view's grounding against 105 ms on 1 thread. Sleeping at once (OMP_WAIT_POLICY=PASSIVE) avoids that,
# but wakes a thread for every op: on a quiet 2-core EPYC the image model and ground stream took
# 10.6-11.7 + 8.9-9.8 ms against 6.2-7.2 + 3.9-4.8 ms with 1,000 spins. On a busy CPU the spins are the
# cost: with a load average of 4-5 on 2 cores they took 33.7-35.7 + 25.1-25.7 ms against 11.8-21.9 +
# 7.4-13.0 ms sleeping at once. So a command started while the load average reaches the cores it may
# use sleeps at once, otherwise it spins briefly. libgomp reads this when torch loads, so it is set
# before any command imports torch; a wait policy or spin count the user set is kept.
GOMP_SPINCOUNT = "1000"


def _usable_cores() -> int:
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else (os.cpu_count() or 1)


def _set_openmp_wait() -> None:
    if "OMP_WAIT_POLICY" in os.environ or "GOMP_SPINCOUNT" in os.environ:
        return
    if os.getloadavg()[0] >= _usable_cores():
        os.environ["OMP_WAIT_POLICY"] = "PASSIVE"
    else:
        os.environ["GOMP_SPINCOUNT"] = GOMP_SPINCOUNT


def main(argv: list[str] | None = None) -> None:
    _set_openmp_wait()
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
