# The default world: two floor sweepers side by side ahead of the robot with open floor between them.
name: sweepers
kind: indoor
description: Workshop with two sweepers 2.4 m apart, 3 m ahead, open floor between them
bounds: [0.0, 0.0, 10.0, 8.0]
floor_colour: [0.6, 0.6, 0.58]
perimeter: {height: 1.5, thickness: 0.15}
start: [1.5, 4.0, 0.0]
objects:
  - {id: sweeper_left, category: sweeper, pose: [4.5, 5.2, 0.0]}
  - {id: sweeper_right, category: sweeper, pose: [4.5, 2.8, 0.0]}
  - {category: chair, pose: [7.5, 6.3, -2.4]}
  - {category: plant, pose: [8.6, 1.4, 0.0]}
  - {category: shelf, pose: [8.0, 7.5, 0.0]}
  - {category: box, pose: [8.2, 3.2, 0.3]}
  - {category: trash_can, pose: [2.2, 7.3, 0.0]}
