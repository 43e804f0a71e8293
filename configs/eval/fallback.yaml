description: 'fallback suite: the nearer, more prominent target is fenced in by low walls the camera sees over; another instance
  is reachable'
max_time: 90
episodes:
- id: fenced_sweepers-at-sweeper-2p3-0p8
  world: fenced_sweepers
  seed: 0
  start: &id001 [2.3, 0.8, 0.67]
  instruction: go up to the floor sweeper
  goal:
    relation: at
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-near-sweeper-2p3-0p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: park somewhere close to the sweeper
  goal:
    relation: near
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-in_front_of-sweeper-2p3-0p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: move to the front of the cleaning machine
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-left_of-sweeper-2p3-0p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: stop on the left side of the sweeper
  goal:
    relation: left_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-right_of-sweeper-2p3-0p8
  world: fenced_sweepers
  seed: 0
  start: *id001
  instruction: the area to the right of the sweeping machine
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-at-sweeper-9p05-0p8
  world: fenced_sweepers
  seed: 0
  start: &id002 [9.05, 0.8, 2.29]
  instruction: head over to the sweeping machine
  goal:
    relation: at
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-near-sweeper-9p05-0p8
  world: fenced_sweepers
  seed: 0
  start: *id002
  instruction: park somewhere close to the floor sweeper
  goal:
    relation: near
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-in_front_of-sweeper-9p05-0p8
  world: fenced_sweepers
  seed: 0
  start: *id002
  instruction: move to the front of the cleaning machine
  goal:
    relation: in_front_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-left_of-sweeper-9p05-0p8
  world: fenced_sweepers
  seed: 0
  start: *id002
  instruction: stop on the left side of the sweeper
  goal:
    relation: left_of
    objects: [sweeper]
  expect: reach
- id: fenced_sweepers-right_of-sweeper-9p05-0p8
  world: fenced_sweepers
  seed: 0
  start: *id002
  instruction: the area to the right of the sweeping machine
  goal:
    relation: right_of
    objects: [sweeper]
  expect: reach
- id: fenced_rugs-at-rug-2p55-1p05
  world: fenced_rugs
  seed: 0
  start: &id003 [2.55, 1.05, 0.79]
  instruction: stop at the carpet
  goal:
    relation: at
    objects: [rug]
  expect: reach
- id: fenced_rugs-free_space_in-rug-2p55-1p05
  world: fenced_rugs
  seed: 0
  start: *id003
  instruction: drive onto the open part of the carpet
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: fenced_rugs-at-rug-7p55-0p8
  world: fenced_rugs
  seed: 0
  start: &id004 [7.55, 0.8, 2.25]
  instruction: go to the rug
  goal:
    relation: at
    objects: [rug]
  expect: reach
- id: fenced_rugs-free_space_in-rug-7p55-0p8
  world: fenced_rugs
  seed: 0
  start: *id004
  instruction: find some free space on the rug
  goal:
    relation: free_space_in
    objects: [rug]
  expect: reach
- id: fenced_cones-at-cone-2p8-m3p7
  world: fenced_cones
  seed: 0
  start: &id005 [2.8, -3.7, 0.65]
  instruction: go up to the traffic cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: fenced_cones-near-cone-2p8-m3p7
  world: fenced_cones
  seed: 0
  start: *id005
  instruction: hang around the orange cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
- id: fenced_cones-at-cone-7p3-m5p95
  world: fenced_cones
  seed: 0
  start: &id006 [7.3, -5.95, 1.68]
  instruction: make your way to the cone
  goal:
    relation: at
    objects: [cone]
  expect: reach
- id: fenced_cones-near-cone-7p3-m5p95
  world: fenced_cones
  seed: 0
  start: *id006
  instruction: park somewhere close to the cone
  goal:
    relation: near
    objects: [cone]
  expect: reach
