# A small example grid: 8 short runs on the built-in world at a coarse map,
# a few minutes on a 2-core machine.
#   python3 -m incline.sweep bench/sweeps/smoke.yaml --out out/sweep-smoke
name: smoke
grid:
  world: builtin
  route: "auto:20"          # 20 m planned on the world from each seed
  sensors: ["2d", "2d,3d"]
  backend: terrain
  map_resolution: 0.2
  seed: [1, 2]
  keys:
    max_particles: [100, 200]
run:
  settle: 3
  threads: 1                # each run on one core; the workers run side by side
report:
  group_by: [sensors, max_particles]
  metrics: [translation_mean_m, translation_max_m, yaw_mean_rad, correct_ms_mean]
