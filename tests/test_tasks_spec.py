"""GoalSpec validation: relations, arity, object names, distance; one clear message per mistake."""

import pytest
from pydantic import ValidationError

from mapnav.errors import MapnavError
from mapnav.tasks.regions import EVALUATORS
from mapnav.tasks.spec import RELATIONS, GoalSpec, category_of, goal_spec_from_data


def test_valid_specs():
    assert GoalSpec(relation="between", objects=["sweeper", "sweeper"]).objects == ["sweeper", "sweeper"]
    assert GoalSpec(relation="at", objects=["sweeper_2"]).objects == ["sweeper_2"]
    assert GoalSpec(relation="at", objects=["grand_piano"]).names_absent()
    assert GoalSpec(relation="along", objects=["path"], distance=5.0).distance == 5.0
    assert GoalSpec(relation="along", objects=["river_walk"]).distance is None
    assert GoalSpec(relation="free_space_in", objects=["room"]).objects == ["room"]
    assert GoalSpec(relation="free_space_in", objects=["rug_1"]).objects == ["rug_1"]
    assert category_of("trash_can_3") == "trash_can" and category_of("lamp_post") == "lamp_post"
    assert category_of("piano") is None


def test_every_relation_has_an_evaluator():
    assert set(RELATIONS) == set(EVALUATORS)
    assert {"at", "near", "between", "left_of", "right_of", "in_front_of", "behind", "nearest", "farthest",
            "along", "free_space_in"} <= set(RELATIONS)


@pytest.mark.parametrize(
    "data, field, words",
    [
        ({"relation": "under", "objects": ["chair"]}, "relation", ["unknown relation 'under'", "between", "free_space_in"]),
        ({"relation": "between", "objects": ["sweeper"]}, "objects", ["between takes 2 object(s), got 1"]),
        ({"relation": "at", "objects": ["chair", "table"]}, "objects", ["at takes 1"]),
        ({"relation": "at", "objects": ["spaceship"]}, "objects", ["unknown object 'spaceship'", "grand_piano"]),
        ({"relation": "at", "objects": ["Sweeper"]}, "objects", ["unknown object 'Sweeper'"]),
        ({"relation": "nearest", "objects": ["cone_2"]}, "objects", ["use 'cone'"]),
        ({"relation": "free_space_in", "objects": ["chair"]}, "objects", ["flat area", "rug"]),
        ({"relation": "at", "objects": ["chair"], "distance": 2.0}, "distance", ["only 'along'"]),
        ({"relation": "along", "objects": ["path"], "distance": -1.0}, "distance", [">= 0"]),
        ({"relation": "at", "objects": ["chair"], "colour": "red"}, "colour", ["unknown key"]),
    ],
)
def test_bad_specs_name_the_field(data, field, words):
    with pytest.raises(ValidationError):
        GoalSpec.model_validate(data)
    with pytest.raises(MapnavError) as exc:
        goal_spec_from_data(data, source="episodes.yaml: e1")
    msg = str(exc.value)
    assert msg.startswith("episodes.yaml: e1: ") and field in msg and "\n" not in msg
    for w in words:
        assert w in msg, msg


def test_frozen():
    s = GoalSpec(relation="at", objects=["chair"])
    with pytest.raises(ValidationError):
        s.relation = "near"
