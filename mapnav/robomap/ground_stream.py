"""The ground-plane relation stream: the goal region predicted on the view's ground grid.

Why on the ground: in the image "behind the chair" and "left of the chair" change shape with range
and bearing; on the robot-frame ground grid (`mapnav.mapping.ground`) "behind" is the floor beyond the
chair along the line of sight and "between" the gap joining two footprints, wherever they stand. A
small translation-equivariant network learns that from little data, and the navigator needs the answer
on the ground anyway.

Inputs, all on GROUND_GRID [rows, cols] (the frozen image model supplies what it sees):
- the image model's heatmap of the instruction, lifted (`Lifter.lift`);
- its heatmaps of the named objects ("go to the chair"; slots A and B, B empty for one-object
  relations), lifted;
- the view's geometry: floor cells seen, object-surface hits (log1p);
- coordinates: forward and left position, and the bearing of each cell from the camera (cos, sin).
Conditioning: the relation (the 11 spec relations, or unknown) and the `along` distance, from what the
grounder understood (`Understanding`); FiLM on every block.

Output: logits [rows, cols]; `ground_values` turns them into a heatmap whose shape is the spatial
softmax (scaled to peak 1) and whose height is the grounder's confidence (by default its instruction
heatmap's peak), so the refusal threshold calibrated for that confidence keeps its meaning.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass
from functools import lru_cache
from typing import Callable, Literal, get_args
from pathlib import Path

import numpy as np
import torch
from torch import nn

from mapnav.mapping.ground import GROUND_GRID, GroundGrid, Lifter
from mapnav.robomap.precision import native_bf16
from mapnav.sim.categories import CATEGORIES
from mapnav.tasks.spec import RELATIONS, ROOM, category_of

STREAM_RELATIONS = tuple(RELATIONS) + ("unknown",)  # conditioning classes
UNKNOWN_INDEX = len(STREAM_RELATIONS) - 1
VIEW_CHANNELS = 5  # instruction, object A, object B, floor seen, object hits (then the coordinates)
COLOUR_CHANNELS = 3  # with StreamConfig.floor_colour: the view's RGB lifted (after the view channels)
IN_CHANNELS = VIEW_CHANNELS + 4  # x, y, cos bearing, sin bearing
STREAM_FORMAT = "mapnav-ground-stream"
StreamLayout = Literal["unet", "quarter"]
LAYOUTS = get_args(StreamLayout)
QUARTER = 4  # the quarter layout's cells per side of one of its 1/4-resolution cells
SHIPPED_STREAM = Path(__file__).parent / "weights" / "robomap-ground-stream.safetensors"
# Inference under bf16 autocast on channels_last inputs, the precision the shipped stream was trained
# and chosen on val in (configs/train/ground-stream.yaml, bf16: true), where the CPU computes bf16 itself
# (AMX or AVX512-BF16: 1.8x faster than fp32 there; `mapnav.robomap.precision`), elsewhere fp32. The
# ground regression figures are the same in both (peak-in-region 0.951, refusal accuracy 0.963, false
# refusals 0.049 on its 149 samples).
INFERENCE_BF16 = True


def inference_bf16() -> bool:
    """The stream's inference precision here: bf16 autocast when INFERENCE_BF16 and the CPU computes bf16."""
    return INFERENCE_BF16 and native_bf16()


@dataclass(frozen=True)
class StreamConfig:
    width: int = 32  # unet: channels at 1/2 resolution, 2x at 1/4; quarter: channels at 1/4
    blocks: int = 2  # unet: residual blocks at 1/2 resolution
    dilations: tuple[int, ...] = (1, 2, 4)  # of the 1/4-resolution blocks (receptive field for "between")
    floor_colour: bool = False  # the view's colours lifted onto the grid too (a path is only seen in colour)
    layout: StreamLayout = "unet"  # unet: 1/2 and 1/4 resolution, bilinear up; quarter: 1/4 only, sub-cell head

    def __post_init__(self) -> None:
        if self.layout not in LAYOUTS:
            raise ValueError(f"unknown stream layout {self.layout!r}; valid: {', '.join(LAYOUTS)}")

    @classmethod
    def from_dict(cls, doc: dict) -> "StreamConfig":
        """The config a checkpoint's JSON records (`asdict`); fields it predates keep their defaults."""
        base = cls()
        return cls(width=int(doc["width"]), blocks=int(doc["blocks"]),
                   dilations=tuple(int(d) for d in doc["dilations"]),
                   floor_colour=bool(doc.get("floor_colour", base.floor_colour)),
                   layout=str(doc.get("layout", base.layout)))

    @property
    def view_channels(self) -> int:
        """Channels that describe the view (flipped by mirroring), before the coordinates."""
        return VIEW_CHANNELS + (COLOUR_CHANNELS if self.floor_colour else 0)

    @property
    def in_channels(self) -> int:
        return self.view_channels + 4


