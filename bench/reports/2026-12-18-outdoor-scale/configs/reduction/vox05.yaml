preset: outdoor
correction_sources:
  lidar: {type: pointcloud, voxel_size_m: 0.5}
