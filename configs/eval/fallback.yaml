description: 'fallback suite: the nearer, more prominent target is fenced in by low walls the camera sees over; another instance is reachable'
max_time: 90
episodes:
- id: fenced_sweepers-at-sweeper-0p8-4p8
  world: fenced_sweepers
  seed: 0
  start: &id001 [0.8, 4.8, -0.07]
  instruction: go up to the floor sweeper
  goal:
    relation: at
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-near-sweeper-0p8-4p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: park somewhere close to the sweeper
  goal:
    relation: near
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-in_front_of-sweeper-0p8-4p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: move to the front of the cleaning machine
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-left_of-sweeper-0p8-4p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: stop on the left side of the sweeper
  goal:
    relation: left_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-right_of-sweeper-0p8-4p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: the area to the right of the sweeping machine
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-at-sweeper-1p2-3p8
  world: fenced_sweepers
  seed: 0
  start: &id002 [1.2, 3.8, 0.05]
  instruction: head over to the sweeping machine
  goal:
    relation: at
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-near-sweeper-1p2-3p8
  world: fenced_sweepers
  seed: 0
  start: *id002
  instruction: park somewhere close to the floor sweeper
  goal:
    relation: near
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-in_front_of-sweeper-1p2-3p8
  world: fenced_sweepers
  seed: 0
  start: *id002
  instruction: move to the front of the cleaning machine
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: fenced_rugs-at-rug-1-4p2
  world: fenced_rugs
  seed: 0
  start: &id003 [1.0, 4.2, -0.15]
  instruction: stop at the carpet
  goal:
    relation: at
    objects: [rug]
  expect: reach
- id: fenced_rugs-free_space_in-rug-1-4p2
  world: fenced_rugs
  seed: 0
  start: *id003
  instruction: drive onto the open part of the carpet
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: fenced_rugs-at-rug-1p2-3p4
  world: fenced_rugs
  seed: 0
  start: &id004 [1.2, 3.4, 0.05]
  instruction: go to the rug
  goal:
    relation: at
    objects: [rug]
  expect: reach
- id: fenced_rugs-free_space_in-rug-1p2-3p4
  world: fenced_rugs
  seed: 0
  start: *id004
  instruction: find some free space on the rug
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: fenced_cones-at-cone-0-0
  world: fenced_cones
  seed: 0
  start: &id005 [0.0, 0.0, 0.05]
  instruction: go up to the traffic cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: fenced_cones-near-cone-0-0
  world: fenced_cones
  seed: 0
  start: *id005
  instruction: hang around the orange cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
- id: fenced_cones-at-cone-0p5-1
  world: fenced_cones
  seed: 0
  start: &id006 [0.5, 1.0, -0.1]
  instruction: make your way to the cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: fenced_cones-near-cone-0p5-1
  world: fenced_cones
  seed: 0
  start: *id006
  instruction: park somewhere close to the cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
