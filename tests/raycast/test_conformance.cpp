// The ray-cast contract, checked on every backend: one typed suite, maps
// built in code with answers worked out by hand.

#include <cmath>
#include <limits>
#include <memory>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>
#include <Eigen/Geometry>

#include "incline/raycast/octree_ray_caster.hpp"
#include "test_maps.hpp"

namespace incline::raycast {
namespace {

using incline::testing::empty_tree;
using incline::testing::tree_with;
using raycast::add_box;

struct EmbreeBackend {
  static constexpr const char* kName = "embree";
  static CasterParams params() { return {}; }
};
struct EmbreeMergedQuadsBackend {
  static constexpr const char* kName = "embree";
  static CasterParams params() {
    CasterParams p;
    p.geometry = CasterParams::Geometry::kMergedQuads;
    return p;
  }
};
struct EmbreeLeafBoxesBackend {
  static constexpr const char* kName = "embree";
  static CasterParams params() {
    CasterParams p;
    p.geometry = CasterParams::Geometry::kLeafBoxes;
    return p;
  }
};
struct OctomapBackend {
  static constexpr const char* kName = "octomap";
  static CasterParams params() { return {}; }
};

template <class Backend>
class CasterConformance : public ::testing::Test {
 protected:
  std::unique_ptr<OctreeRayCaster> make(const octomap::OcTree& tree) {
    return make_caster(Backend::kName, tree, Backend::params());
  }
  std::unique_ptr<OctreeRayCaster> make(const octomap::OcTree& tree, int threads) {
    CasterParams params = Backend::params();
    params.threads = threads;
    return make_caster(Backend::kName, tree, params);
  }

  static RayResult cast_one(const OctreeRayCaster& caster, const Ray& ray) {
    std::vector<RayResult> out(1);
    caster.cast(std::span<const Ray>(&ray, 1), out);
    return out[0];
  }

  /// A wall: x in [2.0, 2.2), y and z in [-1, 1).
  static std::unique_ptr<octomap::OcTree> wall() {
    return tree_with([](octomap::OcTree& t) { add_box(t, {2.0, -1.0, -1.0}, {2.2, 1.0, 1.0}); });
  }
};

#ifdef INCLINE_HAVE_EMBREE
using Backends = ::testing::Types<EmbreeBackend, EmbreeMergedQuadsBackend, EmbreeLeafBoxesBackend,
                                  OctomapBackend>;
#else
using Backends = ::testing::Types<OctomapBackend>;
#endif
TYPED_TEST_SUITE(CasterConformance, Backends);

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

TYPED_TEST(CasterConformance, WallAtKnownDistanceGivesExactRangeAndVoxel) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  EXPECT_EQ(caster->name(), TypeParam::kName);
  const RayResult r = this->cast_one(*caster, Ray{{0.05F, 0.05F, 0.05F}, {1, 0, 0}, 10.0F});
  ASSERT_EQ(r.status, RayStatus::kHit);
  EXPECT_NEAR(r.range_m, 1.95F, 1e-5F);  // to the wall's face, not its voxel centre
  EXPECT_NEAR(r.voxel_centre.x(), 2.05F, 1e-5F);
  EXPECT_NEAR(r.voxel_centre.y(), 0.05F, 1e-5F);
  EXPECT_NEAR(r.voxel_centre.z(), 0.05F, 1e-5F);
  EXPECT_NEAR(r.incidence_cos, 1.0F, 1e-6F);  // head-on
  // Seen from the other side, at an angle: enters the face x = 2.2.
  const RayResult back =
      this->cast_one(*caster, Ray{{4.0F, 0.0F, 0.0F}, Eigen::Vector3f(-1.0F, 0.5F, 0.0F), 10.0F});
  ASSERT_EQ(back.status, RayStatus::kHit);
  EXPECT_NEAR(back.range_m, 1.8F * std::sqrt(1.25F), 1e-4F);
  EXPECT_NEAR(back.voxel_centre.x(), 2.15F, 1e-5F);
  EXPECT_NEAR(back.incidence_cos, 1.0F / std::sqrt(1.25F), 1e-5F);  // the face's normal is x
}

TYPED_TEST(CasterConformance, DirectionNeedNotBeUnit) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  const RayResult r = this->cast_one(*caster, Ray{{0.05F, 0.05F, 0.05F}, {7, 0, 0}, 10.0F});
  ASSERT_EQ(r.status, RayStatus::kHit);
  EXPECT_NEAR(r.range_m, 1.95F, 1e-5F);
}

