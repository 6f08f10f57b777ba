// The Embree backend's tracing: rays into packets, packets through Embree,
// Embree's hits through the kernels (embree_kernels.cpp) into results. The
// scene is built in embree_scene.cpp.

#include "incline/raycast/embree_caster.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

#include "embree_kernels.hpp"
#include "embree_scene.hpp"
#include "embree_util.hpp"
#include "face_mesher.hpp"

namespace incline::raycast {
namespace {

using detail::kLanes;

// Embree's packet types share one layout; these pick the entry point by width.
inline void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRayHit4* rh) {
  rtcIntersect4(valid, s, c, rh);
}
inline void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRayHit8* rh) {
  rtcIntersect8(valid, s, c, rh);
}
inline void intersect(const int* valid, RTCScene s, RTCIntersectContext* c, RTCRayHit16* rh) {
  rtcIntersect16(valid, s, c, rh);
}

/// Writes an origin and a direction into lane `l` of packet `rh`.
template <class RayHitN>
void put_ray(RayHitN& rh, int l, const Eigen::Vector3f& origin, const Eigen::Vector3f& dir) {
  rh.ray.org_x[l] = origin.x();
  rh.ray.org_y[l] = origin.y();
  rh.ray.org_z[l] = origin.z();
  rh.ray.dir_x[l] = dir.x();
  rh.ray.dir_y[l] = dir.y();
  rh.ray.dir_z[l] = dir.z();
}

/// The voxel geometry CasterParams::geometry asks for, and its name.
detail::SceneGeometry voxel_geometry(const octomap::OcTree& tree, const VoxelGrid& grid,
                                     const CasterParams& params, std::string& representation) {
  detail::SceneGeometry g;
  g.face_inset_voxels = params.face_inset_voxels;
  switch (params.geometry) {
    case CasterParams::Geometry::kAuto: {
      std::vector<detail::FaceQuad> quads =
          detail::exposed_faces(grid, /*merge=*/true, params.centroids);
      if (2 * quads.size() > 3 * grid.occupied_leaves() && params.face_inset_voxels == 0.0) {
        g.boxes = detail::leaf_boxes(tree, grid.key_space());
        representation = "leaf-boxes";
      } else {
        g.quads = std::move(quads);
        representation = "merged-quads";
      }
      break;
    }
    case CasterParams::Geometry::kMergedQuads:
      g.quads = detail::exposed_faces(grid, /*merge=*/true, params.centroids);
      representation = "merged-quads";
      break;
    case CasterParams::Geometry::kUnitQuads:
      g.quads = detail::exposed_faces(grid, /*merge=*/false, params.centroids);
      representation = "unit-quads";
      break;
    case CasterParams::Geometry::kLeafBoxes:
      g.boxes = detail::leaf_boxes(tree, grid.key_space());
      representation = "leaf-boxes";
      break;
  }
  return g;
}

void check_params(const Surface& surface, const CasterParams& params) {
  check_surface(surface);
  if (!(params.face_inset_voxels >= 0.0 && params.face_inset_voxels <= 0.5)) {
    throw std::invalid_argument("embree: face_inset_voxels must be in [0, 0.5]");
  }
  if (params.face_inset_voxels != 0.0 && params.geometry == CasterParams::Geometry::kLeafBoxes) {
    throw std::invalid_argument("embree: face_inset_voxels needs quads, not leaf boxes");
  }
  if (params.centroids != nullptr && params.face_inset_voxels == 0.0) {
    // Faces off the voxel boundary need the inset path of the hit kernels.
    throw std::invalid_argument("embree: centroids need face_inset_voxels > 0");
  }
  if (params.packet_width != 1 && params.packet_width != 4 && params.packet_width != 8 &&
      params.packet_width != 16) {
    throw std::invalid_argument("embree: packet_width must be 1, 4, 8 or 16 (got " +
                                std::to_string(params.packet_width) + ")");
  }
}

}  // namespace

