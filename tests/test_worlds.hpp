#pragma once
// A small non-planar world built in code for the localizer's tests: a
// walled 30 x 16 m hall whose floor is flat, then a ramp rising 2 m over
// 8 m (14 deg), then a raised platform, with pillars for features. The
// elevation grid is the floor's exact height, so the tests know the truth.

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include <octomap/OcTree.h>

#include "incline/core/ray_caster.hpp"
#include "incline/core/sensor_data.hpp"
#include "incline/mapping/map.hpp"
#include "incline/raycast/octree_boxes.hpp"

namespace incline::testing {

struct RampWorld {
  std::unique_ptr<octomap::OcTree> tree;
  mapping::ElevationGrid grid;
  static constexpr double kX0 = -10.0, kX1 = 20.0, kY0 = -8.0, kY1 = 8.0;

  /// Floor height at x: 0, then the ramp from x = 0 to 8, then 2 m; whole
  /// voxels, as the map stores it.
  static double floor_top(double x, double res) {
    const double h = std::clamp(x / 4.0, 0.0, 2.0);
    return std::floor(h / res + 1e-9) * res;
  }
};

/// The world at `res`; `origin_shift` moves the elevation grid's origin (the
/// map is not centred on (0, 0) either way).
inline RampWorld make_ramp_world(double res = 0.1) {
  RampWorld w;
  w.tree = std::make_unique<octomap::OcTree>(res);
  octomap::OcTree& t = *w.tree;
  for (double x = RampWorld::kX0; x < RampWorld::kX1 - 1e-9; x += res) {
    const double top = RampWorld::floor_top(x + 0.5 * res, res);
    raycast::add_box(t, {x, RampWorld::kY0, top - 0.3}, {x + res, RampWorld::kY1, top});
    // Side walls, 2.5 m above the local floor.
    raycast::add_box(t, {x, RampWorld::kY0 - 0.2, top - 0.3}, {x + res, RampWorld::kY0, top + 2.5});
    raycast::add_box(t, {x, RampWorld::kY1, top - 0.3}, {x + res, RampWorld::kY1 + 0.2, top + 2.5});
  }
  raycast::add_box(t, {RampWorld::kX0 - 0.2, RampWorld::kY0, -0.3},
                   {RampWorld::kX0, RampWorld::kY1, 2.5});
  raycast::add_box(t, {RampWorld::kX1, RampWorld::kY0, 1.7},
                   {RampWorld::kX1 + 0.2, RampWorld::kY1, 4.5});
  const double pillars[][2] = {{-6.0, 3.0}, {-3.0, -4.0}, {2.0, 4.5},  {5.0, -3.5},
                               {9.0, 2.5},  {12.0, -5.0}, {15.0, 4.0}, {17.0, -1.0}};
  for (const auto& p : pillars) {
    const double top = RampWorld::floor_top(p[0], res);
    raycast::add_box(t, {p[0] - 0.2, p[1] - 0.2, top - 0.3}, {p[0] + 0.2, p[1] + 0.2, top + 2.0});
  }
  // A low wall along the ramp: its top edge changes the 3D picture.
  raycast::add_box(t, {1.0, -1.5, 0.0}, {6.0, -1.3, 2.0});
  raycast::finish_tree(t);

  mapping::GridGeometry& g = w.grid.geometry;
  g.resolution_m = res;
  g.origin_x_m = RampWorld::kX0 - 1.0;
  g.origin_y_m = RampWorld::kY0 - 1.0;
  g.width = static_cast<int>(std::lround((RampWorld::kX1 - RampWorld::kX0 + 2.0) / res));
  g.height = static_cast<int>(std::lround((RampWorld::kY1 - RampWorld::kY0 + 2.0) / res));
  w.grid.elevation_m.assign(g.cells(), std::numeric_limits<float>::quiet_NaN());
  w.grid.occupancy.assign(g.cells(), mapping::kUnknown);
  for (int row = 0; row < g.height; ++row) {
    for (int col = 0; col < g.width; ++col) {
      const Eigen::Vector2d c = g.cell_centre(col, row);
      if (c.x() < RampWorld::kX0 || c.x() > RampWorld::kX1 || c.y() < RampWorld::kY0 ||
          c.y() > RampWorld::kY1) {
        continue;
      }
      const std::size_t i = w.grid.index(col, row);
      w.grid.elevation_m[i] = static_cast<float>(RampWorld::floor_top(c.x(), res));
      w.grid.occupancy[i] = mapping::kFree;
    }
  }
  return w;
}

/// A world of two levels at one (x, y): a walled 24 x 16 m hall with a
/// road along y on its floor and a bridge along x over it: ramps rising 2 m
/// over 8 m (x 3..11 and -11..-3, 0.3 m slabs) to a deck at z 2 (x -3..3,
/// y -1.5..1.5, 0.3 m thick, railings 0.5 m high on its sides), with 1.7 m
/// of headroom under the deck and the ramps' upper parts; pillars on the
/// floor for features. The OcTree only: the tests build its elevation grid
/// with the builder (one level per cell would cut the deck or the road).
struct BridgeWorld {
  std::unique_ptr<octomap::OcTree> tree;
  static constexpr double kX0 = -12.0, kX1 = 12.0, kY0 = -8.0, kY1 = 8.0;
  static constexpr double kDeckZ = 2.0, kDeckX = 3.0, kRampX = 11.0, kHalfWidth = 1.5;

