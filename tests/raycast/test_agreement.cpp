// The two backends against each other on random maps and rays.

#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include "incline/core/random.hpp"
#include "incline/raycast/agreement.hpp"
#include "incline/raycast/octree_ray_caster.hpp"
#include "test_maps.hpp"

namespace incline::raycast {
namespace {

#ifdef INCLINE_HAVE_EMBREE

/// A random clutter of boxes on a floor, inside 12 x 12 x 4 m.
std::unique_ptr<octomap::OcTree> random_map(std::uint64_t seed) {
  return incline::testing::tree_with([seed](octomap::OcTree& t) {
    Rng rng(seed);
    raycast::add_box(t, {-6, -6, -0.3}, {6, 6, 0});
    for (int i = 0; i < 40; ++i) {
      const Eigen::Vector3d lo(rng.uniform(-6, 5), rng.uniform(-6, 5), rng.uniform(0, 3));
      const Eigen::Vector3d size(rng.uniform(0.1, 1.5), rng.uniform(0.1, 1.5),
                                 rng.uniform(0.1, 1.5));
      raycast::add_box(t, lo, lo + size);
    }
  });
}

/// Random origins in [-6, 6]^2 x [0, 3.5], random directions, ranges 1-20 m.
std::vector<Ray> random_rays(std::uint64_t seed, std::size_t n) {
  Rng rng(seed, 99);
  std::vector<Ray> rays;
  for (std::size_t i = 0; i < n; ++i) {
    Eigen::Vector3f d(static_cast<float>(rng.normal()), static_cast<float>(rng.normal()),
                      static_cast<float>(rng.normal()));
    rays.push_back(Ray{
        Eigen::Vector3d(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(0, 3.5)).cast<float>(),
        d, static_cast<float>(rng.uniform(1.0, 20.0))});
  }
  return rays;
}

class RandomAgreement : public ::testing::TestWithParam<std::uint64_t> {};

// Seeds 1-4, 100,000 rays each: the backends agree on at least 99.99 % of
// rays, and every disagreement is explained by a named category.
TEST_P(RandomAgreement, BackendsAgreeRayForRay) {
  const auto tree = random_map(GetParam());
  const auto ref = make_caster("octomap", *tree);
  const auto rays = random_rays(GetParam(), 100000);
  std::vector<RayResult> a(rays.size());
  ref->cast(rays, a);
  // The workload really exercises all statuses.
  std::size_t hits = 0;
  std::size_t occupied_origin = 0;
  for (const auto& r : a) {
    hits += r.status == RayStatus::kHit ? 1 : 0;
    occupied_origin += r.status == RayStatus::kOriginOccupied ? 1 : 0;
  }
  EXPECT_GT(hits, 30000U);
  EXPECT_GT(occupied_origin, 100U);
  // Every Embree representation agrees with the reference.
  for (const auto geometry :
       {CasterParams::Geometry::kMergedQuads, CasterParams::Geometry::kUnitQuads,
        CasterParams::Geometry::kLeafBoxes}) {
    CasterParams params;
    params.geometry = geometry;
    const auto fast = make_caster("embree", *tree, params);
    SCOPED_TRACE(fast->build_info().representation);
    std::vector<RayResult> b(rays.size());
    fast->cast(rays, b);
    const AgreementReport rep = compare_results(rays, a, b, tree->getResolution());
    EXPECT_GE(rep.same_hit_miss, 0.9999);
    EXPECT_GE(rep.same_voxel, 0.9999);
    EXPECT_EQ(rep.categories.count("other"), 0U);
    EXPECT_LT(rep.range_diff_max_m, 1e-4);
    // Where both enter the same voxel at the same range they enter it through
    // the same face: the same incidence (a ray through an edge may name
    // either face; at most a few in 100,000).
    std::size_t same = 0;
    std::size_t other_face = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      if (a[i].status != RayStatus::kHit || b[i].status != RayStatus::kHit ||
          a[i].voxel_centre != b[i].voxel_centre) {
        continue;
      }
      ASSERT_GE(a[i].incidence_cos, 0.0F) << i;
      ASSERT_LE(a[i].incidence_cos, 1.0F) << i;
      ++same;
      other_face += std::abs(a[i].incidence_cos - b[i].incidence_cos) > 1e-5F ? 1 : 0;
    }
    EXPECT_GT(same, 30000U);
    EXPECT_LE(other_face, same / 10000) << other_face << " of " << same;
  }
}

INSTANTIATE_TEST_SUITE_P(Seeds, RandomAgreement, ::testing::Values(1, 2, 3, 4));

/// Sensor-like batches: runs of beams sharing an origin (what the
/// lane-parallel loading and hit resolution of 16-wide packets serve), with
/// the cases they hand to the scalar path mixed in at random lanes: another
/// origin mid-run, an origin inside an obstacle or outside the map, zero,
/// NaN and non-unit directions, bad max ranges, beams along voxel
/// boundaries that graze faces and edges, and hits near max range.
std::vector<Ray> sensor_like_rays(std::uint64_t seed) {
  Rng rng(seed, 7);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float inf = std::numeric_limits<float>::infinity();
  std::vector<Ray> rays;
  for (int pose = 0; pose < 60; ++pose) {
    const Eigen::Vector3f origin =
        Eigen::Vector3d(rng.uniform(-6, 6), rng.uniform(-6, 6), rng.uniform(0, 3.5)).cast<float>();
    const auto range = static_cast<float>(rng.uniform(1.0, 12.0));
    for (int beam = 0; beam < 997; ++beam) {  // not a multiple of 16
      Ray ray{origin, Eigen::Vector3d(rng.normal(), rng.normal(), 0.3 * rng.normal()).cast<float>(),
              range};
      switch (static_cast<int>(rng.uniform(0.0, 40.0))) {
        case 0:
          ray.origin = Eigen::Vector3d(rng.uniform(-6, 6), rng.uniform(-6, 6), 1.0).cast<float>();
          break;
        case 1:
          ray.direction.setZero();
          break;
        case 2:
          ray.direction.x() = nan;
          break;
        case 3:
          ray.max_range_m = beam % 2 == 0 ? 0.0F : nan;
          break;
        case 4:
          ray.max_range_m = inf;
          break;
        case 5:  // along an axis from a voxel boundary: grazes faces and edges
          ray.origin = (origin * 10.0F).array().round().matrix() / 10.0F;
          ray.direction = Eigen::Vector3f::Unit(beam % 3) * (beam % 2 == 0 ? 1.0F : -1.0F);
          break;
        case 6:
          ray.origin = Eigen::Vector3f(0.05F, 0.05F, -0.15F);  // inside the floor
          break;
        case 7:
          ray.origin = Eigen::Vector3f(0.0F, 0.0F, 5000.0F);  // outside the map
          break;
        case 9:
          ray.origin.y() = nan;
          break;
        case 8:
          ray.direction *= 1e-3F;  // not unit
          break;
        default:
          break;
      }
      rays.push_back(ray);
    }
  }
  return rays;
}

bool same_bits(float a, float b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

std::string describe(const RayResult& r) {
  std::ostringstream s;
  s.precision(9);
  s << "status " << static_cast<int>(r.status) << " range " << r.range_m << " centre ("
    << r.voxel_centre.transpose() << ") incidence " << r.incidence_cos;
  return s.str();
}

// 16-wide packets of quads are loaded and their hits resolved lane-parallel
// (vector code, built for several instruction sets); that must give exactly
// what loading and resolving the same packets lane by lane gives: the same
// status and the same bits for range, voxel centre and incidence, ray for
// ray. (Against one-ray tracing the bits can differ where a ray runs exactly
// along a voxel edge: Embree's packet and single-ray traversals may then
// report different, equally valid, faces.)
TEST_P(RandomAgreement, LaneParallelPacketsGiveTheBitsOfLaneByLane) {
  const auto tree = random_map(GetParam());
  const auto rays = sensor_like_rays(GetParam());
  // Merged and unit quads take the lane-parallel resolution; leaf boxes and
  // inset faces (the terrain caster's) only the lane-parallel loading.
  for (const auto& [geometry, inset] : {std::pair{CasterParams::Geometry::kMergedQuads, 0.0},
                                        std::pair{CasterParams::Geometry::kUnitQuads, 0.0},
                                        std::pair{CasterParams::Geometry::kLeafBoxes, 0.0},
                                        std::pair{CasterParams::Geometry::kMergedQuads, 0.5}}) {
    CasterParams params;
    params.geometry = geometry;
    params.face_inset_voxels = inset;
    const auto packets = make_caster("embree", *tree, params);
    params.lane_parallel = false;
    const auto single = make_caster("embree", *tree, params);
    SCOPED_TRACE(packets->build_info().representation + " inset " + std::to_string(inset));
    std::vector<RayResult> a(rays.size());
    std::vector<RayResult> b(rays.size());
    packets->cast(rays, a);
    single->cast(rays, b);
    std::size_t hits = 0;
    std::size_t near_max = 0;
    std::size_t mismatches = 0;
    for (std::size_t i = 0; i < rays.size(); ++i) {
      hits += a[i].status == RayStatus::kHit ? 1 : 0;
      near_max += a[i].status == RayStatus::kHit && a[i].range_m > rays[i].max_range_m - 0.1F;
      const bool same = a[i].status == b[i].status && same_bits(a[i].range_m, b[i].range_m) &&
                        same_bits(a[i].incidence_cos, b[i].incidence_cos) &&
                        same_bits(a[i].voxel_centre.x(), b[i].voxel_centre.x()) &&
                        same_bits(a[i].voxel_centre.y(), b[i].voxel_centre.y()) &&
                        same_bits(a[i].voxel_centre.z(), b[i].voxel_centre.z());
      if (!same && ++mismatches <= 5) {
        ADD_FAILURE() << "ray " << i << ": " << describe(a[i]) << " lane-parallel, "
                      << describe(b[i]) << " lane by lane";
      }
    }
    EXPECT_EQ(mismatches, 0U);
    EXPECT_GT(hits, 10000U);
    EXPECT_GT(near_max, 50U);
  }
}

#endif

TEST(CompareResults, CountsAndCategorisesDisagreements) {
  const float res = 0.1F;
  std::vector<Ray> rays(4, Ray{{0.05F, 0.05F, 0.05F}, {1, 0, 0}, 2.0F});
  RayResult hit{RayStatus::kHit, 1.95F, {2.05F, 0.05F, 0.05F}};
  RayResult miss{RayStatus::kNoHit, 2.0F, {0, 0, 0}};
  RayResult other_hit{RayStatus::kHit, 0.95F, {1.05F, 0.05F, 0.05F}};
  std::vector<RayResult> ref{hit, hit, hit, hit};
  std::vector<RayResult> cand{hit, miss, other_hit, hit};
  cand[3].range_m = 1.9501F;
  const AgreementReport rep = compare_results(rays, ref, cand, res);
  EXPECT_EQ(rep.rays, 4U);
  EXPECT_DOUBLE_EQ(rep.same_hit_miss, 0.75);
  EXPECT_DOUBLE_EQ(rep.same_voxel, 0.5);
  EXPECT_EQ(rep.disagreements, 2U);
  EXPECT_EQ(rep.categories.at("max_range_boundary"), 1U);  // centre 2.0 m, max range 2.0 m
  EXPECT_EQ(rep.categories.at("other"), 1U);               // a different voxel, mid-face
  ASSERT_EQ(rep.examples.size(), 2U);
  EXPECT_EQ(rep.examples[0].index, 1U);
  EXPECT_NEAR(rep.range_diff_max_m, 1e-4, 1e-6);
}

}  // namespace
}  // namespace incline::raycast
