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
if(INCLINE_WITH_EMBREE)
  # The Embree backend's lane-parallel hit resolution (resolve_quad_hits):
  # never fuse a multiply and an add, so that every instruction set rounds
  # as the scalar path and OctoMap do; and let branch-free selects over
  # divisions and square roots vectorise (errno and FP traps are never read).
  set_source_files_properties(src/embree_caster.cpp PROPERTIES
    COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
endif()
