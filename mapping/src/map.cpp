#include "incline/mapping/map.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include <octomap/OcTree.h>
#include <yaml-cpp/yaml.h>

#include "incline/mapping/octree_io.hpp"
#include "incline/mapping/pgm.hpp"
#include "incline/raycast/octree_boxes.hpp"

namespace incline::mapping {
namespace {

namespace fs = std::filesystem;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

/// Typed access to a map YAML's keys; every error names the file and the key.
class YamlKeys {
 public:
  explicit YamlKeys(const fs::path& path) : path_(path) {
    try {
      root_ = YAML::LoadFile(path.string());
    } catch (const YAML::BadFile&) {
      throw MapError(path, "file not found or unreadable");
    } catch (const YAML::Exception& e) {
      throw MapError(path, std::string("invalid YAML: ") + e.what());
    }
    if (!root_.IsMap()) throw MapError(path, "not a map YAML (expected key: value pairs)");
    static const std::set<std::string> kKnown{
        "image",        "resolution", "origin",          "negate",         "occupied_thresh",
        "free_thresh",  "mode",       "elevation_image", "min_height",     "max_height",
        "octomap_file", "binary",     "wall_height",     "centroids_file", "levels_file"};
    std::set<std::string> seen;
    for (const auto& kv : root_) {
      if (!kv.first.IsScalar()) throw MapError(path, "a key that is not a name (a list or a map)");
      const auto key = kv.first.as<std::string>();
      if (kKnown.count(key) == 0) throw MapError(path, "unknown key '" + key + "'");
      // YAML readers differ on which of two copies wins: neither does here.
      if (!seen.insert(key).second) throw MapError(path, "key '" + key + "' is given twice");
    }
  }

  [[nodiscard]] bool has(const std::string& key) const { return static_cast<bool>(root_[key]); }

  template <class T>
  T get(const std::string& key) const {
    const YAML::Node node = root_[key];
    if (!node) throw MapError(path_, "missing key '" + key + "'");
    try {
      return node.as<T>();
    } catch (const YAML::Exception&) {
      throw MapError(path_, "key '" + key + "' has the wrong type");
    }
  }

  double number(const std::string& key) const {
    const auto v = get<double>(key);
    if (!std::isfinite(v)) throw MapError(path_, "key '" + key + "' must be finite");
    return v;
  }

  /// Nav2 accepts 0/1 and true/false for `negate` and `binary`.
  bool flag(const std::string& key) const {
    const YAML::Node node = root_[key];
    if (!node) throw MapError(path_, "missing key '" + key + "'");
    try {
      return node.as<bool>();
    } catch (const YAML::Exception&) {
    }
    try {
      const int v = node.as<int>();
      if (v == 0 || v == 1) return v == 1;
    } catch (const YAML::Exception&) {
    }
    throw MapError(path_, "key '" + key + "' must be 0, 1, true or false");
  }

  fs::path file(const std::string& key) const {
    const auto name = get<std::string>(key);
    if (name.empty()) throw MapError(path_, "key '" + key + "' is empty");
    const fs::path p(name);
    return p.is_absolute() ? p : path_.parent_path() / p;
  }

