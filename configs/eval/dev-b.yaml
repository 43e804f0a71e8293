description: 'dev-b suite (for tuning): standard''s relation mix on generated worlds, seeds 3000101-3000136, val phrasings;
  made by python -m mapnav.episodes.suitegen standard --first-seed 3000101 --split val'
max_time: 90.0
episodes:
- id: random-indoor-3000101-at-door
  world: random-indoor
  seed: 3000101
  start: [1.23, 3.1, 0.167]
  instruction: get yourself to the doorway
  goal:
    relation: at
    objects: [door]
  expect: reach
- id: random-indoor-3000101-behind-refrigerator
  world: random-indoor
  seed: 3000101
  start: [1.23, 3.1, 0.167]
  instruction: the spot past the refrigerator
  goal:
    relation: behind
    objects: [refrigerator]
  expect: refuse
- id: random-indoor-3000101-in-front-of-table
  world: random-indoor
  seed: 3000101
  start: [1.23, 3.1, 0.167]
  instruction: get in front of the desk
  goal:
    relation: in_front_of
    objects: [table]
  expect: reach
- id: random-indoor-3000101-left-of-table
  world: random-indoor
  seed: 3000101
  start: [1.23, 3.1, 0.167]
  instruction: go left of the desk
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-3000102-at-shelf
  world: random-indoor
  seed: 3000102
  start: [1.36, 3.53, -0.113]
  instruction: get yourself to the shelving unit
  goal:
    relation: at
    objects: [shelf]
  expect: reach
- id: random-indoor-3000102-behind-table
  world: random-indoor
  seed: 3000102
  start: [1.36, 3.53, -0.113]
  instruction: pull up behind the desk
  goal:
    relation: behind
    objects: [table]
  expect: reach
- id: random-indoor-3000102-farthest-box
  world: random-indoor
  seed: 3000102
  start: [1.36, 3.53, -0.113]
  instruction: go to the farthest box you can see
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000102-near-bicycle
  world: random-indoor
  seed: 3000102
  start: [1.36, 3.53, -0.113]
  instruction: the floor next to the bicycle
  goal:
    relation: near
    objects: [bicycle]
  expect: refuse
- id: random-indoor-3000103-at-plant
  world: random-indoor
  seed: 3000103
  start: [0.87, 5.61, -0.244]
  instruction: come over to the potted plant
  goal:
    relation: at
    objects: [plant]
  expect: reach
- id: random-indoor-3000103-farthest-chair
  world: random-indoor
  seed: 3000103
  start: [0.87, 5.61, -0.244]
  instruction: the chair at the back
  goal:
    relation: farthest
    objects: [chair]
  expect: reach
- id: random-indoor-3000103-in-front-of-chair
  world: random-indoor
  seed: 3000103
  start: [0.87, 5.61, -0.244]
  instruction: the spot facing the chair
  goal:
    relation: in_front_of
    objects: [chair]
  expect: reach
- id: random-indoor-3000103-left-of-chair
  world: random-indoor
  seed: 3000103
  start: [0.87, 5.61, -0.244]
  instruction: the free space to the left of the seat
  goal:
    relation: left_of
    objects: [chair]
  expect: reach
- id: random-indoor-3000104-behind-chair
  world: random-indoor
  seed: 3000104
  start: [1.09, 6.28, -0.074]
  instruction: the spot past the seat
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000104-behind-horse
  world: random-indoor
  seed: 3000104
  start: [1.09, 6.28, -0.074]
  instruction: the horse's back side
  goal:
    relation: behind
    objects: [horse]
  expect: refuse
- id: random-indoor-3000104-between-chair-chair
  world: random-indoor
  seed: 3000104
  start: [1.09, 6.28, -0.074]
  instruction: the floor dividing the two seats
  goal:
    relation: between
    objects: [chair, chair]
  expect: reach
- id: random-indoor-3000104-right-of-sweeper
  world: random-indoor
  seed: 3000104
  start: [1.09, 6.28, -0.074]
  instruction: the free space to the right of the sweeper
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000105-at-trash-can
  world: random-indoor
  seed: 3000105
  start: [1.1, 3.47, -0.13]
  instruction: i need you at the waste bin
  goal:
    relation: at
    objects: [trash_can]
  expect: reach
- id: random-indoor-3000105-free-space-in-rug
  world: random-indoor
  seed: 3000105
  start: [1.1, 3.47, -0.13]
  instruction: go stand on the carpet
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: random-indoor-3000105-in-front-of-bench
  world: random-indoor
  seed: 3000105
  start: [1.1, 3.47, -0.13]
  instruction: get in front of the bench
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-indoor-3000105-left-of-statue
  world: random-indoor
  seed: 3000105
  start: [1.1, 3.47, -0.13]
  instruction: pull up on the left of the statue
  goal:
    relation: left_of
    objects: [statue]
  expect: refuse
