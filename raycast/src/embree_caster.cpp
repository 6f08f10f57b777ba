#include "incline/raycast/embree_caster.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>
#include <octomap/OcTree.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include "beam_blocks.hpp"
#include "embree_util.hpp"
#include "face_mesher.hpp"
#include "octree_leaves.hpp"
#include "ray_math.hpp"

namespace incline::raycast {
namespace {

using detail::embree_error_text;
using detail::ScopedFlushDenormals;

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

/// An occupied octree leaf: finest-level keys [lo, lo + size) on each axis,
/// and its metric bounds.
struct LeafBox {
  std::array<std::uint16_t, 3> lo;
  std::uint16_t size;
  float lower[3];
  float upper[3];
};

void leaf_box_bounds(const RTCBoundsFunctionArguments* args) {
  const auto& b = static_cast<const LeafBox*>(args->geometryUserPtr)[args->primID];
  RTCBounds* out = args->bounds_o;
  out->lower_x = b.lower[0];
  out->lower_y = b.lower[1];
  out->lower_z = b.lower[2];
  out->upper_x = b.upper[0];
  out->upper_y = b.upper[1];
  out->upper_z = b.upper[2];
}

/// Slab test of any number of rays against one box; accepts an entry
/// distance in [tnear, tfar) and records it as the hit.
void leaf_box_intersect(const RTCIntersectFunctionNArguments* args) {
  const auto& b = static_cast<const LeafBox*>(args->geometryUserPtr)[args->primID];
  const unsigned n = args->N;
  RTCRayN* ray = RTCRayHitN_RayN(args->rayhit, n);
  RTCHitN* hit = RTCRayHitN_HitN(args->rayhit, n);
  for (unsigned i = 0; i < n; ++i) {
    if (args->valid[i] != -1) continue;
    const float o[3] = {RTCRayN_org_x(ray, n, i), RTCRayN_org_y(ray, n, i),
                        RTCRayN_org_z(ray, n, i)};
    const float d[3] = {RTCRayN_dir_x(ray, n, i), RTCRayN_dir_y(ray, n, i),
                        RTCRayN_dir_z(ray, n, i)};
    float t0 = RTCRayN_tnear(ray, n, i);
    float t1 = RTCRayN_tfar(ray, n, i);
    const float t_max = t1;
    float t_enter = -std::numeric_limits<float>::infinity();
    bool inside = true;
    for (int a = 0; a < 3 && inside; ++a) {
      if (d[a] == 0.0F) {
        inside = o[a] >= b.lower[a] && o[a] <= b.upper[a];
        continue;
      }
      float ta = (b.lower[a] - o[a]) / d[a];
      float tb = (b.upper[a] - o[a]) / d[a];
      if (ta > tb) std::swap(ta, tb);
      t_enter = std::max(t_enter, ta);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
      inside = t0 <= t1;
    }
    if (!inside || !(t_enter >= RTCRayN_tnear(ray, n, i)) || !(t_enter < t_max)) continue;
    RTCRayN_tfar(ray, n, i) = t_enter;
    RTCHitN_Ng_x(hit, n, i) = 0.0F;
    RTCHitN_Ng_y(hit, n, i) = 0.0F;
    RTCHitN_Ng_z(hit, n, i) = 0.0F;
    RTCHitN_u(hit, n, i) = 0.0F;
    RTCHitN_v(hit, n, i) = 0.0F;
    RTCHitN_primID(hit, n, i) = args->primID;
    RTCHitN_geomID(hit, n, i) = args->geomID;
    RTCHitN_instID(hit, n, i, 0) = args->context->instID[0];
  }
}

/// One box per occupied leaf of `tree`, coarse leaves at their real size.
std::vector<LeafBox> leaf_boxes(const octomap::OcTree& tree, const KeyFrame& frame) {
  std::vector<LeafBox> boxes;
  detail::for_each_occupied_leaf(tree, frame, [&](const VoxelKey& lo, int size) {
    LeafBox b{};
    b.size = static_cast<std::uint16_t>(size);
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = static_cast<std::uint16_t>(lo[a]);
      b.lower[a] = static_cast<float>(frame.lower(lo[a]));
      b.upper[a] = static_cast<float>(frame.lower(lo[a] + size));
    }
    boxes.push_back(b);
  });
  return boxes;
}

// The lane-parallel functions below are built for AVX-512, AVX2 and plain
// x86-64; the loader picks one for the CPU it runs on (GCC's ifunc). Other
// compilers and CPUs get the plain build.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define INCLINE_LANE_CLONES [[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define INCLINE_LANE_CLONES
#endif

/// A voxel quad as the lane-parallel hit resolution reads it: the finest
/// keys it covers on each axis, offset by KeyFrame::kTreeMaxVal (on the face
/// axis: the layer of the voxels it bounds, twice), its face axis, and
/// whether it is those voxels' upper face on that axis.
struct QuadKeys {
  std::int32_t lo[3];
  std::int32_t hi[3];
  std::int32_t axis;
  std::int32_t upper;
};

QuadKeys keys_of(const detail::FaceQuad& f) {
  constexpr int kOff = KeyFrame::kTreeMaxVal;
  QuadKeys k{};
  const int a = f.axis;
  const int u = (a + 1) % 3;
  const int w = (a + 2) % 3;
  k.lo[a] = k.hi[a] = f.layer - kOff;
  k.lo[u] = f.u0 - kOff;
  k.hi[u] = f.u1 - kOff;
  k.lo[w] = f.w0 - kOff;
  k.hi[w] = f.w1 - kOff;
  k.axis = a;
  k.upper = f.sign > 0 ? 1 : 0;
  return k;
}

constexpr int kLanes = 16;  // the packet width the lane-parallel path serves

/// What resolve_quad_hits finds for each lane of a 16-wide packet.
struct QuadHits {
  alignas(64) float centre[3][kLanes];
  alignas(64) float range[kLanes];
  alignas(64) float incidence[kLanes];
  alignas(64) std::int32_t done[kLanes];  // 1: resolved here; 0: needs the scalar path
};

/// The constants of one scene that resolve_quad_hits needs.
struct QuadScene {
  const QuadKeys* quads;
  unsigned voxel_geom;
  double resolution;
  double inv_resolution;
  float res_f;
};

/// Resolves every lane of packet `rh` that hit a voxel quad: the finest voxel
/// under the hit point, its centre, the exact distance to the face's plane
/// and |d| along the face's axis. This is EmbreeCaster::Impl::resolve_on's
/// arithmetic, op for op (so the results are the same bits), written without
/// branches so that it runs on all lanes at once; built for three instruction
/// sets, picked when the program loads. A lane is left to the scalar path
/// (done = 0) where resolve_on takes a branch this does not: the hit point
/// off its quad (the ray grazed an edge), a ray leaving the voxel through the
/// face, a hit near max range (castRay's exact centre test), or a hit on
/// anything but a voxel quad.
INCLINE_LANE_CLONES void resolve_quad_hits(const RTCRayHit16& __restrict rh,
                                           const int* __restrict valid,
                                           const float* __restrict max_range,
                                           const QuadScene& scene, QuadHits& __restrict out) {
  const QuadKeys* __restrict quads = scene.quads;
  const unsigned voxel_geom = scene.voxel_geom;
  const double resolution = scene.resolution;
  const double inv_resolution = scene.inv_resolution;
  const float res_f = scene.res_f;
  // Packets that hit no quad at all (beams into the sky, out of the map)
  // are common: nothing to resolve.
  int any_quad = 0;
  for (int l = 0; l < kLanes; ++l) {
    any_quad |= static_cast<int>(valid[l] != 0) & static_cast<int>(rh.hit.geomID[l] == voxel_geom);
  }
  if (any_quad == 0) {
    for (int l = 0; l < kLanes; ++l) out.done[l] = 0;
    return;
  }
  for (int l = 0; l < kLanes; ++l) {
    // A mask, not a branch or a select, picks quad 0 for the other lanes:
    // that is what lets the compiler gather the quads' fields.
    const int is_quad =
        static_cast<int>(valid[l] != 0) & static_cast<int>(rh.hit.geomID[l] == voxel_geom);
    const QuadKeys& q = quads[rh.hit.primID[l] & static_cast<unsigned>(-is_quad)];
    // The other lanes compute on zeros: an untraced lane may hold NaNs.
    const auto lane = [is_quad](float v) { return static_cast<double>(is_quad != 0 ? v : 0.0F); };
    const float tfar = is_quad != 0 ? rh.ray.tfar[l] : 0.0F;
    const double t = tfar;
    const double o[3] = {lane(rh.ray.org_x[l]), lane(rh.ray.org_y[l]), lane(rh.ray.org_z[l])};
    const double d[3] = {lane(rh.ray.dir_x[l]), lane(rh.ray.dir_y[l]), lane(rh.ray.dir_z[l])};
    int off_quad = 0;
    for (int a = 0; a < 3; ++a) {
      const double raw = (o[a] + t * d[a]) * inv_resolution;
      const double x =
          std::min(std::max(raw, static_cast<double>(q.lo[a])), static_cast<double>(q.hi[a]) + 1.0);
      const int k = KeyFrame::floor_to_int(x);
      off_quad |= static_cast<int>(a != q.axis) &
                  (static_cast<int>(raw != x) | static_cast<int>(k > q.hi[a]));
      out.centre[a][l] =
          static_cast<float>((static_cast<double>(std::min(k, q.hi[a])) + 0.5) * resolution);
    }
    const double o_a = q.axis == 0 ? o[0] : (q.axis == 1 ? o[1] : o[2]);
    const double d_a = q.axis == 0 ? d[0] : (q.axis == 1 ? d[1] : d[2]);
    const int layer = q.axis == 0 ? q.lo[0] : (q.axis == 1 ? q.lo[1] : q.lo[2]);
    const double plane = static_cast<double>(layer + q.upper) * resolution;
    const bool parallel = d_a == 0.0;
    const double t_plane = (parallel ? t : plane - o_a) / (parallel ? 1.0 : d_a);
    out.range[l] = static_cast<float>(std::max(0.0, t_plane));
    out.incidence[l] = static_cast<float>(std::abs(d_a));
    const bool leaving = (d_a > 0.0) == (q.upper != 0);
    const bool near_max = !(tfar + res_f < max_range[l]);
    out.done[l] = is_quad & static_cast<int>(off_quad == 0) & static_cast<int>(!leaving) &
                  static_cast<int>(!near_max);
  }
}

/// Finishes loading a full 16-wide packet whose origins and raw directions
/// are already in `rh` and max ranges in `max_range`: a lane is traced
/// (valid = -1) when its origin is `origin` and that origin is free
/// (`origin_free`), its direction is finite and non-zero and its max range
/// positive; its direction is then made unit exactly as
/// detail::unit_direction does and Embree's far distance set to max range +
/// `trace_extra`. Returns the number of lanes left for the scalar checks.
INCLINE_LANE_CLONES int load_lanes(const float* __restrict origin, bool origin_free,
                                   float trace_extra, const float* __restrict max_range,
                                   RTCRayHit16& __restrict rh, int* __restrict valid) {
  const float ox = origin[0];
  const float oy = origin[1];
  const float oz = origin[2];
  const int free = static_cast<int>(origin_free);
  const float inf = std::numeric_limits<float>::infinity();
  int left = 0;
  for (int l = 0; l < kLanes; ++l) {
    const float dx = rh.ray.dir_x[l];
    const float dy = rh.ray.dir_y[l];
    const float dz = rh.ray.dir_z[l];
    const float n2 = dx * dx + (dy * dy + dz * dz);  // Eigen's squaredNorm, same order
    const float mr = max_range[l];
    const int ok = free & static_cast<int>(rh.ray.org_x[l] == ox) &
                   static_cast<int>(rh.ray.org_y[l] == oy) &
                   static_cast<int>(rh.ray.org_z[l] == oz) & static_cast<int>(n2 > 0.0F) &
                   static_cast<int>(n2 < inf) & static_cast<int>(mr > 0.0F);
    const float inv = 1.0F / std::sqrt(ok != 0 ? n2 : 1.0F);
    rh.ray.dir_x[l] = dx * inv;
    rh.ray.dir_y[l] = dy * inv;
    rh.ray.dir_z[l] = dz * inv;
    rh.ray.tfar[l] = mr == inf ? mr : mr + trace_extra;
    rh.hit.geomID[l] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][l] = RTC_INVALID_GEOMETRY_ID;
    valid[l] = -ok;
    left += 1 - ok;
  }
  return left;
}

}  // namespace

