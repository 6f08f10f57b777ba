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

/// Options shared by the backends.
struct CasterParams {
  /// Threads one `cast` call may use; 0 = all cores. The caster runs its
  /// batches in its own TBB arena and never changes process-wide limits.
  int threads{0};
  /// Embree only: rays traced together per packet (1, 4, 8 or 16). 16 is the
  /// fastest on this project's benchmarks (bench/raycast_bench.cpp).
  int packet_width{16};
  /// Embree only: what the BVH is built over.
  enum class Geometry {
    /// Merged quads, unless they outnumber the occupied leaves by more than
    /// 1.5x, then leaf boxes. Measured (`incline raycast bench --backends
    /// embree:merged-quads,embree:leaf-boxes`): on the simulated maps, with
    /// 0.01-0.5 quads per leaf, merged quads are 1.4-2.5x faster; on the
    /// real catec.bt scan, 2.9 quads per leaf, leaf boxes are 1.2x faster.
    kAuto,
    /// Exposed voxel faces merged into maximal coplanar rectangles (greedy
    /// meshing).
    kMergedQuads,
    kUnitQuads,  ///< one quad per exposed voxel face
    kLeafBoxes,  ///< one user-geometry box per occupied octree leaf (slab test)
  };
  Geometry geometry{Geometry::kAuto};
  /// Embree only: build the scene with RTC_SCENE_FLAG_ROBUST. Without it,
  /// packet traversal can step past a merged quad (its bounding box is flat)
  /// and report the voxel's far face: seen on real/catec.bt. It costs nothing
  /// measurable here (`incline raycast bench --backends embree,embree:no-robust`).
  bool robust{true};
  /// Embree only: build the BVH at RTC_BUILD_QUALITY_HIGH (slower build).
  bool high_quality_bvh{false};
  /// Embree, 16-wide packets: check and normalise all 16 rays at once and,
  /// on voxel quads without inset, resolve their hits at once (vector code
  /// for the CPU found at load time) instead of one lane after another. Same
  /// answers, bit for bit (test
  /// `RandomAgreement.LaneParallelPacketsGiveTheBitsOfLaneByLane`); off only
  /// to measure it (`incline raycast bench --backends embree,embree:lane-by-lane`).
  bool lane_parallel{true};
  /// Embree quads only: move every exposed face this many voxels into its
  /// voxel (0.5 = the voxel's mid-plane). A voxel only says that a surface
  /// lies somewhere inside it; its face is on average half a voxel in front
  /// of that surface, so walls read short by that much and the filter sits
  /// away from them. Anything but 0 breaks the exact-voxel contract (the
  /// range is the distance to the inset face, the voxel the one the hit
  /// point is in): the "terrain" map caster uses 0.5.
  double face_inset_voxels{0.0};
  /// OctoMap only: clip each ray's max range to where it leaves the bounding
  /// box of the occupied voxels before calling castRay. Changes no answer
  /// (castRay finds nothing occupied out there) and saves the walk through
  /// unknown space; off reproduces upstream MH-AMCL's plain castRay calls.
  bool clip_to_map{true};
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
