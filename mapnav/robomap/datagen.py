"""Training and benchmark data for RoboMAP from the simulator: `mapnav datagen`.

For each generated world (`random-indoor` / `random-outdoor`, seeded) the robot is put at random free
poses facing its objects; each camera frame gets several instructions. Every instruction comes from a
structured goal spec (mapnav.tasks) phrased with the training templates (or the held-out ones for
benchmark data), and its target is made by the synthesis path that fits the label, as the paper does:
- free-space and relation regions (between, near, left/right/front/behind, free_space_in) -> mask
  (the region's visible pixels, `region_mask`);
- object references (at, nearest, farthest) -> box of the object's segmentation mask (several visible
  instances of "the chair" -> the mask of all of them: any is right);
- path following (along) -> the target point on the path ahead (one 4 px Gaussian), in the image;
- instructions naming something absent (an absent noun, or a category not in view) -> an empty
  heatmap, so a low peak means "not here".
The frame is the "start view" of every instruction made for it (egocentric relations).

Relation-balanced: within a world, each sample takes the least-used relation so far among those the
view offers and that are below `max_relation_share` (9 %) of the world's samples, and an absent sample
whenever absent ones are below `absent_fraction` (15 %); a view stops early when all it offers has its
share (and is skipped if it made nothing: up to `pose_tries` poses per wanted view), and a spec that gives no label in a view is not drawn again there. Every sample also stores its spec
and its whole region on the view's ground grid, and every frame its depth, K and pose (dataset.py).
World seeds come from the range of the data's use (`mapnav.tasks.seeds`): `generate` refuses a
`seed_base` whose worlds reach into another use's range.

Deterministic per seed: a world's samples depend only on (generator, world seed). Shards are written
by the parent process in order; a rerun skips shards already in the manifest (resumable).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mapnav.errors import MapnavError

ABSENT_RELATION = "absent"  # the relation name of samples that name nothing in view
MIN_OBJECT_PIXELS = 150  # an object counts as "in view" above this many pixels (of 224 x 224)
FAR_M = {"indoor": 4.0, "outdoor": 8.0}  # a far view's faced object is at least this far (m)
FACED_MAX_M = {"indoor": 8.0, "outdoor": 25.0}  # and any view's faced object at most this far (m)
MIN_REGION_PIXELS = 60  # a region label needs at least this many visible pixels
HELDOUT_SEED_BASE = 1_000_000  # held-out (val / benchmark / regression) worlds use seeds from here; training never does
VAL_SHARD_BASE = 50_000  # shard numbers of the val split

PHRASINGS_OF_USE = {"train": "train", "val": "val", "benchmark": "test", "regression": "test"}  # data use -> templates

MASK_RELATIONS = ("between", "near", "left_of", "right_of", "in_front_of", "behind", "free_space_in")
BOX_RELATIONS = ("at", "nearest", "farthest")


@dataclass(frozen=True)
class DatagenConfig:
    worlds: int = 200  # worlds per generator
    views_per_world: int = 24
    samples_per_view: int = 4
    absent_fraction: float = 0.15  # share of samples that name something absent / not in view
    max_relation_share: float = 0.09  # no present relation takes more of a world's samples than this
    pose_tries: int = 3  # poses tried per wanted view: views offering only relations at their share are skipped
    seed_base: int = 0  # world seeds seed_base .. seed_base + worlds - 1
    phrasing_split: str = "train"  # "train" for training data, "val" for val data, "test" for the benchmark
    worlds_per_shard: int = 8
    split: str = "train"  # the manifest split the shards are written to ("train" or "val")
    use: str = "train"  # whose world seeds (mapnav.tasks.seeds): train, val, benchmark, regression
    flat_at: bool = False  # "at" specs for flat areas too ("at the lawn": the patch and 0.6 m round it)
    far_views: float = 0.0  # share of views facing an object from FAR_M or more (far, small instances)
    min_object_pixels: int = MIN_OBJECT_PIXELS  # an object is named in a view from this many pixels


def _free_pose(rng: np.random.Generator, world, tries: int = 200, far: bool = False):
    """A free robot pose facing one of the world's objects (with noise), or None; far: always facing
    one, from FAR_M of the world's kind or more (None if the world has no free pose that far)."""
    from mapnav.geometry import Pose2D

    x0, y0, x1, y1 = world.bounds
    solid = list(world.objects)
    near = FAR_M[world.kind] if far else 1.0
    for _ in range(tries):
        x, y = rng.uniform(x0 + 0.5, x1 - 0.5), rng.uniform(y0 + 0.5, y1 - 0.5)
        if not world.is_free(x, y):
            continue
        if solid and (far or rng.random() < 0.85):
            o = solid[int(rng.integers(len(solid)))]
            d = math.hypot(o.xy[0] - x, o.xy[1] - y)
            if d < near or d > FACED_MAX_M[world.kind]:
                continue
            yaw = math.atan2(o.xy[1] - y, o.xy[0] - x) + rng.normal(0.0, 0.25)
        else:
            yaw = rng.uniform(-math.pi, math.pi)
        return Pose2D(float(x), float(y), float(yaw))
    return None


