# Three short episodes for CI: two reaches in the default world and one refusal (an absent target).
description: CI smoke suite - between, in front of, and an absent target that must be refused
max_time: 40
episodes:
  - id: smoke-between
    world: sweepers
    seed: 0
    start: [1.5, 4.0, 0.0]
    instruction: the space between both sweepers
    goal: {relation: between, objects: [sweeper, sweeper]}
    expect: reach
  - id: smoke-front
    world: sweepers
    seed: 0
    start: [1.5, 4.0, -0.35]
    instruction: stop in front of the sweeper
    goal: {relation: in_front_of, objects: [sweeper]}
    expect: reach
  - id: smoke-refuse
    world: sweepers
    seed: 0
    start: [1.5, 4.0, 0.0]
    instruction: go to the grand piano
    goal: {relation: at, objects: [grand_piano]}
    expect: refuse
