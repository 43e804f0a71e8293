"""The built wheel holds exactly the source tree's packages and data files, and runs without the tree.

The wheel is built from a copy of the tree (so the checkout gets no build/ or egg-info) with the
project's own build backend, as `pip wheel --no-deps .` does for a release.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import mapnav

ROOT = Path(__file__).resolve().parents[1]
SHIPPED_TREES = ("mapnav", "planners")  # mapnav/data/{worlds,configs} link to the top-level folders
PROJECT_FILES = ("pyproject.toml", "README.md", "worlds", "configs")
JUNK_DIRS = {"__pycache__"}
JUNK_SUFFIXES = (".pyc", ".pyo")


def _tree_files() -> set[str]:
    """Wheel paths the source tree says must ship: every file under mapnav/ and planners/ (through
    the data links), minus bytecode caches."""
    files = set()
    for top in SHIPPED_TREES:
        for root, dirs, names in os.walk(ROOT / top, followlinks=True):
            dirs[:] = [d for d in dirs if d not in JUNK_DIRS]
            for n in names:
                if not n.endswith(JUNK_SUFFIXES):
                    files.add((Path(root) / n).relative_to(ROOT).as_posix())
    return files


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    src = tmp_path_factory.mktemp("src")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build")
    for name in SHIPPED_TREES + PROJECT_FILES:
        p = ROOT / name
        if p.is_dir():
            shutil.copytree(p, src / name, symlinks=True, ignore=ignore)
        else:
            shutil.copy2(p, src / name)
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
                           str(src), "-w", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    (whl,) = out.glob("mapnav-*.whl")
    return whl


def test_wheel_holds_every_module_and_data_file_of_the_tree(wheel: Path):
    names = set(zipfile.ZipFile(wheel).namelist())
    shipped = {n for n in names if not n.split("/")[0].endswith(".dist-info")}
    expected = _tree_files()
    missing = sorted(expected - shipped)
    assert not missing, f"missing from the wheel: {', '.join(missing)}"
    extra = sorted(shipped - expected)
    assert not extra, f"in the wheel but not in the tree: {', '.join(extra)}"
    # What the issue named, spelled out: the commands, the model and its card, every world and config.
    for must in ("mapnav/commands/goto.py", "mapnav/robomap/weights/robomap-sim-small.safetensors",
                 "mapnav/robomap/weights/robomap-sim-small.json", "mapnav/robomap/weights/pins.json",
                 "mapnav/robomap/weights/robomap-text.safetensors",
                 "mapnav/robomap/weights/robomap-ground-stream.safetensors",
                 "mapnav/robomap/weights/robomap-ground-stream.json",
                 "mapnav/robomap/weights/MODEL_CARD.md", "mapnav/data/worlds/indoor/sweepers.yaml",
                 "mapnav/data/configs/eval/smoke.yaml", "mapnav/data/configs/train/sim-small.yaml"):
        assert must in shipped, must
    n_worlds = len(list((ROOT / "worlds").rglob("*.yaml")))
    n_configs = len(list((ROOT / "configs").rglob("*.yaml")))
    assert sum(n.startswith("mapnav/data/worlds/") and n.endswith(".yaml") for n in shipped) == n_worlds >= 10
    assert sum(n.startswith("mapnav/data/configs/") and n.endswith(".yaml") for n in shipped) == n_configs >= 6


def test_wheel_metadata_version_and_entry_point(wheel: Path):
    zf = zipfile.ZipFile(wheel)
    info = next(n.split("/")[0] for n in zf.namelist() if n.endswith(".dist-info/METADATA"))
    meta = zf.read(f"{info}/METADATA").decode()
    assert f"\nVersion: {mapnav.__version__}\n" in meta
    assert "mapnav = mapnav.cli:main" in zf.read(f"{info}/entry_points.txt").decode()


def test_unpacked_wheel_runs_outside_the_tree(wheel: Path, tmp_path: Path):
    """Only the wheel's files on the path, run from elsewhere: every command module imports, the shipped
    worlds, suites and model are found as package data, `--version` reads the metadata."""
    site = tmp_path / "site"
    zipfile.ZipFile(wheel).extractall(site)
    elsewhere = tmp_path / "elsewhere"
    elsewhere.mkdir()
    env = {**os.environ, "PYTHONPATH": str(site)}
    code = (
        # An editable install of the checkout (the dev venv, CI's first venv) answers any mapnav.* import
        # the wheel lacks: leave only the wheel to find mapnav.
        "import sys\n"
        "ours = lambda f: not getattr(f, '__module__', '').startswith('__editable__')\n"
        "sys.meta_path[:] = filter(ours, sys.meta_path); sys.path_hooks[:] = filter(ours, sys.path_hooks)\n"
        "sys.path_importer_cache.clear()\n"
        "import mapnav, mapnav.cli, importlib\n"
        "from mapnav.cli import COMMANDS\n"
        "for c in COMMANDS:\n"
        "    m = importlib.import_module('mapnav.commands.' + c)\n"
        "    assert m.__file__.startswith(mapnav.__path__[0]), m.__file__\n"
        "from mapnav.sim.catalogue import world_files\n"
        "from mapnav.episodes.suite import suite_names\n"
        "from mapnav.robomap.grounder import SHIPPED_WEIGHTS\n"
        "print(mapnav.__file__); print(len(world_files())); print(','.join(suite_names()))\n"
        "print(SHIPPED_WEIGHTS, SHIPPED_WEIGHTS.is_file())\n"
    )
    proc = subprocess.run([sys.executable, "-c", code], cwd=elsewhere, env=env, capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    where, n_worlds, suites, weights = proc.stdout.splitlines()
    assert Path(where).is_relative_to(site)
    assert int(n_worlds) == len(list((ROOT / "worlds").rglob("*.yaml")))
    assert {"smoke", "standard", "fallback"} <= set(suites.split(","))
    assert weights.startswith(str(site)) and weights.endswith(" True")
    # --version reads the metadata of the distribution found first on the path: the unpacked wheel's.
    proc = subprocess.run([sys.executable, "-c", "import sys; from mapnav.cli import main; main(['--version'])"],
                          cwd=elsewhere, env=env, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0 and proc.stdout.strip() == f"mapnav {mapnav.__version__}", proc.stderr
