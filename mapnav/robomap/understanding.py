"""The learned text side: what an instruction asks for (its relation and the categories in its slots).

Why learned: the frozen MiniLM sentence vectors do not separate the words that carry a goal ("the
near side of the chair" lies at cosine 0.93 from "the far side of the chair"); the mapping from words
to relations has to come from training data. `TextSide` is a small transformer adapter over MiniLM's
token features, read from the same sha256-pinned files as `text.TextEncoder`: its embedding layer
alone, or after some of its transformer layers (frozen, or the top ones fine-tuned and shipped in the
text side; `TextSideConfig.minilm_layers` / `tuned_layers`), trained text-only on large batches from
the compositional grammar (`mapnav.tasks.grammar`) and the TRAIN templates, with two heads:
- relation: the 11 relations of `tasks.spec.RELATIONS` and "absent" (an object no world has);
- referents: per slot (2), the category filling it, "path", "room", "absent" or "none" (slot unused).

`Understanding` (see `mapnav.grounding`) is read from the heads: the most likely relation and
referents, with confidence = the smaller of the relation's and the used slots' probabilities.
Weights: `<name>.safetensors` (fp16) + `<name>.json` beside it (format, config, metadata), the shipped
file pinned in `weights/pins.json` like the image model. Training: `mapnav train configs/train/text.yaml`.
"""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np
import torch
from pydantic import BaseModel, ConfigDict, Field, model_validator
from torch import nn

from mapnav.errors import MapnavError
from mapnav.fileio import read_json_config
from mapnav.sim.categories import CATEGORIES
from mapnav.tasks.spec import ABSENT_NAMES, RELATIONS, GoalSpec, category_of, understanding_of

ABSENT = "absent"
NONE = "none"
RELATION_CLASSES: tuple[str, ...] = tuple(RELATIONS) + (ABSENT,)
REFERENT_CLASSES: tuple[str, ...] = (NONE,) + tuple(sorted(CATEGORIES)) + ("path", "room", ABSENT)
SLOTS = 2
MAX_TOKENS = 32
EMBED_DIM = 384
MINILM_LAYERS, MINILM_HEADS, MINILM_FF = 6, 12, 1536
TEXT_FORMAT = "mapnav-text-side"
SHIPPED_TEXT = Path(__file__).parent / "weights" / "robomap-text.safetensors"


def labels(spec: GoalSpec) -> tuple[int, tuple[int, ...]]:
    """(relation class, one referent class per slot) of a goal spec (`tasks.spec.understanding_of`)."""
    u = understanding_of(spec)
    refs = list(u.objects) if u.relation != ABSENT else [
        ABSENT if n in ABSENT_NAMES else (category_of(n) or NONE) for n in spec.objects]
    refs += [NONE] * (SLOTS - len(refs))
    return RELATION_CLASSES.index(u.relation), tuple(REFERENT_CLASSES.index(r) for r in refs[:SLOTS])


# --- MiniLM's frozen word pieces --------------------------------------------------------------------


def minilm_layer(dropout: float = 0.1) -> nn.TransformerEncoderLayer:
    """One MiniLM (BERT) transformer layer as torch's encoder layer: post-norm, exact GELU, 12 heads."""
    return nn.TransformerEncoderLayer(EMBED_DIM, MINILM_HEADS, MINILM_FF, dropout, activation="gelu",
                                      layer_norm_eps=1e-12, batch_first=True, norm_first=False)


