"""Mapping: camera pixels onto the ground plane, and the world-frame costmap they build."""

from mapnav.mapping.costmap import CostMap, CostmapConfig, inflation_cost
from mapnav.mapping.projection import PixelRays, pixel_rays, project_heatmap

__all__ = ["CostMap", "CostmapConfig", "PixelRays", "inflation_cost", "pixel_rays", "project_heatmap"]