def _visible_objects(frame, world, min_pixels: int = MIN_OBJECT_PIXELS) -> dict[str, int]:
    """object id -> visible pixel count, for objects with at least min_pixels."""
    ids, counts = np.unique(frame.seg[frame.seg >= 0], return_counts=True)
    names = frame.body_names
    known = {o.id for o in world.objects}
    return {names[int(b)]: int(c) for b, c in zip(ids, counts)
            if names.get(int(b)) in known and c >= min_pixels}


def _candidate_specs(world, visible: dict[str, int], frame, flat_at: bool = False) -> dict[str, list]:
    """relation -> goal specs that make sense for this view (their objects are visible); flat_at: "at"
    names the visible flat areas as well as the solid objects."""
    from mapnav.tasks.spec import GoalSpec

    by_cat: dict[str, list[str]] = {}
    for oid in visible:
        by_cat.setdefault(world.object(oid).category, []).append(oid)
    out: dict[str, list] = {r: [] for r in MASK_RELATIONS + BOX_RELATIONS + ("along",)}
    solid_cats = [c for c in by_cat if not world.objects_of(c)[0].flat]
    for cat in solid_cats:
        out["at"].append(GoalSpec(relation="at", objects=[cat]))
        out["near"].append(GoalSpec(relation="near", objects=[cat]))
        if len(world.objects_of(cat)) == 1:  # sides of a unique object are unambiguous
            for rel in ("left_of", "right_of", "in_front_of", "behind"):
                out[rel].append(GoalSpec(relation=rel, objects=[cat]))
        if len(by_cat[cat]) >= 2:
            out["nearest"].append(GoalSpec(relation="nearest", objects=[cat]))
            out["farthest"].append(GoalSpec(relation="farthest", objects=[cat]))
            if len(world.objects_of(cat)) == 2:
                out["between"].append(GoalSpec(relation="between", objects=[cat, cat]))
    uniq = [c for c in solid_cats if len(world.objects_of(c)) == 1]
    for i, a in enumerate(uniq):
        for b in uniq[i + 1:]:
            out["between"].append(GoalSpec(relation="between", objects=[a, b]))
    for cat in by_cat:
        if world.objects_of(cat)[0].flat:
            out["free_space_in"].append(GoalSpec(relation="free_space_in", objects=[cat]))
            if flat_at:
                out["at"].append(GoalSpec(relation="at", objects=[cat]))
    if world.kind == "indoor" and frame.hit.any():
        out["free_space_in"].append(GoalSpec(relation="free_space_in", objects=["room"]))
    if world.paths:
        on_ground = frame.hit
        if on_ground.any():
            for d in (2.0, 3.0, 4.0, 5.0, None):
                out["along"].append(GoalSpec(relation="along", objects=["path"], distance=d))
    return {r: s for r, s in out.items() if s}


