"""The RoboMAP grounding benchmark: how well a model's heatmaps land in the goal region, and how fast.

Scores (per relation and overall), on the held-out benchmark split (unseen worlds x unseen phrasings):
- present samples (the instruction names something in view):
    peak_in_region  = mean_i [ eval_mask_i(argmax M_i) ]                (Where2place scores one point)
    mass_in_region  = mean_i [ sum(M_i * eval_mask_i) / sum(M_i) ]       (0 for an all-zero heatmap)
    false_refusal   = mean_i [ max(M_i) < threshold ]                    (the robot would wrongly refuse)
- absent samples (nothing in view matches):
    refusal_acc     = mean_i [ max(M_i) < threshold ]
- accuracy = (present peak hits + absent refusals) / all samples: the same figure training validates.
The threshold is the checkpoint's `refuse_threshold` (train config in its meta) unless one is given.

`timing` puts the model's CPU forward time beside the PyBullet render time of the camera frame it
consumes, measured in the same run, so the ratio is meaningful on any machine.
"""

from __future__ import annotations

import json
import math
import os
import statistics
import time
from collections import defaultdict
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from mapnav.errors import MapnavError
from mapnav.grounding import View
from mapnav.robomap.model import refuse_threshold
from mapnav.robomap.text import TEXT_DIM

BATCH = 32
THREADS = 2
BENCH_CACHE_NAME = "bench-grounding-v2"  # v2: relation-balanced, with view geometry and ground labels
ABSENT = "absent"
# The benchmark set (`mapnav datagen DIR --use benchmark --worlds 40 --views 10` makes the same frames and
# texts): world seeds HELDOUT_SEED_BASE + 1000.. (the benchmark range of mapnav.tasks.seeds), TEST templates.
HELDOUT_WORLDS = 40
HELDOUT_VIEWS = 10
HELDOUT_SEED_OFFSET = 1000


# --- evaluation --------------------------------------------------------------------------------------

def _model_and_text(model_or_grounder, text_encoder):
    """(RoboMapModel or None, text encoder, grounder or None, (threshold, where it came from)).

    The robomap grounder is scored through its model in batches (the same heatmaps); any other
    Grounder per sample through `predict`, with its own `refuse_threshold`."""
    from mapnav.grounding import Grounder
    from mapnav.robomap.grounder import PointGrounder, RobomapGrounder
    from mapnav.robomap.model import RoboMapModel

    g = model_or_grounder
    if isinstance(g, RoboMapModel):
        return g, text_encoder, None, refuse_threshold(None)
    if isinstance(g, RobomapGrounder):
        return g.model, text_encoder or g.text, None, refuse_threshold(g.checkpoint)
    if isinstance(g, PointGrounder):
        return None, None, g, refuse_threshold(g.checkpoint)
    if isinstance(g, Grounder):
        return None, None, g, (float(g.refuse_threshold), f"the {g.name} grounder's")
    raise MapnavError(f"cannot evaluate a {type(g).__name__}: pass a RoboMapModel or a Grounder")


WORDINGS = ("as_is", "train")


def train_wordings(texts: list[str], seed: int = 0) -> list[str]:
    """Each text re-worded with a TRAIN template of the same goal spec (a text no template words stays).

    Scoring held-out worlds with `wording="train"` beside the held-out wording splits the benchmark's
    gap into what new wording costs and what new worlds cost.
    """
    from mapnav.tasks.phrasings import parse, phrase

    out = []
    for k, text in enumerate(texts):
        spec = parse(text)
        out.append(text if spec is None else phrase(spec, np.random.default_rng([seed, k]), "train"))
    return out