TYPED_TEST(CasterConformance, FloorSeenByInclinedSensor) {
  // Floor: z in [-0.2, 0) over 20 x 20 m.
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-10.0, -10.0, -0.2}, {10.0, 10.0, 0.0});
  });
  const auto caster = this->make(*tree);
  const float pitch = 30.0F * static_cast<float>(M_PI) / 180.0F;
  const Ray ray{{0.05F, 0.05F, 1.0F}, {std::cos(pitch), 0.0F, -std::sin(pitch)}, 30.0F};
  const RayResult r = this->cast_one(*caster, ray);
  ASSERT_EQ(r.status, RayStatus::kHit);
  EXPECT_NEAR(r.range_m, 2.0F, 1e-5F);  // 1 m / sin(30 deg)
  EXPECT_NEAR(r.voxel_centre.z(), -0.05F, 1e-5F);
  EXPECT_NEAR(r.voxel_centre.x(), 1.75F, 1e-5F);  // 0.05 + 2 cos(30 deg) = 1.782
  EXPECT_NEAR(r.incidence_cos, 0.5F, 1e-5F);      // cos(60 deg) to the floor's normal
}

TYPED_TEST(CasterConformance, RayParallelToFacesHitsOnlyWhatIsAhead) {
  // A floor and a wall; the ray runs half a voxel above the floor's top face
  // and parallel to the wall's side face.
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-5.0, -5.0, -0.2}, {5.0, 5.0, 0.0});
    add_box(t, {3.0, -1.0, 0.0}, {3.2, 1.0, 2.0});
  });
  const auto caster = this->make(*tree);
  const RayResult ahead = this->cast_one(*caster, Ray{{0.0F, 0.05F, 0.05F}, {1, 0, 0}, 10.0F});
  ASSERT_EQ(ahead.status, RayStatus::kHit);
  EXPECT_NEAR(ahead.range_m, 3.0F, 1e-5F);
  // Parallel to the wall's y = 1 face, 0.05 m outside it: passes by.
  const RayResult by = this->cast_one(*caster, Ray{{0.0F, 1.05F, 0.55F}, {1, 0, 0}, 10.0F});
  EXPECT_EQ(by.status, RayStatus::kNoHit);
  EXPECT_EQ(by.range_m, 10.0F);
}

TYPED_TEST(CasterConformance, RayThroughAnEdgeEntersTheCornerVoxel) {
  // A block whose vertical edge is at x = y = 1; the ray meets that edge
  // exactly and continues into the block.
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {1.0, 1.0, -0.5}, {2.0, 2.0, 0.5});
  });
  const auto caster = this->make(*tree);
  const RayResult r =
      this->cast_one(*caster, Ray{{0.5F, 0.5F, 0.05F}, Eigen::Vector3f(1, 1, 0), 10.0F});
  ASSERT_EQ(r.status, RayStatus::kHit);
  EXPECT_NEAR(r.range_m, 0.5F * std::sqrt(2.0F), 1e-4F);
  EXPECT_NEAR(r.voxel_centre.x(), 1.05F, 1e-5F);
  EXPECT_NEAR(r.voxel_centre.y(), 1.05F, 1e-5F);
}

TYPED_TEST(CasterConformance, RayThroughACornerEntersTheCornerVoxel) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {1.0, 1.0, 1.0}, {2.0, 2.0, 2.0});
  });
  const auto caster = this->make(*tree);
  const RayResult r =
      this->cast_one(*caster, Ray{{0.5F, 0.5F, 0.5F}, Eigen::Vector3f(1, 1, 1), 10.0F});
  ASSERT_EQ(r.status, RayStatus::kHit);
  EXPECT_NEAR(r.range_m, 0.5F * std::sqrt(3.0F), 1e-4F);
  EXPECT_NEAR(r.voxel_centre.x(), 1.05F, 1e-5F);
  EXPECT_NEAR(r.voxel_centre.y(), 1.05F, 1e-5F);
  EXPECT_NEAR(r.voxel_centre.z(), 1.05F, 1e-5F);
  EXPECT_NEAR(r.incidence_cos, 1.0F / std::sqrt(3.0F), 1e-5F);  // any of the three faces
}