 private:
  fs::path path_;
  YAML::Node root_;
};

std::int8_t decode_occupancy(double shade, std::uint16_t raw, const MapSource& s) {
  const double occ = s.negate ? shade : 1.0 - shade;
  if (s.mode == "raw") return raw <= 100 ? static_cast<std::int8_t>(raw) : kUnknown;
  if (occ > s.occupied_thresh) return kOccupied;
  if (occ < s.free_thresh) return kFree;
  if (s.mode == "trinary") return kUnknown;
  // scale: between the thresholds, linearly onto 0..100
  const double v = std::rint((occ - s.free_thresh) / (s.occupied_thresh - s.free_thresh) * 100.0);
  return static_cast<std::int8_t>(std::clamp(v, 0.0, 100.0));
}

}  // namespace

Eigen::Vector2d GridGeometry::to_grid(double x_m, double y_m) const {
  const double dx = x_m - origin_x_m;
  const double dy = y_m - origin_y_m;
  if (origin_yaw_rad == 0.0) return {dx, dy};
  const double c = std::cos(origin_yaw_rad);
  const double s = std::sin(origin_yaw_rad);
  return {c * dx + s * dy, -s * dx + c * dy};
}

bool GridGeometry::cell_of(double x_m, double y_m, int& col, int& row) const {
  const Eigen::Vector2d g = to_grid(x_m, y_m);
  const double fc = std::floor(g.x() / resolution_m);
  const double fr = std::floor(g.y() / resolution_m);
  if (!(fc >= 0.0 && fc < width && fr >= 0.0 && fr < height)) return false;
  col = static_cast<int>(fc);
  row = static_cast<int>(fr);
  return true;
}

Eigen::Vector2d GridGeometry::cell_centre(int col, int row) const {
  const double gx = (col + 0.5) * resolution_m;
  const double gy = (row + 0.5) * resolution_m;
  const double c = std::cos(origin_yaw_rad);
  const double s = std::sin(origin_yaw_rad);
  return {origin_x_m + c * gx - s * gy, origin_y_m + s * gx + c * gy};
}

GroundHeight ElevationGrid::ground_at(double x_m, double y_m) const {
  int col = 0;
  int row = 0;
  if (!geometry.cell_of(x_m, y_m, col, row)) return {GroundStatus::kOffMap, kNaN};
  const std::size_t i = index(col, row);
  return {traversable(i) ? GroundStatus::kTraversable : GroundStatus::kNotTraversable,
          elevation_m[i]};
}

std::optional<Extent> ElevationGrid::extent() const {
  const GridGeometry& g = geometry;
  if (g.width <= 0 || g.height <= 0) return std::nullopt;
  const double w = g.width * g.resolution_m;
  const double h = g.height * g.resolution_m;
  const double c = std::cos(g.origin_yaw_rad);
  const double s = std::sin(g.origin_yaw_rad);
  Extent e{g.origin_x_m, g.origin_y_m, g.origin_x_m, g.origin_y_m};
  for (const auto& [u, v] : {std::pair{w, 0.0}, {0.0, h}, {w, h}}) {
    const double x = g.origin_x_m + c * u - s * v;
    const double y = g.origin_y_m + s * u + c * v;
    e.x_min = std::min(e.x_min, x);
    e.y_min = std::min(e.y_min, y);
    e.x_max = std::max(e.x_max, x);
    e.y_max = std::max(e.y_max, y);
  }
  return e;
}

namespace {

/// Whether a level with this occupancy and height is traversable (the
/// layers' rule, ElevationGrid::traversable).
bool traversable_level(std::int8_t occupancy, float z_m) {
  return occupancy >= 0 && occupancy < 50 && z_m == z_m;
}

/// The surface through the four cell centres around (x, y) (the square's
/// split as `splits_along_ae`), each cell's height from `level(i)`, the
/// nearest cell's first; where a corner is not traversable, or `same(here,
/// corner)` says it is on another level, the nearest cell's height.
template <typename Level, typename Same>
GroundHeight interpolated(const ElevationGrid& grid, double x_m, double y_m, const Level& level,
                          const Same& same) {
  const GridGeometry& geometry = grid.geometry;
  // The nearest cell, as ground_at finds it, from the one grid transform.
  const Eigen::Vector2d g = geometry.to_grid(x_m, y_m) / geometry.resolution_m;
  const double nc = std::floor(g.x());
  const double nr = std::floor(g.y());
  if (!(nc >= 0.0 && nc < geometry.width && nr >= 0.0 && nr < geometry.height)) {
    return {GroundStatus::kOffMap, kNaN};
  }
  GroundHeight here = level(grid.index(static_cast<int>(nc), static_cast<int>(nr)), kNaN);
  if (here.status != GroundStatus::kTraversable) return here;
  // The square between cell centres (c, r) .. (c + 1, r + 1) that holds the
  // point, and where in it the point lies (u, v in [0, 1]).
  const double fc = std::floor(g.x() - 0.5);
  const double fr = std::floor(g.y() - 0.5);
  if (!(fc >= 0.0 && fc + 1.0 < geometry.width && fr >= 0.0 && fr + 1.0 < geometry.height)) {
    return here;
  }
  const auto c = static_cast<int>(fc);
  const auto r = static_cast<int>(fr);
  const double u = g.x() - 0.5 - fc;
  const double v = g.y() - 0.5 - fr;
  const double z_here = here.z_m;
  const GroundHeight a = level(grid.index(c, r), z_here);
  const GroundHeight b = level(grid.index(c + 1, r), z_here);
  const GroundHeight e = level(grid.index(c + 1, r + 1), z_here);
  const GroundHeight d = level(grid.index(c, r + 1), z_here);
  for (const GroundHeight& corner : {a, b, e, d}) {
    if (corner.status != GroundStatus::kTraversable || !same(here, corner)) return here;
  }
  const bool split_ae = splits_along_ae(a.z_m, b.z_m, e.z_m, d.z_m);
  const double za = a.z_m;
  const double zb = b.z_m;
  const double ze = e.z_m;
  const double zd = d.z_m;
  double z = 0.0;
  if (split_ae) {
    z = u >= v ? za + u * (zb - za) + v * (ze - zb) : za + v * (zd - za) + u * (ze - zd);
  } else {  // split along b-d
    z = u + v <= 1.0 ? za + u * (zb - za) + v * (zd - za)
                     : ze + (1.0 - u) * (zd - ze) + (1.0 - v) * (zb - ze);
  }
  here.z_m = static_cast<float>(z);
  return here;
}

}  // namespace

GroundHeight ElevationGrid::surface_at(double x_m, double y_m) const {
  const auto first = [&](std::size_t i, double) {
    return GroundHeight{traversable(i) ? GroundStatus::kTraversable : GroundStatus::kNotTraversable,
                        elevation_m[i]};
  };
  return interpolated(*this, x_m, y_m, first,
                      [](const GroundHeight&, const GroundHeight&) { return true; });
}

namespace {

/// Calls `f(GroundHeight)` for each level of cell i: its first, then the
/// others of `more_levels`.
template <typename F>
void for_each_level(const ElevationGrid& g, std::size_t i, const F& f) {
  f(GroundHeight{g.traversable(i) ? GroundStatus::kTraversable : GroundStatus::kNotTraversable,
                 g.elevation_m[i]});
  const auto [lo, hi] =
      std::equal_range(g.more_levels.begin(), g.more_levels.end(), GroundLevel{i},
                       [](const GroundLevel& l, const GroundLevel& r) { return l.cell < r.cell; });
  for (auto it = lo; it != hi; ++it) {
    f(GroundHeight{traversable_level(it->occupancy, it->z_m) ? GroundStatus::kTraversable
                                                             : GroundStatus::kNotTraversable,
                   it->z_m});
  }
}

}  // namespace

GroundHeight ElevationGrid::level_near(std::size_t i, double z_m) const {
  GroundHeight best{traversable(i) ? GroundStatus::kTraversable : GroundStatus::kNotTraversable,
                    elevation_m[i]};
  if (more_levels.empty() || std::isnan(z_m)) return best;
  // The first level wins a tie; an unknown one (NaN) none.
  double nearest = std::numeric_limits<double>::infinity();
  for_each_level(*this, i, [&](const GroundHeight& l) {
    const double d = std::abs(l.z_m - z_m);
    if (d < nearest) {
      nearest = d;
      best = l;
    }
  });
  return best;
}

GroundHeight ElevationGrid::ground_near(double x_m, double y_m, double z_m) const {
  int col = 0;
  int row = 0;
  if (!geometry.cell_of(x_m, y_m, col, row)) return {GroundStatus::kOffMap, kNaN};
  return level_near(index(col, row), z_m);
}

GroundHeight ElevationGrid::surface_near(double x_m, double y_m, double z_m) const {
  if (more_levels.empty()) return surface_at(x_m, y_m);
  // The centre cell's level nearest to z_m, the corners' nearest to it.
  const auto level = [&](std::size_t i, double z_here) {
    return level_near(i, std::isnan(z_here) ? z_m : z_here);
  };
  return interpolated(*this, x_m, y_m, level, [](const GroundHeight& h, const GroundHeight& c) {
    return std::abs(h.z_m - c.z_m) <= kSameLevel_m;
  });
}

std::vector<GroundHeight> ElevationGrid::levels_at(double x_m, double y_m) const {
  int col = 0;
  int row = 0;
  if (!geometry.cell_of(x_m, y_m, col, row)) return {};
  std::vector<GroundHeight> out;
  for_each_level(*this, index(col, row), [&](const GroundHeight& l) { out.push_back(l); });
  // Lowest first; an unknown first level (NaN) last.
  std::stable_sort(out.begin(), out.end(), [](const GroundHeight& a, const GroundHeight& b) {
    return std::isnan(b.z_m) ? !std::isnan(a.z_m) : a.z_m < b.z_m;
  });
  return out;
}

Map load_map(const fs::path& yaml_path, const MapLoadOptions& options) {
  const YamlKeys keys(yaml_path);
  Map map;
  MapSource& s = map.source;
  s.yaml = yaml_path;
  GridGeometry& g = map.grid.geometry;
  g.resolution_m = keys.number("resolution");
  if (!plausible_resolution(g.resolution_m)) {
    throw MapError(yaml_path, "key 'resolution': " + implausible_resolution(g.resolution_m));
  }
  const auto origin = keys.get<std::vector<double>>("origin");
  if (origin.size() != 3 ||
      !std::all_of(origin.begin(), origin.end(), [](double v) { return std::isfinite(v); })) {
    throw MapError(yaml_path, "key 'origin' must be [x, y, yaw] (three finite numbers)");
  }
  // Plausibility: UTM coordinates reach 1e7 m; a yaw is an angle.
  if (!(std::abs(origin[0]) <= 1e8 && std::abs(origin[1]) <= 1e8 && std::abs(origin[2]) <= 1e3)) {
    throw MapError(yaml_path,
                   "key 'origin': x and y must be within +-1e8 m and the yaw within "
                   "+-1000 rad");
  }
  g.origin_x_m = origin[0];
  g.origin_y_m = origin[1];
  g.origin_yaw_rad = origin[2];
  s.negate = keys.flag("negate");
  s.occupied_thresh = keys.number("occupied_thresh");
  s.free_thresh = keys.number("free_thresh");
  if (!(s.free_thresh >= 0.0 && s.free_thresh < s.occupied_thresh && s.occupied_thresh <= 1.0)) {
    throw MapError(yaml_path, "need 0 <= free_thresh < occupied_thresh <= 1");
  }
  if (keys.has("mode")) s.mode = keys.get<std::string>("mode");
  if (s.mode != "trinary" && s.mode != "scale" && s.mode != "raw") {
    throw MapError(yaml_path, "key 'mode' must be trinary, scale or raw (got '" + s.mode + "')");
  }

  const fs::path image_path = keys.file("image");
  const GrayImage image = read_pgm(image_path);
  g.width = image.width;
  g.height = image.height;
  ElevationGrid& grid = map.grid;
  grid.occupancy.resize(g.cells());
  grid.elevation_m.assign(g.cells(), 0.0F);  // upstream: 0 without an elevation image
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      const std::uint16_t px = image.at(c, r);
      grid.occupancy[grid.index(c, image.height - 1 - r)] =
          decode_occupancy(static_cast<double>(px) / image.max_value, px, s);
    }
  }

  if (keys.has("elevation_image")) {
    s.has_elevation = true;
    s.min_height_m = keys.number("min_height");
    s.max_height_m = keys.number("max_height");
    if (s.min_height_m > s.max_height_m) {
      throw MapError(yaml_path, "'min_height' (" + std::to_string(s.min_height_m) +
                                    ") is above 'max_height' (" + std::to_string(s.max_height_m) +
                                    ")");
    }
    const fs::path ele_path = keys.file("elevation_image");
    const GrayImage ele = read_pgm(ele_path);
    if (ele.width != image.width || ele.height != image.height) {
      throw MapError(ele_path, "elevation image is " + std::to_string(ele.width) + "x" +
                                   std::to_string(ele.height) + " but " + image_path.string() +
                                   " is " + std::to_string(image.width) + "x" +
                                   std::to_string(image.height));
    }
    for (int r = 0; r < ele.height; ++r) {
      for (int c = 0; c < ele.width; ++c) {
        const double v = static_cast<double>(ele.at(c, r)) / ele.max_value;
        const double occ = s.negate ? v : 1.0 - v;
        grid.elevation_m[grid.index(c, ele.height - 1 - r)] =
            static_cast<float>(s.min_height_m + occ * (s.max_height_m - s.min_height_m));
      }
    }
  } else if (keys.has("min_height") || keys.has("max_height")) {
    throw MapError(yaml_path, "'min_height'/'max_height' given without 'elevation_image'");
  }
  if (keys.has("levels_file")) {
    if (!keys.has("elevation_image")) {
      throw MapError(yaml_path, "'levels_file' needs an elevation_image");
    }
    grid.more_levels = load_levels(keys.file("levels_file"), g);
  }

  if (keys.has("octomap_file")) {
    if (keys.has("binary")) s.binary_octomap = keys.flag("binary");
    if (options.octomap) {
      const fs::path octo = keys.file("octomap_file");
      std::error_code ec;
      if (!fs::exists(octo, ec)) {
        throw MapError(yaml_path, "its octomap_file '" + octo.string() + "' does not exist");
      }
      map.octree = load_octree(octo);
      // One resolution for both: the grid's cells and the voxels are the
      // same columns (the ground under a wall, the terrain caster's surface).
      const double res = map.octree->getResolution();
      if (std::abs(res - g.resolution_m) > 1e-6 * g.resolution_m) {
        throw MapError(yaml_path, "key 'resolution' is " + std::to_string(g.resolution_m) +
                                      " m but its octomap_file '" + octo.filename().string() +
                                      "' is at " + std::to_string(res) +
                                      " m: the grid and the OctoMap must share one resolution");
      }
    }
    if (keys.has("wall_height")) {
      throw MapError(yaml_path, "'wall_height' is for maps without an octomap_file");
    }
    if (keys.has("centroids_file") && options.octomap) {
      const fs::path file = keys.file("centroids_file");
      std::error_code ec;
      if (!fs::exists(file, ec)) {
        throw MapError(yaml_path, "its centroids_file '" + file.string() + "' does not exist");
      }
      map.centroids = std::make_shared<const raycast::VoxelCentroids>(
          load_centroids(file, map.octree->getResolution()));
    }
  } else if (keys.has("centroids_file")) {
    throw MapError(yaml_path, "'centroids_file' needs an octomap_file");
  } else if (keys.has("elevation_image")) {
    if (keys.has("wall_height")) {
      throw MapError(yaml_path, "'wall_height' is for Nav2 maps (no elevation_image)");
    }
  } else {
    // A Nav2 map: occupancy alone. The floor is at z 0 and each occupied
    // cell a wall from it up to wall_height.
    s.wall_height_m = keys.has("wall_height") ? keys.number("wall_height") : options.wall_height_m;
    if (!(s.wall_height_m >= 0.0 && s.wall_height_m <= 1000.0)) {
      throw MapError(yaml_path, "key 'wall_height' must be in [0, 1000] m");
    }
    if (options.octomap && s.wall_height_m > 0.0) {
      try {
        map.octree = extruded_walls(grid, s.wall_height_m);
      } catch (const std::invalid_argument& e) {
        throw MapError(yaml_path,
                       std::string("key 'wall_height': cannot extrude the walls: ") + e.what());
      }
    }
  }
  return map;
}