def _absent_spec(rng: np.random.Generator, world, visible_cats: set[str]):
    """A spec naming something not in view: an absent noun or a category this view does not show."""
    from mapnav.sim.categories import ABSENT_NOUNS, CATEGORIES
    from mapnav.tasks.spec import GoalSpec

    if rng.random() < 0.5:
        noun = ABSENT_NOUNS[int(rng.integers(len(ABSENT_NOUNS)))].replace(" ", "_")
        return GoalSpec(relation="at", objects=[noun])
    pool = [c for c, cat in CATEGORIES.items() if c not in visible_cats and not cat.flat]
    cat = pool[int(rng.integers(len(pool)))]
    rel = ["at", "near", "at"][int(rng.integers(3))]
    return GoalSpec(relation=rel, objects=[cat])


def _path_points(region, world, frame) -> np.ndarray | None:
    """Points label for `along`: the target point on the path centreline, in pixels ([1, 2]; None if unseen)."""
    from shapely.geometry import Point

    if region.target_xy is None or not region.objects:
        return None
    path = next(p for p in world.paths if p.id == region.objects[0])
    line = path.line()
    s_goal = float(line.project(Point(*region.target_xy)))
    pts = [line.interpolate(s_goal)]
    xyz = np.array([[p.x, p.y, 0.0] for p in pts])
    uv, z = frame.project(xyz)
    h, w = frame.shape
    ok = (z > 0) & (uv[:, 0] >= 0) & (uv[:, 0] < w) & (uv[:, 1] >= 0) & (uv[:, 1] < h)
    if not ok.all():
        return None
    # The target must be seen, not hidden behind an object: its depth matches the pixel's depth.
    u, v = int(uv[0, 0]), int(uv[0, 1])
    if abs(float(frame.depth[v, u]) - float(z[0])) > 0.25:
        return None
    return uv[ok].astype(np.float32)


PATH_ONLY = ("along",)  # relations only worlds with paths (outdoor) offer


def _share(cfg: DatagenConfig, relation: str) -> float:
    """A relation's cap within one world; those only path worlds (half of them) offer get twice the cap,
    so that their share of the whole data set matches the others'."""
    return cfg.max_relation_share * (2.0 if relation in PATH_ONLY else 1.0)


def _pick_relation(rng: np.random.Generator, available: list[str], counts: dict[str, int]) -> str:
    """The least-used relation so far in this world among those this view offers (ties at random).

    Why: the views offer "near" and "at" almost always and "behind" (whose region must be visible
    beyond its object) rarely; drawing the rarest available relation first gives every relation its
    share wherever the views allow it (relation_balance in training then only fine-tunes the mix).
    """
    least = min(counts.get(r, 0) for r in available)
    tied = [r for r in available if counts.get(r, 0) == least]
    return tied[int(rng.integers(len(tied)))]


