// Fuzz target: a whole bag file (bench/eval/include/incline/eval/rosbag.hpp)
// — MCAP or SQLite3 by its magic — opened, every message read and, for the
// types a replay uses, decoded. Every input must read or throw BagError /
// CdrError: no crash, no hang, no allocation beyond what the bytes justify.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "incline/eval/cdr.hpp"
#include "incline/eval/rosbag.hpp"
#include "scratch_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace ros = incline::eval::ros;
  const std::filesystem::path file = incline::fuzz::scratch_file(data, size, "bag");
  try {
    const ros::Bag bag = ros::Bag::open(file);
    bag.read([&](const ros::BagMessage& m) {
      const std::string& type = bag.topics()[m.topic].type;
      try {
        if (type == "sensor_msgs/msg/LaserScan") (void)ros::decode_laser_scan(m.data);
        if (type == "sensor_msgs/msg/PointCloud2") {
          (void)ros::cloud_points(ros::decode_point_cloud2(m.data));
        }
        if (type == "nav_msgs/msg/Odometry") (void)ros::decode_odometry(m.data);
        if (type == "tf2_msgs/msg/TFMessage") (void)ros::decode_tf_message(m.data);
        if (type == "sensor_msgs/msg/Imu") (void)ros::decode_imu(m.data);
      } catch (const ros::CdrError&) {
      }
    });
  } catch (const ros::BagError&) {
    // The expected answer to a bad bag.
  }
  return 0;
}
