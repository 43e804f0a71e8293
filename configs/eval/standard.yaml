description: 'standard suite: shipped worlds and generated worlds (seeds >= 2,000,000), mostly held-out phrasings'
max_time: 90
episodes:
- id: sweepers-near-shelf
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: hang around the shelving unit
  goal:
    relation: near
    objects: [shelf]
  expect: reach
- id: sweepers-near-chair
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: the area around the seat
  goal:
    relation: near
    objects: [chair]
  expect: reach
- id: sweepers-nearest-sweeper
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: the closest sweeper to you
  goal:
    relation: nearest
    objects: [sweeper]
  expect: reach
- id: sweepers-in_front_of-sweeper
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: position yourself before the sweeping machine
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: sweepers-near-plant
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: hang around the plant
  goal:
    relation: near
    objects: [plant]
  expect: reach
- id: sweepers-right_of-sweeper
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: the free space on the right of the floor sweeper
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: office-at-plant
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: stop at the potted plant
  goal:
    relation: at
    objects: [plant]
  expect: reach
- id: office-behind-table
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: go behind the table
  goal:
    relation: behind
    objects: [table]
  expect: reach
- id: office-at-shelf
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: take me to the bookshelf
  goal:
    relation: at
    objects: [shelf]
  expect: reach
- id: office-farthest-chair
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: go to the furthest seat
  goal:
    relation: farthest
    objects: [chair]
  expect: reach
- id: office-at-door
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: stop at the doorway
  goal:
    relation: at
    objects: [door]
  expect: reach
- id: office-at-trash_can
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: go up to the trash can
  goal:
    relation: at
    objects: [trash_can]
  expect: reach
- id: living_room-left_of-chair
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: wait just left of the seat
  goal:
    relation: left_of
    objects: [chair]
  expect: reach
- id: living_room-free_space_in-rug
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: find some free space on the carpet
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: living_room-left_of-table
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: stop on the left side of the desk
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: living_room-between-chair
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: the open floor between the chairs
  goal:
    relation: between
    objects: [chair, chair]
  expect: reach
- id: living_room-in_front_of-chair
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: position yourself before the chair
  goal:
    relation: in_front_of
    objects: [chair]
  expect: reach
- id: living_room-in_front_of-table
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: go in front of the desk
  goal:
    relation: in_front_of
    objects: [table]
  expect: reach
- id: warehouse-farthest-shelf
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: the bookshelf at the very back
  goal:
    relation: farthest
    objects: [shelf]
  expect: reach
- id: warehouse-right_of-box
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: the area to the right of the cardboard box
  goal:
    relation: right_of
    objects: [box]
  expect: reach
- id: warehouse-farthest-box
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: the most distant box
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: warehouse-between-box
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: the open floor between the cardboard boxes
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: warehouse-nearest-box
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: drive to the nearest cardboard box
  goal:
    relation: nearest
    objects: [box]
  expect: reach
- id: warehouse-nearest-shelf
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: whichever bookshelf is closest
  goal:
    relation: nearest
    objects: [shelf]
  expect: reach
- id: park-along-path-4m
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: drive 4 metres down the walkway
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: park-free_space_in-lawn
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: somewhere on the lawn
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: park-left_of-tree
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: go to the left of the tree
  goal:
    relation: left_of
    objects: [tree]
  expect: reach
- id: park-between-tree
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: stop halfway between the two trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: park-between-bench
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: stop halfway between the two benches
  goal:
    relation: between
    objects: [bench, bench]
  expect: reach
- id: park-right_of-bench
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: the area to the right of the park bench
  goal:
    relation: right_of
    objects: [bench]
  expect: reach
- id: plaza-nearest-bench
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: the nearest bench
  goal:
    relation: nearest
    objects: [bench]
  expect: reach
- id: plaza-near-bench
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: wait near the park bench
  goal:
    relation: near
    objects: [bench]
  expect: reach
- id: plaza-left_of-bench
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: the free space on the left of the park bench
  goal:
    relation: left_of
    objects: [bench]
  expect: reach
- id: plaza-near-lamp_post
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: park somewhere close to the light pole
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: plaza-in_front_of-bench
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: go in front of the park bench
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: plaza-near-hydrant
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: the area around the hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: street-nearest-cone
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: drive to the nearest orange cone
  goal:
    relation: nearest
    objects: [cone]
  expect: reach
- id: street-at-lamp_post
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: stop at the lamp post
  goal:
    relation: at
    objects: [lamp_post]
  expect: reach
- id: street-at-cone
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: stop at the cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: street-near-hydrant
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: park somewhere close to the fire hydrant
  goal:
    relation: near
    objects: [hydrant]
  expect: reach
- id: street-near-cone
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: get close to the orange cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
- id: street-near-lamp_post
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: anywhere around the street lamp
  goal:
    relation: near
    objects: [lamp_post]
  expect: reach
