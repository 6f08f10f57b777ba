preset: outdoor
correction_sources:
  lidar: {type: pointcloud, max_readings: 1000}
