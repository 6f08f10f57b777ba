#pragma once
/// \file
/// The localizer's map: an OctoMap (what is occupied in 3D) plus an elevation
/// grid (where the ground is), read from and written to the
/// extended_map_server format (a Nav2 map YAML with `elevation_image`,
/// `min_height`, `max_height`, `octomap_file` and `binary`).

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "incline/core/elevation_map.hpp"
#include "incline/raycast/voxel_centroids.hpp"

namespace octomap {
class OcTree;
}

namespace incline::mapping {

/// Where the cells of a grid lie in the map frame.
struct GridGeometry {
  double resolution_m{0.1};  ///< cell side
  double origin_x_m{0.0};    ///< the lower-left corner of cell (0, 0)
  double origin_y_m{0.0};
  double origin_yaw_rad{0.0};  ///< rotation of the grid about its origin (Nav2 `origin[2]`)
  int width{0};                ///< cells along x
  int height{0};               ///< cells along y

  /// The cell (col, row) containing (x, y), row 0 at the lowest y (the image's
  /// bottom row); false when (x, y) is off the grid. Any origin works.
  [[nodiscard]] bool cell_of(double x_m, double y_m, int& col, int& row) const;
  /// (x, y) in the grid's own frame: metres from the origin along its rows
  /// and columns.
  [[nodiscard]] Eigen::Vector2d to_grid(double x_m, double y_m) const;
  /// Centre of cell (col, row) in the map frame.
  [[nodiscard]] Eigen::Vector2d cell_centre(int col, int row) const;
  [[nodiscard]] std::size_t cells() const {
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
};

/// Occupancy values, as in a Nav2 OccupancyGrid.
inline constexpr std::int8_t kFree = 0;
inline constexpr std::int8_t kOccupied = 100;
inline constexpr std::int8_t kUnknown = -1;

/// One more ground level of a cell, beside its first (`elevation_m`,
/// `occupancy`): a deck over a road, a ramp over a passage.
struct GroundLevel {
  std::size_t cell{0};           ///< index into the layers
  float z_m{0.0F};               ///< ground height, finite
  std::int8_t occupancy{kFree};  ///< as the `occupancy` layer's values
  friend bool operator==(const GroundLevel&, const GroundLevel&) = default;
};

/// The 2.5D layers: ground elevation and occupancy, one value per cell,
/// row-major with row 0 at the lowest y; and, where the ground has several
/// levels at one (x, y), the others in `more_levels`.
class ElevationGrid final : public ElevationMap {
 public:
  GridGeometry geometry;
  std::vector<float> elevation_m;      ///< ground height; NaN where unknown
  std::vector<std::int8_t> occupancy;  ///< kFree, kOccupied, kUnknown, or 1..99 (scale mode)
  /// The cells' other levels, sorted by cell, then height; empty for a map
  /// of one level (then every answer is the layers').
  std::vector<GroundLevel> more_levels;

