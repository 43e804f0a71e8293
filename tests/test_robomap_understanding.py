"""The learned text side: labels, heads' shapes, checkpoints, and what the shipped model understands."""

from __future__ import annotations

import json

import pytest
import torch

from mapnav.errors import MapnavError
from mapnav.grounding import UNKNOWN, Understanding
from mapnav.robomap import understanding as U
from mapnav.tasks.spec import RELATIONS, GoalSpec, understanding_of


def spec(relation, *objects, distance=None):
    return GoalSpec(relation=relation, objects=list(objects), distance=distance)


# Hand-written instructions (no template of any split words them), several per relation.
HAND_WRITTEN = [
    ("could you drive over to the bench", "at", ("bench",)),
    ("take me to that traffic cone please", "at", ("cone",)),
    ("head to the fire hydrant", "at", ("hydrant",)),
    ("hang out close to the sofa", "near", ("sofa",)),
    ("go somewhere next to the potted plant", "near", ("plant",)),
    ("stay by the bin", "near", ("trash_can",)),
    ("park in the gap between the two benches", "between", ("bench", "bench")),
    ("drive in between the chair and the desk", "between", ("chair", "table")),
    ("the space between the sofa and the lamp post", "between", ("sofa", "lamp_post")),
    ("please go to the left of the cone", "left_of", ("cone",)),
    ("stop on the couch's left side", "left_of", ("sofa",)),
    ("just left of the box", "left_of", ("box",)),
    ("please go to the right of the cone", "right_of", ("cone",)),
    ("stop on the couch's right side", "right_of", ("sofa",)),
    ("park off to the right of the crate", "right_of", ("box",)),
    ("stop on the near side of the bench", "in_front_of", ("bench",)),
    ("wait just ahead of the sofa", "in_front_of", ("sofa",)),
    ("go stand in front of the red chair", "in_front_of", ("chair",)),
    ("go round the back of the tree", "behind", ("tree",)),
    ("park on the far side of the bench", "behind", ("bench",)),
    ("wait just past the traffic cone", "behind", ("cone",)),
    ("go to the closest chair", "nearest", ("chair",)),
    ("drive to whichever bin is nearest", "nearest", ("trash_can",)),
    ("the cone closest to you, please", "nearest", ("cone",)),
    ("go to the furthest tree", "farthest", ("tree",)),
    ("drive to the bench farthest away", "farthest", ("bench",)),
    ("the most distant lamp post", "farthest", ("lamp_post",)),
    ("please keep following the trail to the end", "along", ("path",)),
    ("drive 4 metres down the walkway", "along", ("path",)),
    ("follow the footpath for 3 m", "along", ("path",)),
    ("find a clear spot on the rug", "free_space_in", ("rug",)),
    ("go find some free space", "free_space_in", ("room",)),
    ("park on an open part of the lawn", "free_space_in", ("lawn",)),
    ("go to the grand piano", "absent", ()),
    ("drive behind the refrigerator please", "absent", ()),
    ("could you take me to the nearest bicycle", "absent", ()),
]
# The shipped text side reads all 36 right; the bar leaves a margin of two sentences (34 / 36).
HAND_WRITTEN_BAR = 0.94
# On 600 VAL-template sentences (seed 3) it measured relation 0.977, referent 0.992; bars 0.03 below.
VAL_RELATION_BAR, VAL_REFERENT_BAR = 0.947, 0.962


def test_labels_and_understanding_of_specs():
    assert understanding_of(spec("between", "sweeper_2", "sweeper")) == Understanding("between",
                                                                                       ("sweeper", "sweeper"), 1.0)
    assert understanding_of(spec("along", "path", distance=3.0)).objects == ("path",)
    assert understanding_of(spec("free_space_in", "room")).objects == ("room",)
    assert understanding_of(spec("at", "grand_piano")) == Understanding("absent", (), 1.0)
    rel, refs = U.labels(spec("between", "chair", "grand_piano"))
    assert U.RELATION_CLASSES[rel] == "absent" and [U.REFERENT_CLASSES[r] for r in refs] == ["chair", "absent"]
    rel, refs = U.labels(spec("behind", "chair_red"))
    assert U.RELATION_CLASSES[rel] == "behind" and [U.REFERENT_CLASSES[r] for r in refs] == ["chair", "none"]
    assert len(U.RELATION_CLASSES) == len(RELATIONS) + 1


def test_understanding_describes_itself():
    assert Understanding("in_front_of", ("chair",), 0.934).describe() == "in_front_of(chair) 0.93"
    assert Understanding("between", ("chair", "table"), 0.5).describe() == "between(chair, table) 0.50"
    assert Understanding("absent", (), 0.97).describe() == "absent 0.97"
    assert UNKNOWN.describe() == "unknown" and UNKNOWN.relation is None
    assert json.loads(json.dumps(Understanding("at", ("cone",), 0.9).to_dict())) == {
        "relation": "at", "objects": ["cone"], "confidence": 0.9}