def relation_index(relation: str | None) -> int:
    return STREAM_RELATIONS.index(relation) if relation in RELATIONS else UNKNOWN_INDEX


def coordinate_channels(grid: GroundGrid = GROUND_GRID) -> np.ndarray:
    """float32 [4, rows, cols]: x / extent, y / extent, cos and sin of the bearing from the camera."""
    return _coordinates(grid).copy()


@lru_cache(maxsize=4)
def _coordinates(grid: GroundGrid) -> np.ndarray:
    """coordinate_channels, computed once per grid (read-only)."""
    x, y = np.broadcast_arrays(*grid.centres())
    ext_x = grid.x_min + grid.rows * grid.cell_size
    ext_y = max(abs(grid.y_min), abs(grid.y_min + grid.cols * grid.cell_size))
    b = np.arctan2(y, x)
    out = np.stack([x / ext_x, y / ext_y, np.cos(b), np.sin(b)]).astype(np.float32)
    out.flags.writeable = False
    return out


def lifted_colour(lifter: Lifter, rgb: np.ndarray) -> np.ndarray:
    """float32 [3, rows, cols] in [0, 1]: the view's colours on the ground grid (0 where unobserved)."""
    rgb = np.asarray(rgb, dtype=np.float32) / 255.0
    return np.stack([lifter.lift(rgb[..., c]) for c in range(3)])


def stream_inputs(lifter: Lifter, instruction_heat: np.ndarray, object_heats: list[np.ndarray],
                  rgb: np.ndarray | None = None) -> np.ndarray:
    """float32 [in_channels, rows, cols] for one view and instruction (image heatmaps at the view's size;
    rgb uint8 [H, W, 3] for a stream with floor_colour, else None)."""
    grid = lifter.grid
    geo = lifter.geometry()
    lifted = [lifter.lift(instruction_heat)]
    for k in range(2):
        lifted.append(lifter.lift(object_heats[k]) if k < len(object_heats) else np.zeros(grid.shape, np.float32))
    colour = [] if rgb is None else [lifted_colour(lifter, rgb)]
    return np.concatenate([np.stack(lifted), geo.floor_visible[None].astype(np.float32),
                           np.log1p(geo.object_hits)[None].astype(np.float32), *colour, _coordinates(grid)])


class _Block(nn.Module):
    def __init__(self, ch: int, cond: int, dilation: int = 1) -> None:
        super().__init__()
        self.conv1 = nn.Conv2d(ch, ch, 3, padding=dilation, dilation=dilation)
        self.norm1 = nn.GroupNorm(8, ch)
        self.conv2 = nn.Conv2d(ch, ch, 3, padding=1)
        self.norm2 = nn.GroupNorm(8, ch)
        self.film = nn.Linear(cond, 2 * ch)
        nn.init.zeros_(self.film.weight)
        nn.init.zeros_(self.film.bias)

    def forward(self, x: torch.Tensor, c: torch.Tensor) -> torch.Tensor:
        gamma, beta = self.film(c)[:, :, None, None].chunk(2, dim=1)  # [B, ch, 1, 1] each
        h = nn.functional.gelu(self.norm1(self.conv1(x)))
        h = h * (1 + gamma) + beta
        h = self.norm2(self.conv2(h))
        return nn.functional.gelu(x + h)


