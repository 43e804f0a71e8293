"""Sharded grounding data: the format `mapnav datagen` writes (`write_shard`) and the torch Dataset reading it.

Directory layout
  DIR/manifest.json     {"format": "mapnav-grounding-shards", "version": 1, "image_size": 224,
                         "shards": [{"file": "shard_00000.npz", "split": "train" | "val",
                                     "frames": F, "samples": S}, ...]}
  DIR/shard_NNNNN.npz   np.savez_compressed, read with allow_pickle=False (no object arrays), holding
    rgb          uint8   [F, 224, 224, 3]  rendered frames
    frame_index  int32   [S]               sample -> frame
    text         <U..    [S]               instruction (a fixed-width unicode array: no pickle, no sidecar)
    relation     <U..    [S]               goal relation name ("between", "absent", ...)
    kind         uint8   [S]               label kind: 0 empty/absent, 1 mask, 2 box, 3 points
    mask_bits    uint8   [S, 224*224/8]    np.packbits of the label mask (row-major), kind 1
    box          float32 [S, 4]            (u0, v0, u1, v1) pixels, kind 2 (NaN otherwise)
    points       float32 [S, P, 2]         (u, v) pixels, NaN-padded, kind 3
    eval_bits    uint8   [S, 224*224/8]    packbits of the region's visible pixels: peak-in-region scoring
    world_seed   int64   [S]               which generated world the frame came from (splits by world)
  and, in shards written with the view geometry (all that `mapnav datagen` writes now):
    depth        float16 [F, 224, 224]     metres along the optical axis (>= 40: no hit)
    K            float32 [F, 3, 3]         intrinsics
    T_world_cam  float64 [F, 4, 4]         camera (OpenCV) -> world
    spec         <U..    [S]               the goal spec as JSON ("" for absent samples)
    ground_bits  uint8   [S, rows*cols/8]  packbits of the spec's whole region (seen or not) on the view's
                                           ground grid (mapnav.mapping.ground.GROUND_GRID)
Pixel coordinates are the continuous frame of synthesis.py (u right, v down, pixel centres at +0.5).
Shards and the manifest are written to a temporary name and renamed: nothing half-written is left.

The Dataset synthesises the target heatmap per sample with synthesis.py and returns uint8 images;
photometric augmentation (`photometric_augment`) runs on batches in the training loop, never geometric.
"""

from __future__ import annotations

import json
import os
from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path
from typing import Iterator

import numpy as np
import torch

from mapnav.errors import MapnavError
from mapnav.fileio import read_json_config
from mapnav.tasks import synthesis

FORMAT = "mapnav-grounding-shards"
VERSION = 1
SIZE = 224
PACKED = SIZE * SIZE // 8
KIND_EMPTY, KIND_MASK, KIND_BOX, KIND_POINTS = 0, 1, 2, 3
SPLITS = ("train", "val")
MANIFEST = "manifest.json"


@dataclass
class Sample:
    """One label as the data generator produces it (before packing)."""

    frame_index: int
    text: str
    relation: str
    kind: int
    eval_mask: np.ndarray  # bool [224, 224]
    mask: np.ndarray | None = None  # bool [224, 224], kind 1
    box: tuple[float, float, float, float] | None = None  # kind 2
    points: np.ndarray | None = None  # float [P, 2], kind 3
    world_seed: int = 0
    spec: str = ""  # GoalSpec JSON; "" for absent samples
    ground: np.ndarray | None = None  # bool [rows, cols] on GROUND_GRID: the region on the view's ground


VIEW_ARRAYS = ("depth", "K", "T_world_cam")
GROUND_ARRAYS = (*VIEW_ARRAYS, "spec", "ground_bits")  # what ground-plane scoring and training read


