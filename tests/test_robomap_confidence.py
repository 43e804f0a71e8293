"""The robomap grounder's calibrated confidence: the evidence it is made of, the per-relation scale,
fitting on val samples, and the shipped calibration on a real frame."""

from __future__ import annotations

import json

import numpy as np
import pytest

from mapnav.grounding import Understanding
from mapnav.robomap.confidence import (ConfidenceCalibration, choose_calibration, evidence, fit_calibration,
                                       load_calibration, referent_presence, save_calibration)
from mapnav.tasks.spec import GoalSpec


def _peaks(**values):
    return lambda cat: values[cat]


def test_referents_presence_is_the_least_seen_named_object_and_the_room_is_always_there():
    spec = GoalSpec(relation="between", objects=["chair", "sofa"])
    assert referent_presence(spec, _peaks(chair=0.8, sofa=0.3)) == pytest.approx(0.3)
    assert referent_presence(GoalSpec(relation="near", objects=["chair_2"]), _peaks(chair=0.7)) == pytest.approx(0.7)
    assert referent_presence(GoalSpec(relation="free_space_in", objects=["room"]), _peaks()) == 1.0
    # a name with no object heatmap (an absent noun, a path) gives no evidence: the instruction decides
    assert referent_presence(GoalSpec(relation="near", objects=["grand_piano"]), _peaks()) is None
    assert referent_presence(GoalSpec(relation="between", objects=["chair", "grand_piano"]), _peaks(chair=0.9)) is None
    assert referent_presence(GoalSpec(relation="along", objects=["path"], distance=4.0), _peaks()) is None
    assert referent_presence(None, _peaks()) is None
    assert evidence(0.2, 0.7) == pytest.approx(0.7) and evidence(0.6, None) == pytest.approx(0.6)
    assert evidence(0.9, 0.4) == pytest.approx(0.9)


def test_the_evidence_rules_and_the_absent_reading():
    assert evidence(0.9, 0.4, "referents") == pytest.approx(0.4)  # the referent decides where there is one
    assert evidence(0.6, None, "referents") == pytest.approx(0.6)  # else the instruction's peak
    cal = ConfidenceCalibration(refuse_threshold=0.5, evidence_rule="referents", absent_refuses=True)
    sure, unsure = Understanding("absent", (), 0.99), Understanding("absent", (), 0.6)
    assert cal.evidence(0.8, None, sure) == 0.0  # the text side is sure the words name nothing a world has
    assert cal.evidence(0.8, None, unsure) == pytest.approx(0.8)  # not sure: the image decides
    assert cal.evidence(0.8, 0.3, Understanding("near", ("chair",), 0.99)) == pytest.approx(0.3)
    assert ConfidenceCalibration(refuse_threshold=0.5).evidence(0.8, None, sure) == pytest.approx(0.8)


def test_val_chooses_the_rule_that_refuses_best():
    """Absent targets whose instruction peak is high but whose referent is dark ("near the hydrant"
    lights the street), and absent nouns the text side reads as such: val picks the referents rule with
    the absent reading, and reports every rule's figures."""
    rng = np.random.default_rng(1)
    near, absent = Understanding("near", ("hydrant",), 0.99), Understanding("absent", (), 0.99)
    rows = ([(True, float(p), float(q), near) for p, q in zip(rng.uniform(0.4, 1.0, 300), rng.uniform(0.6, 1.0, 300))]
            + [(False, float(p), float(q), near) for p, q in zip(rng.uniform(0.6, 1.0, 60), rng.uniform(0.0, 0.4, 60))]
            + [(False, float(p), None, absent) for p in rng.uniform(0.5, 1.0, 60)])
    cal, fig, rules = choose_calibration(rows, bound=0.08)
    assert cal.evidence_rule == "referents" and cal.absent_refuses
    assert set(rules) == {"larger", "larger+absent", "referents", "referents+absent"}
    assert fig["refusal_accuracy"] == 1.0 and fig["false_refusal"] <= 0.08 + 1e-9
    assert rules["larger"]["refusal_accuracy"] < 0.6 < rules["referents"]["refusal_accuracy"] < 1.0
    # where the instruction's peak tells present from absent and the referents' presence does not, the
    # larger of the two stays
    peaks = [(True, float(e), float(q), near) for e, q in zip(rng.uniform(0.5, 1.0, 300), rng.uniform(0.0, 0.3, 300))] + \
        [(False, float(e), float(q), near) for e, q in zip(rng.uniform(0.0, 0.4, 60), rng.uniform(0.0, 0.3, 60))]
    cal, fig, _ = choose_calibration(peaks)
    assert cal.evidence_rule == "larger" and fig["refusal_accuracy"] == 1.0
    # a recipe that names its candidates gets one of them
    cal, _, named = choose_calibration(rows, rules=["larger", "larger+absent"])
    assert cal.evidence_rule == "larger" and cal.absent_refuses and set(named) == {"larger", "larger+absent"}


def test_a_relation_with_its_own_scale_is_stretched_onto_the_threshold_and_no_other_is_touched():
    cal = ConfidenceCalibration(refuse_threshold=0.6, relation_thresholds={"along": 0.05})
    along = Understanding("along", ("path",), 0.99)
    xs = np.linspace(0.0, 1.0, 101)
    ys = [cal.confidence(float(x), along) for x in xs]
    assert ys[0] == 0.0 and ys[-1] == pytest.approx(1.0) and np.all(np.diff(ys) >= 0)
    assert cal.confidence(0.05, along) == pytest.approx(0.6)  # the relation's quantile lands on the threshold
    assert cal.confidence(0.04, along) < 0.6 < cal.confidence(0.06, along)
    for u in (Understanding("near", ("chair",), 0.99), Understanding("along", ("path",), 0.5),
              Understanding("absent", (), 0.99), Understanding(None, (), 0.0)):
        assert cal.confidence(0.3, u) == pytest.approx(0.3)  # another relation, an unsure text side, absent


