preset: outdoor
correction_sources:
  lidar: {type: pointcloud, voxel_size_m: 1.0}
