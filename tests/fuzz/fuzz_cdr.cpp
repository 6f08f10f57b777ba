// Fuzz target: the CDR decoders (bench/eval/include/incline/eval/cdr.hpp).
// The first byte picks the message type, the rest is its CDR bytes. Every
// input must decode or throw CdrError: no crash, no read past the end (ASan),
// no undefined behaviour (UBSan), no allocation the bytes do not justify
// (libFuzzer's -rss_limit_mb / -malloc_limit_mb).

#include <cstddef>
#include <cstdint>
#include <span>

#include "incline/eval/cdr.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ros = incline::eval::ros;
  if (size == 0) return 0;
  const std::span<const std::byte> bytes(reinterpret_cast<const std::byte*>(data) + 1, size - 1);
  try {
    switch (data[0] % 5) {
      case 0:
        (void)ros::decode_laser_scan(bytes);
        break;
      case 1:
        (void)ros::cloud_points(ros::decode_point_cloud2(bytes));
        break;
      case 2:
        (void)ros::decode_odometry(bytes);
        break;
      case 3:
        (void)ros::decode_tf_message(bytes);
        break;
      default:
        (void)ros::decode_imu(bytes);
        break;
    }
  } catch (const ros::CdrError&) {
    // The expected answer to a bad message.
  }
  return 0;
}