- id: random-indoor-2000001-behind-chair
  world: random-indoor
  seed: 2000001
  start: [1.28, 4.51, 0.063]
  instruction: park behind the chair
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-2000001-farthest-box
  world: random-indoor
  seed: 2000001
  start: [1.28, 4.51, 0.063]
  instruction: drive to the box farthest from you
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-2000001-right_of-sweeper
  world: random-indoor
  seed: 2000001
  start: [1.28, 4.51, 0.063]
  instruction: the spot right of the floor sweeper
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: random-indoor-2000002-between-sofa
  world: random-indoor
  seed: 2000002
  start: [0.8, 5.01, -0.016]
  instruction: position yourself between the sofas
  goal:
    relation: between
    objects: [sofa, sofa]
  expect: reach
- id: random-indoor-2000002-in_front_of-sofa
  world: random-indoor
  seed: 2000002
  start: [0.8, 5.01, -0.016]
  instruction: the near side of the couch
  goal:
    relation: in_front_of
    objects: [sofa]
  expect: reach
- id: random-indoor-2000002-in_front_of-bench
  world: random-indoor
  seed: 2000002
  start: [0.8, 5.01, -0.016]
  instruction: go in front of the park bench
  goal:
    relation: in_front_of
    objects: [bench]
  expect: reach
- id: random-indoor-2000003-behind-chair
  world: random-indoor
  seed: 2000003
  start: [1.34, 4.27, 0.044]
  instruction: park behind the chair
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-2000003-behind-bench
  world: random-indoor
  seed: 2000003
  start: [1.34, 4.27, 0.044]
  instruction: go behind the bench
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-indoor-2000003-left_of-shelf
  world: random-indoor
  seed: 2000003
  start: [1.34, 4.27, 0.044]
  instruction: drive to the left-hand side of the bookshelf
  goal:
    relation: left_of
    objects: [shelf]
  expect: reach
- id: random-indoor-2000004-right_of-table
  world: random-indoor
  seed: 2000004
  start: [1.28, 3.81, -0.025]
  instruction: the spot right of the table
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-2000004-farthest-sweeper
  world: random-indoor
  seed: 2000004
  start: [1.28, 3.81, -0.025]
  instruction: the sweeper way over there
  goal:
    relation: farthest
    objects: [sweeper]
  expect: reach
- id: random-indoor-2000004-behind-chair
  world: random-indoor
  seed: 2000004
  start: [1.28, 3.81, -0.025]
  instruction: go behind the seat
  goal:
    relation: behind
    objects: [chair]
  expect: reach
- id: random-indoor-2000005-nearest-table
  world: random-indoor
  seed: 2000005
  start: [0.89, 2.36, 0.087]
  instruction: the table right next to you
  goal:
    relation: nearest
    objects: [table]
  expect: reach
- id: random-indoor-2000005-left_of-table
  world: random-indoor
  seed: 2000005
  start: [0.89, 2.36, 0.087]
  instruction: go to the left of the table
  goal:
    relation: left_of
    objects: [table]
  expect: reach
- id: random-indoor-2000005-right_of-table
  world: random-indoor
  seed: 2000005
  start: [0.89, 2.36, 0.087]
  instruction: the spot right of the table
  goal:
    relation: right_of
    objects: [table]
  expect: reach
- id: random-indoor-2000006-farthest-box
  world: random-indoor
  seed: 2000006
  start: [1.29, 4.42, 0.011]
  instruction: the most distant crate
  goal:
    relation: farthest
    objects: [box]
  expect: reach
- id: random-indoor-2000006-between-box
  world: random-indoor
  seed: 2000006
  start: [1.29, 4.42, 0.011]
  instruction: stop halfway between the two crates
  goal:
    relation: between
    objects: [box, box]
  expect: reach
- id: random-indoor-2000006-farthest-bench
  world: random-indoor
  seed: 2000006
  start: [1.29, 4.42, 0.011]
  instruction: the most distant park bench
  goal:
    relation: farthest
    objects: [bench]
  expect: reach
- id: random-outdoor-2000011-along-path-4m
  world: random-outdoor
  seed: 2000011
  start: [-0.0, -1.42, 0.138]
  instruction: follow the footpath for 4 metres
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-2000011-between-tree
  world: random-outdoor
  seed: 2000011
  start: [-0.0, -1.42, 0.138]
  instruction: the open floor between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: random-outdoor-2000011-in_front_of-trash_can
  world: random-outdoor
  seed: 2000011
  start: [-0.0, -1.42, 0.138]
  instruction: the space in front of the trash can
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-2000012-free_space_in-lawn
  world: random-outdoor
  seed: 2000012
  start: [0.0, -0.85, -0.071]
  instruction: find some free space on the patch of grass
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-2000012-along-path-4m
  world: random-outdoor
  seed: 2000012
  start: [0.0, -0.85, -0.071]
  instruction: travel 4 meters up the trail
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-2000012-at-lawn
  world: random-outdoor
  seed: 2000012
  start: [0.0, -0.85, -0.071]
  instruction: head over to the patch of grass
  goal:
    relation: at
    objects: [lawn]
  expect: reach
