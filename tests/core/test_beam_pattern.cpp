#include <cmath>
#include <numbers>
#include <stdexcept>

#include <gtest/gtest.h>

#include "incline/core/beam_pattern.hpp"

namespace incline {
namespace {

TEST(BeamPattern, Vlp16HasSixteenRingsOverThirtyDegrees) {
  const BeamPattern p = beam_pattern("vlp16");
  ASSERT_EQ(p.directions.size(), 28800U);
  EXPECT_EQ(p.rings, 16);
  double min_el = 10.0;
  double max_el = -10.0;
  for (const auto& d : p.directions) {
    EXPECT_NEAR(d.norm(), 1.0F, 1e-6F);
    const double el = std::asin(static_cast<double>(d.z()));
    min_el = std::min(min_el, el);
    max_el = std::max(max_el, el);
  }
  EXPECT_NEAR(min_el, -15.0 * std::numbers::pi / 180.0, 1e-6);
  EXPECT_NEAR(max_el, 15.0 * std::numbers::pi / 180.0, 1e-6);
  // Ring-major: the first 1800 beams are the lowest ring, 0.2 deg apart.
  EXPECT_FLOAT_EQ(p.directions[0].z(), p.directions[1799].z());
  const double step = std::atan2(p.directions[1].y(), p.directions[1].x()) -
                      std::atan2(p.directions[0].y(), p.directions[0].x());
  EXPECT_NEAR(step, 0.2 * std::numbers::pi / 180.0, 2e-4);
}

TEST(BeamPattern, Os1AndHokuyoSizes) {
  EXPECT_EQ(beam_pattern("os1-64").directions.size(), 64U * 1024U);
  EXPECT_EQ(beam_pattern("os1-128").directions.size(), 128U * 1024U);
  EXPECT_EQ(beam_pattern("os1-128").max_range_m, 200.0F);
  const BeamPattern h = beam_pattern("hokuyo-ut");
  ASSERT_EQ(h.directions.size(), 1081U);
  EXPECT_EQ(h.rings, 1);
  for (const auto& d : h.directions) EXPECT_EQ(d.z(), 0.0F);
  // 270 degrees, end beams symmetric about x.
  EXPECT_NEAR(std::atan2(h.directions.front().y(), h.directions.front().x()),
              -135.0 * std::numbers::pi / 180.0, 1e-6);
  EXPECT_NEAR(std::atan2(h.directions.back().y(), h.directions.back().x()),
              135.0 * std::numbers::pi / 180.0, 1e-6);
}

// The paper's outdoor lidar: 32 rings from 55 deg down to 15 deg up, 150 m.
TEST(BeamPattern, Helios32ReachesFiftyFiveDegreesDown) {
  const BeamPattern p = beam_pattern("helios-32");
  ASSERT_EQ(p.directions.size(), 32U * 1800U);
  EXPECT_EQ(p.rings, 32);
  EXPECT_EQ(p.max_range_m, 150.0F);
  EXPECT_NEAR(std::asin(static_cast<double>(p.directions.front().z())),
              -55.0 * std::numbers::pi / 180.0, 1e-6);
  EXPECT_NEAR(std::asin(static_cast<double>(p.directions.back().z())),
              15.0 * std::numbers::pi / 180.0, 1e-6);
}

TEST(BeamPattern, UnknownSensorNamesTheKnownOnes) {
  try {
    (void)beam_pattern("velodyne-hdl");
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find("velodyne-hdl"), std::string::npos);
    EXPECT_NE(msg.find("vlp16"), std::string::npos);
  }
}

}  // namespace
}  // namespace incline
