"""RoboMapModel = backbone (image + text -> F_low [B, C, 16, 16]) + heatmap decoder (-> logits [B, 1, 224, 224]).

Composed from built parts (segment-anything style); named size variants live in `MODEL_CONFIGS`.
Heatmap = sigmoid(logits) for every model: BCE trains the logits directly, and the softmax-CE recipe
keeps a BCE term (see losses.py), so the sigmoid stays a calibrated per-pixel probability and the
peak value remains a confidence that refusal can threshold.

Checkpoints: `<name>.safetensors` (tensors only, fp16 or fp32) + `<name>.json` beside it (format,
model config, metadata). Loading checks every tensor name and shape; never pickle.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import torch
from torch import nn

from mapnav.errors import MapnavError
from mapnav.robomap.backbone import BackboneConfig, SimBackbone
from mapnav.robomap.decoder import DecoderConfig, build_decoder

IMAGE_SIZE = 224
IMAGE_MEAN = (0.485, 0.456, 0.406)  # ImageNet, also right for the EfficientNet trunk
IMAGE_STD = (0.229, 0.224, 0.225)
CHECKPOINT_FORMAT = "mapnav-robomap"
CHECKPOINT_VERSION = 1


@dataclass(frozen=True)
class ModelConfig:
    backbone: BackboneConfig = field(default_factory=BackboneConfig)
    decoder: DecoderConfig = field(default_factory=DecoderConfig)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)

    @classmethod
    def from_dict(cls, d: dict[str, Any]) -> "ModelConfig":
        try:
            return cls(backbone=BackboneConfig(**d.get("backbone", {})), decoder=DecoderConfig(**d.get("decoder", {})))
        except TypeError as exc:
            raise MapnavError(f"bad model config: {exc}") from exc


MODEL_CONFIGS: dict[str, ModelConfig] = {
    "sim-small": ModelConfig(),
    "sim-small-attn": ModelConfig(backbone=BackboneConfig(fusion="film_attention")),
    "sim-small-bilinear": ModelConfig(decoder=DecoderConfig(name="bilinear")),
    "effnet-lite0": ModelConfig(backbone=BackboneConfig(trunk="effnet-lite0")),
}
DEFAULT_MODEL = "sim-small"


def model_config(name: str) -> ModelConfig:
    if name not in MODEL_CONFIGS:
        raise MapnavError(f"unknown model {name!r}; valid models: {', '.join(sorted(MODEL_CONFIGS))}")
    return MODEL_CONFIGS[name]


class RoboMapModel(nn.Module):
    def __init__(self, backbone: nn.Module, decoder: nn.Module, config: ModelConfig | None = None) -> None:
        super().__init__()
        self.backbone = backbone
        self.decoder = decoder
        self.config = config
        self.register_buffer("pixel_mean", torch.tensor(IMAGE_MEAN).view(1, 3, 1, 1), persistent=False)
        self.register_buffer("pixel_std", torch.tensor(IMAGE_STD).view(1, 3, 1, 1), persistent=False)

    def normalise(self, images: torch.Tensor) -> torch.Tensor:
        """uint8 [B, 3, H, W] (0..255) or float in [0, 1] -> the normalised float input `forward` expects."""
        x = images.float() / 255.0 if images.dtype == torch.uint8 else images.float()
        return (x - self.pixel_mean) / self.pixel_std

    def forward(self, images: torch.Tensor, text_emb: torch.Tensor) -> torch.Tensor:
        """images float [B, 3, 224, 224] normalised, text_emb [B, D] -> logits [B, 1, 224, 224]."""
        return self.decoder(self.backbone(images, text_emb))

    @staticmethod
    def heatmap(logits: torch.Tensor) -> torch.Tensor:
        return torch.sigmoid(logits.float())


def build_model(config: ModelConfig | str = DEFAULT_MODEL, pretrained_trunk: bool = True) -> RoboMapModel:
    cfg = model_config(config) if isinstance(config, str) else config
    backbone = SimBackbone(cfg.backbone, pretrained_trunk=pretrained_trunk)
    return RoboMapModel(backbone, build_decoder(backbone.out_channels, cfg.decoder), cfg)


def count_parameters(module: nn.Module) -> int:
    return sum(p.numel() for p in module.parameters())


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


def load_model(weights: Path, map_location: str = "cpu") -> tuple[RoboMapModel, dict[str, Any]]:
    """Rebuild the model from weights.json and fill it from weights.safetensors, checking names and shapes."""
    weights = Path(weights)
    cfg_path = config_path_for(weights)
    if not cfg_path.is_file():
        raise MapnavError(f"checkpoint config not found: {cfg_path} (it belongs beside {weights.name})")
    try:
        doc = json.loads(cfg_path.read_text())
    except json.JSONDecodeError as exc:
        raise MapnavError(f"{cfg_path} is not valid JSON: {exc}") from exc
    if not isinstance(doc, dict) or doc.get("format") != CHECKPOINT_FORMAT:
        raise MapnavError(f"{cfg_path} is not a mapnav RoboMAP checkpoint config")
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
