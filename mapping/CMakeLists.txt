# Maps and the production layer: the map format and its files, maps built
# from clouds and meshes, the casters a map makes, the localizer's
# configuration file, and MapLocalizer (map file + config file -> Localizer).
incline_add_module(mapping
  src/octree_io.cpp
  src/pgm.cpp
  src/map.cpp
  src/voxelise.cpp
  src/elevation_builder.cpp
  src/map_compare.cpp
  src/point_source.cpp
  src/pcd_source.cpp
  src/ground_surface.cpp
  src/map_casters.cpp
  src/scan_map.cpp
  src/localizer_config.cpp
  src/map_localizer.cpp)
target_link_libraries(incline_mapping PUBLIC incline::core incline::raycast incline::octomap
                      PRIVATE yaml-cpp assimp::assimp TBB::tbb ${PCL_LIBRARIES})
if(INCLINE_WITH_EMBREE)
  target_compile_definitions(incline_mapping PRIVATE INCLINE_HAVE_EMBREE)
endif()
# PCL's headers stay inside pcd_source.cpp. Its include list holds
# /usr/include itself, which must not become a -I (it breaks #include_next).
set(incline_pcl_includes ${PCL_INCLUDE_DIRS})
list(REMOVE_ITEM incline_pcl_includes /usr/include)
set_source_files_properties(src/pcd_source.cpp PROPERTIES INCLUDE_DIRECTORIES "${incline_pcl_includes}")
target_compile_definitions(incline_mapping PRIVATE ${PCL_DEFINITIONS})
