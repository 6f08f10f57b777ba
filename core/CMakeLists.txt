add_library(incline_core
  src/ray_caster.cpp
  src/beam_pattern.cpp)
add_library(incline::core ALIAS incline_core)
set_target_properties(incline_core PROPERTIES EXPORT_NAME core OUTPUT_NAME incline_core)
target_include_directories(incline_core PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(incline_core PUBLIC Eigen3::Eigen PRIVATE $<BUILD_INTERFACE:incline_warnings>)
target_compile_features(incline_core PUBLIC cxx_std_20)

install(TARGETS incline_core EXPORT inclineTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
