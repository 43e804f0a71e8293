description: 'dev-c suite (for tuning): standard''s relation mix on generated worlds, seeds 3000201-3000216, val phrasings;
  made by python -m mapnav.episodes.suitegen standard --first-seed 3000201 --split val'
max_time: 90.0
episodes:
- id: random-indoor-3000201-at-plant
  world: random-indoor
  seed: 3000201
  start: [1.35, 2.62, -0.059]
  instruction: i need you at the potted plant
  goal:
    relation: at
    objects: [plant]
  expect: reach
- id: random-indoor-3000201-behind-refrigerator
  world: random-indoor
  seed: 3000201
  start: [1.35, 2.62, -0.059]
  instruction: the spot past the refrigerator
  goal:
    relation: behind
    objects: [refrigerator]
  expect: refuse
- id: random-indoor-3000201-in-front-of-table
  world: random-indoor
  seed: 3000201
  start: [1.35, 2.62, -0.059]
  instruction: get in front of the desk
  goal:
    relation: in_front_of
    objects: [table]
  expect: reach
- id: random-indoor-3000201-left-of-table
  world: random-indoor
  seed: 3000201
  start: [1.35, 2.62, -0.059]
  instruction: the open floor on the desk's left
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-3000202-between-chair-chair
  world: random-indoor
  seed: 3000202
  start: [0.9, 6.73, 0.149]
  instruction: move in between the chairs
  goal:
    relation: between
    objects: [chair, chair]
  expect: reach
- id: random-indoor-3000202-free-space-in-rug
  world: random-indoor
  seed: 3000202
  start: [0.9, 6.73, 0.149]
  instruction: find an open spot on the rug
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: random-indoor-3000202-in-front-of-chair
  world: random-indoor
  seed: 3000202
  start: [0.9, 6.73, 0.149]
  instruction: get in front of the seat
  goal:
    relation: in_front_of
    objects: [chair]
  expect: reach
- id: random-indoor-3000202-left-of-chair
  world: random-indoor
  seed: 3000202
  start: [0.9, 6.73, 0.149]
  instruction: the free space to the left of the chair
  goal:
    relation: left_of
    objects: [chair]
  expect: reach
- id: random-indoor-3000203-at-door
  world: random-indoor
  seed: 3000203
  start: [0.95, 5.15, -0.012]
  instruction: i need you at the doorway
  goal:
    relation: at
    objects: [door]
  expect: reach
- id: random-indoor-3000203-at-shelf
  world: random-indoor
  seed: 3000203
  start: [0.95, 5.15, -0.012]
  instruction: come over to the bookshelf
  goal:
    relation: at
    objects: [shelf]
  expect: reach
- id: random-indoor-3000203-at-trash-can
  world: random-indoor
  seed: 3000203
  start: [0.95, 5.15, -0.012]
  instruction: i need you at the trash can
  goal:
    relation: at
    objects: [trash_can]
  expect: reach
- id: random-indoor-3000203-behind-table
  world: random-indoor
  seed: 3000203
  start: [0.95, 5.15, -0.012]
  instruction: pull up behind the desk
  goal:
    relation: behind
    objects: [table]
  expect: reach
- id: random-indoor-3000204-behind-chair
  world: random-indoor
  seed: 3000204
  start: [1.23, 5.02, 0.12]
  instruction: the spot past the seat
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000204-behind-horse
  world: random-indoor
  seed: 3000204
  start: [1.23, 5.02, 0.12]
  instruction: pull up behind the horse
  goal:
    relation: behind
    objects: [horse]
  expect: refuse
- id: random-indoor-3000204-farthest-chair
  world: random-indoor
  seed: 3000204
  start: [1.23, 5.02, 0.12]
  instruction: the back chair
  goal:
    relation: farthest
    objects: [chair]
  expect: reach
- id: random-indoor-3000204-near-bicycle
  world: random-indoor
  seed: 3000204
  start: [1.23, 5.02, 0.12]
  instruction: stay close to the bicycle
  goal:
    relation: near
    objects: [bicycle]
  expect: refuse
- id: random-indoor-3000205-at-grand-piano
  world: random-indoor
  seed: 3000205
  start: [0.81, 5.2, -0.179]
  instruction: i need you at the grand piano
  goal:
    relation: at
    objects: [grand_piano]
  expect: refuse
- id: random-indoor-3000205-at-tree
  world: random-indoor
  seed: 3000205
  start: [0.81, 5.2, -0.179]
  instruction: get yourself to the tree
  goal:
    relation: at
    objects: [tree]
  expect: refuse
- id: random-indoor-3000205-in-front-of-television
  world: random-indoor
  seed: 3000205
  start: [0.81, 5.2, -0.179]
  instruction: the side of the television facing you
  goal:
    relation: in_front_of
    objects: [television]
  expect: refuse
