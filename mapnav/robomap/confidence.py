"""The robomap grounder's confidence that the instruction's goal is in view, calibrated on val.

Why not the instruction heatmap's peak alone: the image model is least sure exactly where the words
need reasoning ("the farthest chair", "free space in the room", "4 m along the path"), while it sees the
named objects plainly; and a target is absent when what it names is not seen. So the evidence is made of
- the instruction heatmap's peak, and
- the referents' presence: the peak of the image model's heatmap of the least-seen named object
  ("go to the chair"); the room is always present; a name the model has no object for (an unknown
  noun, a path) gives no presence, and the instruction's peak decides alone.

Two evidence rules (`EVIDENCE_RULES`): "larger" takes the larger of the two; "referents" takes the
presence wherever there is one. "Near the hydrant" lights the floor of any street, hydrant or not, so
an absent target's instruction peak can beat every present one's, while its referent stays dark. And
where the text side is sure the words name something no world has ("the grand piano"), `absent_refuses`
leaves no evidence at all. Which rule, and whether the absent reading refuses, is chosen on val.

Its scale is then calibrated on val per understood relation: a relation whose present targets' evidence
sits lower than the others' (its val quantile `bound` under the threshold) is stretched piecewise-linearly
so that its quantile lands on the threshold; the refusal threshold is the quantile `bound` of the other
present targets (so about that share of them is falsely refused). No relation is squeezed. `mapnav train configs/train/confidence.yaml` writes the calibration.
"""

from __future__ import annotations

import time
from collections import defaultdict
from pathlib import Path
from typing import Any, Callable, Iterable, Literal, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field

CONFIDENCE_FORMAT = "mapnav-confidence"
SHIPPED_CONFIDENCE = Path(__file__).parent / "weights" / "robomap-confidence.json"
MIN_RELATION_SAMPLES = 10  # present val samples a relation needs for a scale of its own
EvidenceRule = Literal["larger", "referents"]
EVIDENCE_RULES: tuple[str, ...] = get_args(EvidenceRule)
# what val chooses from: each rule with and without the absent reading refusing ("larger+absent")
CANDIDATE_RULES: tuple[str, ...] = tuple(f"{r}{a}" for r in EVIDENCE_RULES for a in ("", "+absent"))


def referent_presence(spec, object_peak: Callable[[str], float]) -> float | None:
    """The least-seen referent's presence (object_peak(category) -> that object's heatmap peak; the
    room is 1), or None when the spec names nothing, or a name with no object heatmap."""
    from mapnav.tasks.spec import ROOM, category_of

    if spec is None or not spec.objects:
        return None
    seen = []
    for name in spec.objects:
        if name == ROOM:
            seen.append(1.0)
            continue
        cat = category_of(name)
        if cat is None:
            return None
        seen.append(float(object_peak(cat)))
    return min(seen)


def relation_key(understood, min_understanding: float) -> str | None:
    """The understood relation when the text side is at least min_understanding sure of it (not absent)."""
    rel = understood.relation
    if rel is None or rel == "absent" or understood.confidence < min_understanding:
        return None
    return rel


def evidence(instruction_peak: float, presence: float | None, rule: EvidenceRule = "larger") -> float:
    """What the goal's confidence is made of, before calibration (module doc)."""
    if presence is None:
        return float(instruction_peak)
    return float(presence) if rule == "referents" else max(float(instruction_peak), float(presence))


def reads_absent(understood, min_understanding: float) -> bool:
    """Whether the text side is at least min_understanding sure the words name nothing any world has."""
    return understood.relation == "absent" and understood.confidence >= min_understanding


