incline_add_module(core
  src/ray_caster.cpp
  src/beam_pattern.cpp)
target_link_libraries(incline_core PUBLIC Eigen3::Eigen)
