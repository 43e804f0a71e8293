"""Instruction templates: many ways to say each goal spec, split into TRAIN, VAL and TEST phrasings.

A family is one way a relation is worded over its slots (`{obj}` a singular noun, `{objs}` a plural,
`{a}`/`{b}` two nouns, `{path}` a path word, `{d} {unit}` a distance). Each family's `FAMILIES`
templates are split deterministically (by the md5 of the template text, ~30 % to TEST); `VAL_FAMILIES`
are further templates written for validation only. Three disjoint uses:
- TRAIN: training data (and the training grammar in `mapnav.tasks.grammar`, which never makes a VAL
  or TEST template);
- VAL: validation data, refusal-threshold calibration and every model choice;
- TEST: the grounding benchmark (`mapnav bench grounding`) only; nothing that trains or calibrates
  reads it.
Nouns are not split: every category word and plural appears in all three.

`parse` inverts `phrase` for every template of both splits, case-, whitespace- and
punctuation-insensitively; it maps nouns back to category names (instance ids and path ids are
phrased by their category / as "the path", so they come back as the category / "path"). Absent
nouns ("grand piano") fill any noun slot: "go to the grand piano" is GoalSpec(at, [grand_piano]).
"""

from __future__ import annotations

import hashlib
import re
from dataclasses import dataclass
from functools import cache
from typing import Literal

import numpy as np
from pydantic import ValidationError

from mapnav.grounding import validate_instruction
from mapnav.sim.categories import CATEGORIES
from mapnav.tasks.spec import ABSENT_NAMES, ANY_PATH, ROOM, GoalSpec, category_of

Split = Literal["train", "val", "test"]
HELDOUT_FRACTION = 0.3
PATH_WORDS = ("path", "trail", "track", "walkway", "footpath")
UNITS = ("metres", "meters", "m")

# family -> (relation, templates)
FAMILIES: dict[str, tuple[str, tuple[str, ...]]] = {
    "at": ("at", (
        "go to the {obj}", "drive to the {obj}", "head over to the {obj}", "take me to the {obj}",
        "stop at the {obj}", "go up to the {obj}", "the {obj}", "move to the {obj}, please",
        "navigate to the {obj}", "make your way to the {obj}",
    )),
    "near": ("near", (
        "go near the {obj}", "get close to the {obj}", "somewhere near the {obj}", "anywhere around the {obj}",
        "wait near the {obj}", "hang around the {obj}", "the area around the {obj}",
        "stay in the vicinity of the {obj}", "park somewhere close to the {obj}",
    )),
    "between_same": ("between", (
        "free space between the {objs}", "the gap between the two {objs}", "go between the {objs}",
        "park yourself between the {objs}", "drive between the two {objs}", "the space between both {objs}",
        "squeeze in between the {objs}", "stop halfway between the two {objs}",
        "position yourself between the {objs}", "the open floor between the {objs}",
    )),
    "between_pair": ("between", (
        "free space between the {a} and the {b}", "the gap between the {a} and the {b}",
        "go between the {a} and the {b}", "park yourself between the {a} and the {b}",
        "drive in between the {a} and the {b}", "the space separating the {a} from the {b}",
        "stop between the {a} and the {b}", "squeeze in between the {a} and the {b}",
        "the open floor between the {a} and the {b}",
    )),
    "left_of": ("left_of", (
        "go to the left of the {obj}", "the spot left of the {obj}", "stop on the left side of the {obj}",
        "park to the left of the {obj}", "the free space on the left of the {obj}", "move to the {obj}'s left",
        "drive to the left-hand side of the {obj}", "wait just left of the {obj}",
        "the area to the left of the {obj}",
    )),
    "right_of": ("right_of", (
        "go to the right of the {obj}", "the spot right of the {obj}", "stop on the right side of the {obj}",
        "park to the right of the {obj}", "the free space on the right of the {obj}",
        "move to the {obj}'s right", "drive to the right-hand side of the {obj}",
        "wait just right of the {obj}", "the area to the right of the {obj}",
    )),
    "in_front_of": ("in_front_of", (
        "go in front of the {obj}", "stop in front of the {obj}", "the space in front of the {obj}",
        "park right in front of the {obj}", "the near side of the {obj}", "wait on this side of the {obj}",
        "move to the front of the {obj}", "position yourself before the {obj}",
        "the floor just in front of the {obj}",
    )),
    "behind": ("behind", (
        "go behind the {obj}", "hide behind the {obj}", "the space behind the {obj}", "park behind the {obj}",
        "the far side of the {obj}", "go around to the back of the {obj}",
        "wait on the other side of the {obj}", "stop just behind the {obj}", "the floor behind the {obj}",
    )),
    "nearest": ("nearest", (
        "the nearest {obj}", "go to the closest {obj}", "the {obj} nearest to you", "drive to the nearest {obj}",
        "the closest {obj} to you", "head to the {obj} closest by", "the nearby {obj}",
        "the {obj} right next to you", "whichever {obj} is closest",
    )),
    "farthest": ("farthest", (
        "the {obj} in the distance", "the farthest {obj}", "go to the furthest {obj}", "the most distant {obj}",
        "the {obj} farthest away", "head to the far {obj}", "the {obj} way over there",
        "drive to the {obj} farthest from you", "the {obj} at the very back",
    )),
    "along_distance": ("along", (
        "go {d} {unit} along the {path}", "drive {d} {unit} down the {path}", "follow the {path} for {d} {unit}",
        "{d} {unit} ahead on the {path}", "move {d} {unit} along the {path}", "travel {d} {unit} up the {path}",
        "stay on the {path} for {d} {unit}", "continue {d} {unit} along the {path}",
        "the spot {d} {unit} further along the {path}",
    )),
    "along_end": ("along", (
        "follow the {path}", "follow the curve", "follow the {path} to its end", "go to the end of the {path}",
        "keep following the {path}", "follow the bend in the {path}", "drive along the {path}",
        "stay on the {path} until it ends", "the end of the {path}",
    )),
    "free_space_area": ("free_space_in", (
        "the open floor on the {obj}", "free space on the {obj}", "go onto the {obj}", "stand on the {obj}",
        "somewhere on the {obj}", "an empty spot on the {obj}", "park on the {obj}",
        "find some free space on the {obj}", "drive onto the open part of the {obj}",
    )),
    "free_space_room": ("free_space_in", (
        "free space in the room", "the open floor", "any open floor", "find some open space",
        "somewhere free in the room", "an empty spot in the room", "go wherever there is room",
        "find a clear spot", "any free space",
    )),
}