TYPED_TEST(CasterConformance, OriginInsideOccupiedVoxel) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  // Inside the wall, looking out of it in every direction.
  for (const Eigen::Vector3f& dir :
       {Eigen::Vector3f(1, 0, 0), Eigen::Vector3f(-1, 0, 0), Eigen::Vector3f(0, 0, 1)}) {
    const RayResult r = this->cast_one(*caster, Ray{{2.12F, 0.33F, 0.47F}, dir, 10.0F});
    ASSERT_EQ(r.status, RayStatus::kOriginOccupied);
    EXPECT_EQ(r.range_m, 0.0F);
    EXPECT_NEAR(r.voxel_centre.x(), 2.15F, 1e-5F);
    EXPECT_NEAR(r.voxel_centre.y(), 0.35F, 1e-5F);
    EXPECT_NEAR(r.voxel_centre.z(), 0.45F, 1e-5F);
  }
}

TYPED_TEST(CasterConformance, OriginOutsideTheMap) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  // A 0.1 m tree addresses +-3276.8 m.
  const RayResult r = this->cast_one(*caster, Ray{{5000.0F, 0.0F, 0.0F}, {-1, 0, 0}, 10.0F});
  EXPECT_EQ(r.status, RayStatus::kOriginOutsideMap);
  EXPECT_TRUE(std::isnan(r.range_m));
}

TYPED_TEST(CasterConformance, MaxRangeJustShortOfAndJustPastAnObstacle) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  // The hit voxel's centre is 2.0 m away (castRay's rule), its face 1.95 m.
  const Eigen::Vector3f o(0.05F, 0.05F, 0.05F);
  const RayResult short_of = this->cast_one(*caster, Ray{o, {1, 0, 0}, 1.99F});
  EXPECT_EQ(short_of.status, RayStatus::kNoHit);
  EXPECT_EQ(short_of.range_m, 1.99F);
  const RayResult past = this->cast_one(*caster, Ray{o, {1, 0, 0}, 2.01F});
  ASSERT_EQ(past.status, RayStatus::kHit);
  EXPECT_NEAR(past.range_m, 1.95F, 1e-5F);
  const RayResult unlimited = this->cast_one(*caster, Ray{o, {1, 0, 0}, kInf});
  EXPECT_EQ(unlimited.status, RayStatus::kHit);
  const RayResult away = this->cast_one(*caster, Ray{o, {-1, 0, 0}, kInf});
  EXPECT_EQ(away.status, RayStatus::kNoHit);
}

TYPED_TEST(CasterConformance, UnknownAndFreeSpaceAreBothTraversed) {
  auto tree = empty_tree();
  // Free voxels from x = 0 to 1, unknown from 1 to 2, the wall at 2.
  for (float x = 0.05F; x < 1.0F; x += 0.1F) {
    tree->updateNode(octomap::point3d(x, 0.05F, 0.05F), false);
  }
  add_box(*tree, {2.0, -1.0, -1.0}, {2.2, 1.0, 1.0});
  raycast::finish_tree(*tree);
  const auto caster = this->make(*tree);
  const RayResult r = this->cast_one(*caster, Ray{{0.05F, 0.05F, 0.05F}, {1, 0, 0}, 10.0F});
  ASSERT_EQ(r.status, RayStatus::kHit);
  EXPECT_NEAR(r.range_m, 1.95F, 1e-5F);
}