class ConfidenceCalibration(BaseModel):
    """Maps evidence to a confidence on one scale for every relation (see the module doc)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    refuse_threshold: float = Field(ge=0.0, le=1.0)
    relation_thresholds: dict[str, float] = {}  # relation -> its val quantile, where below refuse_threshold
    min_understanding: float = Field(0.9, ge=0.0, le=1.0)  # text-side confidence needed to use a relation's scale
    bound: float = Field(0.08, gt=0.0, lt=1.0)  # the false-refusal share the quantiles are taken at
    evidence_rule: EvidenceRule = "larger"
    absent_refuses: bool = False  # an absent reading of the words (at min_understanding) leaves no evidence

    def evidence(self, instruction_peak: float, presence: float | None, understood) -> float:
        """The raw evidence under this calibration's rule (module doc), before `confidence`."""
        if self.absent_refuses and reads_absent(understood, self.min_understanding):
            return 0.0
        return evidence(instruction_peak, presence, self.evidence_rule)

    def relation_key(self, understood) -> str | None:
        """The relation whose scale applies: the understood one when the text side is sure of it."""
        return relation_key(understood, self.min_understanding)

    def confidence(self, raw: float, understood) -> float:
        """Calibrated confidence in [0, 1]: a relation's own threshold maps onto `refuse_threshold`."""
        t = self.refuse_threshold
        t_rel = self.relation_thresholds.get(self.relation_key(understood) or "", t)
        raw = float(np.clip(raw, 0.0, 1.0))
        if t_rel >= t or t_rel <= 0.0:
            return raw
        if raw < t_rel:
            return raw * t / t_rel
        return t + (1.0 - t) * (raw - t_rel) / (1.0 - t_rel)


def fit_calibration(samples: Iterable[tuple[bool, float, Any]], bound: float = 0.08,
                    min_understanding: float = 0.9, **rule) -> tuple[ConfidenceCalibration, dict[str, Any]]:
    """samples: (present, evidence, understanding) per val sample -> the calibration and its val figures;
    rule: the evidence rule the samples' evidence was computed by (evidence_rule, absent_refuses)."""
    rows = list(samples)
    present = [(e, u) for p, e, u in rows if p]
    if not present:
        from mapnav.errors import MapnavError

        raise MapnavError("confidence calibration: the val data holds no present target")
    by_rel: dict[str, list[float]] = defaultdict(list)
    for e, u in present:
        by_rel[relation_key(u, min_understanding) or ""].append(e)
    quantile = {k: float(np.quantile(v, bound)) for k, v in by_rel.items() if k and len(v) >= MIN_RELATION_SAMPLES}
    # One pass over all present targets. Re-fitting the threshold without the relations that got a scale
    # of their own climbs, relation by relation, to the most confident one's quantile: on val that gave
    # each relation its own threshold and refused 0.32 of the targets the text side was unsure of.
    t = float(np.clip(np.quantile([e for e, _ in present], bound), 0.02, 0.98))
    own = {k for k, q in quantile.items() if q < t}
    cal = ConfidenceCalibration(refuse_threshold=round(t, 4),
                                relation_thresholds={k: round(quantile[k], 4) for k in sorted(own)},
                                min_understanding=min_understanding, bound=bound, **rule)
    return cal, val_figures(cal, rows)


def choose_calibration(samples: Iterable[tuple[bool, float, float | None, Any]], bound: float = 0.08,
                       min_understanding: float = 0.9, rules: Iterable[str] = CANDIDATE_RULES
                       ) -> tuple[ConfidenceCalibration, dict[str, Any], dict[str, Any]]:
    """samples: (present, instruction peak, referents' presence, understanding) per val sample -> the
    calibration of the candidate rule (`CANDIDATE_RULES` names) with the best val refusal accuracy
    (ties: fewer false refusals), its val figures, and every candidate's figures by name."""
    rows = list(samples)
    fits = {}
    for name in rules:
        evidence_rule, _, absent = name.partition("+")
        rule = {"evidence_rule": evidence_rule, "absent_refuses": bool(absent)}
        probe = ConfidenceCalibration(refuse_threshold=0.5, min_understanding=min_understanding, **rule)
        fits[name] = fit_calibration([(p, probe.evidence(peak, pres, u), u) for p, peak, pres, u in rows], bound,
                                     min_understanding, **rule)
    best = max(fits, key=lambda k: (fits[k][1]["refusal_accuracy"], -fits[k][1]["false_refusal"]))
    cal, figures = fits[best]
    return cal, figures, {k: {"refusal_accuracy": round(f["refusal_accuracy"], 4), "false_refusal": round(f["false_refusal"], 4),
                              "refuse_threshold": c.refuse_threshold} for k, (c, f) in fits.items()}


def val_figures(cal: ConfidenceCalibration, rows: list[tuple[bool, float, Any]]) -> dict[str, Any]:
    """Refusal accuracy, false refusals (overall and per understood relation) of `cal` on rows."""
    conf = [(p, cal.confidence(e, u) < cal.refuse_threshold, cal.relation_key(u)) for p, e, u in rows]
    absent = [r for p, r, _ in conf if not p]
    present = [r for p, r, _ in conf if p]
    per: dict[str, list[bool]] = defaultdict(list)
    for p, r, k in conf:
        if p:
            per[k or "unknown"].append(r)
    return {"samples": len(rows), "present": len(present), "absent": len(absent),
            "refusal_accuracy": float(np.mean(absent)) if absent else float("nan"),
            "false_refusal": float(np.mean(present)) if present else float("nan"),
            "false_refusal_per_relation": {k: round(float(np.mean(v)), 4) for k, v in sorted(per.items())}}


