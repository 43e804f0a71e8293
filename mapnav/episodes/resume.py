"""What a finished row in an eval results file stands for, so a re-run resumes only like with like.

A row is keyed on (grounder, episode id) and carries two fingerprints: `weights_sha256`, a fingerprint of
the files a learned grounder ran with (its checkpoint, text side, ground stream and confidence
calibration; None for the oracle), and `episode_sha256`, a hash of the
episode's content (world, seed, start, instruction, goal, expect and its time limit). A re-run into
the same results directory skips a (grounder, id) only when both fingerprints match; any row that
does not match (other weights, another --config navigation config (rows run with one carry
`nav_sha256`), an edited episode, an episode no longer in the suite, a row written
before rows carried fingerprints) stops the run with one line naming it, and `--fresh` starts over.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Iterable
from pathlib import Path

from mapnav.episodes.suite import Episode, Suite
from mapnav.errors import MapnavError

LEARNED_GROUNDERS = ("robomap", "robomap-image", "point", "composed")  # they read checkpoints; the oracle reads the simulator


def episode_sha256(episode: Episode, time_limit_s: float) -> str:
    """sha256 of the episode's content as canonical JSON (key order and float spelling fixed)."""
    content = episode.model_dump(mode="json", exclude={"max_time"})
    content["time_limit_s"] = float(time_limit_s)
    return hashlib.sha256(json.dumps(content, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def file_sha256(path: Path) -> str:
    h = hashlib.sha256()
    with Path(path).open("rb") as fh:
        for block in iter(lambda: fh.read(1 << 20), b""):
            h.update(block)
    return h.hexdigest()


def weights_sha256(grounder: str, weights: Path | None) -> str | None:
    """A fingerprint of every file `grounder` decides with (the image checkpoint, the shipped one unless
    `weights`, and the shipped text side, ground stream and confidence calibration it reads): the sha256
    of their sha256s by role; None for the oracle."""
    if grounder not in LEARNED_GROUNDERS:
        return None
    from mapnav.robomap.grounder import grounder_files

    files = grounder_files(grounder, weights)
    lines = "".join(f"{role} {file_sha256(path)}\n" for role, path in sorted(files.items()))
    return hashlib.sha256(lines.encode()).hexdigest()


def nav_sha256(nav) -> str | None:
    """sha256 of a navigation config (mapnav.nav.config.NavConfig) given with --config; None for the defaults."""
    import dataclasses

    from mapnav.nav.config import NavConfig

    if nav is None or nav == NavConfig():
        return None
    return hashlib.sha256(json.dumps(dataclasses.asdict(nav), sort_keys=True, default=str).encode()).hexdigest()


def _short(sha: str | None) -> str:
    return "none" if sha is None else sha[:12]


def finished_keys(rows: Iterable[dict], suite: Suite, weights_by_grounder: dict[str, str | None],
                  results: Path, nav: str | None = None) -> set[tuple[str, str]]:
    """The (grounder, id) pairs of `rows` that a run of `suite` may skip. Raises MapnavError (exit 2)
    naming the first row that belongs to another run: its grounder's weights differ from this run's,
    its episode changed or left the suite, or it carries no fingerprints. Rows of grounders this run
    does not evaluate are checked against their episodes only (their weights are not this run's)."""
    by_id = {ep.id: ep_hash for ep, ep_hash in ((ep, episode_sha256(ep, suite.time_limit(ep)))
                                               for ep in suite.episodes)}
    hint = "use --fresh to start over, or another --out"
    keys = set()
    for row in rows:
        g, eid = row.get("grounder"), row.get("id")
        where = f"{results} row {g}/{eid}"
        if "episode_sha256" not in row or "weights_sha256" not in row:
            raise MapnavError(f"{where} was written without resume fingerprints (an older mapnav); {hint}")
        if eid not in by_id:
            raise MapnavError(f"{where}: episode {eid!r} is not in suite {suite.name!r} ({suite.path}); {hint}")
        if row["episode_sha256"] != by_id[eid]:
            raise MapnavError(f"{where}: episode {eid!r} changed since the row was written (content sha256 "
                              f"{_short(row['episode_sha256'])} there, {_short(by_id[eid])} now); {hint}")
        if g in weights_by_grounder and row["weights_sha256"] != weights_by_grounder[g]:
            raise MapnavError(f"{where} was run with other {g} weights (sha256 {_short(row['weights_sha256'])} "
                              f"there, {_short(weights_by_grounder[g])} now); {hint}")
        if row.get("nav_sha256") != nav:
            raise MapnavError(f"{where} was run with another navigation config (--config; sha256 "
                              f"{_short(row.get('nav_sha256'))} there, {_short(nav)} now); {hint}")
        keys.add((g, eid))
    return keys
