"""The user-facing RoboMAP grounders: numpy uint8 image + instruction in, `Heatmap` out (SamPredictor style).

`robomap`: the learned model (`view.rgb` only; depth and camera pose are not inputs). Any image size is resized to 224 x 224 for the model and the heatmap is
resized back to the input's H x W. Text embeddings are cached per instruction; inference runs under
torch.inference_mode on 2 threads.
`point`: the same model collapsed to its argmax, a single small Gaussian (sigma = POINT_SIGMA at 224 px)
at the peak scaled to the peak's value: the paper's points baseline, with the same confidence.
"""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from mapnav.errors import MapnavError
from mapnav.grounding import Grounder, Heatmap, Understanding, View, as_view, register_grounder, validate_instruction
from mapnav.sim.categories import CATEGORIES

SHIPPED_WEIGHTS = Path(__file__).parent / "weights" / "robomap-sim-small.safetensors"
MODEL_SIZE = 224
OBJECT_TEMPLATE = "go to the {noun}"  # a TRAIN template: what the image model is asked to find an object by


def object_text(category: str) -> str:
    """The instruction the image model is asked for an object's heatmap with."""
    return OBJECT_TEMPLATE.format(noun=CATEGORIES[category].noun)


def _check_rgb(rgb: np.ndarray) -> np.ndarray:
    rgb = np.asarray(rgb)
    if rgb.dtype != np.uint8 or rgb.ndim != 3 or rgb.shape[2] != 3 or min(rgb.shape[:2]) < 2:
        raise MapnavError(f"the grounder needs a uint8 [H, W, 3] image, got {rgb.dtype} {rgb.shape}")
    return rgb


@register_grounder("robomap")
class RobomapGrounder(Grounder):
    name = "robomap"

    def __init__(self, weights: Path | str | None = None, threads: int = 2, text_encoder=None,
                 text_side: Path | str | None = None, conditioning: bool = True) -> None:
        import torch

        from mapnav.robomap.model import load_model
        from mapnav.robomap.text import TextEncoder
        from mapnav.robomap.understanding import TextUnderstanding, WordPieces, conditioning_for

        weights = Path(weights) if weights is not None else SHIPPED_WEIGHTS
        if not weights.is_file():
            hint = " (run `mapnav train configs/train/sim-small.yaml` to make it)" if weights == SHIPPED_WEIGHTS else ""
            raise MapnavError(f"RoboMAP weights not found at {weights}{hint}")
        torch.set_num_threads(threads)
        self.model, self.checkpoint = load_model(weights)
        self.text = text_encoder or TextEncoder()
        self._emb: dict[str, "torch.Tensor"] = {}
        self.understanding = TextUnderstanding(text_side, words=WordPieces(self.text.model_dir))  # same MiniLM files
        # Set when the text side was calibrated with these image weights (see `conditioning_for`).
        self.conditioning = conditioning_for(self.understanding.doc, weights) if conditioning else None

    def understand(self, instruction: str) -> Understanding:
        """What the learned text side reads in the instruction (relation, referents, confidence)."""
        return self.understanding(validate_instruction(instruction))

    def conditioning_text(self, instruction: str) -> str:
        """The text the image model is given: the understood goal in its canonical training wording when
        the text side is sure enough (and was calibrated with this model), else the instruction."""
        from mapnav.robomap.understanding import conditioning_text

        text = validate_instruction(instruction)
        if self.conditioning is None:
            return text
        return conditioning_text(self.understand(text), text, self.conditioning["min_confidence"])

    @property
    def refuse_threshold(self) -> float:
        """The refusal threshold on the peak value, calibrated on val: with the text side's conditioning,
        its calibration; else the checkpoint's (calibrated when training ended)."""
        from mapnav.robomap.model import refuse_threshold

        if self.conditioning is not None:
            return float(self.conditioning["refuse_threshold"])
        return refuse_threshold(self.checkpoint)[0]

    def prepare(self, instructions: Sequence[str]) -> None:
        """Load the text encoder and embed the instructions now, so the first predict() is only inference."""
        for instruction in instructions:
            self._text_embedding(validate_instruction(instruction))

    def _text_embedding(self, instruction: str):
        import torch

        if instruction not in self._emb:
            self._emb[instruction] = torch.from_numpy(  # [1, 384] or [1, 1 + tokens, 384]
                self.text.encode([self.conditioning_text(instruction)], tokens=self.model.text_tokens))
        return self._emb[instruction]

    def heatmap_224(self, rgb: np.ndarray, instruction: str) -> np.ndarray:
        """float32 [224, 224] in [0, 1] for an image already (or to be) resized to the model's size."""
        import cv2
        import torch

        rgb = _check_rgb(rgb)
        text = validate_instruction(instruction)
        if rgb.shape[:2] != (MODEL_SIZE, MODEL_SIZE):
            rgb = cv2.resize(rgb, (MODEL_SIZE, MODEL_SIZE), interpolation=cv2.INTER_AREA)
        m = self.model
        with torch.inference_mode():
            img = torch.from_numpy(np.ascontiguousarray(rgb.transpose(2, 0, 1)))[None]  # uint8 [1, 3, 224, 224]
            # m.normalise and m.heatmap computed in place: the same operations on the same values, without
            # the temporaries (the float copy of the image is the only new input tensor)
            x = img.float().div_(255.0).sub_(m.pixel_mean).div_(m.pixel_std)
            return m(x, self._text_embedding(text)).sigmoid_()[0, 0].numpy()  # float32 [224, 224], a view

    def predict(self, view: View, instruction: str) -> Heatmap:
        rgb = _check_rgb(as_view(view).rgb)
        heat = self.heatmap_224(rgb, instruction)
        return Heatmap(_resize_back(heat, rgb.shape[:2]))


def _resize_back(heat: np.ndarray, hw: tuple[int, int]) -> np.ndarray:
    import cv2

    if heat.shape == tuple(hw):
        return heat
    return np.clip(cv2.resize(heat, (hw[1], hw[0]), interpolation=cv2.INTER_LINEAR), 0.0, 1.0).astype(np.float32)


@register_grounder("point")
class PointGrounder(Grounder):
    """The learned model's argmax only: one sharp Gaussian of height = the peak value."""

    name = "point"

    def __init__(self, weights: Path | str | None = None, threads: int = 2, text_encoder=None,
                 text_side: Path | str | None = None, conditioning: bool = True) -> None:
        self.robomap = RobomapGrounder(weights=weights, threads=threads, text_encoder=text_encoder,
                                       text_side=text_side, conditioning=conditioning)

    @property
    def checkpoint(self) -> dict:
        return self.robomap.checkpoint

    def understand(self, instruction: str) -> Understanding:
        return self.robomap.understand(instruction)

    @property
    def refuse_threshold(self) -> float:
        return self.robomap.refuse_threshold

    def prepare(self, instructions: Sequence[str]) -> None:
        self.robomap.prepare(instructions)

    def predict(self, view: View, instruction: str) -> Heatmap:
        from mapnav.tasks.synthesis import point_heatmap

        rgb = _check_rgb(as_view(view).rgb)
        peak = Heatmap(self.robomap.heatmap_224(rgb, instruction)).peak
        single = point_heatmap(np.array([[peak.u + 0.5, peak.v + 0.5]]), (MODEL_SIZE, MODEL_SIZE)) * peak.value
        return Heatmap(_resize_back(single.astype(np.float32), rgb.shape[:2]))