  /// Index of cell (col, row) in the layers.
  [[nodiscard]] std::size_t index(int col, int row) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(geometry.width) +
           static_cast<std::size_t>(col);
  }
  /// Traversable: known ground whose occupancy is below 50.
  [[nodiscard]] bool traversable(std::size_t i) const {
    return occupancy[i] >= 0 && occupancy[i] < 50 && elevation_m[i] == elevation_m[i];
  }
  /// The first level of the cell under (x, y) (the layers').
  [[nodiscard]] GroundHeight ground_at(double x_m, double y_m) const override;
  /// The level of the cell under (x, y) nearest in height to z_m.
  [[nodiscard]] GroundHeight ground_near(double x_m, double y_m, double z_m) const override;
  /// `surface_at` on that level: the four cell centres around (x, y) each
  /// on their level nearest to it, interpolated where all four are
  /// traversable and within `kSameLevel_m` of it.
  [[nodiscard]] GroundHeight surface_near(double x_m, double y_m, double z_m) const override;
  [[nodiscard]] std::vector<GroundHeight> levels_at(double x_m, double y_m) const override;
  /// Cell i's level nearest in height to z_m (its first when it has one).
  [[nodiscard]] GroundHeight level_near(std::size_t i, double z_m) const;
  /// Levels of neighbouring cells further apart in height than this are
  /// different levels to `surface_near`.
  static constexpr double kSameLevel_m = 0.5;
  /// The nearest cell's status; the height on the surface `ground_surface`
  /// triangulates (between the four cell centres around (x, y), split along
  /// the same diagonal), where those four cells are traversable; elsewhere
  /// the nearest cell's height.
  [[nodiscard]] GroundHeight surface_at(double x_m, double y_m) const override;
  /// The bounding box of the grid's four corners (an empty grid: nothing).
  [[nodiscard]] std::optional<Extent> extent() const override;
};

/// How a square of four ground cell centres a (c, r), b (c + 1, r),
/// e (c + 1, r + 1), d (c, r + 1) is cut into two triangles: along a-e when
/// that diagonal rises less than b-d and the two cuts differ by more than a
/// millimetre (at the square's centre they differ by half the twist
/// |za + ze - zb - zd|); else along b-d, the cut of Embree's grid geometry,
/// so that smooth ground goes into grids (raycast/surface.hpp).
/// `terrain_surface` and `ElevationGrid::surface_at` both follow it.
[[nodiscard]] inline bool splits_along_ae(float za, float zb, float ze, float zd) {
  constexpr float kTwistM = 0.002F;
  return std::abs(za - ze) < std::abs(zb - zd) && std::abs(za + ze - zb - zd) > kTwistM;
}

/// What a map YAML said, kept so that a map saves back as it came.
struct MapSource {
  std::filesystem::path yaml;   ///< the file it was read from
  std::string mode{"trinary"};  ///< occupancy image mode: trinary, scale or raw
  bool negate{false};
  double occupied_thresh{0.65};
  double free_thresh{0.25};
  bool has_elevation{false};  ///< an `elevation_image` was given
  double min_height_m{0.0};
  double max_height_m{0.0};
  bool binary_octomap{false};
  /// A Nav2 map (no elevation_image, no octomap_file): the height of the
  /// walls its occupied cells became (0: none were made).
  double wall_height_m{0.0};
};

/// A map: the 2.5D layers and, when the YAML names one, the OctoMap.
struct Map {
  ElevationGrid grid;
  std::shared_ptr<const octomap::OcTree> octree;  ///< null without `octomap_file`
  MapSource source;
  /// Where the surface lies inside the OcTree's voxels (built from a mesh:
  /// build_map_from_mesh); the terrain caster puts its faces there. Null
  /// when unknown: a map read from files (not saved yet) or a point cloud.
  std::shared_ptr<const raycast::VoxelCentroids> centroids;
};

/// A map's voxel centroids (Map::centroids) as `save_map` writes them: the
/// 8 bytes "INCCENT1", the resolution (float64) and the count (uint64),
/// then per voxel its packed key (uint64) and 3 fraction bytes, keys
/// ascending, all little-endian. Throws MapError naming the file when it
/// cannot be written.
void save_centroids(const raycast::VoxelCentroids& centroids, double resolution_m,
                    const std::filesystem::path& path);
/// Reads what save_centroids wrote. Throws MapError naming the file when it
/// is missing, not such a file, truncated or longer than its count says
/// (checked before anything is allocated), at another resolution than
/// `resolution_m`, or its keys are not ascending or its fractions past 254.
raycast::VoxelCentroids load_centroids(const std::filesystem::path& path, double resolution_m);

/// A grid's other levels (ElevationGrid::more_levels) as `save_map` writes
/// them: a CSV with the header `col,row,z,occupancy`, one level a row.
/// Throws MapError naming the file when it cannot be written.
void save_levels(const ElevationGrid& grid, const std::filesystem::path& path);
/// Reads what save_levels wrote for a grid of `geometry`, sorted. Throws
/// MapError naming the file and line for a missing file, another header,
/// a malformed row, a cell off the grid, a height that is not finite or
/// past +-1e5 m, an occupancy outside -1..100, or more than 16 levels per
/// cell of the grid.
std::vector<GroundLevel> load_levels(const std::filesystem::path& path,
                                     const GridGeometry& geometry);

/// Options for `load_map`.
struct MapLoadOptions {
  /// Load the `octomap_file` too (off: the 2.5D layers only, e.g. for maps
  /// whose OctoMap is absent, as the paper's simple_uneven_house).
  bool octomap{true};
  /// A Nav2 map (occupancy alone: no `elevation_image`, no `octomap_file`)
  /// loads as flat ground at z 0 with each occupied cell a wall from 0 to
  /// this height (the YAML's `wall_height` key wins; 0: no walls, no OctoMap).
  double wall_height_m{2.0};
};

/// Loads a map YAML exactly as extended_map_server does: the occupancy image
/// by `mode` (trinary, scale, raw), `negate` and the thresholds; the
/// elevation image as z = min + (1 - v) (max - min), v the pixel brightness in
/// [0, 1] (v itself with `negate`); relative paths against the YAML's folder;
/// `.ot` or `.bt`. Throws MapError naming the file and the key for missing,
/// unknown or mistyped keys, missing or corrupt files, and layers whose sizes
/// disagree.
Map load_map(const std::filesystem::path& yaml_path, const MapLoadOptions& options = {});

/// The walls of a Nav2 map: an OcTree at the grid's resolution whose voxels
/// from z 0 up to `height_m` are occupied over every occupied cell (the
/// voxel column holding the cell's centre). Throws std::invalid_argument
/// when a cell is beyond the OctoMap's key range (+-32768 voxels).
std::shared_ptr<octomap::OcTree> extruded_walls(const ElevationGrid& grid, double height_m);

/// Writes `map` as `<yaml_path>` plus `<stem>.pgm`, `<stem>_ele.pgm` and
/// `<stem>_octo.ot` (`.bt` when `source.binary_octomap`), in the same format:
/// trinary occupancy (free 254, occupied 0, unknown 205) and the elevation
/// over its finite range, 8-bit while that steps at most 1 cm, else 16-bit.
/// A Nav2 map (`source.wall_height_m` > 0, no elevation) saves as a Nav2
/// map: `<stem>.pgm` and the YAML with its `wall_height`.
/// Throws MapError when a file cannot be written.
void save_map(const Map& map, const std::filesystem::path& yaml_path);

/// The facts `incline map info` reports.
struct MapInfo {
  GridGeometry geometry;
  float elevation_min_m{0.0F};  ///< over known cells; NaN when none is known
  float elevation_max_m{0.0F};
  std::size_t traversable_cells{0};
  double traversable_area_m2{0.0};
  std::size_t occupied_cells{0};  ///< occupancy >= 50
  std::size_t unknown_cells{0};
  std::size_t more_levels{0};              ///< levels beside the cells' first (several levels)
  std::size_t more_levels_traversable{0};  ///< of which traversable
  std::size_t grid_memory_bytes{0};
  bool has_octomap{false};
  double octomap_resolution_m{0.0};
  std::size_t octomap_nodes{0};
  std::size_t octomap_leaves{0};
  std::size_t octomap_occupied_leaves{0};
  std::size_t octomap_memory_bytes{0};
  std::size_t centroids{0};  ///< voxels whose surface centroid the map keeps (Map::centroids)
};

/// Counts the facts of `map` (one pass over the grid and the octree's leaves).
MapInfo map_info(const Map& map);

}  // namespace incline::mapping
