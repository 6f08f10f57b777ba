preset: paper
translation_noise: 0.01
rotation_noise: 0.01
correction_sources:
  laser: {type: laser}
  lidar: {type: pointcloud}
