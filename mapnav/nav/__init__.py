"""The navigator's parts: its configuration, the decision (look around, closer look, refuse), the drive
(refine, fade, replan, recover) and the episode's result. `mapnav.navigator.Navigator` runs them in
sequence against the simulator; the rules here take plain values (scores, distances, costs)."""
