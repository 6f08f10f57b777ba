# The paper's settings (preset: paper, core/src/presets.cpp) for the
# simulator's sensor names: the baseline to compare against the paper's
# table and MH-AMCL.
preset: paper
correction_sources:
  laser: {type: laser}
  lidar: {type: pointcloud}
