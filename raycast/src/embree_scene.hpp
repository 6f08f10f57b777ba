#pragma once
// The Embree backend's scene: the voxel geometry (merged or unit face quads,
// or one user box per occupied octree leaf) and any surface triangles, built
// into one BVH. Owns the Embree device and scene.

#include <atomic>
#include <cstddef>
#include <functional>
#include <vector>

#include <embree3/rtcore.h>

#include "embree_kernels.hpp"
#include "face_mesher.hpp"
#include "incline/core/mesh.hpp"
#include "incline/raycast/surface.hpp"

namespace octomap {
class OcTree;
}

namespace incline::raycast::detail {

/// One box per occupied leaf of `tree`, coarse leaves at their real size.
std::vector<LeafBox> leaf_boxes(const octomap::OcTree& tree, const KeySpace& keys);

/// What the scene is built over.
struct SceneGeometry {
  std::vector<FaceQuad> quads;    ///< exposed voxel faces, or empty
  std::vector<LeafBox> boxes;     ///< occupied leaves, or empty (never both)
  Surface surface;                ///< traced with the voxels, or empty
  double face_inset_voxels{0.0};  ///< CasterParams::face_inset_voxels
};

/// An Embree device and its committed scene. The geometry arrays stay here:
/// leaf boxes are Embree user data and the kernels read the quads.
class EmbreeScene {
 public:
  /// Builds the BVH; `commit` runs Embree's (TBB) build, e.g. inside the
  /// caster's arena. Throws std::runtime_error when Embree fails.
  EmbreeScene(SceneGeometry geometry, const KeySpace& keys, bool robust, bool high_quality,
              const std::function<void(const std::function<void()>&)>& commit);
  ~EmbreeScene();
  EmbreeScene(const EmbreeScene&) = delete;
  EmbreeScene& operator=(const EmbreeScene&) = delete;

  [[nodiscard]] RTCScene scene() const { return scene_; }
  [[nodiscard]] const SceneGeometry& geometry() const { return geometry_; }
  [[nodiscard]] const std::vector<QuadKeys>& quad_keys() const { return quad_keys_; }
  /// Embree's geometry ID of the voxels (quads or boxes).
  [[nodiscard]] unsigned voxel_geom() const { return voxel_geom_; }
  /// Bytes Embree holds (its memory monitor) plus the geometry arrays.
  [[nodiscard]] std::size_t memory_bytes() const;

 private:
  static bool monitor(void* user, ssize_t bytes, bool post);
  void attach_boxes();
  void attach_quads(const KeySpace& keys);
  void attach_grid();

  SceneGeometry geometry_;
  std::vector<QuadKeys> quad_keys_;
  unsigned voxel_geom_{RTC_INVALID_GEOMETRY_ID};
  RTCDevice device_{nullptr};
  RTCScene scene_{nullptr};
  std::atomic<long long> embree_bytes_{0};
};

}  // namespace incline::raycast::detail
