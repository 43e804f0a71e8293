description: 'dev suite (for tuning): standard''s relation mix on generated worlds, seeds 3000001-3000015, val phrasings;
  made by python -m mapnav.episodes.suitegen standard --first-seed 3000001 --split val'
max_time: 90.0
episodes:
- id: random-indoor-3000001-at-trash-can
  world: random-indoor
  seed: 3000001
  start: [1.4, 7.63, -0.12]
  instruction: come over to the trash can
  goal:
    relation: at
    objects: [trash_can]
  expect: reach
- id: random-indoor-3000001-behind-refrigerator
  world: random-indoor
  seed: 3000001
  start: [1.4, 7.63, -0.12]
  instruction: pull up behind the refrigerator
  goal:
    relation: behind
    objects: [refrigerator]
  expect: refuse
- id: random-indoor-3000001-in-front-of-table
  world: random-indoor
  seed: 3000001
  start: [1.4, 7.63, -0.12]
  instruction: pull up in front of the desk
  goal:
    relation: in_front_of
    objects: [table]
  expect: reach
- id: random-indoor-3000001-left-of-table
  world: random-indoor
  seed: 3000001
  start: [1.4, 7.63, -0.12]
  instruction: go left of the table
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-3000002-at-plant
  world: random-indoor
  seed: 3000002
  start: [1.18, 3.66, 0.085]
  instruction: get yourself to the plant
  goal:
    relation: at
    objects: [plant]
  expect: reach
- id: random-indoor-3000002-at-shelf
  world: random-indoor
  seed: 3000002
  start: [1.18, 3.66, 0.085]
  instruction: come over to the shelving unit
  goal:
    relation: at
    objects: [shelf]
  expect: reach
- id: random-indoor-3000002-in-front-of-chair
  world: random-indoor
  seed: 3000002
  start: [1.18, 3.66, 0.085]
  instruction: pull up in front of the seat
  goal:
    relation: in_front_of
    objects: [chair]
  expect: reach
- id: random-indoor-3000002-left-of-chair
  world: random-indoor
  seed: 3000002
  start: [1.18, 3.66, 0.085]
  instruction: go left of the seat
  goal:
    relation: left_of
    objects: [chair]
  expect: reach
- id: random-indoor-3000003-at-door
  world: random-indoor
  seed: 3000003
  start: [1.12, 3.93, 0.222]
  instruction: i need you at the doorway
  goal:
    relation: at
    objects: [door]
  expect: reach
- id: random-indoor-3000003-farthest-chair
  world: random-indoor
  seed: 3000003
  start: [1.12, 3.93, 0.222]
  instruction: the distant seat
  goal:
    relation: farthest
    objects: [chair]
  expect: reach
- id: random-indoor-3000003-free-space-in-rug
  world: random-indoor
  seed: 3000003
  start: [1.12, 3.93, 0.222]
  instruction: find an open spot on the rug
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: random-indoor-3000003-near-bicycle
  world: random-indoor
  seed: 3000003
  start: [1.12, 3.93, 0.222]
  instruction: be near the bicycle
  goal:
    relation: near
    objects: [bicycle]
  expect: refuse
- id: random-indoor-3000004-behind-horse
  world: random-indoor
  seed: 3000004
  start: [1.19, 6.2, 0.141]
  instruction: pull up behind the horse
  goal:
    relation: behind
    objects: [horse]
  expect: refuse
- id: random-indoor-3000004-behind-table
  world: random-indoor
  seed: 3000004
  start: [1.19, 6.2, 0.141]
  instruction: the desk's back side
  goal:
    relation: behind
    objects: [table]
  expect: reach
- id: random-indoor-3000004-between-sofa-sofa
  world: random-indoor
  seed: 3000004
  start: [1.19, 6.2, 0.141]
  instruction: move in between the sofas
  goal:
    relation: between
    objects: [sofa, sofa]
  expect: reach
- id: random-indoor-3000004-right-of-sweeper
  world: random-indoor
  seed: 3000004
  start: [1.19, 6.2, 0.141]
  instruction: pull up on the right of the sweeper
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000005-behind-chair
  world: random-indoor
  seed: 3000005
  start: [0.84, 5.42, 0.045]
  instruction: the side of the seat away from you
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000005-farthest-sweeper
  world: random-indoor
  seed: 3000005
  start: [0.84, 5.42, 0.045]
  instruction: the cleaning machine that is farthest away
  goal:
    relation: farthest
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000005-in-front-of-television
  world: random-indoor
  seed: 3000005
  start: [0.84, 5.42, 0.045]
  instruction: the side of the television facing you
  goal:
    relation: in_front_of
    objects: [television]
  expect: refuse
