#include "incline/core/pose.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace incline {

double wrap_angle(double angle_rad) {
  double a = std::remainder(angle_rad, 2.0 * std::numbers::pi);  // [-pi, pi]
  if (a <= -std::numbers::pi) a += 2.0 * std::numbers::pi;
  return a;
}

Pose3 Pose3::from_xyz_rpy(double x, double y, double z, double roll, double pitch, double yaw) {
  const Eigen::Quaterniond q = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  return {Eigen::Vector3d(x, y, z), q};
}

Pose3 Pose3::from_matrix(const Eigen::Matrix4d& m) {
  const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
  return {m.topRightCorner<3, 1>(), Eigen::Quaterniond(r)};
}

Rpy Pose3::rpy() const {
  const Eigen::Matrix3d r = q_.toRotationMatrix();
  Rpy out;
  // R = Rz(y) Ry(p) Rx(r): r20 = -sin(p).
  const double s = std::clamp(-r(2, 0), -1.0, 1.0);
  out.pitch_rad = std::asin(s);
  if (std::abs(s) < 1.0 - 1e-12) {
    out.roll_rad = std::atan2(r(2, 1), r(2, 2));
    out.yaw_rad = std::atan2(r(1, 0), r(0, 0));
  } else {  // gimbal lock: put everything in yaw
    out.roll_rad = 0.0;
    out.yaw_rad = std::atan2(-r(0, 1), r(1, 1));
  }
  out.roll_rad = wrap_angle(out.roll_rad);
  out.yaw_rad = wrap_angle(out.yaw_rad);
  return out;
}

Pose3 Pose3::with_roll_pitch(double roll_rad, double pitch_rad) const {
  return from_xyz_rpy(t_.x(), t_.y(), t_.z(), roll_rad, pitch_rad, yaw());
}

Pose3 Pose3::interpolate(const Pose3& to, double s) const {
  return {t_ + s * (to.t_ - t_), q_.slerp(s, to.q_)};
}

Eigen::Isometry3d Pose3::isometry() const {
  Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
  iso.linear() = q_.toRotationMatrix();
  iso.translation() = t_;
  return iso;
}

}  // namespace incline
