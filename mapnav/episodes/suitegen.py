"""Write a suite with another suite's relation mix on fresh generated worlds (how configs/eval/dev.yaml is made).

    python -m mapnav.episodes.suitegen standard --first-seed 3000001 --split val --out configs/eval/dev.yaml

For every episode of the source suite (its goal spec and expect), the generated world of the same
kind (indoor, outdoor) is tried seed by seed from `first_seed`, its own start pose taken, until the
episode validates there (a reachable goal region for a reach, none for a refusal); at most
EPISODES_PER_WORLD episodes share one world. Instructions are worded by the `split` templates.
Deterministic for the same arguments. Why: the suite used for tuning must not share worlds with the
suite that is reported, and must ask for the same mix of relations.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from mapnav.episodes.suite import Episode, Suite, check_episode_in_world, load_suite
from mapnav.errors import MapnavError

EPISODES_PER_WORLD = 4
MAX_SEEDS = 2000  # per kind, before giving up on an episode no generated world can hold


def mirror_episodes(source: Suite, first_seed: int, split: str) -> list[Episode]:
    """Episodes with `source`'s (goal, expect) list, each in a generated world from first_seed on."""
    from mapnav.sim.catalogue import load_world
    from mapnav.tasks.phrasings import phrase

    pending: dict[str, list[Episode]] = {"indoor": [], "outdoor": []}
    for ep in source.episodes:
        pending[load_world(ep.world, ep.seed).kind].append(ep)
    out: list[Episode] = []
    worlds: dict = {}
    for kind, todo in pending.items():
        generator = f"random-{kind}"
        seed = first_seed
        while todo:
            if seed - first_seed > MAX_SEEDS:
                raise MapnavError(f"no {generator} world from seed {first_seed} holds episode {todo[0].id!r}")
            world = load_world(generator, seed)
            placed: list[Episode] = []
            for ep in list(todo):
                if len(placed) == EPISODES_PER_WORLD:
                    break
                rng = np.random.default_rng([seed, len(out) + len(placed)])
                relation = ep.spec.relation
                slug = "-".join([relation, *ep.spec.objects]).replace("_", "-") if relation else ep.id
                cand = Episode(id=f"{generator}-{seed}-{slug}", world=generator, seed=seed,
                               start=tuple(round(v, 3) for v in world.start), instruction=phrase(ep.spec, rng, split),
                               goal=dict(ep.goal), expect=ep.expect, max_time=ep.max_time)
                if any(p.id == cand.id for p in placed):
                    continue
                try:
                    check_episode_in_world(cand, generator, worlds)
                except MapnavError:
                    continue
                placed.append(cand)
                todo.remove(ep)
            out.extend(placed)
            seed += 1
    return sorted(out, key=lambda e: e.id)


def suite_yaml(episodes: list[Episode], description: str, max_time: float) -> str:
    rows = [{k: v for k, v in e.model_dump(mode="json").items() if not (k == "max_time" and v is None)}
            for e in episodes]
    for r in rows:
        r["start"] = list(r["start"])
    return yaml.safe_dump({"description": description, "max_time": max_time, "episodes": rows},
                          sort_keys=False, default_flow_style=None, width=120)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m mapnav.episodes.suitegen", description=__doc__.splitlines()[0])
    parser.add_argument("source", help="suite name or file whose relation mix to copy")
    parser.add_argument("--first-seed", type=int, required=True, help="first generated-world seed")
    parser.add_argument("--split", default="val", choices=("train", "val", "test"), help="phrasing templates")
    parser.add_argument("--out", type=Path, required=True)
    args = parser.parse_args(argv)
    try:
        source = load_suite(args.source)
        episodes = mirror_episodes(source, args.first_seed, args.split)
    except MapnavError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    seeds = sorted({e.seed for e in episodes})
    description = (f"{args.out.stem} suite (for tuning): {source.name}'s relation mix on generated worlds, seeds "
                   f"{seeds[0]}-{seeds[-1]}, {args.split} phrasings; made by python -m mapnav.episodes.suitegen "
                   f"{source.name} --first-seed {args.first_seed} --split {args.split}")
    args.out.write_text(suite_yaml(episodes, description, source.max_time), encoding="utf-8")
    print(f"{len(episodes)} episodes on {len(seeds)} worlds -> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
