#pragma once
/// \file
/// The ROS 2 messages a localizer needs, decoded from their CDR bytes (as
/// rosbag2 stores them) without ROS: LaserScan, PointCloud2, Odometry,
/// TFMessage and Imu. CDR (OMG XCDR1, the ROS 2 default): a 4-byte
/// encapsulation header (`00 01 00 00` little endian, `00 00 00 00` big
/// endian), then the fields in order, each aligned to its own size relative
/// to the byte after the header; strings are a uint32 length counting the
/// terminating NUL, then the bytes; sequences a uint32 count, then the
/// elements. Every read is bounds-checked: a message too short for what it
/// declares is a CdrError naming the field, never a read past its end.

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "incline/core/pose.hpp"

namespace incline::eval::ros {

/// A message whose bytes do not hold what its type declares.
class CdrError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads CDR fields in order from a message's bytes.
class CdrReader {
 public:
  /// `bytes` is the whole message, encapsulation header first; `type`
  /// prefixes the field names in errors. Throws CdrError for a header that
  /// is not plain CDR (little or big endian).
  CdrReader(std::span<const std::byte> bytes, std::string_view type);

  [[nodiscard]] std::uint8_t u8(std::string_view field);
  [[nodiscard]] bool boolean(std::string_view field) { return u8(field) != 0; }
  [[nodiscard]] std::int32_t i32(std::string_view field);
  [[nodiscard]] std::uint32_t u32(std::string_view field);
  [[nodiscard]] float f32(std::string_view field);
  [[nodiscard]] double f64(std::string_view field);
  [[nodiscard]] std::string string(std::string_view field);
  /// A sequence's element count, checked against the bytes left at
  /// `min_element_bytes` each (so that a lying count allocates nothing).
  [[nodiscard]] std::uint32_t count(std::string_view field, std::size_t min_element_bytes);
  /// `n` float32s (a float32[] after its count).
  [[nodiscard]] std::vector<float> f32s(std::uint32_t n, std::string_view field);
  /// `n` bytes (a uint8[] after its count), in place.
  [[nodiscard]] std::span<const std::byte> bytes(std::size_t n, std::string_view field);
  void skip_f64s(std::size_t n, std::string_view field);

  [[nodiscard]] bool big_endian() const { return big_endian_; }
  [[nodiscard]] std::size_t remaining() const { return body_.size() - pos_; }

 private:
  void align(std::size_t n);
  const std::byte* take(std::size_t n, std::string_view field);

  std::span<const std::byte> body_;  ///< after the encapsulation header
  std::size_t pos_{0};
  bool big_endian_{false};
  std::string_view type_;
};

/// std_msgs/Header.
struct Header {
  std::int64_t stamp_ns{0};  ///< sec * 1e9 + nanosec
  std::string frame_id;
};

/// sensor_msgs/msg/LaserScan.
struct LaserScanMsg {
  Header header;
  float angle_min{0}, angle_max{0}, angle_increment{0}, time_increment{0}, scan_time{0};
  float range_min{0}, range_max{0};
  std::vector<float> ranges;
  std::vector<float> intensities;
};

/// sensor_msgs/msg/PointField datatypes.
enum class PointFieldType : std::uint8_t {
  kInt8 = 1,
  kUint8 = 2,
  kInt16 = 3,
  kUint16 = 4,
  kInt32 = 5,
  kUint32 = 6,
  kFloat32 = 7,
  kFloat64 = 8
};

struct PointField {
  std::string name;
  std::uint32_t offset{0};
  std::uint8_t datatype{0};
  std::uint32_t count{1};
};

/// sensor_msgs/msg/PointCloud2, its data kept as bytes.
struct PointCloud2Msg {
  Header header;
  std::uint32_t height{0}, width{0};
  std::vector<PointField> fields;
  bool is_bigendian{false};
  std::uint32_t point_step{0}, row_step{0};
  std::vector<std::byte> data;
  bool is_dense{false};
};

/// nav_msgs/msg/Odometry (the pose; the twist is skipped).
struct OdometryMsg {
  Header header;
  std::string child_frame_id;
  Pose3 pose;  ///< of child_frame_id in header.frame_id
};

/// geometry_msgs/msg/TransformStamped.
struct TransformMsg {
  Header header;  ///< frame_id: the parent
  std::string child_frame_id;
  Pose3 transform;  ///< parent -> child
};

/// sensor_msgs/msg/Imu (the orientation; rates and accelerations skipped).
struct ImuMsg {
  Header header;
  Eigen::Quaterniond orientation{Eigen::Quaterniond::Identity()};
  /// orientation_covariance[0] == -1: the IMU gives no orientation (REP 145).
  bool has_orientation{true};
};

/// Decoders: each throws CdrError naming the type and the field that the
/// bytes cannot hold (and, for a PointCloud2, data shorter than width x
/// height x point_step).
LaserScanMsg decode_laser_scan(std::span<const std::byte> bytes);
PointCloud2Msg decode_point_cloud2(std::span<const std::byte> bytes);
OdometryMsg decode_odometry(std::span<const std::byte> bytes);
std::vector<TransformMsg> decode_tf_message(std::span<const std::byte> bytes);
ImuMsg decode_imu(std::span<const std::byte> bytes);

/// The x, y, z of every point of `cloud` (float32 or float64 fields named x,
/// y, z at any offset; other fields skipped), in the cloud's frame. Throws
/// CdrError when x, y or z is missing or of another type, or lies outside
/// point_step.
std::vector<Eigen::Vector3f> cloud_points(const PointCloud2Msg& cloud);

/// The message types decoded above, by their rosbag2 names.
bool is_known_type(std::string_view type);

}  // namespace incline::eval::ros