struct EmbreeCaster::Impl {
  VoxelGrid grid;
  KeyFrame frame;
  std::vector<detail::FaceQuad> quads;  // kMergedQuads, kUnitQuads
  std::vector<QuadKeys> quad_keys;      // the same quads, for resolve_quad_hits
  std::vector<LeafBox> boxes;           // kLeafBoxes
  TriangleMesh surface;                 // extra triangles traced with the voxels
  unsigned voxel_geom{RTC_INVALID_GEOMETRY_ID};
  RTCDevice device{nullptr};
  RTCScene scene{nullptr};
  std::atomic<long long> embree_bytes{0};  // what Embree holds, from its memory monitor
  mutable tbb::task_arena arena;
  int packet_width;
  bool lane_parallel_enabled;  // CasterParams::lane_parallel
  double face_inset;           // CasterParams::face_inset_voxels
  double inv_resolution;
  float res_f;  // the resolution, rounded up to a float
  // How far past max range a ray is traced: a voxel whose centre is within
  // max range is entered before max range plus half its diagonal; trace a
  // little farther and apply castRay's centre rule.
  float trace_extra;
  BuildInfo info;

  Impl(const octomap::OcTree& tree, const CasterParams& params)
      : grid(tree),
        frame(grid.frame()),
        arena(params.threads > 0 ? params.threads : tbb::task_arena::automatic),
        packet_width(params.packet_width),
        lane_parallel_enabled(params.lane_parallel),
        face_inset(params.face_inset_voxels),
        inv_resolution(1.0 / frame.resolution),
        res_f(std::nextafter(static_cast<float>(frame.resolution),
                             std::numeric_limits<float>::infinity())),
        trace_extra(static_cast<float>(2.0 * frame.resolution)) {}

  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  static bool monitor(void* user, ssize_t bytes, bool /*post*/) {
    static_cast<Impl*>(user)->embree_bytes.fetch_add(bytes);
    return true;  // never refuse an allocation
  }

