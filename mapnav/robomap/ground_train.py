"""Training the ground-plane relation stream (`mapnav train configs/train/ground-stream.yaml`).

The image model stays frozen. Once per data set, `precompute` runs it over every present sample (the
instruction's heatmap) and every (frame, named object) pair (the object's heatmap), batched, lifts the
heatmaps onto the view's ground grid and stores them as uint8 beside the frames' ground geometry and
the ground labels (OUT/features/<split>.npz). Training then only runs the small grid network, on
batches of stored grids: minutes on two cores.

Recipe: AdamW, warm-up then cosine decay, spatial softmax cross-entropy against the spec's whole
region; the relation conditioning is replaced by "unknown" in `unknown_rate` of the samples so that the
stream also works when nothing is understood. bf16 autocast when `bf16` (measured per run: both step
times go in metrics). Validation: ground peak-in-region (mapnav.mapping.ground.peak_in_region) on the val
features; the best val checkpoint is the final one.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field

from mapnav.errors import MapnavError
from mapnav.mapping.ground import peak_in_region
from mapnav.robomap.ground_stream import StreamLayout
from mapnav.robomap.grounder import object_text


class StreamTrainConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    train_data: Path
    val_data: Path
    image_weights: Path | None = None  # the frozen image model (None: the shipped one)
    width: int = Field(32, ge=8)
    blocks: int = Field(2, ge=1)
    dilations: tuple[int, ...] = (1, 2, 4)
    layout: StreamLayout = "unet"
    steps: int = Field(1500, ge=1)
    batch_size: int = Field(32, ge=1)
    lr: float = 2e-3
    warmup_steps: int = 100
    weight_decay: float = 0.05
    unknown_rate: float = Field(0.15, ge=0.0, le=1.0)
    mirror_rate: float = Field(0.0, ge=0.0, le=1.0)  # samples flipped left-right (see `mirrored`)
    floor_colour: bool = False  # the view's colours lifted onto the grid as inputs too (StreamConfig)
    conditioned: bool = False  # instruction heatmaps from the text side's wording, as the grounder infers them
    init: Path | None = None  # start from this stream checkpoint (fine-tuning; its config must match)
    bf16: bool = True  # autocast where the CPU computes bf16 (AMX / AVX512-BF16); emulated bf16 is far slower
    threads: int = Field(2, ge=1)  # torch threads (1 on an oversubscribed machine: 2 spin against each other)
    seed: int = 0
    val_every: int = 250
    out: Path = Path("runs/ground-stream")
    ship: Path | None = None


def load_stream_config(path: Path, **overrides) -> StreamTrainConfig:
    """Read and validate a `kind: ground_stream` training config (file, line and field in every error)."""
    from mapnav.robomap.train import validated_config

    return validated_config(path, StreamTrainConfig, overrides, kind="ground_stream")


# --- precomputed grids ----------------------------------------------------------------------------

def _understood(spec_json: str) -> tuple[int, float, list[str]]:
    """(relation index, along distance or 0, object categories) of a stored spec."""
    from mapnav.robomap.ground_stream import relation_index
    from mapnav.tasks.spec import GoalSpec, category_of

    spec = GoalSpec.model_validate_json(spec_json)
    cats = [c for c in (category_of(n) for n in spec.objects) if c is not None]
    return relation_index(spec.relation), float(spec.distance or 0.0), cats


class ImageHeatmaps:
    """The frozen image model, batched: (rgb [B, 224, 224, 3], texts) -> heatmaps float32 [B, 224, 224].

    `conditioned`: an instruction is heard in the text side's wording (`RobomapGrounder.conditioning_text`),
    as the grounder hears it at inference; else as worded. Object texts are the grounder's own either way."""

    def __init__(self, weights: Path | None = None, batch: int = 32, threads: int = 2,
                 conditioned: bool = False) -> None:
        from mapnav.robomap.grounder import RobomapGrounder

        self.grounder = RobomapGrounder(weights=weights, threads=threads)
        self.batch = batch
        self.conditioned = conditioned
        self._emb: dict[str, torch.Tensor] = {}

    def instruction_texts(self, texts: list[str]) -> list[str]:
        return [self.grounder.conditioning_text(t) for t in texts] if self.conditioned else list(texts)

    def embed(self, texts: list[str]) -> None:
        new = sorted({t for t in texts if t not in self._emb})
        if new:
            g = self.grounder
            vecs = g.text.encode(new, tokens=g.model.text_tokens)
            self._emb.update({t: torch.from_numpy(vecs[k]) for k, t in enumerate(new)})

    def __call__(self, rgb: np.ndarray, texts: list[str]) -> np.ndarray:
        model = self.grounder.model
        self.embed(texts)
        out = []
        with torch.inference_mode():
            for b in range(0, len(texts), self.batch):
                img = torch.from_numpy(np.ascontiguousarray(rgb[b:b + self.batch].transpose(0, 3, 1, 2)))
                t = torch.stack([self._emb[x] for x in texts[b:b + self.batch]])
                out.append(model.heatmap(model(model.normalise(img), t))[:, 0].numpy())
        return np.concatenate(out) if out else np.zeros((0, 224, 224), np.float32)


