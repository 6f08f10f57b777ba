#include "incline/core/presets.hpp"

#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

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