std::shared_ptr<octomap::OcTree> extruded_walls(const ElevationGrid& grid, double height_m) {
  const GridGeometry& g = grid.geometry;
  // At most 2^24 wall voxels, checked before any is made: OctoMap keeps a
  // node per voxel until it prunes, about 45 bytes each, and a 4 MB PGM of
  // occupied cells at 0.05 m with 1.6 m walls took over 5.7 GB before this
  // bound (2^24: under 1 GB).
  constexpr std::size_t kMaxWallVoxels = std::size_t{1} << 24U;
  std::size_t cells = 0;
  for (const std::int8_t v : grid.occupancy) cells += v >= 50 ? 1 : 0;
  const double voxels = static_cast<double>(cells) * std::ceil(height_m / g.resolution_m);
  if (voxels > static_cast<double>(kMaxWallVoxels)) {
    throw std::invalid_argument(
        std::to_string(cells) + " occupied cells " + std::to_string(height_m) + " m tall make " +
        std::to_string(static_cast<std::size_t>(voxels)) + " wall voxels, over the limit of " +
        std::to_string(kMaxWallVoxels) + " (a lower wall_height or a coarser map)");
  }
  auto tree = std::make_shared<octomap::OcTree>(g.resolution_m);
  // One box per occupied cell (its centre's voxel column): a rotated grid's
  // cells do not line up with the axis-aligned voxels.
  const double half = 0.5 * g.resolution_m;
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      if (grid.occupancy[grid.index(c, r)] < 50) continue;
      const Eigen::Vector2d p = g.cell_centre(c, r);
      // OctoMap's own check casts to int first (undefined past 2^31 voxels),
      // so the range is checked here: 16-bit keys, +-32768 voxels.
      const double reach = 32767.0 * g.resolution_m;
      octomap::OcTreeKey key;
      if (!(std::abs(p.x()) < reach && std::abs(p.y()) < reach) ||
          !tree->coordToKeyChecked(p.x(), p.y(), 0.0, key)) {
        throw std::invalid_argument("an occupied cell at (" + std::to_string(p.x()) + ", " +
                                    std::to_string(p.y()) +
                                    ") is beyond the OctoMap's reach at this resolution (+-" +
                                    std::to_string(32768.0 * g.resolution_m) + " m)");
      }
      const octomap::point3d centre = tree->keyToCoord(key);
      raycast::add_box(*tree, Eigen::Vector3d(centre.x() - half, centre.y() - half, 0.0),
                       Eigen::Vector3d(centre.x() + half, centre.y() + half, height_m));
    }
  }
  raycast::finish_tree(*tree);
  return tree;
}