- id: random-outdoor-2000013-along-path-4m
  world: random-outdoor
  seed: 2000013
  start: [-0.0, -0.5, 0.148]
  instruction: follow the footpath for 4 m
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-2000013-right_of-trash_can
  world: random-outdoor
  seed: 2000013
  start: [-0.0, -0.5, 0.148]
  instruction: stop on the right side of the trash can
  goal:
    relation: right_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-2000013-left_of-trash_can
  world: random-outdoor
  seed: 2000013
  start: [-0.0, -0.5, 0.148]
  instruction: wait just left of the waste bin
  goal:
    relation: left_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-2000014-along-path-4m
  world: random-outdoor
  seed: 2000014
  start: [-0.0, -0.98, 0.123]
  instruction: stay on the walkway for 4 metres
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-2000014-nearest-trash_can
  world: random-outdoor
  seed: 2000014
  start: [-0.0, -0.98, 0.123]
  instruction: the nearest trash can
  goal:
    relation: nearest
    objects: [trash_can]
  expect: reach
- id: random-outdoor-2000014-in_front_of-trash_can
  world: random-outdoor
  seed: 2000014
  start: [-0.0, -0.98, 0.123]
  instruction: the near side of the waste bin
  goal:
    relation: in_front_of
    objects: [trash_can]
  expect: reach
- id: random-outdoor-2000015-free_space_in-lawn
  world: random-outdoor
  seed: 2000015
  start: [-0.0, -1.61, 0.162]
  instruction: stand on the grass patch
  goal:
    relation: free_space_in
    objects: [lawn]
  expect: reach
- id: random-outdoor-2000015-along-path-4m
  world: random-outdoor
  seed: 2000015
  start: [-0.0, -1.61, 0.162]
  instruction: stay on the trail for 4 meters
  goal:
    relation: along
    objects: [path]
    distance: 4.0
  expect: reach
- id: random-outdoor-2000015-behind-bench
  world: random-outdoor
  seed: 2000015
  start: [-0.0, -1.61, 0.162]
  instruction: the far side of the park bench
  goal:
    relation: behind
    objects: [bench]
  expect: reach
- id: random-outdoor-2000016-behind-tree
  world: random-outdoor
  seed: 2000016
  start: [-0.0, -1.04, 0.122]
  instruction: park behind the tree
  goal:
    relation: behind
    objects: [tree]
  expect: reach
- id: random-outdoor-2000016-right_of-hydrant
  world: random-outdoor
  seed: 2000016
  start: [-0.0, -1.04, 0.122]
  instruction: the spot right of the fire hydrant
  goal:
    relation: right_of
    objects: [hydrant]
  expect: reach
- id: random-outdoor-2000016-between-tree
  world: random-outdoor
  seed: 2000016
  start: [-0.0, -1.04, 0.122]
  instruction: park yourself between the trees
  goal:
    relation: between
    objects: [tree, tree]
  expect: reach
- id: sweepers-refuse-grand_piano
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: take me to the grand piano
  goal:
    relation: at
    objects: [grand_piano]
  expect: refuse
- id: office-refuse-bicycle
  world: office
  seed: 0
  start: [1.2, 4.5, 0.0]
  instruction: wait near the bicycle
  goal:
    relation: near
    objects: [bicycle]
  expect: refuse
- id: living_room-refuse-refrigerator
  world: living_room
  seed: 0
  start: [1.0, 3.5, 0.0]
  instruction: park behind the refrigerator
  goal:
    relation: behind
    objects: [refrigerator]
  expect: refuse
- id: warehouse-refuse-dog
  world: warehouse
  seed: 0
  start: [1.5, 5.0, 0.0]
  instruction: wait just left of the dog
  goal:
    relation: left_of
    objects: [dog]
  expect: refuse
- id: park-refuse-fountain
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: the space in front of the fountain
  goal:
    relation: in_front_of
    objects: [fountain]
  expect: refuse
- id: plaza-refuse-guitar
  world: plaza
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: head over to the guitar
  goal:
    relation: at
    objects: [guitar]
  expect: refuse
- id: street-refuse-vending_machine
  world: street
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: hang around the vending machine
  goal:
    relation: near
    objects: [vending_machine]
  expect: refuse
- id: random-indoor-2000001-refuse-horse
  world: random-indoor
  seed: 2000001
  start: [1.28, 4.51, 0.063]
  instruction: stop just behind the horse
  goal:
    relation: behind
    objects: [horse]
  expect: refuse
- id: random-indoor-2000002-refuse-statue
  world: random-indoor
  seed: 2000002
  start: [0.8, 5.01, -0.016]
  instruction: the area to the left of the statue
  goal:
    relation: left_of
    objects: [statue]
  expect: refuse
- id: random-indoor-2000003-refuse-television
  world: random-indoor
  seed: 2000003
  start: [1.34, 4.27, 0.044]
  instruction: the near side of the television
  goal:
    relation: in_front_of
    objects: [television]
  expect: refuse
- id: sweepers-refuse-absent-tree
  world: sweepers
  seed: 0
  start: [1.5, 4.0, 0.0]
  instruction: go up to the tree
  goal:
    relation: at
    objects: [tree]
  expect: refuse
- id: park-refuse-absent-sofa
  world: park
  seed: 0
  start: [0.0, 0.0, 0.0]
  instruction: go up to the sofa
  goal:
    relation: at
    objects: [sofa]
  expect: refuse
