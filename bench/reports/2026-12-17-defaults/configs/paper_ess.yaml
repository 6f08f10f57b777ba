preset: paper
reseed_ess_fraction: 0.1
translation_noise: 0.1
rotation_noise: 0.1
heading_noise_per_m: 0.02
reseed_noise_xy: 0.02
reseed_noise_yaw: 0.01
correction_sources:
  laser: {type: laser}
  lidar: {type: pointcloud}