TYPED_TEST(CasterConformance, PrunedCoarseLeavesAreOccupiedOverTheirWholeExtent) {
  // A 1.6 m cube aligned to the octree, which prunes to one depth-12 leaf.
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {1.6, 1.6, 1.6}, {3.2, 3.2, 3.2});
  });
  unsigned min_depth = 16;
  std::size_t occupied_leaves = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it) {
    min_depth = std::min(min_depth, it.getDepth());
    occupied_leaves += tree->isNodeOccupied(*it) ? 1 : 0;
  }
  ASSERT_EQ(occupied_leaves, 1U);
  ASSERT_EQ(min_depth, 12U);
  const auto caster = this->make(*tree);
  // Enter the top face off-centre: the answer is the finest voxel entered.
  const RayResult top = this->cast_one(*caster, Ray{{2.03F, 2.77F, 5.0F}, {0, 0, -1}, 10.0F});
  ASSERT_EQ(top.status, RayStatus::kHit);
  EXPECT_NEAR(top.range_m, 1.8F, 1e-5F);
  EXPECT_NEAR(top.voxel_centre.x(), 2.05F, 1e-5F);
  EXPECT_NEAR(top.voxel_centre.y(), 2.75F, 1e-5F);
  EXPECT_NEAR(top.voxel_centre.z(), 3.15F, 1e-5F);
  // Inside the coarse leaf, far from any face.
  const RayResult inside = this->cast_one(*caster, Ray{{2.41F, 2.41F, 2.41F}, {1, 0, 0}, 10.0F});
  EXPECT_EQ(inside.status, RayStatus::kOriginOccupied);
  EXPECT_NEAR(inside.voxel_centre.x(), 2.45F, 1e-5F);
}

TYPED_TEST(CasterConformance, InvalidRaysAreReportedNotTraced) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  const std::vector<Ray> rays{
      Ray{{0, 0, 0}, {0, 0, 0}, 10.0F},     // zero direction
      Ray{{0, 0, 0}, {kNaN, 0, 0}, 10.0F},  // NaN direction
      Ray{{kNaN, 0, 0}, {1, 0, 0}, 10.0F},  // NaN origin
      Ray{{kInf, 0, 0}, {1, 0, 0}, 10.0F},  // inf origin
      Ray{{0, 0, 0}, {kInf, 0, 0}, 10.0F},  // inf direction
      Ray{{0, 0, 0}, {1, 0, 0}, 0.0F},      // zero max range
      Ray{{0, 0, 0}, {1, 0, 0}, -1.0F},     // negative max range
      Ray{{0, 0, 0}, {1, 0, 0}, kNaN},      // NaN max range
  };
  std::vector<RayResult> out(rays.size());
  caster->cast(rays, out);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    EXPECT_EQ(out[i].status, RayStatus::kInvalidRay) << "ray " << i;
    EXPECT_TRUE(std::isnan(out[i].range_m)) << "ray " << i;
  }
}

TYPED_TEST(CasterConformance, EmptyMapHitsNothing) {
  const auto tree = empty_tree();
  const auto caster = this->make(*tree);
  const std::vector<Ray> rays{Ray{{0, 0, 0}, {1, 0, 0}, 10.0F}, Ray{{3, 2, 1}, {0, 0, -1}, kInf}};
  std::vector<RayResult> out(rays.size());
  caster->cast(rays, out);
  EXPECT_EQ(out[0].status, RayStatus::kNoHit);
  EXPECT_EQ(out[1].status, RayStatus::kNoHit);
  EXPECT_EQ(caster->build_info().primitives, 0U);  // no quads, no leaves
}

TYPED_TEST(CasterConformance, EmptyBatchAndMismatchedSpans) {
  const auto tree = this->wall();
  const auto caster = this->make(*tree);
  std::vector<Ray> none;
  std::vector<RayResult> none_out;
  EXPECT_NO_THROW(caster->cast(none, none_out));
  std::vector<Ray> two(2);
  std::vector<RayResult> one(1);
  EXPECT_THROW(caster->cast(two, one), std::invalid_argument);
}

TYPED_TEST(CasterConformance, CastRayMatchesOctomapCastRay) {
  // castRay(origin, direction, end, ignoreUnknown = true, maxRange) on many
  // rays through a room: same answer and the same `end` as OctoMap's own.
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-3.0, -3.0, -0.2}, {3.0, 3.0, 0.0});
    add_box(t, {-3.0, -3.0, 0.0}, {-2.8, 3.0, 2.0});
    add_box(t, {2.8, -3.0, 0.0}, {3.0, 3.0, 2.0});
    add_box(t, {-1.0, 0.5, 0.0}, {0.0, 1.5, 0.7});
  });
  const auto caster = this->make(*tree);
  int hits = 0;
  for (int i = 0; i < 360; ++i) {
    const double a = i * M_PI / 180.0;
    const octomap::point3d origin(0.31F, -0.27F, 0.93F);
    const octomap::point3d dir(static_cast<float>(std::cos(a)), static_cast<float>(std::sin(a)),
                               static_cast<float>(-0.3 + 0.6 * (i % 7) / 6.0));
    octomap::point3d expected_end;
    octomap::point3d end;
    const bool expected = tree->castRay(origin, dir, expected_end, true, 4.0);
    const bool got = caster->castRay(origin, dir, end, true, 4.0);
    ASSERT_EQ(got, expected) << "ray " << i;
    if (expected) {
      ++hits;
      EXPECT_EQ(end, expected_end) << "ray " << i;
    }
  }
  EXPECT_GT(hits, 100);
  // Occupied origin: true with the origin's voxel centre.
  octomap::point3d end;
  EXPECT_TRUE(caster->castRay(octomap::point3d(-0.52F, 1.03F, 0.31F), octomap::point3d(1, 0, 0),
                              end, true, 4.0));
  EXPECT_NEAR(end.x(), -0.55F, 1e-5F);
}

