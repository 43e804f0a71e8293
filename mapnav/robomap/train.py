"""Training RoboMAP on `mapnav datagen` shards: the paper's recipe scaled to a 2-core CPU.

AdamW (0.9, 0.999), weight decay 0.1 on weights (not norms/biases), linear warm-up then cosine decay,
frozen text encoder (one embedding per distinct text, computed once), photometric augmentation only
for images (a flip would swap left and right), optional rewording of instructions (`rephrase`),
bf16 autocast on CUDA, and on a CPU that computes bf16 itself when `bf16` (else fp32). `init` starts
from a trained model's weights (fine-tuning; its config must be the one named). Checkpoints in OUT/:
last.safetensors + last.json (model, fp32), last.optim.safetensors (AdamW moments) and state.json
(step); `resume=True` continues exactly: the sample order and the augmentation noise are functions of
(seed, step), not of process history.
Validation: peak-in-region accuracy on the `val` split (present: argmax pixel inside the eval mask;
absent: peak < refuse_threshold).
"""

from __future__ import annotations

import json
import math
import time
from pathlib import Path
from typing import Any, Literal

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from mapnav.errors import MapnavError
from mapnav.grounding import DEFAULT_REFUSE_THRESHOLD

class TrainConfig(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)

    data: Path
    model: str = "sim-small"
    decoder: str | None = None  # override the model's decoder (ablation)
    fusion: Literal["film", "attention", "film_attention"] | None = None
    loss: Literal["bce", "softmax_ce"] = "bce"
    presence_weight: float = Field(0.0, ge=0.0)  # + this x losses.presence_loss (the peak against present / absent)
    presence_from: int = Field(0, ge=0)  # the step it starts: localisation first, then the peak's level
    steps: int = 2000
    batch_size: int = 16
    lr: float = 2e-3
    warmup_steps: int = 100
    min_lr_ratio: float = 0.02
    weight_decay: float = 0.1
    augment_strength: float = 1.0
    relation_balance: float = Field(0.0, ge=0.0, le=1.0)  # 0: data frequencies; 1: every relation equally often
    rephrase: float = Field(0.0, ge=0.0, le=1.0)  # chance a sample's instruction is swapped for a rewording
    rephrase_per_spec: int = Field(8, ge=1)  # rewordings made (and embedded) per distinct goal spec
    seed: int = 0
    val_every: int = 500
    val_samples: int = 512
    checkpoint_every: int = 250
    refuse_threshold: float = DEFAULT_REFUSE_THRESHOLD  # val monitoring only; the shipped one is calibrated
    out: Path = Path("runs/sim-small")
    init: Path | None = None  # start from these weights (fine-tuning): a model file of the same config
    bf16: bool = False  # bf16 autocast on a CPU with bf16 units (AMX / AVX512-BF16); CUDA always autocasts
    ship: Path | None = None  # where the final fp16 model goes (None: OUT/final.safetensors only)

    @field_validator("model")
    @classmethod
    def _known_model(cls, v: str) -> str:
        from mapnav.robomap.model import MODEL_CONFIGS

        if v not in MODEL_CONFIGS:
            raise ValueError(f"unknown model {v!r}; valid models: {', '.join(sorted(MODEL_CONFIGS))}")
        return v

    @field_validator("decoder")
    @classmethod
    def _known_decoder(cls, v: str | None) -> str | None:
        from mapnav.robomap.decoder import DECODERS

        if v is not None and v not in DECODERS:
            raise ValueError(f"unknown decoder {v!r}; valid decoders: {', '.join(sorted(DECODERS))}")
        return v

    @field_validator("steps", "batch_size", "val_every", "checkpoint_every", "val_samples")
    @classmethod
    def _positive(cls, v: int) -> int:
        if v <= 0:
            raise ValueError("must be positive")
        return v


CONFIG_KINDS = ("grounding", "text", "ground_stream", "confidence")  # `kind:` in a training config: the image model,
# the text side, the ground-plane relation stream (mapnav.robomap.ground_train) or the confidence calibration


