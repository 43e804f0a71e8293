# A paved plaza: open ground with objects far away ("the cone in the distance").
name: plaza
kind: outdoor
description: Open paved plaza with objects 15-25 m away, one cone in the distance
bounds: [-3.0, -15.0, 37.0, 15.0]
floor_colour: [0.6, 0.57, 0.52]
start: [0.0, 0.0, 0.0]
objects:
  - {category: cone, pose: [20.0, 0.8, 0.0]}
  - {category: lamp_post, pose: [16.0, -6.0, 0.0]}
  - {category: lamp_post, pose: [17.0, 7.0, 0.0]}
  - {category: bench, pose: [23.0, -4.0, 1.5708]}
  - {category: hydrant, pose: [12.0, 4.5, 0.0]}
  - {category: trash_can, pose: [24.0, 6.0, 0.0]}
  - {category: tree, pose: [28.0, -9.0, 0.0]}
  - {category: tree, pose: [30.0, 3.0, 0.0]}
  - {category: bench, pose: [6.0, -4.0, 0.0]}
