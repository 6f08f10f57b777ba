find_package(GTest REQUIRED)
include(GoogleTest)

# Reference data lives beside the repository (../shared/data); tests that
# need it skip with a message when it is absent.
get_filename_component(INCLINE_SHARED_DATA_DIR "${PROJECT_SOURCE_DIR}/../shared/data" ABSOLUTE)

# incline_add_test(NAME LINK targets... SOURCES files...): one GoogleTest
# executable that links only the layer it tests (and what that layer
# brings), so that a test reaching a layer above fails to build.
function(incline_add_test name)
  cmake_parse_arguments(T "" "" "LINK;SOURCES" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LINK} GTest::gtest_main
                        $<BUILD_INTERFACE:incline_warnings>)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    INCLINE_SHARED_DATA_DIR="${INCLINE_SHARED_DATA_DIR}"
    INCLINE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    $<$<BOOL:${INCLINE_WITH_EMBREE}>:INCLINE_HAVE_EMBREE>)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()

incline_add_test(test_core LINK incline::core SOURCES
  core/test_beam_pattern.cpp core/test_random.cpp core/test_pose.cpp core/test_motion_model.cpp
  core/test_resampling.cpp core/test_beam_model.cpp core/test_presets.cpp
  core/test_recovery.cpp core/test_odometry_scale.cpp core/test_odometry_heading.cpp)
# OctoMap directly: the casters' tests lay out their OcTrees in code.
incline_add_test(test_raycast LINK incline::raycast incline::octomap SOURCES
  raycast/test_conformance.cpp raycast/test_voxel_grid.cpp raycast/test_agreement.cpp
  raycast/test_surface.cpp)
incline_add_test(test_mapping LINK incline::mapping incline::octomap TBB::tbb SOURCES
  mapping/test_octree_io.cpp mapping/test_map.cpp mapping/test_elevation_builder.cpp
  mapping/test_localizer_config.cpp mapping/test_ground_surface.cpp
  mapping/test_terrain_on_grid.cpp mapping/test_map_localizer.cpp mapping/test_mesh_io.cpp
  mapping/test_voxelise.cpp)
incline_add_test(test_localizer LINK incline::mapping incline::octomap SOURCES
  mapping/test_localizer.cpp)
# ROS 2 bags: the test writes MCAP chunks with the compressors themselves.
incline_add_test(test_bag LINK incline::eval PkgConfig::zstd PkgConfig::lz4 ZLIB::ZLIB SOURCES
  eval/test_rosbag.cpp)
incline_add_test(test_eval_maps LINK incline::eval incline::octomap SOURCES
  eval/test_workload.cpp eval/test_shared_map_agreement.cpp eval/test_render.cpp)
if(INCLINE_WITH_EMBREE)  # the simulator casts with Embree
  incline_add_test(test_eval LINK incline::eval SOURCES
    eval/test_run.cpp eval/test_simulator.cpp eval/test_evaluate.cpp eval/test_outdoor_world.cpp
    eval/test_auto_route.cpp)
endif()

add_subdirectory(cli)
add_subdirectory(fuzz)
# find_package(incline) from an installed tree, in a separate CMake project.
add_test(NAME consumer.find_package
  COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR}
          -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/consumer
          -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/consumer_work
          -DREADME=${PROJECT_SOURCE_DIR}/README.md
          -P ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.cmake)
set_tests_properties(consumer.find_package PROPERTIES TIMEOUT 300)

add_subdirectory(python)
