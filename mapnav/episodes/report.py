"""Aggregate results rows into the summary (per grounder, per relation, per world kind) and report.md.

Success and SPL tables cover all episodes of a group (a refuse episode succeeds by refusing; its SPL
is not defined and is left out of the SPL mean); `reach_success` is over reach episodes only, the
figure the project reports. Refusal precision/recall come from `metrics.RefusalStats`.
"""

from __future__ import annotations

import statistics
from pathlib import Path

from mapnav.episodes.metrics import RefusalStats


def _mean(values) -> float | None:
    vals = [float(v) for v in values if v is not None]
    return round(statistics.fmean(vals), 4) if vals else None


def group_stats(rows: list[dict]) -> dict:
    reach = [r for r in rows if r["expect"] == "reach"]
    return {
        "episodes": len(rows),
        "success": _mean(r["success"] for r in rows),
        "reach_episodes": len(reach),
        "reach_success": _mean(r["success"] for r in reach),
        "spl": _mean(r["spl"] for r in reach),
        "soft_spl": _mean(r["soft_spl"] for r in reach),
        "distance_to_region": _mean(r["distance_to_region"] for r in reach),
        "collisions": sum(r["collisions"] for r in rows),
        "fallbacks": sum(r["fallbacks"] for r in rows),
        "episodes_with_fallback": sum(r["fallbacks"] > 0 for r in rows),
        "grounding_hit": _mean(r["grounding_hit"] for r in reach),
        "understood": _mean(r.get("understood_right") for r in rows),
        "decision_ms_median": round(statistics.median(r["decision_ms"] for r in rows), 1) if rows else None,
        "refusal": RefusalStats.of(rows).to_json(),
    }


def _by(rows: list[dict], key: str) -> dict[str, dict]:
    groups: dict[str, list[dict]] = {}
    for r in rows:
        groups.setdefault(r[key], []).append(r)
    return {k: group_stats(v) for k, v in sorted(groups.items())}


def summarise(rows: list[dict], suite: str, wall_s: float | None = None, workers: int | None = None) -> dict:
    """The summary.json object: per grounder overall / per relation / per world kind / per world."""
    per: dict[str, dict] = {}
    for g in sorted({r["grounder"] for r in rows}):
        mine = sorted((r for r in rows if r["grounder"] == g), key=lambda r: r["id"])
        per[g] = {"overall": group_stats(mine), "by_relation": _by(mine, "relation"),
                  "by_world_kind": _by(mine, "world_kind"), "by_world": _by(mine, "world"),
                  "failed": [r["id"] for r in mine if not r["success"]]}
    out = {"suite": suite, "grounders": per}
    if wall_s is not None:
        out["wall_s"] = round(wall_s, 2)
    if workers is not None:
        out["workers"] = workers
    return out


def _fmt(v, pct: bool = False) -> str:
    if v is None:
        return "-"
    if isinstance(v, float):
        return f"{100 * v:.1f}" if pct else f"{v:.2f}"
    return str(v)


def _table(title: str, groups: dict[str, dict]) -> list[str]:
    lines = [f"| {title} | n | success % | reach success % | SPL | SoftSPL | dist. to region (m) | grounding hit % "
             "| understood % | fallbacks | collisions |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for name, s in groups.items():
        lines.append(f"| {name} | {s['episodes']} | {_fmt(s['success'], True)} | {_fmt(s['reach_success'], True)} | "
                     f"{_fmt(s['spl'])} | {_fmt(s['soft_spl'])} | {_fmt(s['distance_to_region'])} | "
                     f"{_fmt(s['grounding_hit'], True)} | {_fmt(s.get('understood'), True)} | {s['fallbacks']} | "
                     f"{s['collisions']} |")
    return lines


def comparison_table(summary: dict) -> list[str]:
    lines = ["| grounder | reach success % | SPL | SoftSPL | refusal recall % | refusal precision % | false refusals "
             "| grounding hit % | fallback episodes | decision ms (median) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    for g, s in summary["grounders"].items():
        o = s["overall"]
        ref = o["refusal"]
        lines.append(f"| {g} | {_fmt(o['reach_success'], True)} | {_fmt(o['spl'])} | {_fmt(o['soft_spl'])} | "
                     f"{_fmt(ref['recall'], True)} | {_fmt(ref['precision'], True)} | {ref['false_refusals']} | "
                     f"{_fmt(o['grounding_hit'], True)} | {o['episodes_with_fallback']} | {_fmt(o['decision_ms_median'])} |")
    return lines


def write_report(path: Path, summary: dict) -> Path:
    lines = [f"# Evaluation: {summary['suite']}", ""]
    if "wall_s" in summary:
        lines += [f"Wall time {summary['wall_s']:.1f} s with {summary.get('workers', '?')} worker(s)"
                  f" ({summary.get('backend', 'local')} backend).", ""]
    if summary.get("task_failures"):
        lines += ["Not run (the task failed after a retry; a re-run retries it): " + "; ".join(
            f"{f['grounder']}/{f['id']}: {f['error']}" for f in summary["task_failures"]), ""]
    lines += ["## Grounders", ""] + comparison_table(summary) + [""]
    for g, s in summary["grounders"].items():
        ref = s["overall"]["refusal"]
        lines += [f"## {g}", "",
                  f"Refusal: recall {_fmt(ref['recall'], True)} %, precision {_fmt(ref['precision'], True)} %, "
                  f"false refusals {ref['false_refusals']} of {s['overall']['reach_episodes']} reach episodes.", ""]
        lines += _table("relation", s["by_relation"]) + [""]
        lines += _table("world kind", s["by_world_kind"]) + [""]
        lines += _table("world", s["by_world"]) + [""]
        if s["failed"]:
            lines += ["Failed: " + ", ".join(s["failed"]), ""]
    from mapnav.fileio import write_text_atomic

    write_text_atomic(path, "\n".join(lines))
    return path