void save_map(const Map& map, const fs::path& yaml_path) {
  const ElevationGrid& grid = map.grid;
  const GridGeometry& g = grid.geometry;
  const std::string stem = yaml_path.stem().string();
  const fs::path dir = yaml_path.parent_path();
  const std::string image_name = stem + ".pgm";
  const std::string ele_name = stem + "_ele.pgm";
  const std::string octo_name = stem + (map.source.binary_octomap ? "_octo.bt" : "_octo.ot");

  float zmin = std::numeric_limits<float>::infinity();
  float zmax = -zmin;
  for (const float z : grid.elevation_m) {
    if (std::isfinite(z)) {
      zmin = std::min(zmin, z);
      zmax = std::max(zmax, z);
    }
  }
  if (!(zmin <= zmax)) zmin = zmax = 0.0F;
  const double span = static_cast<double>(zmax) - zmin;
  // Eight bits, as upstream writes, while they step at most a centimetre;
  // sixteen beyond (hilly or large maps: 11 m of relief would step 4.5 cm).
  constexpr double kMaxStep8BitM = 0.01;
  const int ele_max = span / 255.0 > kMaxStep8BitM ? 65535 : 255;
  GrayImage occ{g.width, g.height, 255, std::vector<std::uint16_t>(g.cells())};
  GrayImage ele{g.width, g.height, ele_max, std::vector<std::uint16_t>(g.cells())};
  for (int r = 0; r < g.height; ++r) {
    for (int c = 0; c < g.width; ++c) {
      const std::size_t i = grid.index(c, r);
      const std::size_t px = static_cast<std::size_t>(g.height - 1 - r) * g.width + c;
      const std::int8_t o = grid.occupancy[i];
      occ.pixels[px] = o == kUnknown ? 205 : (o >= 50 ? 0 : 254);
      const float z = grid.elevation_m[i];
      // z = min + (1 - v) (max - min), so v = 1 - (z - min) / (max - min).
      const double v = span > 0.0 && std::isfinite(z) ? 1.0 - (z - zmin) / span : 1.0;
      ele.pixels[px] = static_cast<std::uint16_t>(std::lround(std::clamp(v, 0.0, 1.0) * ele_max));
    }
  }
  // A Nav2 map (walls made from its occupancy) saves as one: the walls are
  // made again when it loads.
  const bool nav2 = map.source.wall_height_m > 0.0 && !map.source.has_elevation;
  write_pgm(dir / image_name, occ);
  if (!nav2) write_pgm(dir / ele_name, ele);
  if (map.octree && !nav2) {
    const fs::path octo = dir / octo_name;
    const bool ok = map.source.binary_octomap ? map.octree->writeBinaryConst(octo.string())
                                              : map.octree->write(octo.string());
    if (!ok) throw MapError(octo, "cannot write the OctoMap");
  }
  std::ofstream out(yaml_path);
  if (!out) throw MapError(yaml_path, "cannot open for writing");
  out.precision(9);
  out << "image: " << image_name << "\n"
      << "mode: trinary\n"
      << "resolution: " << g.resolution_m << "\n"
      << "origin: [" << g.origin_x_m << ", " << g.origin_y_m << ", " << g.origin_yaw_rad << "]\n"
      << "negate: 0\n"
      << "occupied_thresh: 0.65\n"
      // 205 decodes to occupancy 0.196, just above this: unknown stays unknown.
      << "free_thresh: 0.196\n";
  if (nav2) {
    out << "#  incline: occupied cells are walls from z 0 to this height (m)\n"
        << "wall_height: " << map.source.wall_height_m << "\n";
    if (!out) throw MapError(yaml_path, "write failed");
    return;
  }
  out << "#  elevation layer\n"
      << "elevation_image: " << ele_name << "\n"
      << "min_height: " << zmin << "\n"
      << "max_height: " << zmax << "\n";
  if (!grid.more_levels.empty()) {
    const std::string name = stem + "_levels.csv";
    save_levels(grid, dir / name);
    out << "#  incline: the cells' other ground levels (a deck over a road)\n"
        << "levels_file: " << name << "\n";
  }
  if (map.octree) {
    out << "#  octomap\n"
        << "octomap_file: " << octo_name << "\n"
        << "binary: " << (map.source.binary_octomap ? "true" : "false") << "\n";
    if (map.centroids) {
      const std::string name = stem + "_centroids.bin";
      save_centroids(*map.centroids, map.octree->getResolution(), dir / name);
      out << "#  incline: where the surface lies in each voxel\n"
          << "centroids_file: " << name << "\n";
    }
  }
  if (!out) throw MapError(yaml_path, "write failed");
}

