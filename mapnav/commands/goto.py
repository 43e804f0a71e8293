"""`mapnav goto "INSTRUCTION"`: drive the robot to where the instruction says.

Exit codes: 0 reached, 2 bad input, 3 refused, 4 failed. `--json` prints one JSON object
on the last line of stdout.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, field, replace
from pathlib import Path

from typing import TYPE_CHECKING

import typer

if TYPE_CHECKING:
    from mapnav.nav.config import NavConfig

EXIT_CODES = {"reached": 0, "refused": 3, "failed": 4}


def parse_start(text: str | None):
    """'x,y,yaw' (metres, radians) -> Pose2D; None -> None (the world's start)."""
    from mapnav.errors import MapnavError
    from mapnav.geometry import Pose2D

    if text is None:
        return None
    parts = text.replace(" ", "").split(",")
    try:
        vals = [float(p) for p in parts]
    except ValueError:
        vals = []
    if len(vals) != 3:
        raise MapnavError(f"--start must be x,y,yaw (metres, radians), got {text!r}")
    if not all(math.isfinite(v) for v in vals):
        raise MapnavError(f"--start {text!r} has a NaN or infinite value")
    return Pose2D(*vals)


def _default_nav() -> "NavConfig":
    from mapnav.nav.config import NavConfig

    return NavConfig()


@dataclass(frozen=True)
class GotoRequest:
    """Everything `mapnav goto` runs with. `nav.seed` is also the generated world's seed."""

    instruction: str
    world: str = "sweepers"  # a world name (`mapnav worlds`) or a world YAML file
    start: str | None = None  # "x,y,yaw" (metres, radians); None: the world's start
    grounder: str = "robomap"
    weights: Path | None = None  # RoboMAP checkpoint for robomap/point (None: the shipped model)
    record: Path | None = None  # rerun recording (.rrd)
    gui: bool = False
    nav: "NavConfig" = field(default_factory=_default_nav)


def nav_config_for(config: Path | None = None, **overrides) -> "NavConfig":
    """The navigation config: `config` (a YAML file, see configs/nav/default.yaml) or the defaults,
    with the CLI flags that were given (not None) on top."""
    from mapnav.errors import MapnavError
    from mapnav.nav.config import NavConfig, load_nav_config

    nav = load_nav_config(config) if config is not None else NavConfig()
    max_time = overrides.get("max_time_s")
    if max_time is not None and not (math.isfinite(max_time) and max_time > 0):
        raise MapnavError(f"--max-time must be a positive number of seconds, got {max_time}")
    given = {k: v for k, v in overrides.items() if v is not None}
    return replace(nav, **given) if given else nav


def run_goto(request: GotoRequest, log=print) -> dict:
    """The whole command as a function tests can call: returns the JSON-ready result."""
    from mapnav.errors import MapnavError
    from mapnav.grounding import grounder_names, make_grounder, validate_instruction
    from mapnav.navigator import Navigator
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    req = request
    cfg = req.nav
    instruction = validate_instruction(req.instruction)
    grounder = req.grounder
    if grounder not in grounder_names():
        raise MapnavError(f"unknown grounder {grounder!r}; valid grounders: {', '.join(grounder_names())}")
    if req.weights is not None and grounder == "oracle":
        raise MapnavError("--weights is for the learned grounders (robomap, point), not the oracle")
    w = load_world(req.world, cfg.seed)
    start_pose = parse_start(req.start)
    recorder = None
    with SimEnv(w, gui=req.gui) as env:
        env.reset(start_pose)
        start_pose = env.pose
        if grounder == "oracle":
            g = make_grounder("oracle", world=w, start=start_pose, frame_source=env.observe)
            g.spec_for(instruction)  # an instruction the oracle cannot parse fails here, before any output
        else:
            g = make_grounder(grounder, **({"weights": req.weights} if req.weights is not None else {}))
        understood = g.understand(instruction)
        if req.record is not None:
            from mapnav.replay import Recorder

            recorder = Recorder(req.record, name=f"goto {instruction!r} in {w.name}", instruction=instruction,
                                understood=understood.describe())
        try:
            nav = Navigator(env, g, cfg, observers=[recorder] if recorder is not None else [], log=log)
            log(f"goto: {instruction!r} in {w.name} from ({start_pose.x:.2f}, {start_pose.y:.2f}, "
                f"{start_pose.yaw:.2f}) with the {grounder} grounder, {cfg.planner} planner")
            log(f"understood: {understood.describe()}")
            result = nav.run(instruction)
        except BaseException as exc:
            if recorder is not None:
                recorder.close(keep=isinstance(exc, KeyboardInterrupt))
            raise
        if recorder is not None:
            recorder.close()
    out = result.to_json()
    out.update(instruction=instruction, world=w.name, seed=cfg.seed, planner=cfg.planner,
               start=list(start_pose.as_tuple()), understood=understood.to_dict())
    out["distance_to_region"] = _distance_to_region(instruction, w, start_pose, result)
    if req.record is not None:
        out["record"] = str(req.record)
    return out


def _distance_to_region(instruction, world, start, result):
    """Metres from the final pose to the goal spec's true region, when the wording names a known spec.

    Evaluation only (the simulator's truth never feeds a decision)."""
    from mapnav.tasks.phrasings import parse
    from mapnav.tasks.regions import evaluate

    spec = parse(instruction)
    if spec is None or not result.trajectory:
        return None
    region = evaluate(spec, world, start)
    if not region.present or region.empty:
        return None
    _, x, y, _ = result.trajectory[-1]
    return round(region.distance_to(x, y), 3)


def register(app: typer.Typer) -> None:
    @app.command("goto")
    def goto_cmd(
        instruction: str = typer.Argument(..., help='where to go, e.g. "free space between the sweepers"'),
        world: str = typer.Option("sweepers", help="world name (see `mapnav worlds`) or a world YAML file"),
        seed: int = typer.Option(None, help="seed for generated worlds and the planner (default: the config's, 0)"),
        start: str = typer.Option(None, help="start pose x,y,yaw (metres, radians); default: the world's"),
        grounder: str = typer.Option("robomap", help="robomap (the learned model) | point | oracle (ground truth, for measuring)"),
        planner: str = typer.Option(None, help="OMPL planner: rrtconnect (default), rrtstar, informed_rrtstar, bitstar, prmstar"),
        config: Path = typer.Option(None, "--config", help="navigation settings YAML (see configs/nav/default.yaml); flags override it"),
        record: Path = typer.Option(None, help="write a rerun recording (.rrd) of the run"),
        weights: Path = typer.Option(None, "--weights", help="RoboMAP checkpoint for robomap/point (default: the shipped model)"),
        max_time: float = typer.Option(None, help="simulated seconds before giving up (default: the config's, 120)"),
        gui: bool = typer.Option(False, "--gui", help="open the PyBullet window (needs a display)"),
        as_json: bool = typer.Option(False, "--json", help="print one JSON object as the last line of stdout"),
    ) -> None:
        """Drive to where the instruction says; exit 0 reached, 2 bad input, 3 refused, 4 failed."""
        log = (lambda m: print(m, file=sys.stderr)) if as_json else print
        nav = nav_config_for(config, planner=planner, max_time_s=max_time, seed=seed)
        out = run_goto(GotoRequest(instruction, world, start, grounder, weights, record, gui, nav), log=log)
        if as_json:
            print(json.dumps(out))
        else:
            goal = out["goal_xy"]
            print(f"{out['outcome']}: {out['reason']} (confidence {out['confidence']:.2f}, "
                  f"goal {goal}, driven {out['path_length']:.2f} m, fallbacks {len(out['fallbacks'])}, "
                  f"collisions {out['collisions']}, {out['sim_time_s']:.1f} s simulated, {out['wall_s']:.1f} s wall)")
        raise typer.Exit(EXIT_CODES[out["outcome"]])