  void build(bool robust, bool high_quality) {
    device = rtcNewDevice(nullptr);
    if (device == nullptr) {
      throw std::runtime_error("embree: cannot create a device: " +
                               embree_error_text(rtcGetDeviceError(nullptr)));
    }
    rtcSetDeviceMemoryMonitorFunction(device, &Impl::monitor, this);
    scene = rtcNewScene(device);
    rtcSetSceneFlags(scene, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
    rtcSetSceneBuildQuality(scene,
                            high_quality ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
    if (!boxes.empty()) {
      RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_USER);
      rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(boxes.size()));
      rtcSetGeometryUserData(geom, boxes.data());
      rtcSetGeometryBoundsFunction(geom, &leaf_box_bounds, nullptr);
      rtcSetGeometryIntersectFunction(geom, &leaf_box_intersect);
      rtcCommitGeometry(geom);
      voxel_geom = rtcAttachGeometry(scene, geom);
      rtcReleaseGeometry(geom);
    }
    if (!quads.empty()) {
      RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_QUAD);
      auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * quads.size()));
      auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
          geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(unsigned), quads.size()));
      if (vertices == nullptr || indices == nullptr) {
        rtcReleaseGeometry(geom);
        throw std::runtime_error("embree: cannot allocate the quad buffers: " +
                                 embree_error_text(rtcGetDeviceError(device)));
      }
      for (std::size_t q = 0; q < quads.size(); ++q) {
        const detail::FaceQuad& f = quads[q];
        const int a = f.axis;
        const int ua = (a + 1) % 3;
        const int wa = (a + 2) % 3;
        const auto plane = static_cast<float>(frame.lower(f.layer + (f.sign > 0 ? 1 : 0)) -
                                              f.sign * face_inset * frame.resolution);
        const auto u_lo = static_cast<float>(frame.lower(f.u0));
        const auto u_hi = static_cast<float>(frame.lower(f.u1 + 1));
        const auto w_lo = static_cast<float>(frame.lower(f.w0));
        const auto w_hi = static_cast<float>(frame.lower(f.w1 + 1));
        const float corners[4][2] = {{u_lo, w_lo}, {u_hi, w_lo}, {u_hi, w_hi}, {u_lo, w_hi}};
        for (int c = 0; c < 4; ++c) {
          float* v = vertices + 3 * (4 * q + static_cast<std::size_t>(c));
          v[a] = plane;
          v[ua] = corners[c][0];
          v[wa] = corners[c][1];
          indices[4 * q + static_cast<std::size_t>(c)] =
              static_cast<unsigned>(4 * q) + static_cast<unsigned>(c);
        }
      }
      rtcCommitGeometry(geom);
      voxel_geom = rtcAttachGeometry(scene, geom);
      rtcReleaseGeometry(geom);
      quad_keys.reserve(quads.size());
      for (const detail::FaceQuad& f : quads) quad_keys.push_back(keys_of(f));
    }
    if (!surface.triangles.empty()) detail::attach_triangles(device, scene, surface);
    arena.execute([&] { rtcCommitScene(scene); });
    if (const RTCError e = rtcGetDeviceError(device); e != RTC_ERROR_NONE) {
      throw std::runtime_error("embree: scene build failed: " + embree_error_text(e));
    }
  }

  /// Turns Embree's hit on primitive `prim` of geometry `geom`, with
  /// Embree's (unnormalised) geometric normal `ng`, into a result:
  /// dispatches to the voxel resolution or, for a surface triangle, the hit
  /// point itself.
  void resolve_hit(const Ray& ray, const Eigen::Vector3f& dir, unsigned geom, unsigned prim,
                   float tfar, const Eigen::Vector3f& ng, RayResult& out) const {
    if (geom == voxel_geom && face_inset == 0.0) return resolve(ray, dir, prim, tfar, out);
    // A surface triangle or an inset face: the range is Embree's distance,
    // the "voxel" the one the hit point lies in, the max-range rule on the
    // range.
    if (!(tfar <= ray.max_range_m)) return detail::set_no_hit(out, ray.max_range_m);
    const Eigen::Vector3d hit = (ray.origin + tfar * dir).cast<double>();
    VoxelKey key;
    out.status = RayStatus::kHit;
    out.range_m = tfar;
    out.voxel_centre = frame.key_of(hit, key) ? frame.centre(key).cast<float>() : hit.cast<float>();
    out.incidence_cos = detail::incidence_cos(ng, dir);
  }

  /// Turns Embree's hit on primitive `prim` (a quad or a leaf box) into a
  /// result: the occupied finest-level voxel at the hit point, and the
  /// distance to where the ray enters that voxel's box, computed in double as
  /// the reference does.
  void resolve(const Ray& ray, const Eigen::Vector3f& dir, unsigned prim, float tfar,
               RayResult& out) const {
    if (!boxes.empty()) return resolve_box(ray, dir, boxes[prim], tfar, out);
    const detail::FaceQuad& f = quads[prim];
    // One instantiation per face axis, so that every index is a constant.
    switch (f.axis) {
      case 0:
        return resolve_on<0>(ray, dir, f, tfar, out);
      case 1:
        return resolve_on<1>(ray, dir, f, tfar, out);
      default:
        return resolve_on<2>(ray, dir, f, tfar, out);
    }
  }

  template <int A>
  void resolve_on(const Ray& ray, const Eigen::Vector3f& dir, const detail::FaceQuad& f, float tfar,
                  RayResult& out) const {
    constexpr int kU = (A + 1) % 3;
    constexpr int kW = (A + 2) % 3;
    constexpr int kOff = KeyFrame::kTreeMaxVal;
    const double res = frame.resolution;
    const Eigen::Vector3d o = ray.origin.cast<double>();
    const Eigen::Vector3d d = dir.cast<double>();
    const double plane = frame.lower(f.layer + (f.sign > 0 ? 1 : 0));
    // The exact distance to the face's plane, computed as the reference does.
    const double t_plane = d[A] != 0.0 ? (plane - o[A]) / d[A] : static_cast<double>(tfar);
    // floor() of the hit point on the face's two other axes, kept on the quad.
    bool clamped = false;
    auto key_on = [&](double coord, int lo, int hi) {
      // Clamp in double first: a far-off value must not overflow the int.
      const double raw = coord * inv_resolution;
      const double x =
          std::clamp(raw, static_cast<double>(lo - kOff), static_cast<double>(hi - kOff + 1));
      const int k = KeyFrame::floor_to_int(x) + kOff;
      clamped |= raw != x || k > hi;
      return std::min(k, hi);
    };
    VoxelKey key;
    key[A] = f.layer;
    // Embree's own distance locates the voxel (it is off the division's
    // latency); the exact plane distance is the reported range.
    const double t_hit = tfar;
    key[kU] = key_on(o[kU] + t_hit * d[kU], f.u0, f.u1);
    key[kW] = key_on(o[kW] + t_hit * d[kW], f.w0, f.w1);
    const Eigen::Vector3d centre = frame.centre(key);
    const Eigen::Vector3f centre_f = centre.cast<float>();
    // The centre is within half a diagonal of the hit point: only hits near
    // max range need castRay's exact centre test.
    if (!(tfar + res_f < ray.max_range_m) &&
        !detail::centre_within_range(centre_f, ray.origin, ray.max_range_m)) {
      return detail::set_no_hit(out, ray.max_range_m);
    }
    // The ray enters the voxel through the quad's plane when it meets the
    // plane inside the voxel's face, coming from the free side. A ray that
    // grazed past the quad's edge (the key was clamped), or slipped into the
    // voxel through an edge and meets this face on its way out, needs the
    // full box entry.
    const bool leaving = (d[A] > 0.0) == (f.sign > 0);
    double entry = std::max(0.0, t_plane);
    auto incidence = static_cast<float>(std::abs(d[A]));
    if (clamped || leaving) {
      const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * res);
      const detail::BoxEntry box = detail::box_entry(o, d, centre - half, centre + half);
      entry = box.range_m;
      incidence = box.incidence_cos;
    }
    out.status = RayStatus::kHit;
    out.range_m = static_cast<float>(entry);
    out.voxel_centre = centre_f;
    out.incidence_cos = incidence;
  }

  /// The finest voxel of leaf `b` the ray enters at `tfar`: on the entry
  /// axis (the last slab entered) the near layer, on the others the hit
  /// point's key, kept inside the leaf.
  void resolve_box(const Ray& ray, const Eigen::Vector3f& dir, const LeafBox& b, float tfar,
                   RayResult& out) const {
    const Eigen::Vector3d o = ray.origin.cast<double>();
    const Eigen::Vector3d d = dir.cast<double>();
    int entry_axis = 0;
    double best = -std::numeric_limits<double>::infinity();
    for (int a = 0; a < 3; ++a) {
      if (d[a] == 0.0) continue;
      const double near = d[a] > 0.0 ? b.lower[a] : b.upper[a];
      const double t = (near - o[a]) / d[a];
      if (t > best) {
        best = t;
        entry_axis = a;
      }
    }
    VoxelKey key;
    for (int a = 0; a < 3; ++a) {
      const int lo = b.lo[a];
      const int hi = lo + b.size - 1;
      if (a == entry_axis) {
        key[a] = d[a] > 0.0 ? lo : hi;
      } else {
        const double x = std::clamp((o[a] + static_cast<double>(tfar) * d[a]) * inv_resolution,
                                    static_cast<double>(lo - KeyFrame::kTreeMaxVal),
                                    static_cast<double>(hi - KeyFrame::kTreeMaxVal));
        key[a] = std::min(KeyFrame::floor_to_int(x) + KeyFrame::kTreeMaxVal, hi);
      }
    }
    const Eigen::Vector3d centre = frame.centre(key);
    if (!detail::centre_within_range(centre.cast<float>(), ray.origin, ray.max_range_m)) {
      return detail::set_no_hit(out, ray.max_range_m);
    }
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * frame.resolution);
    detail::set_hit(out, frame, key, detail::box_entry(o, d, centre - half, centre + half));
  }

  /// The last origin seen, and what it was: beams of one particle share it.
  struct OriginCache {
    Eigen::Vector3f origin{Eigen::Vector3f::Constant(detail::kNaN)};
    RayStatus status{RayStatus::kInvalidRay};  // kHit: free, trace from it
    VoxelKey key{0, 0, 0};
  };

  /// Makes `cache` describe `origin`.
  void refresh(OriginCache& cache, const Eigen::Vector3f& origin) const {
    if (origin == cache.origin) return;
    cache.origin = origin;
    if (!origin.allFinite()) {
      cache.status = RayStatus::kInvalidRay;
    } else if (!frame.key_of(origin.cast<double>(), cache.key)) {
      cache.status = RayStatus::kOriginOutsideMap;
    } else {
      cache.status = grid.occupied(cache.key) ? RayStatus::kOriginOccupied : RayStatus::kHit;
    }
  }

  /// Checks one ray. Returns true when it must be traced, with `n2` its
  /// direction's squared norm; otherwise writes its final result.
  bool check(const Ray& ray, RayResult& out, float& n2, OriginCache& cache) const {
    refresh(cache, ray.origin);
    n2 = ray.direction.squaredNorm();
    if (!(n2 > 0.0F) || !std::isfinite(n2) || !(ray.max_range_m > 0.0F) ||
        cache.status == RayStatus::kInvalidRay) {
      detail::set_failed(out, RayStatus::kInvalidRay);
      return false;
    }
    if (cache.status != RayStatus::kHit) {
      if (cache.status == RayStatus::kOriginOccupied) {
        detail::set_origin_occupied(out, frame, cache.key);
      } else {
        detail::set_failed(out, cache.status);
      }
      return false;
    }
    return true;
  }

  /// `check`, then the unit direction as detail::unit_direction computes it.
  bool prepare(const Ray& ray, RayResult& out, Eigen::Vector3f& dir, OriginCache& cache) const {
    float n2 = 0.0F;
    if (!check(ray, out, n2, cache)) return false;
    dir = ray.direction * (1.0F / std::sqrt(n2));
    return true;
  }

  [[nodiscard]] float trace_far(const Ray& ray) const {
    return std::isinf(ray.max_range_m) ? ray.max_range_m : ray.max_range_m + trace_extra;
  }

  void trace_single(std::span<const Ray> rays, std::span<RayResult> results) const {
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    OriginCache cache;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      Eigen::Vector3f dir;
      if (!prepare(rays[i], results[i], dir, cache)) continue;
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
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        detail::set_no_hit(results[i], rays[i].max_range_m);
      } else {
        resolve_hit(rays[i], dir, rh.hit.geomID, rh.hit.primID, rh.ray.tfar,
                    Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), results[i]);
      }
    }
  }

  /// Writes an origin and a direction into lane `l` of packet `rh`.
  template <class RayHitN>
  static void put_ray(RayHitN& rh, int l, const Eigen::Vector3f& origin,
                      const Eigen::Vector3f& dir) {
    rh.ray.org_x[l] = origin.x();
    rh.ray.org_y[l] = origin.y();
    rh.ray.org_z[l] = origin.z();
    rh.ray.dir_x[l] = dir.x();
    rh.ray.dir_y[l] = dir.y();
    rh.ray.dir_z[l] = dir.z();
  }

  /// Loads lane `l` of packet `rh` with `ray` when `check` says it is to be
  /// traced; otherwise writes its result and leaves the lane invalid.
  template <class RayHitN>
  bool load_lane(const Ray& ray, RayResult& out, OriginCache& cache, RayHitN& rh, int l, int* valid,
                 float* max_range) const {
    valid[l] = 0;
    Eigen::Vector3f dir;
    if (!prepare(ray, out, dir, cache)) return false;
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
  bool load_packet(const Ray* batch, int n, RayResult* out, OriginCache& cache, RayHitN& rh,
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
  bool load_full_packet(const Ray* batch, RayResult* out, OriginCache& cache, RTCRayHit16& rh,
                        int* valid, float* max_range) const {
    for (int l = 0; l < kLanes; ++l) {
      put_ray(rh, l, batch[l].origin, batch[l].direction);
      max_range[l] = batch[l].max_range_m;
    }
    refresh(cache, batch[0].origin);
    const float origin[3] = {cache.origin.x(), cache.origin.y(), cache.origin.z()};
    if (load_lanes(origin, cache.status == RayStatus::kHit, trace_extra, max_range, rh, valid) ==
        0) {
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
    OriginCache cache;
    alignas(64) RayHitN rh{};
    alignas(64) int valid[N];
    alignas(64) float max_range[N];
    // 16-wide packets of plain voxel quads resolve their hits lane-parallel;
    // everything else (leaf boxes, inset faces, surface triangles, the rare
    // lanes that kernel hands back) takes resolve_hit.
    constexpr bool kLaneParallel = N == kLanes;
    const bool resolve_lanes =
        kLaneParallel && lane_parallel_enabled && !quad_keys.empty() && face_inset == 0.0;
    const QuadScene quad_scene{quad_keys.data(), voxel_geom, frame.resolution, inv_resolution,
                               res_f};
    QuadHits hits;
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
      intersect(valid, scene, &ctx, &rh);
      if constexpr (kLaneParallel) {
        if (resolve_lanes) resolve_quad_hits(rh, valid, max_range, quad_scene, hits);
      }
      for (int l = 0; l < n; ++l) {
        if (valid[l] == 0) continue;
        RayResult& r = out[l];
        if (rh.hit.geomID[l] == RTC_INVALID_GEOMETRY_ID) {
          detail::set_no_hit(r, max_range[l]);
        } else if (resolve_lanes && hits.done[l] != 0) {
          r.status = RayStatus::kHit;
          r.range_m = hits.range[l];
          r.voxel_centre = {hits.centre[0][l], hits.centre[1][l], hits.centre[2][l]};
          r.incidence_cos = hits.incidence[l];
        } else {
          resolve_hit(batch[l], Eigen::Vector3f(rh.ray.dir_x[l], rh.ray.dir_y[l], rh.ray.dir_z[l]),
                      rh.hit.geomID[l], rh.hit.primID[l], rh.ray.tfar[l],
                      Eigen::Vector3f(rh.hit.Ng_x[l], rh.hit.Ng_y[l], rh.hit.Ng_z[l]), r);
        }
      }
    }
  }

  void trace(std::span<const Ray> rays, std::span<RayResult> results) const {
    const ScopedFlushDenormals ftz;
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
    : EmbreeCaster(tree, TriangleMesh{}, params) {}

EmbreeCaster::EmbreeCaster(const octomap::OcTree& tree, TriangleMesh surface,
                           const CasterParams& params) {
  for (const auto& t : surface.triangles) {
    if (t.maxCoeff() >= surface.vertices.size()) {
      throw std::invalid_argument("embree: a surface triangle indexes past the vertices");
    }
  }
  for (const Eigen::Vector3f& v : surface.vertices) {
    if (!v.allFinite()) throw std::invalid_argument("embree: a surface vertex is not finite");
  }
  if (!(params.face_inset_voxels >= 0.0 && params.face_inset_voxels <= 0.5)) {
    throw std::invalid_argument("embree: face_inset_voxels must be in [0, 0.5]");
  }
  if (params.face_inset_voxels != 0.0 && params.geometry == CasterParams::Geometry::kLeafBoxes) {
    throw std::invalid_argument("embree: face_inset_voxels needs quads, not leaf boxes");
  }
  if (params.packet_width != 1 && params.packet_width != 4 && params.packet_width != 8 &&
      params.packet_width != 16) {
    throw std::invalid_argument("embree: packet_width must be 1, 4, 8 or 16 (got " +
                                std::to_string(params.packet_width) + ")");
  }
  const auto t0 = std::chrono::steady_clock::now();
  impl_ = std::make_unique<Impl>(tree, params);
  BuildInfo& info = impl_->info;
  switch (params.geometry) {
    case CasterParams::Geometry::kAuto: {
      impl_->quads = detail::exposed_faces(impl_->grid, /*merge=*/true);
      const std::size_t leaves = impl_->grid.occupied_leaves();
      if (2 * impl_->quads.size() > 3 * leaves && params.face_inset_voxels == 0.0) {
        impl_->quads = {};
        impl_->boxes = leaf_boxes(tree, impl_->frame);
        info.representation = "leaf-boxes";
      } else {
        info.representation = "merged-quads";
      }
      break;
    }
    case CasterParams::Geometry::kMergedQuads:
      impl_->quads = detail::exposed_faces(impl_->grid, /*merge=*/true);
      info.representation = "merged-quads";
      break;
    case CasterParams::Geometry::kUnitQuads:
      impl_->quads = detail::exposed_faces(impl_->grid, /*merge=*/false);
      info.representation = "unit-quads";
      break;
    case CasterParams::Geometry::kLeafBoxes:
      impl_->boxes = leaf_boxes(tree, impl_->frame);
      info.representation = "leaf-boxes";
      break;
  }
  if (!surface.triangles.empty()) info.representation += "+surface";
  const std::size_t surface_triangles = surface.triangles.size();
  impl_->surface = std::move(surface);
  impl_->build(params.robust, params.high_quality_bvh);
  info.build_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  info.primitives = impl_->quads.size() + impl_->boxes.size() + surface_triangles;
  info.memory_bytes = static_cast<std::size_t>(std::max(0LL, impl_->embree_bytes.load())) +
                      impl_->quads.capacity() * sizeof(detail::FaceQuad) +
                      impl_->quad_keys.capacity() * sizeof(QuadKeys) +
                      impl_->boxes.capacity() * sizeof(LeafBox) + impl_->grid.memory_bytes();
}

EmbreeCaster::~EmbreeCaster() = default;

void EmbreeCaster::cast(std::span<const Ray> rays, std::span<RayResult> results) const {
  const Impl& impl = *impl_;
  detail::cast_chunked(
      impl.arena, rays, results,
      [&](std::span<const Ray> r, std::span<RayResult> out) { impl.trace(r, out); });
}

void EmbreeCaster::cast_beams(std::span<const SensorFrame> frames,
                              std::span<const Eigen::Vector3f> directions, float max_range_m,
                              const BeamSink& sink) const {
  const Impl& impl = *impl_;
  detail::cast_beams_blocked(
      impl.arena, frames, directions, max_range_m, sink,
      [&](std::span<const Ray> rays, std::span<RayResult> results) { impl.trace(rays, results); });
}

const BuildInfo& EmbreeCaster::build_info() const { return impl_->info; }

double EmbreeCaster::resolution() const { return impl_->frame.resolution; }

void EmbreeCaster::cast_columns(const RayColumns& rays, const ResultColumns& results) const {
  const Impl& impl = *impl_;
  detail::cast_columns_blocked(
      impl.arena, rays, results,
      [&](std::span<const Ray> r, std::span<RayResult> out) { impl.trace(r, out); });
}

}  // namespace incline::raycast
