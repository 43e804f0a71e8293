"""A compositional training grammar: thousands of ways people word each goal spec, for training only.

Why: a model trained on ~7 templates per relation ties a goal to whole templates, and the frozen
sentence encoder does not bridge new words ("the near side of the chair" lies next to "the far side
of the chair"). The grammar composes, per template family, relation phrases written from general
English usage (the pairs that must be told apart: near side / far side, this side / the other side,
in front / behind, left / right, nearest / farthest, closest / furthest; and words such as ahead of,
beyond, past, at the back of, beside, by, next to, around) with openers (go, drive, head, take me),
politeness (could you, please, I'd like you to), fillers (just, right, somewhere), determiners (the,
that, this), colour adjectives from each category's colour, every category word and plural, and
word-order variants ("to the left of the chair" / "the chair's left"). Superlatives come before the
noun, after it and as plain adjectives ("the nearby chair", "the chair in the back", "the rear
chair": the noun first tells nearest / farthest from near / behind); between is also worded by what
separates or divides the spot; place nouns include the ones that also word free space ("the free
space to the left of ...").

Templates carry slots: `{np}` a noun phrase (determiner, optional colour, a category word), `{n}` a
bare noun (optional colour + word, after a superlative or a numeral), `{np_a}`/`{np_b}` two noun
phrases, `{ns}` a plural noun, `{poss}` a possessive noun phrase, `{path}`, `{d} {unit}`. A
template's canonical form (`{np}` -> "the {obj}", ...) is compared, as a normalised string, with
every VAL and TEST template of `mapnav.tasks.phrasings`: a template that matches one is never made.
Deterministic per seed (numpy Generator). Absent nouns fill noun slots exactly like categories, so
absent-target phrasings come from the same grammar.
"""

from __future__ import annotations

import re
from functools import cache

import numpy as np

from mapnav.sim.categories import CATEGORIES
from mapnav.tasks.phrasings import (
    PATH_WORDS, SPLITS, UNITS, family_of, normalise, plural_words, singular_words, split_of,
)
from mapnav.tasks.spec import ANY_PATH, ROOM, GoalSpec, category_of

# ---- the lexicon ---------------------------------------------------------------------------------

# Prepositional phrases naming a place relative to the object(s), per family.
PLACES: dict[str, tuple[str, ...]] = {
    "near": (
        "near {np}", "close to {np}", "next to {np}", "beside {np}", "by {np}", "around {np}", "near to {np}",
        "close by {np}", "in the vicinity of {np}", "not far from {np}", "somewhere near {np}",
        "in the area around {np}", "within a metre of {np}", "alongside {np}", "in the neighbourhood of {np}",
    ),
    "between_same": (
        "between {the} {ns}", "between {the} two {ns}", "between both {ns}", "in between {the} {ns}",
        "in between {the} two {ns}", "halfway between {the} {ns}", "midway between {the} two {ns}",
        "in the gap between {the} {ns}", "in the space between {the} two {ns}", "right between {the} {ns}",
        "in the middle between {the} {ns}", "in the opening between {the} two {ns}",
        "in the middle of {the} two {ns}", "in the centre between {the} {ns}", "at the midpoint between {the} {ns}",
        "in the gap separating {the} two {ns}", "in the space separating {the} {ns}",
        "separating {the} {ns}", "dividing {the} two {ns}", "in the space dividing {the} {ns}",
        "in the gap that separates {the} two {ns}", "in the stretch of floor between {the} {ns}",
    ),
    "between_pair": (
        "between {np_a} and {np_b}", "in between {np_a} and {np_b}", "halfway between {np_a} and {np_b}",
        "midway between {np_a} and {np_b}", "in the gap between {np_a} and {np_b}",
        "in the space between {np_a} and {np_b}", "right between {np_a} and {np_b}",
        "in the middle between {np_a} and {np_b}", "in the opening between {np_a} and {np_b}",
        "in the centre between {np_a} and {np_b}", "at the midpoint between {np_a} and {np_b}",
        "in the gap separating {np_a} and {np_b}", "in the middle of {np_a} and {np_b}",
        "separating {np_a} from {np_b}", "dividing {np_a} from {np_b}", "in the gap separating {np_a} from {np_b}",
        "in the space dividing {np_a} and {np_b}", "in the gap that separates {np_a} and {np_b}",
        "in the stretch of floor between {np_a} and {np_b}",
    ),
    "left_of": (
        "to the left of {np}", "left of {np}", "on the left of {np}", "on the left side of {np}",
        "on the left-hand side of {np}", "to the left-hand side of {np}", "at the left of {np}",
        "to the left side of {np}", "on {poss} left", "to {poss} left", "on {poss} left side",
        "on {poss} left-hand side", "just to the left of {np}", "off to the left of {np}",
        "at {poss} left-hand side",
    ),
    "right_of": (
        "to the right of {np}", "right of {np}", "on the right of {np}", "on the right side of {np}",
        "on the right-hand side of {np}", "to the right-hand side of {np}", "at the right of {np}",
        "to the right side of {np}", "on {poss} right", "to {poss} right", "on {poss} right side",
        "on {poss} right-hand side", "just to the right of {np}", "off to the right of {np}",
        "at {poss} right-hand side",
    ),
    "in_front_of": (
        "in front of {np}", "before {np}", "ahead of {np}", "on the near side of {np}", "on this side of {np}",
        "on your side of {np}", "at the front of {np}", "on the side of {np} facing you",
        "on the side of {np} nearest you", "on the side of {np} closest to you", "on {poss} near side",
        "at {poss} front", "on the front side of {np}", "just short of {np}", "on the nearer side of {np}",
        "facing {np}", "out in front of {np}", "on the closer side of {np}",
    ),
    "behind": (
        "behind {np}", "at the back of {np}", "round the back of {np}", "around the back of {np}", "beyond {np}",
        "past {np}", "on the far side of {np}", "on the other side of {np}", "to the rear of {np}",
        "at the rear of {np}", "on the side of {np} away from you", "on the side of {np} farthest from you",
        "on the opposite side of {np}", "on {poss} far side", "at {poss} back", "on the back side of {np}",
        "on the farther side of {np}", "just past {np}", "out behind {np}", "on the further side of {np}",
    ),
    "free_space_area": (
        "on {np}", "onto {np}", "on top of {np}", "in the middle of {np}", "on an open part of {np}",
        "on a free patch of {np}", "on a clear part of {np}", "out on {np}", "over on {np}",
        "on an empty bit of {np}",
    ),
}