def _summarise(rows: dict[str, list[list[float]]], threshold: float) -> dict[str, Any]:
    """rows: relation -> [[peak_hit, mass, peak_value], ...] -> the metrics dict (see module doc)."""
    per_relation: dict[str, dict[str, float]] = {}
    present: list[list[float]] = []
    for rel in sorted(r for r in rows if r != ABSENT):
        a = np.asarray(rows[rel], dtype=np.float64)
        present += rows[rel]
        per_relation[rel] = {"n": int(len(a)), "peak_in_region": float(a[:, 0].mean()),
                             "mass_in_region": float(a[:, 1].mean()),
                             "false_refusal": float((a[:, 2] < threshold).mean())}
    p = np.asarray(present, dtype=np.float64).reshape(-1, 3)
    ab = np.asarray(rows.get(ABSENT, []), dtype=np.float64).reshape(-1, 3)
    nan = float("nan")
    overall = {"n": int(len(p)),
               "peak_in_region": float(p[:, 0].mean()) if len(p) else nan,
               "mass_in_region": float(p[:, 1].mean()) if len(p) else nan,
               "false_refusal": float((p[:, 2] < threshold).mean()) if len(p) else nan,
               "relation_mean_peak_in_region": (float(np.mean([v["peak_in_region"] for v in per_relation.values()]))
                                                if per_relation else nan)}
    refused = int((ab[:, 2] < threshold).sum())
    absent = {"n": int(len(ab)), "refusal_acc": refused / len(ab) if len(ab) else nan}
    total = len(p) + len(ab)
    accuracy = (float(p[:, 0].sum()) + refused) / total if total else nan
    return {"threshold": float(threshold), "samples": int(total), "accuracy": accuracy,
            "overall": overall, "absent": absent, "per_relation": per_relation}


def evaluate_grounding(model_or_grounder, data_dir: str | Path, split: str = "val", threshold: float | None = None,
                       max_samples: int | None = None, text_encoder=None, batch_size: int = BATCH,
                       progress: bool = False, wording: str = "as_is", threads: int = THREADS) -> dict[str, Any]:
    """Score a RoboMapModel (batched, one text embedding per distinct text) or any Grounder on a shard set.

    `model_or_grounder`: a RoboMapModel (needs `text_encoder`, else MiniLM is loaded), a RobomapGrounder
    (its model and encoder are used, batched), or any object with `predict(rgb, text) -> Heatmap` (per
    sample, e.g. the point grounder). `threshold` None: the checkpoint's (or the grounder's) refuse_threshold.
    `wording` "train": every instruction re-worded with a TRAIN template of its spec (`train_wordings`).
    Returns the dict described in the module docstring, plus `threshold_source` and `seconds`.
    """
    import torch

    from mapnav.robomap.dataset import GroundingDataset, unpack_mask
    from mapnav.robomap.grounder import PointGrounder, RobomapGrounder

    model, encoder, grounder, own = _model_and_text(model_or_grounder, text_encoder)
    learned = model_or_grounder if isinstance(model_or_grounder, (RobomapGrounder, PointGrounder)) else None
    robomap = learned.robomap if isinstance(learned, PointGrounder) else learned
    if threshold is None and robomap is not None and robomap.conditioning is not None:
        threshold, source = robomap.peak_refuse_threshold, "text-side conditioning (calibrated on val)"
    elif threshold is None:
        threshold, source = own
    else:
        source = "given"
    if not 0.0 <= float(threshold) <= 1.0:
        raise MapnavError(f"the refusal threshold must be in [0, 1], got {threshold}")
    if wording not in WORDINGS:
        raise MapnavError(f"unknown wording {wording!r}; valid: {', '.join(WORDINGS)}")
    ds = GroundingDataset(Path(data_dir), split)
    texts_of = dict(zip(ds.texts, train_wordings(ds.texts) if wording == "train" else ds.texts))
    if model is not None and robomap is not None:  # what the grounder gives its image model (see predict)
        texts_of = {k: robomap.conditioning_text(v) for k, v in texts_of.items()}
    chosen = ds.evenly_spaced(max_samples)
    t0 = time.perf_counter()
    emb = None
    if model is not None:
        if encoder is None:
            from mapnav.robomap.text import TextEncoder

            encoder = TextEncoder()
        used = sorted({int(ds.text_ids[i]) for i in chosen})
        vecs = encoder.encode([texts_of[ds.texts[t]] for t in used], tokens=model.text_tokens)  # once per text
        emb = {t: torch.from_numpy(vecs[k]) for k, t in enumerate(used)}
        model.eval()
    prev_threads = torch.get_num_threads()
    torch.set_num_threads(threads)

    rows: dict[str, list[list[float]]] = defaultdict(list)
    bar = progress_bar(progress, len(chosen))
    try:
        for lo, d, local in ds.by_shard(chosen):
            for b0 in range(0, len(local), batch_size):
                js = local[b0: b0 + batch_size]
                rgb = d["rgb"][d["frame_index"][js]]  # uint8 [B, 224, 224, 3]
                evals = np.stack([unpack_mask(d["eval_bits"][j]) for j in js])  # bool [B, 224, 224]
                texts = [texts_of[str(t)] for t in d["text"][js]]
                if model is not None:
                    img = torch.from_numpy(np.ascontiguousarray(rgb.transpose(0, 3, 1, 2)))  # [B, 3, 224, 224]
                    t_emb = torch.stack([emb[int(ds.text_ids[lo + j])] for j in js])  # [B, (1 + T,) 384]
                    heat = model.infer_heatmaps(img, t_emb).numpy()  # [B, 224, 224]
                else:
                    heat = np.stack([np.asarray(grounder.predict(View(rgb=r), t).values, dtype=np.float32)
                                     for r, t in zip(rgb, texts)])
                for k, j in enumerate(js):
                    rows[str(d["relation"][j])].append(_score(heat[k], evals[k]))
                if bar is not None:
                    bar[0].advance(bar[1], len(js))
    finally:
        torch.set_num_threads(prev_threads)
        if bar is not None:
            bar[0].stop()
    out = _summarise(rows, float(threshold))
    out.update({"threshold_source": source, "split": split, "data": str(data_dir), "wording": wording,
                "seconds": round(time.perf_counter() - t0, 2)})
    return out