- id: random-indoor-3000005-left-of-statue
  world: random-indoor
  seed: 3000005
  start: [0.84, 5.42, 0.045]
  instruction: head to the left side of the statue
  goal:
    relation: left_of
    objects: [statue]
  expect: refuse
- id: random-indoor-3000006-behind-bench
  world: random-indoor
  seed: 3000006
  start: [0.8, 3.34, -0.19]
  instruction: get behind the park bench
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-indoor-3000006-behind-chair
  world: random-indoor
  seed: 3000006
  start: [0.8, 3.34, -0.19]
  instruction: the seat's back side
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000006-in-front-of-bench
  world: random-indoor
  seed: 3000006
  start: [0.8, 3.34, -0.19]
  instruction: the side of the park bench facing you
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-indoor-3000006-in-front-of-sofa
  world: random-indoor
  seed: 3000006
  start: [0.8, 3.34, -0.19]
  instruction: the side of the couch facing you
  goal:
    relation: in_front_of
    objects: [sofa]
  expect: reach
- id: random-indoor-3000007-behind-chair
  world: random-indoor
  seed: 3000007
  start: [1.03, 5.76, 0.189]
  instruction: the side of the chair away from you
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-3000007-between-box-box
  world: random-indoor
  seed: 3000007
  start: [1.03, 5.76, 0.189]
  instruction: the floor dividing the two crates
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-3000007-farthest-box
  world: random-indoor
  seed: 3000007
  start: [1.03, 5.76, 0.189]
  instruction: the back crate
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000007-near-chair
  world: random-indoor
  seed: 3000007
  start: [1.03, 5.76, 0.189]
  instruction: go somewhere by the seat
  goal:
    relation: near
    objects: [chair]
  expect: reach
- id: random-indoor-3000008-between-chair-chair
  world: random-indoor
  seed: 3000008
  start: [0.96, 4.65, -0.084]
  instruction: go to the middle of the two chairs
  goal:
    relation: between
    objects: [chair, chair]
  expect: reach
- id: random-indoor-3000008-left-of-table
  world: random-indoor
  seed: 3000008
  start: [0.96, 4.65, -0.084]
  instruction: the open floor on the table's left
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-3000008-nearest-table
  world: random-indoor
  seed: 3000008
  start: [0.96, 4.65, -0.084]
  instruction: the desk closest to you
  goal:
    relation: nearest
    objects: [table]
  expect: reach
- id: random-indoor-3000008-right-of-table
  world: random-indoor
  seed: 3000008
  start: [0.96, 4.65, -0.084]
  instruction: head to the right side of the table
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-3000009-at-grand-piano
  world: random-indoor
  seed: 3000009
  start: [1.03, 2.53, 0.185]
  instruction: come over to the grand piano
  goal:
    relation: at
    objects: [grand_piano]
  expect: refuse
- id: random-indoor-3000009-at-tree
  world: random-indoor
  seed: 3000009
  start: [1.03, 2.53, 0.185]
  instruction: come over to the tree
  goal:
    relation: at
    objects: [tree]
  expect: refuse
- id: random-indoor-3000009-farthest-bench
  world: random-indoor
  seed: 3000009
  start: [1.03, 2.53, 0.185]
  instruction: go to the farthest bench you can see
  goal:
    relation: farthest
    objects: [bench]
  expect: reach
- id: random-indoor-3000009-farthest-box
  world: random-indoor
  seed: 3000009
  start: [1.03, 2.53, 0.185]
  instruction: the distant box
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000010-in-front-of-sweeper
  world: random-indoor
  seed: 3000010
  start: [0.86, 5.28, 0.214]
  instruction: the spot facing the floor sweeper
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000010-left-of-shelf
  world: random-indoor
  seed: 3000010
  start: [0.86, 5.28, 0.214]
  instruction: pull up on the left of the shelving unit
  goal:
    relation: left_of
    objects: [shelf]
  expect: reach
- id: random-indoor-3000010-near-plant
  world: random-indoor
  seed: 3000010
  start: [0.86, 5.28, 0.214]
  instruction: be near the potted plant
  goal:
    relation: near
    objects: [plant]
  expect: reach
- id: random-indoor-3000010-near-shelf
  world: random-indoor
  seed: 3000010
  start: [0.86, 5.28, 0.214]
  instruction: go somewhere by the shelf
  goal:
    relation: near
    objects: [shelf]
  expect: reach
- id: random-indoor-3000011-left-of-dog
  world: random-indoor
  seed: 3000011
  start: [1.12, 5.8, -0.147]
  instruction: the free space to the left of the dog
  goal:
    relation: left_of
    objects: [dog]
  expect: refuse