def _read_config(path: Path) -> tuple[dict, Any]:
    from mapnav.fileio import read_text_file
    from mapnav.yamlfile import parse_yaml

    path = Path(path)
    if not path.is_file():
        raise MapnavError(f"training config not found: {path}")
    raw, root = parse_yaml(read_text_file(path, "training config"), str(path))
    raw = {} if raw is None else raw
    if not isinstance(raw, dict):
        raise MapnavError(f"{path} must be a mapping of training settings")
    return raw, root


def config_kind(path: Path) -> str:
    """What a training config trains: its `kind:` ("grounding" when absent)."""
    kind = _read_config(path)[0].get("kind", "grounding")
    if kind not in CONFIG_KINDS:
        raise MapnavError(f"{path}: field 'kind': must be one of {', '.join(CONFIG_KINDS)}, not {kind!r}")
    return kind


def validated_config(path: Path, cls, overrides: dict, kind: str = "grounding"):
    """Read and validate a training config as `cls`; every mistake is one MapnavError naming the file,
    line and field."""
    from mapnav.yamlfile import line_of

    raw, root = _read_config(path)
    if raw.get("kind", "grounding") != kind:
        raise MapnavError(f"{path}: field 'kind': expected {kind!r}, got {raw.get('kind')!r}")
    raw.pop("kind", None)
    raw.update({k: v for k, v in overrides.items() if v is not None})
    try:
        cfg = cls(**raw)
    except ValidationError as exc:
        err = exc.errors()[0]
        loc = tuple(err["loc"])
        field = ".".join(str(x) for x in loc) or "(root)"
        line = line_of(root, loc) if loc and loc[0] not in overrides else None
        where = f" (line {line})" if line else ""
        msg = "unknown key" if err["type"] == "extra_forbidden" else err["msg"]
        raise MapnavError(f"{path}: field {field!r}: {msg}{where}") from None
    return cfg  # relative paths (data, out, ship) are relative to the working directory


def load_train_config(path: Path, **overrides) -> TrainConfig:
    """Read and validate an image-model training config (see `validated_config`)."""
    return validated_config(path, TrainConfig, overrides)


def lr_at(step: int, cfg: TrainConfig) -> float:
    """Linear warm-up to cfg.lr over warmup_steps, then cosine decay to lr * min_lr_ratio at cfg.steps."""
    if step < cfg.warmup_steps:
        return cfg.lr * (step + 1) / cfg.warmup_steps
    t = (step - cfg.warmup_steps) / max(1, cfg.steps - cfg.warmup_steps)
    return cfg.lr * (cfg.min_lr_ratio + (1 - cfg.min_lr_ratio) * 0.5 * (1 + math.cos(math.pi * min(t, 1.0))))


def build_from_config(cfg: TrainConfig):
    from dataclasses import replace

    from mapnav.robomap.model import build_model, model_config

    mc = model_config(cfg.model)
    if cfg.decoder is not None:
        mc = replace(mc, decoder=replace(mc.decoder, name=cfg.decoder))
    if cfg.fusion is not None:
        mc = replace(mc, backbone=replace(mc.backbone, fusion=cfg.fusion))
    return build_model(mc)


def init_from(model: torch.nn.Module, path: Path) -> None:
    """Load a trained model's weights into `model` (fine-tuning); a file of another architecture is an error."""
    from mapnav.robomap.model import load_model

    if not path.is_file():
        raise MapnavError(f"init weights not found: {path}")
    loaded, _ = load_model(path)
    try:
        model.load_state_dict(loaded.state_dict())
    except RuntimeError as exc:
        raise MapnavError(f"{path} does not match the model being trained: {str(exc).splitlines()[0]}") from None


def make_optimizer(model: torch.nn.Module, cfg: TrainConfig) -> torch.optim.AdamW:
    decay = [p for p in model.parameters() if p.ndim >= 2]
    no_decay = [p for p in model.parameters() if p.ndim < 2]
    return torch.optim.AdamW([{"params": decay, "weight_decay": cfg.weight_decay},
                              {"params": no_decay, "weight_decay": 0.0}], lr=cfg.lr, betas=(0.9, 0.999))


def save_optimizer(opt: torch.optim.Optimizer, path: Path) -> None:
    from safetensors.torch import save_file

    tensors = {}
    for idx, st in opt.state_dict()["state"].items():
        for k, v in st.items():
            tensors[f"{idx}.{k}"] = torch.as_tensor(v).detach().cpu().contiguous()
    tmp = path.with_suffix(".tmp")
    save_file(tensors, str(tmp))
    tmp.replace(path)