struct EmbreeCaster::Impl {
  VoxelGrid grid;
  std::unique_ptr<detail::EmbreeScene> scene;
  detail::HitScene hits;  // what the kernels read of grid and scene
  int packet_width;
  bool lane_parallel_enabled;  // CasterParams::lane_parallel
  bool bare;                   // CasterParams::bare_traversal
  // How far past max range a ray is traced: a voxel whose centre is within
  // max range is entered before max range plus half its diagonal; trace a
  // little farther and apply castRay's centre rule.
  float trace_extra;
  BuildInfo info;

  Impl(const octomap::OcTree& tree, const CasterParams& params)
      : grid(tree),
        packet_width(params.packet_width),
        lane_parallel_enabled(params.lane_parallel),
        bare(params.bare_traversal),
        trace_extra(static_cast<float>(2.0 * grid.key_space().resolution)) {}

  /// Points the kernels at the built scene.
  void bind_kernels(double face_inset) {
    const KeySpace& keys = grid.key_space();
    const detail::SceneGeometry& g = scene->geometry();
    hits.grid = &grid;
    hits.keys = keys;
    hits.quads = g.quads.empty() ? nullptr : g.quads.data();
    hits.quad_keys = scene->quad_keys().empty() ? nullptr : scene->quad_keys().data();
    hits.boxes = g.boxes.empty() ? nullptr : g.boxes.data();
    hits.voxel_geom = scene->voxel_geom();
    hits.face_inset = face_inset;
    hits.inv_resolution = 1.0 / keys.resolution;
    hits.res_f =
        std::nextafter(static_cast<float>(keys.resolution), std::numeric_limits<float>::infinity());
  }

  [[nodiscard]] float trace_far(const Ray& ray) const {
    return std::isinf(ray.max_range_m) ? ray.max_range_m : ray.max_range_m + trace_extra;
  }

