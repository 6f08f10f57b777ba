# The ray casters behind core's contract: OctoMap's castRay (the reference),
# the Embree BVH over the voxels, Embree over a triangle mesh.
incline_add_module(raycast
  src/batched_caster.cpp
  src/octree_ray_caster.cpp
  src/voxel_grid.cpp
  src/octomap_caster.cpp
  src/agreement.cpp
  src/octree_boxes.cpp
  src/surface.cpp
  src/voxel_centroids.cpp)
target_link_libraries(incline_raycast PUBLIC incline::core incline::octomap PRIVATE TBB::tbb)
if(INCLINE_WITH_EMBREE)
  target_sources(incline_raycast PRIVATE
    src/embree_caster.cpp    # tracing: rays into packets, Embree's hits into results
    src/embree_scene.cpp     # the BVH: voxel quads or leaf boxes, surface triangles
    src/embree_kernels.cpp   # per-ray arithmetic, scalar and lane-parallel
    src/face_mesher.cpp
    src/mesh_caster.cpp)
  target_link_libraries(incline_raycast PRIVATE embree)
  target_compile_definitions(incline_raycast PRIVATE INCLINE_HAVE_EMBREE)
  # The kernels' lane-parallel hit resolution must give the scalar code's
  # bits: never fuse a multiply and an add, so that every instruction set
  # rounds as the scalar path and OctoMap do; and let branch-free selects over
  # divisions and square roots vectorise (errno and FP traps are never read).
  set_source_files_properties(src/embree_kernels.cpp PROPERTIES
    COMPILE_OPTIONS "-ffp-contract=off;-fno-math-errno;-fno-trapping-math")
endif()
