# Fallback suite: two rugs in view; the larger, nearer one is fenced in by low walls (0.2 m: the camera
# sees over them), the other lies open. Standing on the fenced rug is impossible.
name: fenced_rugs
kind: indoor
description: fallback - two rugs, the nearer one fenced in by low walls
bounds: [0.0, 0.0, 9.0, 9.0]
perimeter: {height: 1.2}
start: [1.0, 4.2, -0.15]
walls:
  - {start: [3.6, 1.2], end: [6.4, 1.2], thickness: 0.1, height: 0.2}
  - {start: [3.6, 3.9], end: [6.4, 3.9], thickness: 0.1, height: 0.2}
  - {start: [3.6, 1.2], end: [3.6, 3.9], thickness: 0.1, height: 0.2}
  - {start: [6.4, 1.2], end: [6.4, 3.9], thickness: 0.1, height: 0.2}
objects:
  - {id: rug_pen, category: rug, pose: [5.0, 2.55, 0.0], size: [1.8, 1.6, 0.01]}
  - {id: rug_open, category: rug, pose: [5.4, 5.9, 0.0], size: [1.4, 1.2, 0.01]}
  - {category: chair, pose: [7.8, 7.8, 3.14]}
  - {category: plant, pose: [8.2, 0.8, 0.0]}
