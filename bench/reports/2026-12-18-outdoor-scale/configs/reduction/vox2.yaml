preset: outdoor
correction_sources:
  lidar: {type: pointcloud, voxel_size_m: 2.0}
