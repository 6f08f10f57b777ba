correction_sources:
  laser: {type: laser}
  lidar: {type: pointcloud, max_perception_distance: 100.0, effective_readings: 600}