- id: random-indoor-3000012-between-box-box
  world: random-indoor
  seed: 3000012
  start: [1.06, 4.5, -0.203]
  instruction: go to the middle of the two boxes
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-3000012-farthest-box
  world: random-indoor
  seed: 3000012
  start: [1.06, 4.5, -0.203]
  instruction: the crate that is farthest away
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-3000012-nearest-box
  world: random-indoor
  seed: 3000012
  start: [1.06, 4.5, -0.203]
  instruction: the box near you
  goal:
    relation: nearest
    objects: [box]
  expect: reach
- id: random-indoor-3000012-right-of-box
  world: random-indoor
  seed: 3000012
  start: [1.06, 4.5, -0.203]
  instruction: pull up on the right of the box
  goal:
    relation: right_of
    objects: [box]
  expect: reach
- id: random-indoor-3000013-farthest-shelf
  world: random-indoor
  seed: 3000013
  start: [0.82, 3.63, -0.171]
  instruction: the shelving unit furthest from you
  goal:
    relation: farthest
    objects: [shelf]
  expect: reach
- id: random-indoor-3000013-nearest-shelf
  world: random-indoor
  seed: 3000013
  start: [0.82, 3.63, -0.171]
  instruction: go to the shelving unit that is closest by
  goal:
    relation: nearest
    objects: [shelf]
  expect: reach
- id: random-indoor-3000013-nearest-sweeper
  world: random-indoor
  seed: 3000013
  start: [0.82, 3.63, -0.171]
  instruction: the sweeper that is nearest
  goal:
    relation: nearest
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000013-right-of-sweeper
  world: random-indoor
  seed: 3000013
  start: [0.82, 3.63, -0.171]
  instruction: the free space to the right of the cleaning machine
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-3000015-right-of-table
  world: random-indoor
  seed: 3000015
  start: [1.21, 4.97, 0.011]
  instruction: go right of the table
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-outdoor-3000001-along-path
  world: random-outdoor
  seed: 3000001
  start: [0.0, 1.38, -0.146]
  instruction: keep to the walkway for 4 m, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000001-at-sofa
  world: random-outdoor
  seed: 3000001
  start: [0.0, 1.38, -0.146]
  instruction: get yourself to the sofa
  goal:
    relation: at
    objects: [sofa]
  expect: refuse
- id: random-outdoor-3000001-in-front-of-fountain
  world: random-outdoor
  seed: 3000001
  start: [0.0, 1.38, -0.146]
  instruction: the spot facing the fountain
  goal:
    relation: in_front_of
    objects: [fountain]
  expect: refuse
- id: random-outdoor-3000001-near-hydrant
  world: random-outdoor
  seed: 3000001
  start: [0.0, 1.38, -0.146]
  instruction: the floor next to the fire hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000002-between-bench-bench
  world: random-outdoor
  seed: 3000002
  start: [0.0, -1.67, 0.111]
  instruction: the free space separating the park benches
  goal:
    relation: between
    objects: [bench, bench]
  expect: reach
- id: random-outdoor-3000002-between-tree-tree
  world: random-outdoor
  seed: 3000002
  start: [0.0, -1.67, 0.111]
  instruction: the free space separating the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000002-free-space-in-lawn
  world: random-outdoor
  seed: 3000002
  start: [0.0, -1.67, 0.111]
  instruction: the clear part of the lawn
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000002-left-of-tree
  world: random-outdoor
  seed: 3000002
  start: [0.0, -1.67, 0.111]
  instruction: head to the left side of the tree
  goal:
    relation: left_of
    objects: [tree]
  expect: reach
- id: random-outdoor-3000003-in-front-of-bench
  world: random-outdoor
  seed: 3000003
  start: [0.0, 1.54, -0.085]
  instruction: the spot facing the park bench
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000003-left-of-bench
  world: random-outdoor
  seed: 3000003
  start: [0.0, 1.54, -0.085]
  instruction: pull up on the left of the bench
  goal:
    relation: left_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000003-near-bench
  world: random-outdoor
  seed: 3000003
  start: [0.0, 1.54, -0.085]
  instruction: be near the park bench
  goal:
    relation: near
    objects: [bench]
  expect: reach
- id: random-outdoor-3000003-right-of-bench
  world: random-outdoor
  seed: 3000003
  start: [0.0, 1.54, -0.085]
  instruction: head to the right side of the park bench
  goal:
    relation: right_of
    objects: [bench]
  expect: reach
- id: random-outdoor-3000004-along-path
  world: random-outdoor
  seed: 3000004
  start: [0.0, -1.96, 0.066]
  instruction: keep to the track for 4 meters, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000004-at-guitar
  world: random-outdoor
  seed: 3000004
  start: [0.0, -1.96, 0.066]
  instruction: roll over to the guitar
  goal:
    relation: at
    objects: [guitar]
  expect: refuse
