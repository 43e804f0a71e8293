# A street: asphalt road with a sidewalk, lamp posts, a hydrant and a line of road-works cones.
name: street
kind: outdoor
description: Street with a sidewalk, lamp posts, a hydrant, roadworks cones and a bench
bounds: [-3.0, -8.0, 37.0, 8.0]
floor_colour: [0.34, 0.34, 0.36]
start: [0.0, 0.0, 0.0]
paths:
  - id: sidewalk
    width: 2.0
    colour: [0.66, 0.64, 0.6]
    points: [[-3.0, 4.5], [10.0, 4.5], [20.0, 4.5], [37.0, 4.5]]
objects:
  - {category: lamp_post, pose: [4.0, 6.3, 0.0]}
  - {category: lamp_post, pose: [14.0, 6.3, 0.0]}
  - {category: lamp_post, pose: [24.0, 6.3, 0.0]}
  - {category: hydrant, pose: [9.0, 2.9, 0.0]}
  - {category: cone, pose: [7.0, -1.5, 0.0]}
  - {category: cone, pose: [9.0, -1.8, 0.0]}
  - {category: cone, pose: [11.0, -2.1, 0.0]}
  - {category: cone, pose: [13.0, -2.4, 0.0]}
  - {category: bench, pose: [18.0, 6.6, 0.0]}
  - {category: trash_can, pose: [20.0, 6.6, 0.0]}
  - {category: tree, pose: [30.0, -5.5, 0.0]}
  - {category: box, pose: [16.0, -4.0, 0.5]}
