// The Embree backend's per-ray arithmetic (embree_kernels.hpp). Built with
// -ffp-contract=off -fno-math-errno -fno-trapping-math (raycast/CMakeLists.txt):
// no multiply-add is fused, so every instruction set rounds as the scalar
// path and OctoMap do, and branch-free selects over divisions and square
// roots vectorise. Change the scalar and the lane-parallel code together;
// test `RandomAgreement.LaneParallelPacketsGiveTheBitsOfLaneByLane` holds
// them to the same bits.

#include "embree_kernels.hpp"

#include "embree_util.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace incline::raycast::detail {
namespace {

// The lane-parallel functions below are built for AVX-512, AVX2 and plain
// x86-64; the loader picks one for the CPU it runs on (GCC's ifunc). Other
// compilers and CPUs get the plain build, and so does a ThreadSanitizer
// build (GCC resolves the ifuncs before TSan starts, and crashes at load).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define INCLINE_LANE_CLONES [[gnu::target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")]]
#else
#define INCLINE_LANE_CLONES
#endif

/// Checks one ray. Returns true when it must be traced, with `n2` its
/// direction's squared norm; otherwise writes its final result.
bool check(const HitScene& scene, const Ray& ray, RayResult& out, float& n2, OriginCache& cache) {
  refresh(scene, cache, ray.origin);
  n2 = ray.direction.squaredNorm();
  if (!(n2 > 0.0F) || !std::isfinite(n2) || !(ray.max_range_m > 0.0F) ||
      cache.status == RayStatus::kInvalidRay) {
    set_failed(out, RayStatus::kInvalidRay);
    return false;
  }
  if (cache.status != RayStatus::kHit) {
    if (cache.status == RayStatus::kOriginOccupied) {
      set_origin_occupied(out, scene.keys, cache.key);
    } else {
      set_failed(out, cache.status);
    }
    return false;
  }
  return true;
}

template <int A>
void resolve_on(const HitScene& scene, const Ray& ray, const Eigen::Vector3f& dir,
                const FaceQuad& f, float tfar, RayResult& out) {
  constexpr int kU = (A + 1) % 3;
  constexpr int kW = (A + 2) % 3;
  constexpr int kOff = KeySpace::kTreeMaxVal;
  const KeySpace& frame = scene.keys;
  const double res = frame.resolution;
  const double inv_resolution = scene.inv_resolution;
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
    const int k = KeySpace::floor_to_int(x) + kOff;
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
  if (!(tfar + scene.res_f < ray.max_range_m) &&
      !centre_within_range(centre_f, ray.origin, ray.max_range_m)) {
    return set_no_hit(out, ray.max_range_m);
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
    const BoxEntry box = box_entry(o, d, centre - half, centre + half);
    entry = box.range_m;
    incidence = box.incidence_cos;
  }
  out.status = RayStatus::kHit;
  out.range_m = static_cast<float>(entry);
  out.voxel_centre = centre_f;
  out.incidence_cos = incidence;
}

/// The finest voxel of leaf `b` the ray enters at `tfar`: on the entry axis
/// (the last slab entered) the near layer, on the others the hit point's
/// key, kept inside the leaf.
void resolve_box(const HitScene& scene, const Ray& ray, const Eigen::Vector3f& dir,
                 const LeafBox& b, float tfar, RayResult& out) {
  const KeySpace& frame = scene.keys;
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
      const double x = std::clamp((o[a] + static_cast<double>(tfar) * d[a]) * scene.inv_resolution,
                                  static_cast<double>(lo - KeySpace::kTreeMaxVal),
                                  static_cast<double>(hi - KeySpace::kTreeMaxVal));
      key[a] = std::min(KeySpace::floor_to_int(x) + KeySpace::kTreeMaxVal, hi);
    }
  }
  const Eigen::Vector3d centre = frame.centre(key);
  if (!centre_within_range(centre.cast<float>(), ray.origin, ray.max_range_m)) {
    return set_no_hit(out, ray.max_range_m);
  }
  const Eigen::Vector3d half = Eigen::Vector3d::Constant(0.5 * frame.resolution);
  set_hit(out, frame, key, box_entry(o, d, centre - half, centre + half));
}