namespace {

constexpr char kCentroidsMagic[8] = {'I', 'N', 'C', 'C', 'E', 'N', 'T', '1'};
constexpr std::size_t kCentroidsHeader = 24;  // magic, resolution, count
constexpr std::size_t kCentroidBytes = 11;    // key, 3 fractions

}  // namespace

void save_levels(const ElevationGrid& grid, const fs::path& path) {
  std::ofstream out(path);
  if (!out) throw MapError(path, "cannot open for writing");
  out.precision(9);
  out << "col,row,z,occupancy\n";
  const auto width = static_cast<std::size_t>(grid.geometry.width);
  for (const GroundLevel& l : grid.more_levels) {
    out << l.cell % width << ',' << l.cell / width << ',' << l.z_m << ','
        << static_cast<int>(l.occupancy) << '\n';
  }
  if (!out) throw MapError(path, "write failed");
}

std::vector<GroundLevel> load_levels(const fs::path& path, const GridGeometry& geometry) {
  std::error_code ec;
  const auto bytes = fs::file_size(path, ec);
  if (ec) throw MapError(path, "levels file not found or unreadable");
  std::ifstream in(path);
  if (!in) throw MapError(path, "levels file not found or unreadable");
  std::string line;
  if (!std::getline(in, line) || line != "col,row,z,occupancy") {
    throw MapError(path, "line 1: expected the header 'col,row,z,occupancy'");
  }
  // A row is 8 bytes at least ("0,0,0,0\n"): the count is bounded by the
  // file's size before anything is kept, and by the cells it may describe.
  constexpr std::size_t kMaxLevelsPerCell = 16;
  const std::size_t most = std::min<std::size_t>(static_cast<std::size_t>(bytes) / 8,
                                                 kMaxLevelsPerCell * geometry.cells());
  std::vector<GroundLevel> levels;
  std::size_t number = 1;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty()) continue;
    const std::string where = "line " + std::to_string(number) + ": ";
    if (levels.size() == most) {
      throw MapError(path, where + "more levels than " + std::to_string(kMaxLevelsPerCell) +
                               " per cell of the grid");
    }
    std::istringstream row_in(line);
    long long col = 0;
    long long row = 0;
    double z = 0.0;
    int occupancy = 0;
    char c1 = 0, c2 = 0, c3 = 0;
    if (!(row_in >> col >> c1 >> row >> c2 >> z >> c3 >> occupancy) || c1 != ',' || c2 != ',' ||
        c3 != ',' || !(row_in >> std::ws).eof()) {
      throw MapError(path, where + "expected col,row,z,occupancy (integers, a number, an integer)");
    }
    if (col < 0 || row < 0 || col >= geometry.width || row >= geometry.height) {
      throw MapError(path, where + "cell (" + std::to_string(col) + ", " + std::to_string(row) +
                               ") is off the " + std::to_string(geometry.width) + "x" +
                               std::to_string(geometry.height) + " grid");
    }
    // The elevation layer's own plausibility: within 1e5 m of the datum.
    if (!(std::abs(z) <= 1e5)) {
      throw MapError(path, where + "z must be a finite height within +-1e5 m");
    }
    if (occupancy < -1 || occupancy > 100) {
      throw MapError(path, where + "occupancy must be -1 (unknown) to 100");
    }
    levels.push_back({static_cast<std::size_t>(row) * static_cast<std::size_t>(geometry.width) +
                          static_cast<std::size_t>(col),
                      static_cast<float>(z), static_cast<std::int8_t>(occupancy)});
  }
  if (in.bad()) throw MapError(path, "read failed");
  std::sort(levels.begin(), levels.end(), [](const GroundLevel& a, const GroundLevel& b) {
    return a.cell != b.cell ? a.cell < b.cell : a.z_m < b.z_m;
  });
  return levels;
}

