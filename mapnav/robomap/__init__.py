"""RoboMAP: f(image, instruction) -> dense affordance heatmap (backbone + Adaptive Heatmap Decoder)."""