  /// The top of the bridge at x (whole voxels, as the map stores it), 0
  /// past its ramps' feet.
  static double bridge_top(double x, double res) {
    const double a = std::abs(x);
    const double h =
        a <= kDeckX ? kDeckZ : kDeckZ * std::max(0.0, (kRampX - a) / (kRampX - kDeckX));
    return std::floor(h / res + 1e-9) * res;
  }
};

inline BridgeWorld make_bridge_world(double res = 0.1) {
  BridgeWorld w;
  w.tree = std::make_unique<octomap::OcTree>(res);
  octomap::OcTree& t = *w.tree;
  using W = BridgeWorld;
  raycast::add_box(t, {W::kX0, W::kY0, -0.3}, {W::kX1, W::kY1, 0.0});  // the floor
  raycast::add_box(t, {W::kX0 - 0.2, W::kY0 - 0.2, -0.3}, {W::kX1 + 0.2, W::kY0, 3.0});
  raycast::add_box(t, {W::kX0 - 0.2, W::kY1, -0.3}, {W::kX1 + 0.2, W::kY1 + 0.2, 3.0});
  raycast::add_box(t, {W::kX0 - 0.2, W::kY0, -0.3}, {W::kX0, W::kY1, 3.0});
  raycast::add_box(t, {W::kX1, W::kY0, -0.3}, {W::kX1 + 0.2, W::kY1, 3.0});
  for (double x = -W::kRampX; x < W::kRampX - 1e-9; x += res) {
    const double top = W::bridge_top(x + 0.5 * res, res);
    if (top < res) continue;
    const double under = std::max(0.0, top - 0.3);  // 0.3 m slabs
    raycast::add_box(t, {x, -W::kHalfWidth, under}, {x + res, W::kHalfWidth, top});
    if (std::abs(x + 0.5 * res) < W::kDeckX) {
      raycast::add_box(t, {x, -W::kHalfWidth - 0.1, top - res},
                       {x + res, -W::kHalfWidth, top + 0.5});
      raycast::add_box(t, {x, W::kHalfWidth, top - res}, {x + res, W::kHalfWidth + 0.1, top + 0.5});
    }
  }
  const double pillars[][2] = {{-7.0, 4.0}, {-4.0, -5.0}, {-1.0, 3.5}, {1.5, -4.0},
                               {4.0, 5.0},  {7.0, -3.0},  {9.5, 4.5},  {-9.5, -3.5}};
  for (const auto& p : pillars) {
    raycast::add_box(t, {p[0] - 0.2, p[1] - 0.2, 0.0}, {p[0] + 0.2, p[1] + 0.2, 2.5});
  }
  raycast::finish_tree(t);
  return w;
}

/// What a sensor at `sensor_pose` measures of the map through `caster`:
/// ranges along `directions` with Gaussian noise `sigma_m`; +inf for no
/// return within `max_range_m`.
template <class Rng>
std::vector<float> simulate_ranges(const RayCaster& caster, const Pose3& sensor_pose,
                                   const std::vector<Eigen::Vector3f>& directions,
                                   float max_range_m, double sigma_m, Rng& rng) {
  SensorFrame frame;
  frame.rotation = sensor_pose.rotation().toRotationMatrix().cast<float>();
  frame.position = sensor_pose.translation().cast<float>();
  std::vector<float> ranges(directions.size());
  caster.cast_beams(std::span<const SensorFrame>(&frame, 1), directions, max_range_m,
                    [&](std::size_t, std::size_t first, std::span<const RayResult> rs) {
                      for (std::size_t b = 0; b < rs.size(); ++b) {
                        ranges[first + b] = rs[b].status == RayStatus::kHit
                                                ? rs[b].range_m
                                                : std::numeric_limits<float>::infinity();
                      }
                    });
  for (float& r : ranges) {
    if (std::isfinite(r)) r += static_cast<float>(sigma_m * rng.normal());
  }
  return ranges;
}

}  // namespace incline::testing
