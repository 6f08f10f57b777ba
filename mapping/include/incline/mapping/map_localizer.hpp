#pragma once
/// \file
/// What a robot stack runs: a map, the ray caster its configuration names
/// over it, and the filter correcting through that caster, from a map file
/// and a configuration file. Feed `localizer()` odometry, inclinations,
/// scans and clouds; read its estimate.
///
/// ```cpp
/// auto loc = incline::mapping::MapLocalizer::from_files("map.yaml", "localizer.yaml");
/// loc.localizer().add_odometry({stamp_s, odom_to_base});
/// loc.localizer().add_scan(scan, base_to_laser);
/// const incline::PoseEstimate e = loc.localizer().estimate();
/// ```

#include <filesystem>
#include <memory>

#include "incline/core/localizer.hpp"
#include "incline/mapping/map.hpp"
#include "incline/raycast/octree_ray_caster.hpp"

namespace incline::mapping {

/// A map, its caster and the localizer, kept alive together (the filter
/// holds references to the other two). Movable, not copyable.
class MapLocalizer {
 public:
  /// Loads `map_yaml` (the extended_map_server format, with its OctoMap)
  /// and `config_yaml` (localizer_config.hpp). Throws MapError or
  /// ConfigError naming the file, and what the constructor throws.
  static MapLocalizer from_files(const std::filesystem::path& map_yaml,
                                 const std::filesystem::path& config_yaml);

  /// Builds the caster `params.backend` names (map_casters.hpp) with
  /// `params.threads` over `map`, then the filter, its particles around
  /// `params.init_pose`. Throws std::invalid_argument for a null map, a map
  /// without an OctoMap, an unknown backend or invalid parameters.
  MapLocalizer(std::shared_ptr<const Map> map, LocalizerParams params);

  MapLocalizer(MapLocalizer&&) noexcept;
  MapLocalizer& operator=(MapLocalizer&&) noexcept;
  ~MapLocalizer();

  [[nodiscard]] Localizer& localizer() { return *localizer_; }
  [[nodiscard]] const Localizer& localizer() const { return *localizer_; }
  [[nodiscard]] const Map& map() const { return *map_; }
  [[nodiscard]] const raycast::OctreeRayCaster& caster() const { return *caster_; }

 private:
  std::shared_ptr<const Map> map_;
  std::unique_ptr<raycast::OctreeRayCaster> caster_;
  std::unique_ptr<Localizer> localizer_;
};

}  // namespace incline::mapping