- id: random-indoor-3000205-left-of-statue
  world: random-indoor
  seed: 3000205
  start: [0.81, 5.2, -0.179]
  instruction: the open floor on the statue's left
  goal:
    relation: left_of
    objects: [statue]
  expect: refuse
- id: random-indoor-3000206-between-sofa-sofa
  world: random-indoor
  seed: 3000206
  start: [1.2, 5.49, -0.158]
  instruction: the floor dividing the two couches
  goal:
    relation: between
    objects: [sofa, sofa]
  expect: reach
- id: random-indoor-3000206-in-front-of-sofa
  world: random-indoor
  seed: 3000206
  start: [1.2, 5.49, -0.158]
  instruction: the sofa's front side
  goal:
    relation: in_front_of
    objects: [sofa]
  expect: reach
- id: random-indoor-3000206-left-of-shelf
  world: random-indoor
  seed: 3000206
  start: [1.2, 5.49, -0.158]
  instruction: the free space to the left of the shelving unit
  goal:
    relation: left_of
    objects: [shelf]
  expect: reach
- id: random-indoor-3000206-right-of-sweeper
  world: random-indoor
  seed: 3000206
  start: [1.2, 5.49, -0.158]
  instruction: the free space to the right of the sweeping machine
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000207-behind-bench
  world: random-indoor
  seed: 3000207
  start: [0.81, 6.14, -0.177]
  instruction: pull up behind the bench
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-indoor-3000207-behind-chair
  world: random-indoor
  seed: 3000207
  start: [0.81, 6.14, -0.177]
  instruction: pull up behind the chair
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000207-farthest-sweeper
  world: random-indoor
  seed: 3000207
  start: [0.81, 6.14, -0.177]
  instruction: the sweeping machine that is farthest away
  goal:
    relation: farthest
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000207-in-front-of-bench
  world: random-indoor
  seed: 3000207
  start: [0.81, 6.14, -0.177]
  instruction: the spot facing the park bench
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-indoor-3000208-behind-chair
  world: random-indoor
  seed: 3000208
  start: [1.17, 5.05, 0.236]
  instruction: the spot past the seat
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000208-farthest-bench
  world: random-indoor
  seed: 3000208
  start: [1.17, 5.05, 0.236]
  instruction: go to the farthest park bench you can see
  goal:
    relation: farthest
    objects: [bench]
  expect: reach
- id: random-indoor-3000208-in-front-of-sweeper
  world: random-indoor
  seed: 3000208
  start: [1.17, 5.05, 0.236]
  instruction: pull up in front of the floor sweeper
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000208-near-chair
  world: random-indoor
  seed: 3000208
  start: [1.17, 5.05, 0.236]
  instruction: be near the seat
  goal:
    relation: near
    objects: [chair]
  expect: reach
- id: random-indoor-3000209-between-box-box
  world: random-indoor
  seed: 3000209
  start: [1.11, 4.52, -0.076]
  instruction: move in between the boxes
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-3000209-farthest-box
  world: random-indoor
  seed: 3000209
  start: [1.11, 4.52, -0.076]
  instruction: the cardboard box way out there
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000209-near-plant
  world: random-indoor
  seed: 3000209
  start: [1.11, 4.52, -0.076]
  instruction: go somewhere by the potted plant
  goal:
    relation: near
    objects: [plant]
  expect: reach
- id: random-indoor-3000209-near-shelf
  world: random-indoor
  seed: 3000209
  start: [1.11, 4.52, -0.076]
  instruction: stay close to the bookshelf
  goal:
    relation: near
    objects: [shelf]
  expect: reach
- id: random-indoor-3000210-left-of-table
  world: random-indoor
  seed: 3000210
  start: [1.25, 6.76, 0.139]
  instruction: pull up on the left of the table
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-3000210-nearest-sweeper
  world: random-indoor
  seed: 3000210
  start: [1.25, 6.76, 0.139]
  instruction: the floor sweeper that is nearest
  goal:
    relation: nearest
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000210-nearest-table
  world: random-indoor
  seed: 3000210
  start: [1.25, 6.76, 0.139]
  instruction: go to the desk that is closest by
  goal:
    relation: nearest
    objects: [table]
  expect: reach
- id: random-indoor-3000210-right-of-table
  world: random-indoor
  seed: 3000210
  start: [1.25, 6.76, 0.139]
  instruction: head to the right side of the desk
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-3000211-left-of-dog
  world: random-indoor
  seed: 3000211
  start: [1.09, 6.34, 0.08]
  instruction: pull up on the left of the dog
  goal:
    relation: left_of
    objects: [dog]
  expect: refuse
