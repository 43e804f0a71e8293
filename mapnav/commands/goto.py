"""`mapnav goto "INSTRUCTION"`: drive the robot to where the instruction says.

Exit codes (DESIGN.md): 0 reached, 2 bad input, 3 refused, 4 failed. `--json` prints one JSON object
on the last line of stdout.
"""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import typer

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


def run_goto(instruction: str, world: str, seed: int = 0, start: str | None = None, grounder: str = "robomap",
             planner: str = "rrtconnect", record: Path | None = None, max_time: float = 120.0, gui: bool = False,
             log=print, weights: Path | None = None) -> dict:
    """The whole command as a function tests can call: returns the JSON-ready result."""
    from mapnav.errors import MapnavError
    from mapnav.grounding import grounder_names, make_grounder, validate_instruction
    from mapnav.navigator import NavConfig, Navigator
    from mapnav.sim.env import SimEnv
    from mapnav.sim.world import load_world

    instruction = validate_instruction(instruction)
    if not (math.isfinite(max_time) and max_time > 0):
        raise MapnavError(f"--max-time must be a positive number of seconds, got {max_time}")
    from planners import PLANNERS

    if planner not in PLANNERS:
        raise MapnavError(f"unknown planner {planner!r}; valid planners: {', '.join(sorted(PLANNERS))}")
    if grounder not in grounder_names():
        raise MapnavError(f"unknown grounder {grounder!r}; valid grounders: {', '.join(grounder_names())}")
    if weights is not None and grounder == "oracle":
        raise MapnavError("--weights is for the learned grounders (robomap, point), not the oracle")
    w = load_world(world, seed)
    start_pose = parse_start(start)
    recorder = None
    with SimEnv(w, gui=gui) as env:
        env.reset(start_pose)
        start_pose = env.pose
        if grounder == "oracle":
            g = make_grounder("oracle", world=w, start=start_pose, frame_source=env.observe)
            g.spec_for(instruction)  # an instruction the oracle cannot parse fails here, before any output
        else:
            g = make_grounder(grounder, **({"weights": weights} if weights is not None else {}))
        cfg = NavConfig(planner=planner, max_time_s=max_time, seed=seed)
        understood = g.understand(instruction)
        if record is not None:
            from mapnav.replay import Recorder

            recorder = Recorder(record, name=f"goto {instruction!r} in {w.name}", instruction=instruction,
                                understood=understood.describe())
        try:
            nav = Navigator(env, g, cfg, observers=[recorder] if recorder is not None else [], log=log)
            log(f"goto: {instruction!r} in {w.name} from ({start_pose.x:.2f}, {start_pose.y:.2f}, "
                f"{start_pose.yaw:.2f}) with the {grounder} grounder, {planner} planner")
            log(f"understood: {understood.describe()}")
            result = nav.run(instruction)
        except BaseException as exc:
            if recorder is not None:
                recorder.close(keep=isinstance(exc, KeyboardInterrupt))
            raise
        if recorder is not None:
            recorder.close()
    out = result.to_json()
    out.update(instruction=instruction, world=w.name, seed=seed, planner=planner,
               start=list(start_pose.as_tuple()), understood=understood.to_dict())
    out["distance_to_region"] = _distance_to_region(instruction, w, start_pose, result)
    if record is not None:
        out["record"] = str(record)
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
        seed: int = typer.Option(0, help="seed for generated worlds and the planner"),
        start: str = typer.Option(None, help="start pose x,y,yaw (metres, radians); default: the world's"),
        grounder: str = typer.Option("robomap", help="robomap (the learned model) | point | oracle (ground truth, for measuring)"),
        planner: str = typer.Option("rrtconnect", help="OMPL planner: rrtconnect, rrtstar, informed_rrtstar, bitstar, prmstar"),
        record: Path = typer.Option(None, help="write a rerun recording (.rrd) of the run"),
        weights: Path = typer.Option(None, "--weights", help="RoboMAP checkpoint for robomap/point (default: the shipped model)"),
        max_time: float = typer.Option(120.0, help="simulated seconds before giving up"),
        gui: bool = typer.Option(False, "--gui", help="open the PyBullet window (needs a display)"),
        as_json: bool = typer.Option(False, "--json", help="print one JSON object as the last line of stdout"),
    ) -> None:
        """Drive to where the instruction says; exit 0 reached, 2 bad input, 3 refused, 4 failed."""
        log = (lambda m: print(m, file=sys.stderr)) if as_json else print
        out = run_goto(instruction, world, seed, start, grounder, planner, record, max_time, gui, log=log,
                       weights=weights)
        if as_json:
            print(json.dumps(out))
        else:
            goal = out["goal_xy"]
            print(f"{out['outcome']}: {out['reason']} (confidence {out['confidence']:.2f}, "
                  f"goal {goal}, driven {out['path_length']:.2f} m, fallbacks {len(out['fallbacks'])}, "
                  f"collisions {out['collisions']}, {out['sim_time_s']:.1f} s simulated, {out['wall_s']:.1f} s wall)")
        raise typer.Exit(EXIT_CODES[out["outcome"]])