- id: random-indoor-3000106-behind-bench
  world: random-indoor
  seed: 3000106
  start: [1.36, 5.23, 0.0]
  instruction: pull up behind the bench
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-indoor-3000106-farthest-bench
  world: random-indoor
  seed: 3000106
  start: [1.36, 5.23, 0.0]
  instruction: the back park bench
  goal:
    relation: farthest
    objects: [bench]
  expect: reach
- id: random-indoor-3000106-farthest-sweeper
  world: random-indoor
  seed: 3000106
  start: [1.36, 5.23, 0.0]
  instruction: the floor sweeper furthest from you
  goal:
    relation: farthest
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000106-in-front-of-television
  world: random-indoor
  seed: 3000106
  start: [1.36, 5.23, 0.0]
  instruction: pull up in front of the television
  goal:
    relation: in_front_of
    objects: [television]
  expect: refuse
- id: random-indoor-3000107-in-front-of-sofa
  world: random-indoor
  seed: 3000107
  start: [1.09, 4.86, -0.236]
  instruction: get in front of the couch
  goal:
    relation: in_front_of
    objects: [sofa]
  expect: reach
- id: random-indoor-3000107-in-front-of-sweeper
  world: random-indoor
  seed: 3000107
  start: [1.09, 4.86, -0.236]
  instruction: the side of the floor sweeper facing you
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000107-near-plant
  world: random-indoor
  seed: 3000107
  start: [1.09, 4.86, -0.236]
  instruction: the floor next to the potted plant
  goal:
    relation: near
    objects: [plant]
  expect: reach
- id: random-indoor-3000107-nearest-sweeper
  world: random-indoor
  seed: 3000107
  start: [1.09, 4.86, -0.236]
  instruction: go to the floor sweeper that is closest by
  goal:
    relation: nearest
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000108-at-grand-piano
  world: random-indoor
  seed: 3000108
  start: [1.0, 5.39, 0.169]
  instruction: get yourself to the grand piano
  goal:
    relation: at
    objects: [grand_piano]
  expect: refuse
- id: random-indoor-3000108-at-tree
  world: random-indoor
  seed: 3000108
  start: [1.0, 5.39, 0.169]
  instruction: roll over to the tree
  goal:
    relation: at
    objects: [tree]
  expect: refuse
- id: random-indoor-3000108-left-of-shelf
  world: random-indoor
  seed: 3000108
  start: [1.0, 5.39, 0.169]
  instruction: the free space to the left of the bookshelf
  goal:
    relation: left_of
    objects: [shelf]
  expect: reach
- id: random-indoor-3000108-near-shelf
  world: random-indoor
  seed: 3000108
  start: [1.0, 5.39, 0.169]
  instruction: the floor next to the shelving unit
  goal:
    relation: near
    objects: [shelf]
  expect: reach
- id: random-indoor-3000109-farthest-box
  world: random-indoor
  seed: 3000109
  start: [1.33, 3.52, -0.053]
  instruction: the back box
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000109-left-of-table
  world: random-indoor
  seed: 3000109
  start: [1.33, 3.52, -0.053]
  instruction: go left of the desk
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-3000109-nearest-table
  world: random-indoor
  seed: 3000109
  start: [1.33, 3.52, -0.053]
  instruction: the desk that is nearest
  goal:
    relation: nearest
    objects: [table]
  expect: reach
- id: random-indoor-3000109-right-of-table
  world: random-indoor
  seed: 3000109
  start: [1.33, 3.52, -0.053]
  instruction: the open floor on the table's right
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-3000110-left-of-dog
  world: random-indoor
  seed: 3000110
  start: [1.09, 6.61, -0.041]
  instruction: go left of the dog
  goal:
    relation: left_of
    objects: [dog]
  expect: refuse
- id: random-indoor-3000110-right-of-sweeper
  world: random-indoor
  seed: 3000110
  start: [1.09, 6.61, -0.041]
  instruction: the open floor on the sweeping machine's right
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000110-right-of-table
  world: random-indoor
  seed: 3000110
  start: [1.09, 6.61, -0.041]
  instruction: the open floor on the table's right
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-3000111-behind-chair
  world: random-indoor
  seed: 3000111
  start: [0.84, 6.29, -0.242]
  instruction: the side of the chair away from you
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000111-near-chair
  world: random-indoor
  seed: 3000111
  start: [0.84, 6.29, -0.242]
  instruction: be near the seat
  goal:
    relation: near
    objects: [chair]
  expect: reach