# Noun phrases naming the goal object itself (at, nearest, farthest): "go to" + these, or bare.
OBJECTS: dict[str, tuple[str, ...]] = {
    "at": (
        "{np}", "{np} over there", "{np} you can see", "{np} in view", "{np} here",
    ),
    "nearest": (
        "the nearest {n}", "the closest {n}", "the {n} nearest you", "the {n} closest to you",
        "the {n} nearest to you", "the nearest of {the} {ns}", "the closest of {the} {ns}",
        "the {n} that is nearest", "the {n} that is closest", "whichever {n} is nearest",
        "whichever {n} is closest", "the near {n}", "the nearer {n}", "the {n} closest to the robot",
        "the {n} nearest the robot", "the {n} right by you", "the {n} closest by", "the {n} that is nearest to you",
        "the {n} closest to where you are", "the nearest one of {the} {ns}",
        "the nearby {n}", "the {n} nearby", "the {n} close by", "the close-by {n}", "the {n} nearest here",
        "the {n} closest to here", "the {n} right here", "the {n} just here", "the {n} beside you", "the {n} by you",
        "the {n} that's nearest", "the {n} that's closest", "the nearest {n} to you", "the closest {n} to here",
        "the {n} you are nearest to", "the {n} you're closest to", "the {n} nearest at hand", "the closest-by {n}",
    ),
    "farthest": (
        "the farthest {n}", "the furthest {n}", "the most distant {n}", "the {n} farthest away",
        "the {n} furthest away", "the {n} farthest from you", "the {n} furthest from you",
        "the farthest of {the} {ns}", "the furthest of {the} {ns}", "the {n} that is farthest",
        "the {n} that is furthest", "whichever {n} is farthest", "whichever {n} is furthest", "the far {n}",
        "the farther {n}", "the {n} way off in the distance", "the {n} far away", "the {n} at the far end",
        "the most remote {n}", "the farthest one of {the} {ns}",
        "the {n} in the back", "the {n} right at the back", "the {n} at the very end", "the {n} at the end",
        "the {n} at the rear", "the rear {n}", "the rearmost {n}", "the {n} furthest back", "the {n} farthest back",
        "the {n} way back", "the far-off {n}", "the faraway {n}", "the {n} far off", "the {n} off in the distance",
        "the {n} out in the distance", "the remotest {n}", "the {n} you are farthest from", "the {n} that's farthest",
        "the {n} that's furthest", "the farthest {n} from you", "the {n} furthest off", "the {n} way over there at the end",
    ),
}