  void trace_single(std::span<const Ray> rays, std::span<RayResult> results) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    detail::OriginCache cache;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      Eigen::Vector3f dir;
      if (!detail::prepare(hits, rays[i], results[i], dir, cache)) continue;
      RTCRayHit rh{};
      rh.ray.org_x = rays[i].origin.x();
      rh.ray.org_y = rays[i].origin.y();
      rh.ray.org_z = rays[i].origin.z();
      rh.ray.dir_x = dir.x();
      rh.ray.dir_y = dir.y();
      rh.ray.dir_z = dir.z();
      rh.ray.tnear = 0.0F;
      rh.ray.tfar = trace_far(rays[i]);
      rh.ray.mask = 0xFFFFFFFFU;  // Debian's Embree has ray masks enabled
      rh.ray.flags = 0;
      rh.ray.time = 0.0F;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene->scene(), &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        detail::set_no_hit(results[i], rays[i].max_range_m);
      } else {
        detail::resolve_hit(hits, rays[i], dir, rh.hit.geomID, rh.hit.primID, rh.ray.tfar,
                            Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), results[i]);
      }
    }
  }

  /// Loads lane `l` of packet `rh` with `ray` when `prepare` says it is to be
  /// traced; otherwise writes its result and leaves the lane invalid.
  template <class RayHitN>
  bool load_lane(const Ray& ray, RayResult& out, detail::OriginCache& cache, RayHitN& rh, int l,
                 int* valid, float* max_range) const {
    valid[l] = 0;
    Eigen::Vector3f dir;
    if (!detail::prepare(hits, ray, out, dir, cache)) return false;
    put_ray(rh, l, ray.origin, dir);
    rh.ray.tfar[l] = trace_far(ray);
    rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
    max_range[l] = ray.max_range_m;
    valid[l] = -1;
    return true;
  }

  /// Loads the first `n` rays of `batch` one lane at a time; false when none
  /// is to be traced.
  template <int N, class RayHitN>
  bool load_packet(const Ray* batch, int n, RayResult* out, detail::OriginCache& cache, RayHitN& rh,
                   int* valid, float* max_range) const {
    bool any = false;
    for (int l = 0; l < N; ++l) {
      valid[l] = 0;
      if (l < n) any |= load_lane(batch[l], out[l], cache, rh, l, valid, max_range);
    }
    return any;
  }

  /// Loads 16 rays: copies them into the packet, lets load_lanes check and
  /// normalise all lanes at once against the first ray's origin, and hands
  /// the lanes it leaves (another origin, a bad direction or range) to
  /// load_lane.
  bool load_full_packet(const Ray* batch, RayResult* out, detail::OriginCache& cache,
                        RTCRayHit16& rh, int* valid, float* max_range) const {
    for (int l = 0; l < kLanes; ++l) {
      put_ray(rh, l, batch[l].origin, batch[l].direction);
      max_range[l] = batch[l].max_range_m;
    }
    detail::refresh(hits, cache, batch[0].origin);
    const float origin[3] = {cache.origin.x(), cache.origin.y(), cache.origin.z()};
    if (detail::load_lanes(origin, cache.status == RayStatus::kHit, trace_extra, max_range, rh,
                           valid) == 0) {
      return true;
    }
    bool any = false;
    for (int l = 0; l < kLanes; ++l) {
      any |= valid[l] != 0 || load_lane(batch[l], out[l], cache, rh, l, valid, max_range);
    }
    return any;
  }

  template <int N, class RayHitN>
  void trace_packets(std::span<const Ray> rays, std::span<RayResult> results) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    detail::OriginCache cache;
    alignas(64) RayHitN rh{};
    alignas(64) int valid[N];
    alignas(64) float max_range[N];
    // 16-wide packets of plain voxel quads resolve their hits lane-parallel;
    // everything else (leaf boxes, inset faces, surface triangles, the rare
    // lanes that kernel hands back) takes resolve_hit.
    constexpr bool kLaneParallel = N == kLanes;
    const bool resolve_lanes = kLaneParallel && lane_parallel_enabled &&
                               hits.quad_keys != nullptr && hits.face_inset == 0.0;
    detail::QuadHits quad_hits;
    // The fields Embree reads and never writes: set once for every packet.
    for (int l = 0; l < N; ++l) {
      rh.ray.mask[l] = 0xFFFFFFFFU;  // Debian's Embree has ray masks enabled
      rh.ray.id[l] = static_cast<unsigned>(l);
    }
    for (std::size_t g = 0; g < rays.size(); g += N) {
      const int n = static_cast<int>(std::min<std::size_t>(N, rays.size() - g));
      const Ray* batch = rays.data() + g;
      RayResult* out = results.data() + g;
      bool any = false;
      if constexpr (kLaneParallel) {
        any = lane_parallel_enabled && n == N
                  ? load_full_packet(batch, out, cache, rh, valid, max_range)
                  : load_packet<N>(batch, n, out, cache, rh, valid, max_range);
      } else {
        any = load_packet<N>(batch, n, out, cache, rh, valid, max_range);
      }
      if (!any) continue;
      intersect(valid, scene->scene(), &ctx, &rh);
      if constexpr (kLaneParallel) {
        if (resolve_lanes) detail::resolve_quad_hits(rh, valid, max_range, hits, quad_hits);
      }
      for (int l = 0; l < n; ++l) {
        if (valid[l] == 0) continue;
        RayResult& r = out[l];
        if (rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) {
          detail::set_no_hit(r, max_range[l]);
        } else if (resolve_lanes && quad_hits.done[l] != 0) {
          r.status = RayStatus::kHit;
          r.range_m = quad_hits.range[l];
          r.voxel_centre = {quad_hits.centre[0][l], quad_hits.centre[1][l], quad_hits.centre[2][l]};
          r.incidence_cos = quad_hits.incidence[l];
        } else {
          detail::resolve_hit(hits, batch[l],
                              Eigen::Vector3f(rh.ray.dir_x[l], rh.ray.dir_y[l], rh.ray.dir_z[l]),
                              rh.hit.geomID[l], rh.hit.primID[l], rh.ray.tfar[l],
                              Eigen::Vector3f(rh.hit.Ng_x[l], rh.hit.Ng_y[l], rh.hit.Ng_z[l]), r);
        }
      }
    }
  }

  /// CasterParams::bare_traversal: the engine alone on the same rays.
  void trace_bare(std::span<const Ray> rays, std::span<RayResult> results) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    ctx.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
    alignas(64) RTCRayHit16 rh{};
    alignas(64) int valid[kLanes];
    for (int l = 0; l < kLanes; ++l) {
      rh.ray.mask[l] = 0xFFFFFFFFU;
      rh.ray.id[l] = static_cast<unsigned>(l);
    }
    for (std::size_t g = 0; g < rays.size(); g += kLanes) {
      const int n = static_cast<int>(std::min<std::size_t>(kLanes, rays.size() - g));
      for (int l = 0; l < kLanes; ++l) {
        valid[l] = l < n ? -1 : 0;
        if (l >= n) continue;
        const Ray& ray = rays[g + static_cast<std::size_t>(l)];
        put_ray(rh, l, ray.origin, ray.direction);
        rh.ray.tfar[l] = ray.max_range_m;
        rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect16(valid, scene->scene(), &ctx, &rh);
      for (int l = 0; l < n; ++l) {
        RayResult& r = results[g + static_cast<std::size_t>(l)];
        const bool hit = rh.hit.geomID[l] != RTC_INVALID_GEOMETRY_ID;
        r.status = hit ? RayStatus::kHit : RayStatus::kNoHit;
        r.range_m = rh.ray.tfar[l];
      }
    }
  }

  void trace(std::span<const Ray> rays, std::span<RayResult> results) const {
    const detail::ScopedFlushDenormals ftz;
    if (bare) return trace_bare(rays, results);
    switch (packet_width) {
      case 4:
        return trace_packets<4, RTCRayHit4>(rays, results);
      case 8:
        return trace_packets<8, RTCRayHit8>(rays, results);
      case 16:
        return trace_packets<16, RTCRayHit16>(rays, results);
      default:
        return trace_single(rays, results);
    }
  }
};