- id: random-indoor-3000112-behind-chair
  world: random-indoor
  seed: 3000112
  start: [1.3, 4.68, 0.173]
  instruction: get behind the seat
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000112-farthest-box
  world: random-indoor
  seed: 3000112
  start: [1.3, 4.68, 0.173]
  instruction: the crate way out there
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000112-nearest-box
  world: random-indoor
  seed: 3000112
  start: [1.3, 4.68, 0.173]
  instruction: go to the crate that is closest by
  goal:
    relation: nearest
    objects: [box]
  expect: reach
- id: random-indoor-3000112-right-of-box
  world: random-indoor
  seed: 3000112
  start: [1.3, 4.68, 0.173]
  instruction: the open floor on the crate's right
  goal:
    relation: right_of
    objects: [box]
  expect: reach
- id: random-indoor-3000114-between-box-box
  world: random-indoor
  seed: 3000114
  start: [1.16, 5.17, 0.055]
  instruction: the floor dividing the two crates
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-3000114-farthest-shelf
  world: random-indoor
  seed: 3000114
  start: [1.16, 5.17, 0.055]
  instruction: the shelf at the back
  goal:
    relation: farthest
    objects: [shelf]
  expect: reach
- id: random-indoor-3000114-nearest-shelf
  world: random-indoor
  seed: 3000114
  start: [1.16, 5.17, 0.055]
  instruction: go to the shelving unit that is closest by
  goal:
    relation: nearest
    objects: [shelf]
  expect: reach
- id: random-indoor-3000118-between-box-box
  world: random-indoor
  seed: 3000118
  start: [1.23, 3.44, -0.118]
  instruction: the free space separating the cardboard boxes
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-3000136-between-sofa-sofa
  world: random-indoor
  seed: 3000136
  start: [1.35, 4.78, -0.028]
  instruction: the free space separating the couches
  goal:
    relation: between
    objects: [sofa, sofa]
  expect: reach
- id: random-outdoor-3000101-along-path
  world: random-outdoor
  seed: 3000101
  start: [0.0, -0.58, -0.097]
  instruction: proceed 4 metres down the path
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000101-at-sofa
  world: random-outdoor
  seed: 3000101
  start: [0.0, -0.58, -0.097]
  instruction: come over to the couch
  goal:
    relation: at
    objects: [sofa]
  expect: refuse
- id: random-outdoor-3000101-between-bench-bench
  world: random-outdoor
  seed: 3000101
  start: [0.0, -0.58, -0.097]
  instruction: the spot flanked by the park benches
  goal:
    relation: between
    objects: [bench, bench]
  expect: reach
- id: random-outdoor-3000101-left-of-tree
  world: random-outdoor
  seed: 3000101
  start: [0.0, -0.58, -0.097]
  instruction: pull up on the left of the tree
  goal:
    relation: left_of
    objects: [tree]
  expect: reach
- id: random-outdoor-3000102-free-space-in-lawn
  world: random-outdoor
  seed: 3000102
  start: [0.0, -1.73, 0.148]
  instruction: somewhere free on the patch of grass
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000102-in-front-of-fountain
  world: random-outdoor
  seed: 3000102
  start: [0.0, -1.73, 0.148]
  instruction: the fountain's front side
  goal:
    relation: in_front_of
    objects: [fountain]
  expect: refuse
- id: random-outdoor-3000102-near-hydrant
  world: random-outdoor
  seed: 3000102
  start: [0.0, -1.73, 0.148]
  instruction: go somewhere by the hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000102-near-lamp-post
  world: random-outdoor
  seed: 3000102
  start: [0.0, -1.73, 0.148]
  instruction: stay close to the street lamp
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000103-in-front-of-bench
  world: random-outdoor
  seed: 3000103
  start: [0.0, 1.46, -0.127]
  instruction: pull up in front of the park bench
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000103-left-of-bench
  world: random-outdoor
  seed: 3000103
  start: [0.0, 1.46, -0.127]
  instruction: go left of the bench
  goal:
    relation: left_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000103-near-bench
  world: random-outdoor
  seed: 3000103
  start: [0.0, 1.46, -0.127]
  instruction: stay close to the bench
  goal:
    relation: near
    objects: [bench]
  expect: reach
- id: random-outdoor-3000103-right-of-bench
  world: random-outdoor
  seed: 3000103
  start: [0.0, 1.46, -0.127]
  instruction: head to the right side of the bench
  goal:
    relation: right_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000104-along-path
  world: random-outdoor
  seed: 3000104
  start: [0.0, -1.71, 0.04]
  instruction: go forward 4 m on the track
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000104-at-guitar
  world: random-outdoor
  seed: 3000104
  start: [0.0, -1.71, 0.04]
  instruction: get yourself to the guitar
  goal:
    relation: at
    objects: [guitar]
  expect: refuse
