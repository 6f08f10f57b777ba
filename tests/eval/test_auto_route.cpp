// Routes made for a world (--route auto:LENGTH): their length, their
// determinism, that they keep to ground the robot fits on, and that they
// go indoors where the world has an indoor.

#include <cmath>
#include <stdexcept>

#include <gtest/gtest.h>

#include "incline/eval/auto_route.hpp"
#include "incline/eval/outdoor_world.hpp"
#include "incline/eval/world.hpp"
#include "incline/mapping/elevation_builder.hpp"

namespace incline::eval {
namespace {

double polyline_length(const std::vector<Eigen::Vector2d>& p) {
  double d = 0.0;
  for (std::size_t i = 1; i < p.size(); ++i) d += (p[i] - p[i - 1]).norm();
  return d;
}

TEST(AutoRoute, ParsesItsNameAndRejectsBadLengths) {
  EXPECT_EQ(parse_auto_route("auto:500"), 500.0);
  EXPECT_EQ(parse_auto_route("auto:12.5"), 12.5);
  EXPECT_FALSE(parse_auto_route("route.csv").has_value());
  EXPECT_FALSE(parse_auto_route("builtin").has_value());
  for (const char* bad :
       {"auto:", "auto:-3", "auto:0", "auto:abc", "auto:5m", "auto:1e9", "auto:nan"}) {
    EXPECT_THROW((void)parse_auto_route(bad), std::invalid_argument) << bad;
  }
}

TEST(AutoRoute, KeepsToGroundWithRoomAndHasItsLength) {
  const TriangleMesh world = make_builtin_world();
  AutoRouteParams p;
  p.length_m = 120.0;
  p.seed = 5;
  const AutoRoute a = make_auto_route(world, p);
  EXPECT_NEAR(a.length_m, 120.0, 1e-9);
  EXPECT_NEAR(polyline_length(a.points), 120.0, 1e-6);
  EXPECT_GE(a.legs, 2);
  // Every point of it, every 5 cm, is traversable on a map built from the
  // world at another resolution, and so are points 0.3 m to either side.
  const mapping::Map map =
      mapping::build_map_from_mesh(world, 0.1, a.points[0].x(), a.points[0].y());
  for (std::size_t i = 1; i < a.points.size(); ++i) {
    const Eigen::Vector2d u = a.points[i] - a.points[i - 1];
    const Eigen::Vector2d side = Eigen::Vector2d(-u.y(), u.x()).normalized() * 0.3;
    const int n = static_cast<int>(std::ceil(u.norm() / 0.05));
    for (int s = 0; s <= n; ++s) {
      const Eigen::Vector2d q = a.points[i - 1] + (static_cast<double>(s) / n) * u;
      for (const Eigen::Vector2d& r : {q, Eigen::Vector2d(q + side), Eigen::Vector2d(q - side)}) {
        ASSERT_EQ(map.grid.ground_at(r.x(), r.y()).status, GroundStatus::kTraversable)
            << "segment " << i << " at (" << r.x() << ", " << r.y() << ")";
      }
    }
  }
  // The same seed, the same route; another seed, another.
  EXPECT_EQ(make_auto_route(world, p).points, a.points);
  p.seed = 6;
  EXPECT_NE(make_auto_route(world, p).points, a.points);
}

TEST(AutoRoute, GoesIndoorsWhereTheWorldHasBuildings) {
  const OutdoorWorld outdoor(*parse_outdoor_spec("outdoor:120:3"));
  AutoRouteParams p;
  p.length_m = 400.0;
  p.seed = 2;
  const AutoRoute a = make_auto_route(outdoor.mesh(), p);
  EXPECT_NEAR(a.length_m, 400.0, 1e-9);
  EXPECT_GT(a.covered_m, 10.0);                // inside a building, under its roof
  EXPECT_LT(a.covered_m, a.length_m - 100.0);  // and outside
}

TEST(AutoRoute, AWorldWithoutRoomIsAnError) {
  TriangleMesh tiny;  // a 0.6 m square of floor: no room for the robot
  tiny.add_quad({0.0F, 0.0F, 0.0F}, {0.6F, 0.0F, 0.0F}, {0.6F, 0.6F, 0.0F}, {0.0F, 0.6F, 0.0F});
  AutoRouteParams p;
  try {
    (void)make_auto_route(tiny, p);
    ADD_FAILURE() << "expected an error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("room"), std::string::npos) << e.what();
  }
  p.length_m = -1.0;
  EXPECT_THROW((void)make_auto_route(tiny, p), std::invalid_argument);
}

}  // namespace
}  // namespace incline::eval