# family -> validation templates: wordings in neither FAMILIES split, for val data and calibration. The
# first three of each family were the first val split; the rest are harder on purpose, so that val
# still tells text sides apart once the first three are read perfectly: superlatives after the noun or
# as plain adjectives ("the {obj} near you", "the distant {obj}", "the {obj} at the back", which share
# words with near and behind), carrier nouns that also word free space ("the free space to the left of
# ..."), and between worded by what divides or flanks the spot.
VAL_FAMILIES: dict[str, tuple[str, ...]] = {
    "at": ("get yourself to the {obj}", "roll over to the {obj}", "i need you at the {obj}",
           "come over to the {obj}"),
    "near": ("stay close to the {obj}", "go somewhere by the {obj}", "be near the {obj}",
             "the floor next to the {obj}"),
    "between_same": ("move in between the {objs}", "find the gap between the {objs}",
                     "go to the middle of the two {objs}", "the floor dividing the two {objs}",
                     "the free space separating the {objs}", "the spot flanked by the {objs}"),
    "between_pair": ("move in between the {a} and the {b}", "find the gap between the {a} and the {b}",
                     "the middle ground between the {a} and the {b}", "the floor dividing the {a} from the {b}",
                     "the spot with the {a} on one side and the {b} on the other",
                     "the space that separates the {a} and the {b}"),
    "left_of": ("head to the left side of the {obj}", "pull up on the left of the {obj}", "go left of the {obj}",
                "the free space to the left of the {obj}", "the open floor on the {obj}'s left"),
    "right_of": ("head to the right side of the {obj}", "pull up on the right of the {obj}",
                 "go right of the {obj}", "the free space to the right of the {obj}",
                 "the open floor on the {obj}'s right"),
    "in_front_of": ("get in front of the {obj}", "the side of the {obj} facing you",
                    "pull up in front of the {obj}", "the {obj}'s front side", "the spot facing the {obj}"),
    "behind": ("get behind the {obj}", "the side of the {obj} away from you", "pull up behind the {obj}",
               "the {obj}'s back side", "the spot past the {obj}"),
    "nearest": ("the {obj} that is nearest", "go to the nearest {obj} you can see", "the {obj} closest to you",
                "the {obj} near you", "the close {obj}", "go to the {obj} that is closest by",
                "the first {obj} you come to"),
    "farthest": ("the {obj} furthest from you", "the {obj} that is farthest away",
                 "go to the farthest {obj} you can see", "the {obj} at the back", "the distant {obj}",
                 "the back {obj}", "the {obj} way out there"),
    "along_distance": ("walk {d} {unit} along the {path}", "proceed {d} {unit} down the {path}",
                       "go forward {d} {unit} on the {path}", "keep to the {path} for {d} {unit}, then stop"),
    "along_end": ("follow the {path} all the way", "go along the {path} to the end", "take the {path} to its end",
                  "go wherever the {path} leads"),
    "free_space_area": ("find an open spot on the {obj}", "go stand on the {obj}", "the clear part of the {obj}",
                        "somewhere free on the {obj}"),
    "free_space_room": ("find an empty area", "go to some open floor", "any clear space in the room",
                        "somewhere with nothing in the way"),
}


