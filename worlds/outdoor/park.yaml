# A park: a curved gravel path from the robot's feet into the distance, benches along it, trees, a lawn.
name: park
kind: outdoor
description: Park with a curved path to follow, benches along it, trees and a lawn
bounds: [-3.0, -15.0, 32.0, 15.0]
floor_colour: [0.33, 0.5, 0.24]
start: [0.0, 0.0, 0.0]
paths:
  - id: main
    width: 1.5
    colour: [0.66, 0.6, 0.47]
    points: [[-1.0, 0.0], [2.0, 0.0], [4.5, 0.4], [7.0, 1.5], [9.5, 3.2], [12.0, 4.3], [14.5, 4.4],
             [17.0, 3.4], [19.5, 1.6], [22.0, 0.0], [24.5, -0.8], [27.0, -0.6], [29.5, 0.4]]
objects:
  - {category: bench, pose: [6.0, 2.8, -0.45]}
  - {category: bench, pose: [15.5, 6.0, 0.0]}
  - {category: bench, pose: [23.5, -2.4, 3.0]}
  - {category: tree, pose: [4.5, -3.0, 0.0]}
  - {category: tree, pose: [10.5, 0.2, 0.0]}
  - {category: tree, pose: [18.0, 7.5, 0.0], size: [1.6, 1.6, 4.5]}
  - {category: tree, pose: [20.0, -4.5, 0.0]}
  - {category: lawn, pose: [13.5, -3.5, 0.2], size: [5.0, 4.0, 0.01]}
  - {category: trash_can, pose: [8.2, 4.8, 0.0]}
  - {category: lamp_post, pose: [12.0, 6.0, 0.0]}
  - {category: lamp_post, pose: [25.0, 1.8, 0.0]}
