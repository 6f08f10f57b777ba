# A project outside incline that finds the installed package and links
# incline::raycast, as a ROS 2 node or a Nav2 plugin would.
cmake_minimum_required(VERSION 3.22)
project(incline_consumer LANGUAGES C CXX)
find_package(incline REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE incline::raycast)