def _split(templates: tuple[str, ...]) -> tuple[tuple[str, ...], tuple[str, ...]]:
    """(train, test): the round(30 %) templates with the smallest md5 go to test."""
    k = max(1, round(HELDOUT_FRACTION * len(templates)))
    ranked = sorted(templates, key=lambda t: hashlib.md5(t.encode()).hexdigest())
    held = set(ranked[:k])
    return tuple(t for t in templates if t not in held), tuple(t for t in templates if t in held)


TRAIN: dict[str, tuple[str, ...]] = {f: _split(ts)[0] for f, (_, ts) in FAMILIES.items()}
VAL: dict[str, tuple[str, ...]] = dict(VAL_FAMILIES)
TEST: dict[str, tuple[str, ...]] = {f: _split(ts)[1] for f, (_, ts) in FAMILIES.items()}
SPLITS: dict[str, dict[str, tuple[str, ...]]] = {"train": TRAIN, "val": VAL, "test": TEST}


def relation_of_family(family: str) -> str:
    return FAMILIES[family][0]


# ---- nouns ---------------------------------------------------------------------------------------


def pluralise(noun: str) -> str:
    """English plural of a noun phrase ("patch of grass" -> "patches of grass", "bench" -> "benches")."""
    head, sep, tail = noun.partition(" of ")
    if re.search(r"(s|x|z|ch|sh)$", head):
        head += "es"
    elif re.search(r"[^aeiou]y$", head):
        head = head[:-1] + "ies"
    else:
        head += "s"
    return head + sep + tail


def singular_words(name: str) -> tuple[str, ...]:
    """What a spec object name can be called: a category's words, or the absent noun itself."""
    if name in ABSENT_NAMES:
        return (name.replace("_", " "),)
    cat = category_of(name)
    if cat is None:
        raise ValueError(f"no words for {name!r}")
    return CATEGORIES[cat].words


def plural_words(name: str) -> tuple[str, ...]:
    if name in ABSENT_NAMES:
        return (pluralise(name.replace("_", " ")),)
    c = CATEGORIES[category_of(name)]
    return tuple(c.plural[i] if i < len(c.plural) else pluralise(w) for i, w in enumerate(c.words))


@cache
def _noun_tables() -> tuple[dict[str, str], dict[str, str]]:
    """(singular phrase -> name, plural phrase -> name), over categories and absent nouns."""
    singular: dict[str, str] = {}
    plural: dict[str, str] = {}
    names = list(CATEGORIES) + sorted(ABSENT_NAMES)
    for name in names:
        for w in singular_words(name):
            singular.setdefault(normalise(w), name)
        for w in plural_words(name):
            plural.setdefault(normalise(w), name)
    return singular, plural


# ---- phrase --------------------------------------------------------------------------------------


def family_of(spec: GoalSpec) -> str:
    """Which template family words `spec`."""
    if spec.relation == "between":
        a, b = (category_of(n) or n for n in spec.objects)
        return "between_same" if a == b else "between_pair"
    if spec.relation == "along":
        return "along_end" if spec.distance is None else "along_distance"
    if spec.relation == "free_space_in":
        return "free_space_room" if spec.objects[0] == ROOM else "free_space_area"
    return spec.relation


def phrase(spec: GoalSpec, rng: np.random.Generator, split: Split) -> str:
    """One instruction for `spec` from the `split` templates, with randomly chosen words."""
    if split not in SPLITS:
        raise ValueError(f"split must be one of {', '.join(SPLITS)}, not {split!r}")
    return _fill(str(rng.choice(SPLITS[split][family_of(spec)])), spec, rng)


