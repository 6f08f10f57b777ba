incline_add_module(raycast
  src/caster.cpp
  src/voxel_grid.cpp
  src/octomap_caster.cpp
  src/workload.cpp
  src/agreement.cpp)
target_link_libraries(incline_raycast PUBLIC incline::core incline::octomap PRIVATE TBB::tbb)
if(INCLINE_WITH_EMBREE)
  target_sources(incline_raycast PRIVATE src/embree_caster.cpp src/face_mesher.cpp
    src/mesh_caster.cpp)
  target_link_libraries(incline_raycast PRIVATE embree)
  target_compile_definitions(incline_raycast PRIVATE INCLINE_HAVE_EMBREE)
endif()