def _score(heat: np.ndarray, eval_mask: np.ndarray) -> list[float]:
    """heat float [224, 224], eval_mask bool [224, 224] -> [peak inside (0/1), mass inside, peak value]."""
    flat = heat.reshape(-1).astype(np.float64)
    arg = int(np.argmax(flat))
    total = float(flat.sum())
    mass = float(flat[eval_mask.reshape(-1)].sum()) / total if total > 0 else 0.0
    return [float(eval_mask.reshape(-1)[arg]), mass, float(flat[arg])]


def progress_bar(enabled: bool, total: int):
    """None when not enabled, else a started rich (Progress, task) over `total` samples, on stderr."""
    if not enabled:
        return None
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    bar = Progress(TextColumn("grounding"), BarColumn(), MofNCompleteColumn(), TimeRemainingColumn(),
                   console=Console(stderr=True), transient=True)
    task = bar.add_task("grounding", total=total)
    bar.start()
    return bar, task


# --- timing ------------------------------------------------------------------------------------------

def _interleaved_ms(fns: dict[str, Any], repeats: int, warmup: int = 2) -> dict[str, list[float]]:
    """Time each fn once per round, round after round, so all of them see the same machine load."""
    for _ in range(warmup):
        for fn in fns.values():
            fn()
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(repeats):
        for k, fn in fns.items():
            t = time.perf_counter()
            fn()
            times[k].append((time.perf_counter() - t) * 1e3)
    return times


def _text_dim(model) -> int:
    return int(model.config.backbone.text_dim) if model.config is not None else TEXT_DIM


def _inputs(model, seed: int = 0):
    """A random uint8 frame [1, 3, 224, 224] and a unit text embedding [1, D]: timing ignores values."""
    import torch

    gen = torch.Generator().manual_seed(seed)
    img = torch.randint(0, 256, (1, 3, 224, 224), dtype=torch.uint8, generator=gen)
    text = torch.nn.functional.normalize(torch.randn(1, _text_dim(model), generator=gen), dim=1)
    tokens = model.text_tokens
    if tokens:  # a typical 12-token instruction, the rest padding
        words = torch.zeros(1, tokens, _text_dim(model))
        words[:, :12] = torch.randn(1, min(12, tokens), _text_dim(model), generator=gen)
        text = torch.cat([text[:, None], words], dim=1)
    return img, text