class RelationStream(nn.Module):
    """[B, in_channels, rows, cols] + relation [B] + distance [B] -> logits [B, rows, cols].

    `unet`: a small U-Net (blocks at 1/2 resolution, dilated blocks at 1/4, bilinear back up).
    `quarter`: the dilated blocks at 1/4 resolution only, from a 4 x 4 patchify stem, and a head that
    predicts each 1/4 cell's 4 x 4 sub-cells (pixel shuffle): a sixth of unet's work at the same width.
    """

    def __init__(self, config: StreamConfig = StreamConfig()) -> None:
        super().__init__()
        self.config = config
        w, cond = config.width, 64
        self.relation = nn.Embedding(len(STREAM_RELATIONS), cond)
        self.distance = nn.Linear(2, cond)  # (distance / 5 m, has distance)
        if config.layout == "quarter":
            self.stem = nn.Sequential(nn.Conv2d(config.in_channels, w, QUARTER, stride=QUARTER), nn.GELU())
            self.low = nn.ModuleList(_Block(w, cond, d) for d in config.dilations)
            self.head = nn.Conv2d(w, QUARTER * QUARTER, 1)
            return
        self.stem = nn.Sequential(nn.Conv2d(config.in_channels, w, 3, stride=2, padding=1), nn.GELU())  # 1/2
        self.high = nn.ModuleList(_Block(w, cond) for _ in range(config.blocks))
        self.down = nn.Sequential(nn.Conv2d(w, 2 * w, 3, stride=2, padding=1), nn.GELU())  # 1/4
        self.low = nn.ModuleList(_Block(2 * w, cond, d) for d in config.dilations)
        self.up = nn.Conv2d(2 * w, w, 1)
        self.merge = _Block(w, cond)
        self.head = nn.Conv2d(w, 1, 1)

    def forward(self, x: torch.Tensor, relation: torch.Tensor, distance: torch.Tensor) -> torch.Tensor:
        d = torch.stack([distance / 5.0, (distance > 0).to(distance.dtype)], dim=1)  # [B, 2]
        c = nn.functional.gelu(self.relation(relation) + self.distance(d))  # [B, 64]
        if self.config.layout == "quarter":
            h = self.stem(x)  # [B, w, R/4, C/4]
            for blk in self.low:
                h = blk(h, c)
            return nn.functional.pixel_shuffle(self.head(h), QUARTER)[:, 0]  # [B, R, C]
        h = self.stem(x)  # [B, w, R/2, C/2]
        for blk in self.high:
            h = blk(h, c)
        skip = h
        h = self.down(h)  # [B, 2w, R/4, C/4]
        for blk in self.low:
            h = blk(h, c)
        h = nn.functional.interpolate(self.up(h), size=skip.shape[-2:], mode="bilinear", align_corners=False)
        h = self.merge(h + skip, c)
        logits = self.head(h)  # [B, 1, R/2, C/2]
        return nn.functional.interpolate(logits, size=x.shape[-2:], mode="bilinear", align_corners=False)[:, 0]


def ground_values(logits: torch.Tensor, confidence: torch.Tensor) -> torch.Tensor:
    """logits [B, rows, cols], confidence [B] -> heatmap [B, rows, cols] in [0, 1], peak = confidence."""
    flat = logits.flatten(1).float()
    p = torch.softmax(flat, dim=1)
    p = p / p.max(dim=1, keepdim=True).values
    return (p * confidence[:, None].float()).view_as(logits)


def region_loss(logits: torch.Tensor, region: torch.Tensor) -> torch.Tensor:
    """Spatial softmax cross-entropy against the region (target uniform over its cells): logits, region
    [B, rows, cols] (region bool, at least one cell each)."""
    flat = logits.flatten(1).float()
    target = region.flatten(1).float()
    target = target / target.sum(dim=1, keepdim=True)
    return -(target * torch.log_softmax(flat, dim=1)).sum(dim=1).mean()


def save_stream(stream: RelationStream, path, meta: dict) -> None:
    """fp16 safetensors + a JSON sidecar (format, config, meta)."""
    import json

    from safetensors.torch import save_file

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tensors = {k: v.detach().to(torch.float16).contiguous() for k, v in stream.state_dict().items()}
    tmp = path.with_name(f".{path.name}.tmp")
    save_file(tensors, str(tmp))
    tmp.replace(path)
    doc = {"format": STREAM_FORMAT, "version": 1, "config": asdict(stream.config), "meta": meta}
    path.with_suffix(".json").write_text(json.dumps(doc, indent=2, default=float))


