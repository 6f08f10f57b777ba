#include "incline/eval/outdoor_world.hpp"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <functional>
#include <memory>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include "incline/core/random.hpp"

namespace incline::eval {
namespace {

using V = Eigen::Vector3f;

V v3(double x, double y, double z) {
  return {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)};
}

double smoothstep(double t) {
  t = std::clamp(t, 0.0, 1.0);
  return t * t * (3.0 - 2.0 * t);
}

/// An axis-aligned rectangle.
struct Rect {
  double x0, y0, x1, y1;
  [[nodiscard]] bool overlaps(const Rect& o, double margin) const {
    return x0 - margin < o.x1 && o.x0 < x1 + margin && y0 - margin < o.y1 && o.y0 < y1 + margin;
  }
  /// Distance from (x, y) to the rectangle (0 inside).
  [[nodiscard]] double distance(double x, double y) const {
    const double dx = std::max({x0 - x, 0.0, x - x1});
    const double dy = std::max({y0 - y, 0.0, y - y1});
    return std::hypot(dx, dy);
  }
};

}  // namespace

/// The bare ground: seeded hills and valleys (Gaussian bumps and long waves),
/// roads (level across, following the hills along) and building pads
/// (level), all scaled by one factor so that no slope exceeds the maximum.
/// Bumps and pads are bucketed on a coarse grid, so a query costs the few
/// near it whatever the world's size.
struct OutdoorWorld::Terrain {
  struct Bump {
    double x, y, sigma, amplitude;
  };
  struct Wave {
    double kx, ky, phase, amplitude;
  };
  struct Road {
    bool along_x;  ///< the road runs along x at y = at (else along y at x = at)
    double at, half_width, band;
  };
  struct Pad {
    Rect r;
    double z;  ///< before `scale`
    double band;
  };
  static constexpr double kCell = 256.0;  ///< bucket size, m
  double half{0};
  double scale{1};
  int cells{1};
  std::vector<Bump> bumps;
  std::vector<Wave> waves;
  std::vector<Road> roads;
  std::vector<Pad> pads;
  std::vector<std::vector<std::uint32_t>> bump_cells, pad_cells;

  explicit Terrain(double size) : half(0.5 * size) {
    cells = std::max(1, static_cast<int>(std::ceil(size / kCell)));
    bump_cells.resize(static_cast<std::size_t>(cells) * cells);
    pad_cells.resize(bump_cells.size());
  }
  [[nodiscard]] int cell_of(double v) const {
    return std::clamp(static_cast<int>((v + half) / kCell), 0, cells - 1);
  }
  /// Files item `index` in every cell that [x0, x1] x [y0, y1] touches.
  void file(std::vector<std::vector<std::uint32_t>>& grid, std::size_t index, double x0, double y0,
            double x1, double y1) const {
    for (int cx = cell_of(x0); cx <= cell_of(x1); ++cx) {
      for (int cy = cell_of(y0); cy <= cell_of(y1); ++cy) {
        grid[static_cast<std::size_t>(cx) * cells + cy].push_back(
            static_cast<std::uint32_t>(index));
      }
    }
  }
  void add_bump(const Bump& b) {
    bumps.push_back(b);
    const double reach = 4.0 * b.sigma;
    file(bump_cells, bumps.size() - 1, b.x - reach, b.y - reach, b.x + reach, b.y + reach);
  }
  void add_pad(const Pad& p) {
    pads.push_back(p);
    file(pad_cells, pads.size() - 1, p.r.x0 - p.band, p.r.y0 - p.band, p.r.x1 + p.band,
         p.r.y1 + p.band);
  }
  [[nodiscard]] const std::vector<std::uint32_t>& near(
      const std::vector<std::vector<std::uint32_t>>& grid, double x, double y) const {
    return grid[static_cast<std::size_t>(cell_of(x)) * cells + cell_of(y)];
  }