# --- calibration on val ---------------------------------------------------------------------------


class ConfidenceConfig(BaseModel):
    """`kind: confidence`: which val sets to calibrate on and where the calibration goes."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    val_data: list[Path]
    bound: float = Field(0.08, gt=0.0, lt=1.0)
    min_understanding: float = Field(0.9, ge=0.0, le=1.0)
    rules: list[Literal[CANDIDATE_RULES]] = Field(list(CANDIDATE_RULES), min_length=1)  # the evidence rules val chooses from
    threads: int = Field(1, ge=1)
    out: Path = SHIPPED_CONFIDENCE


def load_confidence_config(path: Path, **overrides) -> ConfidenceConfig:
    from mapnav.robomap.train import validated_config

    return validated_config(path, ConfidenceConfig, overrides, kind="confidence")


def collect(grounder, data_dir: Path, progress: bool = True) -> list[tuple[bool, float, float | None, Any]]:
    """(present, instruction peak, referents' presence, understanding) for every sample of a val shard
    set, through the grounder."""
    from mapnav.robomap.dataset import GroundingDataset

    ds = GroundingDataset(Path(data_dir), "val")
    rows = []
    t0 = time.perf_counter()
    for si, (_, d, local) in enumerate(ds.by_shard()):
        for j in local:
            rgb, text = d["rgb"][int(d["frame_index"][j])], str(d["text"][j])
            peak, presence = grounder.evidence_parts(rgb, text)
            rows.append((str(d["relation"][j]) != "absent", peak, presence, grounder.understand(text)))
        if progress:
            done, el = si + 1, time.perf_counter() - t0
            print(f"confidence: {data_dir} shard {done}/{len(ds.shards)}, {el:.0f} s, "
                  f"ETA {el / done * (len(ds.shards) - done):.0f} s", flush=True)
    return rows


def calibrate(cfg: ConfidenceConfig, g, progress: bool = True) -> dict[str, Any]:
    """Fit the calibration on cfg.val_data through `g` (a RobomapGrounder built with calibrated=False:
    its peaks and understanding, and the files it records in `provenance()`); write cfg.out."""
    from mapnav.grounding import UNKNOWN

    rows = [r for d in cfg.val_data for r in collect(g, d, progress)]
    cal, figures, rules = choose_calibration(rows, cfg.bound, cfg.min_understanding, cfg.rules)
    # the instruction peak alone against the image model's own threshold, on the same samples
    peak_only = ConfidenceCalibration(refuse_threshold=float(g.refuse_threshold))
    before = val_figures(peak_only, [(p, peak, UNKNOWN) for p, peak, _, _ in rows])
    doc = {"format": CONFIDENCE_FORMAT, "version": 1, "calibration": cal.model_dump(), "val": figures,
           "val_by_evidence_rule": rules, "val_instruction_peak_alone": before, "val_data": [str(d) for d in cfg.val_data], **g.provenance()}
    save_calibration(doc, cfg.out)
    return doc


def save_calibration(doc: dict[str, Any], path: Path) -> None:
    import json

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(doc, indent=2, sort_keys=True) + "\n")
    tmp.replace(path)


def load_calibration(path: Path, provenance: dict[str, str]) -> ConfidenceCalibration | None:
    """The calibration at path when it was fitted with these image weights and text side, else None."""
    from mapnav.fileio import read_json_config

    path = Path(path)
    if not path.is_file():
        return None
    doc = read_json_config(path, CONFIDENCE_FORMAT, f"{CONFIDENCE_FORMAT} calibration")
    if any(doc.get(k) != v for k, v in provenance.items()):
        return None
    return ConfidenceCalibration.model_validate(doc["calibration"])


__all__ = ["CONFIDENCE_FORMAT", "ConfidenceCalibration", "ConfidenceConfig", "CANDIDATE_RULES", "EVIDENCE_RULES", "SHIPPED_CONFIDENCE", "calibrate",
           "choose_calibration", "relation_key", "evidence", "fit_calibration", "reads_absent", "load_calibration", "referent_presence", "val_figures"]