def load_stream(path) -> tuple[RelationStream, dict]:
    """The stream and its JSON doc from fp16 safetensors + sidecar; a shipped file must match its pin."""
    from mapnav.errors import MapnavError
    from mapnav.fileio import read_json_config
    from mapnav.robomap.model import is_shipped, read_safetensors, verify_pinned

    path = Path(path)
    side = path.with_suffix(".json")
    if not path.is_file() or not side.is_file():
        raise MapnavError(f"ground-stream weights not found at {path} (with {side.name} beside it)")
    doc = read_json_config(side, STREAM_FORMAT, f"{STREAM_FORMAT} checkpoint")
    try:
        config = StreamConfig.from_dict(doc["config"])
    except (KeyError, TypeError, ValueError) as exc:
        raise MapnavError(f"{side}: not a ground-stream config ({type(exc).__name__}: {exc})") from None
    stream = RelationStream(config)
    verify_pinned(path, required=is_shipped(path))
    state = read_safetensors(path)
    try:
        stream.load_state_dict({k: v.float() for k, v in state.items()})
    except RuntimeError as exc:
        raise MapnavError(f"{path} does not match its ground-stream config: {str(exc).splitlines()[0]}") from None
    stream.eval()
    return stream.to(memory_format=torch.channels_last), doc  # the layout oneDNN's convolutions run fastest in


def stream_categories(spec) -> list[str]:
    """The categories filling the stream's object slots A and B: the spec's named objects (not the
    room), in order, at most two; none for spec None (words nobody read)."""
    if spec is None:
        return []
    return [c for c in (category_of(n) for n in spec.objects if n != ROOM) if c][:2]


def stream_reads(spec) -> bool:
    """Whether the stream was trained on goals like `spec`: not "at" a flat area ("at the lawn").

    Its training data names `at` only for solid objects, so it learned "at" as the floor beside an
    object's surface hits; given a lawn, which has none, it puts the goal beside the nearest solid object
    the heatmap touches (a lamp post 6 m off). The image heatmap of "at the lawn" lies on the lawn itself,
    which is that goal's region, so the grounder lifts it instead (`RobomapGrounder.ground_from_heatmaps`).
    """
    if spec is None or spec.relation != "at":
        return True
    cats = [category_of(n) for n in spec.objects]
    return not all(c in CATEGORIES and CATEGORIES[c].flat for c in cats)


def stream_ground(stream: RelationStream, lifter: Lifter, instruction_heat: np.ndarray, spec,
                  object_heat: Callable[[str], np.ndarray], confidence: float | None = None,
                  bf16: bool | None = None, rgb: np.ndarray | None = None) -> np.ndarray:
    """float32 [rows, cols]: the stream's ground heatmap for one view, from its image heatmaps of the
    instruction and of the spec's named objects (object_heat(category) -> that image heatmap), peaking
    at `confidence` (None: the instruction heatmap's peak); spec None (words nobody read) conditions on
    "unknown" with no named objects. bf16 None: inference_bf16(). rgb: the view's image (a stream with
    floor_colour needs it)."""
    if stream.config.floor_colour and rgb is None:
        raise ValueError("this ground stream reads the view's colours: pass rgb")
    x = stream_inputs(lifter, instruction_heat, [object_heat(c) for c in stream_categories(spec)],
                      rgb if stream.config.floor_colour else None)
    rel = relation_index(None if spec is None else spec.relation)
    dist = float(spec.distance or 0.0) if spec is not None else 0.0
    with torch.inference_mode():
        logits = stream_logits(stream, torch.from_numpy(x)[None], rel, dist, bf16)
        height = float(instruction_heat.max()) if confidence is None else float(confidence)
        values = ground_values(logits, torch.tensor([height]))[0]
    return values.numpy().astype(np.float32)


def stream_logits(stream: RelationStream, x: torch.Tensor, relation: int, distance: float,
                  bf16: bool | None = None) -> torch.Tensor:
    """The stream's inference on one view's inputs x [1, C, rows, cols] (channels_last, bf16 autocast
    where the CPU computes bf16): what the grounder runs and the benchmark times."""
    bf16 = inference_bf16() if bf16 is None else bf16
    x = x.contiguous(memory_format=torch.channels_last)
    with torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
        return stream(x, torch.tensor([relation]), torch.tensor([distance]))


__all__ = ["COLOUR_CHANNELS", "IN_CHANNELS", "VIEW_CHANNELS", "lifted_colour", "RelationStream", "STREAM_RELATIONS", "StreamConfig", "coordinate_channels",
           "ground_values", "inference_bf16", "load_stream", "native_bf16", "region_loss", "relation_index", "save_stream", "stream_categories", "stream_ground", "stream_reads", "stream_logits",
           "stream_inputs"]