def _forward_fn(model):
    """One frame's inference as the grounder runs it (`RoboMapModel.infer_heatmaps`)."""
    model.eval()
    img, text = _inputs(model)

    def run():
        model.infer_heatmaps(img, text)

    return run


def forward_ms(model, repeats: int = 20) -> float:
    """Median inference time (`RoboMapModel.infer_heatmaps`) of one 224 x 224 frame, batch 1, 2 threads."""
    import torch

    prev = torch.get_num_threads()
    torch.set_num_threads(THREADS)
    try:
        return float(statistics.median(_interleaved_ms({"f": _forward_fn(model)}, repeats)["f"]))
    finally:
        torch.set_num_threads(prev)


def _stream_fn(stream):
    import torch

    from mapnav.mapping.ground import GROUND_GRID
    from mapnav.robomap.ground_stream import relation_index, stream_logits

    stream.eval()
    rows, cols = GROUND_GRID.shape
    x = torch.rand(1, stream.config.in_channels, rows, cols, generator=torch.Generator().manual_seed(2))
    rel = relation_index("behind")

    def run():
        with torch.inference_mode():
            stream_logits(stream, x, rel, 0.0)

    return run


def timing(model, repeats: int = 20, world: str = "sweepers", stream=None) -> dict[str, Any]:
    """Forward vs render time in the same run, and AHD vs bilinear decoding of the same backbone features.

    Render = SimEnv.observe() on a shipped world (PyBullet TinyRenderer: 224 x 224 RGB + depth + seg).
    Forward and render alternate round by round (as do the two decoders), so a busy machine slows both
    alike and the ratios stay meaningful. Keys (medians, plus *_min_ms): forward_ms, render_ms,
    forward_over_render, backbone_ms, ahd_decoder_ms, bilinear_decoder_ms, ahd_over_bilinear, and
    ahd_share_of_forward (AHD over the whole forward, the two alternating in the decoder rounds), and
    the conditions: image_bf16, stream_bf16 (the precisions inferred in) and openmp_wait. The AHD
    decoder is the model's own when it is one, else a fresh AHD of its config; the bilinear one is fresh
    (timing does not depend on weight values). With `stream` (the ground stream), its network on one
    view's grid takes its turn in the same rounds: stream_ms and forward_with_stream_over_render, the
    image model's forward plus the stream's over the render.
    """
    import torch

    from mapnav.robomap.decoder import AdaptiveHeatmapDecoder, DecoderConfig, build_decoder
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    prev = torch.get_num_threads()
    torch.set_num_threads(THREADS)
    try:
        with SimEnv(load_world(world)) as env:
            fns = {"forward": _forward_fn(model), "render": env.observe}
            if stream is not None:
                fns["stream"] = _stream_fn(stream)
            main = _interleaved_ms(fns, repeats)
        img, text = _inputs(model, seed=1)
        x = model.normalise(img)
        with torch.inference_mode():
            f_low = model.backbone(x, text)  # [1, C, 16, 16]
        channels = int(f_low.shape[1])
        base = model.config.decoder if model.config is not None else DecoderConfig()
        ahd = model.decoder if isinstance(model.decoder, AdaptiveHeatmapDecoder) else \
            build_decoder(channels, replace(base, name="ahd"))
        bilinear = build_decoder(channels, replace(base, name="bilinear"))
        ahd.eval(), bilinear.eval()

        def infer(fn):
            def run():
                with torch.inference_mode():
                    fn()
            return run

        parts = _interleaved_ms({"forward_again": _forward_fn(model), "backbone": infer(lambda: model.backbone(x, text)),
                                 "ahd": infer(lambda: ahd(f_low)), "bilinear": infer(lambda: bilinear(f_low))},
                                repeats)
    finally:
        torch.set_num_threads(prev)
    med = {k: float(statistics.median(v)) for k, v in {**main, **parts}.items()}
    low = {k: float(min(v)) for k, v in {**main, **parts}.items()}
    with_stream = {} if stream is None else {
        "stream_ms": med["stream"], "stream_min_ms": low["stream"],
        "forward_with_stream_over_render": (med["forward"] + med["stream"]) / med["render"]}
    from mapnav.robomap.ground_stream import inference_bf16 as stream_bf16
    from mapnav.robomap.model import inference_bf16 as image_bf16

    conditions = {"image_bf16": image_bf16(), "stream_bf16": None if stream is None else stream_bf16(),
                  "openmp_wait": openmp_wait()}
    return {"forward_ms": med["forward"], "render_ms": med["render"],
            "forward_over_render": med["forward"] / med["render"], **with_stream,
            "backbone_ms": med["backbone"], "ahd_decoder_ms": med["ahd"], "bilinear_decoder_ms": med["bilinear"],
            "ahd_over_bilinear": med["ahd"] / med["bilinear"],
            "ahd_share_of_forward": med["ahd"] / med["forward_again"],
            "forward_min_ms": low["forward"], "render_min_ms": low["render"], "ahd_decoder_min_ms": low["ahd"],
            "bilinear_decoder_min_ms": low["bilinear"],
            "threads": THREADS, "repeats": int(repeats), "world": world, **conditions}


