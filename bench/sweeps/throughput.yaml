# Twenty 2D runs on the paper's world at a coarse map (its five routes, four
# seeds): the grid that bench/sweeps/scaling.sh times with one worker and with
# two (one thread each).
name: throughput
worlds:
  house:
    path: "${INCLINE_SHARED_DATA:-../../../shared/data}/worlds/simple_uneven_house.dae"
    map_seed: [0, 0]
grid:
  world: house
  route: "../routes/house_*.csv"
  sensors: "2d"
  backend: embree
  map_resolution: 0.2
  seed: [1, 2, 3, 4]
run:
  threads: 1
report:
  group_by: [route]
