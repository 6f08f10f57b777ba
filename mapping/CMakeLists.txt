incline_add_module(mapping
  src/octree_io.cpp
  src/builtin_map.cpp
  src/pgm.cpp
  src/map.cpp
  src/elevation_builder.cpp
  src/map_compare.cpp
  src/point_source.cpp
  src/render.cpp)
target_link_libraries(incline_mapping PUBLIC incline::core incline::octomap PRIVATE yaml-cpp assimp::assimp PNG::PNG)