# Whole clauses (along, free space in the room): used with politeness only.
CLAUSES: dict[str, tuple[str, ...]] = {
    "along_end": (
        "follow {the} {path}", "follow {the} {path} to the end", "follow {the} {path} to its end",
        "go along {the} {path}", "drive along {the} {path}", "keep to {the} {path}", "stay on {the} {path}",
        "take {the} {path}", "go down {the} {path}", "head down {the} {path}", "go to the end of {the} {path}",
        "drive to the far end of {the} {path}", "follow {the} {path} as far as it goes",
        "follow {the} {path} until it ends", "keep following {the} {path} to the end", "trace {the} {path}",
        "follow the bend", "follow the curve of {the} {path}", "ride along {the} {path}",
        "go all the way down {the} {path}", "head to the end of {the} {path}", "stick to {the} {path}",
        "move along {the} {path}", "continue along {the} {path}", "travel along {the} {path}",
    ),
    "along_distance": (
        "{go} {d} {unit} along {the} {path}", "{go} {d} {unit} down {the} {path}", "{go} {d} {unit} up {the} {path}",
        "{go} {d} {unit} on {the} {path}", "{go} {d} {unit} forward on {the} {path}",
        "{go} {d} {unit} ahead along {the} {path}", "follow {the} {path} for {d} {unit}",
        "keep to {the} {path} for {d} {unit}", "stay on {the} {path} for {d} {unit}",
        "go down {the} {path} for {d} {unit}", "{go} along {the} {path} for {d} {unit}",
        "{go} {d} {unit} further along {the} {path}", "stop {d} {unit} along {the} {path}",
        "{d} {unit} along {the} {path}", "{d} {unit} down {the} {path}", "the point {d} {unit} along {the} {path}",
        "a spot {d} {unit} up {the} {path}",
    ),
    "free_space_room": (
        "{find} free space", "{find} open floor", "{find} open space", "{find} empty space", "{find} a clear spot",
        "{find} an empty spot", "{find} a free spot", "{find} some room", "{find} an open area",
        "{find} free space in the room", "{find} open floor in the room", "{find} an empty spot in here",
        "{find} a clear area", "{find} somewhere open", "{find} some free floor", "{find} a gap in the room",
        "{find} somewhere with space", "{find} a spot with nothing on it", "{find} some empty floor",
        "{find} an unoccupied spot",
        "{find} somewhere clear", "{find} a spot clear of everything", "{find} a place with nothing on it",
        "{find} room to stand", "{find} somewhere nothing is", "{find} a bare patch of floor",
    ),
}

MOTION_VERBS = ("go", "drive", "head", "move", "get", "roll", "travel", "make your way", "take me", "bring me",
                "go over", "drive over", "head over", "get yourself", "take yourself")
PLACE_VERBS = ("stop", "park", "wait", "stay", "stand", "pull up", "position yourself", "put yourself",
               "place yourself", "come to a stop", "settle", "end up")
GOTO_VERBS = ("get yourself over to", "take yourself to", "bring yourself to", "go right up to", "go to", "drive to", "head to", "head over to", "take me to", "bring me to", "get to", "move to",
              "go over to", "drive up to", "make your way to", "navigate to", "travel to", "roll over to",
              "approach", "find", "go and find", "visit", "get over to", "go up to", "stop at", "park at", "wait at",
              "pull up at", "stop by")
PLACE_NOUNS = ("the space", "the spot", "the floor", "the area", "a spot", "the place", "some space",
               "the open floor", "free space", "an empty spot", "the point", "the free space", "the open space",
               "the empty space", "the clear floor", "the gap", "some free space", "the open area")
NP_OPENERS = ("go to", "drive to", "head to", "head for", "take me to", "move to", "find", "get to")
FILLERS = ("", "", "", "just ", "right ", "somewhere ", "somewhere just ")
GO = ("go", "drive", "move", "head", "travel", "continue", "roll", "keep going")
FIND = ("find", "go to", "drive to", "head for", "look for", "find me", "get to", "go find", "move to", "")
POLITE_PREFIX = ("", "", "", "please ", "could you ", "can you ", "would you ", "i'd like you to ",
                 "i want you to ", "now ", "okay, ", "robot, ", "could you please ", "please can you ",
                 "would you kindly ", "go ahead and ", "i need you to ")