def world_views(generator: str, seed: int, cfg: DatagenConfig):
    """(views, list[Sample]) for one generated world; deterministic per seed.

    views: {"rgb": uint8 [F, 224, 224, 3], "depth": float32 [F, 224, 224], "K": [F, 3, 3],
    "T_world_cam": [F, 4, 4]}. Each sample also carries its spec (JSON) and its region on the view's
    ground grid (`mapnav.mapping.ground.GROUND_GRID`), including the floor the camera cannot see.
    Absent samples are drawn whenever they are below `absent_fraction` of the samples made so far.
    """
    from mapnav.mapping.ground import ground_frame, rasterise
    from mapnav.robomap.dataset import KIND_BOX, KIND_EMPTY, KIND_MASK, KIND_POINTS, Sample
    from mapnav.sim.env import SimEnv
    from mapnav.sim.generators import GENERATORS
    from mapnav.tasks.masks import object_pixels, region_mask
    from mapnav.tasks.phrasings import phrase
    from mapnav.tasks.regions import evaluate

    world = GENERATORS[generator](seed)
    rng = np.random.default_rng([seed, 0 if generator.endswith("indoor") else 1, 7])
    frames: list = []
    samples: list[Sample] = []
    counts: dict[str, int] = {}
    with SimEnv(world) as env:
        for _ in range(cfg.views_per_world * cfg.pose_tries):
            if len(frames) >= cfg.views_per_world:
                break
            far = cfg.far_views > 0 and rng.random() < cfg.far_views
            pose = (_free_pose(rng, world, far=True) if far else None) or _free_pose(rng, world)
            if pose is None:
                break
            env.reset(pose)
            frame = env.observe()
            visible = _visible_objects(frame, world, cfg.min_object_pixels)
            specs = {r: list(v) for r, v in _candidate_specs(world, visible, frame, cfg.flat_at).items()}
            T_world_ground = ground_frame(frame.T_world_cam)
            fi = len(frames)
            made = 0
            for _ in range(cfg.samples_per_view * 4):  # a few tries per wanted sample
                if made >= cfg.samples_per_view:
                    break
                total = sum(counts.values())
                absent = counts.get(ABSENT_RELATION, 0) < cfg.absent_fraction * (total + 1)
                open_rels = sorted(r for r in specs if counts.get(r, 0) < max(2.0, _share(cfg, r) * (total + 1)))
                if not absent and not open_rels:
                    break  # every relation this view offers has its share already
                if absent:
                    rel = None
                    spec = _absent_spec(rng, world, {world.object(o).category for o in visible})
                else:
                    rel = _pick_relation(rng, open_rels, counts)
                    spec = specs[rel][int(rng.integers(len(specs[rel])))]
                text = phrase(spec, rng, cfg.phrasing_split)
                region = evaluate(spec, world, pose)

                def drop() -> None:  # this spec gives no label in this view: do not draw it again here
                    specs[rel].remove(spec)
                    if not specs[rel]:
                        del specs[rel]

                if absent or not region.present:
                    eval_mask = region_mask(region, frame) if region.present else np.zeros(frame.shape, bool)
                    if eval_mask.any():
                        if not absent:
                            drop()
                        continue  # "not in view" must really be out of view
                    samples.append(Sample(fi, text, ABSENT_RELATION, KIND_EMPTY, eval_mask, world_seed=seed))
                    counts[ABSENT_RELATION] = counts.get(ABSENT_RELATION, 0) + 1
                    made += 1
                    continue
                eval_mask = region_mask(region, frame)
                common = dict(world_seed=seed, spec=spec.model_dump_json(),
                              ground=rasterise(region.geometry, T_world_ground))
                s = None
                if eval_mask.sum() < MIN_REGION_PIXELS:
                    pass
                elif spec.relation in BOX_RELATIONS:
                    seen = [a for a in region.anchors if a in visible]
                    if len(seen) == 1:
                        from mapnav.tasks.masks import object_box

                        box = object_box(frame, seen[0])
                        s = Sample(fi, text, spec.relation, KIND_BOX, eval_mask, box=box, **common)
                    elif seen:
                        s = Sample(fi, text, spec.relation, KIND_MASK, eval_mask,
                                   mask=object_pixels(frame, seen), **common)
                elif spec.relation == "along":
                    pts = _path_points(region, world, frame)
                    if pts is not None:
                        s = Sample(fi, text, spec.relation, KIND_POINTS, eval_mask, points=pts, **common)
                else:
                    s = Sample(fi, text, spec.relation, KIND_MASK, eval_mask, mask=eval_mask, **common)
                if s is None:
                    drop()
                    continue
                samples.append(s)
                counts[spec.relation] = counts.get(spec.relation, 0) + 1
                made += 1
            if made:
                frames.append(frame)
            else:
                samples = [s for s in samples if s.frame_index != fi]
    views = {
        "rgb": np.stack([f.rgb for f in frames]) if frames else np.zeros((0, 224, 224, 3), np.uint8),
        "depth": np.stack([f.depth for f in frames]) if frames else np.zeros((0, 224, 224), np.float32),
        "K": np.stack([f.K for f in frames]) if frames else np.zeros((0, 3, 3)),
        "T_world_cam": np.stack([f.T_world_cam for f in frames]) if frames else np.zeros((0, 4, 4)),
    }
    return views, samples


