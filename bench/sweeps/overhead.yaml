# Twenty trivially short runs (10 m on the built-in world, 2D lidar, a
# coarse map): what a sweep spends per run outside the runs themselves
# (session.json's overhead_s_per_run).
name: overhead
grid:
  world: builtin
  route: "auto:10"
  sensors: "2d"
  backend: terrain
  map_resolution: 0.2
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20]
run:
  settle: 2
  threads: 1
