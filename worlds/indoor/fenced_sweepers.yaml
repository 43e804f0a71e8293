# Fallback suite: two sweepers in view; the nearer one stands in a pen of low walls (0.25 m: the camera
# sees over them, the robot cannot pass), the other is in the open. Every goal region around the pen
# sweeper lies inside the pen, so only the open sweeper's region can be reached.
name: fenced_sweepers
kind: indoor
description: fallback - two sweepers, the nearer one fenced in by low walls
bounds: [0.0, 0.0, 12.0, 10.0]
floor_colour: [0.6, 0.6, 0.58]
perimeter: {height: 1.5, thickness: 0.15}
start: [0.8, 4.8, -0.07]
walls:
  - {start: [3.5, 0.4], end: [8.0, 0.4], thickness: 0.1, height: 0.25}
  - {start: [3.5, 4.6], end: [8.0, 4.6], thickness: 0.1, height: 0.25}
  - {start: [3.5, 0.4], end: [3.5, 4.6], thickness: 0.1, height: 0.25}
  - {start: [8.0, 0.4], end: [8.0, 4.6], thickness: 0.1, height: 0.25}
objects:
  - {id: sweeper_pen, category: sweeper, pose: [5.8, 2.5, 0.0]}
  - {id: sweeper_open, category: sweeper, pose: [7.0, 6.6, 0.0]}
  - {category: shelf, pose: [10.5, 9.4, 0.0]}
  - {category: plant, pose: [11.2, 1.0, 0.0]}