TYPED_TEST(CasterConformance, ManyThreadsGiveTheSameResultsAsOne) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    raycast::add_box(t, {-4, -4, -0.2}, {4, 4, 0});
    add_box(t, {1.0, -2.0, 0.0}, {1.3, 2.0, 1.5});
    add_box(t, {-2.0, 1.0, 0.0}, {-1.0, 1.5, 3.0});
  });
  const auto a = this->make(*tree, 1);
  const auto b = this->make(*tree, 4);
  std::vector<Ray> rays;
  for (int i = 0; i < 20000; ++i) {
    const double az = i * 0.0137;
    const double el = -0.5 + (i % 97) / 97.0;
    rays.push_back(
        Ray{{0.13F, 0.21F, 0.8F},
            Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el))
                .cast<float>(),
            6.0F});
  }
  std::vector<RayResult> ra(rays.size());
  std::vector<RayResult> rb(rays.size());
  a->cast(rays, ra);
  b->cast(rays, rb);
  std::size_t hits = 0;
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(ra[i].status, rb[i].status) << i;
    hits += ra[i].status == RayStatus::kHit ? 1 : 0;
    if (ra[i].status == RayStatus::kHit) {
      ASSERT_EQ(ra[i].range_m, rb[i].range_m) << i;
      ASSERT_EQ(ra[i].voxel_centre, rb[i].voxel_centre) << i;
    }
  }
  EXPECT_GT(hits, 5000U);
}

TYPED_TEST(CasterConformance, ConcurrentCallsOnOneCasterAreSafe) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-4, -4, -0.2}, {4, 4, 0});
    add_box(t, {1.0, -2.0, 0.0}, {1.3, 2.0, 1.5});
  });
  const auto caster = this->make(*tree);
  std::vector<Ray> rays;
  for (int i = 0; i < 5000; ++i) {
    const double az = i * 0.0271;
    rays.push_back(
        Ray{{0.13F, 0.21F, 0.8F},
            Eigen::Vector3d(std::cos(az), std::sin(az), -0.2 + (i % 13) * 0.05).cast<float>(),
            6.0F});
  }
  std::vector<RayResult> expected(rays.size());
  caster->cast(rays, expected);
  std::vector<std::vector<RayResult>> got(4, std::vector<RayResult>(rays.size()));
  std::vector<std::thread> threads;
  for (auto& out : got) threads.emplace_back([&] { caster->cast(rays, out); });
  for (auto& t : threads) t.join();
  for (const auto& out : got) {
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(out[i].status, expected[i].status) << i;
      if (expected[i].status == RayStatus::kHit) {
        ASSERT_EQ(out[i].range_m, expected[i].range_m) << i;
      }
    }
  }
}

TEST(CasterFactory, UnknownBackendNamesTheKnownOnes) {
  const auto tree = empty_tree();
  try {
    (void)make_caster("optix", *tree);
    FAIL() << "expected an exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("optix"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("octomap"), std::string::npos);
  }
}