- id: random-outdoor-3000004-in-front-of-trash-can
  world: random-outdoor
  seed: 3000004
  start: [0.0, -1.96, 0.066]
  instruction: get in front of the waste bin
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000004-left-of-trash-can
  world: random-outdoor
  seed: 3000004
  start: [0.0, -1.96, 0.066]
  instruction: pull up on the left of the garbage can
  goal:
    relation: left_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000005-along-path
  world: random-outdoor
  seed: 3000005
  start: [0.0, -1.9, -0.178]
  instruction: keep to the path for 4 metres, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000005-between-tree-tree
  world: random-outdoor
  seed: 3000005
  start: [0.0, -1.9, -0.178]
  instruction: move in between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000005-near-lamp-post
  world: random-outdoor
  seed: 3000005
  start: [0.0, -1.9, -0.178]
  instruction: go somewhere by the lamp post
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000005-nearest-bench
  world: random-outdoor
  seed: 3000005
  start: [0.0, -1.9, -0.178]
  instruction: the park bench closest to you
  goal:
    relation: nearest
    objects: [bench]
  expect: reach
- id: random-outdoor-3000006-along-path
  world: random-outdoor
  seed: 3000006
  start: [0.0, -0.58, 0.078]
  instruction: keep to the path for 4 m, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000006-at-lawn
  world: random-outdoor
  seed: 3000006
  start: [0.0, -0.58, 0.078]
  instruction: i need you at the grass patch
  goal:
    relation: at
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000006-behind-bench
  world: random-outdoor
  seed: 3000006
  start: [0.0, -0.58, 0.078]
  instruction: the park bench's back side
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-outdoor-3000006-free-space-in-lawn
  world: random-outdoor
  seed: 3000006
  start: [0.0, -0.58, 0.078]
  instruction: somewhere free on the patch of grass
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000007-along-path
  world: random-outdoor
  seed: 3000007
  start: [0.0, 0.41, 0.139]
  instruction: keep to the walkway for 4 m, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000007-in-front-of-trash-can
  world: random-outdoor
  seed: 3000007
  start: [0.0, 0.41, 0.139]
  instruction: the spot facing the bin
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000007-nearest-trash-can
  world: random-outdoor
  seed: 3000007
  start: [0.0, 0.41, 0.139]
  instruction: the bin near you
  goal:
    relation: nearest
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000007-right-of-trash-can
  world: random-outdoor
  seed: 3000007
  start: [0.0, 0.41, 0.139]
  instruction: pull up on the right of the trash can
  goal:
    relation: right_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-3000008-along-path
  world: random-outdoor
  seed: 3000008
  start: [0.0, -0.85, -0.172]
  instruction: keep to the footpath for 4 meters, then stop
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-3000008-behind-tree
  world: random-outdoor
  seed: 3000008
  start: [0.0, -0.85, -0.172]
  instruction: the tree's back side
  goal:
    relation: behind
    objects: [tree]
  expect: reach
- id: random-outdoor-3000008-between-tree-tree
  world: random-outdoor
  seed: 3000008
  start: [0.0, -0.85, -0.172]
  instruction: the spot flanked by the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-3000008-right-of-hydrant
  world: random-outdoor
  seed: 3000008
  start: [0.0, -0.85, -0.172]
  instruction: the open floor on the fire hydrant's right
  goal:
    relation: right_of
    objects: [hydrant]
  expect: reach
- id: random-outdoor-3000009-at-cone
  world: random-outdoor
  seed: 3000009
  start: [0.0, -0.64, -0.107]
  instruction: get yourself to the orange cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: random-outdoor-3000009-at-lamp-post
  world: random-outdoor
  seed: 3000009
  start: [0.0, -0.64, -0.107]
  instruction: come over to the lamp post
  goal:
    relation: at
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000009-free-space-in-lawn
  world: random-outdoor
  seed: 3000009
  start: [0.0, -0.64, -0.107]
  instruction: find an open spot on the patch of grass
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-3000009-near-cone
  world: random-outdoor
  seed: 3000009
  start: [0.0, -0.64, -0.107]
  instruction: go somewhere by the traffic cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
- id: random-outdoor-3000010-near-lamp-post
  world: random-outdoor
  seed: 3000010
  start: [0.0, -1.53, 0.087]
  instruction: the floor next to the lamp post
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: random-outdoor-3000010-near-vending-machine
  world: random-outdoor
  seed: 3000010
  start: [0.0, -1.53, 0.087]
  instruction: go somewhere by the vending machine
  goal:
    relation: near
    objects: [vending_machine]
  expect: refuse
- id: random-outdoor-3000010-nearest-cone
  world: random-outdoor
  seed: 3000010
  start: [0.0, -1.53, 0.087]
  instruction: the orange cone that is nearest
  goal:
    relation: nearest
    objects: [cone]
  expect: reach
- id: random-outdoor-3000011-near-hydrant
  world: random-outdoor
  seed: 3000011
  start: [0.0, 0.62, 0.085]
  instruction: be near the hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