def precompute(data_dir: Path, split: str, heatmaps: ImageHeatmaps, out_file: Path, progress: bool = True) -> Path:
    """Write OUT_FILE (npz): per present sample the lifted instruction / object A / object B heatmaps
    (uint8 [N, 3, rows, cols]), relation, distance, confidence, frame, ground label bits; per frame the
    floor-seen and object-hit grids (uint8 [F, 2, rows, cols]). Skipped when OUT_FILE exists."""
    from mapnav.mapping.ground import Lifter, ViewGeometry
    from mapnav.robomap.dataset import GroundingDataset

    out_file = Path(out_file)
    if out_file.is_file():
        return out_file
    ds = GroundingDataset(Path(data_dir), split)
    grids, geo, colour, rel, dist, conf, frame, bits = [], [], [], [], [], [], [], []
    t0 = time.time()
    n_done = 0
    for si, (_, d, _) in enumerate(ds.by_shard(ground=True)):
        present = [j for j in range(len(d["text"])) if str(d["relation"][j]) != "absent"]
        if not present:
            continue
        understood = {j: _understood(str(d["spec"][j])) for j in present}
        obj_pairs = sorted({(int(d["frame_index"][j]), c) for j in present for c in understood[j][2]})
        fi = np.array([int(d["frame_index"][j]) for j in present])
        instr = heatmaps(d["rgb"][fi], heatmaps.instruction_texts([str(d["text"][j]) for j in present]))
        objs = heatmaps(d["rgb"][np.array([f for f, _ in obj_pairs], dtype=int)] if obj_pairs else
                        np.zeros((0, 224, 224, 3), np.uint8), [object_text(c) for _, c in obj_pairs])
        obj_heat = {pair: objs[k] for k, pair in enumerate(obj_pairs)}
        lifters: dict[int, int] = {}
        lifter_objs: dict[int, Lifter] = {}
        for k, j in enumerate(present):
            f = int(d["frame_index"][j])
            if f not in lifters:
                lf = Lifter(ViewGeometry(d["depth"][f].astype(np.float32), d["K"][f].astype(np.float64),
                                         d["T_world_cam"][f].astype(np.float64)))
                g = lf.geometry()
                lifters[f] = len(geo)
                lifter_objs = {f: lf}
                geo.append(np.stack([g.floor_visible, np.minimum(g.object_hits, 255)]).astype(np.uint8))
                colour.append(_colour_grid(lf, d["rgb"][f]))
            lf = lifter_objs[f]
            r, dd, cats = understood[j]
            chans = [lf.lift(instr[k])] + [lf.lift(obj_heat[(f, c)]) for c in cats[:2]]
            while len(chans) < 3:
                chans.append(np.zeros_like(chans[0]))
            grids.append(np.round(np.stack(chans) * 255).astype(np.uint8))
            rel.append(r), dist.append(dd), conf.append(float(instr[k].max())), frame.append(lifters[f])
            bits.append(d["ground_bits"][j])
        n_done += len(present)
        if progress:
            el = time.time() - t0
            eta = el / (si + 1) * (len(ds.shards) - si - 1)
            print(f"precompute {split}: shard {si + 1}/{len(ds.shards)}, {n_done} samples, {el:.0f} s, "
                  f"ETA {eta:.0f} s", flush=True)
    out_file.parent.mkdir(parents=True, exist_ok=True)
    tmp = out_file.with_name(f".{out_file.name}.tmp.npz")
    np.savez(tmp, grids=np.stack(grids), geometry=np.stack(geo), colour=np.stack(colour),
             relation=np.array(rel, np.int64),
             distance=np.array(dist, np.float32), confidence=np.array(conf, np.float32),
             frame=np.array(frame, np.int64), ground_bits=np.stack(bits))
    tmp.replace(out_file)
    return out_file


