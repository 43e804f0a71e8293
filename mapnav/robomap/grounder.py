"""The user-facing RoboMAP grounders: numpy uint8 image + instruction in, `Heatmap` out (SamPredictor style).

`robomap`: the learned model. `predict` reads `view.rgb` only: any image size is resized to 224 x 224
for the model and the heatmap is resized back to the input's H x W. For a view with depth, K and camera
pose, `predict_ground` adds the ground-plane relation stream (`mapnav.robomap.ground_stream`): the
image heatmaps of the instruction and of the objects it names, lifted onto the robot-frame ground grid,
turned into the goal region there; a plain image has none, and the navigator projects the image heatmap.
Text embeddings are cached per instruction and image heatmaps per (image, text); `predict` of a view
with depth runs the instruction and the objects it names through the image model as one batch, so the
navigator's `predict` and `predict_ground` of one frame make one forward; inference runs under
torch.inference_mode on 2 threads.
A heatmap's confidence (what refusal compares with `refuse_threshold`) is the evidence that the goal is
in view, calibrated per relation on val (`mapnav.robomap.confidence`): how plainly the image model sees
every object the instruction names, and the instruction heatmap's peak (by the rule val chose).
`robomap-image`: the same model without the stream and with the peak as its confidence (the navigator
projects its image heatmap).
`point`: the same model collapsed to its argmax, a single small Gaussian (sigma = POINT_SIGMA at 224 px)
at the peak scaled to the peak's value: the paper's points baseline, with the same confidence.
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict
from pathlib import Path
from typing import Sequence

import numpy as np

from mapnav.errors import MapnavError
from mapnav.grounding import (Grounder, GroundHeatmap, Heatmap, Understanding, View, as_view, register_grounder,
                              validate_instruction)
from mapnav.sim.categories import CATEGORIES
from mapnav.tasks.phrasings import understood_spec

SHIPPED_WEIGHTS = Path(__file__).parent / "weights" / "robomap-sim-small.safetensors"
MODEL_SIZE = 224
HEATMAP_CACHE = 8  # image heatmaps kept per grounder: one frame's instruction and named objects
OBJECT_TEMPLATE = "go to the {noun}"  # a TRAIN template: what the image model is asked to find an object by


def grounder_files(name: str, weights: Path | str | None = None) -> dict[str, Path]:
    """The files a learned grounder decides with, by role: the image checkpoint (`weights`, else the
    shipped one), the text side, and for robomap its ground stream and confidence calibration (the ones
    present)."""
    from mapnav.robomap.confidence import SHIPPED_CONFIDENCE
    from mapnav.robomap.ground_stream import SHIPPED_STREAM
    from mapnav.robomap.understanding import SHIPPED_TEXT

    files = {"image": Path(weights) if weights is not None else SHIPPED_WEIGHTS, "text_side": SHIPPED_TEXT}
    if name == "robomap":
        files.update(stream=SHIPPED_STREAM, stream_config=SHIPPED_STREAM.with_suffix(".json"),
                     confidence=SHIPPED_CONFIDENCE)
    return {role: path for role, path in files.items() if path.is_file()}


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
    sees_objects = True

    def __init__(self, weights: Path | str | None = None, threads: int = 2, text_encoder=None,
                 text_side: Path | str | None = None, conditioning: bool = True,
                 stream_weights: Path | str | None = None, ground_stream: bool = True,
                 calibrated: bool = True, confidence_file: Path | str | None = None) -> None:
        """stream_weights: the ground stream's checkpoint (None: the shipped one, if shipped);
        ground_stream False: the image model alone; calibrated False: the heatmap's peak is its
        confidence (else the calibration in confidence_file, None: the shipped one, when it was fitted
        with these image weights and text side)."""
        import torch

        from mapnav.robomap.model import fold_batch_norms, load_model
        from mapnav.robomap.text import TextEncoder
        from mapnav.robomap.understanding import TextUnderstanding, WordPieces, conditioning_for

        weights = Path(weights) if weights is not None else SHIPPED_WEIGHTS
        if not weights.is_file():
            hint = " (run `mapnav train configs/train/sim-small.yaml` to make it)" if weights == SHIPPED_WEIGHTS else ""
            raise MapnavError(f"RoboMAP weights not found at {weights}{hint}")
        torch.set_num_threads(threads)
        self.weights = weights
        self.model, self.checkpoint = load_model(weights)
        # Inference with the batch norms folded into their convolutions (a forward 11.4 against 12.2 ms,
        # 2 threads, heatmaps within 5e-7), in channels_last, the layout oneDNN's convolutions run fastest
        # in (1 thread: a batch of 2 in 30.4 against 32.8 ms, of 3 in 45.1 against 50.0 ms; logits within
        # 7e-6 of NCHW's)
        self.model = fold_batch_norms(self.model).to(memory_format=torch.channels_last)
        self.text = text_encoder or TextEncoder()
        self._emb: dict[str, "torch.Tensor"] = {}
        self.understanding = TextUnderstanding(text_side, words=WordPieces(self.text.model_dir))  # same MiniLM files
        # Set when the text side was calibrated with these image weights (see `conditioning_for`).
        self.conditioning = conditioning_for(self.understanding.doc, weights) if conditioning else None
        self._heat: OrderedDict[tuple, np.ndarray] = OrderedDict()
        self.stream, self.stream_doc = self._load_stream(stream_weights) if ground_stream else (None, None)
        self.calibration = self._load_calibration(confidence_file) if calibrated else None

    def _load_calibration(self, path):
        from mapnav.robomap.confidence import SHIPPED_CONFIDENCE, load_calibration

        return load_calibration(Path(path) if path is not None else SHIPPED_CONFIDENCE, self.provenance())

    def provenance(self) -> dict[str, str]:
        """The files a confidence calibration depends on, by sha256."""
        from mapnav.robomap.text import sha256_file

        return {"image_sha256": sha256_file(self.weights), "text_side_sha256": sha256_file(self.understanding.weights)}

    @staticmethod
    def _load_stream(path):
        from mapnav.robomap.ground_stream import SHIPPED_STREAM, load_stream

        if path is None and not SHIPPED_STREAM.is_file():
            return None, None
        return load_stream(Path(path) if path is not None else SHIPPED_STREAM)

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
        """The refusal threshold on the heatmap's confidence, calibrated on val (see `peak_refuse_threshold`
        when the confidence is the peak)."""
        if self.calibration is not None:
            return float(self.calibration.refuse_threshold)
        return self.peak_refuse_threshold

    @property
    def peak_refuse_threshold(self) -> float:
        """The refusal threshold on the image model's peak value, calibrated on val: with the text side's
        conditioning, its calibration; else the checkpoint's (calibrated when training ended)."""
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
        """float32 [224, 224] in [0, 1] (read-only) for an image already (or to be) resized to the model's
        size; the last HEATMAP_CACHE (image, text) pairs are answered from the cache."""
        return self.heatmaps_224(rgb, [instruction])[0]

    def heatmaps_224(self, rgb: np.ndarray, texts: Sequence[str]) -> list[np.ndarray]:
        """heatmap_224 of one image for several texts: the ones not cached run through the image model
        together, as one batch (a batch of 2 costs far less than two forwards of 1 on this CPU)."""
        rgb = _check_rgb(rgb)
        texts = [validate_instruction(t) for t in texts]
        image_key = (rgb.shape, hashlib.blake2b(np.ascontiguousarray(rgb).data, digest_size=16).digest())
        todo = [t for t in dict.fromkeys(texts) if (*image_key, t) not in self._heat]
        if todo:
            for text, heat in zip(todo, self._infer_224(rgb, todo)):
                heat.flags.writeable = False
                self._heat[(*image_key, text)] = heat
        out = []
        for text in texts:
            self._heat.move_to_end((*image_key, text))
            out.append(self._heat[(*image_key, text)])
        while len(self._heat) > max(HEATMAP_CACHE, len(texts)):
            self._heat.popitem(last=False)
        return out

    def _infer_224(self, rgb: np.ndarray, texts: list[str]) -> np.ndarray:
        """float32 [len(texts), 224, 224]: one forward of the image repeated once per text."""
        import cv2
        import torch

        if rgb.shape[:2] != (MODEL_SIZE, MODEL_SIZE):
            rgb = cv2.resize(rgb, (MODEL_SIZE, MODEL_SIZE), interpolation=cv2.INTER_AREA)
        img = torch.from_numpy(np.ascontiguousarray(rgb.transpose(2, 0, 1)))[None]  # uint8 [1, 3, 224, 224]
        text = torch.cat([self._text_embedding(t) for t in texts])  # [B, D] or [B, 1 + T, D]
        return self.model.infer_heatmaps(img, text).numpy()  # float32 [B, 224, 224]

    def ground_texts(self, view: View, instruction: str) -> list[str]:
        """The object texts predict_ground will ask the image model about for this view and instruction
        (none when it offers no ground heatmap for the view)."""
        if view.depth is None or not self.offers_ground:
            return []
        from mapnav.robomap.ground_stream import stream_categories

        return [object_text(c) for c in stream_categories(self.spec_for(instruction))]

    def confidence_texts(self, instruction: str) -> list[str]:
        """The object texts the calibrated confidence asks the image model about (the named categories)."""
        if self.calibration is None:
            return []
        from mapnav.tasks.spec import category_of

        spec = self.spec_for(instruction)
        cats = [] if spec is None else [c for c in (category_of(n) for n in spec.objects) if c]
        return [object_text(c) for c in dict.fromkeys(cats)]

    def evidence_parts(self, rgb: np.ndarray, instruction: str) -> tuple[float, float | None]:
        """(the instruction heatmap's peak, the named objects' presence or None) in one image."""
        from mapnav.robomap.confidence import referent_presence

        peak = float(self.heatmap_224(rgb, instruction).max())
        presence = referent_presence(self.spec_for(instruction),
                                     lambda cat: float(self.heatmap_224(rgb, object_text(cat)).max()))
        return peak, presence

    def confidence(self, rgb: np.ndarray, instruction: str) -> float:
        """How sure the grounder is that the instruction's goal is in this image (module doc)."""
        if self.calibration is None:
            return float(self.heatmap_224(_check_rgb(rgb), instruction).max())
        peak, presence = self.evidence_parts(_check_rgb(rgb), instruction)
        understood = self.understand(instruction)
        return self.calibration.confidence(self.calibration.evidence(peak, presence, understood), understood)

    def predict(self, view: View, instruction: str) -> Heatmap:
        """The instruction's image heatmap, whose confidence is the calibrated evidence (module doc); the
        named objects' heatmaps that evidence and the ground side need are computed in the same batch
        (predict_ground then reads them from the cache)."""
        view = as_view(view)
        rgb = _check_rgb(view.rgb)
        texts = [instruction, *self.ground_texts(view, instruction), *self.confidence_texts(instruction)]
        heat = self.heatmaps_224(rgb, texts)[0]
        confidence = None if self.calibration is None else self.confidence(rgb, instruction)
        return Heatmap(_resize_back(heat, rgb.shape[:2]), calibrated_confidence=confidence)

    def referent_heatmaps(self, view: View, instruction: str) -> dict[str, np.ndarray]:
        """The image model's heatmap of every category the words name (from the cache: `predict`
        computed them in its batch), at the view's size."""
        from mapnav.tasks.spec import ROOM, category_of

        spec = self.spec_for(instruction)
        if spec is None:
            return {}
        view = as_view(view)
        rgb = _check_rgb(view.rgb)
        cats = dict.fromkeys(c for c in (category_of(n) for n in spec.objects if n != ROOM) if c)
        heats = self.heatmaps_224(rgb, [object_text(c) for c in cats])
        return {c: _resize_back(h, rgb.shape[:2]) for c, h in zip(cats, heats)}

    def spec_for(self, instruction: str):
        """The goal spec the ground side reasons about: what the text side understood (else the
        templates' parser), None when neither reads the words."""
        return understood_spec(self, instruction)

    @property
    def offers_ground(self) -> bool:
        return self.stream is not None

    def ground_from_heatmaps(self, lifter, instruction_heat: np.ndarray, spec, object_heat,
                             confidence: float | None = None, rgb: np.ndarray | None = None) -> np.ndarray:
        """float32 [rows, cols]: the ground heatmap of one view from its image heatmaps (instruction_heat
        at the view's size; object_heat(category) -> that object's; rgb the view's image): the relation
        stream's, peaking at `confidence` (None: the instruction heatmap's peak); for a goal the stream
        was not trained on (`ground_stream.stream_reads`), the instruction heatmap lifted, scaled to peak
        at `confidence` as well."""
        from mapnav.robomap.ground_stream import stream_ground, stream_reads

        if not stream_reads(spec):
            lifted = lifter.lift(instruction_heat)
            peak = float(lifted.max())
            if confidence is None or peak <= 0.0:
                return lifted
            return (lifted * (float(confidence) / peak)).astype(np.float32)  # peaks at the confidence, as the stream's
        return stream_ground(self.stream, lifter, instruction_heat, spec, object_heat, confidence, rgb=rgb)

    def predict_ground(self, view, instruction: str) -> GroundHeatmap | None:
        """The goal region on the view's ground grid (robot frame), with an opinion on the floor in the
        camera's view (seen or hidden); None for a plain image (no depth)."""
        view = as_view(view)
        if view.depth is None or not self.offers_ground:
            return None
        from mapnav.mapping.ground import Lifter, ViewGeometry

        lifter = Lifter(ViewGeometry(np.asarray(view.depth, np.float32), np.asarray(view.K, np.float64),
                                     np.asarray(view.T_world_cam, np.float64)))
        hw = view.rgb.shape[:2]
        heat = self.predict(view, instruction)
        values = self.ground_from_heatmaps(lifter, heat.values, self.spec_for(instruction),
                                           lambda cat: _resize_back(self.heatmap_224(view.rgb, object_text(cat)), hw),
                                           heat.confidence, rgb=view.rgb)
        g = lifter.grid
        return GroundHeatmap(values=values, cell_size=g.cell_size, x_min=g.x_min, y_min=g.y_min,
                             T_world_ground=lifter.T_world_ground, support=lifter.in_view())


@register_grounder("robomap-image")
class RobomapImageGrounder(RobomapGrounder):
    """The learned image model without the ground stream: the navigator projects its image heatmap."""

    name = "robomap-image"

    def __init__(self, weights: Path | str | None = None, threads: int = 2, text_encoder=None,
                 text_side: Path | str | None = None, conditioning: bool = True) -> None:
        super().__init__(weights=weights, threads=threads, text_encoder=text_encoder, text_side=text_side,
                         conditioning=conditioning, ground_stream=False, calibrated=False)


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
                                       text_side=text_side, conditioning=conditioning, ground_stream=False,
                                       calibrated=False)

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
