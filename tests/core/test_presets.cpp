#include "incline/core/presets.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "incline/core/beam_model.hpp"
#include "incline/core/beam_pattern.hpp"

namespace incline {
namespace {

TEST(Presets, DefaultComesFirstAndEveryPresetValidates) {
  ASSERT_FALSE(presets().empty());
  EXPECT_EQ(presets().front().name, "default");
  for (const Preset& p : presets()) {
    LocalizerParams lp = p.params;
    lp.sources = {p.source("scan", SourceParams::Type::kLaser),
                  p.source("cloud", SourceParams::Type::kPointCloud)};
    EXPECT_NO_THROW(lp.validate()) << p.name;
    EXPECT_FALSE(p.summary.empty()) << p.name;
    EXPECT_EQ(&preset(p.name), &p);
  }
}

TEST(Presets, SourceTakesTheTemplateOfItsType) {
  const Preset& paper = preset("paper");
  const SourceParams cloud = paper.source("velodyne", SourceParams::Type::kPointCloud);
  EXPECT_EQ(cloud.name, "velodyne");
  EXPECT_EQ(cloud.type, SourceParams::Type::kPointCloud);
  EXPECT_EQ(cloud.point_step, paper.cloud.point_step);
  const SourceParams laser = paper.source("front", SourceParams::Type::kLaser);
  EXPECT_EQ(laser.type, SourceParams::Type::kLaser);
  EXPECT_EQ(laser.point_step, paper.laser.point_step);
  EXPECT_NE(paper.laser.max_perception_distance, paper.cloud.max_perception_distance);
}

// The default preset's cloud source thins a VLP-16 scan to its cap, evenly
// over all 16 rings (the first reading from the lowest ring, the last from
// the highest); a laser is never capped, nor is the paper's cloud.
TEST(Presets, TheDefaultCloudIsThinnedOverEveryRing) {
  const Preset& d = preset("default");
  const BeamPattern vlp = beam_pattern("vlp16");
  PointCloud cloud;
  for (const Eigen::Vector3f& dir : vlp.directions) cloud.points.push_back(5.0F * dir);
  const SourceParams source = d.source("lidar", SourceParams::Type::kPointCloud);
  ASSERT_GT(source.max_readings, 0);
  ASSERT_LT(static_cast<std::size_t>(source.max_readings), vlp.directions.size());
  float max_range = 0.0F;
  const Readings r = select_readings(cloud, source, max_range);
  ASSERT_EQ(r.directions.size(), static_cast<std::size_t>(source.max_readings));
  EXPECT_FLOAT_EQ(r.directions.front().z(), vlp.directions.front().z());
  EXPECT_FLOAT_EQ(r.directions.back().z(), vlp.directions.back().z());
  EXPECT_EQ(d.laser.max_readings, 0);
  EXPECT_EQ(preset("paper").cloud.max_readings, 0);
}

// The outdoor preset is the default but for the cloud's cast range, weight
// and voxel selection: a reading at 60 m is scored there and dropped by the
// default.
TEST(Presets, OutdoorCastsTheCloudFartherAndChangesNothingElse) {
  const Preset& d = preset("default");
  const Preset& o = preset("outdoor");
  EXPECT_DOUBLE_EQ(o.cloud.max_perception_distance, 100.0);
  EXPECT_LT(d.cloud.max_perception_distance, 60.0);
  EXPECT_EQ(o.cloud.max_readings, d.cloud.max_readings);
  EXPECT_DOUBLE_EQ(o.cloud.voxel_size_m, 2.0);
  EXPECT_DOUBLE_EQ(d.cloud.voxel_size_m, 0.0);
  EXPECT_DOUBLE_EQ(o.laser.voxel_size_m, 0.0);
  EXPECT_DOUBLE_EQ(o.cloud.effective_readings, 2.0 * d.cloud.effective_readings);
  EXPECT_DOUBLE_EQ(o.laser.max_perception_distance, d.laser.max_perception_distance);
  EXPECT_EQ(o.params.backend, d.params.backend);
  PointCloud cloud;
  cloud.points = {{60.0F, 0.0F, 0.0F}, {5.0F, 0.0F, 0.0F}};
  float max_range = 0.0F;
  const Readings far =
      select_readings(cloud, o.source("lidar", SourceParams::Type::kPointCloud), max_range);
  EXPECT_FLOAT_EQ(max_range, 100.0F);
  ASSERT_EQ(far.ranges_m.size(), 2U);
  EXPECT_FLOAT_EQ(far.ranges_m[0], 60.0F);
  const Readings near =
      select_readings(cloud, d.source("lidar", SourceParams::Type::kPointCloud), max_range);
  ASSERT_EQ(near.ranges_m.size(), 2U);
  EXPECT_TRUE(std::isinf(near.ranges_m[0]));  // beyond the cut: "no return"
}

// Upstream uses the odometry as it reads; the default calibrates its scale
// and its heading.
TEST(Presets, ThePaperUsesTheOdometryAsItReads) {
  EXPECT_EQ(preset("paper").params.odom_calibration.memory_m, 0.0);
  EXPECT_EQ(preset("paper").params.odom_heading_calibration.memory_m, 0.0);
  EXPECT_GT(preset("default").params.odom_calibration.memory_m, 0.0);
  EXPECT_GT(preset("default").params.odom_heading_calibration.memory_m, 0.0);
}

TEST(Presets, AnUnknownNameIsAnErrorListingTheKnownOnes) {
  try {
    (void)preset("fastest");
    FAIL();
  } catch (const std::invalid_argument& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("'fastest'"), std::string::npos) << m;
    EXPECT_NE(m.find("default"), std::string::npos) << m;
    EXPECT_NE(m.find("paper"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace incline
