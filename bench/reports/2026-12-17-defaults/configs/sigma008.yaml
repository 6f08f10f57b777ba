init_error_x: 0.3
init_error_y: 0.3
init_error_yaw: 0.1
correction_sources:
  laser: {type: laser, distance_perception_error: 0.08}
  lidar: {type: pointcloud, distance_perception_error: 0.08, max_readings: 0}
