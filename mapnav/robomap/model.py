"""RoboMapModel = backbone (image + text -> F_low [B, C, 16, 16]) + heatmap decoder (-> logits [B, 1, 224, 224]),
and optionally a presence head (`ModelConfig.presence_head`).

Composed from built parts (segment-anything style); named size variants live in `MODEL_CONFIGS`.
Heatmap = sigmoid(logits) for every model: BCE trains the logits directly, and the softmax-CE recipe
keeps a BCE term (see losses.py), so the sigmoid stays a calibrated per-pixel probability and the
peak value remains a confidence that refusal can threshold.

The presence head decides that peak's height apart from where it stands: trained to push the peak of
an absent target down, the heatmap itself unlearns where present ones are (on val, peak-in-region fell
from 0.61 to 0.38-0.44 with `presence_weight`). The head reads the backbone's features and the raw
peak, detached, so localisation trains exactly as without it; `forward` then scales the heatmap so its
peak is the head's presence probability (`presence_scaled`). Every pixel's order stays the decoder's,
and everything downstream that reads the peak as a confidence reads the head.

Checkpoints: `<name>.safetensors` (tensors only, fp16 or fp32) + `<name>.json` beside it (format,
model config, metadata). Loading checks every tensor name and shape; never pickle.

Integrity: the shipped checkpoint (any file in `SHIPPED_DIR`, i.e. mapnav/robomap/weights/) is only
loaded when its .safetensors and .json match the sha256 values pinned in `SHIPPED_DIR/pins.json`
({file name: sha256}); a tampered or corrupted copy is refused. Record the pins when shipping with
`python -m mapnav.robomap.model pin mapnav/robomap/weights/robomap-sim-small.safetensors` (training with
`ship:` does it itself).
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch
from torch import nn

from mapnav.errors import MapnavError
from mapnav.fileio import read_json_config
from mapnav.robomap.backbone import BackboneConfig, SimBackbone
from mapnav.robomap.decoder import DecoderConfig, build_decoder
from mapnav.robomap.precision import native_bf16

IMAGE_MEAN = (0.485, 0.456, 0.406)  # ImageNet, also right for the EfficientNet trunk
IMAGE_STD = (0.229, 0.224, 0.225)
CHECKPOINT_FORMAT = "mapnav-robomap"
CHECKPOINT_VERSION = 1
SHIPPED_DIR = Path(__file__).parent / "weights"
PINS_FILE = "pins.json"  # beside the shipped weights: {file name: sha256 hex}


@dataclass(frozen=True)
class ModelConfig:
    backbone: BackboneConfig = field(default_factory=BackboneConfig)
    decoder: DecoderConfig = field(default_factory=DecoderConfig)
    presence_head: bool = False

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "ModelConfig":
        try:
            return cls(backbone=BackboneConfig(**d.get("backbone", {})), decoder=DecoderConfig(**d.get("decoder", {})),
                       presence_head=bool(d.get("presence_head", False)))
        except TypeError as exc:
            raise MapnavError(f"bad model config: {exc}") from exc


MODEL_CONFIGS: dict[str, ModelConfig] = {
    "sim-small": ModelConfig(),
    "sim-small-attn": ModelConfig(backbone=BackboneConfig(fusion="film_attention")),
    "sim-small-tokens": ModelConfig(backbone=BackboneConfig(fusion="film_attention", text_tokens=24)),
    "sim-small-tokens2": ModelConfig(backbone=BackboneConfig(fusion="film_attention", text_tokens=24, attn_layers=2)),
    "sim-small-bilinear": ModelConfig(decoder=DecoderConfig(name="bilinear")),
    # 96 channels and one attention layer: 8.3 ms a forward against the tokens2 model's 12.8 (a 14.5 ms render),
    # room for the ground stream in the render's time (configs/train/sim-small-fast.yaml; not shipped)
    "sim-small-fast": ModelConfig(backbone=BackboneConfig(fusion="film_attention", text_tokens=24, channels=96)),
    # the same with a presence head deciding the peak's height (configs/train/sim-small-fast-head.yaml)
    "sim-small-fast-head": ModelConfig(backbone=BackboneConfig(fusion="film_attention", text_tokens=24, channels=96),
                                       presence_head=True),
    "effnet-lite0": ModelConfig(backbone=BackboneConfig(trunk="effnet-lite0")),
}
DEFAULT_MODEL = "sim-small"


def model_config(name: str) -> ModelConfig:
    if name not in MODEL_CONFIGS:
        raise MapnavError(f"unknown model {name!r}; valid models: {', '.join(sorted(MODEL_CONFIGS))}")
    return MODEL_CONFIGS[name]


class PresenceHead(nn.Module):
    """F_low [B, C, 16, 16] + raw logits [B, 1, H, W] -> presence logit [B]: is the target in the image."""

    def __init__(self, channels: int, hidden: int = 128) -> None:
        super().__init__()
        self.mlp = nn.Sequential(nn.Linear(2 * channels + 1, hidden), nn.GELU(), nn.Linear(hidden, 1))

    def forward(self, features: torch.Tensor, logits: torch.Tensor) -> torch.Tensor:
        pooled = torch.cat([features.amax(dim=(2, 3)), features.mean(dim=(2, 3)),
                            logits.float().amax(dim=(1, 2, 3))[:, None]], dim=1)  # [B, 2C + 1]
        return self.mlp(pooled)[:, 0]


# bf16 autocast for inference where the CPU computes bf16 itself (`mapnav.robomap.precision`).
INFERENCE_BF16 = False
PRESENCE_CLIP = 1e-4  # the presence probability kept within [clip, 1 - clip]: logits stay below 9.2


def presence_scaled(logits: torch.Tensor, presence: torch.Tensor) -> torch.Tensor:
    """Logits [B, 1, H, W] whose heatmap is the decoder's scaled to peak at sigmoid(presence) [B].

    Scaled in probability, not shifted in logit: a shift puts a confident peak (presence logits reach 20)
    where float32's sigmoid is exactly 1 for thousands of pixels, and the argmax among the ties lands
    anywhere (on val, peak-in-region 0.44 against the decoder's 0.64). Scaling keeps every pixel's order."""
    log_heat = nn.functional.logsigmoid(logits.float())
    p = torch.sigmoid(presence.float()).clamp(PRESENCE_CLIP, 1.0 - PRESENCE_CLIP)[:, None, None, None]
    log_h = log_heat - log_heat.amax(dim=(2, 3), keepdim=True) + torch.log(p)  # log(heat * p / peak)
    return log_h - torch.log1p(-torch.exp(log_h))  # the logit of that


class RoboMapModel(nn.Module):
    def __init__(self, backbone: nn.Module, decoder: nn.Module, config: ModelConfig | None = None,
                 presence: nn.Module | None = None) -> None:
        super().__init__()
        self.backbone = backbone
        self.decoder = decoder
        self.presence = presence
        self.config = config
        self.register_buffer("pixel_mean", torch.tensor(IMAGE_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("pixel_std", torch.tensor(IMAGE_STD).view(1, 3, 1, 1), persistent=False)

    @property
    def text_tokens(self) -> int:
        """How many token features the text input carries (0: the sentence vector [B, D] only)."""
        return int(self.config.backbone.text_tokens) if self.config is not None else 0

    def normalise(self, images: torch.Tensor) -> torch.Tensor:
        """uint8 [B, 3, H, W] (0..255) or float in [0, 1] -> the normalised float input `forward` expects."""
        x = images.float() / 255.0 if images.dtype == torch.uint8 else images.float()
        return (x - self.pixel_mean) / self.pixel_std

    def forward(self, images: torch.Tensor, text_emb: torch.Tensor) -> torch.Tensor:
        """images float [B, 3, 224, 224] normalised, text_emb [B, D] (or [B, 1 + T, D], see text_tokens)
        -> logits [B, 1, 224, 224]; with a presence head, those of the heatmap scaled to peak at its presence."""
        logits, presence = self.logits_and_presence(images, text_emb)
        return logits if presence is None else presence_scaled(logits, presence)

    def logits_and_presence(self, images: torch.Tensor, text_emb: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor | None]:
        """The decoder's raw logits [B, 1, 224, 224] and the presence head's logit [B] (None without one),
        which reads detached inputs: its loss never reaches the heatmap's path."""
        features = self.backbone(images, text_emb)
        logits = self.decoder(features)
        if self.presence is None:
            return logits, None
        return logits, self.presence(features.detach(), logits.detach())

    @staticmethod
    def heatmap(logits: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(logits.float())

    def infer_heatmaps(self, image: torch.Tensor, text_emb: torch.Tensor, bf16: bool | None = None) -> torch.Tensor:
        """Inference as the grounder runs it (and the benchmarks score and time it): uint8 images
        [B or 1, 3, 224, 224] under the texts of text_emb [B, ...] (one image is shared by every text)
        -> heatmaps float32 [B, 224, 224].

        `normalise` and `heatmap` computed in place (the same operations on the same values, without
        their temporaries: the float copy of the image is the only new input tensor), the input in
        channels_last, the layout oneDNN's convolutions run fastest in. bf16 None: `inference_bf16()`."""
        bf16 = inference_bf16() if bf16 is None else bf16
        with torch.inference_mode(), torch.autocast("cpu", dtype=torch.bfloat16, enabled=bf16):
            x = image.float().div_(255.0).sub_(self.pixel_mean).div_(self.pixel_std)
            if len(x) == 1:
                x = x.expand(len(text_emb), -1, -1, -1)
            x = x.contiguous(memory_format=torch.channels_last)
            return self(x, text_emb).float().sigmoid_()[:, 0]


def inference_bf16() -> bool:
    """The image model's inference precision here: bf16 autocast when INFERENCE_BF16 and the CPU computes bf16."""
    return INFERENCE_BF16 and native_bf16()


def build_model(config: ModelConfig | str = DEFAULT_MODEL, pretrained_trunk: bool = True) -> RoboMapModel:
    cfg = model_config(config) if isinstance(config, str) else config
    backbone = SimBackbone(cfg.backbone, pretrained_trunk=pretrained_trunk)
    decoder = build_decoder(backbone.out_channels, cfg.decoder)
    presence = PresenceHead(backbone.out_channels) if cfg.presence_head else None  # built last: the rest
    return RoboMapModel(backbone, decoder, cfg, presence)  # draws the same initial weights as without it


# --- checkpoint I/O ---------------------------------------------------------------------------------------

def config_path_for(weights: Path) -> Path:
    return Path(weights).with_suffix(".json")


def save_model(model: RoboMapModel, weights: Path, half: bool = True, meta: dict[str, Any] | None = None) -> None:
    """weights.safetensors (+ weights.json). Floats stored fp16 when `half` (load restores fp32)."""
    from safetensors.torch import save_file

    weights = Path(weights)
    weights.parent.mkdir(parents=True, exist_ok=True)
    state = {}
    for k, v in model.state_dict().items():
        v = v.detach().cpu()
        state[k] = (v.half() if half and v.is_floating_point() else v).contiguous()
    doc = {"format": CHECKPOINT_FORMAT, "version": CHECKPOINT_VERSION, "model": model.config.to_dict(),
           "dtype": "float16" if half else "float32", "meta": meta or {}}
    tmp_w, tmp_j = weights.with_suffix(".safetensors.tmp"), weights.with_suffix(".json.tmp")
    save_file(state, str(tmp_w))
    tmp_j.write_text(json.dumps(doc, indent=2))
    tmp_w.replace(weights)
    tmp_j.replace(config_path_for(weights))


def read_safetensors(path: Path) -> dict[str, torch.Tensor]:
    """All tensors of a safetensors file; a foreign or truncated file -> MapnavError."""
    from safetensors.torch import load_file

    path = Path(path)
    if not path.is_file():
        raise MapnavError(f"checkpoint not found: {path}")
    try:
        return load_file(str(path))
    except Exception as exc:  # SafetensorError and friends: header or size mismatch
        raise MapnavError(f"{path} is not a readable safetensors file ({type(exc).__name__}: {exc})") from exc


def _sha256(path: Path) -> str:
    from mapnav.robomap.text import sha256_file

    return sha256_file(path)


def is_shipped(weights: Path) -> bool:
    """Whether `weights` lies in the package's shipped-weights directory (then it must be pinned)."""
    try:
        return Path(weights).resolve().parent == SHIPPED_DIR.resolve()
    except OSError:
        return False


def read_pins(directory: Path) -> dict[str, str]:
    path = Path(directory) / PINS_FILE
    if not path.is_file():
        return {}
    pins = read_json_config(path, None, "pins file mapping file names to sha256 hex strings")
    if not all(isinstance(k, str) and isinstance(v, str) for k, v in pins.items()):
        raise MapnavError(f"{path} must map file names to sha256 hex strings")
    return pins


def pin_weights(weights: Path) -> dict[str, str]:
    """Record the sha256 of weights.safetensors and weights.json in pins.json beside them (temp + rename)."""
    weights = Path(weights)
    pins = read_pins(weights.parent)
    for f in (weights, config_path_for(weights)):
        if not f.is_file():
            raise MapnavError(f"cannot pin {f}: no such file")
        pins[f.name] = _sha256(f)
    tmp = weights.parent / f".{PINS_FILE}.tmp"
    tmp.write_text(json.dumps(dict(sorted(pins.items())), indent=2) + "\n", encoding="utf-8")
    tmp.replace(weights.parent / PINS_FILE)
    return pins


def verify_pinned(weights: Path, required: bool) -> None:
    """Check weights.safetensors and weights.json against pins.json beside them.

    Files without a pin pass unless `required` (the shipped checkpoint); a differing file never does."""
    weights = Path(weights)
    pins = read_pins(weights.parent)
    for f in (weights, config_path_for(weights)):
        want = pins.get(f.name)
        if want is None:
            if required:
                raise MapnavError(f"no pinned sha256 for the shipped file {f} in {weights.parent / PINS_FILE}; "
                                  f"record it with: python -m mapnav.robomap.model pin {weights}")
            continue
        digest = _sha256(f)
        if digest != want.lower():
            raise MapnavError(f"{f} has sha256 {digest[:16]}..., but {PINS_FILE} pins {want[:16]}...: the file "
                              "was changed or corrupted; reinstall it or re-pin a file you trust")


def refuse_threshold(checkpoint: dict[str, Any] | None) -> tuple[float, str]:
    """(threshold, where it came from) from a checkpoint's JSON doc (save_model / train.py): the one
    calibrated on val when training ended, else the training config's, else the Grounder default."""
    from mapnav.grounding import DEFAULT_REFUSE_THRESHOLD

    meta = (checkpoint or {}).get("meta") or {}
    for source, holder in (("checkpoint meta", meta), ("checkpoint train config", meta.get("train") or {})):
        value = holder.get("refuse_threshold")
        if isinstance(value, (int, float)) and 0.0 <= float(value) <= 1.0:
            return float(value), source
    return DEFAULT_REFUSE_THRESHOLD, "default (the checkpoint stores none)"


def load_model(weights: Path, map_location: str = "cpu") -> tuple[RoboMapModel, dict[str, Any]]:
    """Rebuild the model from weights.json and fill it from weights.safetensors, checking names and shapes
    (and, for pinned files, their sha256)."""
    weights = Path(weights)
    cfg_path = config_path_for(weights)
    if not cfg_path.is_file():
        raise MapnavError(f"checkpoint config not found: {cfg_path} (it belongs beside {weights.name})")
    if weights.is_file():
        verify_pinned(weights, required=is_shipped(weights))
    doc = read_json_config(cfg_path, CHECKPOINT_FORMAT, "mapnav RoboMAP checkpoint config")
    model = build_model(ModelConfig.from_dict(doc.get("model", {})), pretrained_trunk=False)
    state = read_safetensors(weights)
    expected = model.state_dict()
    missing = sorted(set(expected) - set(state))
    unexpected = sorted(set(state) - set(expected))
    if missing or unexpected:
        what = f"missing {missing[0]!r}" if missing else f"unexpected {unexpected[0]!r}"
        raise MapnavError(f"{weights} does not match its model config: {len(missing)} missing and "
                          f"{len(unexpected)} unexpected tensors ({what})")
    for k, v in expected.items():
        if tuple(state[k].shape) != tuple(v.shape):
            raise MapnavError(f"{weights}: tensor {k!r} has shape {tuple(state[k].shape)}, expected {tuple(v.shape)}")
    model.load_state_dict({k: state[k].to(v.dtype) for k, v in expected.items()})
    return model.to(map_location).eval(), doc


def fold_batch_norms(model: nn.Module) -> nn.Module:
    """Fold every eval-mode BatchNorm2d into the Conv2d before it, in place, for inference: in a
    Sequential (conv, bn, ...) and in a block's (convN, bnN) pair. The outputs stay the same to float
    rounding and the forward skips one pass over each feature map. Not for training: the folded model
    has no batch statistics left to update."""
    from torch.nn.utils.fusion import fuse_conv_bn_eval

    for module in list(model.modules()):
        if isinstance(module, nn.Sequential):
            for i in range(len(module) - 1):
                if isinstance(module[i], nn.Conv2d) and isinstance(module[i + 1], nn.BatchNorm2d):
                    module[i], module[i + 1] = fuse_conv_bn_eval(module[i].eval(), module[i + 1].eval()), nn.Identity()
        for name, child in list(module.named_children()):
            bn = getattr(module, name.replace("conv", "bn"), None) if name.startswith("conv") else None
            if isinstance(child, nn.Conv2d) and isinstance(bn, nn.BatchNorm2d):
                setattr(module, name, fuse_conv_bn_eval(child.eval(), bn.eval()))
                setattr(module, name.replace("conv", "bn"), nn.Identity())
    return model


if __name__ == "__main__":  # python -m mapnav.robomap.model pin FILE.safetensors
    import sys

    if len(sys.argv) != 3 or sys.argv[1] != "pin":
        print("usage: python -m mapnav.robomap.model pin FILE.safetensors", file=sys.stderr)
        raise SystemExit(2)
    for name, digest in pin_weights(Path(sys.argv[2])).items():
        print(f"{digest}  {name}")