#ifdef INCLINE_HAVE_EMBREE
TEST(EmbreeCaster, MergesCoplanarFacesAndRejectsBadPacketWidth) {
  // One 1 x 1 x 1 m block: 6 faces after merging, 6 x 100 unit faces before.
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {0.0, 0.0, 0.0}, {1.0, 1.0, 1.0});
  });
  CasterParams merge;
  merge.geometry = CasterParams::Geometry::kMergedQuads;
  const auto merged = make_caster("embree", *tree, merge);
  EXPECT_EQ(merged->build_info().primitives, 6U);
  EXPECT_EQ(merged->build_info().representation, "merged-quads");
  CasterParams unit;
  unit.geometry = CasterParams::Geometry::kUnitQuads;
  EXPECT_EQ(make_caster("embree", *tree, unit)->build_info().primitives, 600U);
  CasterParams bad;
  bad.packet_width = 3;
  EXPECT_THROW((void)make_caster("embree", *tree, bad), std::invalid_argument);
}

TEST(EmbreeCaster, AutoGeometryPicksLeafBoxesOnlyWhereQuadsOutnumberLeaves) {
  // A flat floor: many leaves, a handful of merged quads.
  const auto floor = tree_with([](octomap::OcTree& t) {
    add_box(t, {-5.0, -5.0, -0.3}, {5.0, 5.0, 0.0});
  });
  EXPECT_EQ(make_caster("embree", *floor)->build_info().representation, "merged-quads");
  // Scattered single voxels: six quads per leaf.
  const auto dust = tree_with([](octomap::OcTree& t) {
    for (int i = 0; i < 50; ++i) {
      const double x = 0.3 * i;
      add_box(t, {x, 0.0, 0.0}, {x + 0.1, 0.1, 0.1});
    }
  });
  const auto caster = make_caster("embree", *dust);
  EXPECT_EQ(caster->build_info().representation, "leaf-boxes");
  EXPECT_EQ(caster->build_info().primitives, 50U);
}

TEST(EmbreeCaster, CastRayWithoutIgnoreUnknownIsRefused) {
  const auto tree = empty_tree();
  const auto caster = make_caster("embree", *tree);
  octomap::point3d end;
  EXPECT_THROW(
      (void)caster->castRay(octomap::point3d(0, 0, 0), octomap::point3d(1, 0, 0), end, false, 5.0),
      std::invalid_argument);
}
#endif

TEST(OctomapCaster, UnclippedModeGivesTheSameAnswers) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-2.0, -2.0, -0.2}, {2.0, 2.0, 0.0});
    add_box(t, {1.0, -1.0, 0.0}, {1.2, 1.0, 1.0});
  });
  CasterParams unclipped;
  unclipped.clip_to_map = false;
  const auto a = make_caster("octomap", *tree);
  const auto b = make_caster("octomap", *tree, unclipped);
  std::vector<Ray> rays;
  for (int i = 0; i < 2000; ++i) {
    const double az = i * 0.0311;
    rays.push_back(
        Ray{{0.1F, 0.2F, 0.5F},
            Eigen::Vector3f(static_cast<float>(std::cos(az)), static_cast<float>(std::sin(az)),
                            static_cast<float>(-0.4 + 0.8 * (i % 11) / 10.0)),
            8.0F});
  }
  std::vector<RayResult> ra(rays.size());
  std::vector<RayResult> rb(rays.size());
  a->cast(rays, ra);
  b->cast(rays, rb);
  for (std::size_t i = 0; i < rays.size(); ++i) {
    ASSERT_EQ(ra[i].status, rb[i].status) << i;
    if (ra[i].status == RayStatus::kHit) {
      ASSERT_EQ(ra[i].voxel_centre, rb[i].voxel_centre) << i;
    }
  }
}

}  // namespace
}  // namespace incline::raycast

namespace incline::raycast {
namespace {

/// Only `cast`: exercises RayCaster's default `cast_beams`.
class CastOnly final : public RayCaster {
 public:
  explicit CastOnly(const RayCaster& inner) : inner_(inner) {}
  void cast(std::span<const Ray> rays, std::span<RayResult> results) const override {
    inner_.cast(rays, results);
  }
  [[nodiscard]] std::string_view name() const override { return "cast-only"; }

