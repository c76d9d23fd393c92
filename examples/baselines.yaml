# Every shipped strategy on the four worlds of the seed thesis, near and far starts, 3 robots
# (issue 15 part 4). Three runs per grid point, to keep the batch runnable on a laptop (9 x 8 x 3
# = 216 runs); --runs 10 gives the thesis' sample size. The table and the command are in
# docs/strategies.md ("All strategies on the four worlds").
#
#   mrexplore batch --config examples/baselines.yaml --out baselines_batch
#   mrexplore report baselines_batch --baseline cfe          # add --bound for the "x bound" column
#
# Run r of every grid point uses seed + r - 1 (common random numbers: paired comparisons).
name: baselines
worlds: [blocks, maze, office, warehouse]
starts: [near, far]
strategies: [cfe, rrt, nearest, greedy, burgard, minpos, hungarian, mmpf, fplus]
robots: [3]
runs: 3
seed: 1
settings:
  # the seed's defaults, spelled out as in examples/thesis.yaml
  sim.stop_at: 0.95
  sim.max_time: 1800
  sim.eval_hz: 2.0
  mapping.map_update_interval: 2.0
strategy_settings: {}
