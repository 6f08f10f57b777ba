#include "incline/eval/auto_route.hpp"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "incline/core/random.hpp"
#include "incline/mapping/elevation_builder.hpp"
#include "incline/mapping/voxelise.hpp"

namespace incline::eval {
namespace {

constexpr int kZeroKey = 32768;  // OctoMap's key of coordinate 0
constexpr int kDc[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDr[8] = {0, 0, 1, -1, 1, -1, 1, -1};

/// The ground the route may use: flood-filled cells with room for the robot,
/// the largest connected piece of them, and which are under a roof.
struct Ground {
  mapping::ElevationGrid grid;
  std::vector<std::uint8_t> usable;   ///< in the largest piece with clearance
  std::vector<std::uint8_t> covered;  ///< something overhead
  std::vector<std::size_t> cells;     ///< the usable cells
};

mapping::ElevationGrid flood_fill(const mapping::OccupiedVoxels& voxels, const AutoRouteParams& p,
                                  const std::optional<Eigen::Vector2d>& seed_xy) {
  const double res = p.resolution_m;
  std::vector<Eigen::Vector2d> candidates;
  if (seed_xy) candidates.push_back(*seed_xy);
  // A 5 x 5 lattice over the occupied area, nearest its centre first.
  unsigned kx0 = 0xFFFFU;
  unsigned kx1 = 0;
  for (const std::uint64_t k : voxels.keys) {
    kx0 = std::min(kx0, mapping::OccupiedVoxels::kx(k));
    kx1 = std::max(kx1, mapping::OccupiedVoxels::kx(k));
  }
  const auto metric = [&](unsigned key) { return (static_cast<int>(key) - kZeroKey + 0.5) * res; };
  const double x0 = metric(kx0);
  const double x1 = metric(kx1);
  const double y0 = metric(mapping::OccupiedVoxels::ky(voxels.keys.front()));
  const double y1 = metric(mapping::OccupiedVoxels::ky(voxels.keys.back()));
  std::vector<Eigen::Vector2d> lattice;
  for (int i = 0; i < 5; ++i) {
    for (int j = 0; j < 5; ++j) {
      lattice.emplace_back(x0 + (x1 - x0) * (0.1 + 0.2 * i), y0 + (y1 - y0) * (0.1 + 0.2 * j));
    }
  }
  const Eigen::Vector2d centre(0.5 * (x0 + x1), 0.5 * (y0 + y1));
  std::stable_sort(lattice.begin(), lattice.end(), [&](const auto& a, const auto& b) {
    return (a - centre).squaredNorm() < (b - centre).squaredNorm();
  });
  candidates.insert(candidates.end(), lattice.begin(), lattice.end());
  const double area = (x1 - x0 + res) * (y1 - y0 + res);
  std::optional<mapping::ElevationGrid> best;
  double best_free = 0.0;
  for (const Eigen::Vector2d& c : candidates) {
    mapping::ElevationBuildParams ep;
    ep.seed_x_m = c.x();
    ep.seed_y_m = c.y();
    try {
      mapping::ElevationGrid g = mapping::build_elevation(voxels, ep);
      const double free_m2 =
          res * res *
          static_cast<double>(std::count(g.occupancy.begin(), g.occupancy.end(), mapping::kFree));
      if (free_m2 > best_free) {
        best_free = free_m2;
        best = std::move(g);
      }
      if (best_free >= 0.2 * area) break;  // a large ground: take it
    } catch (const std::invalid_argument&) {
      // no ground at this candidate: the next
    }
  }
  if (!best) throw std::invalid_argument("no ground to stand on was found");
  return std::move(*best);
}

Ground find_ground(const TriangleMesh& world, const AutoRouteParams& p,
                   const std::optional<Eigen::Vector2d>& seed_xy) {
  Ground out;
  {
    const mapping::OccupiedVoxels voxels = mapping::voxelise_triangles(world, p.resolution_m);
    out.grid = flood_fill(voxels, p, seed_xy);
    // Covered: an occupied voxel between roof_min and roof_max above the ground.
    const mapping::GridGeometry& g = out.grid.geometry;
    const int kc0 = static_cast<int>(std::lround(g.origin_x_m / g.resolution_m)) + kZeroKey;
    const int kr0 = static_cast<int>(std::lround(g.origin_y_m / g.resolution_m)) + kZeroKey;
    out.covered.assign(g.cells(), 0);
    for (const std::uint64_t k : voxels.keys) {
      const int c = static_cast<int>(mapping::OccupiedVoxels::kx(k)) - kc0;
      const int r = static_cast<int>(mapping::OccupiedVoxels::ky(k)) - kr0;
      if (c < 0 || r < 0 || c >= g.width || r >= g.height) continue;
      const std::size_t i = out.grid.index(c, r);
      if (out.grid.occupancy[i] != mapping::kFree) continue;
      const double z =
          (static_cast<int>(mapping::OccupiedVoxels::kz(k)) - kZeroKey + 0.5) * g.resolution_m;
      const double above = z - out.grid.elevation_m[i];
      if (above >= p.roof_min_m && above <= p.roof_max_m) out.covered[i] = 1;
    }
  }
  const mapping::GridGeometry& g = out.grid.geometry;
  const int w = g.width;
  const int h = g.height;
  // Distance to the nearest cell that is not free ground (or the border),
  // in cells: two chamfer passes (1, sqrt 2).
  constexpr float kInf = std::numeric_limits<float>::max();
  std::vector<float> dist(g.cells());
  for (std::size_t i = 0; i < dist.size(); ++i) {
    dist[i] = out.grid.occupancy[i] == mapping::kFree ? kInf : 0.0F;
  }
  const auto relax = [&](int c, int r, int dc, int dr, float step) {
    const int nc = c + dc;
    const int nr = r + dr;
    const float from =
        (nc < 0 || nr < 0 || nc >= w || nr >= h) ? 0.0F : dist[out.grid.index(nc, nr)];
    float& d = dist[out.grid.index(c, r)];
    if (from < kInf) d = std::min(d, from + step);
  };
  const float diag = std::sqrt(2.0F);
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      relax(c, r, -1, 0, 1.0F);
      relax(c, r, 0, -1, 1.0F);
      relax(c, r, -1, -1, diag);
      relax(c, r, 1, -1, diag);
    }
  }
  for (int r = h - 1; r >= 0; --r) {
    for (int c = w - 1; c >= 0; --c) {
      relax(c, r, 1, 0, 1.0F);
      relax(c, r, 0, 1, 1.0F);
      relax(c, r, 1, 1, diag);
      relax(c, r, -1, 1, diag);
    }
  }
  const auto room = static_cast<float>(p.clearance_m / g.resolution_m);
  std::vector<std::uint8_t> roomy(g.cells(), 0);
  for (std::size_t i = 0; i < dist.size(); ++i) roomy[i] = dist[i] >= room ? 1 : 0;
  std::vector<float>().swap(dist);
  // The largest 8-connected piece.
  std::vector<std::int32_t> label(g.cells(), -1);
  std::int32_t best_label = -1;
  std::size_t best_size = 0;
  std::int32_t next = 0;
  std::deque<std::size_t> queue;
  for (std::size_t s = 0; s < label.size(); ++s) {
    if (roomy[s] == 0 || label[s] >= 0) continue;
    std::size_t size = 0;
    label[s] = next;
    queue.push_back(s);
    while (!queue.empty()) {
      const std::size_t i = queue.front();
      queue.pop_front();
      ++size;
      const int c = static_cast<int>(i % static_cast<std::size_t>(w));
      const int r = static_cast<int>(i / static_cast<std::size_t>(w));
      for (int k = 0; k < 8; ++k) {
        const int nc = c + kDc[k];
        const int nr = r + kDr[k];
        if (nc < 0 || nr < 0 || nc >= w || nr >= h) continue;
        const std::size_t n = out.grid.index(nc, nr);
        if (roomy[n] == 0 || label[n] >= 0) continue;
        label[n] = next;
        queue.push_back(n);
      }
    }
    if (size > best_size) {
      best_size = size;
      best_label = next;
    }
    ++next;
  }
  if (best_label < 0) throw std::invalid_argument("no ground with room for the robot");
  out.usable.assign(g.cells(), 0);
  for (std::size_t i = 0; i < label.size(); ++i) {
    if (label[i] == best_label) {
      out.usable[i] = 1;
      out.cells.push_back(i);
    }
  }
  return out;
}

/// Whether the straight line between cells a and b stays on usable cells.
bool line_of_sight(const Ground& ground, std::size_t a, std::size_t b) {
  const auto w = static_cast<std::size_t>(ground.grid.geometry.width);
  const double ac = static_cast<double>(a % w);
  const double ar = static_cast<double>(a / w);
  const double bc = static_cast<double>(b % w);
  const double br = static_cast<double>(b / w);
  const int steps = static_cast<int>(std::ceil(2.0 * std::hypot(bc - ac, br - ar))) + 1;
  for (int s = 0; s <= steps; ++s) {
    const double t = static_cast<double>(s) / steps;
    const auto c = static_cast<std::size_t>(std::lround(ac + t * (bc - ac)));
    const auto r = static_cast<std::size_t>(std::lround(ar + t * (br - ar)));
    if (ground.usable[r * w + c] == 0) return false;
  }
  return true;
}

}  // namespace

