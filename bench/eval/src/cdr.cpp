#include "incline/eval/cdr.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>

namespace incline::eval::ros {
namespace {

template <typename T>
T load(const std::byte* p, bool big_endian) {
  std::array<std::byte, sizeof(T)> raw{};
  std::memcpy(raw.data(), p, sizeof(T));
  if (big_endian != (std::endian::native == std::endian::big)) std::reverse(raw.begin(), raw.end());
  return std::bit_cast<T>(raw);
}

}  // namespace

CdrReader::CdrReader(std::span<const std::byte> bytes, std::string_view type) : type_(type) {
  if (bytes.size() < 4) {
    throw CdrError(std::string(type) + ": message of " + std::to_string(bytes.size()) +
                   " bytes has no CDR encapsulation header");
  }
  const auto kind = static_cast<unsigned>(bytes[1]);
  if (bytes[0] != std::byte{0} || kind > 1) {
    throw CdrError(std::string(type) + ": not plain CDR: encapsulation header " +
                   std::to_string(static_cast<unsigned>(bytes[0])) + " " + std::to_string(kind) +
                   " (expected 0 0 or 0 1)");
  }
  big_endian_ = kind == 0;
  body_ = bytes.subspan(4);
}

void CdrReader::align(std::size_t n) {
  const std::size_t pad = (n - pos_ % n) % n;
  pos_ = std::min(body_.size(), pos_ + pad);
}

const std::byte* CdrReader::take(std::size_t n, std::string_view field) {
  if (n > body_.size() - pos_) {
    throw CdrError(std::string(type_) + "." + std::string(field) + ": needs " + std::to_string(n) +
                   " bytes at offset " + std::to_string(pos_ + 4) + ", the message has " +
                   std::to_string(body_.size() - pos_) + " left");
  }
  const std::byte* p = body_.data() + pos_;
  pos_ += n;
  return p;
}

std::uint8_t CdrReader::u8(std::string_view field) {
  return static_cast<std::uint8_t>(*take(1, field));
}
std::int32_t CdrReader::i32(std::string_view field) {
  align(4);
  return load<std::int32_t>(take(4, field), big_endian_);
}
std::uint32_t CdrReader::u32(std::string_view field) {
  align(4);
  return load<std::uint32_t>(take(4, field), big_endian_);
}
float CdrReader::f32(std::string_view field) {
  align(4);
  return load<float>(take(4, field), big_endian_);
}
double CdrReader::f64(std::string_view field) {
  align(8);
  return load<double>(take(8, field), big_endian_);
}

std::string CdrReader::string(std::string_view field) {
  const std::uint32_t n = u32(field);
  const std::byte* p = take(n, field);
  // The length counts the terminating NUL; an empty string may be 0 or 1.
  std::size_t len = n;
  if (len > 0 && p[len - 1] == std::byte{0}) --len;
  return {reinterpret_cast<const char*>(p), len};
}

std::uint32_t CdrReader::count(std::string_view field, std::size_t min_element_bytes) {
  const std::uint32_t n = u32(field);
  if (min_element_bytes > 0 && n > remaining() / min_element_bytes) {
    throw CdrError(std::string(type_) + "." + std::string(field) + ": declares " +
                   std::to_string(n) + " elements of >= " + std::to_string(min_element_bytes) +
                   " bytes, the message has " + std::to_string(remaining()) + " bytes left");
  }
  return n;
}

std::vector<float> CdrReader::f32s(std::uint32_t n, std::string_view field) {
  align(4);
  const std::byte* p = take(static_cast<std::size_t>(n) * 4, field);
  std::vector<float> out(n);
  if (n == 0) return out;  // memcpy into an empty vector's null data is undefined
  if (big_endian_ == (std::endian::native == std::endian::big)) {
    std::memcpy(out.data(), p, out.size() * 4);
  } else {
    for (std::size_t i = 0; i < n; ++i) out[i] = load<float>(p + 4 * i, big_endian_);
  }
  return out;
}

std::span<const std::byte> CdrReader::bytes(std::size_t n, std::string_view field) {
  return {take(n, field), n};
}

void CdrReader::skip_f64s(std::size_t n, std::string_view field) {
  if (n == 0) return;
  align(8);
  (void)take(8 * n, field);
}

namespace {

Header read_header(CdrReader& r) {
  Header h;
  const std::int32_t sec = r.i32("header.stamp.sec");
  const std::uint32_t nsec = r.u32("header.stamp.nanosec");
  h.stamp_ns = static_cast<std::int64_t>(sec) * 1'000'000'000LL + nsec;
  h.frame_id = r.string("header.frame_id");
  return h;
}

Eigen::Vector3d read_vector3(CdrReader& r, std::string_view field) {
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = r.f64(field);
  return v;
}

Eigen::Quaterniond read_quaternion(CdrReader& r, std::string_view field) {
  const double x = r.f64(field);
  const double y = r.f64(field);
  const double z = r.f64(field);
  const double w = r.f64(field);
  return {w, x, y, z};
}

/// A pose from a message's position and orientation, refused when either is
/// not finite or the orientation is not a rotation.
Pose3 checked_pose(const Eigen::Vector3d& t, const Eigen::Quaterniond& q, std::string_view type,
                   std::string_view field) {
  if (!t.allFinite() || !q.coeffs().allFinite()) {
    throw CdrError(std::string(type) + "." + std::string(field) + ": not finite");
  }
  const double norm = q.norm();
  if (!(norm > 0.5 && norm < 1.5)) {
    throw CdrError(std::string(type) + "." + std::string(field) +
                   ": orientation is not a rotation (quaternion norm " + std::to_string(norm) +
                   ")");
  }
  return {t, q};
}

}  // namespace

LaserScanMsg decode_laser_scan(std::span<const std::byte> bytes) {
  constexpr std::string_view kType = "LaserScan";
  CdrReader r(bytes, kType);
  LaserScanMsg m;
  m.header = read_header(r);
  m.angle_min = r.f32("angle_min");
  m.angle_max = r.f32("angle_max");
  m.angle_increment = r.f32("angle_increment");
  m.time_increment = r.f32("time_increment");
  m.scan_time = r.f32("scan_time");
  m.range_min = r.f32("range_min");
  m.range_max = r.f32("range_max");
  const std::uint32_t n = r.count("ranges", 4);
  m.ranges = r.f32s(n, "ranges");
  const std::uint32_t ni = r.count("intensities", 4);
  m.intensities = r.f32s(ni, "intensities");
  return m;
}

PointCloud2Msg decode_point_cloud2(std::span<const std::byte> bytes) {
  constexpr std::string_view kType = "PointCloud2";
  CdrReader r(bytes, kType);
  PointCloud2Msg m;
  m.header = read_header(r);
  m.height = r.u32("height");
  m.width = r.u32("width");
  // A field is at least a 4-byte name length, offset, datatype and count.
  const std::uint32_t nf = r.count("fields", 13);
  m.fields.resize(nf);
  for (PointField& f : m.fields) {
    f.name = r.string("fields.name");
    f.offset = r.u32("fields.offset");
    f.datatype = r.u8("fields.datatype");
    f.count = r.u32("fields.count");
  }
  m.is_bigendian = r.boolean("is_bigendian");
  m.point_step = r.u32("point_step");
  m.row_step = r.u32("row_step");
  const std::uint32_t nd = r.count("data", 1);
  const std::span<const std::byte> data = r.bytes(nd, "data");
  m.data.assign(data.begin(), data.end());
  m.is_dense = r.boolean("is_dense");
  if (m.row_step < static_cast<std::uint64_t>(m.width) * m.point_step) {
    throw CdrError("PointCloud2: row_step " + std::to_string(m.row_step) + " is under width " +
                   std::to_string(m.width) + " x point_step " + std::to_string(m.point_step));
  }
  // Checked whatever the width: rows of width 0 claimed past the data are a
  // lie too (libFuzzer: 1.4 billion of them took 10 s to walk).
  if (static_cast<std::uint64_t>(m.row_step) * m.height > m.data.size()) {
    throw CdrError("PointCloud2: data has " + std::to_string(m.data.size()) +
                   " bytes, shorter than height " + std::to_string(m.height) + " x row_step " +
                   std::to_string(m.row_step) + " (width " + std::to_string(m.width) +
                   " x point_step " + std::to_string(m.point_step) + ")");
  }
  return m;
}

OdometryMsg decode_odometry(std::span<const std::byte> bytes) {
  constexpr std::string_view kType = "Odometry";
  CdrReader r(bytes, kType);
  OdometryMsg m;
  m.header = read_header(r);
  m.child_frame_id = r.string("child_frame_id");
  const Eigen::Vector3d t = read_vector3(r, "pose.pose.position");
  const Eigen::Quaterniond q = read_quaternion(r, "pose.pose.orientation");
  m.pose = checked_pose(t, q, kType, "pose.pose");
  r.skip_f64s(36, "pose.covariance");
  r.skip_f64s(6 + 36, "twist");
  return m;
}

std::vector<TransformMsg> decode_tf_message(std::span<const std::byte> bytes) {
  constexpr std::string_view kType = "TFMessage";
  CdrReader r(bytes, kType);
  // A transform is at least a stamp, two string lengths and 7 doubles.
  const std::uint32_t n = r.count("transforms", 8 + 8 + 56);
  std::vector<TransformMsg> out(n);
  for (TransformMsg& t : out) {
    t.header = read_header(r);
    t.child_frame_id = r.string("transforms.child_frame_id");
    const Eigen::Vector3d p = read_vector3(r, "transforms.transform.translation");
    const Eigen::Quaterniond q = read_quaternion(r, "transforms.transform.rotation");
    t.transform = checked_pose(p, q, kType, "transforms.transform");
  }
  return out;
}

ImuMsg decode_imu(std::span<const std::byte> bytes) {
  constexpr std::string_view kType = "Imu";
  CdrReader r(bytes, kType);
  ImuMsg m;
  m.header = read_header(r);
  m.orientation = read_quaternion(r, "orientation");
  const double c0 = r.f64("orientation_covariance");
  r.skip_f64s(8, "orientation_covariance");
  r.skip_f64s(3 + 9 + 3 + 9, "angular_velocity");
  m.has_orientation = c0 != -1.0;
  if (m.has_orientation) {
    m.orientation =
        checked_pose(Eigen::Vector3d::Zero(), m.orientation, kType, "orientation").rotation();
  }
  return m;
}

std::vector<Eigen::Vector3f> cloud_points(const PointCloud2Msg& cloud) {
  struct Axis {
    std::uint32_t offset;
    bool f64;
  };
  std::array<std::optional<Axis>, 3> axes;
  constexpr std::array<std::string_view, 3> kNames{"x", "y", "z"};
  for (const PointField& f : cloud.fields) {
    for (std::size_t a = 0; a < 3; ++a) {
      if (f.name != kNames[a]) continue;
      const auto type = static_cast<PointFieldType>(f.datatype);
      if (type != PointFieldType::kFloat32 && type != PointFieldType::kFloat64) {
        throw CdrError("PointCloud2: field '" + f.name + "' has datatype " +
                       std::to_string(f.datatype) + ", need float32 (7) or float64 (8)");
      }
      const bool f64 = type == PointFieldType::kFloat64;
      if (static_cast<std::uint64_t>(f.offset) + (f64 ? 8 : 4) > cloud.point_step) {
        throw CdrError("PointCloud2: field '" + f.name + "' at offset " + std::to_string(f.offset) +
                       " lies outside point_step " + std::to_string(cloud.point_step));
      }
      axes[a] = Axis{f.offset, f64};
    }
  }
  for (std::size_t a = 0; a < 3; ++a) {
    if (!axes[a]) throw CdrError("PointCloud2: no field '" + std::string(kNames[a]) + "'");
  }
  std::vector<Eigen::Vector3f> out;
  // No points: nothing to walk (a height of 10^9 rows of width 0 would take
  // seconds). Else the decoder checked the data holds height x row_step
  // bytes, and point_step >= 4, so the points are at most a quarter of them.
  if (cloud.width == 0 || cloud.height == 0) return out;
  out.reserve(static_cast<std::size_t>(cloud.width) * cloud.height);
  for (std::uint32_t row = 0; row < cloud.height; ++row) {
    const std::byte* base = cloud.data.data() + static_cast<std::size_t>(row) * cloud.row_step;
    for (std::uint32_t col = 0; col < cloud.width; ++col) {
      const std::byte* p = base + static_cast<std::size_t>(col) * cloud.point_step;
      Eigen::Vector3f v;
      for (std::size_t a = 0; a < 3; ++a) {
        v[static_cast<Eigen::Index>(a)] =
            axes[a]->f64 ? static_cast<float>(load<double>(p + axes[a]->offset, cloud.is_bigendian))
                         : load<float>(p + axes[a]->offset, cloud.is_bigendian);
      }
      out.push_back(v);
    }
  }
  return out;
}

bool is_known_type(std::string_view type) {
  return type == "sensor_msgs/msg/LaserScan" || type == "sensor_msgs/msg/PointCloud2" ||
         type == "nav_msgs/msg/Odometry" || type == "tf2_msgs/msg/TFMessage" ||
         type == "sensor_msgs/msg/Imu";
}

}  // namespace incline::eval::ros