def canonical_wording(spec: GoalSpec) -> str:
    """`spec` in one fixed TRAIN wording: its family's first TRAIN template, each noun's first word."""
    family = family_of(spec)
    template = TRAIN[family][0]
    slots = {"path": PATH_WORDS[0]}
    if spec.relation == "along" and spec.distance is not None:
        slots["d"], slots["unit"] = f"{spec.distance:g}", "metre" if spec.distance == 1 else "metres"
    elif family == "between_same":
        slots["objs"] = plural_words(spec.objects[0])[0]
    elif family == "between_pair":
        slots["a"], slots["b"] = singular_words(spec.objects[0])[0], singular_words(spec.objects[1])[0]
    elif family != "free_space_room" and spec.relation != "along":
        slots["obj"] = singular_words(spec.objects[0])[0]
    return template.format(**{k: v for k, v in slots.items() if "{" + k + "}" in template})


def rephrase(spec: GoalSpec, rng: np.random.Generator) -> str:
    """One training-time rewording of `spec` from `recombined_templates()` (TRAIN templates if it has none)."""
    family = family_of(spec)
    options = recombined_templates()[family] or TRAIN[family]
    return _fill(str(options[int(rng.integers(len(options)))]), spec, rng)


def _fill(template: str, spec: GoalSpec, rng: np.random.Generator) -> str:
    family = family_of(spec)

    def pick(options: tuple[str, ...]) -> str:
        return str(options[int(rng.integers(len(options)))])

    slots: dict[str, str] = {}
    if spec.relation == "along":
        slots["path"] = pick(PATH_WORDS)
        if spec.distance is not None:
            slots["d"] = f"{spec.distance:g}"
            slots["unit"] = pick(("metre", "meter", "m") if spec.distance == 1 else UNITS)
    elif family == "between_same":
        slots["objs"] = pick(plural_words(spec.objects[0]))
    elif family == "between_pair":
        slots["a"], slots["b"] = pick(singular_words(spec.objects[0])), pick(singular_words(spec.objects[1]))
    elif family != "free_space_room":
        slots["obj"] = pick(singular_words(spec.objects[0]))
    return template.format(**slots)


# ---- training-time rewording ---------------------------------------------------------------------

# Verbs that open TRAIN templates. MOTION ones also take "to X" / "up to" / "onto"; all of them take a
# place ("behind the X", "near the X", "to the left of the X").
MOTION_OPENERS = ("go", "drive", "move", "head")
PLACE_OPENERS = ("stop", "park", "wait")
NOUN_PHRASE_OPENERS = ("go to", "drive to", "head to", "move to")  # for a bare "the space behind the {obj}"


def _recombine(template: str) -> set[str]:
    first, _, rest = template.partition(" ")
    out: set[str] = set()
    if first in MOTION_OPENERS + PLACE_OPENERS and rest:
        goes_to = rest.startswith(("to the {", "to its", "up to", "onto")) or rest == "to the end of the {path}"
        out |= {f"{o} {rest}" for o in (MOTION_OPENERS if goes_to else MOTION_OPENERS + PLACE_OPENERS)}
        out.add(f"please {template}")
    elif first == "the":
        out |= {f"{o} {template}" for o in NOUN_PHRASE_OPENERS}
    if not template.endswith("please"):
        out.add(f"{template}, please")
    return out


@cache
def recombined_templates() -> dict[str, tuple[str, ...]]:
    """family -> new wordings made from its TRAIN templates only, for training-time text augmentation.

    A frozen sentence encoder trained on ~7 wordings per relation ties the goal to the whole template
    ("park right in front of" but not "park behind"), so held-out wordings fail even when their key word
    was seen. Swapping the opening verb, adding one to a bare noun phrase and adding "please" vary the
    words that do not carry the goal. Any result that is a template of any split is dropped: the
    VAL and TEST phrasings stay unseen.
    """
    known = {normalise(t) for _, t in all_templates()}
    out = {}
    for family, templates in TRAIN.items():
        made: dict[str, str] = {}
        for t in templates:
            for v in sorted(_recombine(t)):
                made.setdefault(normalise(v), v)
        out[family] = tuple(v for k, v in sorted(made.items()) if k not in known)
    return out


# ---- parse ---------------------------------------------------------------------------------------


def _clean(text: str) -> str:
    text = text.lower()
    text = re.sub(r"(?<!\d)\.|\.(?!\d)", " ", text)  # full stops go, decimal points stay
    text = re.sub(r"-(?!\d)", " ", text)  # hyphens go; a minus sign stays, so "-3 metres" does not parse
    text = re.sub(r"[^a-z0-9.\-]+", " ", text)
    return re.sub(r" +", " ", text)


def normalise(text: str) -> str:
    """Lower case, punctuation to spaces (decimal points and minus signs kept), single spaces."""
    return _clean(text).strip()


def _alternation(words) -> str:
    return "|".join(re.escape(w) for w in sorted(words, key=len, reverse=True))


