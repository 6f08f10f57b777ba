preset: outdoor
correction_sources:
  lidar: {type: pointcloud, max_readings: 0, point_step: 50}