def pack_ground(mask: np.ndarray | None) -> np.ndarray:
    from mapnav.mapping.ground import GROUND_GRID

    if mask is None:
        return np.zeros(GROUND_GRID.rows * GROUND_GRID.cols // 8, dtype=np.uint8)
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != GROUND_GRID.shape:
        raise MapnavError(f"ground labels must be {GROUND_GRID.shape}, got {mask.shape}")
    return np.packbits(mask.reshape(-1))


def unpack_ground(bits: np.ndarray) -> np.ndarray:
    """uint8 [rows*cols/8] -> bool [rows, cols] on GROUND_GRID."""
    from mapnav.mapping.ground import GROUND_GRID

    n = GROUND_GRID.rows * GROUND_GRID.cols
    return np.unpackbits(bits, count=n).reshape(GROUND_GRID.shape).astype(bool)


def _pack(mask: np.ndarray | None) -> np.ndarray:
    if mask is None:
        return np.zeros(PACKED, dtype=np.uint8)
    mask = np.asarray(mask, dtype=bool)
    if mask.shape != (SIZE, SIZE):
        raise MapnavError(f"label masks must be {SIZE}x{SIZE}, got {mask.shape}")
    return np.packbits(mask.reshape(-1))


def unpack_mask(bits: np.ndarray) -> np.ndarray:
    """uint8 [224*224/8] -> bool [224, 224]."""
    return np.unpackbits(bits, count=SIZE * SIZE).reshape(SIZE, SIZE).astype(bool)


def write_shard(directory: Path, index: int, rgb: np.ndarray, samples: list[Sample], split: str = "train",
                views: dict[str, np.ndarray] | None = None) -> Path:
    """Write shard `index` (rgb uint8 [F, 224, 224, 3] + its samples) and add it to the manifest.

    views: the frames' geometry (`VIEW_ARRAYS`: depth [F, 224, 224], K [F, 3, 3], T_world_cam [F, 4, 4]);
    with it the samples' specs and ground labels are written too.
    """
    directory = Path(directory)
    if split not in SPLITS:
        raise MapnavError(f"unknown split {split!r}; valid: {', '.join(SPLITS)}")
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 4 or rgb.shape[1:] != (SIZE, SIZE, 3):
        raise MapnavError(f"shard frames must be uint8 [F, {SIZE}, {SIZE}, 3], got {rgb.dtype} {rgb.shape}")
    if not samples:
        raise MapnavError("a shard needs at least one sample")
    p_max = max([1] + [len(np.asarray(s.points).reshape(-1, 2)) for s in samples if s.points is not None])
    points = np.full((len(samples), p_max, 2), np.nan, dtype=np.float32)
    box = np.full((len(samples), 4), np.nan, dtype=np.float32)
    for i, s in enumerate(samples):
        if not 0 <= s.frame_index < len(rgb):
            raise MapnavError(f"sample {i} refers to frame {s.frame_index}, shard has {len(rgb)}")
        if s.kind == KIND_POINTS:
            pts = np.asarray(s.points, dtype=np.float32).reshape(-1, 2)
            points[i, : len(pts)] = pts
        elif s.kind == KIND_BOX:
            box[i] = np.asarray(s.box, dtype=np.float32)
        elif s.kind == KIND_MASK and s.mask is None:
            raise MapnavError(f"sample {i} is a mask label without a mask")
        elif s.kind not in (KIND_EMPTY, KIND_MASK):
            raise MapnavError(f"sample {i} has unknown label kind {s.kind}")
    arrays = {
        "rgb": rgb,
        "frame_index": np.array([s.frame_index for s in samples], dtype=np.int32),
        "text": np.array([s.text for s in samples], dtype=str),
        "relation": np.array([s.relation for s in samples], dtype=str),
        "kind": np.array([s.kind for s in samples], dtype=np.uint8),
        "mask_bits": np.stack([_pack(s.mask if s.kind == KIND_MASK else None) for s in samples]),
        "box": box,
        "points": points,
        "eval_bits": np.stack([_pack(s.eval_mask) for s in samples]),
        "world_seed": np.array([s.world_seed for s in samples], dtype=np.int64),
    }
    if views is not None:
        missing = [k for k in VIEW_ARRAYS if k not in views or len(views[k]) != len(rgb)]
        if missing:
            raise MapnavError(f"view geometry needs {', '.join(VIEW_ARRAYS)} for each of the {len(rgb)} frames; "
                              f"missing or mis-sized: {', '.join(missing)}")
        arrays["depth"] = np.asarray(views["depth"], dtype=np.float16)
        arrays["K"] = np.asarray(views["K"], dtype=np.float32)
        arrays["T_world_cam"] = np.asarray(views["T_world_cam"], dtype=np.float64)
        arrays["spec"] = np.array([s.spec for s in samples], dtype=str)
        arrays["ground_bits"] = np.stack([pack_ground(s.ground) for s in samples])
    directory.mkdir(parents=True, exist_ok=True)
    name = f"shard_{index:05d}.npz"
    tmp = directory / f".{name}.tmp.npz"
    np.savez_compressed(tmp, **arrays)
    os.replace(tmp, directory / name)
    manifest = _read_manifest(directory) if (directory / MANIFEST).is_file() else {
        "format": FORMAT, "version": VERSION, "image_size": SIZE, "shards": []}
    shards = [e for e in manifest["shards"] if e["file"] != name]
    shards.append({"file": name, "split": split, "frames": int(len(rgb)), "samples": len(samples)})
    manifest["shards"] = sorted(shards, key=lambda e: e["file"])
    tmp_m = directory / f".{MANIFEST}.tmp"
    tmp_m.write_text(json.dumps(manifest, indent=2))
    os.replace(tmp_m, directory / MANIFEST)
    return directory / name


def _read_manifest(directory: Path) -> dict:
    path = Path(directory) / MANIFEST
    if not path.is_file():
        raise MapnavError(f"no {MANIFEST} in {directory}: not a dataset written by `mapnav datagen`")
    doc = read_json_config(path, FORMAT, f"{FORMAT} v{VERSION} manifest")
    if doc.get("version") != VERSION:
        raise MapnavError(f"{path} is not a {FORMAT} v{VERSION} manifest")
    return doc


def load_shard(path: Path) -> dict[str, np.ndarray]:
    try:
        with np.load(path, allow_pickle=False) as z:
            return {k: z[k] for k in z.files}
    except (OSError, ValueError, KeyError) as exc:
        raise MapnavError(f"cannot read shard {path}: {exc}") from exc


def target_heatmap(kind: int, mask_bits: np.ndarray, box: np.ndarray, points: np.ndarray) -> np.ndarray:
    """The synthesised ground truth M* float32 [224, 224] for one packed label."""
    shape = (SIZE, SIZE)
    if kind == KIND_MASK:
        return synthesis.mask_heatmap(unpack_mask(mask_bits))
    if kind == KIND_BOX:
        return synthesis.box_heatmap(tuple(box), shape)
    if kind == KIND_POINTS:
        pts = points[~np.isnan(points).any(axis=1)]
        return synthesis.point_heatmap(pts, shape)
    return np.zeros(shape, dtype=np.float32)


class GroundingDataset(torch.utils.data.Dataset):
    """Samples of one split: (rgb uint8 [3, 224, 224], text index, target float32 [1, 224, 224], eval bool
    [224, 224], kind). Shards are loaded on demand and kept in a small LRU (iterate shard-grouped)."""

    def __init__(self, directory: Path, split: str = "train", max_cached_shards: int = 4) -> None:
        self.directory = Path(directory)
        manifest = _read_manifest(self.directory)
        self.shards = [e for e in manifest["shards"] if e["split"] == split]
        if not self.shards:
            raise MapnavError(f"{self.directory} has no {split!r} shards")
        self.offsets = np.cumsum([0] + [int(e["samples"]) for e in self.shards])
        self._cache: OrderedDict[int, dict[str, np.ndarray]] = OrderedDict()
        self.max_cached = max_cached_shards
        self.texts: list[str] = []
        self.relations: list[str] = []
        self._text_index: dict[str, int] = {}
        self.text_ids = np.empty(int(self.offsets[-1]), dtype=np.int64)
        for si in range(len(self.shards)):  # text table: read only the small arrays
            with np.load(self.directory / self.shards[si]["file"], allow_pickle=False) as z:
                texts, rels = z["text"], z["relation"]
            for j, (t, r) in enumerate(zip(texts.tolist(), rels.tolist())):
                if t not in self._text_index:
                    self._text_index[t] = len(self.texts)
                    self.texts.append(t)
                self.text_ids[self.offsets[si] + j] = self._text_index[t]
                self.relations.append(r)

    def __len__(self) -> int:
        return int(self.offsets[-1])

    def shard_of(self, index: int) -> tuple[int, int]:
        si = int(np.searchsorted(self.offsets, index, side="right") - 1)
        return si, int(index - self.offsets[si])

    def evenly_spaced(self, max_samples: int | None) -> np.ndarray:
        """Evenly spaced sample indices (all of them when max_samples is None): covers every shard."""
        n = len(self)
        if max_samples is None or max_samples >= n:
            return np.arange(n)
        if max_samples <= 0:
            raise MapnavError(f"--max-samples must be positive, got {max_samples}")
        return np.unique(np.linspace(0, n - 1, max_samples).round().astype(int))

    def by_shard(self, chosen: np.ndarray | None = None,
                 ground: bool = False) -> Iterator[tuple[int, dict[str, np.ndarray], np.ndarray]]:
        """(index of the shard's first sample, the shard's arrays, the local indices of the chosen samples
        in it) for every shard holding any of `chosen` (global indices; None: all), in order. Each shard
        is read once, outside the LRU. `ground`: a shard without `GROUND_ARRAYS` is an error."""
        for si, entry in enumerate(self.shards):
            lo, hi = int(self.offsets[si]), int(self.offsets[si + 1])
            local = np.arange(hi - lo) if chosen is None else chosen[(chosen >= lo) & (chosen < hi)] - lo
            if not len(local):
                continue
            d = load_shard(self.directory / entry["file"])
            if ground and any(k not in d for k in GROUND_ARRAYS):
                raise MapnavError(f"{entry['file']} in {self.directory} has no view geometry or ground labels: "
                                  f"regenerate it with this version of `mapnav datagen`")
            yield lo, d, local

    def _shard(self, si: int) -> dict[str, np.ndarray]:
        if si in self._cache:
            self._cache.move_to_end(si)
            return self._cache[si]
        data = load_shard(self.directory / self.shards[si]["file"])
        self._cache[si] = data
        while len(self._cache) > self.max_cached:
            self._cache.popitem(last=False)
        return data

    def __getitem__(self, index: int) -> dict[str, torch.Tensor]:
        if not 0 <= index < len(self):
            raise IndexError(index)
        si, j = self.shard_of(index)
        d = self._shard(si)
        kind = int(d["kind"][j])
        target = target_heatmap(kind, d["mask_bits"][j], d["box"][j], d["points"][j])
        return {
            "rgb": torch.from_numpy(np.ascontiguousarray(d["rgb"][int(d["frame_index"][j])].transpose(2, 0, 1))),
            "text_id": torch.tensor(int(self.text_ids[index])),
            "target": torch.from_numpy(target)[None],
            "eval_mask": torch.from_numpy(unpack_mask(d["eval_bits"][j])),
            "kind": torch.tensor(kind),
        }

    def epoch_order(self, seed: int, epoch: int, relation_balance: float = 0.0) -> np.ndarray:
        """A shard-grouped shuffle (shards in random order, samples shuffled within): cache-friendly.

        relation_balance b in [0, 1]: each shard's samples are drawn (with replacement, as many as it
        holds) with weight count(relation) ** -b, so relation r is seen in proportion to count_r ** (1 - b):
        0 keeps the data's frequencies, 1 shows every relation (and "absent") equally often. Why: the
        generator yields "near"/"at" 15x as often as "behind", and the targets are per relation.
        """
        rng = np.random.default_rng([seed, epoch])
        weights = None
        if relation_balance > 0:
            _, inverse, counts = np.unique(np.asarray(self.relations), return_inverse=True, return_counts=True)
            weights = counts.astype(np.float64)[inverse] ** -float(relation_balance)
        order = []
        for si in rng.permutation(len(self.shards)):
            lo, hi = int(self.offsets[si]), int(self.offsets[si + 1])
            if weights is None:
                order.append(lo + rng.permutation(hi - lo))
            else:
                w = weights[lo:hi]
                order.append(lo + rng.choice(hi - lo, size=hi - lo, replace=True, p=w / w.sum()))
        return np.concatenate(order)


def photometric_augment(rgb: torch.Tensor, generator: torch.Generator, strength: float = 1.0) -> torch.Tensor:
    """uint8 [B, 3, H, W] -> float [B, 3, H, W] in [0, 1]: brightness, contrast, per-channel colour jitter.

    Photometric only: pixel positions never move, so the image-heatmap correspondence holds.
    """
    x = rgb.float() / 255.0
    b = x.shape[0]

    def u(lo: float, hi: float, *shape: int) -> torch.Tensor:
        return lo + (hi - lo) * torch.rand((b, *shape, 1, 1), generator=generator)

    s = float(strength)
    x = x * u(1 - 0.3 * s, 1 + 0.3 * s, 1)  # brightness
    mean = x.mean(dim=(1, 2, 3), keepdim=True)
    x = (x - mean) * u(1 - 0.3 * s, 1 + 0.3 * s, 1) + mean  # contrast
    x = x * u(1 - 0.1 * s, 1 + 0.1 * s, 3)  # colour jitter (per-channel gain)
    return x.clamp_(0.0, 1.0)
