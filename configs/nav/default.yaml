# The navigator's settings, every field at its default (mapnav.nav.config.NavConfig).
# `mapnav goto --config FILE` and `mapnav eval --config FILE` read a file like this one; a file may
# give any subset of the fields (the rest keep their defaults), and CLI flags (--planner, --max-time,
# --seed) override the file. An unknown key, a wrong type or a bad value exits 2 with file:line.

planner: rrtconnect       # OMPL planner: rrtconnect, rrtstar, informed_rrtstar, bitstar, prmstar
planning_budget_s: null   # planning watchdog in seconds (null: the planner's default; rrtconnect ends on iterations)
replan_iterations: 50000  # a failed plan to a goal the map connects is searched again this long (null: never)
max_time_s: 120.0         # simulated seconds for the whole episode (eval: the episode's own limit)
control_dt: 0.1           # seconds per control step (10 Hz)
reground_every_s: 1.0     # while driving, observe and ground a new view this often (simulated s)
map_half_extent_m: 32.0   # the costmap is a square of this half-size around the start
goal_tolerance_m: 0.07    # a goal is reached within this distance
refine_within_m: 2.5      # re-place the goal from the fused map when this close to it
max_refinements: 3        # per candidate (and twice as many re-placements of a goal the map blocked)
max_fallbacks: 10         # candidates given up before the episode fails
fade_ratio: 0.6           # leave a goal whose fused score fell below the threshold and this x its best (0: never)
keep_gap: true            # a between goal in a pair's gap keeps that pair while the map shows its gap (no fading)
max_recoveries: 3         # recovery behaviours per candidate before falling back
anchor_fraction: 0.5      # view-relative goals: cells of the anchor view at least this x its hottest ...
anchor_margin_m: 1.0      # ... grown by this many metres are where the goal may be (CostMap.anchor)
anchor_frozen: []         # view-relative relations whose goal layer takes only the views from the start (e.g. [along])
along_band_min: 0.7       # "d m along the path": the anchored goal stands this x d ...
along_band_max: 1.08      # ... to this x d in a straight line from where the instruction was given
seed: 0                   # planner seed (goto: also the generated world's seed; eval: the episode's)
max_wall_s: 900.0         # wall-clock guard on top of max_time_s (null: off); a hung run fails

costmap:                  # Nav2-style layered costmap (mapnav.mapping.costmap.CostmapConfig)
  resolution: 0.05        # metres per cell
  inscribed_radius: 0.2   # metres; the robot's radius
  footprint_padding: 0.05 # metres added to the inscribed radius (Nav2's footprint_padding)
  inflation_radius: 0.55  # metres; cost decays to 0 here
  cost_scaling_factor: 3.0  # 1/m; exponential decay rate of the inflation cost
  obstacle_min_height: 0.05 # metres above the ground; lower depth hits are floor
  obstacle_max_height: 1.8  # metres; higher hits cannot touch the base
  max_range: 6.0          # metres in xy from the camera, for marking and clearing obstacles
  clearing_max_height: 0.5  # metres; a ray clears cells only where it passes below this height
  footprint_clear_radius: 0.2  # metres; the robot's own disc is free
  ray_stride: 2           # the obstacle layer uses every n-th pixel row and column
  affordance_stride: 2    # the affordance layer likewise
  affordance_max_range: 30.0  # metres; farther heatmap pixels are not splatted
  affordance_range_scale: 4.0 # metres; an observation's weight halves at this range
  affordance_prior_weight: 0.0  # pseudo-weight of a cold prior observation per cell

follower:                 # regulated pure pursuit (mapnav.control.follower.FollowerConfig)
  desired_v: 0.5          # m/s cruise speed (capped by the robot's max)
  lookahead_dist: 0.6     # metres, when the lookahead is not velocity scaled
  min_lookahead: 0.3      # metres
  max_lookahead: 0.9      # metres
  lookahead_time: 1.5     # seconds; lookahead = v x this when velocity scaled
  use_velocity_scaled_lookahead: true  # lookahead grows with speed (else lookahead_dist)
  rotate_to_heading_min_angle: 0.785  # radians; larger heading errors rotate in place first
  rotate_to_heading_omega: 1.2  # rad/s (capped by the robot's max)
  regulated_min_radius: 0.9 # metres; tighter arcs slow down
  regulated_min_speed: 0.15 # m/s floor of curvature and obstacle regulation
  cost_scaling_dist: 0.6  # metres; closer obstacles slow down
  cost_scaling_gain: 1.0   # how strongly near obstacles slow the robot down
  approach_dist: 0.6      # metres; slow down within this of the goal
  min_approach_v: 0.05    # m/s
  goal_xy_tolerance: 0.05 # metres; within it only the final heading is corrected
  goal_yaw_gain: 2.0      # 1/s, proportional turn to the final yaw

goals:                    # goal candidates from the fused affordance (mapnav.goals.GoalSelectionConfig)
  k: 8                    # candidates kept, best first
  min_separation_m: 1.0   # metres between candidate peaks (non-maximum suppression)
  smooth_sigma_m: 0.1     # metres; Gaussian smoothing of the layer before peak finding
  min_score: 0.05         # peaks below this are ignored
  max_goal_cost: 200      # a goal cell's cost must be below this (Nav2 costs, 0..252 inflated)
  allow_unknown: true     # goals may stand on unknown cells (at unknown_penalty_m)
  unknown_penalty_m: 0.3  # metres added to the distance of an unknown goal cell
  search_radius_m: 1.5    # metres from the peak's mass to look for an acceptable goal cell
  behind_penalty: 1.0     # metres added per metre a cell lies beyond the mass (as seen from the robot)
  interior_margin_m: 0.35 # metres; goals prefer to sit this deep inside the region's core
  interior_weight: 3.0    # metres added per metre a cell lies less than interior_margin_m inside
  core_fraction: 0.8      # the core: cells at least this fraction of the peak
  goals_from_referents: true  # between / nearest / farthest: the goal from a map of the named objects ...
  referent_min_evidence: 0.45  # ... whose cells' fused heatmap of the category is at least this
  referent_min_cells: 5   # ... in groups of at least this many cells
  beside_m: 0.45          # metres; a nearest / farthest goal stands this near the instance's seen footprint
  side_from_map: false    # left/right of, in front of, behind: the goal in the side box of the map's instances
  side_snap_m: 0.5        # ... or (side_from_map off) a goal this near such a box moves into it (0: never)

refusal:                  # when to look around, look closer, or refuse (mapnav.goals.RefusalPolicy)
  threshold: null         # peak confidence to accept; null: the grounder's own (calibrated with its weights)
  look_around_views: 6    # views in the full turn in place, the current one included (0: never look around)
  closer_look_ratio: 0.5  # below the threshold but at least this x it: drive closer and ground again (0: never)
  closer_look_m: 1.5      # the closer look drives until a view clears the threshold or the goal is this near
  look_around_first: true # look around before choosing even from a confident first view (not for along)
  explorations: 2         # still below: drive towards the view that matched best and look around there, this
  explore_m: 8.0          # often, this far each time (while half the episode's time is left); 0: refuse instead
  find_named: true        # confident, but the map holds no named object the goal is placed by: explore the same way
