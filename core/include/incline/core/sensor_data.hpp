#pragma once
/// \file
/// What the localizer is fed: odometry, inclination, 2D scans and 3D point
/// sets, each stamped with the time it was measured (seconds, any epoch, the
/// same for all inputs).

#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "incline/core/pose.hpp"

namespace incline {

/// The robot's odometry: the pose of base_footprint in the odom frame.
struct Odometry {
  double stamp_s{0.0};
  Pose3 odom_to_base;
};

/// Roll and pitch of base_footprint against gravity (an IMU or the robot's
/// TF), used instead of the elevation slope when given.
struct Inclination {
  double stamp_s{0.0};
  double roll_rad{0.0};
  double pitch_rad{0.0};
};

/// A planar scan (sensor_msgs/LaserScan): beam i points at
/// `angle_min_rad + i * angle_increment_rad` in the sensor's xy plane.
/// A range that is +inf, or above `range_max_m`, means "no return";
/// NaN, and ranges below `range_min_m`, are skipped.
struct Scan2D {
  double stamp_s{0.0};
  std::string sensor;  ///< the source name in the configuration
  double angle_min_rad{0.0};
  double angle_increment_rad{0.0};
  float range_min_m{0.0F};
  float range_max_m{30.0F};
  std::vector<float> ranges_m;
};

/// Points measured by a 3D lidar or depth camera, in its own frame (the
/// sensor's origin is where every beam starts). A point farther than the
/// source's `max_perception_distance` means "no return within max range";
/// points with a NaN coordinate, at the origin, or closer than
/// `min_perception_distance` are skipped.
struct PointCloud {
  double stamp_s{0.0};
  std::string sensor;
  std::vector<Eigen::Vector3f> points;
};

/// Readings as the correction consumes them: a unit direction in the sensor
/// frame and a measured range (+inf for "no return").
struct Readings {
  std::vector<Eigen::Vector3f> directions;
  std::vector<float> ranges_m;
};

}  // namespace incline