void save_centroids(const raycast::VoxelCentroids& centroids, double resolution_m,
                    const fs::path& path) {
  static_assert(std::endian::native == std::endian::little, "the format is little-endian");
  std::ofstream out(path, std::ios::binary);
  if (!out) throw MapError(path, "cannot open for writing");
  const std::uint64_t count = centroids.size();
  out.write(kCentroidsMagic, sizeof kCentroidsMagic);
  out.write(reinterpret_cast<const char*>(&resolution_m), sizeof resolution_m);
  out.write(reinterpret_cast<const char*>(&count), sizeof count);
  for (const raycast::VoxelCentroids::Entry& e : centroids.entries()) {
    out.write(reinterpret_cast<const char*>(&e.key), sizeof e.key);
    out.write(reinterpret_cast<const char*>(e.fraction.data()), 3);
  }
  if (!out) throw MapError(path, "write failed");
}

raycast::VoxelCentroids load_centroids(const fs::path& path, double resolution_m) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw MapError(path, "cannot open");
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw MapError(path, "cannot read its size");
  char magic[8] = {};
  double res = 0.0;
  std::uint64_t count = 0;
  in.read(magic, sizeof magic);
  in.read(reinterpret_cast<char*>(&res), sizeof res);
  in.read(reinterpret_cast<char*>(&count), sizeof count);
  if (!in || !std::equal(magic, magic + 8, kCentroidsMagic)) {
    throw MapError(path, "not a centroids file (expected the header 'INCCENT1')");
  }
  if (!(std::abs(res - resolution_m) <= 1e-6 * resolution_m)) {
    throw MapError(path, "its resolution " + std::to_string(res) + " m is not the OctoMap's " +
                             std::to_string(resolution_m) + " m");
  }
  // The count against the bytes there before anything is allocated.
  if (count > (size - kCentroidsHeader) / kCentroidBytes ||
      size - kCentroidsHeader != count * kCentroidBytes) {
    throw MapError(path, "declares " + std::to_string(count) + " voxels, but its " +
                             std::to_string(size) + " bytes hold " +
                             std::to_string((size - kCentroidsHeader) / kCentroidBytes) +
                             " (truncated or corrupt)");
  }
  std::vector<raycast::VoxelCentroids::Entry> entries(count);
  for (std::uint64_t i = 0; i < count; ++i) {
    raycast::VoxelCentroids::Entry& e = entries[i];
    in.read(reinterpret_cast<char*>(&e.key), sizeof e.key);
    in.read(reinterpret_cast<char*>(e.fraction.data()), 3);
    if (!in) throw MapError(path, "truncated at voxel " + std::to_string(i));
    if (i > 0 && !(e.key > entries[i - 1].key)) {
      throw MapError(path, "voxel " + std::to_string(i) +
                               " is not after the one before it "
                               "(keys must ascend)");
    }
    if ((e.key >> 48U) != 0U || e.fraction[0] > 254 || e.fraction[1] > 254 || e.fraction[2] > 254) {
      throw MapError(path, "voxel " + std::to_string(i) +
                               " is corrupt (a key past 48 bits or "
                               "a fraction past 254)");
    }
  }
  return raycast::VoxelCentroids(std::move(entries));
}