def minilm_layer_state(weights: dict[str, torch.Tensor], i: int) -> dict[str, torch.Tensor]:
    """MiniLM's layer i (`encoder.layer.i.*` in its model.safetensors) as `minilm_layer()`'s state dict."""
    w = {k[len(f"encoder.layer.{i}."):]: v.float() for k, v in weights.items() if k.startswith(f"encoder.layer.{i}.")}
    att = "attention.self."
    return {
        "self_attn.in_proj_weight": torch.cat([w[f"{att}{n}.weight"] for n in ("query", "key", "value")]),
        "self_attn.in_proj_bias": torch.cat([w[f"{att}{n}.bias"] for n in ("query", "key", "value")]),
        "self_attn.out_proj.weight": w["attention.output.dense.weight"],
        "self_attn.out_proj.bias": w["attention.output.dense.bias"],
        "norm1.weight": w["attention.output.LayerNorm.weight"], "norm1.bias": w["attention.output.LayerNorm.bias"],
        "linear1.weight": w["intermediate.dense.weight"], "linear1.bias": w["intermediate.dense.bias"],
        "linear2.weight": w["output.dense.weight"], "linear2.bias": w["output.dense.bias"],
        "norm2.weight": w["output.LayerNorm.weight"], "norm2.bias": w["output.LayerNorm.bias"],
    }


class WordPieces:
    """Instruction strings -> MiniLM's frozen features [B, L, 384] and a padding mask [B, L].

    The tokenizer (`tokenizer.json`) and the embedding layer (word + position + type embeddings and
    their LayerNorm, from `model.safetensors`) are read from the pinned MiniLM files on first use. With
    `frozen=0` no transformer layer runs, so a batch costs a table lookup; `frozen=k` also runs MiniLM's
    first k transformer layers (frozen), for a text side that fine-tunes the layers above them.
    """

    def __init__(self, model_dir: Path | None = None) -> None:
        self.model_dir = model_dir
        self._tok = None
        self._emb: dict[str, torch.Tensor] | None = None
        self._layers: list[nn.Module] = []

    def _dir(self) -> Path:
        from mapnav.robomap.text import default_model_dir

        return Path(self.model_dir or default_model_dir())

    def minilm_weights(self, prefix: str) -> dict[str, torch.Tensor]:
        """MiniLM's tensors whose names start with `prefix`, from its pinned model.safetensors."""
        from safetensors import safe_open

        from mapnav.robomap.text import WEIGHTS_FILE

        self._load()  # verifies the pins
        with safe_open(str(self._dir() / WEIGHTS_FILE), "pt") as f:
            return {k: f.get_tensor(k) for k in f.keys() if k.startswith(prefix)}

    def _load(self) -> None:
        if self._tok is not None:
            return
        from safetensors import safe_open
        from tokenizers import Tokenizer

        from mapnav.robomap.text import MINILM_FILES_SHA256, MINILM_SHA256, WEIGHTS_FILE, verify_files

        model_dir = self._dir()
        verify_files(model_dir, {WEIGHTS_FILE: MINILM_SHA256, "tokenizer.json": MINILM_FILES_SHA256["tokenizer.json"]})
        tok = Tokenizer.from_file(str(model_dir / "tokenizer.json"))
        tok.no_padding()
        tok.enable_truncation(MAX_TOKENS)
        with safe_open(str(model_dir / WEIGHTS_FILE), "pt") as f:
            self._emb = {k: f.get_tensor(f"embeddings.{k}").float() for k in
                         ("word_embeddings.weight", "position_embeddings.weight", "token_type_embeddings.weight",
                          "LayerNorm.weight", "LayerNorm.bias")}
        self._tok = tok

    def ids(self, texts: list[str]) -> tuple[torch.Tensor, torch.Tensor]:
        """(token ids int64 [B, L], padding bool [B, L]), L = the longest text (at most MAX_TOKENS)."""
        self._load()
        enc = self._tok.encode_batch([str(t) for t in texts])
        n = max(1, max(len(e.ids) for e in enc))
        ids = torch.zeros(len(enc), n, dtype=torch.long)
        pad = torch.ones(len(enc), n, dtype=torch.bool)
        for i, e in enumerate(enc):
            ids[i, :len(e.ids)] = torch.tensor(e.ids, dtype=torch.long)
            pad[i, :len(e.ids)] = False
        return ids, pad

    def embed(self, ids: torch.Tensor) -> torch.Tensor:
        """MiniLM's embedding layer output (frozen) for token ids [B, L] -> float32 [B, L, 384]."""
        self._load()
        e = self._emb
        x = e["word_embeddings.weight"][ids] + e["position_embeddings.weight"][: ids.shape[1]][None]
        x = x + e["token_type_embeddings.weight"][0]
        return torch.nn.functional.layer_norm(x, (EMBED_DIM,), e["LayerNorm.weight"], e["LayerNorm.bias"], 1e-12)

    def features(self, ids: torch.Tensor, pad: torch.Tensor, frozen: int = 0) -> torch.Tensor:
        """The embedding layer's output, then MiniLM's first `frozen` transformer layers (frozen, no
        gradient) -> float32 [B, L, 384]."""
        x = self.embed(ids)
        if frozen == 0:
            return x
        while len(self._layers) < frozen:
            i = len(self._layers)
            layer = minilm_layer()
            layer.load_state_dict(minilm_layer_state(self.minilm_weights(f"encoder.layer.{i}."), i))
            self._layers.append(layer.eval().requires_grad_(False))
        with torch.no_grad():
            for layer in self._layers[:frozen]:
                x = layer(x, src_key_padding_mask=pad)
        return x

    def __call__(self, texts: list[str], frozen: int = 0) -> tuple[torch.Tensor, torch.Tensor]:
        ids, pad = self.ids(texts)
        return self.features(ids, pad, frozen), pad


