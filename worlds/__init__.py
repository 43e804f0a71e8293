"""Hand-made world files (YAML), shipped as the package `mapnav.data.worlds` (a regular package, so
`importlib.resources` gives its folder as a plain path)."""
