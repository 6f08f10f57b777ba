#pragma once
/// \file
/// Ray casters over an OctoMap: the common base of the voxel backends (with
/// OctoMap's own `castRay` signature), their parameters, and the factory that
/// picks one by name.

#include <cstddef>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <octomap/octomap_types.h>

#include "incline/raycast/batched_caster.hpp"

namespace octomap {
class OcTree;
}

namespace incline::raycast {

class VoxelCentroids;

/// Options shared by the backends. Each field: what it does and where its
/// default comes from (measurements: bench/reports/parameter-defaults.md).
struct CasterParams {
  /// Threads one `cast` call may use, 0 = all cores (its own TBB arena,
  /// never process-wide limits)
  int threads{0};
  int packet_width{16};  ///< Embree: rays traced together (1, 4, 8, 16); measured fastest
  /// Embree: what the BVH is built over.
  enum class Geometry {
    /// Merged quads, unless they outnumber the occupied leaves by more than
    /// 1.5x, then leaf boxes (measured).
    kAuto,
    /// Exposed voxel faces merged into maximal coplanar rectangles (greedy
    /// meshing).
    kMergedQuads,
    kUnitQuads,  ///< one quad per exposed voxel face
    kLeafBoxes,  ///< one user-geometry box per occupied octree leaf (slab test)
  };
  Geometry geometry{Geometry::kAuto};
  /// Embree: RTC_SCENE_FLAG_ROBUST (without it packets can step past a flat
  /// merged quad); measured free
  bool robust{true};
  bool high_quality_bvh{false};  ///< Embree: RTC_BUILD_QUALITY_HIGH (a slower build)
  /// Embree, 16-wide: check, normalise and resolve a packet's hits in vector
  /// code, bit for bit the lane-by-lane answers; off only to measure it
  bool lane_parallel{true};
  /// Embree quads: voxels to move every exposed face inward (0.5 = the
  /// mid-plane, what the "terrain" caster uses). Not 0 breaks the exact-voxel
  /// contract: the range is to the inset face, the voxel the hit point's.
  double face_inset_voxels{0.0};
  /// Embree quads with an inset: each exposed face of a voxel listed here
  /// at its surface's centroid on the face's axis instead (the others at
  /// `face_inset_voxels`); only coplanar faces at the same place merge.
  /// Read while the caster is built, not kept.
  const VoxelCentroids* centroids{nullptr};
  /// OctoMap: clip each ray to the occupied voxels' bounding box before
  /// castRay (same answers, less walking; off = upstream's plain castRay)
  bool clip_to_map{true};
  /// Embree, benchmarks only: the engine's bare traversal on the same rays
  /// (copy into 16-wide packets, rtcIntersect16, Embree's distance out): no
  /// origin check, no voxel, no max-range rule. Breaks the contract; it
  /// measures what the contract costs over the engine's limit.
  bool bare_traversal{false};
};

/// What building a caster cost.
struct BuildInfo {
  double build_s{0.0};          ///< wall time of the constructor
  std::size_t memory_bytes{0};  ///< memory held by the acceleration structure
  std::size_t primitives{0};    ///< quads (Embree) or octree leaves (OctoMap)
  std::string representation;   ///< e.g. "merged-quads", "octree"
};

/// A ray caster built from an `octomap::OcTree`. Adds to the batched contract
/// a single-ray call with the exact signature and meaning of OctoMap's
/// `OcTree::castRay`, so code written against OctoMap switches by changing
/// the object it calls.
class OctreeRayCaster : public BatchedCaster {
 public:
  /// Mirrors `OccupancyOcTreeBase::castRay` (the name is kept on purpose).
  /// Returns true on a hit and sets `end` to the centre of the hit voxel
  /// (true also when the origin itself is occupied, with `end` its centre).
  /// `maxRange <= 0` means unlimited. Returns false when nothing occupied lies
  /// within range; `end` is then set to `origin + maxRange * direction`
  /// (OctoMap leaves the centre of the last voxel it visited there), or left
  /// unchanged for an unlimited range, a zero direction or an origin outside
  /// the tree. Unlike OctoMap it never prints. `ignoreUnknown = false` (stop
  /// at unknown space) is answered by the OctoMap backend only; the Embree
  /// backend throws std::invalid_argument for it.
  bool castRay(const octomap::point3d& origin, const octomap::point3d& direction,
               octomap::point3d& end, bool ignoreUnknown = false, double maxRange = -1.0) const;

  /// Cost of building this caster.
  [[nodiscard]] virtual const BuildInfo& build_info() const = 0;
  /// Map resolution, metres.
  [[nodiscard]] virtual double resolution() const = 0;

 protected:
  using BatchedCaster::BatchedCaster;

  /// castRay with ignoreUnknown = false; the default throws.
  virtual bool cast_ray_stop_at_unknown(const octomap::point3d& origin,
                                        const octomap::point3d& direction, octomap::point3d& end,
                                        double maxRange) const;
};

/// The backends `make_caster` knows: {"embree", "octomap"} (without Embree
/// support compiled in, only "octomap").
std::vector<std::string> caster_backends();

/// Builds the backend named `backend` over `tree`. The OctoMap backend keeps a
/// reference to `tree`, which must outlive it; the Embree backend copies what
/// it needs. Throws std::invalid_argument for an unknown name (the message
/// lists the known ones).
std::unique_ptr<OctreeRayCaster> make_caster(std::string_view backend, const octomap::OcTree& tree,
                                             const CasterParams& params = {});

}  // namespace incline::raycast
