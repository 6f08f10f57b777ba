# A project outside incline that finds the installed package, as a ROS 2
# node or a Nav2 plugin would: `consumer` links incline::raycast and casts;
# `readme_localizer` compiles the README's localizer example against
# incline::mapping alone (the production layer), unchanged.
cmake_minimum_required(VERSION 3.22)
project(incline_consumer LANGUAGES C CXX)
find_package(incline REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE incline::raycast)

if(NOT EXISTS "${INCLINE_README}")
  message(FATAL_ERROR "INCLINE_README must name incline's README.md")
endif()
file(READ "${INCLINE_README}" readme)
string(FIND "${readme}" "<!-- consumer:localizer" at)
if(at EQUAL -1)
  message(FATAL_ERROR "${INCLINE_README}: no consumer:localizer block")
endif()
string(SUBSTRING "${readme}" ${at} -1 readme)
string(FIND "${readme}" "```cpp\n" begin)
math(EXPR begin "${begin} + 7")
string(SUBSTRING "${readme}" ${begin} -1 readme)
string(FIND "${readme}" "```" end)
string(SUBSTRING "${readme}" 0 ${end} block)
# The block's #include lines go first, the rest into a function body.
string(REGEX MATCHALL "#include [^\n]*\n" includes "${block}")
string(REGEX REPLACE "#include [^\n]*\n" "" body "${block}")
string(REPLACE ";" "" includes "${includes}")
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/readme_localizer.cpp
"// Generated from README.md's localizer example.
${includes}
void readme_localizer(double t, const incline::Pose3& odom_to_base, double roll, double pitch,
                      const incline::Scan2D& scan, const incline::Pose3& base_to_laser,
                      const incline::PointCloud& cloud, const incline::Pose3& base_to_lidar) {
${body}
  (void)e;
}
int main(int argc, char**) {
  if (argc > 1) readme_localizer(0.0, {}, 0.0, 0.0, {}, {}, {}, {});
  return 0;
}
")
add_executable(readme_localizer ${CMAKE_CURRENT_BINARY_DIR}/readme_localizer.cpp)
target_link_libraries(readme_localizer PRIVATE incline::mapping)
