"""The training grammar: deterministic, rich (>= 300 phrasings per relation), never a VAL or TEST phrasing."""

import numpy as np

from mapnav.tasks import grammar
from mapnav.tasks.phrasings import FAMILIES, SPLITS, normalise, split_of
from mapnav.tasks.spec import RELATIONS, GoalSpec


def spec(relation, *objects, distance=None):
    return GoalSpec(relation=relation, objects=list(objects), distance=distance)


def test_deterministic_per_seed():
    assert grammar.sample(200, seed=3) == grammar.sample(200, seed=3)
    assert grammar.sample(200, seed=3) != grammar.sample(200, seed=4)
    a = [grammar.say(spec("behind", "chair"), np.random.default_rng(5)) for _ in range(3)]
    assert len(set(a)) == 1


def test_at_least_300_distinct_training_phrasings_per_relation():
    rng = np.random.default_rng(0)
    per: dict[str, set[str]] = {}
    for family, (relation, _) in FAMILIES.items():
        made = per.setdefault(relation, set())
        for _ in range(1500):
            made.add(grammar.template(family, rng))
    assert set(per) == set(RELATIONS)
    assert min(len(v) for v in per.values()) >= 300, {k: len(v) for k, v in per.items()}


def test_never_a_val_or_test_template():
    """Compared as normalised strings: the grammar's templates (canonical slots) and its filled texts."""
    forbidden = {normalise(t) for split in ("val", "test") for ts in SPLITS[split].values() for t in ts}
    for family in FAMILIES:
        cores = grammar.core_templates(family)
        assert cores and not {grammar.canonical(t) for t in cores} & forbidden, family
    for text, s in grammar.sample(2000, seed=1):
        assert split_of(text) not in ("val", "test"), text
        assert "{" not in text and "  " not in text, text
    rng = np.random.default_rng(2)
    for family in FAMILIES:
        for _ in range(300):
            assert grammar.canonical(grammar.template(family, rng)) not in forbidden


def test_the_pairs_and_words_the_issue_names_are_there():
    rng = np.random.default_rng(0)
    texts = {f: " | ".join(grammar.template(f, rng) for _ in range(4000)) for f in
             ("in_front_of", "behind", "left_of", "right_of", "nearest", "farthest", "near", "at")}
    for word in ("near side", "this side", "in front of", "ahead of", "before"):
        assert word in texts["in_front_of"], word
    for word in ("far side", "the other side", "behind", "beyond", "past", "at the back of"):
        assert word in texts["behind"], word
    assert "{poss} left" in texts["left_of"] and "to the left of" in texts["left_of"]
    assert "{poss} right" in texts["right_of"]
    for word in ("nearest", "closest"):
        assert word in texts["nearest"]
    for word in ("farthest", "furthest"):
        assert word in texts["farthest"]
    for word in ("beside", "by", "next to", "around"):
        assert word in texts["near"], word
    for word in ("could you", "please", "i'd like you to", "take me", "head", "drive"):
        assert word in texts["at"] + texts["behind"], word
    for word in ("just ", "right ", "somewhere "):
        assert word in texts["behind"], word


def test_nouns_determiners_colours_plurals_and_absent_targets():
    pairs = grammar.sample(3000, seed=0)
    texts = " | ".join(t for t, _ in pairs)
    assert "red chair" in texts and "orange" in texts  # colour from the category's colour
    assert " that " in texts and " this " in texts
    assert any(s.relation == "between" and s.objects[0] == s.objects[1] and "benches" in t for t, s in pairs)
    absent = [(t, s) for t, s in pairs if s.names_absent()]
    assert 0.08 < len(absent) / len(pairs) < 0.25
    assert {s.relation for _, s in absent} >= {"at", "behind", "left_of", "nearest"}
    assert grammar.colour_word("cone") == "orange" and grammar.colour_word("chair") == "red"
