#pragma once
/// \file
/// Where the ground is: the one question the filter asks of an elevation
/// map. `core` declares it; `mapping::ElevationGrid` answers it.

#include <cstdint>
#include <optional>
#include <vector>

namespace incline {

/// What a ground lookup found.
enum class GroundStatus : std::uint8_t {
  kTraversable = 0,     ///< known free ground; `z_m` is its height
  kNotTraversable = 1,  ///< on the map but an obstacle or unknown; `z_m` may be NaN
  kOffMap = 2,          ///< outside the map's cells; `z_m` is NaN
};

/// The answer of a ground lookup.
struct GroundHeight {
  GroundStatus status{GroundStatus::kOffMap};
  float z_m{0.0F};  ///< ground height, map frame
};

/// An axis-aligned box in the map frame, m.
struct Extent {
  double x_min{0.0}, y_min{0.0}, x_max{0.0}, y_max{0.0};
};

/// A 2.5D ground model: height at (x, y) in the map frame, with more than
/// one level at an (x, y) where the map has them.
class ElevationMap {
 public:
  virtual ~ElevationMap() = default;
  /// The ground at (x_m, y_m). Const and thread-safe.
  [[nodiscard]] virtual GroundHeight ground_at(double x_m, double y_m) const = 0;
  /// The ground at (x_m, y_m) with the height interpolated between cells, a
  /// continuous surface instead of one step per cell. The status is
  /// `ground_at`'s; a map that cannot interpolate answers `ground_at`.
  [[nodiscard]] virtual GroundHeight surface_at(double x_m, double y_m) const {
    return ground_at(x_m, y_m);
  }
  /// The ground at (x_m, y_m) nearest in height to `z_m`: where the map
  /// holds several levels at one (x, y) (a deck over a road, a ramp over a
  /// passage), the one a robot at height z_m stands on. A map of one level
  /// answers `ground_at`.
  [[nodiscard]] virtual GroundHeight ground_near(double x_m, double y_m, double z_m) const {
    (void)z_m;
    return ground_at(x_m, y_m);
  }
  /// `surface_at` on the level `ground_near` picks.
  [[nodiscard]] virtual GroundHeight surface_near(double x_m, double y_m, double z_m) const {
    (void)z_m;
    return surface_at(x_m, y_m);
  }
  /// Every level at (x_m, y_m), lowest first: one for a map of one level
  /// (`ground_at`'s answer), none off the map.
  [[nodiscard]] virtual std::vector<GroundHeight> levels_at(double x_m, double y_m) const {
    const GroundHeight g = ground_at(x_m, y_m);
    if (g.status == GroundStatus::kOffMap) return {};
    return {g};
  }
  /// A box holding every point `ground_at` can call traversable (where a
  /// global search looks); nothing for a map without bounds.
  [[nodiscard]] virtual std::optional<Extent> extent() const { return std::nullopt; }
};

}  // namespace incline
