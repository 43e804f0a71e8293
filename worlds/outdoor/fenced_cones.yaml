# Fallback suite: roadworks - two cones in view; the nearer one stands inside a low barrier fence
# (0.3 m: the camera sees over it, the robot cannot pass), the other stands free on the plaza.
name: fenced_cones
kind: outdoor
description: fallback - two cones, the nearer one inside a low roadworks fence
bounds: [-2.0, -8.0, 20.0, 8.0]
floor_colour: [0.36, 0.36, 0.38]
start: [0.0, 0.0, 0.05]
walls:
  - {start: [3.8, -4.6], end: [8.2, -4.6], thickness: 0.1, height: 0.3, colour: [0.9, 0.9, 0.9]}
  - {start: [3.8, -0.2], end: [8.2, -0.2], thickness: 0.1, height: 0.3, colour: [0.9, 0.9, 0.9]}
  - {start: [3.8, -4.6], end: [3.8, -0.2], thickness: 0.1, height: 0.3, colour: [0.9, 0.9, 0.9]}
  - {start: [8.2, -4.6], end: [8.2, -0.2], thickness: 0.1, height: 0.3, colour: [0.9, 0.9, 0.9]}
objects:
  - {id: cone_fenced, category: cone, pose: [6.0, -2.4, 0.0]}
  - {id: cone_free, category: cone, pose: [8.5, 3.6, 0.0]}
  - {category: bench, pose: [14.0, 6.0, 0.0]}
  - {category: tree, pose: [16.0, -5.0, 0.0]}
  - {category: lamp_post, pose: [12.0, -1.0, 0.0]}
