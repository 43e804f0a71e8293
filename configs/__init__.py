"""Training recipes and episode suites (YAML), shipped as the package `mapnav.data.configs` (a regular
package, so `importlib.resources` gives its folder as a plain path)."""