# --- the model --------------------------------------------------------------------------------------


@dataclass(frozen=True)
class TextSideConfig:
    width: int = 128
    layers: int = 2
    heads: int = 4
    ff: int = 256
    dropout: float = 0.1
    minilm_layers: int = 0  # MiniLM transformer layers under the adapter (0: over its embedding layer)
    tuned_layers: int = 0  # how many of those, the top ones, are fine-tuned and ship inside the text side

    @property
    def frozen_layers(self) -> int:
        return self.minilm_layers - self.tuned_layers


class TextSide(nn.Module):
    """MiniLM features [B, L, 384] -> contextual features [B, L, width] and the two heads.

    The input is MiniLM's embedding layer output after its first `cfg.frozen_layers` transformer
    layers (`WordPieces.features`); the `cfg.tuned_layers` MiniLM layers above those run here (trained,
    initialised from MiniLM by `init_tuned`), then the adapter. Queries (relation, slot 0, slot 1)
    attend over the adapter's features; each pooled vector feeds its head.
    """

    def __init__(self, cfg: TextSideConfig = TextSideConfig()) -> None:
        super().__init__()
        if not 0 <= cfg.tuned_layers <= cfg.minilm_layers <= MINILM_LAYERS:
            raise ValueError(f"need 0 <= tuned_layers <= minilm_layers <= {MINILM_LAYERS}")
        self.cfg = cfg
        w = cfg.width
        self.tuned = nn.ModuleList(minilm_layer() for _ in range(cfg.tuned_layers))
        self.proj = nn.Sequential(nn.Linear(EMBED_DIM, w), nn.LayerNorm(w))
        self.pos = nn.Parameter(torch.zeros(1, MAX_TOKENS, w))
        nn.init.trunc_normal_(self.pos, std=0.02)
        layer = nn.TransformerEncoderLayer(w, cfg.heads, cfg.ff, cfg.dropout, batch_first=True, norm_first=True)
        self.encoder = nn.TransformerEncoder(layer, cfg.layers, enable_nested_tensor=False)
        self.norm = nn.LayerNorm(w)
        self.queries = nn.Parameter(torch.randn(1 + SLOTS, w) * 0.02)
        self.pool = nn.MultiheadAttention(w, cfg.heads, batch_first=True)
        self.relation_head = nn.Linear(w, len(RELATION_CLASSES))
        self.referent_head = nn.Linear(w, len(REFERENT_CLASSES))

    def forward(self, emb: torch.Tensor, pad: torch.Tensor):
        """emb [B, L, 384], pad bool [B, L] -> (features [B, L, W], relation logits [B, 12],
        referent logits [B, SLOTS, R])."""
        for layer in self.tuned:
            emb = layer(emb, src_key_padding_mask=pad)
        x = self.proj(emb) + self.pos[:, : emb.shape[1]]
        x = self.norm(self.encoder(x, src_key_padding_mask=pad))
        q = self.queries[None].expand(x.shape[0], -1, -1)
        pooled, _ = self.pool(q, x, x, key_padding_mask=pad)  # [B, 1 + SLOTS, W]
        return x, self.relation_head(pooled[:, 0]), self.referent_head(pooled[:, 1:])

    def init_tuned(self, words: WordPieces) -> None:
        """The fine-tuned layers start as MiniLM's layers frozen_layers.. (from its pinned weights)."""
        for j, layer in enumerate(self.tuned):
            i = self.cfg.frozen_layers + j
            layer.load_state_dict(minilm_layer_state(words.minilm_weights(f"encoder.layer.{i}."), i))