def openmp_wait() -> str:
    """How torch's OpenMP threads wait between parallel regions in this process, as the environment
    set it when torch loaded (the timing depends on it: see `mapnav.cli`)."""
    policy, spins = os.environ.get("OMP_WAIT_POLICY"), os.environ.get("GOMP_SPINCOUNT")
    if spins is not None:
        return f"GOMP_SPINCOUNT={spins}" + (f", OMP_WAIT_POLICY={policy}" if policy else "")
    return f"OMP_WAIT_POLICY={policy}" if policy else "the OpenMP runtime's default"


# --- ablation ----------------------------------------------------------------------------------------

def run_checkpoint(run_dir: Path) -> tuple[Path, str, str] | None:
    """(checkpoint, note, short label) of a training run dir: final.safetensors, else last.safetensors."""
    run_dir = Path(run_dir)
    final, last = run_dir / "final.safetensors", run_dir / "last.safetensors"
    if final.is_file():
        return final, "final", "final"
    if not last.is_file():
        return None
    step = total = None
    try:
        step = json.loads(last.with_suffix(".json").read_text()).get("meta", {}).get("step")
    except (OSError, json.JSONDecodeError, AttributeError):
        pass
    try:
        total = json.loads((run_dir / "state.json").read_text())["config"]["steps"]
    except (OSError, json.JSONDecodeError, KeyError, TypeError):
        pass
    if step is None:
        return last, "last checkpoint (not final)", "last"
    return last, f"last checkpoint (step {step}/{total}, not final)", f"last {step}/{total}"


def _run_loss(run_dir: Path, doc: dict[str, Any]) -> str:
    train = (doc.get("meta") or {}).get("train") or {}
    if "loss" in train:
        return str(train["loss"])
    try:
        return str(json.loads((Path(run_dir) / "state.json").read_text())["config"]["loss"])
    except (OSError, json.JSONDecodeError, KeyError, TypeError):
        return "?"


def run_dirs_under(root: str | Path) -> list[Path]:
    """The sub-directories of `root` that hold a checkpoint (sorted by name)."""
    root = Path(root)
    if not root.is_dir():
        raise MapnavError(f"ablation runs directory not found: {root}")
    dirs = [d for d in sorted(root.iterdir()) if d.is_dir() and run_checkpoint(d) is not None]
    if not dirs:
        raise MapnavError(f"no training runs with final.safetensors or last.safetensors under {root}")
    return dirs


