# An open-plan office: desks with chairs, shelves along the far wall, a partition with a gap.
name: office
kind: indoor
description: Open-plan office with desks, chairs, shelves and a partition wall with a doorway gap
bounds: [0.0, 0.0, 12.0, 9.0]
floor_colour: [0.5, 0.53, 0.57]
perimeter: {height: 1.5, thickness: 0.15}
walls:
  - {start: [8.5, 0.0], end: [8.5, 3.6], thickness: 0.1, height: 1.3}
  - {start: [8.5, 5.2], end: [8.5, 9.0], thickness: 0.1, height: 1.3}
start: [1.2, 4.5, 0.0]
objects:
  - {id: desk_left, category: table, pose: [4.5, 6.3, 0.0], size: [1.4, 0.8, 0.75]}
  - {id: desk_right, category: table, pose: [4.5, 2.7, 0.0], size: [1.4, 0.8, 0.75]}
  - {category: chair, pose: [3.4, 6.3, 0.0], colour: [0.15, 0.15, 0.6]}
  - {category: chair, pose: [3.4, 2.7, 0.0], colour: [0.15, 0.15, 0.6]}
  - {category: chair, pose: [6.5, 4.5, 3.14159], colour: [0.75, 0.12, 0.12]}
  - {category: shelf, pose: [10.5, 8.4, 0.0]}
  - {category: shelf, pose: [10.5, 0.6, 0.0]}
  - {category: plant, pose: [7.6, 8.2, 0.0]}
  - {category: trash_can, pose: [6.2, 1.0, 0.0]}
  - {category: door, pose: [11.8, 4.4, 0.0]}