def _colour_grid(lifter, rgb: np.ndarray) -> np.ndarray:
    from mapnav.robomap.ground_stream import lifted_colour

    return np.round(lifted_colour(lifter, rgb) * 255).astype(np.uint8)


def ensure_colour(data_dir: Path, split: str, features: Path, progress: bool = True) -> None:
    """Add the per-frame lifted colours to a features file written before they were stored, visiting the
    frames in precompute's order (the shards', then each present sample's first frame)."""
    from mapnav.mapping.ground import Lifter, ViewGeometry
    from mapnav.robomap.dataset import GroundingDataset

    features = Path(features)
    with np.load(features, allow_pickle=False) as z:
        if "colour" in z.files:
            return
        arrays = {k: z[k] for k in z.files}
    ds = GroundingDataset(Path(data_dir), split)
    colour = []
    t0 = time.time()
    for si, (_, d, _) in enumerate(ds.by_shard(ground=True)):
        seen: set[int] = set()
        for j in range(len(d["text"])):
            f = int(d["frame_index"][j])
            if str(d["relation"][j]) == "absent" or f in seen:
                continue
            seen.add(f)
            lf = Lifter(ViewGeometry(d["depth"][f].astype(np.float32), d["K"][f].astype(np.float64),
                                     d["T_world_cam"][f].astype(np.float64)))
            colour.append(_colour_grid(lf, d["rgb"][f]))
        if progress:
            el = time.time() - t0
            print(f"colours {split}: shard {si + 1}/{len(ds.shards)}, {len(colour)} frames, {el:.0f} s, "
                  f"ETA {el / (si + 1) * (len(ds.shards) - si - 1):.0f} s", flush=True)
    if len(colour) != len(arrays["geometry"]):
        raise MapnavError(f"{features}: {len(colour)} frames in {data_dir}, {len(arrays['geometry'])} in the file")
    tmp = features.with_name(f".{features.name}.tmp.npz")
    np.savez(tmp, **arrays, colour=np.stack(colour))
    tmp.replace(features)


class StreamData:
    """Precomputed grids as tensors; `batch(idx)` -> the network's inputs and the region labels."""

    def __init__(self, path: Path, floor_colour: bool = False) -> None:
        from mapnav.robomap.ground_stream import coordinate_channels

        with np.load(path, allow_pickle=False) as z:
            bits = z["ground_bits"]
            # a region with no cell on the grid (its goal beyond the grid's reach) gives the loss no target
            keep = np.flatnonzero(bits.reshape(len(bits), -1).any(axis=1))
            self.grids = torch.from_numpy(z["grids"][keep])  # uint8 [N, 3, R, C]
            self.geometry = torch.from_numpy(z["geometry"])  # uint8 [F, 2, R, C]
            self.colour = torch.from_numpy(z["colour"]) if floor_colour else None  # uint8 [F, 3, R, C]
            self.relation = torch.from_numpy(z["relation"][keep])
            self.distance = torch.from_numpy(z["distance"][keep])
            self.confidence = torch.from_numpy(z["confidence"][keep])
            self.frame = torch.from_numpy(z["frame"][keep])
            self.bits = bits[keep]
        self.coords = torch.from_numpy(coordinate_channels())  # [4, R, C]

    def __len__(self) -> int:
        return int(len(self.relation))

    def regions(self, idx: np.ndarray) -> torch.Tensor:
        from mapnav.robomap.dataset import unpack_ground

        return torch.from_numpy(np.stack([unpack_ground(self.bits[i]) for i in idx]))

    def inputs(self, idx: np.ndarray) -> torch.Tensor:
        t = torch.as_tensor(idx)
        g = self.grids[t].float() / 255.0
        geo = self.geometry[self.frame[t]].float()
        geo = torch.stack([geo[:, 0], torch.log1p(geo[:, 1])], dim=1)
        colour = [] if self.colour is None else [self.colour[self.frame[t]].float() / 255.0]
        return torch.cat([g, geo, *colour, self.coords.expand(len(t), -1, -1, -1)], dim=1)  # [B, 9 (+3), R, C]