def test_heads_shapes():
    model = U.TextSide(U.TextSideConfig(width=32, layers=1, heads=2, ff=64))
    words = U.WordPieces()
    emb, pad = words(["go behind the chair", "free space between the benches and more words than that"])
    assert emb.shape[0] == 2 and emb.shape[2] == U.EMBED_DIM and pad.shape == emb.shape[:2]
    assert pad[0].sum() > 0 and not pad[1].any()  # the shorter text is padded
    feats, rel, ref = model(emb, pad)
    assert feats.shape == (2, emb.shape[1], 32)
    assert rel.shape == (2, len(U.RELATION_CLASSES)) and ref.shape == (2, U.SLOTS, len(U.REFERENT_CLASSES))
    long_ids, _ = words.ids(["go " * 100])
    assert long_ids.shape[1] == U.MAX_TOKENS


def test_minilm_layers_are_minilm_and_tuned_layers_start_as_its_top_ones():
    """`minilm_layer` filled from the pinned weights reproduces the sentence encoder (mean-pooled over
    all six layers); a text side that fine-tunes the top layer starts exactly where frozen MiniLM is."""
    from mapnav.robomap.text import TextEncoder

    texts = ["go behind the chair", "free space between the benches and more words than that"]
    words = U.WordPieces()
    x, pad = words(texts, frozen=6)
    keep = (~pad).float()[..., None]
    mine = torch.nn.functional.normalize((x * keep).sum(1) / keep.sum(1), dim=-1)
    ref = torch.nn.functional.normalize(torch.from_numpy(TextEncoder().encode(texts)), dim=-1)
    assert torch.allclose(mine, ref, atol=1e-4)
    side = U.TextSide(U.TextSideConfig(width=32, layers=1, heads=2, ff=64, minilm_layers=6, tuned_layers=1)).eval()
    side.init_tuned(words)
    below, pad5 = words(texts, frozen=side.cfg.frozen_layers)
    with torch.inference_mode():
        top = side.tuned[0](below, src_key_padding_mask=pad5)
    assert torch.allclose(top[~pad], x[~pad], atol=1e-4)
    with pytest.raises(ValueError):
        U.TextSide(U.TextSideConfig(minilm_layers=1, tuned_layers=2))
    with pytest.raises(ValueError):
        U.TextTrainConfig(minilm_layers=1, tuned_layers=2)


def test_short_training_learns_and_checkpoints_round_trip(tmp_path):
    cfg = U.TextTrainConfig(steps=60, batch_size=32, pool=600, val_samples=100, val_every=60, width=32, layers=1,
                            heads=2, ff=64, out=tmp_path / "t.safetensors")
    from mapnav.robomap.text_training import train_text_side

    model, metrics = train_text_side(cfg, progress=False)
    assert metrics["val"]["relation"] > 1.5 / len(U.RELATION_CLASSES)  # well above chance after 60 steps
    loaded, doc = U.load_text_side(tmp_path / "t.safetensors")
    assert doc["config"]["width"] == 32 and doc["meta"]["train_config"]["steps"] == 60
    emb, pad = U.WordPieces()(["go behind the chair"])
    with torch.inference_mode():
        a = model(emb, pad)[1]
        b = loaded(emb, pad)[1]
    assert torch.allclose(a, b, atol=0.05)  # fp16 storage
    (tmp_path / "t.json").write_text(json.dumps({**doc, "relations": ["at"]}))
    with pytest.raises(MapnavError, match="other relation"):
        U.load_text_side(tmp_path / "t.safetensors")


def test_shipped_text_side_understands_hand_written_phrasings():
    """A regression bar on instructions no template words: relation and referents both right."""
    und = U.TextUnderstanding()
    got = und.understand_many([t for t, _, _ in HAND_WRITTEN])
    right = [(u.relation, u.objects) == (r, o) for u, (_, r, o) in zip(got, HAND_WRITTEN)]
    wrong = [(t, u.describe()) for ok, u, (t, _, _) in zip(right, got, HAND_WRITTEN) if not ok]
    assert sum(right) / len(right) >= HAND_WRITTEN_BAR, wrong
    assert all(0.0 <= u.confidence <= 1.0 for u in got)
    assert und("go to the grand piano").relation == "absent"


def test_shipped_text_side_reads_val_phrasings():
    """A regression bar on VAL-template sentences (the split that chose the text side), per relation too."""
    und = U.TextUnderstanding()
    m = U.score(lambda pairs: und.understand_many([t for t, _ in pairs]), U.template_texts("val", 600, seed=3))
    assert m["relation"] >= VAL_RELATION_BAR and m["referent"] >= VAL_REFERENT_BAR, m
    assert min(v["relation"] for v in m["per_relation"].values()) >= 0.7, m["per_relation"]


def test_between_one_kind_fills_both_slots_with_it():
    und = U.TextUnderstanding()
    u = und("the spot flanked by the trees")  # the referent head leaves slot B "none" on this wording
    assert (u.relation, u.objects) == ("between", ("tree", "tree"))
    u = und("go between the chair and the table")  # two kinds named: each its own slot
    assert (u.relation, u.objects) == ("between", ("chair", "table"))