std::optional<double> parse_auto_route(const std::string& route) {
  const std::string prefix = "auto:";
  if (route.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string rest = route.substr(prefix.size());
  std::size_t used = 0;
  double length = std::numeric_limits<double>::quiet_NaN();
  try {
    length = std::stod(rest, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (rest.empty() || used != rest.size() || !(length > 0.0 && length <= 100000.0)) {
    throw std::invalid_argument("route '" + route +
                                "': expected auto:LENGTH_M with LENGTH in (0, 100000] metres");
  }
  return length;
}

AutoRoute make_auto_route(const TriangleMesh& world, const AutoRouteParams& p,
                          const std::optional<Eigen::Vector2d>& seed_xy) {
  if (!(p.length_m > 0.0 && p.length_m <= 100000.0) || !(p.resolution_m > 0.0) ||
      !(p.clearance_m >= 0.0) || !(p.min_leg_m >= 0.0 && p.min_leg_m < p.max_leg_m)) {
    throw std::invalid_argument(
        "auto route: need a length in (0, 100000] m, resolution > 0, clearance >= 0 and "
        "0 <= min leg < max leg");
  }
  const Ground ground = find_ground(world, p, seed_xy);
  const mapping::GridGeometry& g = ground.grid.geometry;
  const auto w = static_cast<std::size_t>(g.width);
  const auto h = static_cast<std::size_t>(g.height);
  Rng rng(p.seed, 0x726f757465ULL);  // "route": a stream of its own
  const auto pick = [&](const std::vector<std::size_t>& from) {
    return from[std::min(from.size() - 1, static_cast<std::size_t>(
                                              rng.uniform() * static_cast<double>(from.size())))];
  };
  const auto centre = [&](std::size_t i) {
    return g.cell_centre(static_cast<int>(i % w), static_cast<int>(i / w));
  };
  std::size_t covered_cells = 0;
  for (const std::size_t i : ground.cells) covered_cells += ground.covered[i];
  // Indoor legs only where there is an indoor: a few square metres of it.
  const bool has_covered =
      static_cast<double>(covered_cells) * g.resolution_m * g.resolution_m >= 4.0;
  std::vector<std::size_t> open;
  for (const std::size_t i : ground.cells) {
    if (ground.covered[i] == 0) open.push_back(i);
  }
  std::size_t here = pick(open.empty() || p.start_anywhere ? ground.cells : open);
  std::vector<std::int32_t> steps(g.cells(), -1);
  std::vector<std::uint32_t> parent(g.cells(), 0);
  std::vector<std::size_t> touched;
  AutoRoute out;
  out.points.push_back(centre(here));
  if (p.start_anywhere) out.start_yaw_rad = rng.uniform(-std::numbers::pi, std::numbers::pi);
  bool indoor_next = has_covered;
  const auto max_steps = static_cast<std::int32_t>(p.max_leg_m / g.resolution_m);
  const auto min_steps = static_cast<std::int32_t>(p.min_leg_m / g.resolution_m);
  for (int leg = 0; out.length_m < p.length_m && leg < 100000; ++leg) {
    // Breadth-first over the usable ground, to max_leg.
    for (const std::size_t i : touched) steps[i] = -1;
    touched.clear();
    std::deque<std::size_t> queue{here};
    steps[here] = 0;
    touched.push_back(here);
    std::vector<std::size_t> wanted;
    std::vector<std::size_t> any;
    std::size_t farthest = here;
    while (!queue.empty()) {
      const std::size_t i = queue.front();
      queue.pop_front();
      if (steps[i] > steps[farthest]) farthest = i;
      if (steps[i] >= min_steps) {
        any.push_back(i);
        if ((ground.covered[i] != 0) == indoor_next) wanted.push_back(i);
      }
      if (steps[i] >= max_steps) continue;
      const auto c = static_cast<int>(i % w);
      const auto r = static_cast<int>(i / w);
      for (int k = 0; k < 8; ++k) {
        const int nc = c + kDc[k];
        const int nr = r + kDr[k];
        if (nc < 0 || nr < 0 || nc >= static_cast<int>(w) || nr >= static_cast<int>(h)) continue;
        const std::size_t n = static_cast<std::size_t>(nr) * w + static_cast<std::size_t>(nc);
        if (ground.usable[n] == 0 || steps[n] >= 0) continue;
        steps[n] = steps[i] + 1;
        parent[n] = static_cast<std::uint32_t>(i);
        touched.push_back(n);
        queue.push_back(n);
      }
    }
    const std::size_t target = !wanted.empty() ? pick(wanted) : !any.empty() ? pick(any) : farthest;
    if (target == here) break;  // a single cell of ground: nowhere to go
    std::vector<std::size_t> path{target};
    while (path.back() != here) path.push_back(parent[path.back()]);
    std::reverse(path.begin(), path.end());
    // Straight segments that keep to usable ground.
    std::size_t from = 0;
    while (from + 1 < path.size() && out.length_m < p.length_m) {
      std::size_t to = from + 1;
      while (to + 1 < path.size() && line_of_sight(ground, path[from], path[to + 1])) ++to;
      const Eigen::Vector2d a = out.points.back();
      const Eigen::Vector2d b = centre(path[to]);
      const double d = (b - a).norm();
      if (out.length_m + d >= p.length_m) {
        out.points.push_back(a + (p.length_m - out.length_m) / d * (b - a));
        out.length_m = p.length_m;
      } else {
        out.points.push_back(b);
        out.length_m += d;
      }
      from = to;
    }
    here = target;
    ++out.legs;
    if (has_covered) indoor_next = !indoor_next;
  }
  // How much of it is under a roof, sampled every planning cell.
  for (std::size_t k = 1; k < out.points.size(); ++k) {
    const Eigen::Vector2d a = out.points[k - 1];
    const Eigen::Vector2d b = out.points[k];
    const double d = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(d / g.resolution_m)));
    for (int s = 0; s < n; ++s) {
      const Eigen::Vector2d q = a + (s + 0.5) / n * (b - a);
      int c = 0;
      int r = 0;
      if (g.cell_of(q.x(), q.y(), c, r) && ground.covered[ground.grid.index(c, r)] != 0) {
        out.covered_m += d / n;
      }
    }
  }
  return out;
}

}  // namespace incline::eval