@dataclass(frozen=True)
class _Compiled:
    family: str
    relation: str
    template: str
    pattern: re.Pattern


@cache
def _compiled() -> tuple[_Compiled, ...]:
    singular, plural = _noun_tables()
    slot_regex = {
        "obj": f"(?P<obj>{_alternation(singular)})",
        "a": f"(?P<a>{_alternation(singular)})",
        "b": f"(?P<b>{_alternation(singular)})",
        "objs": f"(?P<objs>{_alternation(plural)})",
        "path": f"(?:{_alternation(PATH_WORDS)})",
        "d": r"(?P<d>\d+(?:\.\d+)?)",
        "unit": "(?:metres|meters|metre|meter|m)",
    }
    out = []
    for family, t in all_templates():
        relation = relation_of_family(family)
        pieces = re.split(r"(\{\w+\})", t)
        parts = []
        for i, piece in enumerate(pieces):
            if i % 2:
                parts.append(slot_regex[piece[1:-1]])
            else:
                lit = _clean(piece)
                lit = lit.lstrip() if i == 0 else lit
                lit = lit.rstrip() if i == len(pieces) - 1 else lit
                parts.append(re.escape(lit))
        out.append(_Compiled(family, relation, t, re.compile("".join(parts))))
    return tuple(out)


def _spec_from_match(c: _Compiled, m: re.Match) -> GoalSpec:
    singular, plural = _noun_tables()
    g = m.groupdict()
    if c.relation == "along":
        return GoalSpec(relation="along", objects=[ANY_PATH], distance=float(g["d"]) if g.get("d") else None)
    if c.family == "free_space_room":
        return GoalSpec(relation="free_space_in", objects=[ROOM])
    if c.family == "between_same":
        name = plural[g["objs"]]
        return GoalSpec(relation="between", objects=[name, name])
    if c.family == "between_pair":
        return GoalSpec(relation="between", objects=[singular[g["a"]], singular[g["b"]]])
    return GoalSpec(relation=c.relation, objects=[singular[g["obj"]]])


def match(instruction: str) -> tuple[GoalSpec, str] | None:
    """(goal spec, the template that words it) for an instruction of any split, else None."""
    text = normalise(instruction)
    for c in _compiled():
        m = c.pattern.fullmatch(text)
        if m is None:
            continue
        try:
            return _spec_from_match(c, m), c.template
        except ValidationError:  # e.g. "stand on the chair": free_space_in needs a flat area
            continue
    return None


def parse(instruction: str) -> GoalSpec | None:
    """The goal spec of an instruction worded by any template (any split), else None."""
    found = match(instruction)
    return None if found is None else found[0]


def split_of(instruction: str) -> Split | None:
    """Whether an instruction uses a TRAIN, VAL or TEST phrasing (None: no template)."""
    found = match(instruction)
    if found is None:
        return None
    return next(name for name, table in SPLITS.items() if any(found[1] in ts for ts in table.values()))


def all_templates(split: Split | None = None) -> list[tuple[str, str]]:
    """(family, template) pairs of one split, or of all three when split is None."""
    tables = [SPLITS[split]] if split else list(SPLITS.values())
    return [(f, t) for table in tables for f, ts in table.items() for t in ts]


_SPOKEN_DISTANCE = re.compile(r"(\d+(?:\.\d+)?)\s*(?:metres|meters|metre|meter|m)\b")


def spoken_distance(text: str) -> float | None:
    """The "N metres" an instruction names (an `along` goal's distance), None when it names none."""
    m = _SPOKEN_DISTANCE.search(text.lower())
    return float(m.group(1)) if m else None


def understood_spec(grounder, instruction: str):
    """The goal spec the words ask for: the grounder's `understand` when it names a relation and its
    objects (an `along` goal with the distance the words name), else the task templates' parser; None
    when neither reads them."""
    text = validate_instruction(instruction)
    u = grounder.understand(text)
    if u.relation is not None and u.relation != "absent" and u.objects:
        distance = spoken_distance(text) if u.relation == "along" else None
        try:
            return GoalSpec(relation=u.relation, objects=list(u.objects), distance=distance)
        except ValueError:
            pass
    return parse(text)


__all__ = [
    "FAMILIES", "PATH_WORDS", "SPLITS", "TEST", "TRAIN", "VAL", "VAL_FAMILIES", "all_templates", "canonical_wording", "family_of", "match", "normalise", "parse",
    "phrase", "plural_words", "pluralise", "recombined_templates", "rephrase", "singular_words", "split_of",
    "spoken_distance", "understood_spec",
]