- id: random-indoor-3000211-right-of-table
  world: random-indoor
  seed: 3000211
  start: [1.09, 6.34, 0.08]
  instruction: pull up on the right of the table
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-3000212-farthest-shelf
  world: random-indoor
  seed: 3000212
  start: [1.02, 3.43, 0.234]
  instruction: the bookshelf furthest from you
  goal:
    relation: farthest
    objects: [shelf]
  expect: reach
- id: random-indoor-3000212-nearest-shelf
  world: random-indoor
  seed: 3000212
  start: [1.02, 3.43, 0.234]
  instruction: the close shelf
  goal:
    relation: nearest
    objects: [shelf]
  expect: reach
- id: random-indoor-3000212-right-of-sweeper
  world: random-indoor
  seed: 3000212
  start: [1.02, 3.43, 0.234]
  instruction: the free space to the right of the cleaning machine
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000214-farthest-box
  world: random-indoor
  seed: 3000214
  start: [1.16, 4.43, 0.125]
  instruction: the cardboard box furthest from you
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000214-nearest-box
  world: random-indoor
  seed: 3000214
  start: [1.16, 4.43, 0.125]
  instruction: go to the cardboard box that is closest by
  goal:
    relation: nearest
    objects: [box]
  expect: reach
- id: random-indoor-3000214-right-of-box
  world: random-indoor
  seed: 3000214
  start: [1.16, 4.43, 0.125]
  instruction: the open floor on the box's right
  goal:
    relation: right_of
    objects: [box]
  expect: reach
- id: random-indoor-3000216-between-box-box
  world: random-indoor
  seed: 3000216
  start: [0.93, 5.71, -0.101]
  instruction: the floor dividing the two crates
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-3000216-farthest-box
  world: random-indoor
  seed: 3000216
  start: [0.93, 5.71, -0.101]
  instruction: go to the farthest box you can see
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-outdoor-3000201-at-sofa
  world: random-outdoor
  seed: 3000201
  start: [0.0, -1.15, 0.115]
  instruction: get yourself to the couch
  goal:
    relation: at
    objects: [sofa]
  expect: refuse
- id: random-outdoor-3000201-between-tree-tree
  world: random-outdoor
  seed: 3000201
  start: [0.0, -1.15, 0.115]
  instruction: find the gap between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000201-free-space-in-lawn
  world: random-outdoor
  seed: 3000201
  start: [0.0, -1.15, 0.115]
  instruction: somewhere free on the lawn
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000201-left-of-tree
  world: random-outdoor
  seed: 3000201
  start: [0.0, -1.15, 0.115]
  instruction: head to the left side of the tree
  goal:
    relation: left_of
    objects: [tree]
  expect: reach
- id: random-outdoor-3000202-along-path
  world: random-outdoor
  seed: 3000202
  start: [0.0, -1.91, -0.067]
  instruction: keep to the track for 4 m, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000202-between-bench-bench
  world: random-outdoor
  seed: 3000202
  start: [0.0, -1.91, -0.067]
  instruction: move in between the benches
  goal:
    relation: between
    objects: [bench, bench]
  expect: reach
- id: random-outdoor-3000202-in-front-of-fountain
  world: random-outdoor
  seed: 3000202
  start: [0.0, -1.91, -0.067]
  instruction: get in front of the fountain
  goal:
    relation: in_front_of
    objects: [fountain]
  expect: refuse
- id: random-outdoor-3000202-right-of-bench
  world: random-outdoor
  seed: 3000202
  start: [0.0, -1.91, -0.067]
  instruction: pull up on the right of the park bench
  goal:
    relation: right_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000203-in-front-of-bench
  world: random-outdoor
  seed: 3000203
  start: [0.0, -0.08, -0.093]
  instruction: the park bench's front side
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000203-left-of-bench
  world: random-outdoor
  seed: 3000203
  start: [0.0, -0.08, -0.093]
  instruction: pull up on the left of the bench
  goal:
    relation: left_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000203-near-bench
  world: random-outdoor
  seed: 3000203
  start: [0.0, -0.08, -0.093]
  instruction: be near the bench
  goal:
    relation: near
    objects: [bench]
  expect: reach
- id: random-outdoor-3000203-near-hydrant
  world: random-outdoor
  seed: 3000203
  start: [0.0, -0.08, -0.093]
  instruction: stay close to the hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000204-along-path
  world: random-outdoor
  seed: 3000204
  start: [0.0, 1.11, -0.14]
  instruction: keep to the track for 4 m, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000204-at-guitar
  world: random-outdoor
  seed: 3000204
  start: [0.0, 1.11, -0.14]
  instruction: come over to the guitar
  goal:
    relation: at
    objects: [guitar]
  expect: refuse
