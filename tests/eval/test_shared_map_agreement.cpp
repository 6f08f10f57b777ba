// Agreement of the backends on the paper's maps and a real map, at the
// issue's bar (>= 99.99 % same hit/miss and same voxel, every disagreement
// in a named category). Skips when ../shared/data is absent.

#include <filesystem>
#include <string>
#include <tuple>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "incline/eval/workload.hpp"
#include "incline/mapping/octree_io.hpp"
#include "incline/raycast/agreement.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::raycast {

using eval::make_rays;
using eval::PoseSamplingParams;
using eval::sample_sensor_poses;
namespace {

namespace fs = std::filesystem;

#ifdef INCLINE_HAVE_EMBREE

using Case = std::tuple<std::string, std::string, float>;  // map, sensor, max range

class SharedMapAgreement : public ::testing::TestWithParam<Case> {};

TEST_P(SharedMapAgreement, MeetsTheBar) {
  const auto& [map, sensor, max_range] = GetParam();
  const fs::path path = fs::path(INCLINE_SHARED_DATA_DIR) / map;
  if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  const auto tree = mapping::load_octree(path);
  const VoxelGrid grid(*tree);
  const BeamPattern pattern = beam_pattern(sensor);
  PoseSamplingParams sampling;
  // About 300,000 rays per case: 99.99 % allows 30 disagreements.
  sampling.count = std::max<std::size_t>(10, 300000 / pattern.directions.size());
  sampling.seed = 11;
  const auto rays = make_rays(sample_sensor_poses(grid, sampling), pattern, max_range);
  std::vector<RayResult> a(rays.size());
  std::vector<RayResult> b(rays.size());
  make_caster("octomap", *tree)->cast(rays, a);
  make_caster("embree", *tree)->cast(rays, b);
  const AgreementReport rep = compare_results(rays, a, b, tree->getResolution());
  EXPECT_GE(rep.same_hit_miss, 0.9999);
  EXPECT_GE(rep.same_voxel, 0.9999);
  EXPECT_EQ(rep.categories.count("other"), 0U);
  EXPECT_GT(rep.both_hit, rays.size() / 10);
  // Where both hit the same voxel they measure the same entry distance.
  EXPECT_LT(rep.range_diff_max_m, 1e-4);
}

std::string case_name(const ::testing::TestParamInfo<Case>& info) {
  std::string name = fs::path(std::get<0>(info.param)).stem().string() + "_" +
                     std::get<1>(info.param) + "_" +
                     std::to_string(static_cast<int>(std::get<2>(info.param))) + "m";
  for (char& c : name) {
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  }
  return name;
}

INSTANTIATE_TEST_SUITE_P(
    PaperAndRealMaps, SharedMapAgreement,
    ::testing::Combine(::testing::Values("maps/home.yaml", "maps/uneven_floor.yaml",
                                         "maps/house_uneven.yaml", "real/catec.bt"),
                       ::testing::Values("vlp16", "hokuyo-ut"), ::testing::Values(10.0F, 30.0F)),
    case_name);

#endif

TEST(SharedMaps, SimpleUnevenHouseOctomapIsAbsentAndSaysSo) {
  const fs::path path = fs::path(INCLINE_SHARED_DATA_DIR) / "maps/simple_uneven_house.yaml";
  if (!fs::exists(path)) GTEST_SKIP() << "shared data absent: " << path;
  try {
    (void)mapping::load_octree(path);
    FAIL() << "expected an error";
  } catch (const mapping::MapError& e) {
    EXPECT_NE(std::string(e.what()).find("simple_uneven_house_octo.ot"), std::string::npos);
  }
}

}  // namespace
}  // namespace incline::raycast