  /// The hills alone, before `scale`.
  [[nodiscard]] double hills(double x, double y) const {
    double h = 0.0;
    for (const std::uint32_t i : near(bump_cells, x, y)) {
      const Bump& b = bumps[i];
      const double d2 = (x - b.x) * (x - b.x) + (y - b.y) * (y - b.y);
      h += b.amplitude * std::exp(-d2 / (2.0 * b.sigma * b.sigma));
    }
    for (const Wave& w : waves) h += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
    return h;
  }
  /// Hills and roads, before `scale`.
  [[nodiscard]] double with_roads(double x, double y) const {
    double h = hills(x, y);
    for (const Road& r : roads) {
      const double across = r.along_x ? std::abs(y - r.at) : std::abs(x - r.at);
      if (across >= r.half_width + r.band) continue;
      const double centre = r.along_x ? hills(x, r.at) : hills(r.at, y);
      h = centre + (h - centre) * smoothstep((across - r.half_width) / r.band);
    }
    return h;
  }
  /// Hills, roads and pads, before `scale`.
  [[nodiscard]] double unscaled(double x, double y) const {
    x = std::clamp(x, -half, half);
    y = std::clamp(y, -half, half);
    double h = with_roads(x, y);
    for (const std::uint32_t i : near(pad_cells, x, y)) {
      const Pad& p = pads[i];
      const double d = p.r.distance(x, y);
      if (d < p.band) h = p.z + (h - p.z) * smoothstep(d / p.band);
    }
    return h;
  }
  [[nodiscard]] double ground(double x, double y) const { return scale * unscaled(x, y); }
};

namespace {

/// Builds the objects standing on the ground `ground(x, y)`.
class Builder {
 public:
  Builder(std::function<double(double, double)> ground, TriangleMesh& m)
      : ground_(std::move(ground)), m_(m) {}

  /// A box on the ground over [x0, x1] x [y0, y1]: from 0.3 m below the
  /// lowest ground under its corners to `height` above the ground at its centre.
  void standing_box(double x0, double y0, double x1, double y1, double height) {
    const double low =
        std::min({ground_(x0, y0), ground_(x1, y0), ground_(x0, y1), ground_(x1, y1)}) - 0.3;
    const double top = ground_(0.5 * (x0 + x1), 0.5 * (y0 + y1)) + height;
    m_.add_box(v3(x0, y0, low), v3(x1, y1, top));
  }
  /// A box from `z0` to `z1` (absolute).
  void box(double x0, double y0, double x1, double y1, double z0, double z1) {
    m_.add_box(v3(x0, y0, z0), v3(x1, y1, z1));
  }
  /// A wedge over [x0, x1] x [y0, y1] rising along +x from z0 to z1, closed
  /// underneath down to `base`.
  void ramp_x(double x0, double x1, double y0, double y1, double z0, double z1, double base) {
    m_.add_quad(v3(x0, y0, z0), v3(x1, y0, z1), v3(x1, y1, z1), v3(x0, y1, z0));
    m_.add_quad(v3(x0, y0, base), v3(x1, y0, base), v3(x1, y0, z1), v3(x0, y0, z0));
    m_.add_quad(v3(x0, y1, base), v3(x0, y1, z0), v3(x1, y1, z1), v3(x1, y1, base));
    m_.add_quad(v3(x1, y0, base), v3(x1, y1, base), v3(x1, y1, z1), v3(x1, y0, z1));
  }

  /// A curb strip 0.15 m wide and 0.12 m high from (ax, ay) to (bx, by)
  /// (axis-aligned), its top and sides following the ground.
  void curb(double ax, double ay, double bx, double by, bool along_x, double outward) {
    const double ox = along_x ? 0.0 : 0.15 * outward;
    const double oy = along_x ? 0.15 * outward : 0.0;
    const double ga = ground_(ax, ay), gb = ground_(bx, by);
    const V a_in = v3(ax, ay, ga + 0.12), b_in = v3(bx, by, gb + 0.12);
    const V a_out = v3(ax + ox, ay + oy, ga + 0.12), b_out = v3(bx + ox, by + oy, gb + 0.12);
    m_.add_quad(a_in, b_in, b_out, a_out);  // top
    m_.add_quad(v3(ax, ay, ga - 0.1), v3(bx, by, gb - 0.1), b_in, a_in);
    m_.add_quad(a_out, b_out, v3(bx + ox, by + oy, gb - 0.1), v3(ax + ox, ay + oy, ga - 0.1));
  }