/// The occupied finest-level voxel at the hit point on primitive `prim` (a
/// quad or a leaf box), and the distance to where the ray enters that
/// voxel's box, computed in double as the reference does.
void resolve_voxel(const HitScene& scene, const Ray& ray, const Eigen::Vector3f& dir, unsigned prim,
                   float tfar, RayResult& out) {
  if (scene.boxes != nullptr) return resolve_box(scene, ray, dir, scene.boxes[prim], tfar, out);
  const FaceQuad& f = scene.quads[prim];
  // One instantiation per face axis, so that every index is a constant.
  switch (f.axis) {
    case 0:
      return resolve_on<0>(scene, ray, dir, f, tfar, out);
    case 1:
      return resolve_on<1>(scene, ray, dir, f, tfar, out);
    default:
      return resolve_on<2>(scene, ray, dir, f, tfar, out);
  }
}

}  // namespace

QuadKeys keys_of(const FaceQuad& f) {
  constexpr int kOff = KeySpace::kTreeMaxVal;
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

// ---- scalar, one ray at a time ---------------------------------------------

void refresh(const HitScene& scene, OriginCache& cache, const Eigen::Vector3f& origin) {
  if (origin == cache.origin) return;
  cache.origin = origin;
  if (!origin.allFinite()) {
    cache.status = RayStatus::kInvalidRay;
  } else if (!scene.keys.key_of(origin.cast<double>(), cache.key)) {
    cache.status = RayStatus::kOriginOutsideMap;
  } else {
    cache.status = scene.grid->occupied(cache.key) ? RayStatus::kOriginOccupied : RayStatus::kHit;
  }
}

bool prepare(const HitScene& scene, const Ray& ray, RayResult& out, Eigen::Vector3f& dir,
             OriginCache& cache) {
  float n2 = 0.0F;
  if (!check(scene, ray, out, n2, cache)) return false;
  dir = ray.direction * (1.0F / std::sqrt(n2));
  return true;
}

void resolve_hit(const HitScene& scene, const Ray& ray, const Eigen::Vector3f& dir, unsigned geom,
                 unsigned prim, float tfar, const Eigen::Vector3f& ng, RayResult& out) {
  if (geom == scene.voxel_geom && scene.face_inset == 0.0) {
    return resolve_voxel(scene, ray, dir, prim, tfar, out);
  }
  // A surface triangle or an inset face: the range is Embree's distance,
  // the "voxel" the one the hit point lies in, the max-range rule on the
  // range.
  if (!(tfar <= ray.max_range_m)) return set_no_hit(out, ray.max_range_m);
  const Eigen::Vector3d hit = (ray.origin + tfar * dir).cast<double>();
  VoxelKey key;
  out.status = RayStatus::kHit;
  out.range_m = tfar;
  out.voxel_centre =
      scene.keys.key_of(hit, key) ? scene.keys.centre(key).cast<float>() : hit.cast<float>();
  out.incidence_cos = incidence_cos(ng, dir);
}

// ---- lane-parallel, 16 rays at once -----------------------------------------

INCLINE_LANE_CLONES void resolve_quad_hits(const RTCRayHit16& __restrict rh,
                                           const int* __restrict valid,
                                           const float* __restrict max_range, const HitScene& scene,
                                           QuadHits& __restrict out) {
  const QuadKeys* __restrict quads = scene.quad_keys;
  const unsigned voxel_geom = scene.voxel_geom;
  const double resolution = scene.keys.resolution;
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
      const int k = KeySpace::floor_to_int(x);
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

}  // namespace incline::raycast::detail