def ablation_table(run_dirs: list[str | Path], data_dir: str | Path | None = None, threshold: float | None = None,
                   max_samples: int | None = None, text_encoder=None, repeats: int = 10,
                   progress: bool = False) -> list[dict[str, Any]]:
    """One row per run: decoder / loss / fusion, peak-in-region, mass, refusal acc, false refusals, forward ms.

    Runs without a checkpoint are skipped with a row that says so; a run still training is scored on
    its last checkpoint and its `note` says which step.
    """
    from mapnav.robomap.model import load_model

    data_dir = Path(data_dir) if data_dir is not None else heldout_data_dir(progress=progress)
    if text_encoder is None:
        from mapnav.robomap.text import TextEncoder

        text_encoder = TextEncoder()
    rows = []
    for run in map(Path, run_dirs):
        found = run_checkpoint(run)
        if found is None:
            rows.append({"run": run.name, "note": "no checkpoint", "checkpoint": None})
            continue
        ckpt, note, label = found
        model, doc = load_model(ckpt)
        thr = threshold if threshold is not None else refuse_threshold(doc)[0]
        m = evaluate_grounding(model, data_dir, threshold=thr, max_samples=max_samples, text_encoder=text_encoder,
                               progress=progress)
        cfg = doc.get("model", {})
        rows.append({
            "run": run.name, "decoder": cfg.get("decoder", {}).get("name", "?"), "loss": _run_loss(run, doc),
            "fusion": cfg.get("backbone", {}).get("fusion", "?"),
            "peak_in_region": m["overall"]["peak_in_region"], "mass_in_region": m["overall"]["mass_in_region"],
            "refusal_acc": m["absent"]["refusal_acc"], "false_refusal": m["overall"]["false_refusal"],
            "accuracy": m["accuracy"], "forward_ms": forward_ms(model, repeats), "threshold": thr,
            "samples": m["samples"], "checkpoint": str(ckpt), "note": note, "label": label,
        })
    return rows


# --- the held-out benchmark set ----------------------------------------------------------------------

def cache_root() -> Path:
    env = os.environ.get("MAPNAV_CACHE")
    return Path(env) if env else Path.home() / ".cache" / "mapnav"


def heldout_config():
    """The DatagenConfig of the benchmark set (= data/grounding-bench): held-out seeds, TEST phrasings."""
    from mapnav.robomap.datagen import HELDOUT_SEED_BASE, DatagenConfig

    return DatagenConfig(worlds=HELDOUT_WORLDS, views_per_world=HELDOUT_VIEWS,
                         seed_base=HELDOUT_SEED_BASE + HELDOUT_SEED_OFFSET, phrasing_split="test", split="val",
                         use="benchmark")


def _is_complete(directory: Path, cfg) -> bool:
    from mapnav.robomap.datagen import VAL_SHARD_BASE
    from mapnav.robomap.dataset import MANIFEST

    path = directory / MANIFEST
    if not path.is_file():
        return False
    try:
        have = {e["file"] for e in json.loads(path.read_text())["shards"]}
    except (OSError, json.JSONDecodeError, KeyError, TypeError):
        return False
    n = math.ceil(2 * cfg.worlds / cfg.worlds_per_shard)  # two generators per seed
    return all(f"shard_{VAL_SHARD_BASE + k:05d}.npz" in have for k in range(n))


def heldout_data_dir(cache_dir: str | Path | None = None, progress: bool = True, workers: int = 2) -> Path:
    """The held-out benchmark shards, generated once (deterministically, resumably) into the cache.

    Location: `cache_dir`, else $MAPNAV_CACHE/bench-grounding-v1, else ~/.cache/mapnav/bench-grounding-v1.
    """
    from mapnav.robomap.datagen import generate

    directory = Path(cache_dir) if cache_dir is not None else cache_root() / BENCH_CACHE_NAME
    cfg = heldout_config()
    if not _is_complete(directory, cfg):
        generate(directory, cfg, workers=workers, progress=progress)
    return directory