def load_optimizer(opt: torch.optim.Optimizer, path: Path) -> None:
    from mapnav.robomap.model import read_safetensors

    tensors = read_safetensors(path)
    sd = opt.state_dict()
    state: dict[int, dict[str, torch.Tensor]] = {}
    for key, v in tensors.items():
        idx, name = key.split(".", 1)
        state.setdefault(int(idx), {})[name] = v
    sd["state"] = state
    opt.load_state_dict(sd)


def sample_indices(step: int, batch: int, n: int, order_of) -> np.ndarray:
    """Dataset indices of batch `step`: positions step*batch ... in the concatenated per-epoch orders."""
    pos = np.arange(step * batch, (step + 1) * batch)
    return np.array([order_of(int(p // n))[int(p % n)] for p in pos])


def rewordings(texts: list[str], per_spec: int, seed: int) -> tuple[list[str], list[np.ndarray]]:
    """(extra texts, per text id the ids into texts + extra of its goal spec's rewordings).

    Rewordings come from `phrasings.recombined_templates` (TRAIN wordings only), `per_spec` per distinct
    spec, fixed by `seed` and the order of first appearance, so a resumed run embeds the same table.
    A text no template words (a hand-written dataset) gets no rewordings.
    """
    from mapnav.tasks.phrasings import parse, rephrase

    spec_ids: dict[str, int] = {}
    spec_of: list[int] = []
    specs = []
    for t in texts:
        spec = parse(t)
        if spec is None:
            spec_of.append(-1)
            continue
        key = spec.model_dump_json()
        if key not in spec_ids:
            spec_ids[key] = len(specs)
            specs.append(spec)
        spec_of.append(spec_ids[key])
    index = {t: i for i, t in enumerate(texts)}
    extra: list[str] = []
    per_spec_ids: list[np.ndarray] = []
    for k, spec in enumerate(specs):
        rng = np.random.default_rng([seed, k])
        ids = []
        for _ in range(per_spec):
            t = rephrase(spec, rng)
            if t not in index:
                index[t] = len(texts) + len(extra)
                extra.append(t)
            ids.append(index[t])
        per_spec_ids.append(np.unique(ids))
    empty = np.zeros(0, dtype=np.int64)
    return extra, [per_spec_ids[s] if s >= 0 else empty for s in spec_of]


def reworded_ids(text_ids: torch.Tensor, variants: list[np.ndarray], chance: float, seed: int,
                 step: int) -> torch.Tensor:
    """Each text id swapped, with probability `chance`, for one of its rewordings: a function of (seed, step)."""
    rng = np.random.default_rng([seed, step, 1])
    swap, pick = rng.random(len(text_ids)), rng.random(len(text_ids))
    out = text_ids.clone()
    for i, t in enumerate(text_ids.tolist()):
        v = variants[t]
        if len(v) and swap[i] < chance:
            out[i] = int(v[int(pick[i] * len(v))])
    return out


def collate(ds, indices) -> dict[str, torch.Tensor]:
    items = [ds[int(i)] for i in indices]
    return {k: torch.stack([it[k] for it in items]) for k in items[0]}


@torch.inference_mode()
def evaluate(model, ds, text_emb: torch.Tensor, cfg: TrainConfig, device: str = "cpu") -> dict[str, float]:
    """Peak-in-region accuracy: present -> argmax in eval mask; absent -> peak < refuse_threshold."""
    model.eval()
    n = min(len(ds), cfg.val_samples)
    idx = np.linspace(0, len(ds) - 1, n).round().astype(int)
    hits = {"present": [0, 0], "absent": [0, 0]}
    for lo in range(0, n, 32):
        b = collate(ds, idx[lo: lo + 32])
        logits = model(model.normalise(b["rgb"].to(device)), text_emb[b["text_id"]].to(device))
        heat = model.heatmap(logits)[:, 0].cpu()  # [B, 224, 224]
        flat = heat.flatten(1)
        peak, arg = flat.max(dim=1)
        for i in range(len(peak)):
            if int(b["kind"][i]) == 0:
                hits["absent"][0] += bool(peak[i] < cfg.refuse_threshold)
                hits["absent"][1] += 1
            else:
                hits["present"][0] += bool(b["eval_mask"][i].flatten()[arg[i]])
                hits["present"][1] += 1
    model.train()
    total = sum(h[1] for h in hits.values())
    out = {"val_acc": sum(h[0] for h in hits.values()) / max(total, 1)}
    for k, (ok, cnt) in hits.items():
        out[f"val_acc_{k}"] = ok / cnt if cnt else float("nan")
    return out


@torch.inference_mode()
def calibrate_refusal(model, ds, text_emb: torch.Tensor, max_false_refusal: float = 0.1,
                      device: str = "cpu") -> dict[str, float]:
    """The refusal threshold on the heatmap peak, chosen on the val split: the highest threshold whose
    false-refusal rate on present targets stays <= max_false_refusal (refusing as many absent targets
    as that allows). The benchmark set is never used to choose it."""
    model.eval()
    present, absent = [], []
    for lo in range(0, len(ds), 32):
        b = collate(ds, range(lo, min(lo + 32, len(ds))))
        logits = model(model.normalise(b["rgb"].to(device)), text_emb[b["text_id"]].to(device))
        peak = model.heatmap(logits)[:, 0].flatten(1).max(dim=1).values.cpu().numpy()
        for i, k in enumerate(b["kind"].tolist()):
            (absent if k == 0 else present).append(float(peak[i]))
    model.train()
    return threshold_from_peaks(present, absent, max_false_refusal)


def threshold_from_peaks(present, absent, max_false_refusal: float = 0.1) -> dict[str, float]:
    """The refusal threshold from val heatmap peaks of present and absent targets: the highest whose
    false-refusal rate (present peaks below it) stays <= max_false_refusal."""
    present_arr, absent_arr = np.sort(np.asarray(present, dtype=np.float64)), np.asarray(absent, dtype=np.float64)
    if len(present_arr) == 0:
        return {}
    t = float(np.clip(np.quantile(present_arr, max_false_refusal), 0.02, 0.98))
    return {"refuse_threshold": round(t, 4),
            "calibration_false_refusal": float((present_arr < t).mean()),
            "calibration_refusal_accuracy": float((absent_arr < t).mean()) if len(absent_arr) else float("nan"),
            "calibration_samples": int(len(present_arr) + len(absent_arr))}


def train(cfg: TrainConfig, resume: bool = False, progress: bool = True, until: int | None = None,
          text_encoder=None) -> dict[str, float]:
    """Run (or continue) training; returns the final metrics. Writes checkpoints to cfg.out.

    `until` stops (with a checkpoint) after that many steps of the cfg.steps schedule: a time-boxed
    session that a later `resume=True` continues as if never interrupted.
    """
    from mapnav.fileio import ensure_dir
    from mapnav.robomap.dataset import GroundingDataset, photometric_augment
    from mapnav.robomap.losses import get_loss, presence_head_loss, presence_loss
    from mapnav.robomap.model import load_model, save_model
    from mapnav.robomap.precision import native_bf16
    from mapnav.robomap.text import TextEncoder

    torch.set_num_threads(2)
    device = "cuda" if torch.cuda.is_available() else "cpu"
    torch.manual_seed(cfg.seed)
    out = Path(cfg.out)
    ds = GroundingDataset(cfg.data, "train")  # bad data fails before anything is written
    try:
        val = GroundingDataset(cfg.data, "val")
    except MapnavError:
        val = None
    if resume and not (out / "state.json").is_file():
        raise MapnavError(f"nothing to resume in {out}: no state.json (train without --resume first)")
    ensure_dir(out)
    encoder = text_encoder or TextEncoder()
    loss_fn = get_loss(cfg.loss)

    model = build_from_config(cfg)
    if cfg.init is not None and not resume:
        init_from(model, Path(cfg.init))
    tokens = model.text_tokens
    extra, variants = rewordings(list(ds.texts), cfg.rephrase_per_spec, cfg.seed) if cfg.rephrase > 0 else ([], [])
    text_emb = torch.from_numpy(encoder.encode(list(ds.texts) + extra, tokens=tokens))  # [T, (1 + tokens,) 384]
    val_emb = torch.from_numpy(encoder.encode(val.texts, tokens=tokens)) if val is not None else None
    opt = make_optimizer(model, cfg)
    start = 0
    last = out / "last.safetensors"
    if resume:
        if not (out / "state.json").is_file():
            raise MapnavError(f"nothing to resume in {out}: no state.json (train without --resume first)")
        loaded, _ = load_model(last)
        model.load_state_dict(loaded.state_dict())
        load_optimizer(opt, out / "last.optim.safetensors")
        start = int(json.loads((out / "state.json").read_text())["step"])
    model.to(device).train()
    autocast = device == "cuda" or (cfg.bf16 and native_bf16())

    orders: dict[int, np.ndarray] = {}

    def order_of(epoch: int) -> np.ndarray:
        if epoch not in orders:
            orders[epoch] = ds.epoch_order(cfg.seed, epoch, relation_balance=cfg.relation_balance)
        return orders[epoch]

    def checkpoint(step: int) -> None:
        save_model(model, last, half=False, meta={"step": step})
        save_optimizer(opt, out / "last.optim.safetensors")
        (out / "state.json").write_text(json.dumps({"step": step, "config": cfg.model_dump(mode="json")}))

    metrics: dict[str, float] = {}
    log = open(out / "metrics.jsonl", "a")
    bar = None
    if progress:
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn, TimeRemainingColumn

        bar = Progress(TextColumn("train"), BarColumn(), TextColumn("{task.completed}/{task.total}"),
                       TextColumn("loss {task.fields[loss]:.4f}"), TimeElapsedColumn(), TimeRemainingColumn())
        task = bar.add_task("train", total=cfg.steps, completed=start, loss=float("nan"))
        bar.start()
    t0, ema = time.perf_counter(), None
    stop = cfg.steps if until is None else min(int(until), cfg.steps)
    try:
        for step in range(start, stop):
            for g in opt.param_groups:
                g["lr"] = lr_at(step, cfg)
            gen = torch.Generator().manual_seed(cfg.seed * 1_000_003 + step)
            batch = collate(ds, sample_indices(step, cfg.batch_size, len(ds), order_of))
            images = model.normalise(photometric_augment(batch["rgb"], gen, cfg.augment_strength).to(device))
            text_ids = batch["text_id"]
            if cfg.rephrase > 0:
                text_ids = reworded_ids(text_ids, variants, cfg.rephrase, cfg.seed, step)
            with torch.autocast(device, dtype=torch.bfloat16, enabled=autocast):
                logits, presence = model.logits_and_presence(images, text_emb[text_ids].to(device))
            target = batch["target"].to(device)
            loss = loss_fn(logits, target)
            if presence is not None:  # the presence head: is the target anywhere in the image
                loss = loss + presence_head_loss(presence, target)
            if cfg.presence_weight > 0 and step >= cfg.presence_from:
                loss = loss + cfg.presence_weight * presence_loss(logits, target)
            opt.zero_grad(set_to_none=True)
            loss.backward()
            opt.step()
            lv = float(loss.detach())
            ema = lv if ema is None else 0.95 * ema + 0.05 * lv
            done = step + 1
            if bar is not None:
                bar.update(task, completed=done, loss=ema)
            record = {"step": done, "loss": lv, "lr": opt.param_groups[0]["lr"]}
            if val is not None and (done % cfg.val_every == 0 or done == cfg.steps):
                metrics = evaluate(model, val, val_emb, cfg, device)
                record.update(metrics)
            log.write(json.dumps(record) + "\n")
            if done % cfg.checkpoint_every == 0 or done == stop:
                checkpoint(done)
    finally:
        log.close()
        if bar is not None:
            bar.stop()
    metrics = {"loss_ema": ema if ema is not None else float("nan"), **metrics,
               "seconds": time.perf_counter() - t0, "steps": stop}
    if stop < cfg.steps:
        return metrics
    model.cpu()
    if val is not None:
        metrics.update(calibrate_refusal(model, val, val_emb))
    save_model(model, out / "final.safetensors", half=True, meta={"train": cfg.model_dump(mode="json"), **metrics})
    if cfg.ship is not None:
        from mapnav.robomap.model import pin_weights

        save_model(model, Path(cfg.ship), half=True, meta={"train": cfg.model_dump(mode="json"), **metrics})
        pin_weights(Path(cfg.ship))  # the integrity pin the loader checks for shipped weights
    return metrics
