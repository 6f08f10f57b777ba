init_error_x: 0.3
init_error_y: 0.3
init_error_yaw: 0.1
correction_sources:
  laser: {type: laser}
  lidar: {type: pointcloud, max_readings: 0}  # ran before the 15,000 cap
