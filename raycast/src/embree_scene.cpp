#include "embree_scene.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>

#include <octomap/OcTree.h>

#include "embree_util.hpp"
#include "octree_leaves.hpp"

namespace incline::raycast::detail {
namespace {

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

}  // namespace

std::vector<LeafBox> leaf_boxes(const octomap::OcTree& tree, const KeySpace& keys) {
  std::vector<LeafBox> boxes;
  for_each_occupied_leaf(tree, keys, [&](const VoxelKey& lo, int size) {
    LeafBox b{};
    b.size = static_cast<std::uint16_t>(size);
    for (int a = 0; a < 3; ++a) {
      b.lo[a] = static_cast<std::uint16_t>(lo[a]);
      b.lower[a] = static_cast<float>(keys.lower(lo[a]));
      b.upper[a] = static_cast<float>(keys.lower(lo[a] + size));
    }
    boxes.push_back(b);
  });
  return boxes;
}

EmbreeScene::EmbreeScene(SceneGeometry geometry, const KeySpace& keys, bool robust,
                         bool high_quality,
                         const std::function<void(const std::function<void()>&)>& commit)
    : geometry_(std::move(geometry)) {
  device_ = rtcNewDevice(device_config());
  if (device_ == nullptr) {
    throw std::runtime_error("embree: cannot create a device: " +
                             embree_error_text(rtcGetDeviceError(nullptr)));
  }
  rtcSetDeviceMemoryMonitorFunction(device_, &EmbreeScene::monitor, this);
  scene_ = rtcNewScene(device_);
  rtcSetSceneFlags(scene_, robust ? RTC_SCENE_FLAG_ROBUST : RTC_SCENE_FLAG_NONE);
  rtcSetSceneBuildQuality(scene_, high_quality ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM);
  if (!geometry_.boxes.empty()) attach_boxes();
  if (!geometry_.quads.empty()) attach_quads(keys);
  if (!geometry_.surface.triangles.triangles.empty()) {
    attach_triangles(device_, scene_, geometry_.surface.triangles);
  }
  if (!geometry_.surface.patches.empty()) attach_grid();
  commit([&] { rtcCommitScene(scene_); });
  if (const RTCError e = rtcGetDeviceError(device_); e != RTC_ERROR_NONE) {
    throw std::runtime_error("embree: scene build failed: " + embree_error_text(e));
  }
}

EmbreeScene::~EmbreeScene() {
  if (scene_ != nullptr) rtcReleaseScene(scene_);
  if (device_ != nullptr) rtcReleaseDevice(device_);
}

bool EmbreeScene::monitor(void* user, ssize_t bytes, bool /*post*/) {
  static_cast<EmbreeScene*>(user)->embree_bytes_.fetch_add(bytes);
  return true;  // never refuse an allocation
}

void EmbreeScene::attach_boxes() {
  std::vector<LeafBox>& boxes = geometry_.boxes;
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_USER);
  rtcSetGeometryUserPrimitiveCount(geom, static_cast<unsigned>(boxes.size()));
  rtcSetGeometryUserData(geom, boxes.data());
  rtcSetGeometryBoundsFunction(geom, &leaf_box_bounds, nullptr);
  rtcSetGeometryIntersectFunction(geom, &leaf_box_intersect);
  rtcCommitGeometry(geom);
  voxel_geom_ = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
}

void EmbreeScene::attach_quads(const KeySpace& keys) {
  const std::vector<FaceQuad>& quads = geometry_.quads;
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_QUAD);
  auto* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), 4 * quads.size()));
  auto* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT4, 4 * sizeof(unsigned), quads.size()));
  if (vertices == nullptr || indices == nullptr) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("embree: cannot allocate the quad buffers: " +
                             embree_error_text(rtcGetDeviceError(device_)));
  }
  const double inset = geometry_.face_inset_voxels;
  for (std::size_t q = 0; q < quads.size(); ++q) {
    const FaceQuad& f = quads[q];
    const int a = f.axis;
    const int ua = (a + 1) % 3;
    const int wa = (a + 2) % 3;
    const double f_inset = f.inset_level == FaceQuad::kDefaultInset ? inset : f.inset_level / 254.0;
    const auto plane = static_cast<float>(keys.lower(f.layer + (f.sign > 0 ? 1 : 0)) -
                                          f.sign * f_inset * keys.resolution);
    const auto u_lo = static_cast<float>(keys.lower(f.u0));
    const auto u_hi = static_cast<float>(keys.lower(f.u1 + 1));
    const auto w_lo = static_cast<float>(keys.lower(f.w0));
    const auto w_hi = static_cast<float>(keys.lower(f.w1 + 1));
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
  voxel_geom_ = rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
  quad_keys_.reserve(quads.size());
  for (const FaceQuad& f : quads) quad_keys_.push_back(keys_of(f));
}

void EmbreeScene::attach_grid() {
  Surface& s = geometry_.surface;
  const std::size_t vertices = s.grid_vertices.size();
  // Embree reads the last vertex with a 16-byte load: pad the shared buffer.
  s.grid_vertices.emplace_back(0.0F, 0.0F, 0.0F);
  RTCGeometry geom = rtcNewGeometry(device_, RTC_GEOMETRY_TYPE_GRID);
  rtcSetSharedGeometryBuffer(geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                             s.grid_vertices.data(), 0, sizeof(Eigen::Vector3f), vertices);
  auto* grids = static_cast<RTCGrid*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_GRID, 0, RTC_FORMAT_GRID, sizeof(RTCGrid), s.patches.size()));
  if (grids == nullptr) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("embree: cannot allocate the grid buffer: " +
                             embree_error_text(rtcGetDeviceError(device_)));
  }
  for (std::size_t i = 0; i < s.patches.size(); ++i) {
    const Surface::Patch& p = s.patches[i];
    grids[i].startVertexID = static_cast<unsigned>(std::size_t{p.row} * s.grid_width + p.col);
    grids[i].stride = s.grid_width;
    grids[i].width = p.width;
    grids[i].height = p.height;
  }
  rtcCommitGeometry(geom);
  rtcAttachGeometry(scene_, geom);
  rtcReleaseGeometry(geom);
}

std::size_t EmbreeScene::memory_bytes() const {
  return static_cast<std::size_t>(std::max(0LL, embree_bytes_.load())) +
         geometry_.quads.capacity() * sizeof(FaceQuad) + quad_keys_.capacity() * sizeof(QuadKeys) +
         geometry_.boxes.capacity() * sizeof(LeafBox) +
         geometry_.surface.grid_vertices.capacity() * sizeof(Eigen::Vector3f);
}

}  // namespace incline::raycast::detail