# --- reading an understanding -------------------------------------------------------------------------


class TextUnderstanding:
    """Instruction -> `Understanding`, from a trained `TextSide` (cached per instruction)."""

    def __init__(self, weights: Path | str | None = None, words: WordPieces | None = None) -> None:
        self.weights = Path(weights) if weights is not None else SHIPPED_TEXT
        self.model, self.doc = load_text_side(self.weights)
        self.words = words or WordPieces()
        self._cache: dict[str, Any] = {}

    def understand_many(self, texts: list[str]):
        todo = [t for t in dict.fromkeys(texts) if t not in self._cache]
        self._cache.update(zip(todo, read_understandings(self.model, self.words, todo)))
        return [self._cache[t] for t in texts]

    def __call__(self, instruction: str):
        return self.understand_many([instruction])[0]


def spec_of(understood, instruction: str) -> GoalSpec | None:
    """The goal spec an understanding names (the distance of `along` read from the instruction's
    "N metres"), or None when it names nothing a world has (absent, unknown, a slot left empty)."""
    from pydantic import ValidationError

    if understood.relation in (None, ABSENT) or any(o in (NONE, ABSENT) for o in understood.objects):
        return None
    from mapnav.tasks.phrasings import spoken_distance

    distance = spoken_distance(instruction) if understood.relation == "along" else None
    try:
        return GoalSpec(relation=understood.relation, objects=list(understood.objects), distance=distance)
    except ValidationError:  # e.g. free_space_in on a category that is not a flat area
        return None


def conditioning_for(doc: dict[str, Any], image_weights: Path) -> dict[str, Any] | None:
    """The text side's conditioning settings ({"min_confidence", "refuse_threshold", "image_sha256", ...},
    chosen on val by `calibrate_conditioning`) when they were calibrated with these image weights, else None."""
    from mapnav.robomap.text import sha256_file

    cond = (doc.get("meta") or {}).get("conditioning")
    if not isinstance(cond, dict) or cond.get("chosen") is None or not Path(image_weights).is_file():
        return None
    return cond if cond.get("image_sha256") == sha256_file(Path(image_weights)) else None


def conditioning_text(understood, instruction: str, min_confidence: float) -> str:
    """What the image model is given: the understood spec in its canonical TRAIN wording when the text
    side is at least `min_confidence` sure of it, else the instruction as worded."""
    from mapnav.tasks.phrasings import canonical_wording

    spec = spec_of(understood, instruction) if understood.confidence >= min_confidence else None
    return instruction if spec is None else canonical_wording(spec)


# --- checkpoint I/O -----------------------------------------------------------------------------------