MapInfo map_info(const Map& map) {
  MapInfo info;
  const ElevationGrid& grid = map.grid;
  info.geometry = grid.geometry;
  float zmin = std::numeric_limits<float>::infinity();
  float zmax = -std::numeric_limits<float>::infinity();
  for (std::size_t i = 0; i < grid.geometry.cells(); ++i) {
    info.traversable_cells += grid.traversable(i) ? 1 : 0;
    info.occupied_cells += grid.occupancy[i] >= 50 ? 1 : 0;
    info.unknown_cells += grid.occupancy[i] == kUnknown ? 1 : 0;
    if (std::isfinite(grid.elevation_m[i])) {
      zmin = std::min(zmin, grid.elevation_m[i]);
      zmax = std::max(zmax, grid.elevation_m[i]);
    }
  }
  info.elevation_min_m = zmin <= zmax ? zmin : kNaN;
  info.elevation_max_m = zmin <= zmax ? zmax : kNaN;
  const double cell = grid.geometry.resolution_m;
  info.traversable_area_m2 = static_cast<double>(info.traversable_cells) * cell * cell;
  info.more_levels = grid.more_levels.size();
  for (const GroundLevel& l : grid.more_levels) {
    info.more_levels_traversable += l.occupancy >= 0 && l.occupancy < 50 ? 1 : 0;
  }
  info.grid_memory_bytes = grid.geometry.cells() * (sizeof(float) + sizeof(std::int8_t)) +
                           grid.more_levels.size() * sizeof(GroundLevel);
  if (map.octree) {
    info.has_octomap = true;
    info.octomap_resolution_m = map.octree->getResolution();
    info.octomap_nodes = map.octree->size();
    for (auto it = map.octree->begin_leafs(); it != map.octree->end_leafs(); ++it) {
      ++info.octomap_leaves;
      info.octomap_occupied_leaves += map.octree->isNodeOccupied(*it) ? 1 : 0;
    }
    info.octomap_memory_bytes = map.octree->memoryUsage();
  }
  info.centroids = map.centroids ? map.centroids->size() : 0;
  return info;
}

}  // namespace incline::mapping