def world_samples(generator: str, seed: int, cfg: DatagenConfig):
    """(rgb uint8 [F, 224, 224, 3], list[Sample]) for one generated world: `world_views` without geometry."""
    views, samples = world_views(generator, seed, cfg)
    return views["rgb"], samples


def _shard_job(args, files=None):
    """One shard's worlds rendered (a backend task; `files` unused: datagen reads no shared files)."""
    shard_index, jobs, cfg = args
    from mapnav.robomap.dataset import Sample

    parts, samples = [], []
    for generator, seed in jobs:
        views, ss = world_views(generator, seed, cfg)
        offset = sum(len(v["rgb"]) for v in parts)
        parts.append(views)
        samples += [Sample(**{**s.__dict__, "frame_index": s.frame_index + offset}) for s in ss]
    return shard_index, {k: np.concatenate([v[k] for v in parts]) for k in parts[0]}, samples


def generate(out_dir: str | Path, cfg: DatagenConfig, workers: int = 2, progress: bool = True,
             backend=None) -> dict:
    """Write shards of `cfg` into out_dir (resumable). Returns counts (with "failed": shards whose task
    failed after its retry on Ray, not written, so a rerun makes them).

    backend: a mapnav.backends backend (default: local, `workers` processes); shards are written here, in
    order, whichever backend renders them."""
    from contextlib import closing

    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

    from mapnav.backends import LocalBackend, TaskFailed
    from mapnav.robomap.dataset import MANIFEST, write_shard

    from mapnav.tasks.seeds import check_seed_range

    check_seed_range(cfg.use, cfg.seed_base, cfg.worlds)
    out = Path(out_dir)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise MapnavError(f"cannot create output directory {out}: {exc.strerror}") from None
    done = set()
    if (out / MANIFEST).is_file():
        import json

        done = {e["file"] for e in json.loads((out / MANIFEST).read_text())["shards"]}
    worlds = [(g, cfg.seed_base + i) for i in range(cfg.worlds) for g in ("random-indoor", "random-outdoor")]
    per = cfg.worlds_per_shard
    first = 0 if cfg.split == "train" else VAL_SHARD_BASE  # val shards may share a directory with train
    shards = [(first + k, worlds[i:i + per], cfg) for k, i in enumerate(range(0, len(worlds), per))]
    todo = [s for s in shards if f"shard_{s[0]:05d}.npz" not in done]
    counts = {"shards": len(shards), "skipped": len(shards) - len(todo), "frames": 0, "samples": 0, "failed": []}
    t0 = time.time()
    columns = [TextColumn("datagen"), BarColumn(), MofNCompleteColumn(), TextColumn("shards"),
               TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn()]
    backend = backend if backend is not None else LocalBackend(
        workers, "a datagen worker process died (killed or out of memory); the written shards are kept: "
                 "run the same command again to resume")
    with Progress(*columns, disable=not progress) as bar:
        task = bar.add_task("datagen", total=len(shards), completed=counts["skipped"])
        with closing(backend.map(_shard_job, todo, ordered=True)) as results:
            for i, res in results:
                if isinstance(res, TaskFailed):
                    counts["failed"].append({"shard": todo[i][0], "error": res.error})
                    bar.advance(task)
                    continue
                shard_index, views, samples = res
                if samples:
                    rgb = views.pop("rgb")
                    write_shard(out, shard_index, rgb, samples, split=cfg.split, views=views)
                counts["frames"] += len(views.get("depth", ()))
                counts["samples"] += len(samples)
                bar.advance(task)
    counts["seconds"] = round(time.time() - t0, 1)
    return counts
