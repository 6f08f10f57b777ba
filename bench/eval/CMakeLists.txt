# The evaluation library: runs and their files, worlds and routes, the
# simulator, replay and metrics, ray-cast workloads, and the pictures.
incline_add_module(eval
  src/run.cpp
  src/world.cpp
  src/outdoor_world.cpp
  src/auto_route.cpp
  src/simulator.cpp
  src/replay.cpp
  src/evaluate.cpp
  src/workload.cpp
  src/figure.cpp
  src/plots.cpp
  src/render.cpp
  src/cdr.cpp
  src/rosbag.cpp
  src/rosbag_sqlite.cpp
  src/rosbag_mcap.cpp
  src/bag_run.cpp
  src/report.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp)
find_package(nlohmann_json 3 REQUIRED)
target_link_libraries(incline_eval PUBLIC incline::core incline::raycast incline::mapping
                      nlohmann_json::nlohmann_json PRIVATE TBB::tbb yaml-cpp PkgConfig::cairo
                      SQLite::SQLite3 ZLIB::ZLIB PkgConfig::zstd PkgConfig::lz4)
target_compile_definitions(incline_eval PRIVATE INCLINE_VERSION="${PROJECT_VERSION}")
if(INCLINE_WITH_EMBREE)
  target_compile_definitions(incline_eval PRIVATE INCLINE_HAVE_EMBREE)
endif()

# The report page's script, style and vendored uPlot, built in (EmbedAssets.cmake).
set(report_assets
  uplot_js=${CMAKE_CURRENT_SOURCE_DIR}/report/vendor/uplot/uPlot.iife.min.js
  uplot_css=${CMAKE_CURRENT_SOURCE_DIR}/report/vendor/uplot/uPlot.min.css
  report_js=${CMAKE_CURRENT_SOURCE_DIR}/report/report.js
  report_css=${CMAKE_CURRENT_SOURCE_DIR}/report/report.css)
set(report_asset_files)
foreach(a IN LISTS report_assets)
  string(REGEX REPLACE "^[^=]*=" "" f "${a}")
  list(APPEND report_asset_files ${f})
endforeach()
string(REPLACE ";" "|" report_assets_arg "${report_assets}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUT=${CMAKE_CURRENT_BINARY_DIR}/report_assets.cpp
          -DNAMESPACE=incline::eval::report_assets "-DASSETS=${report_assets_arg}"
          -P ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  DEPENDS ${report_asset_files} ${PROJECT_SOURCE_DIR}/cmake/EmbedAssets.cmake
  COMMENT "Embedding the report page's assets"
  VERBATIM)