 private:
  const RayCaster& inner_;
};

template <class Backend>
class CastBeams : public CasterConformance<Backend> {};
TYPED_TEST_SUITE(CastBeams, Backends);

// Frames x beams through cast_beams give what cast gives on the same rays,
// every beam exactly once, through the backend's override and the default.
TYPED_TEST(CastBeams, SameAnswersAsCastOnTheSameRays) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-6, -6, -0.2}, {6, 6, 0});
    add_box(t, {2.0, -3.0, 0.0}, {2.3, 3.0, 2.0});
    add_box(t, {-3.0, 1.0, 0.0}, {-2.0, 1.5, 3.0});
  });
  const auto caster = this->make(*tree, 2);
  const CastOnly fallback(*caster);
  std::vector<SensorFrame> frames(37);
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const double yaw = 0.17 * static_cast<double>(f);
    frames[f].rotation = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(0.05 * std::sin(yaw), Eigen::Vector3d::UnitY()))
                             .toRotationMatrix()
                             .cast<float>();
    frames[f].position = Eigen::Vector3f(0.1F * static_cast<float>(f % 7) - 0.3F,
                                         0.05F * static_cast<float>(f % 5), 0.5F);
  }
  frames[36].position = {5000.0F, 0.0F, 0.5F};  // outside the key space
  std::vector<Eigen::Vector3f> dirs;
  for (int i = 0; i < 2500; ++i) {  // more than one 1024-beam block
    const double az = i * 0.0031;
    const double el = -0.3 + (i % 31) / 50.0;
    dirs.push_back(
        Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el))
            .cast<float>());
  }
  std::vector<Ray> rays;
  for (const SensorFrame& f : frames) {
    for (const Eigen::Vector3f& d : dirs) rays.push_back(Ray{f.position, f.rotation * d, 5.0F});
  }
  std::vector<RayResult> expected(rays.size());
  caster->cast(rays, expected);
  for (const RayCaster* c :
       {static_cast<const RayCaster*>(caster.get()), static_cast<const RayCaster*>(&fallback)}) {
    std::vector<RayResult> got(rays.size());
    std::vector<int> seen(rays.size(), 0);
    c->cast_beams(frames, dirs, 5.0F,
                  [&](std::size_t f, std::size_t first, std::span<const RayResult> block) {
                    for (std::size_t b = 0; b < block.size(); ++b) {
                      got[f * dirs.size() + first + b] = block[b];
                      ++seen[f * dirs.size() + first + b];  // distinct per block: no race
                    }
                  });
    std::size_t hits = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      ASSERT_EQ(seen[i], 1) << c->name() << " ray " << i;
      ASSERT_EQ(got[i].status, expected[i].status) << c->name() << " ray " << i;
      if (expected[i].status == RayStatus::kHit) {
        ++hits;
        ASSERT_EQ(got[i].range_m, expected[i].range_m) << i;
        ASSERT_EQ(got[i].voxel_centre, expected[i].voxel_centre) << i;
        ASSERT_EQ(got[i].incidence_cos, expected[i].incidence_cos) << i;
      } else {
        ASSERT_TRUE(std::isnan(got[i].incidence_cos)) << i;
      }
    }
    EXPECT_GT(hits, rays.size() / 3);
    EXPECT_EQ(got.back().status, RayStatus::kOriginOutsideMap);
  }
  // Nothing to cast: the sink is never called.
  caster->cast_beams({}, dirs, 5.0F, [](std::size_t, std::size_t, std::span<const RayResult>) {
    FAIL() << "called for no frames";
  });
  caster->cast_beams(frames, {}, 5.0F, [](std::size_t, std::size_t, std::span<const RayResult>) {
    FAIL() << "called for no beams";
  });
}

template <class Backend>
class CastColumns : public CasterConformance<Backend> {};
TYPED_TEST_SUITE(CastColumns, Backends);

