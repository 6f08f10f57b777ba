// The procedural outdoor world: deterministic by seed, slopes within the
// maximum, every kind of object on a large world, the spec parsed strictly.

#include "incline/eval/outdoor_world.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "incline/eval/world.hpp"

namespace incline::eval {
namespace {

OutdoorWorldParams params(double size, std::uint64_t seed) {
  OutdoorWorldParams p;
  p.size_m = size;
  p.seed = seed;
  return p;
}

TEST(OutdoorWorld, SameSeedSameWorldOtherSeedAnother) {
  const OutdoorWorld a(params(200, 5));
  const OutdoorWorld b(params(200, 5));
  const OutdoorWorld c(params(200, 6));
  ASSERT_EQ(a.mesh().vertices.size(), b.mesh().vertices.size());
  ASSERT_EQ(a.mesh().triangles.size(), b.mesh().triangles.size());
  for (std::size_t i = 0; i < a.mesh().vertices.size(); ++i) {
    ASSERT_EQ(a.mesh().vertices[i], b.mesh().vertices[i]) << i;
  }
  double differ = 0.0;
  for (double x = -90; x <= 90; x += 10) {
    for (double y = -90; y <= 90; y += 10) differ += std::abs(a.ground_z(x, y) - c.ground_z(x, y));
  }
  EXPECT_GT(differ, 10.0);  // another seed, other hills
}

// No slope of the bare ground (hills, road and pad blends) is steeper than
// the maximum: measured between lattice points offset from the ones the
// generator scales on, on several seeds, with 10 % for the finer sampling.
TEST(OutdoorWorld, SlopesStayWithinTheMaximum) {
  for (const std::uint64_t seed : {1U, 2U, 3U, 11U}) {
    const OutdoorWorld w(params(300, seed));
    const double limit = std::tan(20.0 * std::numbers::pi / 180.0);
    double steepest = 0.0, lo = 1e9, hi = -1e9;
    for (double x = -149.5; x < 148; x += 1.0) {
      for (double y = -149.5; y < 148; y += 1.0) {
        const double h = w.ground_z(x, y);
        lo = std::min(lo, h);
        hi = std::max(hi, h);
        steepest = std::max(
            {steepest, std::abs(w.ground_z(x + 1.0, y) - h), std::abs(w.ground_z(x, y + 1.0) - h)});
      }
    }
    EXPECT_LE(steepest, 1.1 * limit) << seed;
    EXPECT_GT(steepest, 0.3 * limit) << seed;  // hilly, not flattened away
    EXPECT_GT(hi - lo, 2.0) << seed;
  }
}

// A kilometre-sized world holds every kind of thing the issue names.
TEST(OutdoorWorld, ALargeWorldHasEveryKindOfObject) {
  OutdoorWorldParams p = params(1000, 4);
  p.ground_step_m = 2.0;
  const OutdoorWorld w(p);
  const OutdoorWorld::Counts& c = w.counts();
  EXPECT_GT(c.buildings, 5);
  EXPECT_GT(c.two_level_buildings, 0);
  EXPECT_GT(c.roads, 4);
  EXPECT_GT(c.trees, 100);
  EXPECT_GT(c.poles, 50);
  EXPECT_GT(c.fences, 5);
  EXPECT_GT(c.walls, 5);
  EXPECT_GT(c.vehicles, 10);
  // Roads are level across: the ground 2.5 m either side of a centre line
  // is as high as on it.
  const std::vector<OutdoorWorld::RoadLine> roads = w.roads();
  ASSERT_EQ(roads.size(), static_cast<std::size_t>(c.roads));
  for (const OutdoorWorld::RoadLine& r : roads) {
    for (double s = -400; s <= 400; s += 37) {
      const double x = r.along_x ? s : r.at, y = r.along_x ? r.at : s;
      const double dx = r.along_x ? 0.0 : 2.5, dy = r.along_x ? 2.5 : 0.0;
      const bool crossing = std::any_of(roads.begin(), roads.end(), [&](const auto& o) {
        return o.along_x != r.along_x && std::abs(s - o.at) < 8.0;
      });
      if (crossing) continue;
      EXPECT_NEAR(w.ground_z(x - dx, y - dy), w.ground_z(x, y), 1e-9) << r.at << " " << s;
      EXPECT_NEAR(w.ground_z(x + dx, y + dy), w.ground_z(x, y), 1e-9) << r.at << " " << s;
    }
  }
  // The height field alone is 2 x 500^2 triangles; the objects add more.
  EXPECT_GT(w.mesh().triangles.size(), 2U * 500U * 500U);
  for (const Eigen::Vector3f& v : w.mesh().vertices) {
    ASSERT_TRUE(v.allFinite());
    ASSERT_LE(std::abs(v.x()), 500.5F);
    ASSERT_LE(std::abs(v.y()), 500.5F);
  }
}

// Every seed has at least one building, even a small hilly world.
TEST(OutdoorWorld, EverySeedHasABuilding) {
  for (std::uint64_t seed = 1; seed <= 20; ++seed) {
    EXPECT_GE(OutdoorWorld(params(120, seed)).counts().buildings, 1) << seed;
  }
}

TEST(OutdoorWorld, SpecParsesStrictly) {
  EXPECT_FALSE(parse_outdoor_spec("world.ply"));
  EXPECT_FALSE(parse_outdoor_spec("builtin"));
  const auto p = parse_outdoor_spec("outdoor:500:7");
  ASSERT_TRUE(p);
  EXPECT_DOUBLE_EQ(p->size_m, 500.0);
  EXPECT_EQ(p->seed, 7U);
  for (const char* bad :
       {"outdoor:", "outdoor:500", "outdoor:abc:1", "outdoor:500:", "outdoor:500:x",
        "outdoor:500:1x", "outdoor:10:1", "outdoor:9000:1", "outdoor:500:-1", "outdoor:nan:1"}) {
    try {
      (void)parse_outdoor_spec(bad);
      ADD_FAILURE() << bad << " was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
    }
  }
  EXPECT_THROW(OutdoorWorld(params(10, 1)), std::invalid_argument);
  OutdoorWorldParams zero_step = params(100, 1);
  zero_step.ground_step_m = 0.0;
  EXPECT_THROW((OutdoorWorld(zero_step)), std::invalid_argument);
}

// load_world takes the spec wherever a world is read.
TEST(OutdoorWorld, LoadWorldTakesTheSpec) {
  const TriangleMesh m = load_world("outdoor:100:2");
  const OutdoorWorld w(params(100, 2));
  EXPECT_EQ(m.triangles.size(), w.mesh().triangles.size());
  EXPECT_EQ(m.vertices.back(), w.mesh().vertices.back());
}

}  // namespace
}  // namespace incline::eval
