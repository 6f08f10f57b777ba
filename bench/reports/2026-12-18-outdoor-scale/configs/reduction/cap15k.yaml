preset: outdoor
correction_sources:
  lidar: {type: pointcloud}
