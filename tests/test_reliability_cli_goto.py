"""Bad input to `goto` through the real CLI: exit 2, one line naming the problem, no leftovers.

Each case runs in a fresh working directory W (holding a regular file `regular`) with inputs from a
shared directory F; afterwards neither W nor F holds a path that was not there before (no partial
output, no temporary files). See test_reliability_support.run_bad_input_case.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from test_reliability_support import LONG, make_inputs, run_bad_input_case

@pytest.fixture(scope="module")
def F(tmp_path_factory) -> Path:
    return make_inputs(tmp_path_factory.mktemp("inputs"))


# (id, args, needle): "F/..." are inputs, "W/..." paths in the case's working directory.
CASES = [
    ("goto-empty", ["goto", "", "--grounder", "oracle"], "instruction is empty"),
    ("goto-whitespace", ["goto", " \t\n ", "--grounder", "oracle"], "instruction is empty"),
    ("goto-too-long", ["goto", LONG, "--grounder", "oracle"], "at most 500"),
    ("goto-unknown-world", ["goto", "go to the chair", "--grounder", "oracle", "--world", "atlantis"],
     "valid worlds: fenced_cones"),
    ("goto-unknown-planner", ["goto", "go to the chair", "--grounder", "oracle", "--planner", "astar9"],
     "valid planners: bitstar"),
    ("goto-unknown-grounder", ["goto", "go to the chair", "--grounder", "magic"], "valid grounders: composed, oracle, point, robomap"),
    ("goto-world-malformed", ["goto", "go to the chair", "--grounder", "oracle", "--world", "F/world_malformed.yaml"],
     "world_malformed.yaml:4: malformed YAML"),
    ("goto-world-schema", ["goto", "go to the chair", "--grounder", "oracle", "--world", "F/world_schema.yaml"],
     "world_schema.yaml:6: objects.0.colour"),
    ("goto-world-unknown-key", ["goto", "go to the chair", "--grounder", "oracle", "--world",
                                "F/world_unknown_key.yaml"], "world_unknown_key.yaml:5: floor: unknown key"),
    ("goto-world-binary", ["goto", "go to the chair", "--grounder", "oracle", "--world", "F/world_binary.yaml"],
     "not a UTF-8 text file"),
    ("goto-world-missing", ["goto", "go to the chair", "--grounder", "oracle", "--world", "F/nothere.yaml"],
     "cannot read world file"),
    ("goto-start-nan", ["goto", "go to the chair", "--grounder", "oracle", "--start", "nan,4,0"], "NaN"),
    ("goto-start-inf", ["goto", "go to the chair", "--grounder", "oracle", "--start", "1.5,inf,0"], "infinite"),
    ("goto-start-off-map", ["goto", "go to the chair", "--grounder", "oracle", "--start", "100,1,0"],
     "outside world 'sweepers' bounds"),
    ("goto-start-in-obstacle", ["goto", "go to the chair", "--grounder", "oracle", "--start", "0,0,0"],
     "too close to an obstacle"),
    ("goto-start-format", ["goto", "go to the chair", "--grounder", "oracle", "--start", "1,2"],
     "--start must be x,y,yaw"),
    ("goto-max-time-nan", ["goto", "go to the chair", "--grounder", "oracle", "--max-time", "nan"],
     "--max-time must be a positive"),
    ("goto-record-under-file", ["goto", "go to the chair", "--grounder", "oracle", "--record", "W/regular/x.rrd"],
     "cannot write recording"),
    ("goto-record-no-dir", ["goto", "go to the chair", "--grounder", "oracle", "--record", "W/none/x.rrd"],
     "does not exist"),
    ("goto-record-suffix", ["goto", "go to the chair", "--grounder", "oracle", "--record", "W/x.txt"],
     "must end in .rrd"),
    ("goto-oracle-non-ascii", ["goto", "gehe zum Stuhl", "--grounder", "oracle", "--record", "W/x.rrd", "--json"],
     "only understands the task phrasings"),
    ("goto-oracle-cjk", ["goto", "去椅子那里", "--grounder", "oracle", "--json"], "only understands"),
    ("goto-oracle-emoji", ["goto", "🪑 ➡️ 🚶", "--grounder", "oracle"], "only understands"),
    ("goto-oracle-weights", ["goto", "go to the chair", "--grounder", "oracle", "--weights", "F/w.safetensors"],
     "--weights is for the learned grounders"),
    ("goto-weights-missing", ["goto", "go to the chair", "--weights", "F/none.safetensors"], "weights not found"),
]


@pytest.mark.parametrize("args, needle", [c[1:] for c in CASES], ids=[c[0] for c in CASES])
def test_bad_input_is_one_line_exit_2_and_leaves_nothing(args, needle, F: Path, tmp_path: Path):
    run_bad_input_case(args, needle, F, tmp_path)