def save_text_side(model: TextSide, weights: Path, meta: dict[str, Any] | None = None) -> None:
    """weights.safetensors (fp16) + weights.json (format, config, metadata), each written then renamed."""
    from safetensors.torch import save_file

    weights = Path(weights)
    weights.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu().half().contiguous() for k, v in model.state_dict().items()}
    doc = {"format": TEXT_FORMAT, "version": 1, "config": asdict(model.cfg), "relations": list(RELATION_CLASSES),
           "referents": list(REFERENT_CLASSES), "dtype": "float16", "meta": meta or {}}
    tmp_w, tmp_j = weights.with_suffix(".safetensors.tmp"), weights.with_suffix(".json.tmp")
    save_file(state, str(tmp_w))
    tmp_j.write_text(json.dumps(doc, indent=2))
    tmp_w.replace(weights)
    tmp_j.replace(weights.with_suffix(".json"))


def load_text_side(weights: Path) -> tuple[TextSide, dict[str, Any]]:
    """Rebuild the text side from weights.json and fill it (names, shapes and, when shipped, sha256 checked)."""
    from mapnav.robomap.model import is_shipped, read_safetensors, verify_pinned

    weights = Path(weights)
    cfg_path = weights.with_suffix(".json")
    if not weights.is_file() or not cfg_path.is_file():
        hint = " (run `mapnav train configs/train/text.yaml` to make it)" if weights == SHIPPED_TEXT else ""
        raise MapnavError(f"text-side weights not found at {weights} (+ .json){hint}")
    verify_pinned(weights, required=is_shipped(weights))
    doc = read_json_config(cfg_path, TEXT_FORMAT, "mapnav text-side config")
    if tuple(doc.get("relations", ())) != RELATION_CLASSES or tuple(doc.get("referents", ())) != REFERENT_CLASSES:
        raise MapnavError(f"{weights} was trained for other relation or referent classes; retrain it")
    try:
        model = TextSide(TextSideConfig(**doc.get("config", {})))
    except TypeError as exc:
        raise MapnavError(f"bad text-side config in {cfg_path}: {exc}") from None
    state = read_safetensors(weights)
    expected = model.state_dict()
    if set(state) != set(expected) or any(tuple(state[k].shape) != tuple(v.shape) for k, v in expected.items()):
        raise MapnavError(f"{weights} does not match its text-side config")
    model.load_state_dict({k: state[k].float() for k in expected})
    return model.eval(), doc


# --- text-only training and scoring -------------------------------------------------------------------


def template_texts(split: str, n: int, seed: int) -> list[tuple[str, GoalSpec]]:
    """n (instruction, spec) pairs worded by one template split, over random specs from the grammar."""
    from mapnav.tasks.grammar import random_spec
    from mapnav.tasks.phrasings import phrase

    rng = np.random.default_rng([seed, 41])
    out = []
    for _ in range(n):
        spec = random_spec(rng)
        out.append((phrase(spec, rng, split), spec))
    return out


def score(understand, pairs: list[tuple[str, GoalSpec]]) -> dict[str, Any]:
    """Text-only accuracy against each spec's `understanding_of`: relation (of the 12 classes) and
    referents (every used slot right), overall and per relation. `understand`: pairs -> Understandings."""

    per: dict[str, list[int]] = {}
    rel_ok = ref_ok = 0
    for u, (_, spec) in zip(understand(pairs), pairs):
        want = understanding_of(spec)
        a, b = u.relation == want.relation, tuple(u.objects) == want.objects
        rel_ok += a
        ref_ok += b
        row = per.setdefault(want.relation, [0, 0, 0])
        row[0] += a
        row[1] += b
        row[2] += 1
    n = max(1, len(pairs))
    return {"relation": rel_ok / n, "referent": ref_ok / n, "samples": len(pairs),
            "per_relation": {k: {"relation": v[0] / v[2], "referent": v[1] / v[2], "samples": v[2]}
                             for k, v in sorted(per.items())}}