EmbreeCaster::EmbreeCaster(const octomap::OcTree& tree, const CasterParams& params)
    : EmbreeCaster(tree, Surface{}, params) {}

EmbreeCaster::EmbreeCaster(const octomap::OcTree& tree, TriangleMesh surface,
                           const CasterParams& params)
    : EmbreeCaster(tree, Surface{std::move(surface), {}, 0, {}}, params) {}

EmbreeCaster::EmbreeCaster(const octomap::OcTree& tree, Surface surface, const CasterParams& params)
    : OctreeRayCaster(params.threads) {
  check_params(surface, params);
  const auto t0 = std::chrono::steady_clock::now();
  impl_ = std::make_unique<Impl>(tree, params);
  BuildInfo& info = impl_->info;
  detail::SceneGeometry geometry = voxel_geometry(tree, impl_->grid, params, info.representation);
  if (!surface.empty()) info.representation += "+surface";
  info.primitives = geometry.quads.size() + geometry.boxes.size() + surface.triangle_count();
  geometry.surface = std::move(surface);
  impl_->scene = std::make_unique<detail::EmbreeScene>(
      std::move(geometry), impl_->grid.key_space(), params.robust, params.high_quality_bvh,
      [this](const std::function<void()>& build) { run_in_arena(build); });
  impl_->bind_kernels(params.face_inset_voxels);
  info.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.memory_bytes = impl_->scene->memory_bytes() + impl_->grid.memory_bytes();
}

EmbreeCaster::~EmbreeCaster() = default;

void EmbreeCaster::trace(std::span<const Ray> rays, std::span<RayResult> results) const {
  impl_->trace(rays, results);
}

const BuildInfo& EmbreeCaster::build_info() const { return impl_->info; }

double EmbreeCaster::resolution() const { return impl_->grid.key_space().resolution; }

}  // namespace incline::raycast