  /// A building on its pad (floor at z): walls 0.2 m thick with a 1.2 m door
  /// in the south and the north wall; two levels: an upper floor over the
  /// east part reached by a 15 degree ramp along the south wall.
  void building(const Rect& r, double z, bool two_levels, Rng& rng) {
    const double w = 0.2;
    const double level = 3.0;
    const double top = z + (two_levels ? 2.0 * level : level);
    const double base = z - 0.3;
    const auto wall_with_door = [&](double y0, double y1) {
      const double door = rng.uniform(r.x0 + 1.0, r.x1 - 2.2);
      box(r.x0, y0, door, y1, base, top);
      box(door + 1.2, y0, r.x1, y1, base, top);
      box(door, y0, door + 1.2, y1, z + 2.1, top);  // the lintel
    };
    wall_with_door(r.y0, r.y0 + w);
    wall_with_door(r.y1 - w, r.y1);
    box(r.x0, r.y0 + w, r.x0 + w, r.y1 - w, base, top);
    box(r.x1 - w, r.y0 + w, r.x1, r.y1 - w, base, top);
    if (!two_levels) return;
    const double ramp_len = level / std::tan(15.0 * std::numbers::pi / 180.0);
    const double rx0 = r.x0 + w + 1.0;
    const double rx1 = rx0 + ramp_len;
    ramp_x(rx0, rx1, r.y0 + w, r.y0 + w + 1.6, z, z + level, base);
    box(rx1, r.y0 + w, r.x1 - w, r.y1 - w, z + level - 0.2, z + level);  // the upper floor
  }

 private:
  std::function<double(double, double)> ground_;
  TriangleMesh& m_;
};

}  // namespace

