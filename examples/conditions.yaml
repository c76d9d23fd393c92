# cfe, rrt and nearest under the real-world conditions of docs/conditions.md, one batch per
# condition (each condition is a setting, so --set picks it for the whole batch):
#
#   mrexplore batch --config examples/conditions.yaml --out cond_off
#   mrexplore batch --config examples/conditions.yaml --out cond_comms --set comms.radius=5
#   mrexplore batch --config examples/conditions.yaml --out cond_fail --set failures.schedule=2@60
#   mrexplore batch --config examples/conditions.yaml --out cond_drift --set odometry.drift=true
#
# and docs/conditions.md's table from the three results.csv files. Off (the first batch) is the
# thesis' set-up: unlimited communication, no failures.
name: conditions
worlds: [office]
starts: [far]
strategies: [cfe, rrt, nearest]
robots: [3]
runs: 2
seed: 1
settings:
  sim.max_time: 900
  comms.radius: 0           # 0: no radio model; e.g. 5 [m] for limited communication
  comms.line_of_sight: false
  comms.relay: true
  failures.schedule: ""     # e.g. "2@60": robot 2 stops at 60 s
  failures.rate: 0.0        # [1/s] per robot, exponential, seeded from the run seed
