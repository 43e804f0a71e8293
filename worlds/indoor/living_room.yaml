# A living room: sofa facing a coffee table on a rug, plants in the corners.
name: living_room
kind: indoor
description: Living room with a sofa, a coffee table on a rug, armchairs and plants
bounds: [0.0, 0.0, 8.0, 7.0]
floor_colour: [0.6, 0.5, 0.4]
perimeter: {height: 1.5, thickness: 0.15}
start: [1.0, 3.5, 0.0]
objects:
  - {category: rug, pose: [5.0, 3.5, 1.5708], size: [2.6, 1.8, 0.01]}
  - {id: coffee_table, category: table, pose: [5.0, 3.5, 1.5708], size: [1.0, 0.6, 0.45]}
  - {category: sofa, pose: [6.9, 3.5, -1.5708]}
  - {category: chair, pose: [4.6, 5.6, -1.5708], colour: [0.55, 0.35, 0.6]}
  - {category: chair, pose: [4.6, 1.4, 1.5708], colour: [0.55, 0.35, 0.6]}
  - {category: plant, pose: [7.4, 6.4, 0.0]}
  - {category: plant, pose: [7.4, 0.6, 0.0]}
  - {category: shelf, pose: [2.6, 6.6, 0.0]}
  - {category: box, pose: [2.3, 0.6, 0.4]}
