cmake_minimum_required(VERSION 3.22)

# The one place the version is written; the CLI, the package config and the
# Python module all take it from here.
project(incline VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "6-DoF Monte Carlo localization on non-planar terrain with Embree ray casting")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(INCLINE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(INCLINE_BUILD_BENCHMARKS "Build the Google Benchmark suites" ON)
option(INCLINE_BUILD_CLI "Build the incline command-line tool" ON)
option(INCLINE_WITH_EMBREE "Build the Embree ray-casting backend" ON)
option(INCLINE_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# GCC/Clang sanitizers for everything built here, e.g. address,undefined
# (tests/sanitize.sh, which CI runs); empty = none.
set(INCLINE_SANITIZE "" CACHE STRING "-fsanitize= list for every target (address,undefined, thread)")
if(INCLINE_SANITIZE)
  add_compile_options(-fsanitize=${INCLINE_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${INCLINE_SANITIZE})
endif()

# The Python module is built for Debian's interpreter (the python3 first on
# PATH may be another one, without numpy), by default when pybind11 is there.
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the module is built for")
endif()
find_package(Python 3 COMPONENTS Interpreter Development.Module)
set(PYBIND11_FINDPYTHON ON)
if(Python_FOUND)
  find_package(pybind11 2.6 CONFIG QUIET)
endif()
if(pybind11_FOUND)
  set(incline_python_default ON)
else()
  set(incline_python_default OFF)
endif()
option(INCLINE_BUILD_PYTHON "Build the Python module (needs pybind11)" ${incline_python_default})
if(INCLINE_BUILD_PYTHON AND NOT pybind11_FOUND)
  message(FATAL_ERROR "INCLINE_BUILD_PYTHON is ON but pybind11 was not found (pybind11-dev)")
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)
include(InclineWarnings)
include(InclineModule)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(octomap REQUIRED)
find_package(TBB REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(assimp REQUIRED)
# The evaluation's pictures are drawn with Cairo (fonts: fonts-dejavu-core).
find_package(PkgConfig REQUIRED)
pkg_check_modules(cairo REQUIRED IMPORTED_TARGET cairo)
# ROS 2 bags (incline::eval): SQLite3 storage, MCAP's zstd and lz4 chunks and
# its CRC-32 (zlib).
find_package(SQLite3 REQUIRED)
find_package(ZLIB REQUIRED)
pkg_check_modules(zstd REQUIRED IMPORTED_TARGET libzstd)
pkg_check_modules(lz4 REQUIRED IMPORTED_TARGET liblz4)
# Debian 12's PCL pulls in VTK, whose targets need MPI::MPI_C: find MPI first
# (see debian12_build_notes.md in the shared reference folder).
find_package(MPI REQUIRED COMPONENTS C)
find_package(PCL 1.10 REQUIRED COMPONENTS common io)
if(INCLINE_WITH_EMBREE)
  # A requested backend whose dependency is missing is a configure error.
  find_package(embree 3 REQUIRED)
endif()

# OctoMap 1.9 exports un-namespaced targets without usage requirements; wrap
# them once so the rest of the build links incline::octomap.
add_library(incline_octomap INTERFACE)
add_library(incline::octomap ALIAS incline_octomap)
target_include_directories(incline_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(incline_octomap INTERFACE ${OCTOMAP_LIBRARIES})
set_target_properties(incline_octomap PROPERTIES EXPORT_NAME octomap)

add_subdirectory(core)
add_subdirectory(raycast)
add_subdirectory(mapping)
add_subdirectory(bench)  # the evaluation library (bench/eval); benchmarks behind the option
add_subdirectory(bindings)  # the CLI and the Python module, each behind its option
if(INCLINE_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install / export -------------------------------------------------------
include(CMakePackageConfigHelpers)
install(TARGETS incline_octomap EXPORT inclineTargets)
install(EXPORT inclineTargets NAMESPACE incline::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/incline)
configure_package_config_file(cmake/inclineConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/inclineConfig.cmake
  INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/incline)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/inclineConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/inclineConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/inclineConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/incline)

# ---- lint ------------------------------------------------------------------
find_program(CLANG_FORMAT_EXE NAMES clang-format clang-format-14)
if(CLANG_FORMAT_EXE)
  file(GLOB_RECURSE INCLINE_FORMAT_SOURCES CONFIGURE_DEPENDS
       ${CMAKE_CURRENT_SOURCE_DIR}/core/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/raycast/*.[ch]pp
       ${CMAKE_CURRENT_SOURCE_DIR}/mapping/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/bindings/*.[ch]pp
       ${CMAKE_CURRENT_SOURCE_DIR}/bench/*.[ch]pp ${CMAKE_CURRENT_SOURCE_DIR}/tests/*.[ch]pp)
  add_custom_target(lint
    COMMAND ${CLANG_FORMAT_EXE} --dry-run --Werror ${INCLINE_FORMAT_SOURCES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
    COMMENT "clang-format check (run the 'format' target to fix)")
  add_custom_target(format
    COMMAND ${CLANG_FORMAT_EXE} -i ${INCLINE_FORMAT_SOURCES}
    WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
endif()
