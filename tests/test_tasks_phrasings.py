"""Instruction templates: all three splits parse back to their spec, splits are disjoint and sized."""

import numpy as np
import pytest

from mapnav.sim.categories import ABSENT_NOUNS, CATEGORIES
from mapnav.tasks.phrasings import (
    FAMILIES, PATH_WORDS, SPLITS, TEST, TRAIN, VAL, all_templates, family_of, match, normalise, parse, phrase, plural_words, pluralise,
    recombined_templates, rephrase, singular_words, split_of,
)
from mapnav.tasks.spec import RELATIONS, GoalSpec

OBJECT_FAMILIES = ["at", "near", "left_of", "right_of", "in_front_of", "behind", "nearest", "farthest"]


def spec(relation, *objects, distance=None):
    return GoalSpec(relation=relation, objects=list(objects), distance=distance)


def test_named_examples_parse():
    assert parse("free space between the sweepers") == spec("between", "sweeper", "sweeper")
    assert parse("go to the grand piano") == spec("at", "grand_piano")
    assert parse("  The GAP between the two sweepers!! ") == spec("between", "sweeper", "sweeper")
    assert parse("Park yourself between the benches.") == spec("between", "bench", "bench")
    assert parse("go to the chair") == spec("at", "chair")
    assert parse("the cone in the distance") == spec("farthest", "cone")
    assert parse("follow the path") == spec("along", "path")
    assert parse("follow the curve") == spec("along", "path")
    assert parse("go 5 metres along the path") == spec("along", "path", distance=5.0)
    assert parse("Go 2.5 m along the trail.") == spec("along", "path", distance=2.5)
    assert parse("the open floor on the rug") == spec("free_space_in", "rug")
    assert parse("move to the trash can's left") == spec("left_of", "trash_can")
    assert parse("free space between the chair and the table") == spec("between", "chair", "table")
    assert parse("the gap between the two patches of grass") == spec("between", "lawn", "lawn")


def test_unknown_wording_does_not_parse():
    for text in ["", "do a little dance", "go to the spaceship", "stand on the chair", "free space between the chair",
                 "go -3 metres along the path"]:
        assert parse(text) is None, text


def test_splits_are_disjoint_and_sized():
    assert set(FAMILIES) == set(TRAIN) == set(VAL) == set(TEST)
    per_relation: dict[str, int] = {}
    for family, (relation, templates) in FAMILIES.items():
        train, test = set(TRAIN[family]), set(TEST[family])
        assert not train & test and train | test == set(templates) and len(set(templates)) == len(templates)
        assert 0.2 <= len(test) / len(templates) <= 0.4, family
        assert len(VAL[family]) >= 3, family
        per_relation[relation] = per_relation.get(relation, 0) + len(templates)
    assert set(per_relation) == set(RELATIONS)
    assert min(per_relation.values()) >= 6
    # disjoint as normalised strings, across families too
    norm = {name: {normalise(t) for ts in table.values() for t in ts} for name, table in SPLITS.items()}
    assert not norm["train"] & norm["val"] and not norm["train"] & norm["test"] and not norm["val"] & norm["test"]
    assert sum(len(v) for v in norm.values()) == len(all_templates())


def test_each_split_words_only_its_own_texts():
    """A filled template of one split is never read as another split's: val and test stay unseen."""
    rng = np.random.default_rng(0)
    for family, _ in all_templates():
        for split in SPLITS:
            for t in SPLITS[split][family]:
                for name in ["chair", "trash_can", "lawn"]:
                    w = singular_words(name)[-1]
                    text = t.format(obj=w, objs=plural_words(name)[0], a=w, b="table", path="trail", d="3",
                                    unit="m")
                    got = split_of(text)
                    assert got in (split, None), (text, got, split)
    assert split_of(phrase(GoalSpec(relation="behind", objects=["chair"]), rng, "val")) == "val"


def _fill(template: str, **slots) -> str:
    return template.format(**{k: v for k, v in slots.items() if "{" + k + "}" in template})