def test_shipped_text_side_is_pinned_and_named_in_its_card():
    from mapnav.robomap.model import read_pins

    assert U.SHIPPED_TEXT.is_file(), "the shipped text side is missing: mapnav train configs/train/text.yaml"
    pins = read_pins(U.SHIPPED_TEXT.parent)
    assert U.SHIPPED_TEXT.name in pins and U.SHIPPED_TEXT.with_suffix(".json").name in pins
    assert U.SHIPPED_TEXT.stat().st_size < 2_000_000


def test_grounders_understand():
    from mapnav.robomap.grounder import PointGrounder, RobomapGrounder

    g = RobomapGrounder()
    u = g.understand("go round the back of the tree")
    assert (u.relation, u.objects) == ("behind", ("tree",)) and 0 < u.confidence <= 1
    assert PointGrounder().understand("go round the back of the tree") == u
    with pytest.raises(MapnavError, match="empty"):
        g.understand("   ")


def test_the_spec_the_ground_side_reasons_about_keeps_the_distance_the_words_name():
    """`along` goals carry their "N metres" into the spec the ground stream is conditioned on (it was
    trained on the specs' distances); no distance named means the path's end."""
    from mapnav.robomap.grounder import RobomapGrounder
    from mapnav.tasks.phrasings import spoken_distance

    g = RobomapGrounder(ground_stream=False, calibrated=False)
    for text, distance in (("walk 4 m along the trail", 4.0), ("proceed 2.5 metres down the path", 2.5),
                           ("go forward 5 meters on the track", 5.0), ("go to the end of the path", None)):
        spec = g.spec_for(text)
        assert spec is not None and spec.relation == "along" and spec.distance == distance, (text, spec)
    assert spoken_distance("near the chair") is None and g.spec_for("near the chair").distance is None


def test_shipped_conditioning_was_chosen_on_val_and_holds_its_refusal_bounds():
    """The image model hears the understood goal's canonical TRAIN wording: chosen on val against the
    words as said, with the refusal threshold calibrated on val for it."""
    from mapnav.robomap.grounder import RobomapGrounder

    g = RobomapGrounder()
    cond = g.conditioning
    assert cond is not None, "the shipped text side carries no conditioning calibrated for the shipped model"
    scores = cond["val_peak_in_region"]
    assert scores[f"{cond['chosen']:g}"] > scores["as_worded"]
    assert cond["calibration"]["calibration_false_refusal"] <= 0.10
    assert cond["calibration"]["calibration_refusal_accuracy"] >= 0.90
    assert g.peak_refuse_threshold == cond["refuse_threshold"]  # the image peak's; robomap's own is calibrated
    assert g.conditioning_text("the near side of the bench") == "go in front of the bench"
    assert g.conditioning_text("go to the grand piano") == "go to the grand piano"  # absent: the words as said
    plain = RobomapGrounder(conditioning=False)
    assert plain.conditioning is None and plain.conditioning_text("the near side of the bench") == (
        "the near side of the bench")
    assert plain.peak_refuse_threshold == plain.checkpoint["meta"]["refuse_threshold"]


def test_oracle_understands_its_spec():
    from mapnav.grounding import make_grounder
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    world = load_world("sweepers")
    with SimEnv(world) as env:
        env.reset()
        o = make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe)
        assert o.understand("free space between the sweepers") == Understanding("between", ("sweeper", "sweeper"), 1.0)
        pinned = make_grounder("oracle", world=world, start=env.pose, frame_source=env.observe,
                               spec=spec("behind", "sweeper_left"))
        assert pinned.understand("anything at all").describe() == "behind(sweeper) 1.00"


def test_conditioning_text_rewords_only_what_it_is_sure_of():
    from mapnav.tasks.phrasings import canonical_wording

    near_side = "the near side of the chair"
    sure = Understanding("in_front_of", ("chair",), 0.95)
    assert U.conditioning_text(sure, near_side, 0.6) == canonical_wording(spec("in_front_of", "chair"))
    assert U.conditioning_text(sure, near_side, 0.99) == near_side  # not sure enough: the words as said
    assert U.conditioning_text(Understanding("absent", (), 0.99), "go to the piano", 0.0) == "go to the piano"
    assert U.conditioning_text(Understanding("free_space_in", ("chair",), 0.99), "x y", 0.0) == "x y"  # no such spec
    assert U.conditioning_text(Understanding("between", ("chair", "none"), 0.99), "x y", 0.0) == "x y"
    along = U.spec_of(Understanding("along", ("path",), 0.9), "drive 4.5 metres down the trail")
    assert along == spec("along", "path", distance=4.5)
    assert U.spec_of(Understanding("along", ("path",), 0.9), "follow the trail").distance is None
    assert U.conditioning_for({"meta": {}}, U.SHIPPED_TEXT) is None
