add_library(incline_raycast
  src/caster.cpp
  src/voxel_grid.cpp
  src/octomap_caster.cpp
  src/workload.cpp
  src/agreement.cpp)
add_library(incline::raycast ALIAS incline_raycast)
set_target_properties(incline_raycast PROPERTIES EXPORT_NAME raycast OUTPUT_NAME incline_raycast)
target_include_directories(incline_raycast PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(incline_raycast
  PUBLIC incline::core incline::octomap
  PRIVATE TBB::tbb $<BUILD_INTERFACE:incline_warnings>)
if(INCLINE_WITH_EMBREE)
  target_sources(incline_raycast PRIVATE src/embree_caster.cpp src/face_mesher.cpp)
  target_link_libraries(incline_raycast PRIVATE embree)
  target_compile_definitions(incline_raycast PRIVATE INCLINE_HAVE_EMBREE)
endif()

install(TARGETS incline_raycast EXPORT inclineTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
