# The paper's simulation experiment (bench/paper_experiment.sh's grid) as a
# sweep: its world, the five routes, the 2D lidar, the 3D lidar and both on
# the Embree backend, the 2D lidar also planar and on the OctoMap backend.
#   python3 -m incline.sweep bench/sweeps/paper.yaml --out out/paper-sweep
#   python3 bench/paper_table.py --sweep out/paper-sweep
# INCLINE_SHARED_DATA names the shared data folder (default: ../shared/data
# beside the repository).
name: paper
worlds:
  house:
    path: "${INCLINE_SHARED_DATA:-../../../shared/data}/worlds/simple_uneven_house.dae"
    map_seed: [0, 0]
grid:
  world: house
  route: "../routes/house_*.csv"
  map_resolution: 0.1
  seed: 1
combinations:
  - {label: embree, sensors: "2d", backend: embree}
  - {label: embree, sensors: "3d", backend: embree}
  - {label: embree, sensors: "2d,3d", backend: embree}
  - {label: planar, sensors: "2d", backend: embree, keys: {planar: true}}
  - {label: octomap, sensors: "2d", backend: octomap}
run:
  threads: 1
report:
  group_by: [sensors, label]
  metrics: [translation_mean_m, translation_max_m, yaw_mean_rad, yaw_max_rad, correct_ms_mean,
            realtime_factor]
