"""mapnav: language-guided navigation with RoboMAP affordance heatmaps.

Heavy dependencies (torch, pybullet, ompl, rerun) are imported where they are used, so that
`import mapnav` and `mapnav --help` stay fast.
"""

__version__ = "0.1.0"