def test_fitting_takes_the_thresholds_at_the_bound_on_present_samples():
    rng = np.random.default_rng(0)
    near, along = Understanding("near", ("chair",), 0.99), Understanding("along", ("path",), 0.99)
    rows = ([(True, float(e), near) for e in rng.uniform(0.5, 1.0, 400)]
            + [(True, float(e), along) for e in rng.uniform(0.0, 0.3, 20)]
            + [(False, float(e), near) for e in rng.uniform(0.0, 0.45, 100)])
    cal, fig = fit_calibration(rows, bound=0.08)
    present = [e for p, e, _ in rows if p]
    assert cal.refuse_threshold == pytest.approx(np.quantile(present, 0.08), abs=1e-3)
    assert set(cal.relation_thresholds) == {"along"}
    assert cal.relation_thresholds["along"] == pytest.approx(np.quantile([e for p, e, u in rows if u is along], 0.08),
                                                             abs=1e-3)
    assert fig["false_refusal"] <= 0.08 + 1e-9 and fig["false_refusal_per_relation"]["along"] <= 2 / 20
    assert fig["refusal_accuracy"] == 1.0  # every absent evidence lies below the threshold
    # without a scale of its own, a threshold on the pooled evidence refuses most "along" goals
    pooled = ConfidenceCalibration(refuse_threshold=cal.refuse_threshold)
    assert np.mean([pooled.confidence(e, along) < pooled.refuse_threshold for p, e, u in rows if u is along]) > 0.5


def test_a_calibration_fitted_with_other_weights_is_not_used(tmp_path):
    path = tmp_path / "c.json"
    cal = ConfidenceCalibration(refuse_threshold=0.5)
    save_calibration({"format": "mapnav-confidence", "version": 1, "calibration": cal.model_dump(),
                      "image_sha256": "a", "text_side_sha256": "b"}, path)
    assert load_calibration(path, {"image_sha256": "a", "text_side_sha256": "b"}) == cal
    assert load_calibration(path, {"image_sha256": "x", "text_side_sha256": "b"}) is None
    assert load_calibration(tmp_path / "missing.json", {}) is None
    path.write_text(json.dumps({"format": "something else"}))
    from mapnav.errors import MapnavError

    with pytest.raises(MapnavError, match="not a mapnav-confidence calibration"):
        load_calibration(path, {})


def test_the_confidence_config_is_recognised_and_validated(tmp_path):
    from mapnav.errors import MapnavError
    from mapnav.robomap.confidence import load_confidence_config
    from mapnav.robomap.train import config_kind

    good = tmp_path / "c.yaml"
    good.write_text("kind: confidence\nval_data: [a, b]\nbound: 0.05\n")
    assert config_kind(good) == "confidence" and load_confidence_config(good).bound == 0.05
    bad = tmp_path / "b.yaml"
    bad.write_text("kind: confidence\nval_data: [a]\nbound: 1.5\n")
    with pytest.raises(MapnavError, match="bound"):
        load_confidence_config(bad)
    bad.write_text("kind: confidence\nval_data: [a]\nrules: [largest]\n")
    with pytest.raises(MapnavError, match="rules"):
        load_confidence_config(bad)


@pytest.fixture(scope="module")
def sweepers_frame():
    from mapnav.sim.env import SimEnv
    from mapnav.sim.catalogue import load_world

    with SimEnv(load_world("sweepers")) as env:
        env.reset()
        yield env.observe()


def test_the_shipped_robomap_is_calibrated_and_its_confidence_is_the_evidence_it_sees(sweepers_frame):
    """The default grounder loads the shipped calibration (fails, not skips, without it); its heatmap's
    confidence is the calibrated evidence, which the ground heatmap's height and the refusal threshold
    share; the baselines keep the peak and the image model's own threshold."""
    from mapnav.grounding import make_grounder
    from mapnav.robomap.confidence import SHIPPED_CONFIDENCE
    from mapnav.robomap.grounder import object_text

    assert SHIPPED_CONFIDENCE.is_file(), f"the shipped confidence calibration is missing: {SHIPPED_CONFIDENCE}"
    g = make_grounder("robomap")
    assert g.calibration is not None, "the shipped calibration does not match the shipped weights: refit it"
    assert g.refuse_threshold == pytest.approx(g.calibration.refuse_threshold)
    text = "free space between the sweepers"
    heat = g.predict(sweepers_frame, text)
    peak = float(g.heatmap_224(sweepers_frame.rgb, text).max())
    sweeper = float(g.heatmap_224(sweepers_frame.rgb, object_text("sweeper")).max())
    understood = g.understand(text)
    expected = g.calibration.confidence(g.calibration.evidence(peak, sweeper, understood), understood)
    assert heat.confidence == pytest.approx(expected)
    assert heat.confidence >= g.refuse_threshold  # two sweepers in plain view: not refused
    assert float(g.predict_ground(sweepers_frame, text).values.max()) == pytest.approx(heat.confidence, abs=1e-4)
    assert g.predict(sweepers_frame, "go to the grand piano").confidence < g.refuse_threshold
    for name in ("robomap-image", "point", "composed"):
        other = make_grounder(name)
        assert other.refuse_threshold == pytest.approx(g.peak_refuse_threshold)
        h = other.predict(sweepers_frame, text)
        assert h.confidence == pytest.approx(float(h.values.max()))