- id: random-outdoor-3000104-between-tree-tree
  world: random-outdoor
  seed: 3000104
  start: [0.0, -1.71, 0.04]
  instruction: find the gap between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000104-nearest-bench
  world: random-outdoor
  seed: 3000104
  start: [0.0, -1.71, 0.04]
  instruction: the park bench closest to you
  goal:
    relation: nearest
    objects: [bench]
  expect: reach
- id: random-outdoor-3000105-along-path
  world: random-outdoor
  seed: 3000105
  start: [0.0, 1.01, -0.196]
  instruction: keep to the track for 4 m, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000105-behind-bench
  world: random-outdoor
  seed: 3000105
  start: [0.0, 1.01, -0.196]
  instruction: the side of the park bench away from you
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-outdoor-3000105-behind-tree
  world: random-outdoor
  seed: 3000105
  start: [0.0, 1.01, -0.196]
  instruction: the tree's back side
  goal:
    relation: behind
    objects: [tree]
  expect: reach
- id: random-outdoor-3000105-right-of-hydrant
  world: random-outdoor
  seed: 3000105
  start: [0.0, 1.01, -0.196]
  instruction: the open floor on the fire hydrant's right
  goal:
    relation: right_of
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000106-at-lawn
  world: random-outdoor
  seed: 3000106
  start: [0.0, -0.84, -0.113]
  instruction: i need you at the lawn
  goal:
    relation: at
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000106-between-tree-tree
  world: random-outdoor
  seed: 3000106
  start: [0.0, -0.84, -0.113]
  instruction: move in between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000106-free-space-in-lawn
  world: random-outdoor
  seed: 3000106
  start: [0.0, -0.84, -0.113]
  instruction: go stand on the patch of grass
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000106-in-front-of-trash-can
  world: random-outdoor
  seed: 3000106
  start: [0.0, -0.84, -0.113]
  instruction: the waste bin's front side
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000107-in-front-of-trash-can
  world: random-outdoor
  seed: 3000107
  start: [0.0, -0.51, 0.117]
  instruction: the spot facing the trash can
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000107-left-of-trash-can
  world: random-outdoor
  seed: 3000107
  start: [0.0, -0.51, 0.117]
  instruction: go left of the garbage can
  goal:
    relation: left_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000107-nearest-trash-can
  world: random-outdoor
  seed: 3000107
  start: [0.0, -0.51, 0.117]
  instruction: go to the nearest garbage can you can see
  goal:
    relation: nearest
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000107-right-of-trash-can
  world: random-outdoor
  seed: 3000107
  start: [0.0, -0.51, 0.117]
  instruction: the free space to the right of the waste bin
  goal:
    relation: right_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000108-along-path
  world: random-outdoor
  seed: 3000108
  start: [0.0, -1.97, -0.192]
  instruction: proceed 4 meters down the trail
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000108-at-cone
  world: random-outdoor
  seed: 3000108
  start: [0.0, -1.97, -0.192]
  instruction: come over to the traffic cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: random-outdoor-3000108-between-tree-tree
  world: random-outdoor
  seed: 3000108
  start: [0.0, -1.97, -0.192]
  instruction: the free space separating the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000108-free-space-in-lawn
  world: random-outdoor
  seed: 3000108
  start: [0.0, -1.97, -0.192]
  instruction: the clear part of the lawn
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000109-near-cone
  world: random-outdoor
  seed: 3000109
  start: [0.0, -1.99, 0.089]
  instruction: stay close to the orange cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
- id: random-outdoor-3000109-near-hydrant
  world: random-outdoor
  seed: 3000109
  start: [0.0, -1.99, 0.089]
  instruction: be near the hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000109-near-vending-machine
  world: random-outdoor
  seed: 3000109
  start: [0.0, -1.99, 0.089]
  instruction: go somewhere by the vending machine
  goal:
    relation: near
    objects: [vending_machine]
  expect: refuse
- id: random-outdoor-3000109-nearest-cone
  world: random-outdoor
  seed: 3000109
  start: [0.0, -1.99, 0.089]
  instruction: the cone that is nearest
  goal:
    relation: nearest
    objects: [cone]
  expect: reach
- id: random-outdoor-3000110-along-path
  world: random-outdoor
  seed: 3000110
  start: [0.0, -0.74, 0.093]
  instruction: proceed 4 m down the footpath
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000111-along-path
  world: random-outdoor
  seed: 3000111
  start: [0.0, 1.49, -0.114]
  instruction: go forward 4 meters on the trail
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000111-at-lamp-post
  world: random-outdoor
  seed: 3000111
  start: [0.0, 1.49, -0.114]
  instruction: come over to the light pole
  goal:
    relation: at
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000111-near-lamp-post
  world: random-outdoor
  seed: 3000111
  start: [0.0, 1.49, -0.114]
  instruction: go somewhere by the light pole
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