POLITE_SUFFIX = ("", "", "", ", please", " please", " for me", " now", " thanks", ", thank you", " if you can")
NP_PREFIX = ("", "", "", "okay, ", "now ", "robot, ", "next, ")
DETERMINERS = ("the", "the", "the", "that", "this")
PLURAL_DETERMINERS = ("the", "the", "those", "these")

# Colour words for each category's main colour: the nearest of these, by RGB distance.
COLOUR_WORDS: dict[str, tuple[float, float, float]] = {
    "red": (0.8, 0.1, 0.1), "orange": (1.0, 0.5, 0.0), "yellow": (0.95, 0.8, 0.1), "green": (0.15, 0.6, 0.15),
    "blue": (0.2, 0.3, 0.75), "purple": (0.55, 0.15, 0.5), "brown": (0.55, 0.35, 0.15), "grey": (0.5, 0.5, 0.5),
    "black": (0.1, 0.1, 0.1), "white": (0.95, 0.95, 0.95), "teal": (0.2, 0.6, 0.6),
}


def colour_word(category: str) -> str:
    """The colour word nearest a category's main colour ("chair" -> "red")."""
    c = np.asarray(CATEGORIES[category].colour)
    return min(COLOUR_WORDS, key=lambda w: float(np.sum((np.asarray(COLOUR_WORDS[w]) - c) ** 2)))


# ---- templates -----------------------------------------------------------------------------------

FAMILY_NAMES = ("at", "near", "between_same", "between_pair", "left_of", "right_of", "in_front_of", "behind",
                "nearest", "farthest", "along_distance", "along_end", "free_space_area", "free_space_room")


def _place_templates(family: str) -> list[str]:
    out = []
    for pp in PLACES[family]:
        for verb in MOTION_VERBS + PLACE_VERBS:
            for filler in FILLERS[3:] + ("",):
                out.append(f"{verb} {filler}{pp}")
        for noun in PLACE_NOUNS:
            for filler in ("", "just ", "right "):
                for opener in NP_OPENERS + ("",):
                    out.append(f"{opener} {noun} {filler}{pp}")
    return out


def _object_templates(family: str) -> list[str]:
    return [f"{verb} {np_}" for np_ in OBJECTS[family] for verb in GOTO_VERBS + ("",)]


def _clause_templates(family: str) -> list[str]:
    return list(CLAUSES[family])


def canonical(template: str) -> str:
    """A grammar template in the phrasings' slot style, normalised: comparable with their templates."""
    t = template.replace("{np_a}", "the {a}").replace("{np_b}", "the {b}").replace("{poss}", "the {obj}'s")
    t = t.replace("{np}", "the {obj}").replace("{n}", "{obj}").replace("{ns}", "{objs}").replace("{the}", "the")
    return normalise(t)


@cache
def _forbidden() -> frozenset[str]:
    """Normalised VAL and TEST templates: the grammar never makes one."""
    return frozenset(normalise(t) for split in ("val", "test") for ts in SPLITS[split].values() for t in ts)


def _clean_spaces(t: str) -> str:
    return re.sub(r" +", " ", t).strip().replace(" ,", ",")


@cache
def core_templates(family: str) -> tuple[str, ...]:
    """The grammar's templates for a family before politeness (sorted; none is a VAL or TEST template)."""
    if family in PLACES:
        made = _place_templates(family)
    elif family in OBJECTS:
        made = _object_templates(family)
    elif family in CLAUSES:
        made = _clause_templates(family)
    else:
        raise ValueError(f"no grammar for family {family!r}")
    forbidden = _forbidden()
    return tuple(sorted({c for c in map(_clean_spaces, made) if canonical(c) not in forbidden}))


def _is_imperative(core: str) -> bool:
    """Whether a template opens with a verb (then "could you ..." fits), not a bare noun phrase."""
    first = core.split(" ", 1)[0]
    return not (first in ("the", "a", "an", "some", "free", "whichever", "{np}", "{d}") or core.startswith("{"))


def template(family: str, rng: np.random.Generator) -> str:
    """One grammar template for a family: a core template with politeness around it, never a VAL or
    TEST template (a draw that makes one is drawn again)."""
    cores = core_templates(family)
    forbidden = _forbidden()
    while True:
        core = _pick(cores, rng)
        pre = _pick(POLITE_PREFIX if _is_imperative(core) else NP_PREFIX, rng)
        made = _clean_spaces(f"{pre}{core}{_pick(POLITE_SUFFIX, rng)}")
        if canonical(made) not in forbidden:
            return made


# ---- sampling ------------------------------------------------------------------------------------