class TextTrainConfig(BaseModel):
    """A text-side training run (`configs/train/text.yaml`, `kind: text`)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    steps: int = Field(1500, gt=0)
    batch_size: int = Field(128, gt=0)
    lr: float = Field(2e-3, gt=0)
    warmup_steps: int = Field(100, gt=0)
    weight_decay: float = Field(0.05, ge=0)
    pool: int = Field(20000, gt=0)  # distinct training instructions drawn from the grammar (+ TRAIN templates)
    template_share: float = Field(0.25, ge=0, le=1)  # share of the pool worded by TRAIN templates
    seed: int = 0
    val_samples: int = Field(2000, gt=0)
    val_every: int = Field(500, gt=0)
    width: int = Field(128, gt=0)
    layers: int = Field(2, gt=0)
    heads: int = Field(4, gt=0)
    ff: int = Field(256, gt=0)
    dropout: float = Field(0.1, ge=0, lt=1)
    minilm_layers: int = Field(0, ge=0, le=MINILM_LAYERS)  # MiniLM layers under the adapter
    tuned_layers: int = Field(0, ge=0, le=MINILM_LAYERS)  # the top ones of those, fine-tuned
    tuned_lr: float = Field(1e-4, gt=0)  # their (small) learning rate
    out: Path = Path("runs/text-side/text.safetensors")  # the fp16 text side (+ .json beside it)
    # Conditioning the image model through the text side (see `calibrate_conditioning`), chosen on val:
    calibrate_image: Path | None = None  # the image model it is calibrated with (None: no conditioning)
    calibrate_data: Path | None = None  # val shards (VAL phrasings, held-out worlds)
    min_confidence_candidates: list[float] = [0.9, 0.6, 0.0]
    # The refusal threshold: the highest whose val false-refusal rate stays <= this bound.
    max_false_refusal: float = Field(0.1, gt=0, lt=1)

    @model_validator(mode="after")
    def _tuned_within(self):
        if self.tuned_layers > self.minilm_layers:
            raise ValueError("tuned_layers must be <= minilm_layers (the tuned layers are MiniLM's top ones)")
        return self

    @property
    def side(self) -> TextSideConfig:
        return TextSideConfig(self.width, self.layers, self.heads, self.ff, self.dropout, self.minilm_layers,
                              self.tuned_layers)


def load_text_train_config(path: Path, **overrides) -> TextTrainConfig:
    from mapnav.robomap.train import validated_config

    return validated_config(path, TextTrainConfig, overrides, kind="text")


def training_pool(cfg: TextTrainConfig) -> list[tuple[str, GoalSpec]]:
    """The deterministic training instructions: grammar sentences and TRAIN-template sentences."""
    from mapnav.tasks.grammar import sample

    n_tpl = int(round(cfg.template_share * cfg.pool))
    return sample(cfg.pool - n_tpl, cfg.seed) + template_texts("train", n_tpl, cfg.seed)


def read_understandings(model: TextSide, words: WordPieces, texts: list[str]) -> list:
    """The heads' `Understanding` of each text: the likeliest relation and the likeliest referent of each
    slot the relation uses; confidence = the smallest of those probabilities."""
    from mapnav.grounding import Understanding

    out = []
    with torch.inference_mode():
        for lo in range(0, len(texts), 512):
            _, rel, ref = model(*words(texts[lo: lo + 512], frozen=model.cfg.frozen_layers))
            p_rel, p_ref = rel.softmax(-1), ref.softmax(-1)
            for i in range(len(rel)):
                r = int(p_rel[i].argmax())
                relation = RELATION_CLASSES[r]
                conf = float(p_rel[i, r])
                objects: list[str] = []
                if relation != ABSENT:
                    for s in range(RELATIONS[relation].arity):
                        k = int(p_ref[i, s].argmax())
                        conf = min(conf, float(p_ref[i, s, k]))
                        objects.append(REFERENT_CLASSES[k])
                if relation == "between" and objects[1] == NONE and objects[0] in CATEGORIES:
                    # one kind named ("the spot flanked by the trees"): both referents are of that kind
                    objects[1] = objects[0]
                out.append(Understanding(relation, tuple(objects), round(conf, 4)))
    return out