// Rays given as columns (per-ray or broadcast origins and max ranges) give
// what cast gives, through the backend's override and the default.
TYPED_TEST(CastColumns, SameAnswersAsCastOnTheSameRays) {
  const auto tree = tree_with([](octomap::OcTree& t) {
    add_box(t, {-6, -6, -0.2}, {6, 6, 0});
    add_box(t, {2.0, -3.0, 0.0}, {2.3, 3.0, 2.0});
  });
  const auto caster = this->make(*tree, 2);
  const CastOnly fallback(*caster);
  constexpr std::size_t kRays = 3001;  // several 1024-ray blocks and a partial one
  std::vector<Eigen::Vector3f> origins(kRays);
  std::vector<Eigen::Vector3f> dirs(kRays);
  std::vector<float> ranges(kRays);
  for (std::size_t i = 0; i < kRays; ++i) {
    const double az = static_cast<double>(i) * 0.0047;
    const double el = -0.4 + static_cast<double>(i % 29) / 40.0;
    dirs[i] =
        Eigen::Vector3d(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el))
            .cast<float>();
    origins[i] = {0.01F * static_cast<float>(i % 13), -0.02F * static_cast<float>(i % 7), 0.6F};
    ranges[i] = 1.0F + static_cast<float>(i % 9);
  }
  dirs[5] = {0.0F, 0.0F, 0.0F};     // invalid
  origins[7] = {kNaN, 0.0F, 0.0F};  // invalid
  const std::vector<float> one_range{4.0F};
  for (const bool broadcast : {false, true}) {
    const RayColumns columns{
        broadcast ? std::span<const Eigen::Vector3f>(origins.data(), 1)
                  : std::span<const Eigen::Vector3f>(origins),
        dirs, broadcast ? std::span<const float>(one_range) : std::span<const float>(ranges)};
    std::vector<Ray> rays(kRays);
    for (std::size_t i = 0; i < kRays; ++i) rays[i] = columns.ray(i);
    std::vector<RayResult> expected(kRays);
    caster->cast(rays, expected);
    for (const RayCaster* c :
         {static_cast<const RayCaster*>(caster.get()), static_cast<const RayCaster*>(&fallback)}) {
      std::vector<RayStatus> statuses(kRays, RayStatus::kInvalidRay);
      std::vector<float> got_ranges(kRays, -1.0F);
      std::vector<Eigen::Vector3f> centres(kRays, Eigen::Vector3f::Constant(-7.0F));
      c->cast_columns(columns, {statuses, got_ranges, centres});
      std::size_t hits = 0;
      for (std::size_t i = 0; i < kRays; ++i) {
        ASSERT_EQ(statuses[i], expected[i].status) << c->name() << " ray " << i;
        if (expected[i].status == RayStatus::kHit) {
          ++hits;
          ASSERT_EQ(got_ranges[i], expected[i].range_m) << i;
          ASSERT_EQ(centres[i], expected[i].voxel_centre) << i;
        }
      }
      EXPECT_GT(hits, kRays / 4) << c->name();
      EXPECT_EQ(statuses[5], RayStatus::kInvalidRay);
      if (!broadcast) {
        EXPECT_EQ(statuses[7], RayStatus::kInvalidRay);
      }
      // Without voxel centres the rest is still written.
      std::vector<float> only_ranges(kRays, -1.0F);
      c->cast_columns(columns, {statuses, only_ranges, {}});
      for (std::size_t i = 0; i < kRays; ++i) {
        ASSERT_TRUE(only_ranges[i] == got_ranges[i] ||
                    (std::isnan(only_ranges[i]) && std::isnan(got_ranges[i])))
            << c->name() << " ray " << i;
      }
    }
  }
}

TYPED_TEST(CastColumns, MismatchedColumnsAreRejectedNamingTheColumn) {
  const auto tree = CasterConformance<TypeParam>::wall();
  const auto caster = this->make(*tree);
  const std::vector<Eigen::Vector3f> three(3, Eigen::Vector3f::UnitX());
  const std::vector<Eigen::Vector3f> two(2, Eigen::Vector3f::Zero());
  const std::vector<float> range{5.0F};
  std::vector<RayStatus> statuses(3);
  std::vector<float> ranges(3);
  auto message = [&](const RayColumns& rays, const ResultColumns& results) -> std::string {
    try {
      caster->cast_columns(rays, results);
    } catch (const std::invalid_argument& e) {
      return e.what();
    }
    return "no exception";
  };
  EXPECT_EQ(message({two, three, range}, {statuses, ranges, {}}).rfind("origins:", 0), 0U);
  EXPECT_EQ(message({three, three, {}}, {statuses, ranges, {}}).rfind("max_ranges:", 0), 0U);
  std::vector<float> short_ranges(2);
  EXPECT_EQ(message({three, three, range}, {statuses, short_ranges, {}}).rfind("ranges:", 0), 0U);
  EXPECT_EQ(message({three, three, range}, {statuses, ranges, {}}), "no exception");
  EXPECT_EQ(message({{}, {}, {}}, {{}, {}, {}}), "no exception");  // an empty batch
}

}  // namespace
}  // namespace incline::raycast