- id: random-outdoor-3000204-near-lamp-post
  world: random-outdoor
  seed: 3000204
  start: [0.0, 1.11, -0.14]
  instruction: stay close to the light pole
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000204-nearest-bench
  world: random-outdoor
  seed: 3000204
  start: [0.0, 1.11, -0.14]
  instruction: the park bench closest to you
  goal:
    relation: nearest
    objects: [bench]
  expect: reach
- id: random-outdoor-3000205-at-lawn
  world: random-outdoor
  seed: 3000205
  start: [0.0, -0.71, 0.09]
  instruction: come over to the lawn
  goal:
    relation: at
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000205-between-tree-tree
  world: random-outdoor
  seed: 3000205
  start: [0.0, -0.71, 0.09]
  instruction: move in between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000205-free-space-in-lawn
  world: random-outdoor
  seed: 3000205
  start: [0.0, -0.71, 0.09]
  instruction: somewhere free on the lawn
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000205-in-front-of-trash-can
  world: random-outdoor
  seed: 3000205
  start: [0.0, -0.71, 0.09]
  instruction: the side of the waste bin facing you
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000206-in-front-of-trash-can
  world: random-outdoor
  seed: 3000206
  start: [0.0, -0.77, 0.004]
  instruction: the garbage can's front side
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000206-left-of-trash-can
  world: random-outdoor
  seed: 3000206
  start: [0.0, -0.77, 0.004]
  instruction: pull up on the left of the waste bin
  goal:
    relation: left_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000206-nearest-trash-can
  world: random-outdoor
  seed: 3000206
  start: [0.0, -0.77, 0.004]
  instruction: the garbage can near you
  goal:
    relation: nearest
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000206-right-of-trash-can
  world: random-outdoor
  seed: 3000206
  start: [0.0, -0.77, 0.004]
  instruction: head to the right side of the bin
  goal:
    relation: right_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000207-along-path
  world: random-outdoor
  seed: 3000207
  start: [0.0, 1.69, -0.013]
  instruction: proceed 4 meters down the footpath
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000207-behind-bench
  world: random-outdoor
  seed: 3000207
  start: [0.0, 1.69, -0.013]
  instruction: the spot past the park bench
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-outdoor-3000207-behind-tree
  world: random-outdoor
  seed: 3000207
  start: [0.0, 1.69, -0.013]
  instruction: the tree's back side
  goal:
    relation: behind
    objects: [tree]
  expect: reach
- id: random-outdoor-3000207-between-tree-tree
  world: random-outdoor
  seed: 3000207
  start: [0.0, 1.69, -0.013]
  instruction: move in between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000208-along-path
  world: random-outdoor
  seed: 3000208
  start: [0.0, 0.34, -0.017]
  instruction: proceed 4 metres down the path
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000208-at-lamp-post
  world: random-outdoor
  seed: 3000208
  start: [0.0, 0.34, -0.017]
  instruction: roll over to the street lamp
  goal:
    relation: at
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000208-near-lamp-post
  world: random-outdoor
  seed: 3000208
  start: [0.0, 0.34, -0.017]
  instruction: go somewhere by the lamp post
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000208-near-vending-machine
  world: random-outdoor
  seed: 3000208
  start: [0.0, 0.34, -0.017]
  instruction: go somewhere by the vending machine
  goal:
    relation: near
    objects: [vending_machine]
  expect: refuse
- id: random-outdoor-3000209-free-space-in-lawn
  world: random-outdoor
  seed: 3000209
  start: [0.0, 1.8, 0.106]
  instruction: the clear part of the patch of grass
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000209-near-hydrant
  world: random-outdoor
  seed: 3000209
  start: [0.0, 1.8, 0.106]
  instruction: stay close to the fire hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000209-right-of-hydrant
  world: random-outdoor
  seed: 3000209
  start: [0.0, 1.8, 0.106]
  instruction: the free space to the right of the hydrant
  goal:
    relation: right_of
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000211-along-path
  world: random-outdoor
  seed: 3000211
  start: [0.0, -1.63, -0.157]
  instruction: walk 4 m along the footpath
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000211-at-cone
  world: random-outdoor
  seed: 3000211
  start: [0.0, -1.63, -0.157]
  instruction: get yourself to the cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: random-outdoor-3000211-near-cone
  world: random-outdoor
  seed: 3000211
  start: [0.0, -1.63, -0.157]
  instruction: go somewhere by the orange cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
- id: random-outdoor-3000211-nearest-cone
  world: random-outdoor
  seed: 3000211
  start: [0.0, -1.63, -0.157]
  instruction: go to the nearest orange cone you can see
  goal:
    relation: nearest
    objects: [cone]
  expect: reach
- id: random-outdoor-3000212-along-path
  world: random-outdoor
  seed: 3000212
  start: [0.0, -0.32, -0.007]
  instruction: proceed 4 m down the path
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
