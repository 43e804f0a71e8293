# A warehouse bay: shelving rows, stacks of boxes, a parked sweeper and cones marking a wet floor.
name: warehouse
kind: indoor
description: Warehouse bay with shelving rows, boxes, a sweeper and cones
bounds: [0.0, 0.0, 16.0, 10.0]
floor_colour: [0.48, 0.48, 0.5]
perimeter: {height: 2.0, thickness: 0.2}
start: [1.5, 5.0, 0.0]
objects:
  - {category: shelf, pose: [7.0, 8.8, 0.0], size: [3.0, 0.6, 1.8]}
  - {category: shelf, pose: [11.0, 8.8, 0.0], size: [3.0, 0.6, 1.8]}
  - {category: shelf, pose: [7.0, 1.2, 0.0], size: [3.0, 0.6, 1.8]}
  - {category: shelf, pose: [11.0, 1.2, 0.0], size: [3.0, 0.6, 1.8]}
  - {category: box, pose: [5.0, 6.5, 0.0]}
  - {category: box, pose: [5.9, 6.6, 0.2]}
  - {category: box, pose: [5.2, 3.2, -0.3], size: [0.7, 0.6, 0.6]}
  - {category: sweeper, pose: [9.0, 5.8, 3.14159]}
  - {category: cone, pose: [12.5, 3.8, 0.0]}
  - {category: cone, pose: [12.5, 5.2, 0.0]}
  - {category: cone, pose: [12.5, 6.6, 0.0]}
  - {category: trash_can, pose: [14.8, 9.0, 0.0]}
