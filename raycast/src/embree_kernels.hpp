#pragma once
// The Embree backend's per-ray arithmetic: checking and normalising rays, and
// turning Embree's hit on a voxel quad, a leaf box or a surface triangle into
// the contract's answer. The scalar functions and their lane-parallel twins
// (16 lanes at once, vector code picked when the program loads) sit side by
// side in embree_kernels.cpp, which must compute the same bits: that file
// alone is built with the floating-point flags that guarantee it
// (raycast/CMakeLists.txt).

#include <cstdint>

#include <embree3/rtcore.h>

#include "face_mesher.hpp"
#include "incline/core/ray_caster.hpp"
#include "incline/raycast/voxel_grid.hpp"
#include "ray_math.hpp"

namespace incline::raycast::detail {

inline constexpr int kLanes = 16;  // the packet width the lane-parallel kernels serve

/// An occupied octree leaf: finest-level keys [lo, lo + size) on each axis,
/// and its metric bounds (the kLeafBoxes geometry).
struct LeafBox {
  std::array<std::uint16_t, 3> lo;
  std::uint16_t size;
  float lower[3];
  float upper[3];
};

/// A voxel quad as the lane-parallel hit resolution reads it: the finest
/// keys it covers on each axis, offset by KeySpace::kTreeMaxVal (on the face
/// axis: the layer of the voxels it bounds, twice), its face axis, and
/// whether it is those voxels' upper face on that axis.
struct QuadKeys {
  std::int32_t lo[3];
  std::int32_t hi[3];
  std::int32_t axis;
  std::int32_t upper;
};

QuadKeys keys_of(const FaceQuad& f);

/// What the kernels read of a built scene. Pointers into the scene's arrays.
struct HitScene {
  const VoxelGrid* grid{nullptr};                ///< origin occupancy
  KeySpace keys;                                 ///< the grid's key space
  const FaceQuad* quads{nullptr};                ///< kMergedQuads, kUnitQuads; else null
  const QuadKeys* quad_keys{nullptr};            ///< the same quads, for resolve_quad_hits
  const LeafBox* boxes{nullptr};                 ///< kLeafBoxes; else null
  unsigned voxel_geom{RTC_INVALID_GEOMETRY_ID};  ///< the voxels' Embree geometry ID
  double face_inset{0.0};                        ///< CasterParams::face_inset_voxels
  double inv_resolution{10.0};
  float res_f{0.1F};  ///< the resolution, rounded up to a float
};

/// The last origin seen, and what it was: beams of one particle share it.
struct OriginCache {
  Eigen::Vector3f origin{Eigen::Vector3f::Constant(kNaN)};
  RayStatus status{RayStatus::kInvalidRay};  // kHit: free, trace from it
  VoxelKey key{0, 0, 0};
};

/// Makes `cache` describe `origin`.
void refresh(const HitScene& scene, OriginCache& cache, const Eigen::Vector3f& origin);

/// Checks one ray. Returns true when it must be traced, with `dir` its unit
/// direction as detail::unit_direction computes it; otherwise writes its
/// final result (invalid ray, origin occupied or outside the map).
bool prepare(const HitScene& scene, const Ray& ray, RayResult& out, Eigen::Vector3f& dir,
             OriginCache& cache);

/// Turns Embree's hit on primitive `prim` of geometry `geom` at distance
/// `tfar`, with Embree's (unnormalised) geometric normal `ng`, into a result:
/// the exact voxel for a voxel quad or leaf box; for a surface triangle or an
/// inset face, Embree's distance and the voxel the hit point is in.
void resolve_hit(const HitScene& scene, const Ray& ray, const Eigen::Vector3f& dir, unsigned geom,
                 unsigned prim, float tfar, const Eigen::Vector3f& ng, RayResult& out);

/// What resolve_quad_hits finds for each lane of a 16-wide packet.
struct QuadHits {
  alignas(64) float centre[3][kLanes];
  alignas(64) float range[kLanes];
  alignas(64) float incidence[kLanes];
  alignas(64) std::int32_t done[kLanes];  // 1: resolved here; 0: needs resolve_hit
};

/// resolve_hit's voxel-quad arithmetic for every lane of packet `rh` at
/// once, op for op (so the same bits). A lane is left to resolve_hit
/// (done = 0) where the scalar code takes a branch this does not: the hit
/// point off its quad (the ray grazed an edge), a ray leaving the voxel
/// through the face, a hit near max range (castRay's exact centre test), or a
/// hit on anything but a voxel quad. Needs quads without inset.
void resolve_quad_hits(const RTCRayHit16& rh, const int* valid, const float* max_range,
                       const HitScene& scene, QuadHits& out);

/// prepare's checks and normalisation for a full 16-wide packet whose
/// origins and raw directions are already in `rh` and max ranges in
/// `max_range`: a lane is traced (valid = -1) when its origin is `origin`
/// and that origin is free (`origin_free`), its direction is finite and
/// non-zero and its max range positive; its direction is then made unit and
/// Embree's far distance set to max range + `trace_extra`. Returns the number
/// of lanes left for prepare.
int load_lanes(const float* origin, bool origin_free, float trace_extra, const float* max_range,
               RTCRayHit16& rh, int* valid);

}  // namespace incline::raycast::detail
