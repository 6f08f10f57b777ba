#include "incline/core/presets.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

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

// The default cloud cap keeps a whole VLP-16 scan (what the defaults were
// measured with) and thins an OS1-64's; a laser is never capped.
TEST(Presets, TheDefaultCloudCapCastsAVlp16Whole) {
  const Preset& d = preset("default");
  EXPECT_GE(d.cloud.max_readings, static_cast<int>(beam_pattern("vlp16").directions.size()));
  EXPECT_LT(d.cloud.max_readings, static_cast<int>(beam_pattern("os1-64").directions.size()));
  EXPECT_EQ(d.laser.max_readings, 0);
  EXPECT_EQ(preset("paper").cloud.max_readings, 0);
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