def mirrored(x: torch.Tensor, region: torch.Tensor, relation: torch.Tensor, flip: torch.Tensor,
             view_channels: int | None = None):
    """The samples where `flip` is set, seen in a mirror (y -> -y on the grid, which is symmetric about the
    heading): the data channels and the region flip across the columns, the coordinate channels stay (they
    describe the grid), and left_of and right_of trade places. Every other relation means the same mirrored."""
    from mapnav.robomap.ground_stream import STREAM_RELATIONS, VIEW_CHANNELS

    if not bool(flip.any()):
        return x, region, relation
    x, region, relation = x.clone(), region.clone(), relation.clone()
    data = slice(0, VIEW_CHANNELS if view_channels is None else view_channels)
    x[flip, data] = x[flip, data].flip(-1)
    region[flip] = region[flip].flip(-1)
    left, right = STREAM_RELATIONS.index("left_of"), STREAM_RELATIONS.index("right_of")
    r = relation[flip]
    relation[flip] = torch.where(r == left, right, torch.where(r == right, left, r))
    return x, region, relation


def evaluate_stream(stream, data: StreamData, batch: int = 64, bf16: bool = False) -> dict:
    """Ground peak-in-region (3 x 3 tolerance) overall and per relation on precomputed val grids."""
    from mapnav.robomap.ground_stream import STREAM_RELATIONS

    stream.eval()
    hits: dict[str, list[float]] = {}
    with torch.inference_mode(), torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        for b in range(0, len(data), batch):
            idx = np.arange(b, min(b + batch, len(data)))
            logits = stream(data.inputs(idx), data.relation[idx], data.distance[idx]).float().numpy()
            regions = data.regions(idx).numpy()
            for k, i in enumerate(idx):
                rel = STREAM_RELATIONS[int(data.relation[i])]
                hits.setdefault(rel, []).append(float(peak_in_region(logits[k], regions[k])))
    per = {r: float(np.mean(v)) for r, v in sorted(hits.items())}
    allh = [h for v in hits.values() for h in v]
    return {"peak_in_region": float(np.mean(allh)) if allh else float("nan"), "per_relation": per,
            "relation_min": min(per.values()) if per else float("nan"), "n": len(allh)}


def _step_ms(stream, data: StreamData, cfg: StreamTrainConfig, bf16: bool, steps: int = 4) -> float:
    """Median ms of a training step (forward, backward, AdamW) at the config's batch size."""
    import copy

    from mapnav.robomap.ground_stream import region_loss

    m = copy.deepcopy(stream)
    opt = torch.optim.AdamW(m.parameters(), lr=1e-4)
    idx = np.arange(min(cfg.batch_size, len(data)))
    x, r, dd, y = data.inputs(idx), data.relation[idx], data.distance[idx], data.regions(idx)
    times = []
    for k in range(steps + 2):
        t = time.perf_counter()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            loss = region_loss(m(x, r, dd), y)
        opt.zero_grad()
        loss.backward()
        opt.step()
        if k >= 2:
            times.append((time.perf_counter() - t) * 1e3)
    return float(np.median(times))


def initial_stream(cfg: StreamTrainConfig):
    """The stream training starts from: `init`'s weights (fine-tuning), which must have this run's
    architecture, or a fresh one."""
    from mapnav.robomap.ground_stream import RelationStream, StreamConfig, load_stream

    want = StreamConfig(width=cfg.width, blocks=cfg.blocks, dilations=tuple(cfg.dilations),
                        floor_colour=cfg.floor_colour, layout=cfg.layout)
    if cfg.init is None:
        return RelationStream(want)
    stream, _ = load_stream(cfg.init)
    if stream.config != want:
        raise MapnavError(f"init {cfg.init}: its stream config {stream.config} is not this run's {want}")
    return stream


