#include "incline/raycast/octomap_caster.hpp"

#include <chrono>
#include <stdexcept>

#include <octomap/OcTree.h>
#include "ray_math.hpp"

namespace incline::raycast {

struct OctomapCaster::Impl {
  const octomap::OcTree& tree;
  KeySpace frame;
  bool empty{true};
  Eigen::Vector3d box_lo, box_hi;  // bounding box of the occupied voxels
  bool clip_to_map;
  BuildInfo info;

  Impl(const octomap::OcTree& t, const CasterParams& params)
      : tree(t), clip_to_map(params.clip_to_map) {}

  void cast_one(const Ray& ray, RayResult& out) const {
    const detail::PreparedRay p = detail::prepare(ray, frame);
    if (p.status != RayStatus::kHit) return detail::set_failed(out, p.status);
    const octomap::OcTreeKey okey(static_cast<octomap::key_type>(p.origin_key[0]),
                                  static_cast<octomap::key_type>(p.origin_key[1]),
                                  static_cast<octomap::key_type>(p.origin_key[2]));
    // castRay would report this too; checking first keeps the status exact.
    if (const octomap::OcTreeNode* node = tree.search(okey);
        node != nullptr && tree.isNodeOccupied(node)) {
      return detail::set_origin_occupied(out, frame, p.origin_key);
    }
    const Eigen::Vector3d o = ray.origin.cast<double>();
    const Eigen::Vector3d d = p.direction.cast<double>();
    double t_in = 0.0;
    double t_out = 0.0;
    const bool crosses_map = !empty && detail::box_interval(o, d, box_lo, box_hi, t_in, t_out);
    // An unlimited range is always clipped: castRay would walk to the edge of
    // the key space and print a warning there.
    const bool clip = clip_to_map || std::isinf(ray.max_range_m);
    if (clip && !crosses_map) return detail::set_no_hit(out, ray.max_range_m);
    // No occupied voxel's centre lies farther than t_out + one voxel.
    const double clipped =
        clip ? std::min(static_cast<double>(ray.max_range_m), t_out + 2.0 * frame.resolution)
             : static_cast<double>(ray.max_range_m);
    octomap::point3d end;
    const bool hit =
        tree.castRay(octomap::point3d(ray.origin.x(), ray.origin.y(), ray.origin.z()),
                     octomap::point3d(p.direction.x(), p.direction.y(), p.direction.z()), end,
                     /*ignoreUnknown=*/true, clipped);
    if (!hit) return detail::set_no_hit(out, ray.max_range_m);
    VoxelKey key{0, 0, 0};
    // end is a voxel centre inside the tree, so its key always exists.
    (void)frame.key_of(Eigen::Vector3d(end.x(), end.y(), end.z()), key);
    const Eigen::Vector3d c = frame.centre(key);
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * frame.resolution);
    detail::set_hit(out, frame, key, detail::box_entry(o, d, c - half, c + half));
  }
};

OctomapCaster::OctomapCaster(const octomap::OcTree& tree, const CasterParams& params)
    : OctreeRayCaster(params.threads), impl_(std::make_unique<Impl>(tree, params)) {
  const auto t0 = std::chrono::steady_clock::now();
  impl_->frame.resolution = tree.getResolution();
  if (tree.getTreeDepth() != 16)
    throw std::invalid_argument("only OcTrees of depth 16 are supported");
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  std::size_t leaves = 0;
  for (auto it = tree.begin_leafs(), end = tree.end_leafs(); it != end; ++it) {
    ++leaves;
    if (!tree.isNodeOccupied(*it)) continue;
    const double half = 0.5 * it.getSize();
    const octomap::point3d c = it.getCoordinate();
    for (int a = 0; a < 3; ++a) {
      lo[a] = std::min(lo[a], static_cast<double>(c(a)) - half);
      hi[a] = std::max(hi[a], static_cast<double>(c(a)) + half);
    }
    impl_->empty = false;
  }
  impl_->box_lo = lo;
  impl_->box_hi = hi;
  impl_->info.primitives = leaves;
  impl_->info.memory_bytes = tree.memoryUsage();
  impl_->info.representation = params.clip_to_map ? "octree" : "octree-unclipped";
  impl_->info.build_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

OctomapCaster::~OctomapCaster() = default;

void OctomapCaster::trace(std::span<const Ray> rays, std::span<RayResult> results) const {
  for (std::size_t i = 0; i < rays.size(); ++i) impl_->cast_one(rays[i], results[i]);
}

const BuildInfo& OctomapCaster::build_info() const { return impl_->info; }

double OctomapCaster::resolution() const { return impl_->frame.resolution; }

bool OctomapCaster::cast_ray_stop_at_unknown(const octomap::point3d& origin,
                                             const octomap::point3d& direction,
                                             octomap::point3d& end, double maxRange) const {
  octomap::OcTreeKey key;
  if (!impl_->tree.coordToKeyChecked(origin, key)) return false;  // castRay would print here
  if (direction.norm() == 0.0F) return false;
  return impl_->tree.castRay(origin, direction, end, /*ignoreUnknown=*/false, maxRange);
}

}  // namespace incline::raycast
