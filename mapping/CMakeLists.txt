add_library(incline_mapping
  src/octree_io.cpp
  src/builtin_map.cpp)
add_library(incline::mapping ALIAS incline_mapping)
set_target_properties(incline_mapping PROPERTIES EXPORT_NAME mapping OUTPUT_NAME incline_mapping)
target_include_directories(incline_mapping PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(incline_mapping
  PUBLIC incline::core incline::octomap
  PRIVATE yaml-cpp $<BUILD_INTERFACE:incline_warnings>)

install(TARGETS incline_mapping EXPORT inclineTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
