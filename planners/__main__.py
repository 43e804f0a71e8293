"""Plan once over a costmap file, headless.

    python -m planners COSTMAP.npy --origin x0,y0 --resolution 0.05 --start x,y,yaw --goal x,y[,yaw]
        [--planner rrtconnect] [--space se2] [--time-budget S] [--iterations N] [--seed 0] [--cost-weight 1.0]
        [--out path.npy] [--astar]

Prints one JSON line with the result's figures; --out saves path_xyyaw [N, 3] as .npy.
Exit 0 solved, 1 not solved, 2 bad input.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np


def _floats(text: str, n: tuple[int, ...], what: str) -> tuple[float, ...]:
    try:
        values = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"{what} must be comma-separated numbers, got {text!r}") from None
    if len(values) not in n:
        raise argparse.ArgumentTypeError(f"{what} needs {' or '.join(map(str, n))} numbers, got {text!r}")
    return values


def main(argv: list[str] | None = None) -> int:
    from planners.registry import DEFAULT_PLANNER, PLANNERS
    from planners.spaces import SPACES

    parser = argparse.ArgumentParser(prog="python -m planners", description="Plan over a uint8 Nav2 costmap .npy")
    parser.add_argument("costmap", help="uint8 [H, W] .npy, row = y, column = x")
    parser.add_argument("--origin", required=True, type=lambda t: _floats(t, (2,), "--origin"), help="x0,y0 metres")
    parser.add_argument("--resolution", required=True, type=float, help="metres per cell")
    parser.add_argument("--start", required=True, type=lambda t: _floats(t, (3,), "--start"), help="x,y,yaw")
    parser.add_argument("--goal", required=True, type=lambda t: _floats(t, (2, 3), "--goal"), help="x,y[,yaw]")
    parser.add_argument("--planner", default=DEFAULT_PLANNER, help=f"one of: {', '.join(PLANNERS)}")
    parser.add_argument("--space", default="se2", help=f"one of: {', '.join(SPACES)}")
    parser.add_argument("--turning-radius", type=float, default=0.5, help="metres (reeds_shepp, dubins)")
    parser.add_argument("--time-budget", type=float, default=None, help="seconds: the watchdog when the search "
                        "is bounded by iterations (default 5), else the search's length (default 0.5)")
    parser.add_argument("--iterations", type=int, default=None, help="search iterations per restart "
                        "(default: the planner's own)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--cost-weight", type=float, default=1.0)
    parser.add_argument("--no-unknown", action="store_true", help="treat unknown cells (255) as blocked")
    parser.add_argument("--astar", action="store_true", help="also run grid A* and report its figures")
    parser.add_argument("--out", help="save path_xyyaw [N, 3] float64 here (.npy)")
    args = parser.parse_args(argv)

    from planners import GridCostmap, PlannerInputError, grid_astar, plan

    try:
        try:
            cost = np.load(args.costmap, allow_pickle=False)
        except (OSError, ValueError) as exc:
            raise PlannerInputError(f"cannot read costmap {args.costmap!r}: {exc}") from None
        costmap = GridCostmap(cost, args.origin, args.resolution, allow_unknown=not args.no_unknown)
        goal = args.goal if len(args.goal) == 3 else (*args.goal, None)
        result = plan(costmap, args.start, goal, planner=args.planner, space=args.space,
                      time_budget_s=args.time_budget, seed=args.seed, cost_weight=args.cost_weight,
                      turning_radius_m=args.turning_radius, iterations=args.iterations)
    except PlannerInputError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    summary = result.summary()
    if args.astar:
        summary["astar"] = grid_astar(costmap, args.start[:2], goal[:2], args.cost_weight).summary()
    if args.out and result.success:
        np.save(args.out, result.path)
        summary["out"] = args.out
    print(json.dumps(summary))
    return 0 if result.success else 1


if __name__ == "__main__":
    sys.exit(main())
