# bench/: the evaluation library (eval/), the Google Benchmark suites,
# the experiment scripts, their configs, routes and reports.
add_subdirectory(eval)

if(NOT INCLINE_BUILD_BENCHMARKS)
  return()
endif()
find_package(benchmark REQUIRED)
get_filename_component(INCLINE_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

add_executable(raycast_bench raycast_bench.cpp)
target_link_libraries(raycast_bench PRIVATE incline::raycast incline::mapping incline::eval benchmark::benchmark
                      $<BUILD_INTERFACE:incline_warnings>)
target_compile_definitions(raycast_bench PRIVATE INCLINE_SHARED_DATA_DIR="${INCLINE_SHARED_DATA_DIR}")

add_executable(correction_bench correction_bench.cpp)
target_link_libraries(correction_bench PRIVATE incline::raycast incline::mapping incline::eval benchmark::benchmark
                      $<BUILD_INTERFACE:incline_warnings>)
target_compile_definitions(correction_bench PRIVATE
  INCLINE_SHARED_DATA_DIR="${INCLINE_SHARED_DATA_DIR}"
  $<$<BOOL:${INCLINE_WITH_EMBREE}>:INCLINE_HAVE_EMBREE>)

add_executable(bag_bench bag_bench.cpp)
target_link_libraries(bag_bench PRIVATE incline::eval benchmark::benchmark
                      $<BUILD_INTERFACE:incline_warnings>)
target_compile_definitions(bag_bench PRIVATE INCLINE_SHARED_DATA_DIR="${INCLINE_SHARED_DATA_DIR}")
