find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_executable(incline
  cli/main.cpp
  cli/raycast_commands.cpp
  cli/map_commands.cpp
  cli/bench_commands.cpp
  cli/eval_commands.cpp)
target_link_libraries(incline PRIVATE
  incline::raycast incline::mapping incline::eval CLI11::CLI11 nlohmann_json::nlohmann_json incline_warnings)
target_compile_definitions(incline PRIVATE INCLINE_VERSION="${PROJECT_VERSION}")
install(TARGETS incline RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
