#pragma once
// Small helpers every Embree scene in this module needs.

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

#include "incline/core/mesh.hpp"

#if defined(__SSE__)
#include <xmmintrin.h>
#endif

namespace incline::raycast::detail {

/// Sets flush-to-zero and denormals-are-zero for the current thread while in
/// scope, as Embree asks of every tracing thread, and restores the old mode.
class ScopedFlushDenormals {
 public:
#if defined(__SSE__)
  ScopedFlushDenormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | 0x8040U); }
  ~ScopedFlushDenormals() { _mm_setcsr(saved_); }

 private:
  unsigned int saved_;
#endif
};

/// The configuration every Embree device here is made with: Embree's
/// defaults, except in a ThreadSanitizer build, where the BVH build runs on
/// the calling thread: Embree is not instrumented, and the TBB task groups
/// its build leaves on our stack are hand-offs TSan cannot see (it reports
/// our next use of those stack bytes as a race). Tracing, our own
/// parallel_for over rtcIntersect, stays parallel: that is what TSan checks.
inline const char* device_config() {
#if defined(__SANITIZE_THREAD__)
  return "threads=1";
#else
  return nullptr;
#endif
}

inline std::string embree_error_text(RTCError e) {
  switch (e) {
    case RTC_ERROR_NONE:
      return "none";
    case RTC_ERROR_UNKNOWN:
      return "unknown error";
    case RTC_ERROR_INVALID_ARGUMENT:
      return "invalid argument";
    case RTC_ERROR_INVALID_OPERATION:
      return "invalid operation";
    case RTC_ERROR_OUT_OF_MEMORY:
      return "out of memory";
    case RTC_ERROR_UNSUPPORTED_CPU:
      return "unsupported CPU";
    case RTC_ERROR_CANCELLED:
      return "cancelled";
  }
  return "error " + std::to_string(static_cast<int>(e));
}

/// Attaches `mesh` to `scene` as one committed triangle geometry; returns
/// its geometry ID. The indices must already be checked against the vertices.
inline unsigned attach_triangles(RTCDevice device, RTCScene scene, const TriangleMesh& mesh) {
  RTCGeometry geom = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
  auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(
      geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), mesh.vertices.size()));
  auto* idx = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geom, RTC_BUFFER_TYPE_INDEX, 0,
                                                             RTC_FORMAT_UINT3, 3 * sizeof(unsigned),
                                                             mesh.triangles.size()));
  if (v == nullptr || idx == nullptr) {
    rtcReleaseGeometry(geom);
    throw std::runtime_error("embree: cannot allocate the triangle buffers: " +
                             embree_error_text(rtcGetDeviceError(device)));
  }
  for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
    for (int a = 0; a < 3; ++a) v[3 * i + static_cast<std::size_t>(a)] = mesh.vertices[i][a];
  }
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    for (int a = 0; a < 3; ++a) idx[3 * i + static_cast<std::size_t>(a)] = mesh.triangles[i][a];
  }
  rtcCommitGeometry(geom);
  const unsigned id = rtcAttachGeometry(scene, geom);
  rtcReleaseGeometry(geom);
  return id;
}

/// RayResult::incidence_cos from Embree's (unnormalised) geometric normal
/// `ng` and the ray's unit direction; NaN for a degenerate normal.
inline float incidence_cos(const Eigen::Vector3f& ng, const Eigen::Vector3f& dir) {
  const float n = ng.norm();
  return n > 0.0F ? std::min(1.0F, std::abs(ng.dot(dir)) / n)
                  : std::numeric_limits<float>::quiet_NaN();
}

}  // namespace incline::raycast::detail
