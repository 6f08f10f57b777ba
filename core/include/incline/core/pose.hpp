#pragma once
/// \file
/// A rigid 6-DoF pose: what a particle is, what odometry reports, and where a
/// sensor sits on the robot.

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace incline {

/// Roll, pitch and yaw (rad) in the ROS convention: R = Rz(yaw) Ry(pitch) Rx(roll).
struct Rpy {
  double roll_rad{0.0};
  double pitch_rad{0.0};
  double yaw_rad{0.0};
};

/// A rigid transform `a -> b` (read "pose of b in a"): a translation and a unit
/// quaternion, in double precision. `a * b` composes, `a.inverse()` inverts.
class Pose3 {
 public:
  Pose3() = default;
  Pose3(const Eigen::Vector3d& translation, const Eigen::Quaterniond& rotation)
      : t_(translation), q_(rotation.normalized()) {}

  /// From position and roll/pitch/yaw.
  static Pose3 from_xyz_rpy(double x, double y, double z, double roll, double pitch, double yaw);
  /// From a 4x4 homogeneous matrix (its rotation block is re-orthonormalised).
  static Pose3 from_matrix(const Eigen::Matrix4d& m);

  [[nodiscard]] const Eigen::Vector3d& translation() const { return t_; }
  [[nodiscard]] const Eigen::Quaterniond& rotation() const { return q_; }
  [[nodiscard]] double x() const { return t_.x(); }
  [[nodiscard]] double y() const { return t_.y(); }
  [[nodiscard]] double z() const { return t_.z(); }
  void set_translation(const Eigen::Vector3d& t) { t_ = t; }
  void set_z(double z) { t_.z() = z; }

  /// Roll, pitch, yaw of the rotation; yaw and roll in (-pi, pi], pitch in
  /// [-pi/2, pi/2].
  [[nodiscard]] Rpy rpy() const;
  [[nodiscard]] double yaw() const { return rpy().yaw_rad; }
  /// Keeps position and yaw, replaces roll and pitch.
  [[nodiscard]] Pose3 with_roll_pitch(double roll_rad, double pitch_rad) const;

  /// Composition: (a * b) maps b's frame into a's parent frame.
  Pose3 operator*(const Pose3& other) const { return {t_ + q_ * other.t_, q_ * other.q_}; }
  /// Applies the transform to a point.
  Eigen::Vector3d operator*(const Eigen::Vector3d& p) const { return t_ + q_ * p; }
  [[nodiscard]] Pose3 inverse() const {
    const Eigen::Quaterniond qi = q_.conjugate();
    return {-(qi * t_), qi};
  }
  /// Linear interpolation of the translation and slerp of the rotation;
  /// s = 0 gives *this, s = 1 gives `to`.
  [[nodiscard]] Pose3 interpolate(const Pose3& to, double s) const;

  [[nodiscard]] Eigen::Isometry3d isometry() const;
  [[nodiscard]] Eigen::Matrix4d matrix() const { return isometry().matrix(); }
  /// True when every component is finite.
  [[nodiscard]] bool all_finite() const { return t_.allFinite() && q_.coeffs().allFinite(); }

 private:
  Eigen::Vector3d t_{Eigen::Vector3d::Zero()};
  Eigen::Quaterniond q_{Eigen::Quaterniond::Identity()};
};

/// `angle` wrapped to (-pi, pi].
double wrap_angle(double angle_rad);

}  // namespace incline
