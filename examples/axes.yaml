# A sensor study: how the lidar's beam count and range noise change CFE and RRT exploration.
# Any key that `mrexplore params` lists can be an axis; its values are parsed and checked like
# `--set key=value`, and every axis is crossed with the grid:
#   2 worlds x 1 start x 2 strategies x 1 team size x lidar.beams (3) x lidar.noise_sigma (2)
#   x 5 runs = 120 runs
#
#   mrexplore batch --config examples/axes.yaml --out sensor_batch
#   mrexplore report sensor_batch --by lidar.beams     # metrics against the beam count
#
# The same from the command line: mrexplore batch --worlds office,warehouse --runs 5
#   --axis lidar.beams=180,360,720 --axis lidar.noise_sigma=0.01,0.05 --out sensor_batch
# Each axis is a column of results.csv and part of each run folder's name
# (runs/n3/office_near_cfe_lidar.beams-180_lidar.noise_sigma-0.01_1); run r of every cell
# uses seed + r - 1, so runs pair up across axis values as well as across strategies.
name: sensor-study
worlds: [office, warehouse]
starts: [near]
strategies: [cfe, rrt]
robots: [3]
runs: 5
seed: 1
settings:
  sim.max_time: 1800
axes:
  lidar.beams: [180, 360, 720]      # the seed's URDF: 720
  lidar.noise_sigma: [0.01, 0.05]   # the seed's URDF: 0.01 m
