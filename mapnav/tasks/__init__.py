"""Tasks: goal specs (what to reach), their ground-truth regions, pixel masks, and the phrasings.

spec.GoalSpec -> regions.evaluate(spec, world, start) -> Region (world metres)
              -> masks.region_mask(region, frame) -> bool [H, W] (training labels, metrics, oracle)
phrasings.phrase / parse map specs to and from instruction text.
"""

from mapnav.tasks.spec import RELATIONS, GoalSpec, goal_spec_from_data

__all__ = ["RELATIONS", "GoalSpec", "goal_spec_from_data"]
