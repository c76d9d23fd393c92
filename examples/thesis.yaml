# The seed thesis' evaluation (section 5, Table 1, Table 2, Fig. 13, Appendix K):
# CFE against RRT-exploration, a team of 3 robots, 10 runs per grid point, in the four worlds.
# The thesis ran the near configuration (its stats.txt / overlaps.txt samples show only near
# runs); far is added here for robustness, as the thesis' set-up provides it.
#
#   mrexplore batch --config examples/thesis.yaml --out thesis_batch
#   mrexplore report thesis_batch            # baseline rrt: % diff = (cfe - rrt) / rrt * 100
#
# Run r of every grid point uses seed + r - 1 (common random numbers: paired comparisons).
name: thesis
worlds: [blocks, maze, office, warehouse]
starts: [near, far]
strategies: [cfe, rrt]
robots: [3]
runs: 10
seed: 1
settings:
  # the seed's defaults, spelled out so that the file captures the whole evaluation
  sim.stop_at: 0.95
  sim.max_time: 1800
  sim.eval_hz: 2.0
  mapping.map_update_interval: 2.0
strategy_settings: {}
