#include "incline/raycast/mesh_caster.hpp"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>
#include "embree_util.hpp"

namespace incline::raycast {

struct MeshCaster::Impl {
  RTCDevice device{nullptr};
  RTCScene scene{nullptr};

  Impl() = default;
  ~Impl() {
    if (scene != nullptr) rtcReleaseScene(scene);
    if (device != nullptr) rtcReleaseDevice(device);
  }
  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  void trace(std::span<const Ray> rays, std::span<RayResult> results) const {
    const detail::ScopedFlushDenormals ftz;
    RTCIntersectContext ctx;
    rtcInitIntersectContext(&ctx);
    constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
    for (std::size_t i = 0; i < rays.size(); ++i) {
      const Ray& ray = rays[i];
      RayResult& out = results[i];
      const float n2 = ray.direction.squaredNorm();
      if (!ray.origin.allFinite() || !(n2 > 0.0F) || !std::isfinite(n2) ||
          !(ray.max_range_m > 0.0F)) {
        out = {RayStatus::kInvalidRay, kNaN, Eigen::Vector3f::Constant(kNaN)};
        continue;
      }
      const Eigen::Vector3f dir = ray.direction / std::sqrt(n2);
      RTCRayHit rh{};
      rh.ray.org_x = ray.origin.x();
      rh.ray.org_y = ray.origin.y();
      rh.ray.org_z = ray.origin.z();
      rh.ray.dir_x = dir.x();
      rh.ray.dir_y = dir.y();
      rh.ray.dir_z = dir.z();
      rh.ray.tnear = 0.0F;
      rh.ray.tfar = ray.max_range_m;
      rh.ray.mask = 0xFFFFFFFFU;
      rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
      rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
      rtcIntersect1(scene, &ctx, &rh);
      if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) {
        out = {RayStatus::kNoHit, ray.max_range_m, Eigen::Vector3f::Constant(kNaN)};
      } else {
        out = {RayStatus::kHit, rh.ray.tfar, ray.origin + rh.ray.tfar * dir,
               detail::incidence_cos(Eigen::Vector3f(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z), dir)};
      }
    }
  }
};

MeshCaster::MeshCaster(const TriangleMesh& mesh, int threads)
    : BatchedCaster(threads), impl_(std::make_unique<Impl>()) {
  if (mesh.triangles.empty()) throw std::invalid_argument("mesh caster: the mesh has no triangles");
  for (const auto& t : mesh.triangles) {
    if (t.maxCoeff() >= mesh.vertices.size()) {
      throw std::invalid_argument("mesh caster: a triangle indexes past the vertices");
    }
  }
  Impl& impl = *impl_;
  impl.device = rtcNewDevice(detail::device_config());
  if (impl.device == nullptr) {
    throw std::runtime_error("embree: cannot create a device: " +
                             detail::embree_error_text(rtcGetDeviceError(nullptr)));
  }
  impl.scene = rtcNewScene(impl.device);
  rtcSetSceneFlags(impl.scene, RTC_SCENE_FLAG_ROBUST);
  detail::attach_triangles(impl.device, impl.scene, mesh);
  run_in_arena([&] { rtcCommitScene(impl.scene); });
  if (const RTCError e = rtcGetDeviceError(impl.device); e != RTC_ERROR_NONE) {
    throw std::runtime_error("embree: scene build failed: " + detail::embree_error_text(e));
  }
}

MeshCaster::~MeshCaster() = default;

void MeshCaster::trace(std::span<const Ray> rays, std::span<RayResult> results) const {
  impl_->trace(rays, results);
}

}  // namespace incline::raycast
