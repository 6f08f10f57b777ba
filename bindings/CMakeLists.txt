# The two faces of the library: the `incline` CLI and the Python module.
if(INCLINE_BUILD_CLI)
  find_package(CLI11 REQUIRED)
  add_executable(incline
    cli/main.cpp
    cli/raycast_commands.cpp
    cli/map_commands.cpp
    cli/bench_commands.cpp
    cli/eval_commands.cpp
    cli/world_commands.cpp
    cli/bag_commands.cpp)
  target_link_libraries(incline PRIVATE
    incline::raycast incline::mapping incline::eval CLI11::CLI11 TBB::tbb incline_warnings)
  target_compile_definitions(incline PRIVATE INCLINE_VERSION="${PROJECT_VERSION}")
  install(TARGETS incline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

if(INCLINE_BUILD_PYTHON)
  add_subdirectory(python)
endif()
