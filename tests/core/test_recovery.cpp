// The recovery's candidate lattice (core/recovery.hpp).

#include "incline/core/recovery.hpp"

#include <cmath>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

namespace incline {
namespace {

// Every candidate lies in the disc, keeps the centre's z, roll and pitch,
// and the lattice has the configured spacing and headings.
TEST(DiscCandidates, CoverTheDiscAtTheSpacing) {
  RecoveryParams p;
  p.step_m = 0.25;
  p.yaw_bins = 8;
  p.max_candidates = 100000;
  const Pose3 centre = Pose3::from_xyz_rpy(3.0, -2.0, 1.5, 0.05, -0.1, 0.7);
  Rng rng(7);
  const Lattice l = disc_candidates(centre, 2.0, p, rng);
  EXPECT_DOUBLE_EQ(l.step_m, 0.25);
  EXPECT_NEAR(l.yaw_step_rad, 2.0 * std::numbers::pi / 8.0, 1e-12);
  // About pi r^2 / s^2 points, 8 headings each.
  const double points = std::numbers::pi * 4.0 / (0.25 * 0.25);
  EXPECT_NEAR(static_cast<double>(l.poses.size()) / 8.0, points, 0.1 * points);
  std::set<long> headings;
  for (const Pose3& q : l.poses) {
    EXPECT_LE(std::hypot(q.x() - 3.0, q.y() + 2.0), 2.0 + 1e-9);
    EXPECT_DOUBLE_EQ(q.z(), 1.5);
    const Rpy r = q.rpy();
    EXPECT_NEAR(r.roll_rad, 0.05, 1e-9);
    EXPECT_NEAR(r.pitch_rad, -0.1, 1e-9);
    headings.insert(std::lround(wrap_angle(r.yaw_rad) * 1000.0));
  }
  EXPECT_EQ(headings.size(), 8U);
  // Some candidate is within half a diagonal step of any point of the disc.
  for (const auto& [x, y] : {std::pair{3.0, -2.0}, {4.5, -2.5}, {2.0, -0.5}}) {
    double nearest = 1e9;
    for (const Pose3& q : l.poses) nearest = std::min(nearest, std::hypot(q.x() - x, q.y() - y));
    EXPECT_LE(nearest, 0.25 * std::sqrt(0.5) + 1e-9) << x << ", " << y;
  }
}

// A disc too large for the budget gets a wider spacing, not more poses.
TEST(DiscCandidates, KeepToTheBudget) {
  RecoveryParams p;
  p.step_m = 0.25;
  p.yaw_bins = 16;
  p.max_candidates = 3200;
  Rng rng(1);
  const Lattice l = disc_candidates(Pose3{}, 10.0, p, rng);
  EXPECT_GT(l.step_m, 0.25);
  EXPECT_LE(l.poses.size(), 3200U * 11 / 10);
  EXPECT_GE(l.poses.size(), 3200U * 8 / 10);
}

// Same stream, same lattice; another stream shifts it.
TEST(DiscCandidates, SeededShift) {
  const RecoveryParams p;
  Rng a(3, 1), b(3, 1), c(3, 2);
  const Lattice la = disc_candidates(Pose3{}, 1.0, p, a);
  const Lattice lb = disc_candidates(Pose3{}, 1.0, p, b);
  const Lattice lc = disc_candidates(Pose3{}, 1.0, p, c);
  ASSERT_EQ(la.poses.size(), lb.poses.size());
  for (std::size_t i = 0; i < la.poses.size(); ++i) {
    EXPECT_EQ(la.poses[i].matrix(), lb.poses[i].matrix());
  }
  EXPECT_NE(la.poses.front().translation(), lc.poses.front().translation());
}

/// Ground on the disc of radius 3 m around (10, 0) inside a 40 x 20 m box.
class DiscGround final : public ElevationMap {
 public:
  GroundHeight ground_at(double x, double y) const override {
    if (x < -10 || x > 30 || y < -10 || y > 10) return {GroundStatus::kOffMap, 0.0F};
    return {
        std::hypot(x - 10.0, y) <= 3.0 ? GroundStatus::kTraversable : GroundStatus::kNotTraversable,
        0.0F};
  }
  std::optional<Extent> extent() const override { return Extent{-10, -10, 30, 10}; }
};

class NoExtent final : public ElevationMap {
 public:
  GroundHeight ground_at(double, double) const override {
    return {GroundStatus::kTraversable, 0.0F};
  }
};

// The global lattice: only traversable points, every heading, within the
// budget; a map without an extent or without ground is an error.
TEST(GlobalCandidates, OnTheTraversableGroundOnly) {
  const DiscGround ground;
  RecoveryParams p;
  p.global_step_m = 0.5;
  p.global_yaw_bins = 8;
  p.global_candidates = 100000;
  Rng rng(5);
  const Lattice l = global_candidates(ground, p, rng);
  EXPECT_DOUBLE_EQ(l.step_m, 0.5);
  const double points = std::numbers::pi * 9.0 / 0.25;
  EXPECT_NEAR(static_cast<double>(l.poses.size()) / 8.0, points, 0.1 * points);
  std::set<long> headings;
  for (const Pose3& q : l.poses) {
    EXPECT_LE(std::hypot(q.x() - 10.0, q.y()), 3.0);
    headings.insert(std::lround(q.yaw() * 1000.0));
  }
  EXPECT_EQ(headings.size(), 8U);
  p.global_candidates = 800;
  Rng rng2(5);
  const Lattice small = global_candidates(ground, p, rng2);
  EXPECT_GT(small.step_m, 0.5);
  EXPECT_LE(small.poses.size(), 800U * 13 / 10);
  EXPECT_GT(small.poses.size(), 0U);
  Rng rng3(5);
  EXPECT_THROW((void)global_candidates(NoExtent{}, p, rng3), std::invalid_argument);
}

}  // namespace
}  // namespace incline