OutdoorWorld::OutdoorWorld(const OutdoorWorldParams& p) : params_(p) {
  if (!(p.size_m >= 20.0 && p.size_m <= 2000.0)) {
    throw std::invalid_argument("outdoor world: size must be in [20, 2000] m");
  }
  if (!(p.ground_step_m > 0.0 && p.ground_step_m <= 10.0)) {
    throw std::invalid_argument("outdoor world: ground step must be in (0, 10] m");
  }
  if (!(p.max_slope_deg > 0.0 && p.max_slope_deg < 60.0)) {
    throw std::invalid_argument("outdoor world: max slope must be in (0, 60) degrees");
  }
  const double size = p.size_m;
  terrain_ = std::make_unique<Terrain>(size);
  Terrain& t = *terrain_;
  const double area_ha = size * size / 1e4;

  // Hills and valleys: about one bump per hectare-and-a-half, 15-60 m wide.
  Rng hill_rng(p.seed, 1);
  const int bumps = std::max(3, static_cast<int>(area_ha / 1.5));
  for (int i = 0; i < bumps; ++i) {
    t.add_bump({hill_rng.uniform(-t.half, t.half), hill_rng.uniform(-t.half, t.half),
                hill_rng.uniform(15.0, 60.0), hill_rng.uniform(-4.0, 7.0)});
  }
  for (int i = 0; i < 2; ++i) {
    const double heading = hill_rng.uniform(0.0, std::numbers::pi);
    const double k = 2.0 * std::numbers::pi / hill_rng.uniform(150.0, 400.0);
    t.waves.push_back({k * std::cos(heading), k * std::sin(heading),
                       hill_rng.uniform(0.0, 2.0 * std::numbers::pi), hill_rng.uniform(1.0, 4.0)});
  }
  // Roads: a grid about every 120 m, each 6 m wide, level across.
  Rng layout(p.seed, 2);
  const int per_axis = std::max(1, static_cast<int>(size / 120.0));
  for (int axis = 0; axis < 2; ++axis) {
    for (int i = 0; i < per_axis; ++i) {
      const double at = -t.half + size * (i + 0.5) / per_axis + layout.uniform(-15.0, 15.0);
      t.roads.push_back({axis == 0, at, 3.0, 4.0});
    }
  }
  counts_.roads = static_cast<int>(t.roads.size());
  const auto near_road = [&](const Rect& r, double margin) {
    for (const Terrain::Road& road : t.roads) {
      const double lo = road.at - road.half_width - road.band - margin;
      const double hi = road.at + road.half_width + road.band + margin;
      if (road.along_x ? (r.y1 > lo && r.y0 < hi) : (r.x1 > lo && r.x0 < hi)) return true;
    }
    return false;
  };
  // Open stretches: discs where nothing is placed (scan matching's hard case).
  struct Disc {
    double x, y, r;
  };
  std::vector<Disc> open;
  const int discs = std::max(1, static_cast<int>(area_ha / 4.0));
  for (int i = 0; i < discs; ++i) {
    open.push_back({layout.uniform(-t.half, t.half), layout.uniform(-t.half, t.half),
                    layout.uniform(15.0, std::max(20.0, 0.08 * size))});
  }
  const auto in_open = [&](double x, double y) {
    return std::any_of(open.begin(), open.end(),
                       [&](const Disc& d) { return std::hypot(x - d.x, y - d.y) < d.r; });
  };

  // Building pads, away from roads, each other and the open stretches.
  std::vector<Rect> footprints;
  std::vector<bool> two_levels;
  const auto place = [&](const Rect& r, bool two) {
    footprints.push_back(r);
    two_levels.push_back(two);
    // The pad: 3 m around the walls, level at the ground under its centre,
    // blended into the hills over 10 m.
    const double cx = 0.5 * (r.x0 + r.x1), cy = 0.5 * (r.y0 + r.y1);
    t.add_pad({Rect{r.x0 - 3.0, r.y0 - 3.0, r.x1 + 3.0, r.y1 + 3.0}, t.with_roads(cx, cy), 10.0});
  };
  // The gentlest site turned down for its relief, placed if nothing else is:
  // every world has a building.
  struct Candidate {
    Rect r;
    bool two;
    double relief;
  };
  std::optional<Candidate> gentlest;
  const int tries = std::max(60, static_cast<int>(area_ha * 6.0));
  for (int i = 0; i < tries; ++i) {
    const bool two = layout.uniform() < 0.35;
    const double w = two ? layout.uniform(18.0, 24.0) : layout.uniform(8.0, 16.0);
    const double d = layout.uniform(8.0, 14.0);
    const double cx = layout.uniform(-t.half + w, t.half - w);
    const double cy = layout.uniform(-t.half + d, t.half - d);
    const Rect r{cx - 0.5 * w, cy - 0.5 * d, cx + 0.5 * w, cy + 0.5 * d};
    if (near_road(r, 14.0)) continue;  // the pad (3 m) and its blend (10 m) stay off the road
    if (std::any_of(footprints.begin(), footprints.end(),
                    [&](const Rect& o) { return r.overlaps(o, 20.0); })) {
      continue;
    }
    // Only where the hills are gentle: at most 3 m of relief under the pad
    // and its blend (the slope limit below would flatten the whole world
    // for one steep pad).
    double lo = 1e300, hi = -1e300;
    for (double fx = -0.5; fx <= 0.5; fx += 0.25) {
      for (double fy = -0.5; fy <= 0.5; fy += 0.25) {
        const double h = t.with_roads(cx + fx * (w + 26.0), cy + fy * (d + 26.0));
        lo = std::min(lo, h);
        hi = std::max(hi, h);
      }
    }
    if (hi - lo > 3.0 || in_open(cx, cy)) {
      if (!gentlest || hi - lo < gentlest->relief) gentlest = Candidate{r, two, hi - lo};
      continue;
    }
    place(r, two);
  }
  if (footprints.empty() && gentlest) place(gentlest->r, gentlest->two);

  // One scale for the whole ground so that its steepest slope, measured on
  // a 1 m lattice (coarser above 1 km), is the maximum.
  const double lattice = std::max(1.0, size / 1000.0);
  double steepest = 0.0;
  for (double x = -t.half; x < t.half; x += lattice) {
    for (double y = -t.half; y < t.half; y += lattice) {
      const double h = t.unscaled(x, y);
      steepest = std::max({steepest, std::abs(t.unscaled(x + lattice, y) - h) / lattice,
                           std::abs(t.unscaled(x, y + lattice) - h) / lattice});
    }
  }
  const double limit = std::tan(p.max_slope_deg * std::numbers::pi / 180.0);
  if (steepest > limit) t.scale = limit / steepest;

  // The ground as one height field of shared vertices.
  const auto n = static_cast<std::uint32_t>(std::ceil(size / p.ground_step_m));
  const double step = size / n;
  mesh_.vertices.reserve(static_cast<std::size_t>(n + 1) * (n + 1));
  for (std::uint32_t i = 0; i <= n; ++i) {
    for (std::uint32_t j = 0; j <= n; ++j) {
      const double x = -t.half + step * i;
      const double y = -t.half + step * j;
      mesh_.vertices.push_back(v3(x, y, t.ground(x, y)));
    }
  }
  mesh_.triangles.reserve(2 * static_cast<std::size_t>(n) * n);
  for (std::uint32_t i = 0; i < n; ++i) {
    for (std::uint32_t j = 0; j < n; ++j) {
      const std::uint32_t a = i * (n + 1) + j;
      const std::uint32_t b = (i + 1) * (n + 1) + j;
      mesh_.triangles.emplace_back(a, b, b + 1);
      mesh_.triangles.emplace_back(a, b + 1, a + 1);
    }
  }

  Builder build([&t](double x, double y) { return t.ground(x, y); }, mesh_);
  Rng things(p.seed, 3);
  for (std::size_t i = 0; i < footprints.size(); ++i) {
    build.building(footprints[i], t.scale * t.pads[i].z, two_levels[i], things);
    ++counts_.buildings;
    if (two_levels[i]) ++counts_.two_level_buildings;
  }
  const auto clear_of_buildings = [&](double x, double y, double margin) {
    return std::none_of(footprints.begin(), footprints.end(),
                        [&](const Rect& r) { return r.distance(x, y) < margin; });
  };
  const auto on_road = [&](double x, double y, double margin) {
    return near_road(Rect{x, y, x, y}, margin);
  };
  const auto free_spot = [&](double x, double y, double margin) {
    return !in_open(x, y) && clear_of_buildings(x, y, margin + 3.0) && !on_road(x, y, margin);
  };
  // Curbs along both edges of every road, open where another road crosses.
  for (const Terrain::Road& road : t.roads) {
    const double curb_step = std::max(1.0, p.ground_step_m);
    for (double s0 = -t.half; s0 < t.half - 1e-9; s0 += curb_step) {
      const double s1 = std::min(s0 + curb_step, t.half);
      const bool crossing = std::any_of(t.roads.begin(), t.roads.end(), [&](const auto& o) {
        return o.along_x != road.along_x &&
               std::max(std::abs(s0 - o.at), std::abs(s1 - o.at)) < o.half_width + o.band;
      });
      if (crossing) continue;
      for (const double side : {-1.0, 1.0}) {
        const double edge = road.at + side * road.half_width;
        if (road.along_x) {
          build.curb(s0, edge, s1, edge, true, side);
        } else {
          build.curb(edge, s0, edge, s1, false, side);
        }
      }
    }
  }
  // Trees and poles, scattered.
  const int trees = static_cast<int>(area_ha * 8.0);
  for (int i = 0; i < trees; ++i) {
    const double x = things.uniform(-t.half + 3.0, t.half - 3.0);
    const double y = things.uniform(-t.half + 3.0, t.half - 3.0);
    const double trunk = things.uniform(2.0, 4.0);
    const double crown = things.uniform(2.5, 4.5);
    if (!free_spot(x, y, 0.5 * crown)) continue;
    build.standing_box(x - 0.15, y - 0.15, x + 0.15, y + 0.15, trunk);
    const double g = t.ground(x, y);
    build.box(x - 0.5 * crown, y - 0.5 * crown, x + 0.5 * crown, y + 0.5 * crown, g + trunk,
              g + trunk + things.uniform(1.5, 2.5));
    ++counts_.trees;
  }
  const int poles = static_cast<int>(area_ha * 3.0);
  for (int i = 0; i < poles; ++i) {
    const double x = things.uniform(-t.half + 1.0, t.half - 1.0);
    const double y = things.uniform(-t.half + 1.0, t.half - 1.0);
    if (!free_spot(x, y, 0.5)) continue;
    build.standing_box(x - 0.08, y - 0.08, x + 0.08, y + 0.08, things.uniform(3.0, 6.0));
    ++counts_.poles;
  }
  // Fences (posts every 2.5 m, two rails) and low walls, axis-aligned.
  const auto run_of = [&](double len,
                          const std::function<void(double, double, double, double)>& segment) {
    const bool along_x = things.uniform() < 0.5;
    const double x = things.uniform(-t.half + len, t.half - len);
    const double y = things.uniform(-t.half + len, t.half - len);
    // 2.5 m segments from (x, y) along the run; placed only if every end is free.
    std::vector<std::array<double, 4>> segments;
    for (double s = 0.0; s < len; s += 2.5) {
      const double e = std::min(s + 2.5, len);
      segments.push_back(along_x ? std::array{x + s, y, x + e, y} : std::array{x, y + s, x, y + e});
    }
    for (const auto& g : segments) {
      if (!free_spot(g[0], g[1], 1.0) || !free_spot(g[2], g[3], 1.0)) return false;
    }
    for (const auto& g : segments) segment(g[0], g[1], g[2], g[3]);
    return true;
  };
  const int fences = static_cast<int>(area_ha * 0.8) + 1;
  for (int i = 0; i < fences; ++i) {
    const bool placed =
        run_of(things.uniform(10.0, 40.0), [&](double ax, double ay, double bx, double by) {
          build.standing_box(ax - 0.05, ay - 0.05, ax + 0.05, ay + 0.05, 1.2);  // the post
          const double g = 0.5 * (t.ground(ax, ay) + t.ground(bx, by));
          const double lx = std::min(ax, bx) - 0.02, hx = std::max(ax, bx) + 0.02;
          const double ly = std::min(ay, by) - 0.02, hy = std::max(ay, by) + 0.02;
          build.box(lx, ly, hx, hy, g + 0.45, g + 0.5);
          build.box(lx, ly, hx, hy, g + 1.0, g + 1.05);
        });
    if (placed) ++counts_.fences;
  }
  const int walls = static_cast<int>(area_ha * 1.0) + 1;
  for (int i = 0; i < walls; ++i) {
    const double height = things.uniform(0.6, 1.2);
    const bool placed =
        run_of(things.uniform(5.0, 25.0), [&](double ax, double ay, double bx, double by) {
          build.standing_box(std::min(ax, bx) - 0.15, std::min(ay, by) - 0.15,
                             std::max(ax, bx) + 0.15, std::max(ay, by) + 0.15, height);
        });
    if (placed) ++counts_.walls;
  }
  // Vehicles parked along the roads' edges, about one per 40 m, now and then.
  for (const Terrain::Road& road : t.roads) {
    for (double s = -t.half + 5.0; s < t.half - 5.0; s += 40.0) {
      if (things.uniform() > 0.3) continue;
      const double along = s + things.uniform(0.0, 30.0);
      const double side = things.uniform() < 0.5 ? -1.0 : 1.0;
      const double across = road.at + side * (road.half_width - 1.0);
      const double x = road.along_x ? along : across;
      const double y = road.along_x ? across : along;
      if (std::abs(x) > t.half - 4.0 || std::abs(y) > t.half - 4.0) continue;
      const double hx = road.along_x ? 2.25 : 0.9;
      const double hy = road.along_x ? 0.9 : 2.25;
      build.standing_box(x - hx, y - hy, x + hx, y + hy, 1.5);
      ++counts_.vehicles;
    }
  }
}

