#pragma once
// Small helpers every Embree scene in this module needs.

#include <string>

#include <embree3/rtcore.h>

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

}  // namespace incline::raycast::detail