@pytest.mark.parametrize("split", ["train", "val", "test"])
def test_every_template_round_trips(split):
    table = SPLITS[split]
    names = ["sweeper", "bench", "box", "trash_can", "shelf", "grand_piano"]
    n = 0
    for family in OBJECT_FAMILIES:
        for t in table[family]:
            for name in names:
                for word in singular_words(name):
                    assert parse(_fill(t, obj=word)) == spec(family, name), (t, word)
                    n += 1
    for t in table["between_same"]:
        for name in names:
            for word in plural_words(name):
                assert parse(_fill(t, objs=word)) == spec("between", name, name), (t, word)
                n += 1
    for t in table["between_pair"]:
        for a, b in [("chair", "table"), ("sofa", "plant"), ("trash_can", "fountain")]:
            for wa, wb in zip(singular_words(a), singular_words(b)):
                assert parse(_fill(t, a=wa, b=wb)) == spec("between", a, b), t
                n += 1
    for t in table["free_space_area"]:
        for name in ["rug", "lawn"]:
            for word in singular_words(name):
                assert parse(_fill(t, obj=word)) == spec("free_space_in", name), (t, word)
                n += 1
    for t in table["free_space_room"]:
        assert parse(t) == spec("free_space_in", "room"), t
    for t in table["along_end"]:
        for word in PATH_WORDS:
            assert parse(_fill(t, path=word)) == spec("along", "path"), t
    for t in table["along_distance"]:
        for d, unit in [(5.0, "metres"), (2.5, "m"), (12.0, "meters")]:
            assert parse(_fill(t, path="path", d=f"{d:g}", unit=unit)) == spec("along", "path", distance=d), t
    assert n > (300 if split != "val" else 150)


@pytest.mark.parametrize("split", ["train", "val", "test"])
def test_phrase_uses_its_split_and_parses_back(split):
    rng = np.random.default_rng(7)
    table = SPLITS[split]
    specs = [spec("at", "chair"), spec("near", "tree"), spec("between", "sweeper", "sweeper"),
             spec("between", "chair", "table"), spec("left_of", "sofa"), spec("right_of", "cone"),
             spec("in_front_of", "bench"), spec("behind", "lamp_post"), spec("nearest", "cone"),
             spec("farthest", "hydrant"), spec("along", "path", distance=4.0), spec("along", "path"),
             spec("free_space_in", "rug"), spec("free_space_in", "room"), spec("at", "refrigerator"),
             spec("between", "dog", "dog")]
    for s in specs:
        family = family_of(s)
        seen = set()
        templates = set()
        for _ in range(12):
            text = phrase(s, rng, split)
            found = match(text)
            assert found is not None and found[0] == s, (s, text)
            assert found[1] in table[family] and split_of(text) == split, (text, found[1])
            seen.add(text)
            templates.add(found[1])
        assert len(seen) >= 3 and len(templates) >= 2, (s, seen)  # varied wording
    # deterministic for a seed
    assert phrase(specs[2], np.random.default_rng(3), "train") == phrase(specs[2], np.random.default_rng(3), "train")
    # instance ids are phrased by their category
    assert parse(phrase(spec("at", "sweeper_left"), rng, "train")) == spec("at", "sweeper")


def test_nouns_and_plurals():
    assert pluralise("bench") == "benches" and pluralise("patch of grass") == "patches of grass"
    assert pluralise("grand piano") == "grand pianos" and pluralise("box") == "boxes"
    assert plural_words("shelf") == ("shelves", "bookshelves", "shelving units")
    # every category word and absent noun is recognised in a noun slot
    for name, c in CATEGORIES.items():
        for w in c.words:
            assert parse(f"go near the {w}") == spec("near", name), w
    for noun in ABSENT_NOUNS:
        assert parse(f"go to the {noun}") == spec("at", noun.replace(" ", "_")), noun


def test_rewordings_come_from_train_templates_and_never_reproduce_a_template():
    known = {normalise(t) for _, t in all_templates()}
    made = recombined_templates()
    assert set(made) == set(FAMILIES)
    for family, templates in made.items():
        assert len(templates) >= 8, family
        for t in templates:
            assert normalise(t) not in known, t
            assert not t.startswith("position"), t  # only TEST templates open with "position yourself"
    assert "park behind the {obj}" not in made["behind"] and "go behind the {obj}" not in made["behind"]
    assert "drive in front of the {obj}" in made["in_front_of"]
    assert "go to the space behind the {obj}" in made["behind"]


def test_rephrase_keeps_the_spec_words():
    rng = np.random.default_rng(0)
    for s in [spec("in_front_of", "chair"), spec("between", "chair", "table"), spec("along", "path", distance=3.0),
              spec("free_space_in", "room"), spec("between", "bench", "bench")]:
        for _ in range(10):
            text = rephrase(s, rng)
            assert "{" not in text and split_of(text) not in ("val", "test"), text
            if s.relation == "along" and s.distance is not None:
                assert "3" in text


def test_canonical_wording_is_a_train_phrasing_of_the_spec():
    from mapnav.tasks.phrasings import canonical_wording

    for s in [spec("at", "chair"), spec("between", "sweeper", "sweeper"), spec("between", "chair", "table"),
              spec("behind", "trash_can"), spec("along", "path", distance=2.5), spec("along", "path"),
              spec("free_space_in", "rug"), spec("free_space_in", "room"), spec("farthest", "cone"),
              spec("along", "path", distance=1.0)]:
        text = canonical_wording(s)
        assert parse(text) == s and split_of(text) == "train", (s, text)
    assert canonical_wording(spec("behind", "trash_can")) == canonical_wording(spec("behind", "trash_can"))
