"""Bad input to `eval`, `show` and `replay` through the real CLI: exit 2, one line naming the problem, no leftovers.

Each case runs in a fresh working directory W (holding a regular file `regular`) with inputs from a
shared directory F; afterwards neither W nor F holds a path that was not there before (no partial
output, no temporary files). See test_reliability_support.run_bad_input_case.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import pytest

from test_reliability_support import assert_one_line_error, make_inputs, run_bad_input_case, run_cli, suite_text

@pytest.fixture(scope="module")
def F(tmp_path_factory) -> Path:
    return make_inputs(tmp_path_factory.mktemp("inputs"))


# (id, args, needle): "F/..." are inputs, "W/..." paths in the case's working directory.
CASES = [
    ("eval-unknown-suite", ["eval", "nightly", "--grounder", "oracle", "--out", "W/o"], "shipped suites: dev, dev-b, dev-c, fallback"),
    ("eval-suite-missing", ["eval", "F/nothere.yaml", "--grounder", "oracle", "--out", "W/o"], "does not exist"),
    ("eval-suite-malformed", ["eval", "F/suite_malformed.yaml", "--grounder", "oracle", "--out", "W/o"],
     "suite_malformed.yaml:3: malformed YAML"),
    ("eval-suite-unknown-key", ["eval", "F/suite_unknown_key.yaml", "--grounder", "oracle", "--out", "W/o"],
     "suite_unknown_key.yaml:10: episode 'e1': speed: unknown key"),
    ("eval-start-nan", ["eval", "F/suite_nan.yaml", "--grounder", "oracle", "--out", "W/o"],
     "episode 'e1': start: "),
    ("eval-start-off-map", ["eval", "F/suite_off.yaml", "--grounder", "oracle", "--out", "W/o"], "off the map"),
    ("eval-start-in-obstacle", ["eval", "F/suite_obstacle.yaml", "--grounder", "oracle", "--out", "W/o"],
     "episode 'e1': start: (0.00, 0.00) is inside"),
    ("eval-unknown-world", ["eval", "F/suite_world.yaml", "--grounder", "oracle", "--out", "W/o"],
     "episode 'e1': world: unknown world 'atlantis'"),
    ("eval-blank-instruction", ["eval", "F/suite_blank.yaml", "--grounder", "oracle", "--out", "W/o"],
     "episode 'e1': instruction: "),
    ("eval-long-instruction", ["eval", "F/suite_long.yaml", "--grounder", "oracle", "--out", "W/o"],
     "episode 'e1': instruction: "),
    ("eval-unknown-relation", ["eval", "F/suite_relation.yaml", "--grounder", "oracle", "--out", "W/o"],
     "valid relations: at"),
    ("eval-duplicate-id", ["eval", "F/suite_dup.yaml", "--grounder", "oracle", "--out", "W/o"], "duplicate id"),
    ("eval-no-episodes", ["eval", "F/suite_empty.yaml", "--grounder", "oracle", "--out", "W/o"], "episodes"),
    ("eval-unknown-grounder", ["eval", "smoke", "--grounder", "oracle,magic", "--out", "W/o"], "valid grounders"),
    ("eval-workers-0", ["eval", "smoke", "--grounder", "oracle", "--workers", "0", "--out", "W/o"], "--workers"),
    ("eval-out-under-file", ["eval", "smoke", "--grounder", "oracle", "--out", "W/regular/o"],
     "cannot create results directory"),
    ("eval-out-is-file", ["eval", "smoke", "--grounder", "oracle", "--out", "W/regular"], "is not a directory"),
    ("eval-weights-missing", ["eval", "smoke", "--grounder", "robomap", "--out", "W/o", "--weights",
                              "F/none.safetensors"], "weights not found"),
    ("show-unknown-world", ["show", "atlantis", "--out", "W/v.png"], "valid worlds"),
    ("show-world-malformed", ["show", "F/world_malformed.yaml", "--out", "W/v.png"], "malformed YAML"),
    ("show-out-under-file", ["show", "sweepers", "--out", "W/regular/v.png"], "cannot write"),
    ("show-out-no-dir", ["show", "sweepers", "--out", "W/none/v.png"], "does not exist"),
    ("show-out-not-png", ["show", "sweepers", "--out", "W/v.xyz"], "must be a .png"),
    ("replay-missing", ["replay", "F/none.rrd", "--web"], "does not exist"),
    ("replay-corrupt", ["replay", "F/corrupt.rrd", "--web"], "not a readable rerun recording"),
    ("replay-empty", ["replay", "F/empty.rrd", "--web"], "not a readable rerun recording"),
    ("replay-directory", ["replay", "F", "--web"], "does not exist"),
]


@pytest.mark.parametrize("args, needle", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(args, needle, F: Path, tmp_path: Path):
    run_bad_input_case(args, needle, F, tmp_path)


def test_read_only_output_directory(F: Path, tmp_path: Path):
    if os.geteuid() == 0:
        pytest.skip("root writes through directory permissions")
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        for args, needle in ((["show", "sweepers", "--out", ro / "v.png"], "cannot write"),
                             (["eval", "smoke", "--grounder", "oracle", "--out", ro / "o"], "results directory"),
                             (["goto", "go to the chair", "--grounder", "oracle", "--record", ro / "x.rrd"],
                              "not writable")):
            p = run_cli(args, cwd=tmp_path)
            assert_one_line_error(p, needle)
            assert list(ro.iterdir()) == []
    finally:
        ro.chmod(0o755)


def test_eval_non_ascii_instruction_runs(tmp_path: Path):
    """Non-ASCII wording is valid input: with the goal given by the episode, the oracle run completes."""
    suite = tmp_path / "umlaut.yaml"
    suite.write_text(suite_text(id="umlaut", instruction='"Lücke zwischen den Kehrmaschinen 🧹"'))
    p = run_cli(["eval", suite, "--grounder", "oracle", "--out", tmp_path / "o", "--json"], cwd=tmp_path)
    assert p.returncode == 0, p.stderr[-3000:]
    row = json.loads((tmp_path / "o" / "episodes.jsonl").read_text().splitlines()[0])
    assert row["instruction"] == "Lücke zwischen den Kehrmaschinen 🧹"
    assert row["success"] and len(row["trajectory_sha256"]) == 64
