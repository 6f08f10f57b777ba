incline_add_module(core
  src/ray_caster.cpp
  src/beam_pattern.cpp
  src/pose.cpp
  src/motion_model.cpp
  src/odometry_scale.cpp
  src/odometry_heading.cpp
  src/terrain.cpp
  src/beam_model.cpp
  src/correction.cpp
  src/recovery.cpp
  src/resampling.cpp
  src/estimate.cpp
  src/localizer.cpp
  src/presets.cpp
  src/mesh.cpp)
target_link_libraries(incline_core PUBLIC Eigen3::Eigen)
