"""The project's top-level data folders as packages, so an installed mapnav finds them with
`importlib.resources` (`mapnav.fileio.shipped_dir`): `worlds` and `configs` here are links to the
source tree's `worlds/` and `configs/`, which package discovery follows into the wheel."""
