# Where the kidnap recovery helps and where it hurts (issue 20): the paper
# world's five routes with the 2D lidar alone, on the voxel (embree) and the
# terrain casters, at two map resolutions, with the recovery on and off.
#   python3 -m incline.sweep bench/sweeps/recovery.yaml --out out/recovery
name: recovery
worlds:
  house:
    path: "${INCLINE_SHARED_DATA:-../../../shared/data}/worlds/simple_uneven_house.dae"
    map_seed: [0, 0]
grid:
  world: house
  route: "../routes/house_*.csv"
  sensors: "2d"
  backend: [embree, terrain]
  map_resolution: [0.1, 0.2]
  seed: 1
  keys:
    recovery: [true, false]
run:
  threads: 1
report:
  group_by: [backend, map_resolution, recovery]
  metrics: [translation_mean_m, translation_max_m, yaw_mean_rad, replay.recoveries,
            replay.recovery_searches, realtime_factor]
