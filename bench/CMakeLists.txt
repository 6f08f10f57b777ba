# The evaluation harness: runs, the simulator, replay, metrics, plots.
incline_add_module(eval
  src/run.cpp
  src/simulator.cpp
  src/replay.cpp
  src/plots.cpp
  src/evaluate.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(incline_eval PUBLIC incline::core incline::raycast incline::mapping
                      nlohmann_json::nlohmann_json PRIVATE yaml-cpp)
if(INCLINE_WITH_EMBREE)
  target_compile_definitions(incline_eval PRIVATE INCLINE_HAVE_EMBREE)
endif()

if(NOT INCLINE_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
get_filename_component(INCLINE_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_executable(raycast_bench raycast_bench.cpp)
target_link_libraries(raycast_bench PRIVATE incline::raycast incline::mapping benchmark::benchmark
                      $<BUILD_INTERFACE:incline_warnings>)
target_compile_definitions(raycast_bench PRIVATE INCLINE_SHARED_DATA_DIR="${INCLINE_SHARED_DATA_DIR}")

add_executable(correction_bench correction_bench.cpp)
target_link_libraries(correction_bench PRIVATE incline::raycast incline::mapping benchmark::benchmark
                      $<BUILD_INTERFACE:incline_warnings>)
target_compile_definitions(correction_bench PRIVATE
  INCLINE_SHARED_DATA_DIR="${INCLINE_SHARED_DATA_DIR}"
  $<$<BOOL:${INCLINE_WITH_EMBREE}>:INCLINE_HAVE_EMBREE>)