OutdoorWorld::~OutdoorWorld() = default;
OutdoorWorld::OutdoorWorld(OutdoorWorld&&) noexcept = default;
OutdoorWorld& OutdoorWorld::operator=(OutdoorWorld&&) noexcept = default;

double OutdoorWorld::ground_z(double x, double y) const { return terrain_->ground(x, y); }

std::vector<OutdoorWorld::RoadLine> OutdoorWorld::roads() const {
  std::vector<RoadLine> out;
  for (const Terrain::Road& r : terrain_->roads) out.push_back({r.along_x, r.at});
  return out;
}

std::optional<OutdoorWorldParams> parse_outdoor_spec(std::string_view spec) {
  constexpr std::string_view kPrefix = "outdoor:";
  if (spec.substr(0, kPrefix.size()) != kPrefix) return std::nullopt;
  const std::string_view rest = spec.substr(kPrefix.size());
  const std::size_t colon = rest.find(':');
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument("world '" + std::string(spec) + "': " + why +
                                 " (expected outdoor:SIZE_M:SEED, e.g. outdoor:500:1)");
  };
  if (colon == std::string_view::npos) throw bad("no seed");
  OutdoorWorldParams p;
  const std::string_view size = rest.substr(0, colon);
  const std::string_view seed = rest.substr(colon + 1);
  double s = 0.0;
  const auto rs = std::from_chars(size.data(), size.data() + size.size(), s);
  if (rs.ec != std::errc{} || rs.ptr != size.data() + size.size()) throw bad("bad size");
  if (!(s >= 20.0 && s <= 2000.0)) throw bad("size must be in [20, 2000] m");
  std::uint64_t seed_value = 0;
  const auto rseed = std::from_chars(seed.data(), seed.data() + seed.size(), seed_value);
  if (rseed.ec != std::errc{} || rseed.ptr != seed.data() + seed.size() || seed.empty()) {
    throw bad("bad seed");
  }
  p.size_m = s;
  p.seed = seed_value;
  return p;
}

}  // namespace incline::eval
