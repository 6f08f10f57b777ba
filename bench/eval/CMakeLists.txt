# The evaluation library: runs and their files, worlds and routes, the
# simulator, replay and metrics, ray-cast workloads, and the pictures.
incline_add_module(eval
  src/run.cpp
  src/world.cpp
  src/outdoor_world.cpp
  src/auto_route.cpp
  src/simulator.cpp
  src/replay.cpp
  src/evaluate.cpp
  src/workload.cpp
  src/figure.cpp
  src/plots.cpp
  src/render.cpp
  src/cdr.cpp
  src/rosbag.cpp
  src/rosbag_sqlite.cpp
  src/rosbag_mcap.cpp
  src/bag_run.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(incline_eval PUBLIC incline::core incline::raycast incline::mapping
                      nlohmann_json::nlohmann_json PRIVATE TBB::tbb yaml-cpp PkgConfig::cairo
                      SQLite::SQLite3 ZLIB::ZLIB PkgConfig::zstd PkgConfig::lz4)
if(INCLINE_WITH_EMBREE)
  target_compile_definitions(incline_eval PRIVATE INCLINE_HAVE_EMBREE)
endif()