def _pick(options, rng: np.random.Generator):
    return options[int(rng.integers(len(options)))]


def _noun(name: str, rng: np.random.Generator, plural: bool = False) -> str:
    """A category word (or its plural), with the category's colour one time in four."""
    word = _pick(plural_words(name) if plural else singular_words(name), rng)
    cat = category_of(name)
    if cat is not None and rng.random() < 0.25:
        word = f"{colour_word(cat)} {word}"
    return word


def _np(name: str, rng: np.random.Generator) -> str:
    return f"{_pick(DETERMINERS, rng)} {_noun(name, rng)}"


def fill(template: str, spec: GoalSpec, rng: np.random.Generator) -> str:
    """A grammar template's slots filled for `spec` (random words, determiners and colours)."""
    objs = spec.objects
    slots: dict[str, str] = {}

    def need(slot: str) -> bool:
        return "{" + slot + "}" in template

    if need("np"):
        slots["np"] = _np(objs[0], rng)
    if need("n"):
        slots["n"] = _noun(objs[0], rng)
    if need("ns"):
        slots["ns"] = _noun(objs[0], rng, plural=True)
    if need("poss"):
        slots["poss"] = _np(objs[0], rng) + "'s"
    if need("np_a"):
        slots["np_a"], slots["np_b"] = _np(objs[0], rng), _np(objs[1], rng)
    if need("the"):
        slots["the"] = _pick(PLURAL_DETERMINERS if need("ns") else ("the", "the", "that", "this"), rng)
    if need("path"):
        slots["path"] = _pick(PATH_WORDS, rng)
    if need("d"):
        slots["d"] = f"{spec.distance:g}"
        slots["unit"] = _pick(("metre", "meter", "m") if spec.distance == 1 else UNITS, rng)
    if need("go"):
        slots["go"] = _pick(GO, rng)
    if need("find"):
        slots["find"] = _pick(FIND, rng)
    return _clean_spaces(template.format(**slots))


def say(spec: GoalSpec, rng: np.random.Generator) -> str:
    """One training instruction for `spec` from the grammar (deterministic for a given rng state).

    A filled text that a VAL or TEST template also words (`phrasings.split_of`) is drawn again."""
    family = family_of(spec)
    while True:
        text = fill(template(family, rng), spec, rng)
        if split_of(text) not in ("val", "test"):
            return text


def random_spec(rng: np.random.Generator, absent_fraction: float = 0.15) -> GoalSpec:
    """A random goal spec over the categories (and absent nouns), every family about equally often."""
    from mapnav.sim.categories import ABSENT_NOUNS

    family = _pick(FAMILY_NAMES, rng)
    absent = rng.random() < absent_fraction
    absent_noun = _pick(ABSENT_NOUNS, rng).replace(" ", "_")
    cats = sorted(CATEGORIES)
    flats = sorted(c for c, v in CATEGORIES.items() if v.flat)
    if family in ("along_distance", "along_end"):
        distance = None if family == "along_end" else float(_pick((1, 2, 2.5, 3, 4, 5, 6, 8, 10, 12, 15), rng))
        return GoalSpec(relation="along", objects=[ANY_PATH], distance=distance)
    if family == "free_space_room":
        return GoalSpec(relation="free_space_in", objects=[ROOM])
    if family == "free_space_area":
        return GoalSpec(relation="free_space_in", objects=[absent_noun if absent else _pick(flats, rng)])
    if family == "between_same":
        name = absent_noun if absent else _pick(cats, rng)
        return GoalSpec(relation="between", objects=[name, name])
    if family == "between_pair":
        a, b = rng.choice(len(cats), size=2, replace=False)
        pair = [cats[int(a)], cats[int(b)]]
        if absent:
            pair[int(rng.integers(2))] = absent_noun
        return GoalSpec(relation="between", objects=pair)
    return GoalSpec(relation=family, objects=[absent_noun if absent else _pick(cats, rng)])


def sample(n: int, seed: int, absent_fraction: float = 0.15) -> list[tuple[str, GoalSpec]]:
    """n (instruction, spec) pairs from the grammar, deterministic per seed."""
    rng = np.random.default_rng([seed, 14])
    out = []
    for _ in range(n):
        spec = random_spec(rng, absent_fraction)
        out.append((say(spec, rng), spec))
    return out


__all__ = ["CLAUSES", "FAMILY_NAMES", "OBJECTS", "PLACES", "canonical", "colour_word", "core_templates", "fill",
           "random_spec", "sample", "say", "template"]
