#pragma once
/// \file
/// Routes made for a world: `--route auto:LENGTH_M`. The world is voxelised
/// at a planning resolution and its ground flood-filled (as a map is built);
/// the route then walks the traversable ground that has room for the robot,
/// from a seeded start, leg by leg to seeded targets, alternating between
/// covered ground (under a roof: inside buildings) and open ground where the
/// world has both. Each leg is a shortest path on the grid, cut into
/// straight segments that keep the clearance. Any world, any seed, any
/// length: legs repeat ground when the world is small.

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "incline/core/mesh.hpp"

namespace incline::eval {

struct AutoRouteParams {
  double length_m{500.0};    ///< total length of the route
  std::uint64_t seed{1};     ///< the run's --seed
  double resolution_m{0.2};  ///< planning grid
  double clearance_m{0.45};  ///< free ground around the robot's centre line
  double min_leg_m{20.0};    ///< a target is this far or farther along the ground ...
  double max_leg_m{150.0};   ///< ... and at most this far
  double roof_min_m{2.0};    ///< covered: something occupied this far above the ground ...
  double roof_max_m{12.0};   ///< ... and at most this far
  /// The start anywhere on the usable ground (default: on open ground when
  /// the world has some), facing a seeded random heading rather than the
  /// first leg (AutoRoute::start_yaw_rad).
  bool start_anywhere{false};
};

struct AutoRoute {
  std::vector<Eigen::Vector2d> points;  ///< the start, then the waypoints
  double length_m{0.0};
  double covered_m{0.0};  ///< of it, under a roof
  int legs{0};
  /// With `start_anywhere`, the robot's heading at the start; else nothing
  /// (it faces the first leg).
  std::optional<double> start_yaw_rad;
};

/// Parses "auto:LENGTH_M" (LENGTH in (0, 100000]); nothing for another
/// route name; throws std::invalid_argument for a malformed one.
[[nodiscard]] std::optional<double> parse_auto_route(const std::string& route);

/// A route of `params.length_m` over `world` (see the file comment), its
/// flood fill seeded at `seed_xy` when given, else at the first of a few
/// candidates that reaches a large ground. Deterministic for a seed.
/// Throws std::invalid_argument naming the world when it has no ground with
/// room for the robot.
[[nodiscard]] AutoRoute make_auto_route(const TriangleMesh& world, const AutoRouteParams& params,
                                        const std::optional<Eigen::Vector2d>& seed_xy = {});

}  // namespace incline::eval
