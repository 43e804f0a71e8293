"""Training the text side (text-only) and choosing on val how the image model hears it.

Kept apart from `mapnav.robomap.understanding` (the text side itself) because choosing the conditioning
runs the whole robomap grounder, which reads the text side.
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torch import nn

from mapnav.robomap.understanding import (EMBED_DIM, TextSide, TextTrainConfig, WordPieces, conditioning_text,
                                          labels, read_understandings, save_text_side, score, template_texts,
                                          training_pool)


def train_text_side(cfg: TextTrainConfig, progress: bool = True, words: WordPieces | None = None,
                    save: bool = True) -> tuple[TextSide, dict[str, Any]]:
    """Train the text side text-only; val = VAL-template sentences (never TEST). Writes cfg.out (pinned
    when it is the shipped file); returns (model, metrics)."""
    torch.set_num_threads(1)  # a small model: one thread is 8x faster than two on a shared 2-core CPU
    torch.manual_seed(cfg.seed)
    words = words or WordPieces()
    t0 = time.perf_counter()
    pool = training_pool(cfg)
    ids, pad = words.ids([t for t, _ in pool])
    y_rel = torch.tensor([labels(s)[0] for _, s in pool])
    y_ref = torch.tensor([labels(s)[1] for _, s in pool])
    frozen = cfg.side.frozen_layers
    feats = None
    if frozen:  # MiniLM's frozen layers run once over the pool, not every step
        feats = torch.zeros(*ids.shape, EMBED_DIM, dtype=torch.half)
        for lo in range(0, len(pool), 256):
            keep = int((~pad[lo: lo + 256]).sum(1).max())
            feats[lo: lo + 256, :keep] = words.features(ids[lo: lo + 256, :keep], pad[lo: lo + 256, :keep], frozen).half()
    val = template_texts("val", cfg.val_samples, cfg.seed + 1)
    model = TextSide(cfg.side)
    model.init_tuned(words)
    tuned = {id(p) for p in model.tuned.parameters()}
    groups = []
    for is_tuned, lr in ((False, cfg.lr), (True, cfg.tuned_lr)):
        mine = [p for p in model.parameters() if (id(p) in tuned) == is_tuned]
        groups += [{"params": [p for p in mine if p.ndim >= 2], "weight_decay": cfg.weight_decay, "base_lr": lr},
                   {"params": [p for p in mine if p.ndim < 2], "weight_decay": 0.0, "base_lr": lr}]
    opt = torch.optim.AdamW([g for g in groups if g["params"]], lr=cfg.lr)
    gen = torch.Generator().manual_seed(cfg.seed)
    history = []
    bar = None
    if progress:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        bar = Progress(TextColumn("text side"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                       TextColumn("loss {task.fields[loss]:.3f}"), TimeElapsedColumn(), TimeRemainingColumn())
        task = bar.add_task("text", total=cfg.steps, loss=float("nan"))
        bar.start()
    ema = None
    best = None  # (val relation + referent accuracy, step, state)
    try:
        for step in range(cfg.steps):
            scale = min(1.0, (step + 1) / cfg.warmup_steps)
            scale *= 0.5 * (1 + math.cos(math.pi * min(1.0, step / cfg.steps))) * 0.98 + 0.02
            for g in opt.param_groups:
                g["lr"] = g["base_lr"] * scale
            idx = torch.randint(len(pool), (cfg.batch_size,), generator=gen)
            b_pad = pad[idx]
            keep = int((~b_pad).sum(1).max())
            x = words.embed(ids[idx, :keep]) if feats is None else feats[idx, :keep].float()
            _, rel, ref = model(x, b_pad[:, :keep])
            loss = nn.functional.cross_entropy(rel, y_rel[idx]) + nn.functional.cross_entropy(
                ref.reshape(-1, ref.shape[-1]), y_ref[idx].reshape(-1))
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            lv = float(loss.detach())
            ema = lv if ema is None else 0.95 * ema + 0.05 * lv
            if bar is not None:
                bar.update(task, completed=step + 1, loss=ema)
            if (step + 1) % cfg.val_every == 0 or step + 1 == cfg.steps:
                model.eval()
                m = score(lambda pairs: read_understandings(model, words, [t for t, _ in pairs]), val)
                model.train()
                history.append({"step": step + 1, "loss": ema, "val_relation": m["relation"],
                                "val_referent": m["referent"]})
                if best is None or m["relation"] + m["referent"] > best[0]:  # chosen on val
                    best = (m["relation"] + m["referent"], step + 1,
                            {k: v.detach().clone() for k, v in model.state_dict().items()})
    finally:
        if bar is not None:
            bar.stop()
    model.load_state_dict(best[2])
    model.eval()
    metrics = {"seconds": round(time.perf_counter() - t0, 1), "history": history, "chosen_step": best[1],
               "val": score(lambda pairs: read_understandings(model, words, [t for t, _ in pairs]), val),
               "train_config": cfg.model_dump(mode="json")}
    if save:
        from mapnav.robomap.model import is_shipped, pin_weights

        out = Path(cfg.out)
        save_text_side(model, out, meta=metrics)
        if is_shipped(out):
            pin_weights(out)  # the loader checks the pin of a shipped file, calibration included
        if cfg.calibrate_image is not None and cfg.calibrate_data is not None:
            metrics["conditioning"] = calibrate_conditioning(out, cfg.calibrate_image, cfg.calibrate_data,
                                                             cfg.min_confidence_candidates, cfg.max_false_refusal,
                                                             progress=progress)
            save_text_side(model, out, meta=metrics)
            if is_shipped(out):
                pin_weights(out)
    return model, metrics


def recalibrate_conditioning(cfg: TextTrainConfig, progress: bool = True) -> dict[str, Any]:
    """Choose the conditioning again for the text side already at cfg.out, with cfg.calibrate_image.

    The choice is keyed to the image weights' sha256, so a new image model needs it redone; the text
    side itself does not depend on the image model, and its weights are left as they are. Only its
    .json changes (re-pinned when shipped)."""
    from mapnav.errors import MapnavError
    from mapnav.fileio import read_json_config, write_text_atomic
    from mapnav.robomap.model import is_shipped, pin_weights
    from mapnav.robomap.understanding import TEXT_FORMAT

    out = Path(cfg.out)
    if cfg.calibrate_image is None or cfg.calibrate_data is None:
        raise MapnavError("--calibrate-only needs calibrate_image and calibrate_data in the config")
    if not out.is_file() or not out.with_suffix(".json").is_file():
        raise MapnavError(f"--calibrate-only: no text side at {out} (+ .json) to calibrate; train it first")
    report = calibrate_conditioning(out, cfg.calibrate_image, cfg.calibrate_data, cfg.min_confidence_candidates,
                                    cfg.max_false_refusal, progress=progress)
    doc = read_json_config(out.with_suffix(".json"), TEXT_FORMAT, "mapnav text-side config")
    doc.setdefault("meta", {})["conditioning"] = report
    write_text_atomic(out.with_suffix(".json"), json.dumps(doc, indent=2))
    if is_shipped(out):
        pin_weights(out)
    return report


def calibrate_conditioning(text_weights: Path, image_weights: Path, val_dir: Path, candidates: list[float],
                           max_false_refusal: float = 0.1, progress: bool = True) -> dict[str, Any]:
    """Choose on val whether (and above which understanding confidence) the image model is given the
    understood goal's canonical TRAIN wording instead of the instruction as worded.

    Each candidate and the as-worded baseline are scored by peak-in-region on val's present samples
    (every distinct (view, text) pair runs once); the best candidate is kept only if it beats the
    baseline, and the refusal threshold is calibrated on val's peaks with it (false refusals <=
    max_false_refusal, `train.threshold_from_peaks`). Returns the val figures and, when conditioning
    wins, the settings `conditioning_for` reads (with the image weights' sha256)."""
    from mapnav.robomap.dataset import GroundingDataset, load_shard, unpack_mask
    from mapnav.robomap.grounder import RobomapGrounder
    from mapnav.robomap.text import sha256_file
    from mapnav.robomap.train import threshold_from_peaks

    torch.set_num_threads(1)
    g = RobomapGrounder(weights=image_weights, text_side=text_weights, conditioning=False, threads=1)
    ds = GroundingDataset(Path(val_dir), "val")
    understood = g.understanding.understand_many(list(ds.texts))
    names = ["as_worded"] + [f"{c:g}" for c in candidates]
    heard = {"as_worded": list(ds.texts)}
    for c in candidates:
        heard[f"{c:g}"] = [conditioning_text(u, t, c) for u, t in zip(understood, ds.texts)]
    distinct = sorted({t for v in heard.values() for t in v})
    emb = dict(zip(distinct, torch.from_numpy(g.text.encode(distinct, tokens=g.model.text_tokens))))
    results: dict[str, list[tuple[bool, float, bool]]] = {n: [] for n in names}  # (present, peak value, hit)
    t0 = time.perf_counter()
    for si in range(len(ds.shards)):
        lo = int(ds.offsets[si])
        d = load_shard(ds.directory / ds.shards[si]["file"])
        jobs = []  # (sample j, text)
        for j in range(len(d["text"])):
            tid = int(ds.text_ids[lo + j])
            jobs += [(j, t) for t in dict.fromkeys(heard[n][tid] for n in names)]
        out: dict[tuple[int, str], tuple[float, bool]] = {}
        for b0 in range(0, len(jobs), 32):
            batch = jobs[b0: b0 + 32]
            rgb = d["rgb"][d["frame_index"][[j for j, _ in batch]]]
            with torch.inference_mode():
                img = torch.from_numpy(np.ascontiguousarray(rgb.transpose(0, 3, 1, 2)))
                heat = g.model.heatmap(g.model(g.model.normalise(img), torch.stack([emb[t] for _, t in batch])))
            flat = heat[:, 0].flatten(1)
            peak, arg = flat.max(dim=1)
            for k, (j, t) in enumerate(batch):
                hit = bool(unpack_mask(d["eval_bits"][j]).reshape(-1)[int(arg[k])])
                out[(j, t)] = (float(peak[k]), hit)
        for j in range(len(d["text"])):
            tid = int(ds.text_ids[lo + j])
            present = str(d["relation"][j]) != "absent"
            for n in names:
                p, hit = out[(j, heard[n][tid])]
                results[n].append((present, p, hit))
        if progress:
            print(f"conditioning calibration: shard {si + 1}/{len(ds.shards)}, {time.perf_counter() - t0:.0f} s",
                  flush=True)
    scores = {n: float(np.mean([h for pr, _, h in r if pr])) for n, r in results.items()}
    report: dict[str, Any] = {"val_peak_in_region": scores, "val_samples": len(ds), "chosen": None,
                              "seconds": round(time.perf_counter() - t0, 1)}
    best = max(names[1:], key=lambda n: scores[n])
    if scores[best] <= scores["as_worded"]:
        return report  # not better on val: the image model keeps hearing the words as said
    present = [p for pr, p, _ in results[best] if pr]
    absent = [p for pr, p, _ in results[best] if not pr]
    cal = threshold_from_peaks(present, absent, max_false_refusal)
    report["refusal_tradeoff"] = {f"{b:g}": threshold_from_peaks(present, absent, b)  # what other bounds would give
                                  for b in (0.06, 0.07, 0.08, 0.085, 0.09, 0.1)}
    report.update(chosen=float(best), min_confidence=float(best), refuse_threshold=cal["refuse_threshold"],
                  calibration=cal, image_sha256=sha256_file(Path(image_weights)), image_weights=Path(image_weights).name)
    return report