def train_stream(cfg: StreamTrainConfig, progress: bool = True) -> dict:
    """Precompute (once), train, keep the best val checkpoint; returns the metrics (also in OUT/metrics.json)."""
    from mapnav.robomap.ground_stream import UNKNOWN_INDEX, load_stream, region_loss, save_stream
    from mapnav.robomap.precision import native_bf16

    torch.set_num_threads(cfg.threads)
    torch.manual_seed(cfg.seed)
    out = Path(cfg.out)
    out.mkdir(parents=True, exist_ok=True)
    t_start = time.time()
    heat = ImageHeatmaps(cfg.image_weights, threads=cfg.threads, conditioned=cfg.conditioned)
    tr_file = precompute(cfg.train_data, "train", heat, out / "features" / "train.npz", progress)
    va_file = precompute(cfg.val_data, "val", heat, out / "features" / "val.npz", progress)
    t_pre = time.time() - t_start
    if cfg.floor_colour:
        ensure_colour(cfg.train_data, "train", tr_file, progress)
        ensure_colour(cfg.val_data, "val", va_file, progress)
    train, val = StreamData(tr_file, cfg.floor_colour), StreamData(va_file, cfg.floor_colour)
    stream = initial_stream(cfg)
    bf16 = cfg.bf16 and native_bf16()
    timing = {"step_ms_fp32": _step_ms(stream, train, cfg, False), "bf16": bf16}
    if native_bf16():  # emulated bf16 (an AVX2-only CPU) is tens of times slower: not worth timing
        timing["step_ms_bf16"] = _step_ms(stream, train, cfg, True)
    decay = [p for p in stream.parameters() if p.ndim >= 2]
    rest = [p for p in stream.parameters() if p.ndim < 2]
    opt = torch.optim.AdamW([{"params": decay, "weight_decay": cfg.weight_decay}, {"params": rest, "weight_decay": 0}],
                            lr=cfg.lr)
    rng = np.random.default_rng(cfg.seed)
    best, history = None, []
    t0 = time.time()
    for step in range(cfg.steps):
        lr = cfg.lr * min(1.0, (step + 1) / cfg.warmup_steps) * \
            (0.02 + 0.98 * 0.5 * (1 + math.cos(math.pi * min(1.0, step / cfg.steps))))
        for g in opt.param_groups:
            g["lr"] = lr
        idx = rng.integers(0, len(train), cfg.batch_size)
        x, region, rel = train.inputs(idx), train.regions(idx), train.relation[idx].clone()
        if cfg.mirror_rate > 0:
            x, region, rel = mirrored(x, region, rel, torch.from_numpy(rng.random(len(idx)) < cfg.mirror_rate),
                                      stream.config.view_channels)
        rel[torch.from_numpy(rng.random(len(idx)) < cfg.unknown_rate)] = UNKNOWN_INDEX
        stream.train()
        with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            loss = region_loss(stream(x, rel, train.distance[idx]), region)
        opt.zero_grad()
        loss.backward()
        torch.nn.utils.clip_grad_norm_(stream.parameters(), 1.0)
        opt.step()
        loss = loss.detach()
        if not math.isfinite(float(loss)):
            raise MapnavError(f"ground-stream training diverged at step {step + 1} (loss {float(loss)}); "
                              f"the best checkpoint so far is in {out}")
        if progress and (step + 1) % 25 == 0 and (step + 1) % cfg.val_every:
            el = time.time() - t0
            print(f"step {step + 1}/{cfg.steps} loss {float(loss):.3f} {el:.0f} s, "
                  f"ETA {el / (step + 1) * (cfg.steps - step - 1):.0f} s", flush=True)
        if (step + 1) % cfg.val_every == 0 or step + 1 == cfg.steps:
            m = evaluate_stream(stream, val, bf16=bf16)
            history.append({"step": step + 1, "loss": float(loss.detach()), **m})
            if best is None or m["peak_in_region"] > best[1]["peak_in_region"]:
                best = (step + 1, m)
                save_stream(stream, out / "final.safetensors", {"step": step + 1, "val": m})
            if progress:
                el = time.time() - t0
                print(f"step {step + 1}/{cfg.steps} loss {float(loss):.3f} val {m['peak_in_region']:.3f} "
                      f"(min relation {m['relation_min']:.3f}) {el:.0f} s, ETA {el / (step + 1) * (cfg.steps - step - 1):.0f} s",
                      flush=True)
    metrics = {"best_step": best[0], "val": best[1], "history": history, "timing": timing,
               "precompute_s": round(t_pre, 1), "train_s": round(time.time() - t0, 1),
               "train_samples": len(train), "val_samples": len(val)}
    meta = {"step": best[0], "val": best[1], "train": json.loads(cfg.model_dump_json()), "timing": timing}
    if cfg.ship is not None:
        final, _ = load_stream(out / "final.safetensors")
        save_stream(final, cfg.ship, meta)
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float))
    return metrics
